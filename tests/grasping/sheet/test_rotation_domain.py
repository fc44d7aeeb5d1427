"""The seed-003 rotation task's domain, criterion, stop rule and first grasp point (eqs. 11, 18-20),
and safe BO with the seed's constants on them."""

import numpy as np
import pytest

from graspchain.errors import InputError
from grasping.sheet.rotation_domain import initial_grasp_point, rotation_criterion, rotation_domain, rotation_stop
from learning.safeopt import SafeBayesianOptimizer, run_safe_bo


def test_rotation_domain_is_eq20_in_metres():
    dom = rotation_domain()
    assert dom.shape == (36, 16)
    np.testing.assert_allclose(dom.lower, [0.0, 0.0])
    np.testing.assert_allclose(dom.upper, [0.070, 0.030])
    np.testing.assert_allclose(np.diff(dom.axes[0]), 0.002)


def test_rotation_criterion_and_stop():
    assert rotation_criterion(np.radians(60.0)) == pytest.approx(60.0)
    assert rotation_criterion(np.radians(120.0)) == pytest.approx(60.0)
    assert rotation_criterion(0.0) == 0.0
    stop = rotation_stop()
    assert stop(86.0) and not stop(85.0) and stop(94.9)


def test_initial_grasp_point_eqs_18_19():
    # m = argmax |l_m|: the longer side; halfway from the centroid to its far end
    np.testing.assert_allclose(initial_grasp_point(0.030, 0.020, 0.030, 0.010), [0.015, 0.020])
    np.testing.assert_allclose(initial_grasp_point(0.030, 0.020, 0.010, 0.040), [0.050, 0.020])
    # the seed's 70 mm box, centroid in the middle: a_1 = (52.5 mm) -> grid point 52 mm (Table III)
    a1 = initial_grasp_point(0.035, 0.024, 0.035, 0.035, domain=rotation_domain())
    np.testing.assert_allclose(a1, [0.052, 0.024])
    with pytest.raises(InputError, match="l_1, l_2 >= 0"):
        initial_grasp_point(0.03, 0.02, -0.01, 0.01)


def test_initial_grasp_point_takes_the_side_inside_the_domain():
    dom = rotation_domain()  # y in 0-70 mm
    # a 110 mm sheet: the +y point (82.5 mm) is outside the domain, the -y point (27.5 mm) inside
    np.testing.assert_allclose(initial_grasp_point(0.055, 0.020, 0.055, 0.055, domain=dom), [0.028, 0.020])
    # ... even when +y is measured a little longer
    np.testing.assert_allclose(initial_grasp_point(0.055, 0.020, 0.054, 0.056, domain=dom), [0.028, 0.020])
    # without a domain eq. (18) is taken as written
    np.testing.assert_allclose(initial_grasp_point(0.055, 0.020, 0.055, 0.055), [0.0825, 0.020])
    # both points outside (95 and 150 mm): the longer side's, snapped to the domain's edge
    np.testing.assert_allclose(initial_grasp_point(0.100, 0.020, 0.010, 0.100, domain=dom), [0.070, 0.020])


def test_seed_configuration_on_a_synthetic_rotation():
    """Algorithm 1 with the seed's constants (b = 7.07 mm, beta = 60, sigma_w = 0.05, J_min = 0)."""
    gravity = np.array([0.041, 0.008])

    def theta_deg(a):  # rotation grows with the lever arm to the centre of gravity: 90 deg at 20 mm
        return 4.5e3 * np.linalg.norm(np.atleast_2d(a) - gravity, axis=1)

    def J(a):
        return 90.0 - np.abs(90.0 - theta_deg(a))

    dom = rotation_domain()
    a1 = initial_grasp_point(0.035, 0.016, 0.035, 0.035, domain=dom)
    opt = SafeBayesianOptimizer(dom, 0.0, [a1], beta=60.0, lengthscale=0.00707, signal_std=1.0,
                                noise_std=0.05, random_state=0)
    rng = np.random.default_rng(2)
    result = run_safe_bo(lambda a: float(J(a)[0] + 0.05 * rng.normal()), opt, max_trials=30,
                         stop=rotation_stop(90.0, 5.0))
    assert result.stopped and result.n_trials < 30
    assert abs(result.values[-1] - 90.0) < 5.0
    assert result.in_safe_set.all() and np.all(J(result.points) > 0.0)
    assert np.all([dom.contains(p) for p in result.points])
