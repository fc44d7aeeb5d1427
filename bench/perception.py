"""Perception benchmark: ours against the naive mask-and-depth baseline, on a held-out set.

    python bench/perception.py [--data /work/data/perception-bench] [--limit N] [--process-runs 5]
                               [--plots docs/img] [--json]
    python bench/perception.py --sets none=/work/data/perception-bench \
        shadows=/work/data/perception-bench-shadows lowsun=/work/data/perception-bench-lowsun [--json]

The data is a ``tabletop`` dataset made from ``datasets/perception-bench.toml`` (full masks on)
with ``graspchain dataset generate``. ``--sets NAME=FOLDER ...`` scores several sets, one per
light condition (``datasets/perception-bench.toml``: the shadowless light of the datasets before
issue 22; ``-shadows``: the default randomised light with shadows in every scene; ``-lowsun``: a
low, dim, tinted, specular sun), and adds a ``conditions`` summary (precision, recall, grasp-radius
error, latency per set) beside each set's full result. Per scene, ``perception.pipeline.analyse`` runs on the RGB
image, the noisy depth and the camera (the extrinsics included); the ground truth
(``scene_labels.json``, ``mask_visib``, ``mask``, ``scene_gt_info.json``) is read only here.

Matching: a detection matches the ground-truth object whose visible mask it overlaps with the
highest IoU, if that IoU is at least 0.5 (greedy, best pairs first). Objects under half visible
(``visib_fract`` < 0.5) or under 100 visible pixels are *ignored*: not counted for recall, and a
detection on one is neither a true nor a false positive. Errors are reported over the matched
objects, and separately for the unoccluded ones (``visib_fract`` >= 0.9 and not cut by the
image border).

Baseline (seed 001's Mask R-CNN + depth recipe, on our own masks, so only the geometry differs):
radius = mask width in pixels x median mask depth / fx / 2 per image row (max radius the widest
row, grasp radius the narrowest row of the 10–70 % band of the mask's rows), height = height of
the mask's top pixel above the table plane (its ray at the median reading of the mask's top 5
rows), position = the mask's median 3-D point dropped onto
the plane; for sheets the principal axes of the mask's 3-D points (yaw) and their extents (size).

Latency: in-process time of ``analyse`` per image (PNG decoding excluded), wall and CPU time
(``time.process_time``: on a shared machine the wall time includes waiting for a core; the
share of a core the process gets is measured with a busy loop before and after), and the wall
time of whole ``graspchain infer --scene`` processes (interpreter start and imports included).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

import cv2
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from perception import io as pio  # noqa: E402
from perception.pipeline import analyse  # noqa: E402

IOU_MATCH = 0.5
MIN_VISIB = 0.5
MIN_PIXELS = 100


def load_scene(d: Path):
    cam = pio.read_scene_camera(d / "scene_camera.json", 0)
    rgb = pio.read_rgb(d / "rgb" / "000000.png")
    depth = pio.read_depth(d / "depth" / "000000.png", (rgb.shape[1], rgb.shape[0]))
    labels = json.loads((d / "scene_labels.json").read_text())["0"]
    info = json.loads((d / "scene_gt_info.json").read_text())["0"]
    visib, full = [], []
    for k in range(len(labels["objects"])):
        visib.append(cv2.imread(str(d / "mask_visib" / f"000000_{k:06d}.png"), cv2.IMREAD_GRAYSCALE) > 0)
        fp = d / "mask" / f"000000_{k:06d}.png"
        full.append(cv2.imread(str(fp), cv2.IMREAD_GRAYSCALE) > 0 if fp.exists() else visib[-1])
    return cam, rgb, depth, labels, info, visib, full


def match(det_masks: list[np.ndarray], gt_masks: list[np.ndarray]) -> list[tuple[int, int, float]]:
    """Greedy one-to-one matches ``(det, gt, iou)`` by decreasing IoU, IoU >= ``IOU_MATCH``."""
    pairs = []
    for i, dm in enumerate(det_masks):
        for j, gm in enumerate(gt_masks):
            inter = np.count_nonzero(dm & gm)
            if inter:
                pairs.append((inter / np.count_nonzero(dm | gm), i, j))
    pairs.sort(reverse=True)
    used_d, used_g, out = set(), set(), []
    for iou, i, j in pairs:
        if iou >= IOU_MATCH and i not in used_d and j not in used_g:
            used_d.add(i)
            used_g.add(j)
            out.append((i, j, iou))
    return out


def overlaps(dm: np.ndarray, gm: np.ndarray) -> float:
    return np.count_nonzero(dm & gm) / max(np.count_nonzero(dm), 1)


# -- the naive baseline ------------------------------------------------------------------------
def baseline_bottle(mask: np.ndarray, depth_m: np.ndarray, an) -> dict:
    fx = an.K[0, 0]
    z = float(np.median(depth_m[mask & (depth_m > 0)]))
    rows = np.nonzero(mask.any(axis=1))[0]
    widths = np.array([np.ptp(np.nonzero(mask[r])[0]) + 1 for r in rows], dtype=float)
    radii = widths * z / fx / 2
    top_row, bottom_row = rows.min(), rows.max()
    band = (rows >= bottom_row - 0.7 * (bottom_row - top_row)) & (rows <= bottom_row - 0.1 * (bottom_row - top_row))
    v, u = np.nonzero(mask)
    top = np.argmin(v)
    # the top pixel's ray at the median reading of the mask's top 5 rows (the top pixel's own
    # reading is often missing or from the background behind the rim)
    top_rows = mask & (np.arange(mask.shape[0])[:, None] < v[top] + 5) & (depth_m > 0)
    z_top = float(np.median(depth_m[top_rows])) if top_rows.any() else z
    pts = _points(an, np.array([u[top]]), np.array([v[top]]), np.full_like(depth_m, z_top))
    height = float(an.plane.height(pts)[0])
    sel = mask & (depth_m > 0)
    vv, uu = np.nonzero(sel)
    P = _points(an, uu, vv, depth_m)
    base = np.median(P, axis=0)
    base = base - an.plane.height(base[None])[0] * an.plane.normal
    return {"max_radius_m": float(radii.max()), "grasp_radius_m": float(radii[band].min()) if band.any() else
            float(radii.min()), "height_m": height, "position_m": base.tolist()}


def baseline_sheet(mask: np.ndarray, depth_m: np.ndarray, an) -> dict:
    sel = mask & (depth_m > 0)
    vv, uu = np.nonzero(sel)
    P = _points(an, uu, vv, depth_m)
    T = an.table.to_table(P)[:, :2]
    c = T.mean(axis=0)
    w, vec = np.linalg.eigh(np.cov((T - c).T))
    d = vec[:, 1]
    proj = (T - c) @ vec
    ext = proj.max(axis=0) - proj.min(axis=0)
    yaw = float(np.arctan2(d[1], d[0]))
    if an.R is not None:  # world yaw, as the pipeline reports it; else about the table normal
        dw = an.table.direction_from_table([np.cos(yaw), np.sin(yaw), 0])
        yaw = float(np.arctan2(dw[1], dw[0]))
    yaw = (yaw + np.pi / 2) % np.pi - np.pi / 2
    centre = an.table.from_table([*c, 0.0])
    return {"center_m": centre.tolist(), "yaw_rad": yaw, "size_m": [float(ext[1]), float(ext[0])]}


def _points(an, u, v, depth_m):
    Kinv = np.linalg.inv(an.K)
    z = depth_m[v, u]
    pc = (np.c_[u, v, np.ones_like(u)] @ Kinv.T) * z[:, None]
    if an.R is None:
        return pc
    return (pc - an.t) @ an.R


# -- metrics -----------------------------------------------------------------------------------
def _stats(values) -> dict:
    a = np.asarray(values, dtype=float)
    if len(a) == 0:
        return {"n": 0}
    return {"n": int(len(a)), "median": round(float(np.median(a)), 4), "p90": round(float(np.quantile(a, 0.9)), 4),
            "mean": round(float(a.mean()), 4)}


def _yaw_err_deg(a: float, b: float) -> float:
    d = (a - b + np.pi / 2) % np.pi - np.pi / 2
    return abs(np.degrees(d))


def to_world(data: dict, an, R: np.ndarray, t: np.ndarray) -> dict:
    """A camera-frame detection in world coordinates, with the true extrinsics (for scoring
    the path without extrinsics only)."""
    out = dict(data)
    for key in ("position_m", "center_m"):
        if key in out:
            out[key] = (R.T @ (np.asarray(out[key]) - t)).tolist()
    if "axis" in out:
        out["axis"] = (R.T @ np.asarray(out["axis"])).tolist()
    if "yaw_rad" in out:
        d = R.T @ an.table.direction_from_table([np.cos(out["yaw_rad"]), np.sin(out["yaw_rad"]), 0.0])
        out["yaw_rad"] = (float(np.arctan2(d[1], d[0])) + np.pi / 2) % np.pi - np.pi / 2
    return out


def evaluate(data: Path, limit: int | None, progress: bool, extrinsics: bool = True) -> tuple[dict, dict]:
    scenes = sorted(p for p in data.glob("*/*") if (p / "scene_labels.json").exists())
    if limit:
        scenes = scenes[:limit]
    if not scenes:
        raise SystemExit(f"no scenes under {data} (generate datasets/perception-bench.toml first)")
    counts = {"gt": 0, "ignored_gt": 0, "detections": 0, "ignored_det": 0, "tp": 0, "cls_ok": 0, "cls_n": 0}
    conf = {}
    errs = {k: {"ours": [], "baseline": []} for k in (
        "max_radius_mm", "grasp_radius_mm", "grasp_height_mm", "height_mm", "position_mm", "sheet_center_mm",
        "sheet_yaw_deg", "sheet_length_mm", "sheet_width_mm")}
    clear = {k: [] for k in ("max_radius_mm", "grasp_radius_mm", "height_mm", "position_mm", "sheet_center_mm",
                             "sheet_yaw_deg")}
    thick = {"flagged": 0, "sheets": 0, "bound_holds": 0, "bound_n": 0, "abs_err_mm": []}
    latency, cpu, failures, misses = [], [], [], []
    for d in scenes:
        cam, rgb, depth_png, labels, info, visib, full = load_scene(d)
        depth_m = pio.depth_to_metres(depth_png, cam.depth_scale)
        t0, c0 = time.perf_counter(), time.process_time()
        an = analyse(rgb, depth_m, cam.K, cam.R, cam.t) if extrinsics else analyse(rgb, depth_m, cam.K)
        latency.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
        objs = labels["objects"]
        dets = an.detections
        evaluable = [info[j]["visib_fract"] >= MIN_VISIB and info[j]["px_count_visib"] >= MIN_PIXELS
                     for j in range(len(objs))]
        unocc = [info[j]["visib_fract"] >= 0.9 and not (full[j][0].any() or full[j][-1].any() or full[j][:, 0].any()
                                                        or full[j][:, -1].any()) for j in range(len(objs))]
        pairs = match([x.mask for x in dets], visib)
        matched_d = {i for i, _, _ in pairs}
        counts["gt"] += sum(evaluable)
        counts["ignored_gt"] += len(objs) - sum(evaluable)
        for i, x in enumerate(dets):
            if i in matched_d:
                j = next(j for ii, j, _ in pairs if ii == i)
                if not evaluable[j]:
                    counts["ignored_det"] += 1
                    continue
            elif any(not evaluable[j] and overlaps(x.mask, visib[j]) > 0.5 for j in range(len(objs))):
                counts["ignored_det"] += 1
                continue
            counts["detections"] += 1
        for i, j, iou in pairs:
            if not evaluable[j]:
                continue
            counts["tp"] += 1
            p = dets[i].observation.to_json()  # scored as the infer JSON reports it
            g, p = objs[j], p if extrinsics else to_world(p, an, cam.R, cam.t)
            counts["cls_n"] += 1
            counts["cls_ok"] += int(g["class"] == p["class"])
            key = f"{g['class']}->{p['class']}"
            conf[key] = conf.get(key, 0) + 1
            if g["class"] != p["class"]:
                failures.append({"scene": d.name, "gt": g["class"], "pred": p["class"], "name": g["name"]})
            if g["class"] == "bottle" and p["class"] == "bottle":
                base = baseline_bottle(dets[i].mask, depth_m, an)
                base = base if extrinsics else to_world(base, an, cam.R, cam.t)
                gz = np.asarray(g["position_m"])
                for src, val in (("ours", p), ("baseline", base)):
                    errs["max_radius_mm"][src].append(1e3 * abs(val["max_radius_m"] - g["max_radius_m"]))
                    errs["grasp_radius_mm"][src].append(1e3 * abs(val["grasp_radius_m"] - g["grasp_radius_m"]))
                    errs["height_mm"][src].append(1e3 * abs(val["height_m"] - g["height_m"]))
                    errs["position_mm"][src].append(1e3 * float(np.linalg.norm(np.asarray(val["position_m"]) - gz)))
                errs["grasp_height_mm"]["ours"].append(1e3 * abs(p["grasp_height_m"] - g["grasp_height_m"]))
                if unocc[j]:
                    clear["max_radius_mm"].append(errs["max_radius_mm"]["ours"][-1])
                    clear["grasp_radius_mm"].append(errs["grasp_radius_mm"]["ours"][-1])
                    clear["height_mm"].append(errs["height_mm"]["ours"][-1])
                    clear["position_mm"].append(errs["position_mm"]["ours"][-1])
            if g["class"] == "sheet" and p["class"] == "sheet":
                base = baseline_sheet(dets[i].mask, depth_m, an)
                base = base if extrinsics else to_world(base, an, cam.R, cam.t)
                gc = np.asarray(g["center_m"])
                for src, val in (("ours", p), ("baseline", base)):
                    errs["sheet_center_mm"][src].append(1e3 * float(np.linalg.norm(np.asarray(val["center_m"]) - gc)))
                    errs["sheet_yaw_deg"][src].append(_yaw_err_deg(val["yaw_rad"], g["yaw_rad"]))
                    errs["sheet_length_mm"][src].append(1e3 * abs(val["size_m"][0] - g["length_m"]))
                    errs["sheet_width_mm"][src].append(1e3 * abs(val["size_m"][1] - g["width_m"]))
                if unocc[j]:
                    clear["sheet_center_mm"].append(errs["sheet_center_mm"]["ours"][-1])
                    clear["sheet_yaw_deg"].append(errs["sheet_yaw_deg"]["ours"][-1])
                thick["sheets"] += 1
                if p["thickness_is_upper_bound"]:
                    thick["flagged"] += 1
                    thick["bound_n"] += 1
                    thick["bound_holds"] += int(p["size_m"][2] >= g["thickness_m"])
                else:
                    thick["abs_err_mm"].append(1e3 * abs(p["size_m"][2] - g["thickness_m"]))
        matched_g = {j for _, j, _ in pairs}
        for j, o in enumerate(objs):
            if evaluable[j] and j not in matched_g:
                misses.append({"scene": d.name, "class": o["class"], "name": o["name"],
                               "visib_fract": info[j]["visib_fract"], "px": info[j]["px_count_visib"],
                               "thickness_m": o.get("thickness_m")})
        if progress:
            print(f"\r{d.name}: {len(latency)}/{len(scenes)}", end="", file=sys.stderr, flush=True)
    if progress:
        print(file=sys.stderr)
    tp = counts["tp"]
    result = {
        "scenes": len(scenes), "gt_objects": counts["gt"], "ignored_gt_objects": counts["ignored_gt"],
        "detections": counts["detections"], "true_positives": tp,
        "recall": round(tp / max(counts["gt"], 1), 4), "precision": round(tp / max(counts["detections"], 1), 4),
        "classification_accuracy": round(counts["cls_ok"] / max(counts["cls_n"], 1), 4),
        "confusion": conf,
        "errors": {k: {src: _stats(v) for src, v in d.items() if v} for k, d in errs.items()},
        "errors_unoccluded_ours": {k: _stats(v) for k, v in clear.items()},
        "sheet_thickness": {"sheets": thick["sheets"], "flagged_upper_bound": thick["flagged"],
                            "bound_holds": thick["bound_holds"], "unflagged_abs_err_mm": _stats(thick["abs_err_mm"])},
        "latency_in_process_ms": {"median": round(1e3 * float(np.median(latency)), 1),
                                  "p90": round(1e3 * float(np.quantile(latency, 0.9)), 1),
                                  "cpu_median": round(1e3 * float(np.median(cpu)), 1),
                                  "cpu_p90": round(1e3 * float(np.quantile(cpu, 0.9)), 1),
                                  "image": f"{rgb.shape[1]}x{rgb.shape[0]}"},
        "misses": misses[:30], "misclassified": failures[:30],
    }
    ratios = {}
    for k, d in result["errors"].items():
        if "ours" in d and "baseline" in d and d["ours"]["n"]:
            ratios[k] = round(d["baseline"]["median"] / max(d["ours"]["median"], 1e-9), 2)
    result["baseline_over_ours_median"] = ratios
    return result, errs


def core_share() -> float:
    """CPU time over wall time of a pure-Python busy loop: the share of a core this process gets
    (1.0 on an idle machine; below 1 when other jobs compete for the cores)."""
    t0, c0 = time.perf_counter(), time.process_time()
    x = 0
    for i in range(2_000_000):
        x += i * i
    return round((time.process_time() - c0) / (time.perf_counter() - t0), 3)


def process_latency(data: Path, runs: int) -> dict:
    scenes = sorted(p for p in data.glob("*/*") if (p / "scene_labels.json").exists())[:runs]
    times = []
    for d in scenes:
        t0 = time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", "grasping.cli.main", "infer", "--scene", str(d)], cwd=ROOT,
                              capture_output=True, text=True)
        times.append(time.perf_counter() - t0)
        if proc.returncode != 0:
            raise SystemExit(f"infer failed on {d}: {proc.stderr.strip()}")
    return {"runs": len(times), "median_s": round(float(np.median(times)), 3), "max_s": round(float(max(times)), 3)}


def stage_timings(data: Path, scenes: int) -> dict:
    """Back-projection and plane fitting: our numpy stages against open3d's (median ms per image)."""
    try:
        import open3d as o3d
    except ImportError:
        raise SystemExit("--stages compares against open3d, an optional extra: pip install -c constraints.txt "
                         "'.[o3d]' (on Debian also apt-get install libusb-1.0-0)") from None

    from perception.plane import fit_table_plane
    from perception.pointcloud import backproject, pixel_rays

    rows = {"numpy_backproject_ms": [], "open3d_backproject_ms": [], "ours_plane_ms": [],
            "open3d_segment_plane_ms": []}
    for d in sorted(p for p in data.glob("*/*") if (p / "scene_labels.json").exists())[:scenes]:
        cam, rgb, depth_png, *_ = load_scene(d)
        depth_m = pio.depth_to_metres(depth_png, cam.depth_scale)
        h, w = depth_m.shape
        t0 = time.perf_counter()
        pts = backproject(depth_m, cam.K)
        rows["numpy_backproject_ms"].append(time.perf_counter() - t0)
        intr = o3d.camera.PinholeCameraIntrinsic(w, h, cam.K[0, 0], cam.K[1, 1], cam.K[0, 2], cam.K[1, 2])
        t0 = time.perf_counter()
        cloud = o3d.geometry.PointCloud.create_from_depth_image(
            o3d.geometry.Image(depth_png), intr, depth_scale=1000.0 / cam.depth_scale, depth_trunc=10.0)
        rows["open3d_backproject_ms"].append(time.perf_counter() - t0)
        valid = depth_m[::3, ::3] > 0
        sub = pts[::3, ::3][valid]
        rays = pixel_rays(cam.K, w, h)[::3, ::3][valid]
        t0 = time.perf_counter()
        fit_table_plane(sub, rays, depth_m[::3, ::3][valid], np.zeros(3), None, np.random.default_rng(0))
        rows["ours_plane_ms"].append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        cloud.segment_plane(distance_threshold=0.008, ransac_n=3, num_iterations=300)
        rows["open3d_segment_plane_ms"].append(time.perf_counter() - t0)
    out = {k: round(1e3 * float(np.median(v)), 2) for k, v in rows.items()}
    out["scenes"] = min(scenes, len(rows["ours_plane_ms"]))
    out["note"] = ("ours fits on every third row and column and also measures the noise model; open3d's "
                   "segment_plane runs on the full cloud (no up prior, no noise model)")
    return out


