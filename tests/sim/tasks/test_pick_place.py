"""Trial outcomes from physics: a firm fixed width holds, a light one drops (and the dropped object
no longer touches the gripper), a hard squeeze crushes the cup; the step-wise trial is the same trial;
the default grasp plan reads no true mass or friction (a wrong spec gives the same commands)."""

import dataclasses

import numpy as np
import pytest

from grasping.reactive.controller import ReactiveController
from sim.objects.contents import get
from sim.tasks.pick_place import (START_FORCE_N, TrialConfig, oracle_plan_force, plan_description, run_trial,
                                  trial_steps)
from sim.tasks.routes import Keyframe, Route

SHORT = Route("short", [Keyframe(0.0, phase="start"), Keyframe(2.0, phase="grasp"),
                        Keyframe(3.5, (0.0, 0.0, 0.1), phase="lift"), Keyframe(4.5, (0.0, 0.0, 0.1)),
                        Keyframe(5.5, (0.0, 0.0, 0.004), phase="place"), Keyframe(6.0, (0.0, 0.0, 0.004))])


class Width:
    """Close to ``width_m`` inside the object's ``grasp_width_m`` with ``force_n``."""

    def __init__(self, inside_m, force_n=40.0):
        self.inside_m, self.force_n = inside_m, force_n

    def reset(self, width_m, plan_force_n):
        pass

    def step(self, t, wrenches, width_m):
        return self.width, self.force_n


@pytest.mark.slow
@pytest.mark.parametrize("inside_m, outcome", [(0.008, "success"), (0.0005, "dropped")])
def test_bottle_held_or_dropped(inside_m, outcome):
    spec = get("water-bottle")
    ctrl = Width(inside_m)
    ctrl.width = spec.grasp_width_m - inside_m
    res = run_trial(spec, SHORT, ctrl, seed=1)
    assert res.outcome == outcome
    if outcome == "success":
        assert res.max_slip_m < 0.005
        assert res.trace["normal_true"][-1].min() > 5.0
    else:
        assert res.drop_time_s is not None and 2.0 < res.drop_time_s < 4.5
        assert res.failure_time_s == res.drop_time_s
        # the dropped object left the experiment: the placing gripper never touches it again
        after = res.trace["t"] > res.drop_time_s + 0.05
        assert res.trace["normal_true"][after].max() == 0.0


@pytest.mark.slow
def test_cup_crushed_by_a_hard_squeeze():
    spec = get("paper-cup")
    ctrl = Width(0.03, force_n=30.0)
    ctrl.width = spec.grasp_width_m - 0.03
    res = run_trial(spec, SHORT, ctrl, seed=1)
    assert res.outcome == "crushed"
    assert res.max_normal_n > spec.crush_limit_n
    assert res.failure_time_s == res.crush_time_s and 0.0 < res.crush_time_s < 3.5


class Squeeze:
    """Closes while the pads read less than 10 N on average, then holds: commands that depend on
    the samples, so a step-wise run that fed them back wrongly would diverge."""

    def reset(self, width_m, plan_force_n):
        self.width = width_m

    def step(self, t, wrenches, width_m):
        if -np.mean(wrenches[:, 2]) < 10.0:
            self.width -= 0.0004
        return self.width, 30.0


def test_trial_steps_is_the_trial_run_trial_runs():
    spec = get("water-bottle")
    expected = run_trial(spec, SHORT, Squeeze(), seed=3)
    ctrl, steps = Squeeze(), trial_steps(spec, SHORT, seed=3)
    ctrl.reset(*next(steps))
    samples = 0
    try:
        sample = next(steps)
        while True:
            samples += 1
            sample = steps.send(ctrl.step(*sample))
    except StopIteration as done:
        got = done.value
    assert samples == len(expected.trace["t"]) > 300
    assert {k: v for k, v in got.summary().items() if k != "wall_s"} == \
        {k: v for k, v in expected.summary().items() if k != "wall_s"}
    for key, values in expected.trace.items():
        assert np.array_equal(got.trace[key], values), key


def test_closing_trial_steps_early_closes_its_world():
    steps = trial_steps(get("water-bottle"), SHORT, seed=0)
    next(steps)
    next(steps)
    world = steps.gi_frame.f_locals["world"]
    steps.close()
    assert world._closed


def _plan(spec, config, seed=4):
    steps = trial_steps(spec, SHORT, seed=seed, config=config)
    try:
        return next(steps)
    finally:
        steps.close()


def test_default_plan_is_a_fixed_start_force_and_the_perceived_width():
    spec = get("water-bottle")
    width, force = _plan(spec, TrialConfig())
    assert force == START_FORCE_N == 5.0 and plan_description(TrialConfig())["start_force_n"] == 5.0
    assert _plan(get("big-milk-box"), TrialConfig())[1] == 5.0  # the same for every object
    assert _plan(spec, TrialConfig())[0] == width  # seeded
    true_open = spec.grasp_width_m + 0.02
    assert 1e-4 < abs(width - true_open) <= 0.005 + 5e-4  # the perceived width, not the true one
    assert {round(_plan(spec, TrialConfig(), seed=s)[0], 5) for s in range(4)} != {round(width, 5)}
    oracle = TrialConfig(oracle_plan=True)
    assert _plan(spec, oracle) == (pytest.approx(true_open, abs=5e-4), oracle_plan_force(spec))
    assert "oracle" in plan_description(oracle)


def _commands(spec, config, samples=100):
    """The reset arguments, the first ``samples`` wrenches and the controller's commands."""
    ctrl = ReactiveController([-0.03, -0.016, -1.26])
    steps = trial_steps(spec, SHORT, seed=11, config=config)
    try:
        reset = next(steps)
        ctrl.reset(*reset)
        wrenches, commands = [], []
        sample = next(steps)
        for _ in range(samples):
            cmd = ctrl.step(*sample)
            wrenches.append(np.array(sample[1]))
            commands.append(cmd)
            sample = steps.send(cmd)
    finally:
        steps.close()
    return reset, wrenches, commands


@pytest.mark.parametrize("oracle", [False, True])
def test_a_wrong_mass_and_friction_give_the_same_commands_until_the_physics_differs(oracle):
    spec = get("small-milk-box")
    wrong = dataclasses.replace(spec, total_mass_kg=2.5 * spec.total_mass_kg,
                                lateral_friction=0.4 * spec.lateral_friction)
    config = TrialConfig(oracle_plan=oracle)
    reset, w_true, c_true = _commands(spec, config)
    reset_wrong, w_wrong, c_wrong = _commands(wrong, config)
    if oracle:  # the oracle reads the truth: the test sees it (it can fail)
        assert reset_wrong[1] == pytest.approx(reset[1] * 2.5 / 0.4)
        return
    assert reset_wrong == reset
    same = next((k for k, (a, b) in enumerate(zip(w_true, w_wrong)) if not np.array_equal(a, b)), len(w_true))
    assert same >= 20  # the closing phase, before any contact, is identical sample for sample
    assert c_wrong[:same] == c_true[:same]
