"""Tests of learning.acquisition: EI/PI/LCB against hand computation, exact maximisation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from graspchain.errors import InputError
from learning.acquisition import (check_acquisition, evaluate_acquisition, expected_improvement,
                                  lower_confidence_bound, maximize_acquisition,
                                  probability_of_improvement, score)
from learning.domain import DiscreteDomain
from learning.gp import JITTER, GaussianProcess
from learning.gridpost import DomainPosterior


def _phi(z):
    return math.exp(-0.5 * z * z) / math.sqrt(2 * math.pi)


def _Phi(z):
    return 0.5 * (1 + math.erf(z / math.sqrt(2)))


def test_ei_on_three_points_matches_hand_computation():
    # 1-D, bounds [0, 4], RBF, lengthscale 0.3 (unit cube), s = 1, noise 1e-4
    X = np.array([[0.0], [1.0], [3.0]])
    y = np.array([2.0, 0.5, 1.0])
    gp = GaussianProcess("rbf", bounds=([0.0], [4.0]), lengthscale=0.3, signal_variance=1.0,
                         noise_variance=1e-4, optimize=False).fit(X, y)
    xq = np.array([[2.0], [0.5], [4.0]])
    u, uq = X[:, 0] / 4, xq[:, 0] / 4
    ym, ys = y.mean(), y.std()
    K = np.exp(-0.5 * ((u[:, None] - u[None, :]) / 0.3) ** 2) + (1e-4 + JITTER) * np.eye(3)
    best, xi = 0.5, 0.01
    mean, std = gp.predict(xq, return_std=True)
    for i, q in enumerate(uq):
        ks = np.exp(-0.5 * ((q - u) / 0.3) ** 2)
        mu = ym + ys * ks @ np.linalg.solve(K, (y - ym) / ys)
        sd = ys * math.sqrt(1.0 - ks @ np.linalg.solve(K, ks))
        imp = best - mu - xi
        ei = imp * _Phi(imp / sd) + sd * _phi(imp / sd)
        assert mean[i] == pytest.approx(mu, rel=1e-10)
        assert std[i] == pytest.approx(sd, rel=1e-8)
        assert expected_improvement(mean[i:i + 1], std[i:i + 1], best, xi)[0] == pytest.approx(ei, rel=1e-8)
        assert probability_of_improvement(mean[i:i + 1], std[i:i + 1], best, xi)[0] == \
            pytest.approx(_Phi(imp / sd), rel=1e-8)
        assert lower_confidence_bound(mean[i:i + 1], std[i:i + 1], 2.0)[0] == pytest.approx(mu - 2 * sd)


def test_zero_std_limits():
    mean = np.array([0.0, 2.0])
    std = np.zeros(2)
    np.testing.assert_array_equal(expected_improvement(mean, std, best=1.0, xi=0.0), [1.0, 0.0])
    np.testing.assert_array_equal(probability_of_improvement(mean, std, best=1.0, xi=0.0), [1.0, 0.0])


def test_ei_increases_with_std_and_decreases_with_mean():
    s = np.linspace(0.01, 3, 50)
    ei = expected_improvement(np.zeros(50), s, best=0.0)
    assert np.all(np.diff(ei) > 0)
    m = np.linspace(-2, 2, 50)
    assert np.all(np.diff(expected_improvement(m, np.ones(50), best=0.0)) < 0)


DOMAIN = DiscreteDomain.from_ranges([(0.0, 2.0, 0.1), (0.0, 1.9, 0.1), (0.0, 0.9, 0.1)])


@pytest.mark.parametrize("kind", ["ei", "pi", "lcb"])
@pytest.mark.parametrize("n", [4, 30])
def test_pruned_maximiser_equals_dense(kind, n):
    rng = np.random.default_rng(n)
    X = DOMAIN.points()[rng.choice(DOMAIN.size, n, replace=False)]
    y = np.cos(3 * X[:, 0]) * np.sin(2 * X[:, 1]) + X[:, 2] + 0.05 * rng.standard_normal(n)
    gp = GaussianProcess(bounds=(DOMAIN.lower, DOMAIN.upper), n_restarts=1).fit(X, y)
    post = DomainPosterior(gp, DOMAIN, chunk_points=500)
    values = evaluate_acquisition(post, kind, y.min())
    i, v = maximize_acquisition(post, kind, y.min())
    assert i == int(np.argmax(values))
    assert v == pytest.approx(values.max(), rel=1e-12)
    assert maximize_acquisition(post, kind, y.min(), prune=False)[0] == i
    mean, std = gp.predict(DOMAIN.points(), return_std=True)
    np.testing.assert_allclose(values, score(kind, mean, std, y.min()), rtol=1e-7, atol=1e-10)


def test_names_and_errors():
    assert check_acquisition("ucb") == "lcb"
    with pytest.raises(InputError, match="acquisition"):
        check_acquisition("thompson")
    gp = GaussianProcess(bounds=(DOMAIN.lower, DOMAIN.upper)).fit(DOMAIN.points(0, 3), [0.0, 1.0, 2.0])
    post = DomainPosterior(gp, DOMAIN)
    with pytest.raises(InputError, match="best"):
        maximize_acquisition(post, "ei", float("nan"))
    with pytest.raises(InputError, match="DomainPosterior"):
        maximize_acquisition(gp, "ei", 0.0)


def test_fallback_and_small_rounds_give_same_maximiser(monkeypatch):
    import learning.acquisition as acq

    rng = np.random.default_rng(5)
    X = DOMAIN.points()[rng.choice(DOMAIN.size, 10, replace=False)]
    y = np.sin(4 * X[:, 0]) + X[:, 1]
    gp = GaussianProcess(bounds=(DOMAIN.lower, DOMAIN.upper), n_restarts=1).fit(X, y)
    post = DomainPosterior(gp, DOMAIN)
    expected = maximize_acquisition(post, "ei", y.min())
    monkeypatch.setattr(acq, "DENSE_FRACTION", 0.0)
    assert maximize_acquisition(post, "ei", y.min())[0] == expected[0]
    monkeypatch.setattr(acq, "DENSE_FRACTION", 0.25)
    monkeypatch.setattr(acq, "TOP_POINTS", 3)
    monkeypatch.setattr(acq, "ROUND_POINTS", 5)      # many small rounds
    for kind in ("ei", "pi", "lcb"):
        dense = int(np.argmax(evaluate_acquisition(post, kind, y.min())))
        assert maximize_acquisition(post, kind, y.min())[0] == dense
    monkeypatch.setattr(acq, "LEVEL2_POINTS", 10)     # straight to the per-point std bound
    for kind in ("ei", "pi", "lcb"):
        dense = int(np.argmax(evaluate_acquisition(post, kind, y.min())))
        assert maximize_acquisition(post, kind, y.min())[0] == dense


def test_flat_mean_all_equal_observations():
    """All first trials failed (+100): the mean is flat, EI is driven by the std alone."""
    X = DOMAIN.points()[[0, 1500, 2900, 4100, 777]]
    gp = GaussianProcess(bounds=(DOMAIN.lower, DOMAIN.upper), n_restarts=1).fit(X, np.full(5, 100.0))
    post = DomainPosterior(gp, DOMAIN)
    for kind in ("ei", "pi", "lcb"):
        values = evaluate_acquisition(post, kind, 100.0)
        i, v = maximize_acquisition(post, kind, 100.0)
        assert v == pytest.approx(values.max(), rel=1e-9)
        assert values[i] == pytest.approx(values.max(), rel=1e-9)


@pytest.mark.parametrize("kind", ["ei", "pi", "lcb"])
def test_mean_threshold_inverts_the_bound(kind):
    from learning.acquisition import mean_threshold, score_upper_bound

    best, sigma = 0.3, 1.7
    means = np.linspace(-6, 6, 2001)
    upper = score_upper_bound(kind, means, np.full_like(means, sigma), best)
    for lower in (upper.min() + 1e-3, np.median(upper), upper.max() - 1e-6):
        m = mean_threshold(kind, lower, sigma, best)
        assert np.all(upper[means > m] < lower)
        assert np.all(upper[means <= m - 1e-6] >= lower - 1e-12)


@pytest.mark.parametrize("kind", ["ei", "pi", "lcb"])
def test_excluded_points_are_never_returned(kind, monkeypatch):
    """``exclude`` (the observed points, as BayesianOptimizer passes them): the maximiser of the
    dense evaluation over the other points, on every pruning path; all excluded: plain argmax."""
    import learning.acquisition as acq

    rng = np.random.default_rng(11)
    X = DOMAIN.points()[rng.choice(DOMAIN.size, 12, replace=False)]
    y = np.sin(4 * X[:, 0]) + X[:, 1] + 0.1 * rng.standard_normal(12)
    gp = GaussianProcess(bounds=(DOMAIN.lower, DOMAIN.upper), n_restarts=1).fit(X, y)
    post = DomainPosterior(gp, DOMAIN, chunk_points=500)
    values = evaluate_acquisition(post, kind, y.min())
    top = np.argsort(-values)[:40]                # block the 40 best points
    expected = int(np.argmax(np.where(np.isin(np.arange(DOMAIN.size), top), -np.inf, values)))
    assert maximize_acquisition(post, kind, y.min(), exclude=top)[0] == expected
    assert maximize_acquisition(post, kind, y.min(), exclude=top, prune=False)[0] == expected
    monkeypatch.setattr(acq, "LEVEL2_POINTS", 10)
    assert maximize_acquisition(post, kind, y.min(), exclude=top)[0] == expected
    monkeypatch.setattr(acq, "DENSE_FRACTION", 0.0)
    assert maximize_acquisition(post, kind, y.min(), exclude=top)[0] == expected
    everything = np.arange(DOMAIN.size)
    assert maximize_acquisition(post, kind, y.min(), exclude=everything)[0] == int(np.argmax(values))
    with pytest.raises(InputError, match="exclude"):
        maximize_acquisition(post, kind, y.min(), exclude=[DOMAIN.size])
