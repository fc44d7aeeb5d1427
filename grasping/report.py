"""The reproduction report: every seed table next to our measured figures, from benchmark outputs.

``graspchain report --runs DIR --out report/`` reads ``DIR/<topic>.json`` — the one JSON object
that ``bench/<topic>.py --json`` prints — and writes ``report/index.html`` and
``report/report.md``. For each topic with a comparison in :data:`COMPARISONS`, a table shows the
seed's published number beside ours (looked up in the JSON by a key path); every topic also gets
its full figures as generic tables, and every PNG named in its ``plots`` list (or lying in DIR)
is copied next to the report. Nothing is typed in but the seeds' own numbers.
"""

from __future__ import annotations

import html
import json
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from graspchain.errors import InputError
from graspchain.io import atomic_write_text, ensure_writable_dir, read_json


@dataclass(frozen=True)
class Row:
    """One line of a seed comparison: our value is ``runs[topic]`` followed along ``path``."""

    label: str
    seed: str
    path: tuple
    unit: str = ""
    scale: float = 1.0
    reduce: Callable[[Any], Any] | None = None   # applied to the looked-up value (e.g. a list of runs)


TITLES = {
    "foundation": "Foundation (issue 2): world, objects, cameras, dataset jobs",
    "perception": "Perception (issue 3)",
    "bottle": "Seed 001: bottle grasps with Bayesian optimisation (issue 4)",
    "bo_acquisition": "Seed 001: acquisition over the Table 1 grid (issue 4)",
    "reactive": "Seed 000: reactive grasping with fingertip F/T (issue 5)",
    "stability": "Seed 002: grasp stability and adaptation (issue 6)",
    "sheet": "Seed 003: thin-sheet manipulation (issue 7)",
    "scale": "Scale (issue 8): backends, demo, projections",
}

PACKAGES = ("graspchain", "numpy", "scipy", "pybullet", "opencv-python-headless", "trimesh", "open3d-cpu", "open3d",
            "scikit-learn", "torch", "tqdm", "matplotlib", "ray", "botorch", "scikit-optimize")


def package_versions() -> dict[str, str]:
    """Installed versions of graspchain's dependencies and optional extras (metadata only)."""
    from importlib.metadata import PackageNotFoundError, version

    out = {}
    for name in PACKAGES:
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            continue
    return out


def _table41() -> list[Row]:
    """Seed 000, Table 4.1: success of G_init and G_opt per object in both tests."""
    seed = {"paper-cup": (40, 90, 60, 80), "water-bottle": (0, 100, 40, 100),
            "small-milk-box": (30, 100, 60, 100), "big-milk-box": (0, 100, 30, 100)}
    rows = []
    for obj, pub in seed.items():
        for k, test in enumerate(("pick-place", "shake")):
            for j, ctrl in enumerate(("G_init", "G_opt")):
                rows.append(Row(f"Table 4.1 {obj}, {test}, {ctrl}", f"{pub[2 * k + j]} %",
                                ("table", obj, test, ctrl, "success_rate"), "%", 100.0))
            rows.append(Row(f"Table 4.1 {obj}, {test}, fixed 20 N (ours only)", "—",
                            ("table", obj, test, "fixed_force", "success_rate"), "%", 100.0))
    return rows


def _stability() -> list[Row]:
    """Seed 002: TPR/FPR of the GMM and the one-class SVM, the negatives' decisions, Table II."""
    unseen = ("estimators", "chosen", "sets", "unseen")
    svm = ("estimators", "variants", "roc_unclipped", "sets", "unseen", "svm")
    rows = [Row("GMM TPR, unseen object (cup)", "82.27 %", unseen + ("gmm", "tpr"), "%", 100.0),
            Row("GMM FPR, unseen object (cup)", "15.01 %", unseen + ("gmm", "fpr"), "%", 100.0),
            Row("GMM TPR, held-out weights of the training objects", "—",
                ("estimators", "chosen", "sets", "heldout", "gmm", "tpr"), "%", 100.0),
            Row("one-class SVM TPR, unseen object", "84.66 %", svm + ("tpr",), "%", 100.0),
            Row("one-class SVM FPR, unseen object", "29.72 %", svm + ("fpr",), "%", 100.0)]
    for mode, pub in (("stable", "8.70 %"), ("impedance", "33.70 %"), ("explore", "57.60 %")):
        rows.append(Row(f"negatives judged {mode}", pub, ("estimators", "chosen", "all_negatives_breakdown", mode),
                        "%", 100.0))
    for obj, (without, with_) in {"cola-can": (17.2, 69.0), "food-box": (12.8, 84.0), "box": (37.2, 121.2),
                                  "cup": (15.0, 146.4)}.items():
        rows.append(Row(f"Table II {obj}: supported weight without adaptation", f"{without} g",
                        ("table2", "objects", obj, "without", "mean_g"), "g"))
        for ctrl in ("seed", "stiffen-first", "stiffness-only"):
            rows.append(Row(f"Table II {obj}: with adaptation ({ctrl} controller)", f"{with_} g",
                            ("table2", "objects", obj, ctrl, "mean_g"), "g"))
    return rows


