"""``graspchain infer`` end to end on rendered scenes, and every bad input: one line naming the
file, exit code 2, no traceback."""

import json
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

from grasping.cli.main import main
from tests.perception.conftest import render_scene

ROOT = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="module")
def scene():
    from sim.objects import get

    objs = [(get("bottle-a"), (-0.04, 0.04), 0.3, (0.2, 0.5, 0.9, 1.0)),
            (get("pattern-sheet"), (0.08, -0.06), 0.8, (0.9, 0.8, 0.2, 1.0))]
    return objs, render_scene(objs, distance=0.8, elevation_deg=50.0, azimuth_deg=-15.0, seed=12)


@pytest.fixture()
def files(scene, tmp_path):
    return scene[1].write(tmp_path / "in")


def _run(capsys, *args):
    code = main(["infer", *map(str, args)])
    out, err = capsys.readouterr()
    return code, out, err


def test_two_objects_end_to_end(scene, tmp_path):
    """Through a real process: the JSON on stdout, --out and --overlay, with tolerances."""
    objs, rendered = scene
    paths = rendered.write(tmp_path / "in")
    out_json, overlay = tmp_path / "result.json", tmp_path / "overlay.png"
    proc = subprocess.run([sys.executable, "-m", "grasping.cli.main", "infer", "--rgb", paths["rgb"], "--depth",
                           paths["depth"], "--camera", paths["camera"], "--out", out_json, "--overlay", overlay],
                          cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    result = json.loads(proc.stdout)
    assert json.loads(out_json.read_text()) == result
    img = cv2.imread(str(overlay))
    assert img.shape == (480, 640, 3)
    assert result["frame"] == "world" and len(result["objects"]) == 2
    bottle = next(o for o in result["objects"] if o["class"] == "bottle")
    sheet = next(o for o in result["objects"] if o["class"] == "sheet")
    spec, sheet_spec = objs[0][0], objs[1][0]
    hg, rg = spec.grasp_point()
    assert np.linalg.norm(np.asarray(bottle["position_m"]) - [-0.04, 0.04, 0.0]) < 0.002
    assert abs(bottle["height_m"] - spec.height_m) < 0.002
    assert abs(bottle["max_radius_m"] - spec.max_radius()) < 0.001
    assert abs(bottle["grasp_radius_m"] - rg) < 0.001 and abs(bottle["grasp_height_m"] - hg) < 0.008
    grasp = bottle["grasp"]  # the chain's blocks: Table 1 ranges, three fingertips
    assert grasp["model"] == "global-bo" and 0 <= grasp["thumb_rad"] <= 6.1 and 0 <= grasp["index_rad"] <= 6.7
    assert 0 <= grasp["mrl_rad"] <= 9.1 and abs(grasp["height_offset_m"]) <= 0.015 + 1e-9
    assert bottle["impedance"]["model"] == "gmm-stability" and len(bottle["impedance"]["stiffness"]) == 3
    gt = rendered.labels[1]
    assert np.linalg.norm(np.asarray(sheet["center_m"]) - gt["center_m"]) < 0.002
    yaw_err = (sheet["yaw_rad"] - gt["yaw_rad"] + np.pi / 2) % np.pi - np.pi / 2
    assert abs(np.degrees(yaw_err)) < 1.0
    np.testing.assert_allclose(sheet["size_m"][:2], sheet_spec.size_m[:2], atol=0.0015)


def test_scene_folder(scene, tmp_path, capsys):
    from grasping.dataset import bop

    rendered = scene[1]
    d = tmp_path / "000000"
    (d / "rgb").mkdir(parents=True)
    (d / "depth").mkdir()
    (d / "rgb" / "000003.png").write_bytes(bop.rgb_png(rendered.rgb))
    (d / "depth" / "000003.png").write_bytes(bop.depth_png(rendered.depth))
    cam = bop.camera_entry(rendered.K, rendered.R, rendered.t, 640, 480)
    (d / "scene_camera.json").write_text(json.dumps({"3": cam}))
    code, out, err = _run(capsys, "--scene", d, "--view", 3)
    assert code == 0, err
    assert sorted(o["class"] for o in json.loads(out)["objects"]) == ["bottle", "sheet"]
    code, out, err = _run(capsys, "--scene", d)
    assert code == 2 and "rgb/000000.png: RGB image not found" in err
    (d / "rgb" / "000000.png").write_bytes(bop.rgb_png(rendered.rgb))
    (d / "depth" / "000000.png").write_bytes(bop.depth_png(rendered.depth))
    code, out, err = _run(capsys, "--scene", d)
    assert code == 2 and "scene_camera.json: no view 0 (expected one of: 3)" in err


def test_empty_table(tmp_path, capsys):
    paths = render_scene([], seed=13).write(tmp_path)
    code, out, err = _run(capsys, "--rgb", paths["rgb"], "--depth", paths["depth"], "--camera", paths["camera"])
    assert code == 0 and json.loads(out) == {"frame": "world", "objects": []}


def _bad(capsys, files, expected, **override):
    paths = {**files, **override}
    code, out, err = _run(capsys, "--rgb", paths["rgb"], "--depth", paths["depth"], "--camera", paths["camera"])
    assert code == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    for part in expected:
        assert part in lines[0], lines[0]


def test_missing_file(capsys, files, tmp_path):
    _bad(capsys, files, [str(tmp_path / "nope.png"), "not found"], rgb=tmp_path / "nope.png")
    _bad(capsys, files, [str(tmp_path / "nope.json"), "not found"], camera=tmp_path / "nope.json")


def test_rgb_not_8bit_3_channel(capsys, files, tmp_path):
    p = tmp_path / "grey.png"
    cv2.imwrite(str(p), np.zeros((480, 640), np.uint8))
    _bad(capsys, files, [str(p), "expected an 8-bit 3-channel RGB PNG"], rgb=p)
    p16 = tmp_path / "rgb16.png"
    cv2.imwrite(str(p16), np.zeros((480, 640, 3), np.uint16))
    _bad(capsys, files, [str(p16), "16-bit RGB"], rgb=p16)


def test_depth_not_16bit_or_of_another_size(capsys, files, tmp_path):
    p8 = tmp_path / "d8.png"
    cv2.imwrite(str(p8), np.ones((480, 640), np.uint8))
    _bad(capsys, files, [str(p8), "expected a 16-bit single-channel PNG"], depth=p8)
    small = tmp_path / "small.png"
    cv2.imwrite(str(small), np.ones((240, 320), np.uint16))
    _bad(capsys, files, [str(small), "320x240", "expected 640x480"], depth=small)


def _camera_with(files, tmp_path, name, change):
    entry = json.loads(Path(files["camera"]).read_text())
    change(entry)
    p = tmp_path / name
    p.write_text(json.dumps(entry) if isinstance(entry, dict) else entry)
    return p


def test_camera_missing_cam_k_or_bad_focal_length(capsys, files, tmp_path):
    p = _camera_with(files, tmp_path, "nok.json", lambda e: e.pop("cam_K"))
    _bad(capsys, files, [str(p), "'cam_K' is missing"], camera=p)
    p = _camera_with(files, tmp_path, "f0.json", lambda e: e["cam_K"].__setitem__(0, 0.0))
    _bad(capsys, files, [str(p), "positive focal lengths"], camera=p)
    p = _camera_with(files, tmp_path, "extra.json", lambda e: e.__setitem__("fov", 60))
    _bad(capsys, files, [str(p), "unknown key(s) 'fov'"], camera=p)


def test_non_finite_values(capsys, files, tmp_path):
    p = tmp_path / "nan.json"
    p.write_text(Path(files["camera"]).read_text().replace('"depth_scale": 0.1', '"depth_scale": NaN'))
    _bad(capsys, files, [str(p), "finite"], camera=p)


def test_all_zero_depth(capsys, files, tmp_path):
    p = tmp_path / "zero.png"
    cv2.imwrite(str(p), np.zeros((480, 640), np.uint16))
    _bad(capsys, files, [str(p), "all pixels are 0"], depth=p)


def test_no_table_plane(capsys, files, tmp_path):
    rng = np.random.default_rng(0)
    p = tmp_path / "noise.png"
    cv2.imwrite(str(p), rng.integers(5000, 30000, (480, 640)).astype(np.uint16))
    _bad(capsys, files, [str(p), "no table plane"], depth=p)


def test_camera_looking_away(capsys, tmp_path):
    from sim.camera import look_at

    R, t = look_at([0.0, -0.3, -0.35], [0.0, 0.1, -0.04])  # under the table, looking up at it
    paths = render_scene([], R=R, t=t, seed=14).write(tmp_path)
    _bad(capsys, paths, [str(paths["depth"]), "camera looking away from the table"])


def test_usage_errors(capsys, files, tmp_path):
    code, out, err = _run(capsys, "--rgb", files["rgb"])
    assert code == 2 and "missing --depth, --camera" in err
    code, out, err = _run(capsys, "--scene", tmp_path / "nowhere")
    assert code == 2 and "scene folder not found" in err
    code, out, err = _run(capsys, "--scene", tmp_path, "--rgb", files["rgb"])
    assert code == 2 and "not both" in err


@pytest.mark.slow
def test_sheet_grasp_block_from_the_back_image(files, tmp_path, capsys):
    """With the soft gripper's back IR image at the lock depth, sheets get the AE+GRNN block
    (the same close distance the learned initial grasp uses); a wrong image is one line, exit 2."""
    from grasping.sheet.models import SheetModels
    from sim.objects import get
    from sim.tasks.sheet import Episode, SheetScene, SheetTaskConfig

    config = SheetTaskConfig()
    scene = SheetScene(get("pattern-sheet"), Episode.draw(get("pattern-sheet"), config, np.random.default_rng(5)),
                       config, seed=5)
    try:
        scene.execute("down", config.approach_height_m - config.down_height_m)
        image = scene.back_image()
    finally:
        scene.close()
    back = tmp_path / "back.png"
    cv2.imwrite(str(back), image)
    code, out, err = _run(capsys, "--rgb", files["rgb"], "--depth", files["depth"], "--camera", files["camera"],
                          "--sheet-back-image", back)
    assert code == 0, err
    sheet = next(o for o in json.loads(out)["objects"] if o["class"] == "sheet")
    assert sheet["grasp"]["model"] == "ae-grnn"
    assert sheet["grasp"]["close_distance_m"] == pytest.approx(SheetModels.load().close_distance(image))
    assert 0.0 <= sheet["grasp"]["close_distance_m"] <= 0.05
    cv2.imwrite(str(back), image[:100])
    code, out, err = _run(capsys, "--rgb", files["rgb"], "--depth", files["depth"], "--camera", files["camera"],
                          "--sheet-back-image", back)
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1 and "back.png" in err


HEAVY = ("sim", "pybullet", "trimesh", "torch", "ray", "sklearn", "scipy")


def _modules_at_exit(tmp_path, *args) -> set[str]:
    """Top-level package names in ``sys.modules`` when a ``graspchain infer`` process exits."""
    listing = tmp_path / "modules.json"
    code = ("import atexit, json, runpy, sys\n"
            f"atexit.register(lambda: open({str(listing)!r}, 'w').write(json.dumps(sorted(sys.modules))))\n"
            f"sys.argv = ['graspchain', 'infer', *{[str(a) for a in args]!r}]\n"
            "runpy.run_module('grasping.cli.main', run_name='__main__')\n")
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["objects"]
    return set(json.loads(listing.read_text()))


def test_infer_loads_no_simulator_nor_heavy_library(files, tmp_path):
    """The inference path: perception, the choice table and the GMM in numpy; no simulator,
    no scipy (the global model is checked, not built, where its choice table answers), and
    only the infer command module; torch only for the sheets' learned grasp (which also loads
    the sheet models' scikit-learn and scipy)."""
    base = ("--rgb", files["rgb"], "--depth", files["depth"], "--camera", files["camera"])
    loaded = _modules_at_exit(tmp_path, *base)
    tops = {m.split(".")[0] for m in loaded}
    assert not tops & set(HEAVY), sorted(tops & set(HEAVY))
    assert "grasping.cli.infer" in loaded and "grasping.cli.stability" not in loaded
    back = tmp_path / "back.png"
    cv2.imwrite(str(back), np.full((192, 256), 90, np.uint8))
    tops = {m.split(".")[0] for m in _modules_at_exit(tmp_path, *base, "--sheet-back-image", back)}
    assert "torch" in tops and not tops & {"sim", "pybullet", "trimesh", "ray"}, sorted(tops & set(HEAVY))


# -- the camera forms, JPEG colour, float depth and --cloud ----------------------------------------
def _infer_json(capsys, files, **override):
    paths = {**files, **override}
    code, out, err = _run(capsys, "--rgb", paths["rgb"], "--depth", paths["depth"], "--camera", paths["camera"],
                          "--no-plans")
    assert code == 0, err
    return json.loads(out)


def _classes(result):
    return sorted(o["class"] for o in result["objects"])


def test_camera_forms(capsys, files, tmp_path):
    """The root camera.json and a scene_camera entry without extrinsics give the camera frame;
    the documented optional keys change nothing; an unknown key is one line naming it."""
    entry = json.loads(Path(files["camera"]).read_text())
    world = _infer_json(capsys, files)
    extra = _camera_with(files, tmp_path, "extra.json", lambda e: e.update(view_level=0, elev=50, mode=0))
    assert _infer_json(capsys, files, camera=extra) == world
    bare = _camera_with(files, tmp_path, "bare.json", lambda e: [e.pop("cam_R_w2c"), e.pop("cam_t_w2c")])
    camera = _infer_json(capsys, files, camera=bare)
    assert camera["frame"] == "camera" and _classes(camera) == ["bottle", "sheet"]
    K = entry["cam_K"]
    root = tmp_path / "camera.json"
    root.write_text(json.dumps({"cx": K[2], "cy": K[5], "fx": K[0], "fy": K[4], "depth_scale": entry["depth_scale"],
                                "width": 640, "height": 480}))
    assert _infer_json(capsys, files, camera=root) == camera
    p = _camera_with(files, tmp_path, "unknown.json", lambda e: e.__setitem__("cam_model", {}))
    _bad(capsys, files, [str(p), "unknown key(s) 'cam_model'"], camera=p)
    root.write_text(json.dumps({"cx": K[2], "cy": K[5], "fx": K[0], "fy": K[4], "width": 640, "height": 480}))
    _bad(capsys, files, [str(root), "'depth_scale' is missing", "16-bit PNG"], camera=root)


def test_jpeg_colour_and_float_depth(capsys, files, scene, tmp_path):
    rendered = scene[1]
    png = _infer_json(capsys, files)
    jpg = tmp_path / "rgb.jpg"
    cv2.imwrite(str(jpg), cv2.cvtColor(rendered.rgb, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, 92])
    result = _infer_json(capsys, files, rgb=jpg)
    assert _classes(result) == ["bottle", "sheet"]
    for a, b in zip(png["objects"], result["objects"]):
        assert a["class"] == b["class"] and abs(a.get("grasp_radius_m", 0) - b.get("grasp_radius_m", 0)) < 0.001
    from perception import io as pio

    metres = pio.depth_to_metres(pio.read_depth(files["depth"]), 0.1).astype(np.float64)
    metres[metres == 0] = np.nan
    npy = tmp_path / "depth.npy"
    np.save(npy, metres)
    root = tmp_path / "camera.json"  # no depth_scale: float metres need none
    K = json.loads(Path(files["camera"]).read_text())["cam_K"]
    root.write_text(json.dumps({"cx": K[2], "cy": K[5], "fx": K[0], "fy": K[4], "width": 640, "height": 480}))
    bare = _camera_with(files, tmp_path, "bare.json", lambda e: [e.pop("cam_R_w2c"), e.pop("cam_t_w2c")])
    assert _infer_json(capsys, files, depth=npy, camera=root) == _infer_json(capsys, files, camera=bare)
    assert _infer_json(capsys, files, depth=npy) == png  # the same metres as the PNG's: the same bytes
    bad = tmp_path / "bad.npy"
    np.save(bad, metres[:, :320])
    _bad(capsys, files, [str(bad), "320x480", "expected 640x480"], depth=bad)
    with open(bad, "wb") as fh:  # an object-array header, as np.save writes before its pickle (none written here)
        np.lib.format.write_array_header_1_0(fh, {"descr": "|O", "fortran_order": False, "shape": (1, 1)})
    _bad(capsys, files, [str(bad), "object array (pickled)"], depth=bad)
    np.save(bad, np.full((480, 640), np.nan))
    _bad(capsys, files, [str(bad), "all pixels are NaN or 0"], depth=bad)
    np.save(bad, -metres)
    _bad(capsys, files, [str(bad), "expected depth in metres in [0.001, 100]"], depth=bad)


def _read_ply(path: Path) -> tuple[list[str], np.ndarray]:
    data = path.read_bytes()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode("ascii").splitlines()
    assert header[:2] == ["ply", "format binary_little_endian 1.0"]
    n = int(next(line.split()[2] for line in header if line.startswith("element vertex")))
    vertex = np.frombuffer(data[end:], dtype=[("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("r", "u1"), ("g", "u1"),
                                              ("b", "u1")])
    assert len(vertex) == n
    return header, vertex


def test_cloud_ply(capsys, files, scene, tmp_path):
    """The segmented objects' points in the world frame: above the table, inside the objects'
    footprints, coloured like them; written with --out all or none."""
    out, cloud = tmp_path / "r.json", tmp_path / "c.ply"
    code, stdout, err = _run(capsys, "--rgb", files["rgb"], "--depth", files["depth"], "--camera", files["camera"],
                             "--no-plans", "--out", out, "--cloud", cloud)
    assert code == 0, err
    header, v = _read_ply(cloud)
    assert "comment graspchain infer: points of the segmented objects, metres, world frame" in header
    assert len(v) > 2000
    xyz = np.stack([v["x"], v["y"], v["z"]], axis=1)
    assert np.percentile(xyz[:, 2], 1) > -0.003 and xyz[:, 2].max() < 0.25  # on or above the table (z = 0)
    near = [min(np.linalg.norm(xyz[:, :2] - c, axis=1)) for c in ((-0.04, 0.04), (0.08, -0.06))]
    assert max(near) < 0.02  # both objects are in the cloud
    bottle = np.linalg.norm(xyz[:, :2] - (-0.04, 0.04), axis=1) < 0.03
    assert v["b"][bottle].mean() > v["r"][bottle].mean()  # the bottle is blue
    cloud.unlink()
    out.unlink()
    (tmp_path / "a-file").write_text("")  # a folder that cannot be made: the cloud fails, --out is not written
    code, stdout, err = _run(capsys, "--rgb", files["rgb"], "--depth", files["depth"], "--camera", files["camera"],
                             "--no-plans", "--out", out, "--cloud", tmp_path / "a-file" / "c.ply")
    assert code == 2 and stdout == "" and len(err.strip().splitlines()) == 1 and not out.exists()
    for args, expected in (((("--cloud", tmp_path / "c.xyz")), "expected a file name ending in .ply"),
                           (("--out", tmp_path / "c.ply", "--cloud", tmp_path / "c.ply"),
                            "--cloud: expected a file other than --out"),
                           (("--cloud", tmp_path), "--cloud: expected a file name, got a folder")):
        code, stdout, err = _run(capsys, "--rgb", files["rgb"], "--depth", files["depth"], "--camera",
                                 files["camera"], *args)
        assert code == 2 and stdout == "" and expected in err and len(err.strip().splitlines()) == 1, err


def test_cloud_in_the_camera_frame(capsys, files, tmp_path):
    bare = _camera_with(files, tmp_path, "bare.json", lambda e: [e.pop("cam_R_w2c"), e.pop("cam_t_w2c")])
    cloud = tmp_path / "c.ply"
    code, out, err = _run(capsys, "--rgb", files["rgb"], "--depth", files["depth"], "--camera", bare,
                          "--no-plans", "--cloud", cloud)
    assert code == 0, err
    header, v = _read_ply(cloud)
    assert header[2].endswith("camera frame") and 0.5 < np.median(v["z"]) < 1.0  # the camera is 0.8 m away
