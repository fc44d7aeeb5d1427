import json

import numpy as np
import pytest

from graspchain.errors import InputError
from grasping.report import COMPARISONS, Row, build


def test_report_from_a_small_run_folder(tmp_path, monkeypatch):
    runs = tmp_path / "runs"
    runs.mkdir()
    (runs / "foundation.json").write_text(json.dumps({
        "render_ms_640x480_median": 91.5, "settle_max_speed_mps": 1e-5, "seed": 7,
        "depth_noise": [{"camera": "a", "distance_m": 0.5, "measured_std_mm": 0.9}]}))
    (runs / "custom.json").write_text(json.dumps({"success_rate": 0.96, "plots": ["custom-trace.png"],
                                                  "runs": [{"trials": 2}, {"trials": 5}],
                                                  "seed": {"tpr": 0.82}, "efficiency": {"seeds": [0, 1]}}))
    import cv2

    cv2.imwrite(str(runs / "custom-trace.png"), np.zeros((4, 4, 3), np.uint8))
    monkeypatch.setitem(COMPARISONS, "custom", [
        Row("success", "88 %", ("success_rate",), "", 100.0),
        Row("trials per run", "2, 6", ("runs",), reduce=lambda runs: ", ".join(str(r["trials"]) for r in runs)),
        Row("missing figure", "1", ("nothing", "here"))])
    paths = build(runs, tmp_path / "report", {"graspchain": "0.1.0"})
    md = paths["markdown"].read_text()
    assert "| render 640x480 (median) | about 85 ms (our notes) | 91.5 ms |" in md
    assert "| success | 88 % | 96 |" in md
    assert "| trials per run | 2, 6 | 2, 5 |" in md and "| missing figure | 1 | — |" in md
    assert "img/custom-trace.png" in md and (tmp_path / "report/img/custom-trace.png").is_file()
    assert "measured_std_mm" in md and "graspchain 0.1.0" in md and '"foundation": 7' not in md
    assert "foundation: 7" in md and "custom efficiency.seeds: [0, 1]" in md
    assert "- custom: " not in md  # a paper's numbers under "seed" are not a random seed
    page = paths["html"].read_text()
    assert page.startswith("<!doctype html>") and "<td>91.5 ms</td>" in page


def test_report_refuses_empty_or_bad_runs(tmp_path):
    with pytest.raises(InputError, match="not found"):
        build(tmp_path / "none", tmp_path / "r", {})
    (tmp_path / "runs").mkdir()
    with pytest.raises(InputError, match="no <topic>.json"):
        build(tmp_path / "runs", tmp_path / "r", {})
    (tmp_path / "runs" / "x.json").write_text("[1, 2]")
    with pytest.raises(InputError, match="one JSON object"):
        build(tmp_path / "runs", tmp_path / "r", {})


def test_every_comparison_row_finds_its_figure_in_the_committed_runs():
    from pathlib import Path

    from grasping.report import _lookup, load_runs

    runs = load_runs(Path(__file__).resolve().parents[2] / "docs" / "runs")
    missing = [(topic, row.label) for topic, rows in COMPARISONS.items() if topic in runs
               for row in rows if _lookup(runs[topic], row.path) is None]
    assert missing == []


def _png(path):
    import cv2

    path.parent.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(path), np.zeros((4, 4, 3), np.uint8))


def _docs(tmp_path):
    """A docs folder: runs/ (nested plot references, an extra/ run) and img/ (one PNG no run names)."""
    docs = tmp_path / "docs"
    long = [round(0.001 * k + 1e-7, 9) for k in range(60)]  # far over the old 120-character cut
    (docs / "runs" / "extra").mkdir(parents=True)
    (docs / "runs" / "bottle.json").write_text(json.dumps({"plots": ["docs/img/bottle_fig3.png"], "curve": long}))
    (docs / "runs" / "stability.json").write_text(json.dumps({
        "estimators": {"plots": ["docs/img/stability_roc.png"], "chosen": {"sets": {"unseen": {"tpr": 0.9595103}}}},
        "table2": {"objects": [{"object": "cup", "plots": ["docs/img/stability_table2.png"], "mean_g": 465.123456}]},
        "rows": [{"object": "box", "mean_g": 363.000001}]}))
    (docs / "runs" / "extra" / "sheet-fixed-lift.json").write_text(json.dumps({"successes": 42, "note": "x" * 300}))
    for name in ("bottle_fig3", "stability_roc", "stability_table2", "sheet-backcam", "zz_loose"):
        _png(docs / "img" / f"{name}.png")
    return docs, long


