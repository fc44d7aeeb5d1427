"""Foundation benchmark: dataset throughput, render time, depth-noise model check, settle test.

    python bench/foundation.py [--scenes 60] [--json]

- scenes per second for the first ``--scenes`` scenes of ``datasets/tabletop.toml`` at 1 and 2
  worker processes (the bytes of the two runs are compared: they must be identical);
- the cost of one such scene against a reference written with pybullet alone, scene by scene in
  the same process, alternating which goes first (the same scene count): ours is what a
  1-worker job does per scene (``make_files``, then the item handed to the job's
  ``ItemWriter``); the reference builds the scene's objects as plain boxes and cylinders
  (``createCollisionShape``/``createMultiBody``, no textures) on the same table and floor in a
  reused client (``resetSimulation``), steps 1 s at 240 Hz, renders one 640x480 frame from the
  same camera pose and writes an RGB and a 16-bit depth PNG with ``cv2.imwrite``;
- TinyRenderer time per 640x480 frame (RGB + depth + segmentation, median of 20);
- depth noise: a camera looking straight down at the table from 0.5, 1.0 and 1.5 m; the
  standard deviation of the noisy depth about the noise-free depth, against the model's
  ``sqrt(sigma(z)^2 + q^2/12)``;
- settle: every preset dropped from 5 mm onto the table; the largest residual linear and
  angular speed after 2 s, the largest penetration and tilt.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import sys
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np
import pybullet as p
from pybullet_utils.bullet_client import BulletClient

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from grasping.dataset.runner import ItemWriter, content_hash, make_context, make_files, run_job  # noqa: E402
from grasping.dataset.spec import load_job  # noqa: E402
from sim import quiet_fds  # noqa: E402
from sim.camera import Camera, look_at  # noqa: E402
from sim.depth_sensor import PRESETS as CAMERAS  # noqa: E402
from sim.objects import PRESETS  # noqa: E402
from sim.objects.base import base_pose, up_axis  # noqa: E402
from sim.scene import sample_scene, sample_view  # noqa: E402
from sim.world import TableConfig, World  # noqa: E402


def _tabletop(n_scenes: int):
    return dataclasses.replace(load_job(ROOT / "datasets" / "tabletop.toml"), scenes=n_scenes)


def bench_dataset(n_scenes: int) -> dict:
    spec = _tabletop(n_scenes)
    out = {}
    hashes = {}
    with tempfile.TemporaryDirectory() as tmp:
        for workers in (1, 2):
            res = run_job(spec, Path(tmp) / f"w{workers}", workers=workers, progress=False)
            out[f"scenes_per_s_{workers}_workers"] = round(res.made / res.seconds, 3)
            hashes[workers] = res.content_sha256
        # the side-by-side pass writes items only: compare the items' hash (root files aside)
        out.update(bench_reference(spec, Path(tmp) / "side-by-side", content_hash(Path(tmp) / "w1" / spec.split,
                                                                                  spec.scenes)))
    out["scenes"] = n_scenes
    out["identical_bytes_1_vs_2_workers"] = hashes[1] == hashes[2]
    out["speedup_2_workers"] = round(out["scenes_per_s_2_workers"] / out["scenes_per_s_1_workers"], 3)
    return out


def reference_inputs(spec, index: int) -> dict:
    """What the pybullet-only reference needs for scene ``index`` of ``spec``, drawn as the job
    draws it (outside the timing): each object as a box ``(x, y, z)`` or a cylinder ``(radius,
    height)`` (bottles: their largest radius; cans and cups: their mean radius), with its mass,
    position, yaw and colour; the camera's eye, target and up vector (world, m) and vertical
    field of view (degrees); the scene's light (direction, colour, coefficients, shadows on or
    off), so the reference renders what the job renders."""
    rng = np.random.default_rng([spec.seed, index])
    scene = sample_scene(spec.scene, rng, TableConfig(), spec.light)
    objects = []
    for obj in scene.objects:
        s = obj.spec
        if s.family in ("box", "sheet"):
            shape = ("box", tuple(s.size_m))
        elif s.family == "bottle":
            shape = ("cylinder", (s.max_radius(), s.height_m))
        else:
            shape = ("cylinder", ((s.bottom_radius_m + s.top_radius_m) / 2, s.height_m))
        objects.append((*shape, s.mass_kg, obj.position, obj.yaw, obj.rgba))
    _, camera = sample_view(spec.camera, rng, scene)
    eye = camera.position
    intr = camera.intrinsics
    light = scene.light
    return {"objects": objects, "eye": eye.tolist(), "target": (eye + camera.R[2]).tolist(),
            "up": (-camera.R[1]).tolist(), "fov_deg": float(np.degrees(2 * np.arctan(intr.height / (2 * intr.fy)))),
            "size": (intr.width, intr.height),
            "light": {"lightDirection": list(light.direction), "lightColor": list(light.color),
                      "lightAmbientCoeff": light.ambient, "lightDiffuseCoeff": light.diffuse,
                      "lightSpecularCoeff": light.specular, "shadow": int(light.shadow)}}


def reference_scene(b: BulletClient, inputs: dict, out: Path) -> None:
    """Build, settle (1 s at 240 Hz), render and write one scene with pybullet alone."""
    b.resetSimulation()
    b.setGravity(0, 0, -9.81)
    table_and_floor = (([0.6, 0.4, 0.02], -0.02, [0.6, 0.5, 0.4, 1]), ([4.0, 4.0, 0.01], -0.76, [0.35, 0.35, 0.38, 1]))
    for half, z, rgba in table_and_floor:
        b.createMultiBody(0, b.createCollisionShape(p.GEOM_BOX, halfExtents=half),
                          b.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=rgba), basePosition=[0, 0, z])
    for kind, size, mass, (x, y, _), yaw, rgba in inputs["objects"]:
        if kind == "box":
            half = [v / 2 for v in size]
            col = b.createCollisionShape(p.GEOM_BOX, halfExtents=half)
            vis = b.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=rgba)
            z = half[2]
        else:
            radius, height = size
            col = b.createCollisionShape(p.GEOM_CYLINDER, radius=radius, height=height)
            vis = b.createVisualShape(p.GEOM_CYLINDER, radius=radius, length=height, rgbaColor=rgba)
            z = height / 2
        b.createMultiBody(mass, col, vis, basePosition=[x, y, z + 0.0005],
                          baseOrientation=b.getQuaternionFromEuler([0, 0, yaw]))
    for _ in range(240):
        b.stepSimulation()
    width, height = inputs["size"]
    near, far = 0.05, 6.0
    _, _, rgba, depth, _ = b.getCameraImage(
        width, height, viewMatrix=b.computeViewMatrix(inputs["eye"], inputs["target"], inputs["up"]),
        projectionMatrix=b.computeProjectionMatrixFOV(inputs["fov_deg"], width / height, near, far),
        renderer=p.ER_TINY_RENDERER, **inputs["light"])
    d = np.asarray(depth, dtype=np.float64).reshape(height, width)
    z = far * near / (far - (far - near) * d)
    cv2.imwrite(str(out / "rgb.png"), np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[:, :, 2::-1])
    cv2.imwrite(str(out / "depth.png"), np.where(d < 1, np.round(z * 10000), 0).astype(np.uint16))


def bench_reference(spec, tmp: Path, job_sha256: str) -> dict:
    """Scene by scene, alternating which goes first: the job's own item (``make_files``, then
    handed to the job's :class:`ItemWriter`, including any wait for the item before it and,
    at the end, for the last one) against :func:`reference_scene` on the same scene; seconds
    per scene."""
    inputs = [reference_inputs(spec, i) for i in range(spec.scenes)]
    split, ref_dir = tmp / "train", tmp / "reference"
    split.mkdir(parents=True)
    ctx = make_context(spec)
    with quiet_fds(1):
        b = BulletClient(connection_mode=p.DIRECT)
    ours, ref = [], []
    load_start = os.getloadavg()
    with ItemWriter(split) as writer:
        def run_ours(i):
            t0 = time.perf_counter()
            writer.put(i, make_files(ctx, (spec, i)))
            ours.append(time.perf_counter() - t0)

        def run_ref(i):
            out = ref_dir / f"{i:06d}"
            out.mkdir(parents=True)
            t0 = time.perf_counter()
            reference_scene(b, inputs[i], out)
            ref.append(time.perf_counter() - t0)

        for i in range(spec.scenes):
            for run in ((run_ours, run_ref) if i % 2 == 0 else (run_ref, run_ours)):
                run(i)
        t0 = time.perf_counter()
        writer.wait()
        ours[-1] += time.perf_counter() - t0
    b.disconnect()
    ctx.close()
    ours_s, ref_s = float(np.mean(ours)), float(np.mean(ref))
    return {"scene_s_ours": round(ours_s, 4), "scene_s_reference": round(ref_s, 4),
            "scene_cost_ratio": round(ours_s / ref_s, 3),
            "identical_bytes_side_by_side_vs_job": content_hash(split, spec.scenes) == job_sha256,
            "load_average_side_by_side": [[round(v, 2) for v in load_start], [round(v, 2) for v in os.getloadavg()]]}


def bench_render() -> dict:
    world = World()
    for name in ("bottle-a", "cola-can", "ptp-sheet"):
        PRESETS[name].build(world.bullet, [np.random.default_rng(len(name)).uniform(-0.1, 0.1), 0.05, 0.0005])
    intr = CAMERAS["realsense-d435"].intrinsics
    R, t = look_at([0.0, -0.6, 0.5], [0, 0, 0])
    cam = Camera(intr, R, t)
    times = []
    for _ in range(20):
        t0 = time.perf_counter()
        cam.render(world.bullet)
        times.append(time.perf_counter() - t0)
    world.close()
    return {"render_ms_640x480_median": round(1000 * float(np.median(times)), 1)}


def bench_depth_noise() -> dict:
    world = World()
    rows = []
    for preset in ("orbbec-astra", "realsense-d435"):
        model = CAMERAS[preset]
        for z in (0.5, 1.0, 1.5):
            R, t = look_at([0.0, 0.0, z], [0.0, 0.0, 0.0], up=(0.0, 1.0, 0.0))
            frame = Camera(model.intrinsics, R, t, near=0.05, far=3.0).render(world.bullet)
            clean = frame.depth.astype(float)
            noisy = model.noise.apply(frame.depth, np.random.default_rng(0)).astype(float)
            ok = (np.abs(clean - z) < 0.05) & (noisy > 0)  # the table top only (not the floor around it)
            measured = float(np.std(noisy[ok] - clean[ok]))
            rows.append({"camera": preset, "distance_m": z, "measured_std_mm": round(1000 * measured, 3),
                         "model_std_mm": round(1000 * float(model.noise.expected_std(z)), 3),
                         "missing_fraction": round(float(1 - ok.sum() / (np.abs(clean - z) < 0.05).sum()), 4)})
    world.close()
    return {"depth_noise": rows}


def bench_settle() -> dict:
    world = World()
    rows = []
    for name, spec in sorted(PRESETS.items()):
        world.reset(0)
        body = spec.build(world.bullet, [0, 0, 0.005], yaw=0.3)
        world.run(2.0)
        lin, ang = world.bullet.getBaseVelocity(body)
        pos, _ = base_pose(world.bullet, body)
        tilt = float(np.degrees(np.arccos(np.clip(up_axis(world.bullet, body)[2], -1, 1))))
        rows.append({"object": name, "speed_mps": float(np.linalg.norm(lin)), "spin_radps": float(np.linalg.norm(ang)),
                     "penetration_mm": round(max(0.0, -pos[2]) * 1000, 4), "tilt_deg": round(tilt, 4)})
    world.close()
    worst = max(rows, key=lambda r: r["speed_mps"])
    return {"settle": rows, "settle_max_speed_mps": worst["speed_mps"], "settle_worst_object": worst["object"],
            "settle_max_spin_radps": max(r["spin_radps"] for r in rows),
            "settle_max_penetration_mm": max(r["penetration_mm"] for r in rows),
            "settle_max_tilt_deg": max(r["tilt_deg"] for r in rows)}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=60, help="scenes of tabletop.toml to time (default 60)")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    figures = {"load_average_at_start": [round(v, 2) for v in os.getloadavg()], "cpus": os.cpu_count()}
    for part in (bench_render, bench_depth_noise, bench_settle, lambda: bench_dataset(args.scenes)):
        figures.update(part())
    figures["load_average_at_end"] = [round(v, 2) for v in os.getloadavg()]
    if args.json:
        print(json.dumps(figures, sort_keys=True))
        return 0
    print(f"render 640x480: {figures['render_ms_640x480_median']} ms (median)")
    print(f"dataset ({figures['scenes']} scenes of tabletop.toml): {figures['scenes_per_s_1_workers']} scenes/s at "
          f"1 worker, {figures['scenes_per_s_2_workers']} at 2 (x{figures['speedup_2_workers']}); identical bytes: "
          f"{figures['identical_bytes_1_vs_2_workers']}")
    print(f"one scene, side by side: ours {1000 * figures['scene_s_ours']:.1f} ms, pybullet-only reference "
          f"{1000 * figures['scene_s_reference']:.1f} ms: x{figures['scene_cost_ratio']} (identical bytes to the job: "
          f"{figures['identical_bytes_side_by_side_vs_job']}; load average {figures['load_average_side_by_side']} "
          f"on {figures['cpus']} CPUs)")
    print("depth noise (std about the noise-free depth):")
    for r in figures["depth_noise"]:
        print(f"  {r['camera']:15s} {r['distance_m']:.1f} m: measured {r['measured_std_mm']:.3f} mm, "
              f"model {r['model_std_mm']:.3f} mm, missing {100 * r['missing_fraction']:.2f} %")
    print(f"settle (2 s after a 5 mm drop, {len(figures['settle'])} presets): max speed "
          f"{figures['settle_max_speed_mps']:.2e} m/s ({figures['settle_worst_object']}), max spin "
          f"{figures['settle_max_spin_radps']:.2e} rad/s, max penetration {figures['settle_max_penetration_mm']} mm, "
          f"max tilt {figures['settle_max_tilt_deg']} deg")
    return 0


if __name__ == "__main__":
    sys.exit(main())
