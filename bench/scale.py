"""Scale benchmark: dataset throughput per backend, demo and infer costs, cluster projections.

    python bench/scale.py [--scenes 30] [--parts dataset,demo,infer,pour] [--json]

- scenes per second for the first ``--scenes`` scenes of ``datasets/tabletop.toml`` with the
  local backend at 1 and 2 worker processes and on a local Ray instance with 2 CPUs (the content
  hashes must agree), and Ray's overhead against the process pool;
- ``graspchain demo`` wall time and peak memory (a child process, ``ru_maxrss``);
- ``graspchain infer`` whole-process time and in-process latency on the demo's image;
- ``infer``: the whole ``graspchain infer`` process on the demo's image against a bare
  ``python -c "import numpy, cv2"`` start, alternated in one run (medians of ``--starts`` each)
  and their ratio;
- a projection, from the measured per-task costs, of a 100,000-scene dataset and of the seed 001
  protocol (80 BO trials + 25 validation trials per bottle) over 20 bottles on N machines of
  this size (2 cores each).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from grasping.dataset.runner import run_job  # noqa: E402
from grasping.dataset.spec import load_job  # noqa: E402

CLI = [sys.executable, "-m", "grasping.cli.main"]
PARTS = ("dataset", "demo", "infer", "pour")


def dataset_throughput(n: int) -> dict:
    spec = dataclasses.replace(load_job(ROOT / "datasets" / "tabletop.toml"), scenes=n)
    out, hashes = {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, kwargs in (("local_1", dict(workers=1)), ("local_2", dict(workers=2)),
                             ("ray_2", dict(workers=2, backend="ray"))):
            try:
                res = run_job(spec, Path(tmp) / name, progress=False, **kwargs)
            except Exception as exc:  # Ray missing: report, do not fail the whole benchmark
                out[f"scenes_per_s_{name}"] = None
                out[f"error_{name}"] = str(exc)
                continue
            out[f"scenes_per_s_{name}"] = round(res.made / res.seconds, 3)
            out[f"seconds_{name}"] = round(res.seconds, 2)
            hashes[name] = res.content_sha256
    try:
        import ray

        ray.shutdown()
    except ImportError:
        pass
    out["scenes"] = n
    out["identical_bytes_all_backends"] = len(set(hashes.values())) == 1
    if out.get("scenes_per_s_ray_2") and out.get("scenes_per_s_local_2"):
        out["ray_overhead_vs_pool"] = round(out["scenes_per_s_local_2"] / out["scenes_per_s_ray_2"], 3)
    return out


def _timed(cmd: list[str], env: dict | None = None) -> tuple[float, int, subprocess.CompletedProcess]:
    t0 = time.perf_counter()
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, env=env)
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return time.perf_counter() - t0, max(peak, before), proc


def demo_and_infer() -> dict:
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        seconds, peak_kb, proc = _timed(CLI + ["demo", "--out", tmp, "--json"])
        out["demo_seconds"] = round(seconds, 2)
        out["demo_peak_mb"] = round(peak_kb / 1024, 1)
        out["demo_ok"] = proc.returncode == 0
        if (Path(tmp) / "camera.json").exists():
            seconds, _, proc = _timed(CLI + ["infer", "--rgb", f"{tmp}/rgb.png", "--depth", f"{tmp}/depth.png",
                                             "--camera", f"{tmp}/camera.json"])
            out["infer_process_seconds"] = round(seconds, 2)
            out.update(_infer_in_process(Path(tmp)))
    return out


def _infer_in_process(folder: Path) -> dict:
    import numpy as np

    from grasping.chain import infer_json
    from perception import io as pio
    from perception.pipeline import analyse

    rgb = pio.read_rgb(folder / "rgb.png")
    cam = pio.read_camera(folder / "camera.json")
    depth = pio.depth_to_metres(pio.read_depth(folder / "depth.png", (rgb.shape[1], rgb.shape[0])), cam.depth_scale)
    perceive, plans = [], []
    for _ in range(5):
        t0 = time.perf_counter()
        analysis = analyse(rgb, depth, cam.K, cam.R, cam.t)
        t1 = time.perf_counter()
        infer_json(analysis.frame, analysis.objects)
        perceive.append(t1 - t0)
        plans.append(time.perf_counter() - t1)
    return {"infer_perception_ms_median": round(1000 * float(np.median(perceive)), 1),
            "infer_plans_ms_median": round(1000 * float(np.median(plans)), 1)}


def infer_start(starts: int) -> dict:
    """Wall time of whole ``graspchain infer`` processes on the demo scene's image and of bare
    ``python -c "import numpy, cv2"`` starts, alternated (so both see the same machine load);
    medians over ``starts`` runs each and the ratio of the medians.

    Both run with byte-code caching on, as after ``pip install`` (which compiles a wheel's
    modules; numpy's and cv2's byte code is in site-packages already): ``PYTHONDONTWRITEBYTECODE``
    is dropped from their environment and a warm-up run of each writes ``__pycache__``. With it set
    and no cache, every process compiles graspchain's ~45 modules again (about 50 ms more)."""
    import numpy as np

    from grasping.demo import DEFAULT_SEED, render_demo_scene, write_rgbd

    rendered = render_demo_scene(DEFAULT_SEED)
    rendered.world.close()
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    infer, bare = [], []
    with tempfile.TemporaryDirectory() as tmp:
        paths = write_rgbd(Path(tmp), rendered.rgb, rendered.depth, rendered.camera)
        cmd = CLI + ["infer", "--rgb", str(paths["rgb"]), "--depth", str(paths["depth"]), "--camera",
                     str(paths["camera"])]
        bare_cmd = [sys.executable, "-c", "import numpy, cv2"]
        _timed(bare_cmd, env), _timed(cmd, env)  # warm-up: page cache and __pycache__
        for _ in range(starts):
            seconds, _, _ = _timed(bare_cmd, env)
            bare.append(seconds)
            seconds, _, proc = _timed(cmd, env)
            if proc.returncode != 0:
                raise SystemExit(f"graspchain infer failed: {proc.stderr.strip()}")
            infer.append(seconds)
    return {"infer_start_runs": starts, "infer_process_seconds_median": round(float(np.median(infer)), 3),
            "bare_numpy_cv2_seconds_median": round(float(np.median(bare)), 3),
            "infer_over_bare_start": round(float(np.median(infer) / np.median(bare)), 2)}


