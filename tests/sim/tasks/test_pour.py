"""The pour task: the outcome monitor on scripted poses, and real trials (slow)."""

from __future__ import annotations

import numpy as np
import pytest

from graspchain.errors import FieldError
from sim.objects.squeezable import squeezable
from sim.quaternion import about_axis
from sim.tasks.pour import (PENALTY, GraspParams, GraspTarget, OutcomeMonitor, PourConfig, _Failed,
                            run_trial)

IDENTITY = np.array([0.0, 0.0, 0.0, 1.0])


def ground_truth_target_for_tests(bottle, base_xy=(0.0, 0.0)) -> GraspTarget:
    """TEST HELPER ONLY: the grasp target read from the preset (what perception would report
    in the ideal case). The library's episodes get the target from perception."""
    zg, rg = bottle.bottle.grasp_point()
    return GraspTarget((base_xy[0], base_xy[1], 0.0), zg, rg)


def _script(monitor: OutcomeMonitor, poses) -> tuple[str, str | None, float]:
    """Drive ``monitor`` through the stages with scripted ``(pos, quat, base_z)`` per stage."""
    try:
        monitor.standing(0.5)
        monitor.grasped(np.zeros(3), IDENTITY)
        for stage, (pos, quat, base_z) in zip(("lift", "tilt45", "tilt100"), poses):
            monitor.held(pos, quat, base_z)
            if stage == "lift":
                monitor.lifted(base_z)
            else:
                monitor.advance(stage)
        monitor.placed(0.001, 2.0)
    except _Failed as exc:
        monitor.failure = exc.reason
    return monitor.stage, monitor.failure, monitor.penalty


def test_penalty_of_scripted_pose_sequences():
    cfg = PourConfig()
    held = (np.array([0.0, 0.002, -0.003]), np.array(about_axis(0, np.radians(5.0))), 0.1)
    full = _script(OutcomeMonitor(cfg, 0.008), [held, held, held])
    assert full == ("place", None, -300.0)
    dropped = (np.array([0.0, 0.0, -0.08]), IDENTITY, 0.0)
    assert _script(OutcomeMonitor(cfg, 0.008), [dropped]) == ("grasp", "dropped", 100.0)
    turned = (np.zeros(3), np.array(about_axis(0, np.radians(cfg.inhand_tilt_limit_deg + 5))), 0.12)
    assert _script(OutcomeMonitor(cfg, 0.008), [held, turned]) == ("lift", "tilted_in_hand", -100.0)
    slid = (np.array([0.0, 0.0, -0.04]), IDENTITY, 0.08)
    assert _script(OutcomeMonitor(cfg, 0.008), [held, held, slid]) == ("tilt45", "slipped", -150.0)
    assert PENALTY == {"none": 100.0, "grasp": 100.0, "lift": -100.0, "tilt45": -150.0, "tilt100": -200.0,
                       "place": -300.0}


def test_place_and_squirt_judgement():
    cfg = PourConfig()
    mon = OutcomeMonitor(cfg, 0.008)
    with pytest.raises(_Failed, match="squirt"):
        mon.squeeze(0.0081)
    mon.squeeze(0.0079)
    for stage in ("grasp", "lift", "tilt45", "tilt100"):
        mon.advance(stage)
    with pytest.raises(_Failed, match="fell_at_place"):
        mon.placed(0.0, cfg.upright_limit_deg + 1)
    assert mon.penalty == -200.0
    with pytest.raises(ValueError):
        OutcomeMonitor(cfg, 0.008).advance("lift")


def test_theta_validation():
    with pytest.raises(FieldError):
        GraspParams(7.0, 3.0, 3.0, 0.0)
    assert GraspParams.from_array([6.1, 2.6, 6.8, 0.0]).to_array().tolist() == [6.1, 2.6, 6.8, 0.0]


@pytest.mark.slow
def test_known_good_and_known_bad_theta_reach_the_right_stage():
    bottle = squeezable("bottle-a")
    target = ground_truth_target_for_tests(bottle)
    # the Table 1 centre: it placed bottle A at the first trial of every measured BO run
    good = run_trial(bottle, (0.0, 0.0, 0.0), target, GraspParams(3.8, 4.1, 5.3, 0.0), seed=16)
    assert good.stage == "place" and good.penalty == -300.0, good.to_dict()
    assert good.details["wall_time_s"] < 60
    loose = run_trial(bottle, (0.0, 0.0, 0.0), target, GraspParams(1.6, 1.6, 1.6, 0.0), seed=16)
    assert loose.stage == "grasp" and loose.failure in ("dropped", "slipped") and loose.penalty == 100.0
    tight = run_trial(bottle, (0.0, 0.0, 0.0), target, GraspParams(6.1, 6.7, 9.1, 0.0), seed=16)
    assert tight.failure == "squirt" and tight.penalty == 100.0
