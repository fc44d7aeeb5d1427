"""The reproduction report: every seed table next to our measured figures, from benchmark outputs.

``graspchain report --runs DIR --out report/ [--img FOLDER]`` reads every ``*.json`` under DIR
(``DIR/<topic>.json``, the one JSON object that ``bench/<topic>.py --json`` prints, and the
runs kept in subfolders such as ``DIR/extra/``, each its own section named by its relative
path) and writes ``report/index.html`` and ``report/report.md``:

- population test runs (``graspchain eval population``, issue 21: any run with ``task``,
  ``split``, ``n_objects``, ``method`` and ``baseline``) first, per task the method's and the
  baseline's rate with their 95 % Wilson intervals beside the seed's number;
- for each topic with a comparison in :data:`COMPARISONS`, the seed's published number beside
  ours (looked up in the JSON by a key path);
- every value of every run in full: nested objects as nested tables (folded into ``<details>``
  in HTML) and as indented lists in Markdown;
- every PNG a run names anywhere in its JSON (or lying in DIR as ``<topic>*.png``), copied to
  ``report/img/``, and every other PNG of the figures folder (default: ``img/`` beside DIR, e.g.
  ``docs/img`` for ``docs/runs``) under "Other figures", grouped by the topic their name starts with.

Nothing is typed in but the seeds' own numbers.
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


POPULATION_SEEDS: dict[str, tuple[str, str]] = {
    "pour": ("bottle", "global model, unseen bottles D, E and the juice box together"),
}
"""The seed's number beside a population test run of a task: (topic, label) of its row in :data:`COMPARISONS`
(a task whose seed reports no success rate of that protocol has none: the stability population measures
holding under a growing load, which seed 002 gives no rate for; its TPR is another figure)."""

POPULATION_KEYS = ("task", "split", "n_objects", "method", "baseline")
OUTCOME_KEYS = ("name", "successes", "trials", "rate", "wilson95")


def _fmt(value: Any, scale: float = 1.0) -> str:
    """A looked-up figure of a comparison row: numbers to 4 significant digits (times ``scale``)."""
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
        return json.dumps(value, sort_keys=True)
    return str(value)


def _is_leaf(value: Any) -> bool:
    """A value written on one line: a scalar, an empty container or a list of scalars."""
    if isinstance(value, dict):
        return not value
    if isinstance(value, list):
        return not any(isinstance(v, (dict, list)) for v in value)
    return True


def _text(value: Any) -> str:
    """A leaf in full: numbers as JSON writes them (every digit), yes/no, — for null, lists as JSON."""
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, str):
        return value
    return json.dumps(value)


def _rows(value: Any) -> list[dict] | None:
    """The rows of a value that reads as a table (a list of objects, or an object of objects)."""
    if isinstance(value, list) and value and all(isinstance(r, dict) for r in value):
        return value
    if isinstance(value, dict) and value and all(isinstance(v, dict) for v in value.values()):
        return [{"": k, **v} for k, v in value.items()]
    return None


def _columns(rows: list[dict]) -> list[str]:
    return list(dict.fromkeys(k for row in rows for k in row))


def _html_block(value: Any) -> str:
    """A nested value as HTML: a table (a column per key) for rows, else a key/value table or a
    list; nested cells fold into ``<details>`` blocks. Nothing is cut."""
    esc = html.escape
    rows = _rows(value)
    if rows is not None:
        cols = _columns(rows)
        return ("<table><tr>" + "".join(f"<th>{esc(c)}</th>" for c in cols) + "</tr>"
                + "".join("<tr>" + "".join(f"<td>{_html_cell(row.get(c))}</td>" for c in cols) + "</tr>"
                          for row in rows) + "</table>")
    if isinstance(value, dict):
        return "<table>" + "".join(f"<tr><th>{esc(str(k))}</th><td>{_html_cell(v)}</td></tr>"
                                   for k, v in value.items()) + "</table>"
    if isinstance(value, list):
        return "<ol start='0'>" + "".join(f"<li>{_html_cell(v)}</li>" for v in value) + "</ol>"
    return esc(_text(value))


def _html_cell(value: Any) -> str:
    if _is_leaf(value):
        return html.escape(_text(value))
    what = f"{len(value)} keys" if isinstance(value, dict) else f"{len(value)} items"
    return f"<details><summary>{what}</summary>{_html_block(value)}</details>"


def _md_cell(text: str) -> str:
    return text.replace("|", "\\|")


def _md_block(value: Any) -> list[str]:
    """A nested value as Markdown lines: a table when every cell is a leaf, else an indented list."""
    rows = _rows(value)
    if rows is not None and all(_is_leaf(v) for row in rows for v in row.values()):
        cols = _columns(rows)
        return (["| " + " | ".join(_md_cell(c) for c in cols) + " |", "|" + "---|" * len(cols)]
                + ["| " + " | ".join(_md_cell(_text(row.get(c))) for c in cols) + " |" for row in rows])
    return _md_list(value, 0)


def _md_list(value: Any, level: int) -> list[str]:
    items = value.items() if isinstance(value, dict) else ((f"[{i}]", v) for i, v in enumerate(value))
    lines = []
    for key, v in items:
        if _is_leaf(v):
            lines.append(f"{'  ' * level}- {key}: {_text(v)}")
        else:
            lines.append(f"{'  ' * level}- {key}:")
            lines += _md_list(v, level + 1)
    return lines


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
    """Every ``*.json`` under ``runs`` (subfolders such as ``extra/`` included), keyed by its path
    relative to ``runs`` without the suffix (``bottle``, ``extra/sheet-fixed-lift``)."""
    folder = Path(runs)
    if not folder.is_dir():
        raise InputError("runs folder not found (expected a folder of bench/<topic>.py --json outputs)",
                         source=str(folder))
    out = {}
    for path in sorted(folder.rglob("*.json")):
        data = read_json(path, "benchmark output")
        if not isinstance(data, dict):
            raise InputError("expected one JSON object (the output of a bench script with --json)",
                             source=str(path))
        out[path.relative_to(folder).with_suffix("").as_posix()] = data
    if not out:
        raise InputError("holds no <topic>.json benchmark outputs", source=str(folder))
    return out


def _is_population(data: dict) -> bool:
    """The shape of an ``eval population`` output (issue 21): task, split, n_objects and the
    method's and the baseline's name, successes, trials, rate and wilson95 = [low, high]."""
    def outcome(o: Any) -> bool:
        return (isinstance(o, dict) and all(k in o for k in OUTCOME_KEYS) and isinstance(o["wilson95"], list)
                and len(o["wilson95"]) == 2)

    return all(k in data for k in POPULATION_KEYS) and outcome(data["method"]) and outcome(data["baseline"])


def population_runs(runs: dict[str, dict], runs_dir: Path) -> dict[str, dict]:
    """The population runs (val or test split) among ``runs``: those of that shape; a ``population-*.json``
    of another shape is an error naming the file."""
    out = {}
    for topic, data in runs.items():
        if _is_population(data):
            out[topic] = data
        elif Path(topic).name.startswith("population-"):
            raise InputError(f"expected a population run (keys {', '.join(POPULATION_KEYS)}; method and "
                             f"baseline with {', '.join(OUTCOME_KEYS)}, wilson95 = [low, high])",
                             source=str(runs_dir / f"{topic}.json"))
    return out


def _population_seed(task: str) -> str:
    topic, label = POPULATION_SEEDS.get(task, ("", ""))
    return next((r.seed for r in COMPARISONS.get(topic, []) if r.label == label), "—")


def _outcome(o: dict) -> str:
    lo, hi = o["wilson95"]
    return (f"{o['name']}: {o['successes']}/{o['trials']} = {100 * o['rate']:.1f} % "
            f"(95 % Wilson {100 * lo:.1f}-{100 * hi:.1f} %)")


def _population_rows(pops: dict[str, dict]) -> list[list[str]]:
    """Per task (then run): the method's rate with its interval, the baseline's, the seed's number."""
    ordered = sorted(pops.items(), key=lambda kv: (str(kv[1]["task"]), kv[0]))
    return [[str(d["task"]), topic, str(d["split"]), str(d["n_objects"]), _outcome(d["method"]),
             _outcome(d["baseline"]), _population_seed(str(d["task"]))] for topic, d in ordered]


