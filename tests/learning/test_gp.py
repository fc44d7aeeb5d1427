"""Tests of learning.gp: hand-computed posterior on 3 points, hyperparameter fit, prior mean,
scikit-learn contract, input errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from graspchain.errors import InputError
from learning.gp import JITTER, GaussianProcess

X3 = np.array([[0.0, 0.0], [1.0, 2.0], [2.0, 1.0]])
Y3 = np.array([1.0, -0.5, 2.0])
BOUNDS = (np.array([0.0, 0.0]), np.array([2.0, 2.0]))
LS = np.array([0.5, 0.8])
SF, SN = 1.5, 0.01
XQ = np.array([[0.5, 1.5], [1.0, 1.0], [2.0, 1.0]])


def _corr(kernel, r2):
    if kernel == "rbf":
        return math.exp(-0.5 * r2)
    t = math.sqrt(5 * r2)
    return (1 + t + t * t / 3) * math.exp(-t)


def _hand_posterior(kernel):
    """Posterior by the textbook formulas, written out point by point."""
    u = X3 / 2.0
    uq = XQ / 2.0
    ym, ys = Y3.mean(), Y3.std()
    z = (Y3 - ym) / ys

    def k(a, b):
        return SF * _corr(kernel, float(np.sum(((a - b) / LS) ** 2)))

    K = np.array([[k(a, b) for b in u] for a in u]) + (SN + JITTER) * np.eye(3)
    means, stds = [], []
    for q in uq:
        ks = np.array([k(q, b) for b in u])
        means.append(ym + ys * ks @ np.linalg.solve(K, z))
        stds.append(ys * math.sqrt(max(SF - ks @ np.linalg.solve(K, ks), 0.0)))
    sign, logdet = np.linalg.slogdet(K)
    lml = -0.5 * z @ np.linalg.solve(K, z) - 0.5 * logdet - 1.5 * math.log(2 * math.pi)
    return np.array(means), np.array(stds), lml


def _fixed(kernel, **kw):
    return GaussianProcess(kernel, bounds=BOUNDS, lengthscale=LS, signal_variance=SF, noise_variance=SN,
                           optimize=False, **kw)


@pytest.mark.parametrize("kernel", ["matern52", "rbf"])
def test_posterior_on_three_points_matches_hand_computation(kernel):
    gp = _fixed(kernel).fit(X3, Y3)
    mean, std = gp.predict(XQ, return_std=True)
    hm, hs, lml = _hand_posterior(kernel)
    np.testing.assert_allclose(mean, hm, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(std, hs, rtol=1e-8, atol=1e-10)
    assert gp.log_marginal_likelihood() == pytest.approx(lml, rel=1e-10)
    # at a training point with little noise the mean nearly interpolates
    assert mean[2] == pytest.approx(2.0, abs=0.05)


def test_fit_improves_marginal_likelihood():
    rng = np.random.default_rng(1)
    X = rng.random((25, 2)) * 2
    y = np.sin(3 * X[:, 0]) + 0.3 * X[:, 1] + 0.05 * rng.standard_normal(25)
    gp = GaussianProcess(bounds=BOUNDS, hyperprior=False, random_state=0).fit(X, y)
    theta_init = np.array([math.log(0.4), math.log(0.4), 0.0, math.log(0.02)])
    assert gp.log_marginal_likelihood() > gp.log_marginal_likelihood(theta_init) + 1.0
    # the optimum is a stationary point: small changes do not improve it
    for i in range(theta_init.size):
        step = np.zeros_like(theta_init)
        step[i] = 1e-3
        assert gp.log_marginal_likelihood(gp.theta_ + step) <= gp.log_marginal_likelihood() + 1e-6


def test_tiny_data_does_not_degenerate():
    gp = GaussianProcess(bounds=BOUNDS).fit(X3, Y3)
    assert np.all(gp.lengthscale_ > 0.05) and np.all(gp.lengthscale_ < 20)
    assert 1e-6 <= gp.noise_variance_ < 1.0
    mean, std = gp.predict(np.array([[2.0, 2.0], [0.0, 2.0]]), return_std=True)
    assert np.all(np.isfinite(mean)) and np.all(std > 0.1 * Y3.std())


def test_fit_is_deterministic_and_returns_self():
    gp = GaussianProcess(bounds=BOUNDS, random_state=3)
    assert gp.fit(X3, Y3) is gp
    other = GaussianProcess(bounds=BOUNDS, random_state=3).fit(X3, Y3)
    np.testing.assert_array_equal(gp.theta_, other.theta_)


def test_init_stores_parameters_only():
    gp = GaussianProcess("rbf", lengthscale=0.3)
    assert not [k for k in vars(gp) if k.endswith("_")]
    assert gp.kernel == "rbf" and gp.lengthscale == 0.3


def test_chunked_prediction_equals_one_block():
    gp = _fixed("matern52").fit(X3, Y3)
    rng = np.random.default_rng(2)
    Xq = rng.random((11, 2)) * 2
    a = gp.predict(Xq, return_std=True)
    gp.chunk_size = 3
    b = gp.predict(Xq, return_std=True)
    np.testing.assert_allclose(a[0], b[0], rtol=1e-13)
    np.testing.assert_allclose(a[1], b[1], rtol=1e-12)


def test_prior_mean_gives_zero_mean_residual_gp():
    def prior(X):
        return 10.0 * X[:, 0] - 3.0

    gp = _fixed("matern52", prior_mean=prior).fit(X3, Y3)
    assert gp.y_offset_ == 0.0
    far = np.array([[40.0, -40.0]])
    assert gp.predict(far)[0] == pytest.approx(prior(far)[0], abs=1e-9)   # eq. 5 far from data
    resid = Y3 - prior(X3)
    assert gp.y_scale_ == pytest.approx(np.sqrt(np.mean(resid ** 2)))
    np.testing.assert_allclose(gp.predict(X3), Y3, atol=0.1)


def test_bad_inputs_raise_input_error():
    gp = GaussianProcess(bounds=BOUNDS)
    with pytest.raises(InputError, match="not fitted"):
        gp.predict(XQ)
    with pytest.raises(InputError, match="2-D"):
        gp.fit(np.zeros(3), Y3)
    with pytest.raises(InputError, match="shape"):
        gp.fit(X3, Y3[:2])
    with pytest.raises(InputError, match="finite"):
        gp.fit(X3, np.array([1.0, np.nan, 0.0]))
    with pytest.raises(InputError, match="at least 1"):
        gp.fit(np.zeros((0, 2)), np.zeros(0))
    gp.fit(X3, Y3)
    with pytest.raises(InputError, match="2 columns"):
        gp.predict(np.zeros((4, 3)))
    with pytest.raises(InputError, match="kernel"):
        GaussianProcess("cubic").fit(X3, Y3)
    with pytest.raises(InputError, match="bounds"):
        GaussianProcess(bounds=([0, 0], [1])).fit(X3, Y3)
    with pytest.raises(InputError, match="noise_variance"):
        GaussianProcess(noise_variance=-1.0).fit(X3, Y3)
    with pytest.raises(InputError, match="lengthscale"):
        GaussianProcess(lengthscale=[1.0, -2.0], optimize=False).fit(X3, Y3)
    with pytest.raises(InputError, match="prior_mean"):
        GaussianProcess(prior_mean=lambda X: np.zeros(2)).fit(X3, Y3)


def test_min_lengthscale_bounds_the_fit_on_spiky_data():
    """Two clusters of equal inputs with bimodal outputs (a success and a drop at the same
    point): unbounded, the fit may explain them by spikes; bounded, every lengthscale is at
    least the bound and the repeats are averaged as noise."""
    rng = np.random.default_rng(0)
    X = np.repeat(rng.uniform(0, 2, size=(6, 2)), 3, axis=0)
    y = np.where(rng.uniform(size=len(X)) < 0.3, 100.0, 1.0)
    gp = GaussianProcess("rbf", bounds=BOUNDS, min_lengthscale=0.3).fit(X, y)
    assert np.all(gp.lengthscale_ >= 0.3 - 1e-12)
    assert gp.noise_variance_ > 0.05
    with pytest.raises(InputError, match="min_lengthscale"):
        GaussianProcess(bounds=BOUNDS, min_lengthscale=0.0).fit(X3, Y3)
