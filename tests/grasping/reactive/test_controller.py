"""The reactive controller's pieces: state, reference update, control law, cost, phases."""

import numpy as np
import pytest

from graspchain.errors import FieldError
from grasping.reactive.controller import (ReactiveConfig, ReactiveController, ReferenceUpdater, control_increment, cost,
                               state_from_wrenches, window_slope)


def test_state_averages_fingers_and_keeps_torque_magnitude():
    w = np.array([[3.0, 4.0, -10.0, 0.1, 0.2, 0.05],
                  [0.0, 1.0, -12.0, 0.0, 0.0, -0.05]])
    np.testing.assert_allclose(state_from_wrenches(w), [3.0, -11.0, 0.05])


def test_window_slope_is_the_regression_slope():
    t = np.arange(10) / 70.0
    X = np.c_[2.0 + 3.0 * t, np.full(10, 5.0), -t]
    np.testing.assert_allclose(window_slope(X, 1 / 70.0), [3.0, 0.0, -1.0], atol=1e-9)


def test_reference_holds_on_a_ramp_and_follows_a_plateau():
    period = 1 / 70.0
    ref = ReferenceUpdater(n=10, kappa=(1.0, 1.0, 1.0), period_s=period, mask=(True, False, True))
    for k in range(10):
        ref.push([1.0, -2.0, 0.01])
    np.testing.assert_allclose(ref.initialise(), [1.0, -2.0, 0.01])
    x = np.array([1.0, -2.0, 0.01])
    frozen = None
    for k in range(30):  # a ramp of 5 units/s on every state: once the window sees it, no update
        x = x + np.array([5.0, -5.0, 5.0]) * period
        ref.push(x)
        r = ref.update().copy()
        if k == 4:
            frozen = r
        if k > 4:
            np.testing.assert_allclose(r, frozen)
    assert frozen[1] == pytest.approx(-2.0)
    assert np.all(np.abs(x[[0, 2]] - frozen[[0, 2]]) > 1.5)  # the reference stayed behind the ramp
    plateau = x.copy()
    for k in range(10):  # the window fills with the plateau: slope 0, the reference follows
        ref.push(plateau)
        r = ref.update()
    np.testing.assert_allclose(r[[0, 2]], plateau[[0, 2]])
    assert r[1] == pytest.approx(-2.0)  # the normal-force reference is masked: never updated


def test_default_window_keeps_the_reference_at_the_mean_of_a_shake():
    """A 2.5 Hz, 1.5 N oscillation of F_t around 3 N (the bottle in the shake test): with the
    default window (a full period) the reference stays near 3 N; a half-period window passes
    the slope test at the crests and drags the reference towards them."""
    def worst_offset(n):
        cfg = ReactiveConfig(window=n)
        ref = ReferenceUpdater(n=cfg.window, kappa=cfg.kappa, period_s=1 / 70.0, mask=cfg.update_mask)
        t = np.arange(400) / 70.0
        ft = 3.0 + 1.5 * np.sin(2 * np.pi * 2.5 * t)
        for k in range(n):
            ref.push([ft[k], -7.0, 0.01])
        ref.initialise()
        worst = 0.0
        for k in range(n, len(t)):
            ref.push([ft[k], -7.0, 0.01])
            worst = max(worst, abs(ref.update()[0] - 3.0))
        return worst

    assert worst_offset(ReactiveConfig().window) < 0.4
    assert worst_offset(14) > 0.8


def test_control_law_is_asymmetric():
    g = [-1.0, -2.0, -10.0]
    assert control_increment(g, [1.0, 0.0, 0.0], 0.2) == pytest.approx(-1.0)   # load rises: close fast
    assert control_increment(g, [-1.0, 0.0, 0.0], 0.2) == pytest.approx(0.2)   # load falls: open slowly
    assert control_increment(g, [1.0, -1.0, 0.0], 0.2) == pytest.approx(-1.0 + 0.4)
    assert control_increment(g, [0.0, 0.0, -0.1], 0.0) == pytest.approx(0.0)
    assert control_increment(g, [0.0, 0.0, 0.1], 0.0) == pytest.approx(-1.0)