class _Figures:
    """The PNGs of the report: found from the references in the runs, copied once each to
    ``out/img/`` under their own name (a number added where two files share one)."""

    def __init__(self, runs_dir: Path, img_dir: Path | None, out: Path):
        self.runs_dir, self.img_dir, self.out = runs_dir, img_dir, out
        self.copied: dict[Path, str] = {}

    def resolve(self, ref: str) -> Path | None:
        """``ref`` as written in a run: absolute, or relative to the runs folder, a folder above it
        or the working folder; else a file of that name in the figures folder."""
        src = Path(ref)
        candidates = [src] if src.is_absolute() else [b / src for b in (self.runs_dir, *self.runs_dir.resolve().parents,
                                                                        Path.cwd())]
        if self.img_dir is not None:
            candidates.append(self.img_dir / src.name)
        return next((c.resolve() for c in candidates if c.is_file()), None)

    def copy(self, src: Path) -> str:
        if src not in self.copied:
            taken = set(self.copied.values())
            name, k = src.name, 1
            while f"img/{name}" in taken:
                k += 1
                name = f"{src.stem}-{k}{src.suffix}"
            dst = self.out / "img" / name
            dst.parent.mkdir(parents=True, exist_ok=True)
            if not (dst.exists() and dst.resolve() == src):
                shutil.copyfile(src, dst)
            self.copied[src] = f"img/{name}"
        return self.copied[src]


