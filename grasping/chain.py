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
the perception result.
"""

from __future__ import annotations

from pathlib import Path

from graspchain.errors import InputError
from graspchain.paths import TRAINED_DIR

TRAINED = TRAINED_DIR
GLOBAL_BO = TRAINED_DIR / "global-bo.npz"


def bottle_grasp(bottle: dict, model: str | Path = GLOBAL_BO) -> dict:
    """The ``"grasp"`` block for one perceived bottle (see the module docstring): the same
    policy the seed-001 validation measures (:func:`grasping.pour.policy.grasp_block`: the robust
    choice of the global model at the perceived radius, read to 0.5 mm)."""
    from grasping.pour.policy import grasp_block

    radius, height = bottle.get("grasp_radius_m"), bottle.get("grasp_height_m")
    if not isinstance(radius, (int, float)) or not radius > 0 or not isinstance(height, (int, float)):
        raise InputError(f"bottle {bottle.get('id')}: expected a positive grasp_radius_m and a grasp_height_m, "
                         f"got {radius!r} and {height!r}")
    block = grasp_block({"grasp_radius_m": float(radius), "grasp_height_m": float(height)}, str(model))
    return {"model": "global-bo", **{k: round(float(block[k]), 4) for k in ("thumb_rad", "index_rad", "mrl_rad",
                                                                            "height_offset_m")},
            "grasp_height_m": round(float(block["grasp_height_m"]), 5),
            "predicted_penalty": round(float(block["predicted_penalty"]), 2),
            "penalty_std": round(float(block["penalty_std"]), 2)}


def bottle_impedance(bottle: dict, model: str | Path | None = None) -> dict:
    """The ``"impedance"`` block for one perceived bottle: rest lengths from the grasp radius."""
    from grasping.stability.impedance_plan import DEFAULT_MODEL, plan_impedance

    return plan_impedance(float(bottle["grasp_radius_m"]), float(bottle["height_m"]), model=str(model or DEFAULT_MODEL))


def add_plans(result: dict, *, global_model: str | Path = GLOBAL_BO, stability_model: str | Path | None = None,
              sheet_back_image=None, sheet_models: str | Path | None = None) -> dict:
    """Add the ``grasp`` and ``impedance`` blocks to every bottle of an ``infer`` result (in place,
    and returned). Model files are loaded (and checked) first: a missing or corrupt one raises
    :class:`~graspchain.errors.ModelFileError`. A bottle whose geometry a model cannot use gets
    ``{"error": "..."}`` instead of that block, so one odd object does not lose the others."""
    from grasping.stability.impedance_plan import DEFAULT_MODEL, load_pipeline
    from grasping.pour.policy import load_global_model

    sheets = [o for o in result.get("objects", []) if o.get("class") == "sheet"]
    if sheets and sheet_back_image is not None:
        from grasping.sheet.models import DEFAULT_DIR, grasp_block

        block = grasp_block(sheet_back_image, folder=sheet_models or DEFAULT_DIR)
        for obj in sheets:
            obj["grasp"] = dict(block)
    bottles = [o for o in result.get("objects", []) if o.get("class") == "bottle"]
    if not bottles:
        return result
    load_global_model(str(global_model))
    load_pipeline(str(stability_model or DEFAULT_MODEL))
    for obj in bottles:
        for key, planner in (("grasp", lambda o: bottle_grasp(o, global_model)),
                             ("impedance", lambda o: bottle_impedance(o, stability_model))):
            try:
                obj[key] = planner(obj)
            except InputError as exc:
                obj[key] = {"error": str(exc)}
    return result