def test_cost_on_a_hand_computed_sequence():
    e = [[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 0.1]]
    du = [0.5, -1.0, 0.0]
    rho = [0.0, 0.0, 2000.0]
    # (10*1 + 0.25) + (4 + 1) + (100*0.01 + 2000), over N = 3
    assert cost(e, du, rho) == pytest.approx((10.25 + 5.0 + 2001.0) / 3)
    assert cost(e, du, rho, Q=(1, 1, 1), R=0.0) == pytest.approx((1 + 4 + 0.01 + 2000) / 3)
    with pytest.raises(ValueError):
        cost(e, du[:2], rho)


def _wrench(ft, fz, tz=0.0):
    return np.array([[ft, 0.0, -fz, 0.0, 0.0, tz], [ft, 0.0, -fz, 0.0, 0.0, -tz]])


def test_controller_closes_to_contact_squeezes_to_the_plan_then_reacts():
    cfg = ReactiveConfig(window=5, close_speed_mps=0.035, squeeze_speed_mps=0.007)
    ctrl = ReactiveController([-0.1, -0.01, -1.0], cfg)
    ctrl.reset(0.09, plan_force_n=2.0)
    w, _ = ctrl.step(0.0, _wrench(0.0, 0.0), 0.09)
    assert w == pytest.approx(0.09 - 0.0005)  # 35 mm/s at 70 Hz
    assert ctrl.mode == "closing"
    ctrl.step(0.1, _wrench(0.0, 1.0), 0.07)  # contact on both pads
    assert ctrl.mode == "squeezing"
    w, f = ctrl.step(0.12, _wrench(0.0, 1.0), 0.07)
    assert w == pytest.approx(0.09 - 0.0005 - 0.0001) and f == cfg.force_n  # 7 mm/s
    w2, _ = ctrl.step(0.14, _wrench(0.0, 2.0), 0.07)  # the plan's force: hold that command
    assert ctrl.mode == "settling" and w2 == pytest.approx(w)
    for k in range(5):
        ctrl.step(0.2 + k / 70, _wrench(0.2, 2.0), 0.069)
    assert ctrl.mode == "reactive"
    u0 = ctrl.u_mm
    ctrl.step(0.4, _wrench(3.2, 2.0), 0.069)  # F_t rises 3 N above its reference
    assert ctrl.u_mm - u0 == pytest.approx(-0.3, abs=1e-6)
    assert ctrl.log["rho"][-1] == 0.0
    for k in range(6):  # nothing in the fingers: the drop penalty
        ctrl.step(0.5 + k / 70, _wrench(0.0, 0.0), 0.069)
    assert ctrl.log["rho"][-1] == cfg.penalty
    assert ctrl.cost() > cfg.penalty / 10


def test_config_is_validated():
    with pytest.raises(FieldError):
        ReactiveConfig(epsilon=1.0)
    with pytest.raises(FieldError):
        ReactiveController([0.0, 0.0])


@pytest.mark.slow
def test_known_good_gain_holds_the_bottle_and_zero_gain_drops_it():
    """The shake test with the grasp plan's force: the tuned gains squeeze as the shake loads the
    grasp and hold; zero gains keep the plan force, which holds at rest only, and drop it."""
    from grasping.reactive.tuning import EVAL_SEED_BASE, load_gains, trained_path
    from sim.objects.contents import get
    from sim.tasks.pick_place import run_trial
    from sim.tasks.routes import get as get_route

    route = get_route("shake")
    good = ReactiveController(load_gains(trained_path("water-bottle")))
    held = run_trial(get("water-bottle"), route, good, seed=EVAL_SEED_BASE)
    assert held.outcome == "success"
    assert held.trace["normal_true"][-1].min() > 5.0  # the controller closed in during the shake
    zero = ReactiveController([0.0, 0.0, 0.0])
    dropped = run_trial(get("water-bottle"), route, zero, seed=EVAL_SEED_BASE)
    assert dropped.outcome == "dropped"
    assert zero.cost() > good.cost() + 500  # the drop penalty