def _ratio(cell: Any) -> Any:
    if isinstance(cell, dict) and "successes" in cell and "trials" in cell:
        return f"{cell['successes']}/{cell['trials']}"
    return None


def _bottle() -> list[Row]:
    """Seed 001: BO vs grid on bottle A, the peers, the validation of the models (Figs. 4-5)."""
    eff, val = ("efficiency", "methods"), ("validation",)
    rows = [Row("BO on bottle A: successful trials within 80 (mean over seeds)", "26.25 %",
                eff + ("ours", "success_share_mean"), "%", 100.0),
            Row("375-point grid on bottle A: successful samples", "2.4 %", eff + ("grid375", "success_share_mean"),
                "%", 100.0)]
    for peer in ("botorch", "skopt", "random"):
        rows.append(Row(f"peer {peer} on bottle A: successful trials within 80 (ours only)", "—",
                        eff + (peer, "success_share_mean"), "%", 100.0))
    rows.append(Row("BO: first full-task success, mean trial", "—", eff + ("ours", "first_success_mean")))
    rows.append(Row("global model, unseen bottles D, E and the juice box together", "88 % (target >= 95 %)",
                    val + ("global_unseen_success_rate",), "%", 100.0))
    for b in ("bottle-d", "bottle-e", "juice-box", "bottle-a", "bottle-b", "bottle-c"):
        rows.append(Row(f"global model validation, {b}", "—", val + (f"global-{b}", "success_rate"), "%", 100.0))
    for b in ("bottle-a", "bottle-b", "bottle-c"):
        rows.append(Row(f"individual model validation, {b}", "—", val + (f"individual-{b}", "success_rate"), "%", 100.0))
    rows.append(Row("fine-tuned on bottle D (20 trials)", "76 % (88 % before)", val + ("finetuned-bottle-d", "success_rate"),
                    "%", 100.0))
    rows.append(Row("grid optimum 1 on bottle A", "one grid optimum 32-36 % below the BO optimum",
                    val + ("grid1-bottle-a", "success_rate"), "%", 100.0))
    rows.append(Row("grid optimum 2 on bottle A", "—", val + ("grid2-bottle-a", "success_rate"), "%", 100.0))
    return rows


def _sheet() -> list[Row]:
    """Seed 003: Table II (stand-up per object), Table IV (safe BO per pocket), Table V."""
    rows = []
    for name, pub in (("ptp-sheet", "3/3"), ("painted-sheet-1", "3/3"), ("painted-sheet-2", "3/3"),
                      ("painted-sheet-3", "3/3"), ("painted-sheet-4", "3/3"), ("half-sheet", "3/3"),
                      ("pattern-sheet", "3/3"), ("pillbox", "3/3"), ("ptp-sheet-2", "3/3"), ("business-card", "1/3")):
        rows.append(Row(f"Table II {name}: initial grasp + stand-up", pub, ("table2", "objects", name), reduce=_ratio))
    seed_trials = {"1": "2, 6, 2", "2": "6, 6, 7", "3": "1, 1, 1", "4": "2, 2, 2", "5": "4, 6, 8", "6": "3, 2, 2"}
    for pocket, pub in seed_trials.items():
        rows.append(Row(f"Table IV pocket {pocket}: trials per run to completion (abs(J - 90) < 5, or after the set-down)",
                        pub, ("table4", "pockets", pocket),
                        reduce=lambda runs: ", ".join(str(r["trials"]) + ("" if r["success"] else " (not reached)")
                                                      for r in runs)))
        rows.append(Row(f"Table IV pocket {pocket}: falls", "0", ("table4", "pockets", pocket),
                        reduce=lambda runs: sum(r["falls"] for r in runs)))
    for name, pub in (("pattern-sheet", "3/3"), ("pillbox", "3/3"), ("ptp-sheet-2", "3/3"), ("business-card", "1/3")):
        rows.append(Row(f"Table V {name}: combined manipulation", pub, ("table5", "objects", name), reduce=_ratio))
    rows.append(Row("every-frame baseline (ours: ptp + the four test objects)", "—", ("baseline", "success"),
                    "%", 100.0))
    return rows


