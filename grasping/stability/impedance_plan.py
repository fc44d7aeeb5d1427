"""The chain hook: impedance parameters for a perceived object before any contact.

``plan_impedance(radius_m, height_m, preshape=Preshape(), model=DEFAULT_MODEL)`` returns the
block ``graspchain infer`` adds to a graspable object::

    {"model": "gmm-stability", "rest_length_m": [L1, L2, L3], "stiffness": [K1, K2, K3]}

- rest lengths (m): the fingertip centres of the tripod ``preshape`` touching a round section
  of the perceived ``radius_m`` at the grasp height (the preshape's heights are ignored: one
  height, half the perceived ``height_m``), their distances ``d_i`` to the virtual-frame
  centre, minus the squeeze ``squeeze_m`` (``L_i = d_i − δ``; the data collection's mid value);
- stiffness (N/m): the GMR expectation ``E[K | L]`` of the learned stability GMM with the
  tactile dimensions marginalised out (no contact yet), i.e. eq. (6) on the marginal over
  ``(K, L)``; during execution :class:`grasping.stability.adaptation.GraspAdaptation` takes over.

A radius too small for the preshape's lateral spread narrows the spread to 70 % of the radius.
Radii and heights come from perception (metres); nothing here reads simulator state.
"""

from __future__ import annotations

import dataclasses
from functools import lru_cache
from pathlib import Path

import numpy as np

from graspchain.errors import InputError
from graspchain.paths import TRAINED_DIR
from graspchain.tripod import FINGERTIP_RADIUS_M, Preshape, preshape_fingertips, rest_lengths_of
from learning.stability_pipeline import StabilityPipeline

DEFAULT_MODEL = TRAINED_DIR / "stability-gmm.npz"
MODEL_NAME = "gmm-stability"
DEFAULT_SQUEEZE_M = 0.008
MIN_HEIGHT_M = 2 * FINGERTIP_RADIUS_M


@lru_cache(maxsize=4)
def load_pipeline(path: str) -> StabilityPipeline:
    """The stability pipeline at ``path``, loaded (and checked) once per process."""
    return StabilityPipeline.load(path)


def planned_rest_lengths(radius_m: float, preshape: Preshape = Preshape(),
                         squeeze_m: float = DEFAULT_SQUEEZE_M) -> np.ndarray:
    """Rest lengths ``L_i = d_i − δ`` (3,) m of the tripod around a round section of ``radius_m``."""
    spread = min(preshape.spread_m, 0.7 * radius_m)
    flat = dataclasses.replace(preshape, spread_m=spread, heights_m=(0.0, 0.0, 0.0), gap_m=0.0)
    touching = preshape_fingertips(radius_m, flat, "round", FINGERTIP_RADIUS_M)
    return rest_lengths_of(touching) - squeeze_m


def plan_impedance(radius_m: float, height_m: float, preshape: Preshape = Preshape(),
                   model: str | Path | StabilityPipeline = DEFAULT_MODEL,
                   squeeze_m: float = DEFAULT_SQUEEZE_M) -> dict:
    """The ``"impedance"`` block for an object of perceived ``radius_m`` and ``height_m`` (m).

    ``model`` is a trained pipeline file (default ``trained/stability-gmm.npz``) or a fitted
    :class:`StabilityPipeline`. Raises :class:`InputError` for a non-positive or non-finite
    size or an object lower than the fingertips' diameter.
    """
    for name, value in (("radius_m", radius_m), ("height_m", height_m)):
        if not (isinstance(value, (int, float)) and np.isfinite(value) and value > 0):
            raise InputError(f"plan_impedance: {name} must be a positive length in metres, got {value!r}")
    if height_m < MIN_HEIGHT_M:
        raise InputError(f"plan_impedance: height_m {height_m:.4f} m is below the fingertip diameter "
                         f"{MIN_HEIGHT_M:.3f} m: the tripod cannot grasp it")
    pipe = model if isinstance(model, StabilityPipeline) else load_pipeline(str(Path(model).with_suffix(".npz")))
    L = planned_rest_lengths(float(radius_m), preshape, squeeze_m)
    lay = pipe.layout
    L_norm = pipe.features_.normaliser_.transform(L[None, :], lay.l_dims)
    K_norm = pipe.estimator_.condition_mean(L_norm, lay.l_dims, lay.k_dims)
    K = pipe.features_.stiffness_to_physical(K_norm)[0]
    return {"model": MODEL_NAME, "rest_length_m": [round(float(v), 6) for v in L],
            "stiffness": [round(float(v), 3) for v in np.maximum(K, 0.0)]}
