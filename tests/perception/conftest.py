"""Rendered RGBD inputs for the perception tests (tests may use ``sim``; the package may not).

``render_scene(objects, ...)`` builds objects in a fresh World, exactly on the table (no
settling), renders one view with the chosen camera preset and its depth noise, and returns the
images, the camera and the ground-truth labels of :func:`sim.scene.object_pose_labels`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest


@dataclass
class Rendered:
    rgb: np.ndarray  # (H, W, 3) uint8
    depth: np.ndarray  # (H, W) float32 metres, 0 = no reading (quantised to the PNG's 0.1 mm)
    K: np.ndarray
    R: np.ndarray
    t: np.ndarray
    labels: list
    visible: list  # (H, W) bool per object

    def write(self, folder: Path) -> dict:
        """Write RGB.png, DEPTH.png and CAMERA.json (BOP keys) into ``folder``; their paths."""
        import json

        from grasping.dataset import bop

        folder.mkdir(parents=True, exist_ok=True)
        paths = {"rgb": folder / "rgb.png", "depth": folder / "depth.png", "camera": folder / "camera.json"}
        paths["rgb"].write_bytes(bop.rgb_png(self.rgb))
        paths["depth"].write_bytes(bop.depth_png(self.depth))
        h, w = self.depth.shape
        paths["camera"].write_text(json.dumps(bop.camera_entry(self.K, self.R, self.t, w, h)))
        return paths


def render_scene(objects, distance=0.8, elevation_deg=50.0, azimuth_deg=10.0, target=(0.0, 0.0, 0.0),
                 preset="realsense-d435", noise=True, seed=0, table_rgba=(0.62, 0.5, 0.38, 1.0),
                 R=None, t=None, light=None) -> Rendered:
    """``objects``: list of ``(spec, (x, y), yaw, rgba)``; a camera on an orbit about ``target``
    unless ``R``, ``t`` are given; ``light`` a :class:`sim.camera.Light` (default: the shadowless
    default light)."""
    from grasping.dataset import bop
    from sim.camera import Camera, Light, decode_segmentation, orbit_pose
    from sim.depth_sensor import PRESETS
    from sim.scene import object_pose_labels
    from sim.world import World

    cam_preset = PRESETS[preset]
    with World(seed=seed) as world:
        b = world.bullet
        b.changeVisualShape(world.table_id, -1, rgbaColor=list(table_rgba))
        bodies = [spec.build(b, [x, y, 0.0], yaw, rgba) for spec, (x, y), yaw, rgba in objects]
        labels = [object_pose_labels(world, body, spec) for body, (spec, *_rest) in zip(bodies, objects)]
        if R is None:
            R, t = orbit_pose(np.asarray(target), distance, np.radians(elevation_deg), np.radians(azimuth_deg))
        camera = Camera(cam_preset.intrinsics, np.asarray(R), np.asarray(t))
        frame = camera.render(b, light or Light())
        uid, _ = decode_segmentation(frame.seg)
        noise_model = cam_preset.noise
        if not noise:
            noise_model = type(noise_model)(**{**noise_model.__dict__, "enabled": False})
        depth = noise_model.apply(frame.depth, np.random.default_rng(seed))
    # as stored in a 16-bit PNG with 0.1 mm steps
    units = np.round(depth.astype(np.float64) * 1000.0 / bop.DEPTH_SCALE)
    depth = (np.where((units > 0) & (units <= 65535), units, 0) * bop.DEPTH_SCALE / 1000.0).astype(np.float32)
    return Rendered(frame.rgb, depth, camera.intrinsics.K, camera.R, camera.t, labels,
                    [uid == body for body in bodies])


@pytest.fixture(scope="session")
def render():
    return render_scene


def perceived_bottle(grasp_radius_m: float = 0.03, grasp_height_m: float = 0.1, height_m: float = 0.21,
                     **fields):
    """A :class:`perception.observations.Bottle` as perception would report it (for the chain's
    and the policy's tests): upright at the origin, a straight 5 mm profile."""
    from perception.observations import Bottle

    values = dict(id=0, score=1.0, position_m=(0.0, 0.0, 0.0), axis=(0.0, 0.0, 1.0), height_m=height_m,
                  max_radius_m=max(grasp_radius_m, 0.03), grasp_radius_m=grasp_radius_m, grasp_height_m=grasp_height_m,
                  radius_profile_m=((0.005, grasp_radius_m), (0.01, grasp_radius_m)))
    return Bottle(**{**values, **fields})