COMPARISONS: dict[str, list[Row]] = {
    "foundation": [
        Row("render 640x480 (median)", "about 85 ms (our notes)", ("render_ms_640x480_median",), "ms"),
        Row("settle: largest residual speed after 2 s", "at rest", ("settle_max_speed_mps",), "m/s"),
    ],
    "perception": [
        Row("detection recall", ">= 98 % (target)", ("recall",), "%", 100.0),
        Row("detection precision", ">= 98 % (target)", ("precision",), "%", 100.0),
        Row("classification accuracy", ">= 99 % (target)", ("classification_accuracy",), "%", 100.0),
        Row("grasp radius error, median", "<= 1.0 mm (target); seed 001 used a Mask R-CNN mask on depth",
            ("errors", "grasp_radius_mm", "ours", "median"), "mm"),
        Row("grasp radius error, p90", "<= 2.5 mm (target)", ("errors", "grasp_radius_mm", "ours", "p90"), "mm"),
        Row("grasp radius error of the mask-and-depth baseline, median", "—",
            ("errors", "grasp_radius_mm", "baseline", "median"), "mm"),
        Row("height error, median", "<= 2 mm (target)", ("errors", "height_mm", "ours", "median"), "mm"),
        Row("bottle position error, median", "<= 3 mm (target)", ("errors", "position_mm", "ours", "median"), "mm"),
        Row("sheet yaw error, median", "<= 2 deg (target)", ("errors", "sheet_yaw_deg", "ours", "median"), "deg"),
        Row("in-process latency, CPU median", "<= 250 ms (target)", ("latency_in_process_ms", "cpu_median"), "ms"),
    ],
    "bottle": _bottle(),
    "stability": _stability(),
    "sheet": _sheet(),
    "reactive": _table41() + [
        Row("Fig. 4.7: iteration at which BO first beats the manual grid", "within 10 (target)",
            ("fig47", "bo_first_beats_grid_at_iteration")),
        Row("Fig. 4.7: best J found by BO (30 iterations)", "—", ("fig47", "bo_best_J")),
        Row("Fig. 4.7: best J of the 27-point grid", "—", ("fig47", "grid_best_J")),
        Row("F/T cross-check: static contact sum vs joint sensor", "—", ("ft", "static_max_abs_diff_n"), "N"),
    ],
}


def _lookup(data: Any, path: tuple) -> Any:
    for key in path:
        if isinstance(data, dict) and key in data:
            data = data[key]
        elif isinstance(data, list) and isinstance(key, int) and -len(data) <= key < len(data):
            data = data[key]
        else:
            return None
    return data


def _fmt(value: Any, scale: float = 1.0) -> str:
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, (int, float)):
        v = value * scale
        if isinstance(value, int) and scale == 1.0:
            return str(value)
        return f"{v:.4g}"
    if isinstance(value, (list, dict)):
        return json.dumps(value, sort_keys=True)[:120]
    return str(value)


def _is_seed(value: Any) -> bool:
    ints = value if isinstance(value, list) else [value]
    return bool(ints) and all(isinstance(v, int) and not isinstance(v, bool) for v in ints)


def _seeds(data: dict) -> dict:
    """The random seeds a benchmark output names (``seed``/``seeds`` holding integers, at the top
    level or one level down); other values under those keys (e.g. a paper's numbers) are not seeds."""
    out = {k: data[k] for k in ("seed", "seeds") if _is_seed(data.get(k))}
    for name, sub in data.items():
        if isinstance(sub, dict):
            out.update({f"{name}.{k}": sub[k] for k in ("seed", "seeds") if _is_seed(sub.get(k))})
    return out


def load_runs(runs: str | Path) -> dict[str, dict]:
    folder = Path(runs)
    if not folder.is_dir():
        raise InputError("runs folder not found (expected a folder of bench/<topic>.py --json outputs)",
                         source=str(folder))
    out = {}
    for path in sorted(folder.glob("*.json")):
        data = read_json(path, "benchmark output")
        if not isinstance(data, dict):
            raise InputError("expected one JSON object (the output of a bench script with --json)",
                             source=str(path))
        out[path.stem] = data
    if not out:
        raise InputError("holds no <topic>.json benchmark outputs", source=str(folder))
    return out


def _tables(data: dict) -> tuple[list[tuple[str, str]], list[tuple[str, list[dict]]]]:
    """Split a bench object into scalar figures and lists of rows (lists of flat dicts)."""
    scalars, tables = [], []
    for key in sorted(data):
        value = data[key]
        if isinstance(value, list) and value and all(isinstance(r, dict) for r in value):
            tables.append((key, value))
        elif isinstance(value, dict) and value and all(isinstance(v, dict) for v in value.values()):
            tables.append((key, [{"": k, **v} for k, v in value.items()]))
        elif key != "plots":
            scalars.append((key, _fmt(value)))
    return scalars, tables


