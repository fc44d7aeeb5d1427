"""Safe Bayesian optimisation (Algorithm 1 of the seed), the rotation helpers and the driver."""

import numpy as np
import pytest
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import RBF, ConstantKernel

from graspchain.errors import InputError
from learning.domain import DiscreteDomain
from learning.safeopt import (NoSafePointError, SafeBayesianOptimizer, initial_grasp_point, rotation_criterion,
                              rotation_domain, rotation_stop, run_safe_bo)

CENTRE = np.array([0.7, 0.6])


def bump(a):
    """Toy objective on [0, 1]^2: maximum 1 at CENTRE, unsafe (< 0) farther than 0.37 from it."""
    a = np.atleast_2d(a)
    return 1.5 * np.exp(-np.sum((a - CENTRE) ** 2, axis=1) / (2 * 0.25 ** 2)) - 0.5


def toy_optimizer(**over):
    dom = DiscreteDomain.from_ranges([(0.0, 1.0, 0.05), (0.0, 1.0, 0.05)])
    kw = dict(beta=2.0, lengthscale=0.2, signal_std=1.0, noise_std=0.05, random_state=0)
    kw.update(over)
    return SafeBayesianOptimizer(dom, 0.0, [[0.55, 0.5]], **kw)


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


def test_gp_matches_sklearn():
    opt = toy_optimizer(beta=3.0, signal_std=1.3, noise_std=0.1)
    X = np.array([[0.55, 0.5], [0.55, 0.45], [0.6, 0.6]])
    y = bump(X)
    for x, v in zip(X, y):
        opt.tell(x, v)
    kernel = ConstantKernel(1.3 ** 2, "fixed") * RBF(0.2, "fixed")
    ref = GaussianProcessRegressor(kernel, alpha=0.1 ** 2, optimizer=None).fit(X, y)
    mu_ref, sd_ref = ref.predict(opt.domain.points(), return_std=True)
    mu, sd = opt.posterior()
    np.testing.assert_allclose(mu, mu_ref, atol=1e-7)
    np.testing.assert_allclose(sd, sd_ref, atol=1e-6)
    lower, upper = opt.bounds()
    np.testing.assert_allclose(upper - mu, 3.0 * sd)  # eqs. (14)-(15): beta times sigma
    np.testing.assert_allclose(mu - lower, 3.0 * sd)


def test_initial_point_first_then_sets_are_nested():
    opt = toy_optimizer()
    safe = opt.safe_set()
    assert safe.sum() == 1 and safe[opt.domain.index_of([0.55, 0.5])]
    np.testing.assert_allclose(opt.ask(), [0.55, 0.5])
    opt.tell([0.55, 0.5], float(bump([0.55, 0.5])[0]))
    safe, maxim, expand = opt.safe_set(), opt.maximisers(), opt.expanders()
    assert safe.sum() > 1
    assert not (maxim & ~safe).any() and not (expand & ~safe).any()
    assert expand.any()
    lower, upper = opt.bounds()
    assert np.all(lower[safe] > 0) and np.all(upper[maxim] > lower.max())
    x = opt.ask()
    i = opt.domain.index_of(x)
    assert safe[i] and (maxim[i] or expand[i])
    width = upper - lower
    assert width[i] == pytest.approx(width[maxim | expand].max())


def test_never_leaves_the_safe_set_and_finds_the_optimum():
    opt = toy_optimizer()
    rng = np.random.default_rng(0)
    result = run_safe_bo(lambda a: float(bump(a)[0] + 0.05 * rng.normal()), opt, max_trials=25)
    assert result.n_trials == 25 and not result.stopped
    assert result.in_safe_set.all()
    assert np.all(bump(result.points) > 0.0)  # never evaluated in the unsafe region
    best_x, _ = opt.best_observed()
    assert np.linalg.norm(best_x - CENTRE) <= 0.11
    assert bump(best_x)[0] > 0.9
    # the unsafe corner was never reached and is not judged safe
    assert not opt.safe_set()[opt.domain.index_of([0.0, 0.0])]


def test_contained_intervals_never_shrink_the_safe_set():
    opt = toy_optimizer(contained_intervals=True, beta=3.0)
    rng = np.random.default_rng(1)
    previous = opt.safe_set()
    for _ in range(12):
        x = opt.ask()
        assert opt.safe_set()[opt.domain.index_of(x)]
        opt.tell(x, float(bump(x)[0] + 0.05 * rng.normal()))
        now = opt.safe_set()
        assert not (previous & ~now).any()
        previous = now


def test_sqrt_beta_reading_is_less_conservative():
    a = toy_optimizer(beta=9.0)
    b = toy_optimizer(beta=9.0, confidence="sqrt_beta")
    for opt in (a, b):
        opt.tell([0.55, 0.5], 0.8)
    assert b.safe_set().sum() > a.safe_set().sum()
    assert not (a.safe_set() & ~b.safe_set()).any()


def test_unsafe_start_raises_and_bad_input_is_refused():
    opt = toy_optimizer()
    opt.tell([0.55, 0.5], -0.2)
    assert not opt.safe_set().any()
    with pytest.raises(NoSafePointError):
        opt.ask()
    with pytest.raises(InputError, match="not a point"):
        opt.tell([0.52, 0.45], 1.0)
    with pytest.raises(InputError, match="finite"):
        opt.tell([0.55, 0.5], float("nan"))
    with pytest.raises(InputError, match="initial point"):
        toy_optimizer().__class__(rotation_domain(), 0.0, [[0.5, 0.5]], lengthscale=0.007)
    with pytest.raises(InputError, match="lengthscale"):
        toy_optimizer(lengthscale=[0.1, 0.2, 0.3])
    with pytest.raises(InputError, match="best_observed"):
        toy_optimizer().best_observed()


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


def test_hyperparameters_are_checked():
    for bad in (dict(beta=0.0), dict(signal_std=-1.0), dict(noise_std=-0.5), dict(confidence="half")):
        with pytest.raises(InputError):
            toy_optimizer(**bad)
    assert toy_optimizer(noise_std=0.0).ask() is not None
