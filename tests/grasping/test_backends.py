import os
import signal
import threading
import time
from pathlib import Path

import pytest

from graspchain.errors import InputError
from grasping.dataset.runner import run_job
from grasping.dataset.spec import load_job
from grasping.backends import imap_ordered, imap_unordered

ROOT = Path(__file__).resolve().parents[2]
SPEC = ROOT / "datasets" / "tabletop-small.toml"


def _square(ctx, x):
    return ctx + x * x


def _offset(value):
    return value


def test_local_pool_returns_every_result_once():
    for workers in (1, 2):
        out = dict(imap_unordered(_square, range(7), workers=workers, init=_offset, init_args=(10,)))
        assert out == {x: 10 + x * x for x in range(7)}


def test_ordered_results_come_in_argument_order():
    for workers in (1, 2):
        got = list(imap_ordered(_square, [5, 1, 4, 2, 3], workers=workers, init=_offset, init_args=(1,)))
        assert got == [(5, 26), (1, 2), (4, 17), (2, 5), (3, 10)]


def test_bad_backend_arguments():
    with pytest.raises(InputError, match="backend"):
        imap_unordered(_square, [1], backend="dask")
    with pytest.raises(InputError, match="workers"):
        imap_unordered(_square, [1], workers=0)
    with pytest.raises(InputError, match="address"):
        imap_unordered(_square, [1], address="10.0.0.1:6379")
    with pytest.raises(InputError, match="no Ray cluster answers"):  # fails in seconds, not minutes
        imap_unordered(_square, [1], backend="ray", address="127.0.0.1:1")
    with pytest.raises(InputError, match="HOST:PORT"):
        imap_unordered(_square, [1], backend="ray", address="nowhere")


@pytest.mark.slow
def test_ray_job_is_identical_and_survives_a_killed_worker(tmp_path):
    ray = pytest.importorskip("ray", reason="Ray is not installed (pip install 'graspchain[ray]')")
    psutil = pytest.importorskip("psutil")
    local = run_job(load_job(SPEC), tmp_path / "local", progress=False)
    killed = []

    def kill_one_worker():
        deadline = time.time() + 120
        while time.time() < deadline and not killed:
            for proc in psutil.process_iter(["pid", "cmdline"]):
                cmd = " ".join(proc.info.get("cmdline") or [])
                if "ray::_call" in cmd:
                    os.kill(proc.info["pid"], signal.SIGKILL)
                    killed.append(proc.info["pid"])
                    return
            time.sleep(0.05)

    killer = threading.Thread(target=kill_one_worker)
    killer.start()
    try:
        result = run_job(load_job(SPEC), tmp_path / "ray", progress=False, backend="ray", workers=2)
    finally:
        killer.join()
        ray.shutdown()
    assert killed, "no Ray worker was seen running a task"
    assert result.content_sha256 == local.content_sha256 and result.made == 4
    files = lambda d: sorted(p.relative_to(d) for p in d.rglob("*") if p.is_file())  # noqa: E731
    assert files(tmp_path / "ray") == files(tmp_path / "local")


@pytest.mark.slow
def test_resume_works_across_backends(tmp_path):
    """A job interrupted under one backend (here: an item missing) is finished by the other,
    and the bytes equal a clean local run."""
    ray = pytest.importorskip("ray", reason="Ray is not installed (pip install 'graspchain[ray]')")
    from grasping.dataset.spec import load_job as load

    spec = load(SPEC)
    ref = run_job(spec, tmp_path / "ref", progress=False)
    out = tmp_path / "ds"
    run_job(spec, out, progress=False)
    for scene in sorted((out / "train").iterdir())[:2]:
        (scene / "rgb" / "000000.png").unlink()
    try:
        resumed = run_job(spec, out, resume=True, progress=False, backend="ray", workers=2)
    finally:
        ray.shutdown()
    assert resumed.repaired == 2 and resumed.content_sha256 == ref.content_sha256
    (sorted((out / "train").iterdir())[0] / "depth" / "000000.png").unlink()
    back = run_job(spec, out, resume=True, progress=False, backend="local")
    assert back.repaired == 1 and back.content_sha256 == ref.content_sha256
