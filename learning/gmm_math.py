"""Gaussian-mixture numerics in numpy: densities, Mahalanobis terms, marginals, GMR.

All functions take a mixture as plain arrays: ``weights`` (m,), ``means`` (m, d) and
``covariances`` (m, d, d) (full, symmetric positive definite). Points are rows of an (n, d)
array. Everything is computed in log space or through Cholesky factors; nothing is inverted
explicitly. Inputs are assumed to be checked by the caller (:mod:`learning.stability`).

numpy only (scipy is imported for the chi-squared quantile of ``two_sigma="mass"`` alone), so
the inference path (``graspchain infer``'s impedance block: GMR) loads no scipy. The triangular
solves are plain forward and back substitution and :func:`logsumexp` the max-shifted sum:
against scipy's ``solve_triangular``/``cho_solve``/``logsumexp`` they differ at rounding level
only (docs/scale.md gives the measured difference).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from graspchain.errors import InputError

LOG_2PI = float(np.log(2.0 * np.pi))


def solve_lower(L: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``L^-1 B`` (d, n) for a lower-triangular ``L`` (d, d) with a non-zero diagonal and ``B``
    (d, n), by forward substitution."""
    Z = np.empty(B.shape)
    for j in range(L.shape[0]):
        Z[j] = (B[j] - L[j, :j] @ Z[:j]) / L[j, j]
    return Z


