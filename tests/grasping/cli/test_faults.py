"""The fault and bad-input matrix: every command, fed missing, empty, truncated, wrong-typed and
hostile inputs, answers with one line on stderr naming what is wrong and exit code 2, writes
nothing and never shows a traceback."""

from __future__ import annotations

import json
import shutil
import struct
import zlib
from pathlib import Path

import pytest

from grasping.cli.main import main

ROOT = Path(__file__).resolve().parents[3]
TRAINED = ROOT / "trained"


def run(argv, capsys):
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:  # argparse usage errors
        code = exc.code
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def png_header_only(path: Path, width: int, height: int) -> Path:
    """A PNG whose IHDR claims width x height but holds one tiny IDAT (a decompression bomb shape)."""
    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(b"\0" * 16))
                     + chunk(b"IEND", b""))
    return path


@pytest.fixture(scope="module")
def rgbd(tmp_path_factory):
    """A real rendered demo image (rgb.png, depth.png, camera.json)."""
    from grasping.demo import render_demo_scene, write_rgbd

    folder = tmp_path_factory.mktemp("rgbd")
    scene = render_demo_scene(seed=3)
    try:
        write_rgbd(folder, scene.rgb, scene.depth, scene.camera)
    finally:
        scene.world.close()
    return folder


def corrupt_copy(src: Path, dst: Path, mode: str) -> Path:
    """Copy a model (.npz/.pt + .json) to ``dst`` and damage it: flip a byte, truncate the array
    file, or claim another format version."""
    shutil.copyfile(src, dst)
    shutil.copyfile(src.with_suffix(".json"), dst.with_suffix(".json"))
    if mode == "flip":
        data = bytearray(dst.read_bytes())
        data[len(data) // 2] ^= 0xFF
        dst.write_bytes(bytes(data))
    elif mode == "truncate":
        dst.write_bytes(dst.read_bytes()[: len(dst.read_bytes()) // 3])
    elif mode == "version":
        meta = json.loads(dst.with_suffix(".json").read_text())
        meta["format_version"] = 999
        dst.with_suffix(".json").write_text(json.dumps(meta))
    return dst


def assert_one_line_error(code, out, err, *needles):
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    for needle in needles:
        assert needle in err, err
    assert out == ""


# -- infer -----------------------------------------------------------------------------------------
def test_infer_hostile_png_header(tmp_path, rgbd, capsys):
    bomb = png_header_only(tmp_path / "bomb.png", 100000, 100000)
    code, out, err = run(["infer", "--rgb", bomb, "--depth", rgbd / "depth.png", "--camera", rgbd / "camera.json"], capsys)
    assert_one_line_error(code, out, err, "bomb.png")


@pytest.mark.parametrize("content", [b"", b"\x89PNG\r\n\x1a\n\0\0", b"not a png at all"])
def test_infer_empty_or_truncated_depth(tmp_path, rgbd, capsys, content):
    bad = tmp_path / "depth.png"
    bad.write_bytes(content)
    code, out, err = run(["infer", "--rgb", rgbd / "rgb.png", "--depth", bad, "--camera", rgbd / "camera.json"], capsys)
    assert_one_line_error(code, out, err, "depth.png")


@pytest.mark.parametrize("edit, needle", [
    (lambda c: c.update(extra_key=1), "extra_key"),
    (lambda c: c.pop("cam_K"), "cam_K"),
    (lambda c: c.update(cam_K="9 numbers"), "cam_K"),
    (lambda c: c.update(depth_scale=float("nan")), "depth_scale"),
])
def test_infer_camera_json_extra_missing_wrong_typed(tmp_path, rgbd, capsys, edit, needle):
    cam = json.loads((rgbd / "camera.json").read_text())
    edit(cam)
    path = tmp_path / "camera.json"
    path.write_text(json.dumps(cam, allow_nan=True))
    code, out, err = run(["infer", "--rgb", rgbd / "rgb.png", "--depth", rgbd / "depth.png", "--camera", path], capsys)
    assert_one_line_error(code, out, err, "camera.json", needle)


@pytest.mark.parametrize("mode", ["flip", "truncate", "version"])
def test_infer_with_a_corrupt_or_foreign_model(tmp_path, rgbd, capsys, mode):
    model = corrupt_copy(TRAINED / "global-bo.npz", tmp_path / "global-bo.npz", mode)
    code, out, err = run(["infer", "--rgb", rgbd / "rgb.png", "--depth", rgbd / "depth.png", "--camera",
                          rgbd / "camera.json", "--global-model", model, "--out", tmp_path / "r.json"], capsys)
    assert_one_line_error(code, out, err, "global-bo")
    assert not (tmp_path / "r.json").exists()


def test_infer_scene_folder_with_a_file_deleted(tmp_path, capsys):
    from grasping.dataset.runner import run_job
    from grasping.dataset.spec import load_job

    import dataclasses

    spec = dataclasses.replace(load_job(ROOT / "datasets" / "tabletop-small.toml"), scenes=1)
    run_job(spec, tmp_path / "ds", progress=False)
    scene = tmp_path / "ds" / "train" / "000000"
    (scene / "depth" / "000000.png").unlink()
    code, out, err = run(["infer", "--scene", scene], capsys)
    assert_one_line_error(code, out, err, "000000.png")


# -- models of the other commands ------------------------------------------------------------------
@pytest.mark.parametrize("mode", ["flip", "version"])
def test_eval_commands_refuse_corrupt_models(tmp_path, capsys, mode):
    gmm = corrupt_copy(TRAINED / "stability-gmm.npz", tmp_path / "stability-gmm.npz", mode)
    code, out, err = run(["eval", "adaptation", "--object", "cup", "--runs", "1", "--model", gmm, "--json"], capsys)
    assert_one_line_error(code, out, err, "stability-gmm")
    bo = corrupt_copy(TRAINED / "global-bo.npz", tmp_path / "global-bo.npz", mode)
    code, out, err = run(["eval", "bottle", "--bottle", "bottle-d", "--model", bo, "--json"], capsys)
    assert_one_line_error(code, out, err, "global-bo")


# -- wrong values, missing and empty inputs ----------------------------------------------------------
@pytest.mark.parametrize("argv, needle", [
    (["train", "bo", "--bottle", "bottle-z"], "bottle-z"),
    (["eval", "grid", "--bottle", "cola-can"], "cola-can"),
    (["eval", "bottle", "--bottle", "bottle-d", "--theta", "99", "1", "1", "0"], "theta"),
    (["eval", "rotation", "--pocket", "9"], "pocket"),
    (["eval", "sheet", "--object", "no-such-sheet"], "no-such-sheet"),
    (["eval", "adaptation", "--object", "no-such-object"], "no-such-object"),
    (["train", "stability", "--data", "/nonexistent/tactile"], "/nonexistent/tactile"),
    (["eval", "stability", "--data", "/nonexistent/tactile"], "/nonexistent/tactile"),
    (["train", "keystate", "--data", "/nonexistent/demos"], "/nonexistent/demos"),
    (["train", "global", "--logs", "/nonexistent/a.jsonl"], "/nonexistent/a.jsonl"),
    (["report", "--runs", "/nonexistent/runs"], "/nonexistent/runs"),
    (["objects", "list", "--bogus"], "--bogus"),
])
def test_bad_values_and_missing_inputs(argv, needle, capsys):
    code, out, err = run(argv, capsys)
    assert_one_line_error(code, out, err, needle)


def test_empty_inputs(tmp_path, capsys):
    empty = tmp_path / "empty"
    empty.mkdir()
    for argv in (["train", "stability", "--data", empty], ["train", "keystate", "--data", empty],
                 ["report", "--runs", empty]):
        code, out, err = run(argv, capsys)
        assert_one_line_error(code, out, err, "empty")
    spec = tmp_path / "job.toml"
    spec.write_text("")
    code, out, err = run(["dataset", "generate", spec, "--out", tmp_path / "o"], capsys)
    assert_one_line_error(code, out, err, "job.toml")


def test_truncated_job_spec_writes_nothing(tmp_path, capsys):
    text = (ROOT / "datasets" / "tabletop-small.toml").read_text()
    spec = tmp_path / "job.toml"
    spec.write_text(text[: len(text) // 2].rsplit("\n", 1)[0] + "\nscene = {\n")
    code, out, err = run(["dataset", "generate", spec, "--out", tmp_path / "o"], capsys)
    assert_one_line_error(code, out, err, "job.toml")
    assert not (tmp_path / "o").exists()


def test_unwritable_outputs(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    code, out, err = run(["demo", "--out", blocker], capsys)
    assert_one_line_error(code, out, err, str(blocker))
    assert blocker.read_text() == "x"


# -- infer outputs: both or neither, links followed, names checked up front -----------------------------
def _infer_argv(rgbd, *extra):
    return ["infer", "--rgb", rgbd / "rgb.png", "--depth", rgbd / "depth.png", "--camera", rgbd / "camera.json",
            "--no-plans", *extra]


def test_infer_refuses_an_unknown_overlay_extension_up_front(tmp_path, rgbd, capsys):
    code, out, err = run(_infer_argv(rgbd, "--out", tmp_path / "r.json", "--overlay", tmp_path / "o.jpg"), capsys)
    assert_one_line_error(code, out, err, "o.jpg", ".png")
    assert list(tmp_path.iterdir()) == []


def test_infer_writes_out_and_overlay_both_or_neither(tmp_path, rgbd, capsys):
    blocker = tmp_path / "blocker"
    blocker.write_text("a file")
    code, out, err = run(_infer_argv(rgbd, "--out", tmp_path / "r.json", "--overlay", blocker / "o.png"), capsys)
    assert_one_line_error(code, out, err, str(blocker / "o.png"))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["blocker"]
    target = tmp_path / "real.json"
    (tmp_path / "link.json").symlink_to(target)
    code, out, err = run(_infer_argv(rgbd, "--out", tmp_path / "link.json", "--overlay", tmp_path / "o.png"), capsys)
    assert code == 0, err
    assert (tmp_path / "link.json").is_symlink() and json.loads(target.read_text()) == json.loads(out)
    assert (tmp_path / "o.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_infer_hostile_inputs_in_real_processes(tmp_path, rgbd):
    import subprocess
    import sys

    cam = json.loads((rgbd / "camera.json").read_text())
    cases = []
    for name, edit in (("'cam_K' fx", {"cam_K": [1e-300, 0, 319.5, 0, 1e-300, 239.5, 0, 0, 1]}),
                       ("'cam_t_w2c'[0]", {"cam_t_w2c": [v * 1e300 for v in cam["cam_t_w2c"]]}),
                       ("'depth_scale'", {"depth_scale": 1e-300})):
        path = tmp_path / f"{len(cases)}.json"
        path.write_text(json.dumps({**cam, **edit}))
        cases.append((["--camera", path, "--depth", rgbd / "depth.png"], name))
    deep = tmp_path / "deep.json"
    deep.write_text("[" * 100_000 + "]" * 100_000)
    cases.append((["--camera", deep, "--depth", rgbd / "depth.png"], "too deeply"))
    cut = tmp_path / "cut.png"
    cut.write_bytes((rgbd / "depth.png").read_bytes()[:-20])
    cases.append((["--camera", rgbd / "camera.json", "--depth", cut], "cannot be decoded"))
    for args, needle in cases:
        proc = subprocess.run([sys.executable, "-m", "grasping.cli.main", "infer", "--rgb", str(rgbd / "rgb.png"),
                               "--no-plans", *map(str, args)], cwd=ROOT, capture_output=True, text=True, timeout=120)
        lines = proc.stderr.strip().splitlines()
        assert proc.returncode == 2 and len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
        assert needle in lines[0] and proc.stdout == ""