def plots(errs: dict, out: Path) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    keys = [("grasp_radius_mm", "grasp radius error (mm)"), ("max_radius_mm", "max radius error (mm)"),
            ("height_mm", "height error (mm)"), ("position_mm", "base position error (mm)"),
            ("sheet_yaw_deg", "sheet yaw error (deg)"), ("sheet_center_mm", "sheet centre error (mm)")]
    fig, axes = plt.subplots(2, 3, figsize=(12, 6.5))
    for ax, (k, title) in zip(axes.ravel(), keys):
        for src, style in (("ours", "-"), ("baseline", "--")):
            v = np.sort(errs[k][src])
            if len(v):
                ax.plot(v, np.arange(1, len(v) + 1) / len(v), style, label=f"{src} (median {np.median(v):.2f})")
        ax.set_xscale("symlog", linthresh=1.0)
        ax.set_title(title)
        ax.set_ylabel("fraction of objects")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("Perception errors on the held-out set: ours vs the naive mask-and-depth baseline (CDFs)")
    fig.tight_layout()
    path = out / "perception-errors.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return [str(path.relative_to(ROOT)) if path.is_relative_to(ROOT) else str(path)]


def summary(result: dict) -> dict:
    """The per-condition line: precision, recall, grasp-radius error (mm) and in-process latency."""
    radius = result["errors"].get("grasp_radius_mm", {}).get("ours", {})
    return {"scenes": result["scenes"], "precision": result["precision"], "recall": result["recall"],
            "grasp_radius_mm_median": radius.get("median"), "grasp_radius_mm_p90": radius.get("p90"),
            "latency_ms_median": result["latency_in_process_ms"]["median"],
            "latency_ms_p90": result["latency_in_process_ms"]["p90"],
            "classification_accuracy": result["classification_accuracy"]}


