"""The reactive task's arms for ``graspchain eval population --task reactive`` (:mod:`grasping.population`).

- ``reactive`` (the method): :class:`~grasping.reactive.controller.ReactiveController` with the
  shipped tuned gains of the water bottle (``trained/reactive-water-bottle.npz``) for every
  object. How gains carry to a new object was chosen on val members (docs/reactive.md): the
  bottle's gains on every object held 8 of 10, the gains of the training object nearest in
  perceived width and height 7 of 10, the cup's 5, either carton's 4 (they crush cups).
- ``fixed-force`` (the baseline): :class:`~grasping.reactive.controller.FixedForceController`
  at the same start force, the usual grasp without reactive control.

Neither arm reads the object's mass or friction: the grasp plan is :data:`TRIAL`, the default
plan of :func:`sim.tasks.pick_place.grasp_plan` (a fixed start force
:data:`~sim.tasks.pick_place.START_FORCE_N` for every object, the perceived width with a ±5 mm
perception error). The route is the seed's test
pick-and-place (``pick-place``, 21 s: lift, move, rotate, a 3 s shake, place); the separate
shake test is not run (it would cost 65 % more per trial). Outcomes and failure modes come from
the trial's physics (:class:`sim.tasks.pick_place.TrialResult`): ``slip``, ``drop``, ``crush``.
"""

from __future__ import annotations

import numpy as np

from grasping.reactive.controller import FixedForceController, ReactiveController
from grasping.reactive.tuning import load_gains, trained_path
from sim.objects.contents import FilledSpec
from sim.tasks.pick_place import START_FORCE_N, TrialConfig, run_trial
from sim.tasks.routes import get as get_route

METHOD = "reactive"
BASELINE = "fixed-force"
DEFAULT_TRIALS = 2
ROUTE = "pick-place"
GAINS_OF = "water-bottle"
TRIAL = TrialConfig()
"""The default trial: start force ``START_FORCE_N`` (5 N, chosen on train members), ±5 mm width error."""
FAILURES = {"slipped": "slip", "dropped": "drop", "crushed": "crush"}


def context() -> np.ndarray:
    """The shipped gains (3,) the method uses on every object."""
    return load_gains(trained_path(GAINS_OF))


def trial(ctx: np.ndarray, spec: FilledSpec, arm: str, seed: int) -> dict:
    """One pick-and-place of ``arm`` on ``spec`` with trial seed ``seed`` (see the module docstring)."""
    if arm == METHOD:
        controller = ReactiveController(ctx)
    elif arm == BASELINE:
        controller = FixedForceController(START_FORCE_N)
    else:
        raise ValueError(f"unknown arm {arm!r}")  # programming error: the runner passes METHOD or BASELINE
    res = run_trial(spec, get_route(ROUTE), controller, seed=seed, config=TRIAL)
    return {"success": res.outcome == "success", "failure": FAILURES.get(res.outcome),
            "max_normal_n": round(res.max_normal_n, 3), "max_slip_m": round(res.max_slip_m, 5),
            "failure_time_s": None if res.failure_time_s is None else round(res.failure_time_s, 3)}
