import os
import stat

import pytest

from graspchain.errors import InputError, OutputError
from graspchain.io import (TMP_PREFIX, atomic_write_bytes, atomic_write_files, atomic_write_json, clean_temp_files,
                           ensure_writable_dir, exclusive_lock, read_json)


def test_atomic_write_replaces_and_leaves_no_temp(tmp_path):
    path = tmp_path / "a.json"
    atomic_write_json(path, {"x": 1})
    atomic_write_json(path, {"x": 2})
    assert read_json(path) == {"x": 2}
    assert not [p for p in os.listdir(tmp_path) if p.startswith(TMP_PREFIX)]


def test_clean_temp_files(tmp_path):
    (tmp_path / f"{TMP_PREFIX}x.png").write_bytes(b"partial")
    (tmp_path / "keep.png").write_bytes(b"whole")
    assert clean_temp_files(tmp_path) == 1
    assert os.listdir(tmp_path) == ["keep.png"]


@pytest.mark.parametrize("content, text", [(None, "not found"), ("", "empty"), ("{1", "not valid JSON")])
def test_read_json_errors(tmp_path, content, text):
    path = tmp_path / "c.json"
    if content is not None:
        path.write_text(content)
    with pytest.raises(InputError, match=text) as info:
        read_json(path)
    assert str(path) in str(info.value)


def test_ensure_writable_dir_rejects_a_file(tmp_path):
    f = tmp_path / "f"
    f.write_text("x")
    with pytest.raises(OutputError, match="not a folder"):
        ensure_writable_dir(f)


def test_atomic_write_follows_a_symlink_and_keeps_it(tmp_path):
    target = tmp_path / "real.json"
    target.write_text("old")
    link = tmp_path / "link.json"
    link.symlink_to(target)
    atomic_write_json(link, {"x": 3})
    assert link.is_symlink() and read_json(target) == {"x": 3}


def test_atomic_write_refuses_folders_and_fifos(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    for path, text in ((tmp_path, "is a folder"), (fifo, "FIFO")):
        with pytest.raises(OutputError, match=text) as info:
            atomic_write_bytes(path, b"x")
        assert str(info.value).count("\n") == 0 and str(path) in str(info.value)
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)
    assert not [p for p in os.listdir(tmp_path) if p.startswith(TMP_PREFIX)]


def test_atomic_write_refuses_a_device(tmp_path):
    with pytest.raises(OutputError, match="device"):
        atomic_write_bytes("/dev/null", b"x")
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)


def test_new_files_get_the_umask_mode_and_replaced_files_keep_theirs(tmp_path):
    old = os.umask(0o027)
    try:
        atomic_write_bytes(tmp_path / "new.bin", b"x")
    finally:
        os.umask(old)
    assert stat.S_IMODE(os.stat(tmp_path / "new.bin").st_mode) == 0o640
    kept = tmp_path / "kept.bin"
    kept.write_bytes(b"a")
    os.chmod(kept, 0o604)
    atomic_write_bytes(kept, b"b")
    assert stat.S_IMODE(os.stat(kept).st_mode) == 0o604 and kept.read_bytes() == b"b"


def test_several_outputs_are_written_all_or_none(tmp_path):
    blocker = tmp_path / "blocker"
    blocker.write_text("a file, not a folder")
    first = tmp_path / "first.json"
    with pytest.raises(OutputError) as info:
        atomic_write_files({first: b"{}", blocker / "second.png": b"png"})
    assert str(blocker / "second.png") in str(info.value) and TMP_PREFIX not in str(info.value)
    assert not first.exists() and sorted(os.listdir(tmp_path)) == ["blocker"]
    atomic_write_files({first: b"1", tmp_path / "second.png": b"2"})
    assert first.read_bytes() == b"1" and (tmp_path / "second.png").read_bytes() == b"2"


@pytest.mark.parametrize("text, needle", [("[" * 100_000 + "]" * 100_000, "too deeply"),
                                          ("[" + "9" * 5000 + "]", "number"),
                                          (b"\xff\xfe{}", "UTF-8")])
def test_read_json_guards_deep_nesting_long_numbers_and_bytes(tmp_path, text, needle):
    path = tmp_path / "c.json"
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    with pytest.raises(InputError, match=needle) as info:
        read_json(path)
    assert str(path) in str(info.value)


def test_read_json_refuses_a_folder_and_an_unreadable_path(tmp_path):
    with pytest.raises(InputError, match="not a regular file"):
        read_json(tmp_path)
    (tmp_path / "f").write_text("{}")
    with pytest.raises(InputError, match="cannot read"):
        read_json(tmp_path / "f" / "below-a-file.json")


def test_exclusive_lock_names_the_holder(tmp_path):
    lock = tmp_path / ".lock"
    with exclusive_lock(lock, tmp_path, "folder"):
        assert lock.read_text().strip() == str(os.getpid())
        with pytest.raises(OutputError, match=f"pid {os.getpid()}") as info:
            with exclusive_lock(lock, tmp_path, "folder"):
                pass
        assert str(tmp_path) in str(info.value)
    assert not lock.exists()
    with exclusive_lock(lock, tmp_path, "folder"):  # free again
        pass


def test_unsynced_writes_are_atomic_and_skip_fsync(tmp_path, monkeypatch):
    synced = []
    real_fsync = os.fsync
    monkeypatch.setattr(os, "fsync", lambda fd: (synced.append(fd), real_fsync(fd)))
    path = tmp_path / "mesh.obj"
    atomic_write_bytes(path, b"v 0 0 0\n", sync=False)
    assert path.read_bytes() == b"v 0 0 0\n" and synced == []
    assert not [p for p in os.listdir(tmp_path) if p.startswith(TMP_PREFIX)]
    atomic_write_bytes(path, b"v 1 0 0\n")
    assert path.read_bytes() == b"v 1 0 0\n" and len(synced) == 2  # the file and its folder
