import filecmp
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from graspchain.errors import InputError, OutputError
from grasping.dataset.runner import item_ok, run_job
from grasping.dataset.spec import load_job

ROOT = Path(__file__).resolve().parents[3]
SPEC = ROOT / "datasets" / "tabletop-small.toml"


def _tree(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("ref") / "ds"
    result = run_job(load_job(SPEC), out, progress=False)
    assert result.made == 4
    return out, result


def test_layout_is_bop(reference):
    out, _ = reference
    scene = out / "train" / "000000"
    for name in ("scene_camera.json", "scene_gt.json", "scene_gt_info.json", "scene_labels.json", "rgb/000000.png",
                 "depth/000000.png", "mask_visib/000000_000000.png"):
        assert (scene / name).is_file(), name
    import json

    job = json.loads((out / "job.json").read_text())
    assert job["status"] == "complete" and job["spec"]["name"] == "tabletop-small" and job["format_version"] == 2
    assert set(job["root_files"]) == {"camera.json", "models/models_info.json"} | {
        p.relative_to(out).as_posix() for p in (out / "models").glob("obj_*.ply")}
    assert set(job["packages"]) >= {"graspchain", "pybullet", "numpy"}


def _read_ply(path: Path):
    """Vertices (n, 3) and triangles (m, 3) of a binary little-endian PLY with float x, y, z
    vertices and uchar-counted int faces (the PLY format as BOP models use it)."""
    import numpy as np

    data = path.read_bytes()
    head, body = data.split(b"end_header\n", 1)
    lines = head.decode("ascii").splitlines()
    assert lines[0] == "ply" and lines[1] == "format binary_little_endian 1.0"
    n = int(next(x for x in lines if x.startswith("element vertex")).split()[-1])
    m = int(next(x for x in lines if x.startswith("element face")).split()[-1])
    vertex_props = [x.split()[-1] for x in lines if x.startswith("property float")]
    assert vertex_props[:3] == ["x", "y", "z"]
    v = np.frombuffer(body, "<f4", count=n * len(vertex_props)).reshape(n, -1)[:, :3]
    faces = np.frombuffer(body[4 * n * len(vertex_props):], dtype=[("n", "u1"), ("i", "<i4", (3,))], count=m)
    assert (faces["n"] == 3).all()
    return v.astype(float), faces["i"]


def test_a_bop_reader_reads_the_dataset(reference):
    """Read the job's output as the BOP format's documentation describes it (docs/
    bop_datasets_format.md of bop_toolkit): root camera.json, models/ with models_info.json,
    per scene scene_camera/scene_gt/scene_gt_info and the masks; models project onto their masks."""
    import json

    import cv2
    import numpy as np

    out, _ = reference
    cam = json.loads((out / "camera.json").read_text())
    assert set(cam) == {"cx", "cy", "depth_scale", "fx", "fy", "height", "width"}
    info = {int(k): v for k, v in json.loads((out / "models" / "models_info.json").read_text()).items()}
    seen_ids = {}
    for scene in sorted((out / "train").iterdir()):
        cams = json.loads((scene / "scene_camera.json").read_text())
        gts = json.loads((scene / "scene_gt.json").read_text())
        infos = json.loads((scene / "scene_gt_info.json").read_text())
        labels = json.loads((scene / "scene_labels.json").read_text())
        for im_id, gt in gts.items():
            K = np.reshape(cams[im_id]["cam_K"], (3, 3))
            depth = cv2.imread(str(scene / "depth" / f"{int(im_id):06d}.png"), cv2.IMREAD_UNCHANGED)
            assert depth.dtype == np.uint16 and depth.shape == (cams[im_id]["height"], cams[im_id]["width"])
            for gt_id, (g, gi, lab) in enumerate(zip(gt, infos[im_id], labels[im_id]["objects"])):
                assert set(gi) == {"bbox_obj", "bbox_visib", "px_count_all", "px_count_valid", "px_count_visib",
                                   "visib_fract"}
                assert set(info[g["obj_id"]]) == {"diameter", "min_x", "min_y", "min_z", "size_x", "size_y", "size_z"}
                # one obj_id, one model: the same geometry labels wherever the id appears
                key = json.dumps({k: v for k, v in lab.items() if k in ("class", "height_m", "size_m", "length_m",
                                                                         "radius_profile_m")}, sort_keys=True)
                assert seen_ids.setdefault(g["obj_id"], key) == key
                mask = cv2.imread(str(scene / "mask" / f"{int(im_id):06d}_{gt_id:06d}.png"), 0) > 0
                visib = cv2.imread(str(scene / "mask_visib" / f"{int(im_id):06d}_{gt_id:06d}.png"), 0) > 0
                assert visib.sum() == gi["px_count_visib"] and not (visib & ~mask).any()
                assert gi["px_count_valid"] == (mask & (depth > 0)).sum()
                assert gi["visib_fract"] == pytest.approx(gi["px_count_visib"] / gi["px_count_all"], abs=1e-6)
                v, _ = _read_ply(out / "models" / f"obj_{g['obj_id']:06d}.ply")  # mm
                np.testing.assert_allclose(v.max(0) - v.min(0), [info[g["obj_id"]][f"size_{a}"] for a in "xyz"],
                                           atol=1e-3)
                p = v @ np.reshape(g["cam_R_m2c"], (3, 3)).T + g["cam_t_m2c"]  # model (mm) to camera (mm)
                uv = np.round(p[:, :2] / p[:, 2:] * [K[0, 0], K[1, 1]] + [K[0, 2], K[1, 2]]).astype(int)
                x, y, w, h = gi["bbox_obj"]
                assert (uv.min(0) >= [x - 1, y - 1]).all() and (uv.max(0) <= [x + w, y + h]).all()
                ok = (uv[:, 0] >= 0) & (uv[:, 0] < mask.shape[1]) & (uv[:, 1] >= 0) & (uv[:, 1] < mask.shape[0])
                near = cv2.dilate(mask.astype(np.uint8), np.ones((3, 3), np.uint8)) > 0
                assert ok.any() and near[uv[ok, 1], uv[ok, 0]].all()  # every model vertex lands on its mask
    assert set(seen_ids) == set(info)


def test_kill_and_resume_is_byte_identical(reference, tmp_path):
    ref, _ = reference
    out = tmp_path / "ds"
    cmd = [sys.executable, "-m", "grasping.cli.main", "dataset", "generate", str(SPEC), "--out", str(out),
           "--no-progress"]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while time.time() < deadline and not (out / "train" / "000001").exists():
        time.sleep(0.02)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    split = out / "train"
    visible = [p for p in split.iterdir() if not p.name.startswith(".tmp-")]
    assert 1 <= len(visible) < 4  # interrupted part-way
    assert all(item_ok(p) for p in visible)  # nothing partial is visible
    # a corrupted item (a file deleted) is repaired on resume
    (visible[0] / "rgb" / "000000.png").unlink()
    result = run_job(load_job(SPEC), out, resume=True, progress=False)
    assert result.repaired == 1 and result.made == 4 - len(visible) + 1
    assert _tree(out) == _tree(ref)


def test_two_workers_give_the_same_bytes(reference, tmp_path):
    ref, ref_result = reference
    result = run_job(load_job(SPEC), tmp_path / "ds", workers=2, progress=False)
    assert result.content_sha256 == ref_result.content_sha256
    cmp = filecmp.dircmp(ref, tmp_path / "ds")
    assert not cmp.diff_files and not cmp.left_only and not cmp.right_only


def test_refuses_to_overwrite(reference, tmp_path):
    ref, _ = reference
    before = _tree(ref)
    with pytest.raises(OutputError, match="--resume"):
        run_job(load_job(SPEC), ref, progress=False)
    other = tmp_path / "other.toml"
    other.write_text(SPEC.read_text().replace("seed = 7", "seed = 8"))
    with pytest.raises(OutputError, match="another job"):
        run_job(load_job(other), ref, resume=True, progress=False)
    stranger = tmp_path / "stranger"
    stranger.mkdir()
    (stranger / "notes.txt").write_text("mine")
    with pytest.raises(OutputError, match="not empty"):
        run_job(load_job(SPEC), stranger, progress=False)
    assert _tree(ref) == before and (stranger / "notes.txt").read_text() == "mine"


def test_a_second_job_on_the_folder_exits_2_naming_the_holder(tmp_path):
    spec = tmp_path / "long.toml"
    spec.write_text(SPEC.read_text().replace("scenes = 4", "scenes = 500"))
    out = tmp_path / "ds"
    cmd = [sys.executable, "-m", "grasping.cli.main", "dataset", "generate", str(spec), "--out", str(out),
           "--no-progress"]
    first = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.time() + 120
        while time.time() < deadline and not (out / "job.json").exists():
            time.sleep(0.02)
        second = subprocess.run(cmd + ["--resume"], cwd=ROOT, capture_output=True, text=True, timeout=120)
        assert first.poll() is None  # the first job is still running
    finally:
        first.kill()
        first.wait()
    lines = second.stderr.strip().splitlines()
    assert second.returncode == 2 and len(lines) == 1 and "Traceback" not in second.stderr, second.stderr
    assert f"pid {first.pid}" in lines[0] and str(out) in lines[0]


def _tamper_truncate_png(split):
    png = split / "000001" / "rgb" / "000000.png"
    png.write_bytes(png.read_bytes()[:100])


def _tamper_overwrite_gt(split):
    (split / "000002" / "scene_gt.json").write_text("{}")


def _tamper_extra_file(split):
    (split / "000000" / "notes.txt").write_text("mine")


def _tamper_symlinked_item(split):
    elsewhere = split.parent / "elsewhere"
    shutil.copytree(split / "000003", elsewhere)
    shutil.rmtree(split / "000003")
    (split / "000003").symlink_to(elsewhere)


def _tamper_file_as_item(split):
    shutil.rmtree(split / "000001")
    (split / "000001").write_text("not a folder")


def _tamper_manifest(split):
    (split / "000002" / "item_manifest.json").write_text("[" * 100_000)


@pytest.mark.parametrize("tamper", [_tamper_truncate_png, _tamper_overwrite_gt, _tamper_extra_file,
                                    _tamper_symlinked_item, _tamper_file_as_item, _tamper_manifest])
def test_resume_verifies_file_contents_and_remakes_what_differs(reference, tmp_path, tamper):
    ref, ref_result = reference
    out = tmp_path / "ds"
    shutil.copytree(ref, out)
    tamper(out / "train")
    result = run_job(load_job(SPEC), out, resume=True, progress=False)
    assert result.repaired == 1 and result.made == 1 and result.reused == 3
    assert result.content_sha256 == ref_result.content_sha256
    assert _tree(out / "train") == _tree(ref / "train") and not (out / "train" / "000003").is_symlink()
    assert (out / "job.json").read_bytes() == (ref / "job.json").read_bytes()


@pytest.mark.parametrize("text, needle", [
    ('{"format": "graspchain-dataset", "format_version": 2, "spec": "x", "spec_sha256": "0"}', "another job's"),
    ('{"format": "graspchain-dataset", "format_version": 7}', "format_version 7"),
    ('["graspchain-dataset"]', "not a graspchain dataset"),
    ("[" * 100_000, "too deeply"),
])
def test_a_hand_edited_job_json_is_one_error(tmp_path, text, needle):
    out = tmp_path / "ds"
    out.mkdir()
    (out / "job.json").write_text(text)
    with pytest.raises(InputError, match=needle) as info:
        run_job(load_job(SPEC), out, resume=True, progress=False)
    assert "\n" not in str(info.value) and (out / "job.json").read_text() == text
    assert sorted(p.name for p in out.iterdir()) == ["job.json"]  # the lock file is gone too


def test_items_are_fsynced_before_the_rename(tmp_path, monkeypatch):
    synced, renamed = [], []
    real_fsync, real_rename = os.fsync, os.rename
    monkeypatch.setattr(os, "fsync", lambda fd: (synced.append(os.readlink(f"/proc/self/fd/{fd}")), real_fsync(fd)))
    monkeypatch.setattr(os, "rename", lambda a, b: (renamed.append(str(a)), real_rename(a, b)))
    from grasping.dataset.runner import write_item

    write_item(tmp_path, 5, {"rgb/000000.png": b"png", "scene_gt.json": b"{}"})
    tmp = renamed[0]
    assert {f"{tmp}/rgb/000000.png", f"{tmp}/scene_gt.json", f"{tmp}/item_manifest.json", f"{tmp}/rgb", tmp} <= set(synced)
    assert synced[-1] == str(tmp_path) and item_ok(tmp_path / "000005")


def test_item_writer_writes_in_the_background_and_raises_at_the_next_call(tmp_path):
    from grasping.dataset.runner import ItemWriter

    split = tmp_path / "train"
    split.mkdir()
    with ItemWriter(split) as writer:
        assert writer.put(0, {"a.json": b"{}"}) == 0  # nothing was in flight
        assert writer.put(1, {"a.json": b"[]"}) == 1 and writer.wait() == 1 and writer.wait() == 0
    assert item_ok(split / "000000") and (split / "000001" / "a.json").read_bytes() == b"[]"
    blocked = tmp_path / "blocked"
    blocked.write_text("a file where the split folder should be")
    with ItemWriter(blocked) as writer:
        writer.put(0, {"a.json": b"{}"})
        with pytest.raises(OutputError, match="cannot write item"):
            writer.wait()
