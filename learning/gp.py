"""Gaussian-process regression in numpy/scipy (float64), scikit-learn style.

scipy (LAPACK/BLAS wrappers, L-BFGS-B) is imported inside the methods that compute with it, so
importing this module (and :mod:`learning.global_model`, e.g. to check a model file) loads none.

Model (all in *working units*, see below)::

    f ~ GP(0, s * c(r2)),   y_i = f(x_i) + eps_i,   eps_i ~ N(0, noise)

with ``c`` a unit-variance Matérn 5/2 or RBF correlation of the ARD-scaled squared distance
``r2`` (:mod:`learning.kernels`). Working units:

- inputs are mapped to the unit cube of ``bounds``: ``u = (x - lower) / (upper - lower)``
  (an axis of zero width keeps scale 1), so lengthscales are fractions of the domain width;
- outputs: without a prior mean, ``z = (y - mean(y)) / std(y)``; with a prior mean ``m``
  (transfer learning, seed eqs. 3-5) the GP models the residual ``r = y - m(x)`` with a *zero*
  prior mean (eq. 4, Remark 1): ``z = r / rms(r)``, so far from the data the prediction falls
  back to exactly ``m(x)`` (eq. 5). A scale that is 0 (one point, constant data) becomes 1.

Hyperparameters ``theta = [log l_1..log l_d, log s, log noise]`` (``log noise`` only when the
noise is learned) maximise the log marginal likelihood (Rasmussen & Williams eq. 5.8) plus, by
default, weak log-normal priors that keep tiny data sets from degenerating (lengthscales
around 0.4 of the domain width, signal variance around 1, noise around 2 % of the output
variance), by L-BFGS-B on ``theta`` within fixed bounds, from the initial values and
``n_restarts`` starts drawn (seeded) from the priors. One Cholesky factor per fit.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from graspchain.errors import InputError
from learning.base import ParamsMixin
from learning.checks import as_matrix
from learning.kernels import check_kernel, correlation, correlation_grad, scaled_sqdist
from learning.threads import single_threaded_blas

LOG_2PI = float(np.log(2.0 * np.pi))
JITTER = 1e-8
"""Added to the diagonal of the covariance (working units) for numerical stability."""

LENGTHSCALE_BOUNDS = (1e-2, 1e2)
SIGNAL_BOUNDS = (1e-2, 1e2)
NOISE_BOUNDS = (1e-6, 2.0)
LENGTHSCALE_PRIOR = (float(np.log(0.4)), 1.0)
"""(mean, std) of the normal prior on ``log l`` (unit-cube units)."""
SIGNAL_PRIOR = (0.0, 1.0)
"""(mean, std) of the normal prior on ``log s`` (standardised output units)."""
NOISE_PRIOR = (float(np.log(0.02)), 2.0)
"""(mean, std) of the normal prior on ``log noise`` (standardised output units)."""


def _positive_vector(value: object, d: int, what: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float).ravel()
    if arr.size == 1:
        arr = np.full(d, float(arr[0]))
    if arr.size != d or not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise InputError(f"{what}: expected a positive number or {d} positive numbers, got {value!r}")
    return arr


def _nonnegative(value: object, what: str) -> float:
    try:
        out = float(value)
    except (TypeError, ValueError):
        out = float("nan")
    if not (np.isfinite(out) and out >= 0):
        raise InputError(f"{what}: expected None or a number >= 0, got {value!r}")
    return out


class GaussianProcess(ParamsMixin):
    """GP regressor with Matérn 5/2 or RBF ARD kernel (see the module docstring for the model).

    Parameters (stored as given; validated in :meth:`fit`):
        kernel: ``"matern52"`` or ``"rbf"``.
        bounds: ``(lower, upper)``, each ``(d,)``, of the input box used for the unit-cube
            normalisation; ``None``: the range of the training inputs.
        lengthscale: initial (or, with ``optimize=False``, fixed) ARD lengthscales in unit-cube
            units, a number or ``(d,)``; ``None``: 0.4.
        signal_variance: initial/fixed signal variance ``s`` (standardised output units).
        noise_variance: fixed noise variance (standardised output units, i.e. a fraction of the
            output variance); ``None``: learned (initial value 0.02).
        optimize: fit the hyperparameters (else use the given ones).
        n_restarts: extra L-BFGS-B starts drawn from the hyperpriors.
        hyperprior: add the log-normal hyperpriors to the objective (MAP); ``False``: pure
            maximum marginal likelihood.
        prior_mean: callable ``(n, d) -> (n,)`` in output units; the GP then models
            ``y - prior_mean(X)`` (seed eqs. 3-5).
        random_state: seed of the restart draws.
        chunk_size: rows per block in :meth:`predict`.
        min_lengthscale: lower bound of the fitted lengthscales (unit-cube units; default 0.01).
            Raise it to a few grid steps when single noisy evaluations must not be explained
            by spikes between neighbouring grid points.

    Learned state: ``n_features_in_``, ``kernel_``, ``lower_``, ``scale_`` ``(d,)`` (input units),
    ``X_train_`` ``(n, d)``, ``Xn_`` ``(n, d)`` (unit cube), ``y_train_`` ``(n,)``,
    ``prior_train_`` ``(n,)``, ``y_offset_``, ``y_scale_`` (output units), ``lengthscale_``
    ``(d,)`` (unit-cube units), ``signal_variance_``, ``noise_variance_``, ``jitter_``
    (standardised units), ``theta_`` (log-hyperparameters), ``L_`` ``(n, n)`` (lower Cholesky
    factor of the working-unit covariance), ``alpha_`` ``(n,)``, ``log_marginal_likelihood_value_``.
    """

    def __init__(self, kernel: str = "matern52", *, bounds=None, lengthscale=None,
                 signal_variance: float = 1.0, noise_variance: float | None = None,
                 optimize: bool = True, n_restarts: int = 3, hyperprior: bool = True,
                 prior_mean: Callable[[np.ndarray], np.ndarray] | None = None,
                 random_state: int = 0, chunk_size: int = 4096, min_lengthscale: float = LENGTHSCALE_BOUNDS[0]):
        self.kernel = kernel
        self.bounds = bounds
        self.lengthscale = lengthscale
        self.signal_variance = signal_variance
        self.noise_variance = noise_variance
        self.optimize = optimize
        self.n_restarts = n_restarts
        self.hyperprior = hyperprior
        self.prior_mean = prior_mean
        self.random_state = random_state
        self.chunk_size = chunk_size
        self.min_lengthscale = min_lengthscale

    # ------------------------------------------------------------------ fitting
    def fit(self, X, y) -> "GaussianProcess":
        """Fit on inputs ``X`` ``(n, d)`` and outputs ``y`` ``(n,)``; returns ``self``."""
        import scipy.linalg as sla

        kernel = check_kernel(self.kernel)
        X = as_matrix(X, "GaussianProcess.fit X", min_rows=0)
        n, d = X.shape
        if n == 0:
            raise InputError("GaussianProcess.fit: expected at least 1 training point, got 0")
        y = np.asarray(y, dtype=float)
        if y.shape != (n,):
            raise InputError(f"GaussianProcess.fit y: expected shape ({n},) to match X, got {y.shape}")
        if not np.all(np.isfinite(y)):
            raise InputError("GaussianProcess.fit y: expected finite values, got NaN or inf")
        if not isinstance(self.n_restarts, (int, np.integer)) or self.n_restarts < 0:
            raise InputError(f"n_restarts: expected an integer >= 0, got {self.n_restarts!r}")
        lower, scale = self._normalisation(X)
        prior = self._prior_at(X)
        resid = y - prior
        if self.prior_mean is None:
            offset = float(np.mean(resid))
            spread = float(np.std(resid)) if n > 1 else 0.0
        else:
            offset = 0.0
            spread = float(np.sqrt(np.mean(resid * resid)))
        if not spread > 1e-12 * max(1.0, abs(offset)):
            spread = 1.0
        z = (resid - offset) / spread
        Xn = (X - lower) / scale
        learn_noise = self.noise_variance is None
        fixed_noise = None if learn_noise else _nonnegative(self.noise_variance, "noise_variance")
        theta0 = self._initial_theta(d, learn_noise)
        lo, hi = self._theta_bounds(d, learn_noise, self._min_lengthscale())
        diffs = np.stack([(Xn[:, None, k] - Xn[None, :, k]) ** 2 for k in range(d)])   # (d, n, n)
        with single_threaded_blas():
            if self.optimize:
                theta = self._optimise(theta0, lo, hi, diffs, z, fixed_noise, kernel)
                ls, sf, sn = self._unpack(theta, d, fixed_noise)
            else:   # the given values exactly (no log/exp round trip: a reloaded model is identical)
                ls = _positive_vector(0.4 if self.lengthscale is None else self.lengthscale, d, "lengthscale")
                sf = float(_positive_vector(self.signal_variance, 1, "signal_variance")[0])
                sn = 0.02 if fixed_noise is None else fixed_noise
                theta = np.concatenate([np.log(ls), [np.log(sf)]] + ([[np.log(sn)]] if learn_noise else []))
            L, jitter = self._cholesky(kernel, diffs, ls, sf, sn)
        alpha = sla.cho_solve((L, True), z, check_finite=False)

        self.n_features_in_ = d
        self.lower_, self.scale_ = lower, scale
        self.X_train_, self.y_train_ = X.copy(), y.copy()
        self.Xn_ = Xn
        self.prior_train_ = prior
        self.y_offset_, self.y_scale_ = offset, spread
        self.kernel_ = kernel
        self.theta_ = np.asarray(theta, dtype=float)
        self.lengthscale_, self.signal_variance_, self.noise_variance_ = ls, sf, sn
        self.jitter_ = jitter
        self.L_ = L
        self.alpha_ = alpha
        self.log_marginal_likelihood_value_ = float(
            -0.5 * z @ alpha - np.sum(np.log(np.diag(L))) - 0.5 * n * LOG_2PI)
        self._weights_cache = None
        return self

    def _normalisation(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        d = X.shape[1]
        if self.bounds is None:
            lower, upper = X.min(axis=0), X.max(axis=0)
        else:
            try:
                lower, upper = (np.asarray(b, dtype=float).ravel() for b in self.bounds)
            except (TypeError, ValueError):
                raise InputError(f"bounds: expected (lower, upper) of {d} numbers each, got {self.bounds!r}") from None
            if lower.shape != (d,) or upper.shape != (d,) or not np.all(np.isfinite(lower)) \
                    or not np.all(np.isfinite(upper)) or np.any(upper < lower):
                raise InputError(f"bounds: expected (lower, upper) of {d} finite numbers each with "
                                 f"lower <= upper, got {self.bounds!r}")
        scale = upper - lower
        scale = np.where(scale > 0, scale, 1.0)
        return lower.astype(float), scale.astype(float)

    def _prior_at(self, X: np.ndarray) -> np.ndarray:
        if self.prior_mean is None:
            return np.zeros(X.shape[0])
        values = np.asarray(self.prior_mean(X), dtype=float)
        if values.shape != (X.shape[0],) or not np.all(np.isfinite(values)):
            raise InputError(f"prior_mean: expected a callable returning {X.shape[0]} finite values "
                             f"for {X.shape[0]} points, got shape {values.shape}")
        return values

    def _initial_theta(self, d: int, learn_noise: bool) -> np.ndarray:
        ls = _positive_vector(0.4 if self.lengthscale is None else self.lengthscale, d, "lengthscale")
        sf = _positive_vector(self.signal_variance, 1, "signal_variance")
        parts = [np.log(ls), np.log(sf)]
        if learn_noise:
            parts.append([np.log(0.02)])
        return np.concatenate(parts)

    def _min_lengthscale(self) -> float:
        v = self.min_lengthscale
        if not (isinstance(v, (int, float, np.floating)) and LENGTHSCALE_BOUNDS[0] <= v < LENGTHSCALE_BOUNDS[1]):
            raise InputError(f"min_lengthscale: expected a number in [{LENGTHSCALE_BOUNDS[0]}, "
                             f"{LENGTHSCALE_BOUNDS[1]}) (unit-cube units), got {v!r}")
        return float(v)

    @staticmethod
    def _theta_bounds(d: int, learn_noise: bool, min_lengthscale: float) -> tuple[np.ndarray, np.ndarray]:
        lo = [np.log(min_lengthscale)] * d + [np.log(SIGNAL_BOUNDS[0])]
        hi = [np.log(LENGTHSCALE_BOUNDS[1])] * d + [np.log(SIGNAL_BOUNDS[1])]
        if learn_noise:
            lo.append(np.log(NOISE_BOUNDS[0]))
            hi.append(np.log(NOISE_BOUNDS[1]))
        return np.array(lo), np.array(hi)

    @staticmethod
    def _prior_params(d: int, learn_noise: bool) -> tuple[np.ndarray, np.ndarray]:
        mu = [LENGTHSCALE_PRIOR[0]] * d + [SIGNAL_PRIOR[0]]
        sd = [LENGTHSCALE_PRIOR[1]] * d + [SIGNAL_PRIOR[1]]
        if learn_noise:
            mu.append(NOISE_PRIOR[0])
            sd.append(NOISE_PRIOR[1])
        return np.array(mu), np.array(sd)

    @staticmethod
    def _unpack(theta: np.ndarray, d: int, fixed_noise: float | None) -> tuple[np.ndarray, float, float]:
        ls = np.exp(theta[:d])
        sf = float(np.exp(theta[d]))
        sn = float(np.exp(theta[d + 1])) if fixed_noise is None else fixed_noise
        return ls, sf, sn

    @staticmethod
    def _cholesky(kernel: str, diffs: np.ndarray, ls: np.ndarray, sf: float, sn: float):
        import scipy.linalg as sla

        r2 = np.tensordot(1.0 / ls ** 2, diffs, axes=1)
        K = sf * correlation(kernel, r2)
        n = K.shape[0]
        jitter = JITTER
        for _ in range(4):
            try:
                return sla.cholesky(K + (sn + jitter) * np.eye(n), lower=True, check_finite=False), jitter
            except np.linalg.LinAlgError:
                jitter *= 100.0
        raise np.linalg.LinAlgError("covariance matrix is not positive definite even with jitter")

    def _neg_objective(self, theta, diffs, z, fixed_noise, kernel, use_prior):
        """Negative (log marginal likelihood [+ log hyperprior]) and its gradient in ``theta``."""
        import scipy.linalg as sla
        from scipy.linalg import lapack

        d = diffs.shape[0]
        n = z.size
        ls, sf, sn = self._unpack(theta, d, fixed_noise)
        r2 = np.tensordot(1.0 / ls ** 2, diffs, axes=1)
        C, dC = correlation_grad(kernel, r2)
        K = sf * C
        K[np.diag_indices(n)] += sn + JITTER
        try:
            L = sla.cholesky(K, lower=True, check_finite=False)
        except np.linalg.LinAlgError:
            return 1e25, np.zeros_like(theta)
        alpha = sla.cho_solve((L, True), z, check_finite=False)
        lml = -0.5 * z @ alpha - np.sum(np.log(np.diag(L))) - 0.5 * n * LOG_2PI
        Kinv, info = lapack.dpotri(L, lower=1)        # lower triangle of K^-1
        if info != 0:
            return 1e25, np.zeros_like(theta)
        Kinv = np.tril(Kinv) + np.tril(Kinv, -1).T
        W = np.outer(alpha, alpha)
        W -= Kinv
        grad = np.empty_like(theta)
        # dK/dlog l_k = s * dc/dr2 * (-2 diff_k / l_k^2);  dK/dlog s = s * C
        grad[:d] = -sf * (diffs.reshape(d, -1) @ (W * dC).ravel()) / ls ** 2
        grad[d] = 0.5 * sf * np.vdot(W, C)
        if fixed_noise is None:
            grad[d + 1] = 0.5 * sn * np.trace(W)
        if use_prior:
            mu, sd = self._prior_params(d, fixed_noise is None)
            lml += float(np.sum(-0.5 * ((theta - mu) / sd) ** 2))
            grad -= (theta - mu) / sd ** 2
        return -float(lml), -grad

    def _optimise(self, theta0, lo, hi, diffs, z, fixed_noise, kernel):
        from scipy.optimize import minimize

        rng = np.random.default_rng(self.random_state)
        mu, sd = self._prior_params(diffs.shape[0], fixed_noise is None)
        starts = [np.clip(theta0, lo, hi)]
        for _ in range(int(self.n_restarts)):
            starts.append(np.clip(rng.normal(mu, sd), lo, hi))
        best_theta, best_val = starts[0], np.inf
        for start in starts:
            res = minimize(self._neg_objective, start, jac=True, method="L-BFGS-B",
                           bounds=list(zip(lo, hi)),
                           args=(diffs, z, fixed_noise, kernel, bool(self.hyperprior)),
                           options={"maxiter": 200})
            if np.isfinite(res.fun) and res.fun < best_val:
                best_theta, best_val = np.clip(res.x, lo, hi), float(res.fun)
        return best_theta

    def log_marginal_likelihood(self, theta=None) -> float:
        """Log marginal likelihood (no hyperprior) of the standardised training data.

        ``theta``: log-hyperparameters ``[log l (d), log s, (log noise)]`` as in ``theta_``;
        ``None``: the fitted value.
        """
        self._check_fitted()
        if theta is None:
            return self.log_marginal_likelihood_value_
        theta = np.asarray(theta, dtype=float).ravel()
        if theta.shape != self.theta_.shape:
            raise InputError(f"log_marginal_likelihood: expected theta of {self.theta_.size} values, "
                             f"got {theta.size}")
        d = self.n_features_in_
        diffs = np.stack([(self.Xn_[:, None, k] - self.Xn_[None, :, k]) ** 2 for k in range(d)])
        fixed = None if self.noise_variance is None else float(self.noise_variance)
        z = (self.y_train_ - self.prior_train_ - self.y_offset_) / self.y_scale_
        return -self._neg_objective(theta, diffs, z, fixed, self.kernel_, False)[0]

    # ------------------------------------------------------------------ prediction
    def _check_fitted(self) -> None:
        if not hasattr(self, "L_"):
            raise InputError("GaussianProcess is not fitted: call fit(X, y) first")

    def weights(self) -> tuple[np.ndarray, np.ndarray]:
        """``(a, B)``: the latent working-unit posterior at points with unit correlations ``Ct``
        ``(n, m)`` to the training inputs is ``mean = a @ Ct``, ``var = s - sum((B @ Ct)**2, 0)``.

        ``a = s * alpha_`` ``(n,)``, ``B = s * L_^-1`` ``(n, n)`` lower triangular (cached).
        """
        import scipy.linalg as sla

        self._check_fitted()
        if self._weights_cache is None:
            n = self.L_.shape[0]
            Linv = sla.solve_triangular(self.L_, np.eye(n), lower=True, check_finite=False)
            self._weights_cache = (self.signal_variance_ * self.alpha_,
                                   np.asfortranarray(self.signal_variance_ * Linv))
        return self._weights_cache

    def scaled_train(self) -> np.ndarray:
        """Training inputs in unit-cube units divided by the lengthscales, ``(n, d)``."""
        self._check_fitted()
        return self.Xn_ / self.lengthscale_

    def latent_from_corr(self, Ct: np.ndarray, return_std: bool, overwrite: bool = False):
        """Working-unit latent mean ``(m,)`` (and std) from unit correlations ``Ct`` ``(n, m)``.

        ``overwrite=True`` lets the variance computation reuse the memory of ``Ct``.
        """
        from scipy.linalg import blas

        a, B = self.weights()
        mean = a @ Ct
        if not return_std:
            return mean, None
        V = blas.dtrmm(1.0, B, Ct.T, side=1, lower=1, trans_a=1, overwrite_b=int(overwrite))
        var = self.signal_variance_ - np.einsum("ij,ij->i", V, V)
        np.maximum(var, 0.0, out=var)
        return mean, np.sqrt(var, out=var)

    def to_output(self, mean: np.ndarray, std: np.ndarray | None, prior: np.ndarray | None):
        """Working-unit latent ``mean``/``std`` to output units (adds the prior mean values)."""
        out = self.y_offset_ + self.y_scale_ * mean
        if prior is not None:
            out += prior
        return out, (None if std is None else self.y_scale_ * std)

    def predict(self, X, return_std: bool = False):
        """Posterior mean ``(m,)`` of the latent function at ``X`` ``(m, d)`` in output units,
        including the prior mean; with ``return_std`` also its standard deviation ``(m,)``
        (without the observation noise)."""
        self._check_fitted()
        X = as_matrix(X, "GaussianProcess.predict X", self.n_features_in_, min_rows=0)
        m = X.shape[0]
        mean = np.empty(m)
        std = np.empty(m) if return_std else None
        Zt = self.scaled_train()
        step = max(1, int(self.chunk_size))
        with single_threaded_blas():
            for start in range(0, m, step):
                Xc = X[start:start + step]
                Zc = (Xc - self.lower_) / self.scale_ / self.lengthscale_
                Ct = correlation(self.kernel_, scaled_sqdist(Zt, Zc))        # (n, mc)
                mu, sd = self.latent_from_corr(Ct, return_std, overwrite=True)
                prior = self._prior_at(Xc) if self.prior_mean is not None else None
                mu, sd = self.to_output(mu, sd, prior)
                mean[start:start + step] = mu
                if return_std:
                    std[start:start + step] = sd
        return (mean, std) if return_std else mean
