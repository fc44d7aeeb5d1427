import numpy as np
import pytest

from grasping import population as runner
from grasping.stability import population as sp
from sim.objects.populations import member, population

POP = population("stability")


class _Hand:
    def __init__(self):
        self.stiffness = np.full(3, 50.0)

    def set_stiffness(self, K):
        self.stiffness = np.asarray(K, dtype=float)


class _Grasp:
    def __init__(self):
        self.hand = _Hand()


def test_arms_and_defaults():
    assert runner.arms("stability") == ("gmm-adaptation", "slip-stiffening", "planned-fixed")
    assert sp.DEFAULT_TRIALS == 2


def test_slip_stiffening_steps_only_on_a_jumping_reading():
    """A steady reading (the sensor noise aside) leaves the stiffness; a pattern that jumps by
    half its size between two readings (stick-slip) raises every finger by one step, clipped."""
    rng = np.random.default_rng(0)
    base = rng.uniform(100.0, 400.0, 57)
    ctrl, grasp = sp.SlipStiffening(step_npm=10.0, threshold=0.3, k_range_npm=(1.0, 65.0)), _Grasp()
    for _ in range(3):
        ctrl(grasp, {"S": base + rng.normal(0.0, 3.0, 57)})
    assert np.allclose(grasp.hand.stiffness, 50.0) and ctrl.counts == {"quiet": 3, "stiffen": 0}
    ctrl(grasp, {"S": base * 1.5})
    assert np.allclose(grasp.hand.stiffness, 60.0)
    ctrl(grasp, {"S": base})
    assert np.allclose(grasp.hand.stiffness, 65.0) and ctrl.counts["stiffen"] == 2


def test_perceived_size_is_the_geometry_with_small_errors():
    spec = member(POP, 4).spec  # a box
    half, height = sp.perceived_size(spec, np.random.default_rng(1))
    assert half == pytest.approx(min(spec.size_m[:2]) / 2, abs=0.0015)
    assert height == pytest.approx(spec.size_m[2], abs=0.0025)


@pytest.fixture(scope="module")
def ctx():
    return sp.context()


def test_known_outcomes_of_one_trial_per_arm(ctx):
    """Seed 7 on two train members (about 3 s in all): the 91 g box (friction 0.44) slips at the
    planned stiffness but is held by the slip-stiffening baseline, which stiffens it; the GMM
    stiffens the fragile 110 g box (6.3 N limit) past its limit right after the release."""
    box = member(POP, 9)
    assert box.split == "train" and box.params["kind"] == "box"
    fixed = sp.trial(ctx, box.spec, "planned-fixed", 7)
    assert fixed["failure"] == "slip" and not fixed["success"] and fixed["held_kg"] < box.params["weight_kg"]
    base = sp.trial(ctx, box.spec, sp.BASELINE, 7)
    assert base["success"] and base["failure"] is None and base["held_kg"] == pytest.approx(0.091)
    assert min(base["final_stiffness_npm"]) > 2 * max(base["planned_stiffness_npm"])
    assert base["planned_stiffness_npm"] == fixed["planned_stiffness_npm"]  # same plan for every arm
    fragile = member(POP, 16)
    gmm = sp.trial(ctx, fragile.spec, sp.METHOD, 7)
    assert gmm["failure"] == "crush" and gmm["max_normal_force_n"] > fragile.params["crush_limit_n"]


def test_same_seed_same_record(ctx):
    spec = member(POP, 16).spec
    assert sp.trial(ctx, spec, sp.METHOD, 7) == sp.trial(ctx, spec, sp.METHOD, 7)
    other = sp.trial(ctx, member(POP, 9).spec, "planned-fixed", 8)
    assert other == sp.trial(ctx, member(POP, 9).spec, "planned-fixed", 8)
