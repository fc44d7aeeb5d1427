"""The global BO model's choices, computed once per perceived-radius step.

:func:`grasping.pour.policy.grasp_block` reads the perceived grasp radius to ``RADIUS_QUANTUM_M`` and
asks the global model for its robust choice (``best_for`` with ``ROBUST_KAPPA``): an exact pass
of the GP posterior over the 1,272,544-point Table 1 grid, about 6 s of CPU per radius. The
choice depends only on the model file and the quantised radius, so :func:`build` computes it for
every radius step of the model's radius range and stores the table next to the model
(``NAME-choices.npz`` + ``.json``, kind ``grasping.pour.choices``). :func:`load` returns the
table only when it was made from this very model file (its sha256), with the same ``kappa``,
candidate count and quantum; otherwise the policy computes as before. The table caches the
model's own decisions: it changes none of them.

    graspchain train choices [--model trained/global-bo.npz] [--json]
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from graspchain.errors import ModelFileError
from graspchain.modelfile import load_arrays, save_arrays, sha256_file

KIND = "grasping.global_choices"
VERSION = 1
CANDIDATES = 4096


def table_path(model_path: str | Path) -> Path:
    p = Path(model_path)
    return p.with_name(f"{p.stem}-choices.npz")


def build(model_path: str | Path, kappa: float, quantum_m: float, progress: bool = True) -> dict:
    """Compute and save the choice of every radius step in the model's normalisation range."""
    from tqdm import tqdm

    from learning.global_model import GlobalModel

    t0 = time.perf_counter()
    model = GlobalModel.load(model_path)
    lo, hi = float(model.gp_.bounds[0][-1]), float(model.gp_.bounds[1][-1])
    steps = np.arange(math.ceil(lo / quantum_m - 1e-9), math.floor(hi / quantum_m + 1e-9) + 1)
    radii = np.round(steps * quantum_m, 6)
    thetas, means, stds = [], [], []
    for r in tqdm(radii, desc="global-model choices", unit="radius", disable=not progress, leave=False):
        theta, mean, std = model.best_for(float(r), kappa=kappa, candidates=CANDIDATES)
        thetas.append(theta)
        means.append(mean)
        stds.append(std)
    path = save_arrays(table_path(model_path), {"radius_m": radii, "theta": np.asarray(thetas),
                                                 "mean": np.asarray(means), "std": np.asarray(stds)},
                       kind=KIND, version=VERSION,
                       meta={"model": Path(model_path).name, "model_sha256": sha256_file(model_path),
                             "kappa": float(kappa), "candidates": CANDIDATES, "quantum_m": float(quantum_m),
                             "radius_range_m": [lo, hi]})
    return {"table": str(path), "radii": int(radii.size), "radius_range_m": [round(lo, 6), round(hi, 6)],
            "seconds": round(time.perf_counter() - t0, 1)}


def load(model_path: str | Path, kappa: float, quantum_m: float) -> dict[float, tuple] | None:
    """``{radius: (theta, mean, std)}`` from the model's table, or ``None`` when there is none
    or it belongs to another model file or policy (then the policy computes each choice)."""
    path = table_path(model_path)
    if not path.is_file() or not Path(model_path).is_file():
        return None
    try:
        arrays, side = load_arrays(path, kind=KIND, version=VERSION)
    except ModelFileError:
        return None  # a corrupt or foreign table is no table: the model itself decides
    meta = side.get("meta", {})
    if (meta.get("model_sha256") != sha256_file(model_path) or meta.get("kappa") != float(kappa)
            or meta.get("candidates") != CANDIDATES or meta.get("quantum_m") != float(quantum_m)):
        return None
    return {round(float(r), 6): (np.asarray(t, dtype=float), float(m), float(s))
            for r, t, m, s in zip(arrays["radius_m"], arrays["theta"], arrays["mean"], arrays["std"])}