def test_report_shows_every_image_and_every_value_in_full(tmp_path):
    docs, long = _docs(tmp_path)
    paths = build(docs / "runs", tmp_path / "report", {})
    md, page = paths["markdown"].read_text(), paths["html"].read_text()
    for png in sorted((docs / "img").glob("*.png")):
        assert f"img/{png.name}" in md and f"img/{png.name}" in page, png.name
        assert (tmp_path / "report" / "img" / png.name).is_file()
    assert md.count("(img/stability_roc.png)") == 1  # named by a run: shown in its section, not again
    other = md[md.index("## Other figures"):]
    assert "img/sheet-backcam.png" in other and "img/zz_loose.png" in other and "img/bottle_fig3.png" not in other
    order = [other.index(s) for s in ("### Seed 003", "sheet-backcam", "### other", "zz_loose")]
    assert order == sorted(order)  # grouped by topic prefix, the rest last
    assert "## extra/sheet-fixed-lift" in md and "<h2>extra/sheet-fixed-lift</h2>" in page
    assert json.dumps(long) in md and json.dumps(long) in page and "x" * 300 in md
    assert "- tpr: 0.9595103" in md and "    - mean_g: 465.123456" in md  # nested: an indented list
    assert "| object | mean_g |" in md and "| box | 363.000001 |" in md  # rows of leaves: a table
    assert "<details><summary>" in page and "0.9595103" in page
    assert "no population runs yet" in md and "no population runs yet" in page


def test_report_img_folder_option_and_missing_figures(tmp_path):
    docs, _ = _docs(tmp_path)
    other = tmp_path / "figs"
    _png(other / "scale_costs.png")
    (docs / "runs" / "scale.json").write_text(json.dumps({"plots": ["nowhere/gone.png"]}))
    md = build(docs / "runs", tmp_path / "report", {}, img=other)["markdown"].read_text()
    assert "img/scale_costs.png" in md and "img/sheet-backcam.png" not in md  # --img replaces docs/img
    assert "img/stability_roc.png" in md  # named by a run, found beside the runs folder all the same
    assert "figure not found: nowhere/gone.png" in md
    with pytest.raises(InputError, match="figures folder not found"):
        build(docs / "runs", tmp_path / "report", {}, img=tmp_path / "none")


def _outcome(name, successes, trials, low, high):
    return {"name": name, "successes": successes, "trials": trials, "rate": successes / trials, "wilson95": [low, high]}


def test_report_population_runs_per_task_with_the_seed_number(tmp_path):
    runs = tmp_path / "runs"
    runs.mkdir()
    (runs / "population-pour-test.json").write_text(json.dumps({
        "task": "pour", "split": "test", "n_objects": 50, "method": _outcome("global-bo", 45, 50, 0.786, 0.957),
        "baseline": _outcome("nearest-radius", 30, 50, 0.462, 0.724), "objects": [{"name": "p-0", "params": {}}]}))
    (runs / "reactive-population.json").write_text(json.dumps({  # found by its shape, whatever its name
        "task": "reactive", "split": "val", "n_objects": 20, "method": _outcome("G_opt", 19, 20, 0.764, 0.991),
        "baseline": _outcome("fixed-force", 12, 20, 0.387, 0.781)}))
    paths = build(runs, tmp_path / "report", {})
    md, page = paths["markdown"].read_text(), paths["html"].read_text()
    assert "no population runs yet" not in md
    pour = next(line for line in md.splitlines() if line.startswith("| pour |"))
    assert pour == ("| pour | population-pour-test | test | 50 | global-bo: 45/50 = 90.0 % (95 % Wilson 78.6-95.7 %) | "
                    "nearest-radius: 30/50 = 60.0 % (95 % Wilson 46.2-72.4 %) | 88 % (target >= 95 %) |")
    reactive = next(line for line in md.splitlines() if line.startswith("| reactive |"))
    assert "G_opt: 19/20 = 95.0 % (95 % Wilson 76.4-99.1 %)" in reactive and reactive.endswith("| — |")
    assert md.index("| pour |") < md.index("| reactive |") and "<td>88 % (target &gt;= 95 %)</td>" in page
    assert "## population-pour-test" in md  # and its own section with every figure


def test_report_refuses_a_population_file_of_another_shape(tmp_path):
    (tmp_path / "runs").mkdir()
    (tmp_path / "runs" / "population-sheet.json").write_text(json.dumps({"task": "sheet", "method": {}}))
    with pytest.raises(InputError, match="population run.*wilson95") as err:
        build(tmp_path / "runs", tmp_path / "r", {})
    assert "population-sheet.json" in str(err.value)


def test_population_seed_rows_name_comparison_rows():
    from grasping.report import POPULATION_SEEDS

    labels = {(topic, row.label) for topic, rows in COMPARISONS.items() for row in rows}
    assert set(POPULATION_SEEDS.values()) <= labels


def test_report_of_the_committed_runs_shows_every_committed_figure(tmp_path):
    from pathlib import Path

    docs = Path(__file__).resolve().parents[2] / "docs"
    paths = build(docs / "runs", tmp_path / "report", {})
    md, page = paths["markdown"].read_text(), paths["html"].read_text()
    pngs = sorted(p.name for p in (docs / "img").glob("*.png"))
    assert len(pngs) >= 16 and all(f"img/{n}" in md and f"img/{n}" in page for n in pngs)
    extra = sorted(p.stem for p in (docs / "runs" / "extra").glob("*.json"))
    assert extra and all(f"## extra/{name}\n" in md for name in extra)
    assert "figure not found" not in md