def pour_trial_seconds(n: int = 2) -> dict:
    """Wall time of one seed-001 episode (scene, render, perception, physics trial) in process,
    with the global model's validated theta for bottle D: the whole task runs (the longest
    episodes; an early failure costs about a second of simulation)."""
    from grasping.pour.episodes import Episode, run_episode

    times, stages = [], []
    for seed in range(n):
        t0 = time.perf_counter()
        rec = run_episode(Episode("bottle-d", (0.0, 0.0), seed=seed, theta=(2.0, 5.5, 3.9, -0.01)))
        times.append(time.perf_counter() - t0)
        stages.append(rec["stage"])
    return {"pour_episode_seconds_mean": round(sum(times) / n, 2), "pour_episodes_timed": n,
            "pour_episode_stages": stages}


def projection(scenes_per_s_per_machine: float | None, trial_seconds: float | None) -> dict:
    rows = []
    for machines in (1, 10, 100):
        row = {"machines": machines}
        if scenes_per_s_per_machine:
            row["dataset_100k_hours"] = round(100_000 / (scenes_per_s_per_machine * machines) / 3600, 2)
        if trial_seconds:
            # 20 bottles x (80 BO trials, sequential per bottle) + 20 x 25 validation trials (parallel)
            per_bottle_bo = 80 * trial_seconds
            waves = -(-20 // (2 * machines))  # 2 optimisers per machine (one per core)
            validation = 20 * 25 * trial_seconds / (2 * machines)
            row["seed001_protocol_20_bottles_hours"] = round((waves * per_bottle_bo + validation) / 3600, 2)
        rows.append(row)
    return {"projection": rows}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=40)
    parser.add_argument("--trial-seconds", type=float, default=None,
                        help="measured seconds per pour trial (from bench/bottle.py) for the projection")
    parser.add_argument("--starts", type=int, default=7, help="runs of each process in the infer part")
    parser.add_argument("--parts", default=",".join(PARTS), help=f"comma-separated subset of {', '.join(PARTS)}")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    import os

    parts = [p for p in args.parts.split(",") if p]
    unknown = sorted(set(parts) - set(PARTS))
    if unknown:
        parser.error(f"--parts: expected a subset of {', '.join(PARTS)}, got {', '.join(unknown)}")
    figures = {"load_average_at_start": [round(v, 2) for v in os.getloadavg()], "cpus": os.cpu_count()}
    if "dataset" in parts:
        figures.update(dataset_throughput(args.scenes))
    if "demo" in parts:
        figures.update(demo_and_infer())
    if "infer" in parts:
        figures.update(infer_start(args.starts))
    if "pour" in parts and args.trial_seconds is None:
        figures.update(pour_trial_seconds())
    trial = args.trial_seconds or figures.get("pour_episode_seconds_mean")
    if "dataset" in parts or "pour" in parts:
        figures.update(projection(figures.get("scenes_per_s_local_2"), trial))
    figures["load_average_at_end"] = [round(v, 2) for v in os.getloadavg()]
    if args.json:
        print(json.dumps(figures, sort_keys=True))
    else:
        for key, value in figures.items():
            print(f"{key}: {value}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