def _plots(topic: str, data: dict, runs_dir: Path, out: Path) -> list[str]:
    names = []
    candidates = [Path(p) for p in data.get("plots", []) if isinstance(p, str)]
    candidates += sorted(runs_dir.glob(f"{topic}*.png"))
    for src in candidates:
        if not src.is_absolute():  # relative to the working folder, the runs folder or one above it
            bases = [Path.cwd(), runs_dir, *runs_dir.resolve().parents]
            src = next((b / src for b in bases if (b / src).is_file()), src)
        if src.is_file() and src.suffix == ".png":
            dst = out / "img" / f"{topic}-{src.name}" if not src.name.startswith(topic) else out / "img" / src.name
            dst.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(src, dst)
            names.append(f"img/{dst.name}")
    return sorted(set(names))


def build(runs: str | Path, out: str | Path, packages: dict[str, str]) -> dict[str, Path]:
    runs_dir = Path(runs)
    data = load_runs(runs_dir)
    out = ensure_writable_dir(out)
    md: list[str] = ["# graspchain reproduction report", ""]
    body: list[str] = ["<h1>graspchain reproduction report</h1>"]
    seeds = {(topic if k in ("seed", "seeds") else f"{topic} {k}"): v
             for topic, d in data.items() for k, v in _seeds(d).items()}
    for topic in sorted(data, key=lambda t: (list(TITLES).index(t) if t in TITLES else 99, t)):
        d = data[topic]
        title = TITLES.get(topic, topic)
        md += [f"## {title}", ""]
        body.append(f"<h2>{html.escape(title)}</h2>")
        rows = COMPARISONS.get(topic, [])
        if rows:
            md += ["| figure | seed (published) or target | ours |", "|---|---|---|"]
            body.append("<table><tr><th>figure</th><th>seed (published) or target</th><th>ours</th></tr>")
            for r in rows:
                value = _lookup(d, r.path)
                if r.reduce is not None and value is not None:
                    try:
                        value = r.reduce(value)
                    except (KeyError, TypeError, ValueError):
                        value = None
                ours = _fmt(value, r.scale) + (f" {r.unit}" if r.unit and value is not None else "")
                md.append(f"| {r.label} | {r.seed} | {ours} |")
                body.append(f"<tr><td>{html.escape(r.label)}</td><td>{html.escape(r.seed)}</td>"
                            f"<td>{html.escape(ours)}</td></tr>")
            body.append("</table>")
            md.append("")
        scalars, tables = _tables(d)
        if scalars:
            md += ["| key | value |", "|---|---|"] + [f"| {k} | {v} |" for k, v in scalars] + [""]
            body.append("<table>" + "".join(f"<tr><td>{html.escape(k)}</td><td>{html.escape(v)}</td></tr>"
                                            for k, v in scalars) + "</table>")
        for name, table in tables:
            cols = list(dict.fromkeys(k for row in table for k in row))
            md += [f"**{name}**", "", "| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
            md += ["| " + " | ".join(_fmt(row.get(c)) for c in cols) + " |" for row in table] + [""]
            body.append(f"<h3>{html.escape(name)}</h3><table><tr>" + "".join(f"<th>{html.escape(c)}</th>" for c in cols)
                        + "</tr>" + "".join("<tr>" + "".join(f"<td>{html.escape(_fmt(row.get(c)))}</td>" for c in cols)
                                            + "</tr>" for row in table) + "</table>")
        for img in _plots(topic, d, runs_dir, out):
            md += [f"![{topic}]({img})", ""]
            body.append(f'<p><img src="{html.escape(img)}" style="max-width:900px"></p>')
    md += ["## Package versions", ""] + [f"- {k} {v}" for k, v in sorted(packages.items())] + [""]
    md += ["## Seeds used", ""] + [f"- {k}: {json.dumps(v)}" for k, v in sorted(seeds.items())] + [""]
    body.append("<h2>Package versions</h2><ul>" + "".join(f"<li>{html.escape(k)} {html.escape(v)}</li>"
                                                        for k, v in sorted(packages.items())) + "</ul>")
    body.append("<h2>Seeds used</h2><ul>" + "".join(f"<li>{html.escape(k)}: {html.escape(json.dumps(v))}</li>"
                                                    for k, v in sorted(seeds.items())) + "</ul>")
    style = "body{font-family:sans-serif;max-width:1100px;margin:2em auto}table{border-collapse:collapse;margin:1em 0}" \
            "td,th{border:1px solid #ccc;padding:3px 8px;font-size:13px}"
    page = f"<!doctype html><html><head><meta charset='utf-8'><title>graspchain report</title><style>{style}</style>" \
           f"</head><body>{''.join(body)}</body></html>\n"
    paths = {"html": out / "index.html", "markdown": out / "report.md"}
    atomic_write_text(paths["html"], page)
    atomic_write_text(paths["markdown"], "\n".join(md))
    return paths
