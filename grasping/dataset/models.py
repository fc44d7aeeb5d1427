"""The object models of a ``tabletop`` dataset: stable ``obj_id``s, ``models/`` and ``models_info.json``.

Ids (the same model has the same id in every scene and view of a dataset):

- a preset has a fixed id, its 1-based position in :data:`PRESET_IDS` (append-only: a new preset
  goes at the end, so no id ever changes);
- a procedural object (a bottle, sheet or clutter drawn for one scene) is a model of its own:
  object ``k`` of scene ``index`` has id ``1000 + 10 * index + k`` (at most 10 objects a scene).

Models (``models/obj_{obj_id:06d}.ply``) are the meshes the renderer draws
(:meth:`sim.objects.base.ObjectSpec.mesh`), in mm, in the object's body frame: origin at the
centre of its base (the face resting on the table), z up along the object's axis, x along a
box's or sheet's length. (BOP's own datasets put the origin at the bounding-box centre; ours is
where the labels measure from, and ``cam_R_m2c``/``cam_t_m2c`` are the pose of this origin.)
The scenes are drawn again from the spec (no simulation) to list the models, so the files depend
on the spec alone.
"""

from __future__ import annotations

import numpy as np

from grasping.dataset import bop
from graspchain.io import dumps_json
from sim import objects as objreg
from sim.objects.base import ObjectSpec
from sim.scene import Scene, sample_scene

PRESET_IDS = (
    "bottle-a", "bottle-b", "bottle-c", "bottle-d", "bottle-e", "juice-box", "water-bottle",
    "paper-cup", "small-milk-box", "big-milk-box",
    "cola-can", "food-box", "box", "cup",
    "ptp-sheet", "painted-sheet-1", "painted-sheet-2", "painted-sheet-3", "painted-sheet-4", "half-sheet",
    "pattern-sheet", "pillbox", "ptp-sheet-2", "business-card", "pocket-box",
)
PROCEDURAL_BASE = 1000
SCENE_STRIDE = 10  # ids per scene: SceneConfig allows at most 10 objects


def obj_id(spec: ObjectSpec, index: int, k: int) -> int:
    """BOP ``obj_id`` of object ``k`` of scene ``index`` (see the module docstring)."""
    if objreg.PRESETS.get(spec.name) == spec:
        return PRESET_IDS.index(spec.name) + 1
    return PROCEDURAL_BASE + SCENE_STRIDE * index + k


def item_scene(spec, index: int, table=None) -> tuple[np.random.Generator, Scene]:
    """The generator of scene ``index`` of the job ``spec`` and the scene drawn from it first
    (the generator then draws the views)."""
    rng = np.random.default_rng([spec.seed, index])
    return rng, sample_scene(spec.scene, rng, table, spec.light)


def dataset_models(spec) -> dict[int, ObjectSpec]:
    """Every model of the job ``spec`` by ``obj_id`` (ascending)."""
    models: dict[int, ObjectSpec] = {}
    for index in range(spec.items):
        _, scene = item_scene(spec, index)
        for k, obj in enumerate(scene.objects):
            models.setdefault(obj_id(obj.spec, index, k), obj.spec)
    return dict(sorted(models.items()))


def model_files(spec) -> dict[str, bytes]:
    """``models/obj_OOOOOO.ply`` for every model of ``spec`` and ``models/models_info.json``."""
    files, info = {}, {}
    for oid, model in dataset_models(spec).items():
        vertices, faces = model.mesh()
        tri = vertices[faces]
        keep = np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1) > 1e-12
        vertices_mm = vertices * 1000.0
        files[f"models/obj_{oid:06d}.ply"] = bop.ply_bytes(
            vertices_mm, faces[keep], f"graspchain {model.family} {model.name}: mm, origin at the base centre, z up")
        info[str(oid)] = bop.model_info(vertices_mm)
    files["models/models_info.json"] = dumps_json(info).encode()
    return files
