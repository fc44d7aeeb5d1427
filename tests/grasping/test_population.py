"""The population runner's bookkeeping (pairing, summary, resume) on a stand-in task module; the
capabilities' own tests (tests/grasping/*/test_population.py) run real trials through it."""

import json
import sys
import types

import pytest

import grasping.backends as backends
import grasping.population as runner
import sim.objects.populations as pops
from graspchain.errors import InputError
from sim.objects.populations import Population
from sim.objects.registry import random_bottle

CALLS = []


def _draw(rng, name):
    spec = random_bottle(rng, name)
    return spec, {"radius_m": round(spec.base_radius_m, 4)}


def _trial(ctx, spec, arm, seed):
    CALLS.append((spec.name, arm, seed))
    ok = spec.base_radius_m < 0.037 if arm == "learned" else seed % 3 != 0
    return {"success": bool(ok), "failure": None if ok else ("slip" if arm == "learned" else "drop"), "ctx": ctx}


@pytest.fixture
def task(monkeypatch):
    pop_mod = types.ModuleType("stand_in_population")
    pop_mod.POPULATION = Population(name="stand-in-v1", task="pour", draw=_draw, description="stand-in bottles")
    cap = types.ModuleType("stand_in_capability")
    cap.METHOD, cap.BASELINE, cap.OTHERS, cap.DEFAULT_TRIALS = "learned", "fixed", (), 2
    cap.context = lambda: "shared"
    cap.trial = _trial
    monkeypatch.setitem(sys.modules, "stand_in_population", pop_mod)
    monkeypatch.setitem(sys.modules, "stand_in_capability", cap)
    monkeypatch.setitem(pops.TASK_MODULES, "pour", "stand_in_population")
    monkeypatch.setitem(runner.TASK_MODULES, "pour", "stand_in_capability")
    monkeypatch.setattr(backends, "_CTX", {})  # no worker context of the stand-in outlives the test
    CALLS.clear()
    return "pour"


def _strip(out):
    return {k: v for k, v in out.items() if k != "seconds"}


def test_summary_pairs_arms_on_the_same_members_and_seeds(task):
    out = runner.evaluate(task, "val", 6, seed=3)
    assert (out["task"], out["split"], out["population"], out["n_objects"], out["trials_per_object"]) == \
        ("pour", "val", "stand-in-v1", 6, 2)
    rows = out["objects"]
    assert all(pops.split_of("stand-in-v1", r["index"]) == "val" for r in rows)
    learned = [ok for r in rows for ok in r["learned"]["outcomes"]]
    assert out["method"]["successes"] == sum(learned) and out["method"]["trials"] == 12
    assert out["method"]["wilson95"][0] <= out["method"]["rate"] <= out["method"]["wilson95"][1]
    assert out["failure_modes"]["learned"] == ({"slip": 12 - sum(learned)} if sum(learned) < 12 else {})
    # both arms of a trial got the same seed; the seed depends on (seed, population, index, trial)
    seeds = {}
    for name, arm, seed in CALLS:
        seeds.setdefault(name, {}).setdefault(arm, []).append(seed)
    assert all(s["learned"] == s["fixed"] and len(set(s["learned"])) == 2 for s in seeds.values())
    assert runner.trial_seed(3, "stand-in-v1", rows[0]["index"], 0) == seeds[rows[0]["name"]]["learned"][0]
    assert runner.trial_seed(4, "stand-in-v1", rows[0]["index"], 0) != seeds[rows[0]["name"]]["learned"][0]
    paired = out["paired"]
    both = [(a, b) for r in rows for a, b in zip(r["learned"]["outcomes"], r["fixed"]["outcomes"])]
    assert paired == {"method_only": sum(a and not b for a, b in both), "baseline_only": sum(b and not a for a, b in both)}


def test_a_crashed_run_resumes_to_the_same_log_and_summary(task, tmp_path):
    whole = tmp_path / "whole.jsonl"
    first = runner.evaluate(task, "test", 4, log=whole)
    torn = tmp_path / "torn.jsonl"
    lines = whole.read_text().splitlines(keepends=True)
    torn.write_text("".join(lines[:4]) + lines[4][:17])  # header + 3 trials + a line cut by a crash
    CALLS.clear()
    again = runner.evaluate(task, "test", 4, log=torn, resume=True)
    assert len(CALLS) == 16 - 3  # the three logged trials are not run again
    assert torn.read_bytes() == whole.read_bytes() and _strip(again) == _strip(first)
    assert json.loads(lines[1])["event"] == "trial"


def test_logs_are_not_overwritten_or_mixed(task, tmp_path):
    log = tmp_path / "a.jsonl"
    runner.evaluate(task, "val", 2, log=log)
    before = log.read_bytes()
    with pytest.raises(InputError, match="--resume"):
        runner.evaluate(task, "val", 2, log=log)
    with pytest.raises(InputError, match="seed is 0, this run has 5"):
        runner.evaluate(task, "val", 2, log=log, resume=True, seed=5)
    assert log.read_bytes() == before
    with pytest.raises(InputError, match="--trials"):
        runner.evaluate(task, "val", 2, trials=0)
    with pytest.raises(InputError, match="--task"):
        runner.evaluate("cook", "val", 2)


@pytest.mark.slow
def test_real_trials_give_the_same_log_on_one_and_two_workers(tmp_path):
    # the stability task's three arms on one val member, in this process and on two spawned workers
    one = runner.evaluate("stability", "val", 1, trials=1, log=tmp_path / "one.jsonl")
    two = runner.evaluate("stability", "val", 1, trials=1, workers=2, log=tmp_path / "two.jsonl")
    assert (tmp_path / "one.jsonl").read_bytes() == (tmp_path / "two.jsonl").read_bytes()
    assert _strip(one) == _strip(two) and one["method"]["trials"] == 1 and len(one["others"]) == 1