def _png_refs(value: Any) -> list[str]:
    """Every string value ending in ``.png`` anywhere in a run (nested objects and lists included)."""
    if isinstance(value, str):
        return [value] if value.lower().endswith(".png") else []
    items = value.values() if isinstance(value, dict) else value if isinstance(value, list) else ()
    return [ref for v in items for ref in _png_refs(v)]


def _topic_figures(topic: str, data: dict, figures: _Figures) -> tuple[list[Path], list[str]]:
    """A run's figures (named in it, or ``<topic>*.png`` lying beside it) and the references not found."""
    found, missing = [], []
    for ref in dict.fromkeys(_png_refs(data)):
        src = figures.resolve(ref)
        if src is None:
            missing.append(ref)
        else:
            found.append(src)
    found += [p.resolve() for p in sorted(figures.runs_dir.glob(f"{topic}*.png"))]
    return list(dict.fromkeys(found)), missing


def _prefix_group(name: str, topics: list[str]) -> str:
    """The topic a figure's file name starts with (``sheet-backcam.png``: ``sheet``), else ``other``."""
    hits = [t for t in topics if name.startswith(t) and name[len(t):len(t) + 1] in ("-", "_", ".")]
    return max(hits, key=len) if hits else "other"


Section = tuple[list[str], list[str]]
"""A part of the report: its Markdown lines and its HTML pieces."""


def _image(name: str, src: Path, alt: str) -> Section:
    return [f"![{alt}]({name})", ""], [f'<p><img src="{html.escape(name)}" alt="{html.escape(src.name)}" '
                                       f'style="max-width:900px"></p>']


def _population_section(pops: dict[str, dict]) -> Section:
    esc = html.escape
    md, body = ["## Population runs (val and test splits)", ""], ["<h2>Population runs (val and test splits)</h2>"]
    if not pops:
        return md + ["no population runs yet", ""], body + ["<p>no population runs yet</p>"]
    head = ["task", "run", "split", "objects", "method", "baseline", "seed (published)"]
    rows = _population_rows(pops)
    md += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    md += ["| " + " | ".join(_md_cell(c) for c in row) + " |" for row in rows] + [""]
    body.append("<table><tr>" + "".join(f"<th>{esc(c)}</th>" for c in head) + "</tr>"
                + "".join("<tr>" + "".join(f"<td>{esc(c)}</td>" for c in row) + "</tr>" for row in rows)
                + "</table>")
    return md, body


def _comparison_section(d: dict, rows: list[Row]) -> Section:
    """The seed's number beside ours for each row of :data:`COMPARISONS`."""
    esc = html.escape
    md = ["| figure | seed (published) or target | ours |", "|---|---|---|"]
    body = ["<table><tr><th>figure</th><th>seed (published) or target</th><th>ours</th></tr>"]
    for r in rows:
        value = _lookup(d, r.path)
        if r.reduce is not None and value is not None:
            try:
                value = r.reduce(value)
            except (KeyError, TypeError, ValueError):
                value = None
        ours = _fmt(value, r.scale) + (f" {r.unit}" if r.unit and value is not None else "")
        md.append(f"| {r.label} | {r.seed} | {_md_cell(ours)} |")
        body.append(f"<tr><td>{esc(r.label)}</td><td>{esc(r.seed)}</td><td>{esc(ours)}</td></tr>")
    return md + [""], body + ["</table>"]


def _figures_section(d: dict) -> Section:
    """Every value of a run in full: the leaves in one key/value table, each nested value after it."""
    esc = html.escape
    md: list[str] = []
    body: list[str] = []
    leaves = [(k, _text(d[k])) for k in sorted(d) if _is_leaf(d[k])]
    if leaves:
        md += ["| key | value |", "|---|---|"] + [f"| {_md_cell(k)} | {_md_cell(v)} |" for k, v in leaves] + [""]
        body.append("<table>" + "".join(f"<tr><td>{esc(k)}</td><td>{esc(v)}</td></tr>" for k, v in leaves)
                    + "</table>")
    for key in sorted(k for k in d if not _is_leaf(d[k])):
        md += [f"**{key}**", ""] + _md_block(d[key]) + [""]
        body.append(f"<h3>{esc(key)}</h3>{_html_block(d[key])}")
    return md, body


