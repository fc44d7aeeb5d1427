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
from grasping.dataset.models import item_scene, model_files, obj_id
from grasping.dataset.spec import TabletopJob
from graspchain.io import dumps_json
from sim.camera import decode_segmentation
from sim.depth_sensor import PRESETS as CAMERA_PRESETS
from sim.scene import build_scene, object_pose_labels, sample_view, settle
from sim.world import World

__all__ = ["TabletopJob", "make_item", "render_scene", "root_files"]


def render_scene(world: World, spec: TabletopJob, index: int):
    """Build scene ``index`` of ``spec`` in ``world``; yield ``(view, preset, frame, noisy depth,
    labels, scene)`` for each view."""
    world.reconnect(seed=index)  # a fresh client per scene: flat memory over long jobs
    rng, scene = item_scene(spec, index, world.config.table)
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


def make_item(spec: TabletopJob, index: int, world: World) -> dict[str, bytes]:
    """All files of scene ``index`` as ``{relative path: bytes}``.

    The full silhouette of each instance (``mask/``, ``bbox_obj``, ``px_count_all``,
    ``visib_fract``) is drawn from its model's geometry at its ground-truth pose
    (:func:`bop.silhouette`), not rendered; the visible part is the rendered segmentation, and
    counts as silhouette too where the two differ at an edge. ``full_masks = false`` skips it."""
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
            oid = obj_id(obj.spec, index, k)
            R_m2c = camera.R @ np.asarray(lab["R_m2w"]).reshape(3, 3)
            t_m2c = camera.R @ np.asarray(lab["position_m"]) + camera.t
            gts[key].append(bop.gt_entry(oid, R_m2c, t_m2c))
            visib = uid == body
            files[f"mask_visib/{view:06d}_{k:06d}.png"] = bop.mask_png(visib)
            if spec.full_masks:
                full, box, n_all = bop.silhouette(obj.spec.convex_parts(), R_m2c, t_m2c, intr.K, intr.width,
                                                  intr.height)
                extra = visib & ~full
                full = full | extra
                infos[key].append(bop.gt_info_entry(visib, valid, full, _grow(box, visib if extra.any() else None),
                                                    n_all + int(extra.sum())))
                files[f"mask/{view:06d}_{k:06d}.png"] = bop.mask_png(full)
            else:
                infos[key].append(bop.gt_info_entry(visib, valid))
            objs.append({"obj_id": oid, **lab})
        scene_labels[key] = {"camera_preset": preset, "objects": objs}
        files[f"rgb/{view:06d}.png"] = bop.rgb_png(frame.rgb)
        files[f"depth/{view:06d}.png"] = bop.depth_png(depth)
    files["scene_camera.json"] = dumps_json(cams).encode()
    files["scene_gt.json"] = dumps_json(gts).encode()
    files["scene_gt_info.json"] = dumps_json(infos).encode()
    files["scene_labels.json"] = dumps_json(scene_labels).encode()
    return files


def _grow(box: list[int], mask: np.ndarray | None) -> list[int]:
    """``box`` [x, y, w, h] grown to cover ``mask`` too (unchanged without one)."""
    other = bop.bbox(mask) if mask is not None else [-1, -1, 0, 0]
    if other[2] == 0:
        return box
    if box[2] == 0:
        return other
    x0, y0 = min(box[0], other[0]), min(box[1], other[1])
    x1, y1 = max(box[0] + box[2], other[0] + other[2]), max(box[1] + box[3], other[1] + other[3])
    return [x0, y0, x1 - x0, y1 - y0]


def root_files(spec: TabletopJob) -> dict[str, bytes]:
    """The dataset root's files: ``camera.json`` (the first camera preset of the spec; each
    view's own camera is in its scene's ``scene_camera.json``, which is authoritative) and the
    models (:func:`grasping.dataset.models.model_files`)."""
    intr = CAMERA_PRESETS[spec.camera.presets[0]].intrinsics
    return {"camera.json": dumps_json(bop.root_camera(intr.K, intr.width, intr.height)).encode(),
            **model_files(spec)}
