"""Pour jobs: the JSONL trial log, resume after a crash, the grid and policies.

The resume test replaces the physics episode by a cheap deterministic penalty of theta (a test
double: what is under test is the log and replay logic, not the simulation)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import grasping.pour.jobs as jobs
from graspchain.errors import InputError
from grasping.pour.domain import hey5_domain


def _fake_episode(ep, config=None):
    x = np.asarray(ep.theta)
    score = -300.0 if (x[0] > 4.5 and x[2] > 5.0) else (-100.0 if x[0] > 3.0 else 100.0)
    return {"bottle": ep.bottle, "seed": ep.seed, "theta": list(x), "penalty": score, "stage": "x",
            "failure": None, "success": score <= -300, "wall_time_s": 0.0,
            "perceived": {"grasp_radius_m": 0.0265 + 1e-4 * (ep.seed % 3)}}


class _Crash(Exception):
    pass


def _schedule(**kw):
    return dict(n_initial=2, n_stage1=2, n_stage2=2, **kw)


def test_bo_job_resumes_from_its_log(tmp_path, monkeypatch):
    monkeypatch.setattr(jobs, "run_episode", _fake_episode)
    full = tmp_path / "full.jsonl"
    rep = jobs.train_bo("bottle-a", full, **_schedule())
    ref = [json.loads(line) for line in full.read_text().splitlines()]
    assert [r["event"] for r in ref] == ["config"] + ["trial"] * 4 + ["shrink"] + ["trial"] * 2
    assert rep["trials"] == 6

    calls = {"n": 0}

    def crashing(ep, config=None):
        calls["n"] += 1
        if calls["n"] == 4:
            raise _Crash()
        return _fake_episode(ep, config)

    part = tmp_path / "part.jsonl"
    monkeypatch.setattr(jobs, "run_episode", crashing)
    with pytest.raises(_Crash):
        jobs.train_bo("bottle-a", part, **_schedule())
    with open(part, "a") as fh:
        fh.write('{"event": "trial", "tri')  # torn line from the crash
    with pytest.raises(InputError, match="--resume"):
        jobs.train_bo("bottle-a", part, **_schedule())
    monkeypatch.setattr(jobs, "run_episode", _fake_episode)
    jobs.train_bo("bottle-a", part, resume=True, **_schedule())
    got = [json.loads(line) for line in part.read_text().splitlines()]
    assert [r.get("x") for r in got] == [r.get("x") for r in ref]
    assert [r.get("y") for r in got] == [r.get("y") for r in ref]
    with pytest.raises(InputError, match="another job"):
        jobs.train_bo("bottle-a", part, resume=True, seed=1, **_schedule())


def test_global_model_from_logs(tmp_path, monkeypatch):
    monkeypatch.setattr(jobs, "run_episode", _fake_episode)
    logs = []
    for i, b in enumerate(("bottle-a", "bottle-b")):
        logs.append(tmp_path / f"{b}.jsonl")
        jobs.train_bo(b, logs[-1], seed=i, **_schedule())
    rep = jobs.train_global(logs, tmp_path / "global.npz")
    assert rep["samples"] == 12 and set(rep["best_for"]) == {"bottle-a", "bottle-b"}
    policy = jobs.resolve_policy(str(tmp_path / "global.npz"), None)
    assert policy["model"].endswith("global.npz")
    fixed = jobs.resolve_policy(str(logs[0]), None)
    assert hey5_domain().contains(np.array(fixed["theta"]))


def test_grid_is_375_evenly_spaced_table1_points():
    grid = jobs.grid_domain()
    assert grid.size == 375 and grid.shape == (5, 5, 5, 3)
    full = hey5_domain()
    for axis, whole in zip(grid.axes, full.axes):
        assert axis[0] == whole[0] and axis[-1] == whole[-1] and np.all(np.isin(axis, whole))


def test_bad_policy_inputs():
    with pytest.raises(InputError):
        jobs.resolve_policy(None, [9.0, 3.0, 3.0, 0.0])
    with pytest.raises(InputError):
        jobs.resolve_policy("model.txt", None)
    with pytest.raises(InputError):
        jobs.resolve_policy(None, None)