def _run_section(topic: str, d: dict, figures: _Figures) -> tuple[Section, list[Path]]:
    """One run: its title, its seed comparison, its figures in full, its plots; and the PNGs shown."""
    title = TITLES.get(topic, topic)
    md, body = [f"## {title}", ""], [f"<h2>{html.escape(title)}</h2>"]
    parts = [_comparison_section(d, COMPARISONS[topic])] if topic in COMPARISONS else []
    for m, b in parts + [_figures_section(d)]:
        md += m
        body += b
    found, missing = _topic_figures(topic, d, figures)
    for src in found:
        m, b = _image(figures.copy(src), src, topic)
        md += m
        body += b
    for ref in missing:
        md += [f"figure not found: {ref}", ""]
        body.append(f"<p>figure not found: {html.escape(ref)}</p>")
    return (md, body), found


def _other_figures_section(others: list[Path], img_dir: Path, topics: list[str], figures: _Figures) -> Section:
    """The PNGs of the figures folder that no run names, grouped by the topic their name starts with."""
    if not others:
        return [], []
    note = f"Figures in {img_dir.name}/ that no run names."
    md, body = ["## Other figures", "", note, ""], [f"<h2>Other figures</h2><p>{html.escape(note)}</p>"]
    groups: dict[str, list[Path]] = {}
    for src in others:
        groups.setdefault(_prefix_group(src.name, topics), []).append(src)
    for group in sorted(groups, key=lambda g: (g == "other", g)):
        title = TITLES.get(group, group)
        md += [f"### {title}", ""]
        body.append(f"<h3>{html.escape(title)}</h3>")
        for src in groups[group]:
            m, b = _image(figures.copy(src), src, src.stem)
            md += m
            body += b
    return md, body


def _list_section(title: str, items: list[str]) -> Section:
    return ([f"## {title}", ""] + [f"- {i}" for i in items] + [""],
            [f"<h2>{html.escape(title)}</h2><ul>" + "".join(f"<li>{html.escape(i)}</li>" for i in items) + "</ul>"])


def build(runs: str | Path, out: str | Path, packages: dict[str, str],
          img: str | Path | None = None) -> dict[str, Path]:
    """Write ``out/index.html`` and ``out/report.md`` from every run under ``runs``. ``img`` is a
    folder of figures, every PNG of which is shown (default: the ``img`` folder beside ``runs``,
    if there is one); those that no run names go under "Other figures"."""
    runs_dir = Path(runs)
    data = load_runs(runs_dir)
    if img is not None and not Path(img).is_dir():
        raise InputError("figures folder not found (expected a folder of PNGs, --img)", source=str(img))
    img_dir = Path(img) if img is not None else runs_dir.resolve().parent / "img"
    img_dir = img_dir if img_dir.is_dir() else None
    pops = population_runs(data, runs_dir)
    out = ensure_writable_dir(out)
    figures = _Figures(runs_dir, img_dir, out)
    sections = [(["# graspchain reproduction report", ""], ["<h1>graspchain reproduction report</h1>"]),
                _population_section(pops)]
    shown: set[Path] = set()
    for topic in sorted(data, key=lambda t: (list(TITLES).index(t) if t in TITLES else 99, t)):
        section, found = _run_section(topic, data[topic], figures)
        sections.append(section)
        shown.update(found)
    if img_dir is not None:
        others = [p for p in (q.resolve() for q in sorted(img_dir.rglob("*.png"))) if p not in shown]
        topics = sorted(set(TITLES) | {t for t in data if "/" not in t})
        sections.append(_other_figures_section(others, img_dir, topics, figures))
    seeds = {(topic if k in ("seed", "seeds") else f"{topic} {k}"): v
             for topic, d in data.items() for k, v in _seeds(d).items()}
    sections.append(_list_section("Package versions", [f"{k} {v}" for k, v in sorted(packages.items())]))
    sections.append(_list_section("Seeds used", [f"{k}: {json.dumps(v)}" for k, v in sorted(seeds.items())]))
    style = ("body{font-family:sans-serif;max-width:1100px;margin:2em auto}table{border-collapse:collapse;margin:1em 0}"
             "td,th{border:1px solid #ccc;padding:3px 8px;font-size:13px;vertical-align:top}th{text-align:left}")
    page = f"<!doctype html><html><head><meta charset='utf-8'><title>graspchain report</title><style>{style}</style>" \
           f"</head><body>{''.join(b for _, body in sections for b in body)}</body></html>\n"
    paths = {"html": out / "index.html", "markdown": out / "report.md"}
    atomic_write_text(paths["html"], page)
    atomic_write_text(paths["markdown"], "\n".join(line for md, _ in sections for line in md))
    return paths
