"""The chain from perception to grasp parameters: the blocks ``graspchain infer`` adds.

For every perceived bottle:

- ``"grasp"``: the global Bayesian-optimisation model (seed 001) queried at the perceived grasp
  radius (read to 0.5 mm; the least ``mean + std`` among its 4,096 least-mean grid points): ``{"model": "global-bo", "thumb_rad", "index_rad", "mrl_rad", "height_offset_m",
  "grasp_height_m", "predicted_penalty", "penalty_std"}``; ``grasp_height_m`` is the perceived
  grasp height plus the model's height offset (metres above the base);
- ``"impedance"``: the stability model (seed 002) for the three-fingertip impedance hand:
  ``{"model": "gmm-stability", "rest_length_m": [L1, L2, L3], "stiffness": [K1, K2, K3]}``.

For every perceived sheet, when the soft gripper's back IR image at the ratchet-lock depth is
given (``--sheet-back-image``: the seed-003 initial grasp reads that camera, not the table
view): ``"grasp": {"model": "ae-grnn", "close_distance_m", "features_dim", "epsilon",
"model_dir"}`` (:func:`grasping.sheet.models.grasp_block`). Without it sheets get no ``grasp`` block.

Models load once per process from ``trained/`` (or the paths given); everything here reads only
the perception result (:mod:`perception.observations`, validated where perception made it).
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

from graspchain.errors import InputError
from graspchain.paths import TRAINED_DIR
from perception.observations import Bottle, Observation, Sheet

GLOBAL_BO = TRAINED_DIR / "global-bo.npz"


def bottle_grasp(bottle: Bottle, model: str | Path = GLOBAL_BO) -> dict:
    """The ``"grasp"`` block for one perceived bottle (see the module docstring): the same
    policy the seed-001 validation measures (:func:`grasping.pour.policy.grasp_block`: the robust
    choice of the global model at the perceived radius, read to 0.5 mm)."""
    from grasping.pour.policy import grasp_block

    block = grasp_block(bottle, str(model))
    return {"model": "global-bo", **{k: round(float(block[k]), 4) for k in ("thumb_rad", "index_rad", "mrl_rad",
                                                                            "height_offset_m")},
            "grasp_height_m": round(float(block["grasp_height_m"]), 5),
            "predicted_penalty": round(float(block["predicted_penalty"]), 2),
            "penalty_std": round(float(block["penalty_std"]), 2)}


def bottle_impedance(bottle: Bottle, model: str | Path | None = None) -> dict:
    """The ``"impedance"`` block for one perceived bottle: rest lengths from the grasp radius."""
    from grasping.stability.impedance_plan import DEFAULT_MODEL, plan_impedance

    return plan_impedance(bottle.grasp_radius_m, bottle.height_m, model=str(model or DEFAULT_MODEL))


def infer_json(frame: str, objects: Sequence[Observation], *, global_model: str | Path = GLOBAL_BO,
               stability_model: str | Path | None = None, sheet_back_image=None,
               sheet_models: str | Path | None = None) -> dict:
    """The ``graspchain infer`` JSON: ``{"frame", "objects"}`` with every object's entry
    (:meth:`~perception.observations.Bottle.to_json` etc.) followed by its blocks (the module
    docstring). Model files are checked first (the global model is built only where its choice
    table does not answer): a missing or corrupt one raises
    :class:`~graspchain.errors.ModelFileError`. A bottle whose geometry a model cannot use gets
    ``{"error": "..."}`` instead of that block, so one odd object does not lose the others."""
    from grasping.stability.impedance_plan import DEFAULT_MODEL, load_pipeline
    from grasping.pour.policy import check_global_model

    entries = [obj.to_json() for obj in objects]
    if sheet_back_image is not None and any(isinstance(obj, Sheet) for obj in objects):
        from grasping.sheet.models import DEFAULT_DIR, grasp_block

        block = grasp_block(sheet_back_image, folder=sheet_models or DEFAULT_DIR)
        for obj, entry in zip(objects, entries):
            if isinstance(obj, Sheet):
                entry["grasp"] = dict(block)
    if any(isinstance(obj, Bottle) for obj in objects):
        check_global_model(str(global_model))
        load_pipeline(str(stability_model or DEFAULT_MODEL))
    for obj, entry in zip(objects, entries):
        if not isinstance(obj, Bottle):
            continue
        for key, planner in (("grasp", lambda o: bottle_grasp(o, global_model)),
                             ("impedance", lambda o: bottle_impedance(o, stability_model))):
            try:
                entry[key] = planner(obj)
            except InputError as exc:
                entry[key] = {"error": str(exc)}
    return {"frame": frame, "objects": entries}
