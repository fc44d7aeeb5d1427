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
    assert job["status"] == "complete" and job["spec"]["name"] == "tabletop-small"
    assert set(job["packages"]) >= {"graspchain", "pybullet", "numpy"}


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
    ('{"format": "graspchain-dataset", "format_version": 1, "spec": "x", "spec_sha256": "0"}', "another job's"),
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
