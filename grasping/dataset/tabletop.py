"""The ``tabletop`` job: one randomised table scene per item, rendered from one or more views.

Item ``i`` of a job with seed ``s`` is drawn from ``numpy.random.default_rng([s, i])`` and built
in a world reset with seed ``i``: its bytes depend on nothing else (not on the worker that made
it, nor on the order), which is what makes jobs deterministic for any worker count and
resumable item by item.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from grasping.dataset import bop
from grasping.dataset.spec import TabletopJob
from graspchain.io import dumps_json
from sim.camera import decode_segmentation
from sim.depth_sensor import PRESETS as CAMERA_PRESETS
from sim.scene import build_scene, object_pose_labels, sample_scene, sample_view, settle
from sim.world import World

__all__ = ["TabletopJob", "make_item", "render_scene"]

PROCEDURAL_ID_BASE = 1000


def _obj_id(spec_name: str, k: int) -> int:
    """BOP obj_id: 1-based index of a preset in the sorted preset list, or 1000 + k for a
    procedural object (k = its index in the scene; its geometry is in scene_labels.json)."""
    from sim.objects import names

    presets = names()
    return presets.index(spec_name) + 1 if spec_name in presets else PROCEDURAL_ID_BASE + k


def render_scene(world: World, spec: TabletopJob, index: int):
    """Build scene ``index`` of ``spec`` in ``world``; yield ``(view, preset, frame, noisy depth,
    labels, scene)`` for each view."""
    rng = np.random.default_rng([spec.seed, index])
    world.reconnect(seed=index)  # a fresh client per scene: flat memory over long jobs
    scene = sample_scene(spec.scene, rng, world.config.table, spec.light)
    bodies = build_scene(world, scene)
    settle(world, spec.scene.settle_s)
    labels = [object_pose_labels(world, body, obj.spec) for body, obj in zip(bodies, scene.objects)]
    for view in range(spec.views_per_scene):
        preset, camera = sample_view(spec.camera, rng, scene)
        frame = camera.render(world.bullet, scene.light)
        frame = dataclasses.replace(frame, rgb=scene.exposure.apply(frame.rgb))
        noise = CAMERA_PRESETS[preset].noise
        if not spec.camera.noise:
            noise = type(noise)(**{**noise.__dict__, "enabled": False})
        depth = noise.apply(frame.depth, rng)
        yield view, preset, camera, frame, depth, bodies, labels, scene


def _full_mask(world: World, camera, body: int, bodies: list[int], light) -> np.ndarray:
    """Silhouette of ``body`` alone: the others are moved far away, rendered, and put back."""
    b = world.bullet
    saved = {o: b.getBasePositionAndOrientation(o) for o in bodies if o != body}
    for o in saved:
        b.resetBasePositionAndOrientation(o, [100.0 + o, 100.0, 0.0], [0, 0, 0, 1])
    uid, _ = decode_segmentation(camera.render(b, light).seg)
    for o, (pos, orn) in saved.items():
        b.resetBasePositionAndOrientation(o, pos, orn)
    return uid == body


def make_item(spec: TabletopJob, index: int, world: World) -> dict[str, bytes]:
    """All files of scene ``index`` as ``{relative path: bytes}``."""
    files: dict[str, bytes] = {}
    cams, gts, infos, scene_labels = {}, {}, {}, {}
    for view, preset, camera, frame, depth, bodies, labels, scene in render_scene(world, spec, index):
        key = str(view)
        intr = camera.intrinsics
        cams[key] = bop.camera_entry(intr.K, camera.R, camera.t, intr.width, intr.height)
        uid, _ = decode_segmentation(frame.seg)
        valid = depth > 0
        gts[key], infos[key], objs = [], [], []
        for k, (body, lab, obj) in enumerate(zip(bodies, labels, scene.objects)):
            oid = _obj_id(obj.spec.name, k)
            R_m2w = np.asarray(lab["R_m2w"]).reshape(3, 3)
            gts[key].append(bop.gt_entry(oid, R_m2w, np.asarray(lab["position_m"]), camera.R, camera.t))
            visib = uid == body
            full = _full_mask(world, camera, body, bodies, scene.light) if spec.full_masks else None
            infos[key].append(bop.gt_info_entry(visib, valid, full))
            files[f"mask_visib/{view:06d}_{k:06d}.png"] = bop.mask_png(visib)
            if full is not None:
                files[f"mask/{view:06d}_{k:06d}.png"] = bop.mask_png(full)
            objs.append({"obj_id": oid, **lab})
        scene_labels[key] = {"camera_preset": preset, "objects": objs}
        files[f"rgb/{view:06d}.png"] = bop.rgb_png(frame.rgb)
        files[f"depth/{view:06d}.png"] = bop.depth_png(depth)
    files["scene_camera.json"] = dumps_json(cams).encode()
    files["scene_gt.json"] = dumps_json(gts).encode()
    files["scene_gt_info.json"] = dumps_json(infos).encode()
    files["scene_labels.json"] = dumps_json(scene_labels).encode()
    return files
