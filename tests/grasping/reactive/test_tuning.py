"""Search space, gain files, training log and resume (with a synthetic cycle instead of physics)."""

import json

import numpy as np
import pytest

import grasping.reactive.tuning as rt
from graspchain.errors import InputError, ModelFileError
from sim.tasks.pick_place import TrialConfig


def test_search_space_from_actuator_speed_and_sensor_resolution():
    space = rt.search_space()
    # 110 mm/s / 70 Hz = 1.571 mm per sample; over 0.5 N, 1.0 N and 0.0125 N m
    np.testing.assert_allclose(space.upper, [3.1429, 1.5714, 125.714], rtol=1e-4)
    d = space.domain()
    assert d.shape == (21, 21, 21)
    g_init = space.gains(space.centre())
    np.testing.assert_allclose(g_init, -np.asarray(space.upper) / 100, rtol=1e-5)  # centre of 4 decades
    assert d.contains(space.centre())


def test_gain_files_round_trip(tmp_path):
    path = rt.save_gains(tmp_path / "g.npz", [-0.1, -0.001, -2.0], meta={"object": "water-bottle"})
    np.testing.assert_allclose(rt.load_gains(path), [-0.1, -0.001, -2.0])
    np.testing.assert_allclose(rt.load_gains(tmp_path / "g.json"), [-0.1, -0.001, -2.0])
    (tmp_path / "h.json").write_text(json.dumps({"gains": [-1, -2, -3]}))
    np.testing.assert_allclose(rt.load_gains(tmp_path / "h.json"), [-1, -2, -3])
    (tmp_path / "bad.json").write_text(json.dumps({"gains": [1, 2]}))
    with pytest.raises(InputError, match="three numbers"):
        rt.load_gains(tmp_path / "bad.json")
    with pytest.raises(ModelFileError):
        rt.load_gains(tmp_path / "missing.npz")


def _fake_cycle(calls):
    """A cycle whose J is a smooth bowl in log-gain space (no physics)."""
    target = np.array([-1.0, -3.0, 0.5])

    def cycle(object_name, route, gains, seed, control=None, trial=None):
        calls.append(seed)
        theta = np.log10(-np.asarray(gains))
        J = 10.0 + 100.0 * float(np.sum((theta - target) ** 2))
        return {"J": J, "gains": [float(g) for g in gains], "outcome": "success" if J < 60 else "dropped",
                "seed": seed}, None, None
    return cycle


def test_training_resumes_where_it_stopped(tmp_path, monkeypatch):
    calls = []
    monkeypatch.setattr(rt, "run_cycle", _fake_cycle(calls))
    full = rt.train("water-bottle", tmp_path / "full.jsonl", iterations=8, seed=1)
    assert full["J"][0] == pytest.approx(10.0 + 100.0 * np.sum((np.log10(-np.asarray(full["g_init"]))
                                                                - [-1.0, -3.0, 0.5]) ** 2))
    assert full["best_observed"]["J"] == min(full["J"]) and full["J_opt"] < full["J"][0]
    assert full["g_opt"] in full["gains"] and np.isfinite(full["J_opt_predicted"])

    class Stop(Exception):
        pass

    def stop_after_3(record):
        if record["iteration"] == 3:
            raise Stop

    log = tmp_path / "part.jsonl"
    with pytest.raises(Stop):
        rt.train("water-bottle", log, iterations=8, seed=1, on_iteration=stop_after_3)
    with pytest.raises(InputError, match="--resume"):
        rt.train("water-bottle", log, iterations=8, seed=1)
    with log.open("a") as fh:
        fh.write('{"event": "iterat')  # a line cut by a crash
    resumed = rt.train("water-bottle", log, iterations=8, seed=1, resume=True)
    assert resumed["J"] == full["J"]
    assert resumed["gains"] == full["gains"]
    assert rt.read_training(log)["g_opt"] == full["g_opt"]
    with pytest.raises(InputError, match="another object"):
        rt.train("paper-cup", log, iterations=9, seed=1, resume=True)
    with pytest.raises(InputError, match="grasp plan"):  # the log ran the default plan, not the oracle's
        rt.train("water-bottle", log, iterations=9, seed=1, resume=True, trial=TrialConfig(oracle_plan=True))


def test_a_log_without_a_plan_resumes_only_under_the_oracle_plan(tmp_path, monkeypatch):
    monkeypatch.setattr(rt, "run_cycle", _fake_cycle([]))
    log = tmp_path / "old.jsonl"
    rt.train("water-bottle", log, iterations=2, seed=1)
    lines = log.read_text().splitlines()
    head = json.loads(lines[0])
    assert head["plan"] == {"start_force_n": 5.0, "width_error_m": 0.005}
    del head["plan"]  # a log written before the plan was recorded: it ran the oracle plan
    log.write_text("\n".join([json.dumps(head, sort_keys=True)] + lines[1:]) + "\n")
    with pytest.raises(InputError, match="grasp plan"):
        rt.train("water-bottle", log, iterations=3, seed=1, resume=True)
    assert rt.train("water-bottle", log, iterations=3, seed=1, resume=True,
                    trial=TrialConfig(oracle_plan=True))["iterations"] == 3


def test_a_failed_grasp_costs_the_drop_penalty_from_the_failure_on():
    from types import SimpleNamespace

    from grasping.reactive.controller import ReactiveConfig, ReactiveController

    ctrl = ReactiveController([-0.1, -0.1, -1.0], ReactiveConfig())
    n = 10
    ctrl.log = {"t": list(np.arange(n) * 0.1 + 1.0), "e": [np.array([1.0, 0.0, 0.0])] * n,
                "du": [0.0] * n, "rho": [0.0] * n, "x": [], "x_ref": [], "u": []}
    held = 10.0  # Q_Ft = 10, e_Ft = 1 N at every sample
    rho = ReactiveConfig().penalty
    for outcome in ("crushed", "slipped", "dropped"):   # failed at t = 1.6 s: the last 4 samples
        failed = SimpleNamespace(outcome=outcome, failure_time_s=1.6)
        assert rt.trial_cost(ctrl, failed) == pytest.approx(held + rho * 4 / n)
    assert rt.trial_cost(ctrl, SimpleNamespace(outcome="success", failure_time_s=None)) == pytest.approx(held)
    ctrl.log["rho"][-1] = rho   # the sensors' own "gone" samples still count
    assert rt.trial_cost(ctrl, SimpleNamespace(outcome="success", failure_time_s=None)) == pytest.approx(
        held + rho / n)
    ctrl.log["e"] = []
    assert rt.trial_cost(ctrl, SimpleNamespace(outcome="dropped", failure_time_s=1.6)) is None