def cholesky_solve(L: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``(L L^T)^-1 B`` (d, n) from the lower Cholesky factor ``L`` (d, d) and ``B`` (d, n)."""
    Z = solve_lower(L, B)
    X = np.empty(Z.shape)
    for j in range(L.shape[0] - 1, -1, -1):
        X[j] = (Z[j] - L[j + 1:, j] @ X[j + 1:]) / L[j, j]
    return X


def logsumexp(a: np.ndarray, axis: int, keepdims: bool = False) -> np.ndarray:
    """``log sum exp(a)`` along ``axis``, shifted by the maximum (no overflow; ``-inf`` for a
    row of ``-inf``)."""
    m = np.max(a, axis=axis, keepdims=True)
    m = np.where(np.isfinite(m), m, 0.0)
    out = np.log(np.sum(np.exp(a - m), axis=axis, keepdims=True)) + m
    return out if keepdims else np.squeeze(out, axis=axis)


def cholesky_factors(covariances: np.ndarray, what: str = "covariances") -> np.ndarray:
    """Lower Cholesky factors (m, d, d) of ``covariances`` (m, d, d).

    Raises :class:`InputError` naming the component when one is not symmetric positive definite.
    """
    covariances = np.asarray(covariances, dtype=float)
    chols = np.empty_like(covariances)
    for i, cov in enumerate(covariances):
        if not np.allclose(cov, cov.T, rtol=1e-8, atol=1e-12):
            raise InputError(f"{what}[{i}] must be symmetric, got a non-symmetric {cov.shape} matrix")
        try:
            chols[i] = np.linalg.cholesky(cov)
        except np.linalg.LinAlgError:
            raise InputError(f"{what}[{i}] must be positive definite, got a matrix with eigenvalues "
                             f"down to {np.linalg.eigvalsh(cov).min():.3g}") from None
    return chols


def log_det_from_cholesky(chols: np.ndarray) -> np.ndarray:
    """``log |Sigma_i|`` (m,) from lower Cholesky factors (m, d, d)."""
    return 2.0 * np.log(np.diagonal(chols, axis1=1, axis2=2)).sum(axis=1)


def squared_mahalanobis(X: np.ndarray, means: np.ndarray, chols: np.ndarray) -> np.ndarray:
    """``(x - mu_i)^T Sigma_i^{-1} (x - mu_i)`` for every point and component: (n, m)."""
    out = np.empty((X.shape[0], means.shape[0]))
    for i in range(means.shape[0]):
        z = solve_lower(chols[i], (X - means[i]).T)
        out[:, i] = np.einsum("ij,ij->j", z, z)
    return out


def log_gaussians(X: np.ndarray, means: np.ndarray, chols: np.ndarray) -> np.ndarray:
    """``log N(x | mu_i, Sigma_i)`` for every point and component: (n, m)."""
    d = means.shape[1]
    maha2 = squared_mahalanobis(X, means, chols)
    return -0.5 * (d * LOG_2PI + log_det_from_cholesky(chols)[None, :] + maha2)


def log_mixture(X: np.ndarray, weights: np.ndarray, means: np.ndarray, chols: np.ndarray) -> np.ndarray:
    """Eq. (1) in log form: ``log sum_i pi_i N(x | mu_i, Sigma_i)`` (n,)."""
    return logsumexp(log_gaussians(X, means, chols) + np.log(weights)[None, :], axis=1)


TWO_SIGMA_MASS = 0.9544997361036416
"""Probability mass within two standard deviations of a 1-D Gaussian, ``erf(sqrt(2))``."""


def two_sigma_radius2(d: int, mode: str = "radius") -> float:
    """Squared Mahalanobis radius called "two standard deviations" in ``d`` dimensions.

    ``"radius"``: 4 (the seed's ``e^{-2}`` in eq. 3 and ``f_i < 2`` in eq. 4, any d).
    ``"mass"``: the radius whose ellipsoid holds the 1-D two-sigma mass (95.45 %),
    ``chi2_d^{-1}(0.9545)``; equals 4 at d = 1 (about 24.0 at d = 14, 20.0 at d = 11).
    """
    if mode == "radius":
        return 4.0
    if mode == "mass":
        from scipy.stats import chi2

        return float(chi2.ppf(TWO_SIGMA_MASS, d))
    raise InputError(f"two_sigma: expected 'radius' or 'mass', got {mode!r}")


def log_lik_two_sigma(chols: np.ndarray, radius2: float = 4.0) -> np.ndarray:
    """Eq. (3): ``log[(2 pi)^{-d/2} |Sigma_i|^{-1/2} e^{-radius2 / 2}]`` (m,), the log density of
    component i (without its prior) at squared Mahalanobis distance ``radius2`` from its mean; the
    seed's ``e^{-2}`` is ``radius2 = 4`` (two standard deviations).
    """
    d = chols.shape[1]
    return -0.5 * d * LOG_2PI - 0.5 * log_det_from_cholesky(chols) - 0.5 * radius2


def marginal(means: np.ndarray, covariances: np.ndarray, dims: Sequence[int]) -> tuple[np.ndarray, np.ndarray]:
    """Marginal Gaussians over ``dims``: means (m, k) and covariances (m, k, k)."""
    idx = np.asarray(dims, dtype=int)
    return means[:, idx], covariances[:, idx[:, None], idx[None, :]]


def responsibilities(q: np.ndarray, weights: np.ndarray, means_q: np.ndarray, chols_q: np.ndarray) -> np.ndarray:
    """``h_i(q) = pi_i N(q|mu_q,i, Sigma_q,i) / sum_j pi_j N(q|mu_q,j, Sigma_q,j)`` (n, m) (eq. 6)."""
    log_h = log_gaussians(q, means_q, chols_q) + np.log(weights)[None, :]
    return np.exp(log_h - logsumexp(log_h, axis=1, keepdims=True))


def gmr_mean(q: np.ndarray, weights: np.ndarray, means: np.ndarray, covariances: np.ndarray,
             in_dims: Sequence[int], out_dims: Sequence[int]) -> tuple[np.ndarray, np.ndarray]:
    """Eq. (6): ``E[x_out | x_in = q] = sum_i h_i (mu_out,i + Sigma_out,in,i Sigma_in,i^{-1} (q - mu_in,i))``.

    ``q`` is (n, len(in_dims)). Returns ``(expectation (n, len(out_dims)), h (n, m))``.
    """
    i_idx = np.asarray(in_dims, dtype=int)
    o_idx = np.asarray(out_dims, dtype=int)
    means_q, cov_q = marginal(means, covariances, i_idx)
    chols_q = cholesky_factors(cov_q, "marginal covariances")
    h = responsibilities(q, weights, means_q, chols_q)
    out = np.zeros((q.shape[0], o_idx.size))
    for i in range(weights.size):
        cov_oq = covariances[i][o_idx[:, None], i_idx[None, :]]          # (o, k)
        sol = cholesky_solve(chols_q[i], (q - means_q[i]).T)  # (k, n)
        cond = means[i, o_idx][None, :] + (cov_oq @ sol).T                # (n, o)
        out += h[:, i:i + 1] * cond
    return out, h


def to_full_covariances(covariances: np.ndarray, covariance_type: str, n_components: int,
                        n_features: int) -> np.ndarray:
    """Convert scikit-learn's per-type covariance layout to full matrices (m, d, d)."""
    c = np.asarray(covariances, dtype=float)
    if covariance_type == "full":
        return c.copy()
    if covariance_type == "tied":
        return np.repeat(c[None, :, :], n_components, axis=0)
    if covariance_type == "diag":
        return np.stack([np.diag(row) for row in c])
    if covariance_type == "spherical":
        return np.stack([v * np.eye(n_features) for v in c])
    raise InputError(f"covariance_type must be 'full', 'tied', 'diag' or 'spherical', got {covariance_type!r}")
