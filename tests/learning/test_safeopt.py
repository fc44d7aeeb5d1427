"""Safe Bayesian optimisation (Algorithm 1 of the seed) and the driver."""

import numpy as np
import pytest
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import RBF, ConstantKernel

from graspchain.errors import InputError
from learning.domain import DiscreteDomain
from learning.safeopt import NoSafePointError, SafeBayesianOptimizer, run_safe_bo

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
        SafeBayesianOptimizer(toy_optimizer().domain, 0.0, [[0.52, 0.5]], lengthscale=0.2)
    with pytest.raises(InputError, match="lengthscale"):
        toy_optimizer(lengthscale=[0.1, 0.2, 0.3])
    with pytest.raises(InputError, match="best_observed"):
        toy_optimizer().best_observed()


def test_hyperparameters_are_checked():
    for bad in (dict(beta=0.0), dict(signal_std=-1.0), dict(noise_std=-0.5), dict(confidence="half")):
        with pytest.raises(InputError):
            toy_optimizer(**bad)
    assert toy_optimizer(noise_std=0.0).ask() is not None
