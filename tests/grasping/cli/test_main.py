"""CLI behaviour through a real process: one-line errors, exit codes, JSON on stdout."""

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]


def run(*args, cwd=ROOT):
    return subprocess.run([sys.executable, "-m", "grasping.cli.main", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=300)


def test_objects_list_json():
    proc = run("objects", "list", "--json")
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)  # exactly one JSON document on stdout
    names = {row["name"] for row in data["presets"]}
    assert {"bottle-a", "business-card", "paper-cup", "cup"} <= names
    row = next(r for r in data["presets"] if r["name"] == "paper-cup")
    assert row["mass_kg"] == 0.31 and row["family"] == "frustum"


def test_objects_list_table():
    proc = run("objects", "list")
    assert proc.returncode == 0 and "bottle-a" in proc.stdout and "grasp_radius 22.5 mm" in proc.stdout


def test_bad_input_is_one_line_exit_2(tmp_path):
    spec = tmp_path / "bad.toml"
    spec.write_text('kind = "tabletop"\nname = "x"\nscenes = "many"\n')
    for args in (["dataset", "generate", str(spec), "--out", str(tmp_path / "o")],
                 ["dataset", "generate", str(tmp_path / "missing.toml"), "--out", str(tmp_path / "o")],
                 ["dataset", "generate", str(ROOT / "datasets/tabletop-small.toml"), "--out", "/proc/forbidden"],
                 ["dataset", "generate", str(ROOT / "datasets/tabletop-small.toml"), "--out", str(tmp_path),
                  "--workers", "0"],
                 ["objects", "frobnicate"]):
        proc = run(*args)
        assert proc.returncode == 2, (args, proc.stderr)
        lines = proc.stderr.strip().splitlines()
        assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
    assert "field 'scenes'" in run("dataset", "generate", str(spec), "--out", str(tmp_path / "o")).stderr


def test_demo_writes_rgbd(tmp_path):
    proc = run("demo", "--out", str(tmp_path), "--parts", "", "--json")  # scene, perception and plans only
    assert proc.returncode == 0, proc.stderr
    result = json.loads(proc.stdout)
    camera = json.loads((tmp_path / "camera.json").read_text())
    assert set(camera) == {"cam_K", "depth_scale", "cam_R_w2c", "cam_t_w2c", "width", "height"}
    import cv2

    depth = cv2.imread(str(tmp_path / "depth.png"), cv2.IMREAD_UNCHANGED)
    rgb = cv2.imread(str(tmp_path / "rgb.png"), cv2.IMREAD_UNCHANGED)
    assert depth.dtype.name == "uint16" and rgb.shape == (480, 640, 3) and depth.shape == (480, 640)
    assert result["truth"]["bottle"]["name"] == "bottle-d" and result["achieved"] == {}
    assert {o["class"] for o in result["infer"]["objects"]} == {"bottle", "sheet"}


def test_a_closed_pipe_ends_quietly():
    import subprocess

    proc = subprocess.Popen([sys.executable, "-m", "grasping.cli.main", "objects", "list"], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()  # the reader is gone before the command writes (like `| head -0`)
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=60) == 141 and "Traceback" not in err
