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