def compare_sets(sets: list[str], limit: int | None, progress: bool) -> dict:
    """``{"conditions": {name: summary}, "results": {name: full result}}`` for ``NAME=FOLDER`` sets."""
    out = {"conditions": {}, "results": {}, "core_share_before": core_share()}
    for item in sets:
        name, sep, folder = item.partition("=")
        if not sep or not name:
            raise SystemExit(f"--sets: expected NAME=FOLDER, got {item!r}")
        result, _ = evaluate(Path(folder), limit, progress)
        out["results"][name] = result
        out["conditions"][name] = summary(result)
    out["core_share_after"] = core_share()
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--data", type=Path, default=Path("/work/data/perception-bench"))
    parser.add_argument("--limit", type=int, default=None, help="only the first N scenes")
    parser.add_argument("--process-runs", type=int, default=5, help="whole-process infer runs (0: skip)")
    parser.add_argument("--plots", type=Path, default=None, help="write error CDF plots to this folder")
    parser.add_argument("--stages", type=int, default=0, help="time numpy vs open3d stages on N scenes")
    parser.add_argument("--without-extrinsics", action="store_true",
                        help="run perception without the camera pose (outputs scored after the true transform)")
    parser.add_argument("--sets", nargs="+", default=None, metavar="NAME=FOLDER",
                        help="score these sets, one per light condition (instead of --data)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args(argv)
    if args.sets:
        result = compare_sets(args.sets, args.limit, progress=not args.json)
        print(json.dumps(result, sort_keys=True) if args.json else json.dumps(result, indent=2, sort_keys=True))
        return 0
    share = core_share()
    result, errs = evaluate(args.data, args.limit, progress=not args.json, extrinsics=not args.without_extrinsics)
    result["core_share_before_after"] = [share, core_share()]
    result["extrinsics_given"] = not args.without_extrinsics
    if args.process_runs:
        result["latency_whole_process"] = process_latency(args.data, args.process_runs)
    if args.stages:
        result["stages_numpy_vs_open3d"] = stage_timings(args.data, args.stages)
    if args.plots:
        result["plots"] = plots(errs, args.plots)
    if args.json:
        print(json.dumps(result, sort_keys=True))
    else:
        print(json.dumps(result, indent=2, sort_keys=True))
    return 0


if __name__ == "__main__":
    sys.exit(main())
