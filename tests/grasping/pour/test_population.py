"""The pour task's population trial: arms, the baseline's nearest training bottle, real episodes."""

from __future__ import annotations

import pytest

from grasping.pour import population as pp
from grasping.pour.episodes import VALIDATION_OFFSETS_M
from sim.objects.populations import member, population


def test_training_bottles_come_from_the_models_sidecar():
    ctx = pp.context()
    a, b, c = ctx.training_radii_m
    assert a == pytest.approx(0.0225, abs=5e-4) and b == pytest.approx(0.0305, abs=5e-4)
    assert c == pytest.approx(0.038, abs=5e-4)
    assert [pp.nearest_training_bottle(ctx, r) for r in (0.018, 0.026, 0.027, 0.034, 0.035, 0.044)] == [
        "bottle-a", "bottle-a", "bottle-b", "bottle-b", "bottle-c", "bottle-c"]


def test_trial_positions_are_the_seeds_validation_positions():
    positions = [pp.trial_position(s) for s in range(60)]
    assert set(positions) == set(VALIDATION_OFFSETS_M)
    assert positions == [pp.trial_position(s) for s in range(60)]


@pytest.mark.slow
def test_one_trial_per_arm_reaches_its_known_outcome():
    ctx = pp.context()
    narrow, wide = (member(population("pour"), i).spec for i in (1, 0))  # 24.3 mm PET; 43.2 mm soft PET
    method = pp.trial(ctx, narrow, pp.METHOD, 123)
    assert method["success"] and method["failure"] is None and method["stage"] == "place"
    assert method == pp.trial(ctx, narrow, pp.METHOD, 123)  # same seed, same record
    baseline = pp.trial(ctx, narrow, pp.BASELINE, 123)
    assert baseline["success"] and baseline["nearest"] == "bottle-a"
    assert baseline["perceived_radius_m"] == method["perceived_radius_m"]  # common random numbers
    assert list(baseline["theta"]) == list(pp.TRAINING_THETAS["bottle-a"])
    squeezed = pp.trial(ctx, wide, pp.BASELINE, 123)
    assert not squeezed["success"] and squeezed["failure"] == "squirt" and squeezed["nearest"] == "bottle-c"
