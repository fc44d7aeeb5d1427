"""The reactive task's population arms: shipped gains, a grasp plan without the object's mass,
one real trial per arm with a known outcome, the same seed giving the same record."""

import numpy as np
import pytest

from grasping.reactive import population as rp
from grasping.reactive.tuning import load_gains, trained_path
from sim.objects.populations import member, population


def test_arms_and_the_plan_read_no_object_truth():
    assert rp.DEFAULT_TRIALS == 2 and (rp.METHOD, rp.BASELINE) == ("reactive", "fixed-force")
    np.testing.assert_array_equal(rp.context(), load_gains(trained_path("water-bottle")))
    assert rp.TRIAL.start_force_n == rp.START_FORCE_N  # the plan does not read the object's mass
    with pytest.raises(ValueError):
        rp.trial(rp.context(), member(population("reactive"), 0).spec, "other", 0)


INDEX, SEED = 4, 1970077398  # a fragile val cup (0.35 kg, friction 0.35, crush limit 8.2 N); trial 1 of seed 0
METHOD_OUTCOME, BASELINE_OUTCOME = (True, None), (False, "drop")


@pytest.mark.slow
def test_one_trial_per_arm_reaches_its_known_outcome():
    spec = member(population("reactive"), INDEX).spec
    ctx = rp.context()
    method = rp.trial(ctx, spec, rp.METHOD, SEED)
    baseline = rp.trial(ctx, spec, rp.BASELINE, SEED)
    assert (method["success"], method["failure"]) == METHOD_OUTCOME
    assert (baseline["success"], baseline["failure"]) == BASELINE_OUTCOME
    assert rp.trial(ctx, spec, rp.METHOD, SEED) == method
