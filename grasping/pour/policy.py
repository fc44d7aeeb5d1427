"""The seed-001 policy: the global model's grasp for a perceived bottle (no simulator).

:func:`grasp_block` reads the perceived grasp radius to :data:`RADIUS_QUANTUM_M` and returns the
robust choice of the radius-conditioned global model (:meth:`~learning.global_model.GlobalModel.best_for`
with :data:`ROBUST_KAPPA`), from the model's precomputed choice table
(:mod:`grasping.pour.choices`) when it matches the model file. ``graspchain infer`` and the
pour episodes (:mod:`grasping.pour.episodes`) use the same function, so the validation measures
exactly what the CLI proposes. Models load once per process.
"""

from __future__ import annotations

from pathlib import Path

from graspchain.errors import InputError
from graspchain.paths import TRAINED_DIR
from perception.observations import Bottle

DEFAULT_MODEL = TRAINED_DIR / "global-bo.npz"
ROBUST_KAPPA = 1.0
"""The global model's theta for a radius minimises ``mean + ROBUST_KAPPA * std`` among its 4,096
lowest-mean grid points (:meth:`~learning.global_model.GlobalModel.best_for`): a pessimistic
choice that prefers a well-sampled good region to an isolated low mean."""

RADIUS_QUANTUM_M = 0.0005
"""The policy reads the perceived grasp radius to 0.5 mm (perception's radius error is about
1 mm), so repeated trials of one bottle reuse the choice (cached per model and radius)."""

_MODELS: dict[str, object] = {}
_CHOICES: dict[tuple[str, float], tuple] = {}
_TABLES: dict[str, dict | None] = {}
_CHECKED: set[str] = set()


def load_global_model(model_path: str):
    """The global model at ``model_path``, loaded (and checked) once per process."""
    if model_path not in _MODELS:
        from learning.global_model import GlobalModel

        _MODELS[model_path] = GlobalModel.load(model_path)  # threads over the grid chunks
    return _MODELS[model_path]


def check_global_model(model_path: str) -> None:
    """Check the global-model file at ``model_path`` as :func:`load_global_model` would (a
    :class:`~graspchain.errors.ModelFileError` naming it), once per process, without building
    the model: :func:`grasp_block` builds it only when the choice table does not answer."""
    if model_path not in _CHECKED and model_path not in _MODELS:
        from learning.global_model import GlobalModel

        GlobalModel.check_file(model_path)
        _CHECKED.add(model_path)


def _choice_table(model_path: str) -> dict | None:
    """The model's precomputed choices (:mod:`grasping.pour.choices`), loaded once."""
    if model_path not in _TABLES:
        from grasping.pour.choices import load

        _TABLES[model_path] = load(model_path, ROBUST_KAPPA, RADIUS_QUANTUM_M)
    return _TABLES[model_path]


def grasp_block(bottle: Bottle, model=None) -> dict:
    """The grasp the global model proposes for a perceived bottle (its ``grasp_radius_m`` and
    ``grasp_height_m``, m above the bottle's base; validated where perception made it).

    ``model``: a global-model path (``.npz``; default ``trained/global-bo.npz``). Returns
    ``{"model", "thumb_rad", "index_rad", "mrl_rad", "height_offset_m", "grasp_height_m",
    "predicted_penalty", "penalty_std"}``: the actuator targets (rad, Table 1 ranges), the
    height offset (m) and the commanded grasp height (perceived grasp height + offset, m above
    the base), with the model's predicted penalty and its standard deviation there. The radius
    is read to :data:`RADIUS_QUANTUM_M`.
    """
    if not isinstance(bottle, Bottle):
        raise InputError(f"grasp_block: expected a perceived Bottle, got {type(bottle).__name__}")
    path = str(DEFAULT_MODEL if model is None else model)
    radius = round(round(bottle.grasp_radius_m / RADIUS_QUANTUM_M) * RADIUS_QUANTUM_M, 6)
    if (path, radius) not in _CHOICES:
        table = _choice_table(path)
        _CHOICES[(path, radius)] = (table[radius] if table and radius in table
                                    else load_global_model(path).best_for(radius, kappa=ROBUST_KAPPA))
    theta, pred, std = _CHOICES[(path, radius)]
    name = "global-bo" if model is None else Path(path).stem
    return {"model": name, "thumb_rad": float(theta[0]), "index_rad": float(theta[1]), "mrl_rad": float(theta[2]),
            "height_offset_m": float(theta[3]), "grasp_height_m": bottle.grasp_height_m + float(theta[3]),
            "predicted_penalty": float(pred), "penalty_std": float(std)}
