"""Safe Bayesian optimisation of the rotation grasp point (seed Sec. III-C, Algorithm 1, eqs. 11-19).

Maximises an unknown function ``J`` over a :class:`~learning.domain.DiscreteDomain` ``A`` from
noisy evaluations while only ever evaluating points believed safe (``J > J_min``):

* GP with zero prior mean and fixed hyperparameters (eqs. 12-13), RBF covariance
  ``k(a, a') = s^2 exp(-||(a - a') / b||^2 / 2)`` (the seed: ``s = 1``, ``b = 7.07`` mm) and
  observation noise ``sigma_w`` (the seed: 0.05) added on the diagonal; float64 numpy.
* bounds (eqs. 14-15): ``u_n = mu_n + c sigma_n``, ``l_n = mu_n - c sigma_n`` with ``c = beta``
  (``confidence="beta"``, the seed as printed and the ``safeopt`` package) or ``c = sqrt(beta)``
  (``confidence="sqrt_beta"``, Sui et al. 2015). With ``contained_intervals=True`` the bounds are
  intersected with the previous ones (``l_n = max(l_{n-1}, .)``, ``u_n = min(u_{n-1}, .)``), as in
  Sui et al.; the seed (default) uses the plain bounds.
* safe set (eq. 16 / step 3): ``S_n = {a in A | l_n(a) > J_min}`` -- GP only, no Lipschitz
  constant -- plus the initial points not yet evaluated (assumed safe by the caller).
* maximisers (step 4): ``M_n = {a in S_n | u_n(a) > max_{a' in A} l_n(a')}``.
* expanders (steps 5-6): ``G_n = {a in S_n | g_n(a) > 0}``, ``g_n(a)`` = number of points of
  ``A \\ S_n`` whose lower bound would exceed ``J_min`` after a fantasy observation ``u_n(a)`` at
  ``a`` (noisy, like a real one; a rank-one GP update).
* next point (eq. 17 / step 7): ``argmax_{a in M_n u G_n} (u_n(a) - l_n(a))``; exact ties are
  broken by ``random_state``. Initial points are evaluated first, in the given order.

Every suggestion lies in ``S_n``. If ``S_n`` is empty (the initial points came back unsafe),
:meth:`SafeBayesianOptimizer.ask` raises :class:`NoSafePointError`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.linalg import cho_solve, solve_triangular

from graspchain.errors import GraspchainError, InputError
from learning.domain import DiscreteDomain
from learning.optimizer import MAXIMIZE, Observation, best_index, observation

_CHUNK_ELEMENTS = 2_000_000  # candidate x unsafe-point entries per expander block


class NoSafePointError(GraspchainError):
    """No point of the domain is known to be safe: safe optimisation cannot go on."""


class _FixedGP:
    """Zero-mean GP regression with an RBF kernel of fixed hyperparameters (float64)."""

    def __init__(self, lengthscale: np.ndarray, signal_std: float, noise_std: float):
        self.lengthscale = lengthscale
        self.signal_var = signal_std ** 2
        self.noise_var = noise_std ** 2

    def kernel(self, A: np.ndarray, B: np.ndarray) -> np.ndarray:
        a, b = A / self.lengthscale, B / self.lengthscale
        sq = np.sum(a * a, 1)[:, None] + np.sum(b * b, 1)[None, :] - 2.0 * a @ b.T
        return self.signal_var * np.exp(-0.5 * np.maximum(sq, 0.0))

    def posterior(self, X: np.ndarray, y: np.ndarray, P: np.ndarray):
        """Mean (N,), variance (N,) at ``P`` and ``V = L^-1 k(X, P)`` (n, N)."""
        K = self.kernel(X, X) + (self.noise_var + 1e-10 * self.signal_var) * np.eye(len(X))
        L = np.linalg.cholesky(K)
        alpha = cho_solve((L, True), y)
        Ks = self.kernel(X, P)
        V = solve_triangular(L, Ks, lower=True)
        var = np.maximum(self.signal_var - np.sum(V * V, axis=0), 0.0)
        return Ks.T @ alpha, var, V


class SafeBayesianOptimizer:
    """Safe BO (maximisation: ``direction`` is ``"maximize"``; the ask/tell convention of
    :mod:`learning.optimizer`) over ``domain`` with safety threshold ``safe_threshold`` (J_min).

    ``initial_points``: (k, d) points (or one (d,) point) assumed safe, evaluated first.
    ``beta``: confidence multiplier (see ``confidence``; the seed: 60 used as printed);
    ``lengthscale``: RBF lengthscale ``b`` in domain units (scalar or (d,); the seed: 7.07 mm =
    0.00707 m); ``signal_std``: prior standard deviation of J (the seed: 1); ``noise_std``:
    observation noise standard deviation (the seed: 0.05).
    """

    direction = MAXIMIZE
    """The objective ``J`` is maximised; see :mod:`learning.optimizer`."""

    def __init__(self, domain: DiscreteDomain, safe_threshold: float, initial_points, *, beta: float = 2.0,
                 lengthscale, signal_std: float = 1.0, noise_std: float = 0.05, confidence: str = "beta",
                 contained_intervals: bool = False, random_state: int = 0):
        if not isinstance(domain, DiscreteDomain):
            raise InputError(f"SafeBayesianOptimizer: expected a DiscreteDomain, got {type(domain).__name__}")
        for name, value in (("beta", beta), ("signal_std", signal_std)):
            if not np.isfinite(value) or value <= 0:
                raise InputError(f"SafeBayesianOptimizer: {name} must be a finite number > 0, got {value!r}")
        if not np.isfinite(noise_std) or noise_std < 0:
            raise InputError(f"SafeBayesianOptimizer: noise_std must be a finite number >= 0, got {noise_std!r}")
        if not np.isfinite(safe_threshold):
            raise InputError(f"SafeBayesianOptimizer: safe_threshold must be finite, got {safe_threshold!r}")
        if confidence not in ("beta", "sqrt_beta"):
            raise InputError(f"SafeBayesianOptimizer: confidence must be 'beta' or 'sqrt_beta', got {confidence!r}")
        ls = np.broadcast_to(np.asarray(lengthscale, dtype=float), (domain.ndim,)).copy() \
            if np.size(lengthscale) in (1, domain.ndim) else None
        if ls is None or not np.all(np.isfinite(ls)) or np.any(ls <= 0):
            raise InputError(f"SafeBayesianOptimizer: lengthscale must be > 0, a scalar or {domain.ndim} values, "
                             f"got {lengthscale!r}")
        init = np.atleast_2d(np.asarray(initial_points, dtype=float))
        if init.size == 0 or init.shape[1] != domain.ndim:
            raise InputError(f"SafeBayesianOptimizer: expected initial_points of shape (k, {domain.ndim}) with "
                             f"k >= 1, got {np.shape(initial_points)}")
        for p in init:
            if not domain.contains(p):
                raise InputError(f"SafeBayesianOptimizer: initial point {p.tolist()} is not a point of {domain!r}")
        self.domain = domain
        self.safe_threshold = float(safe_threshold)
        self.beta = float(beta)
        self.confidence = confidence
        self.contained_intervals = bool(contained_intervals)
        self._c = self.beta if confidence == "beta" else float(np.sqrt(self.beta))
        self._gp = _FixedGP(ls, float(signal_std), float(noise_std))
        self._rng = np.random.default_rng(random_state)
        self._points = domain.points()
        self._pending = [domain.index_of(p) for p in init]
        self._X_idx: list[int] = []
        self._y: list[float] = []
        n = domain.size
        self._mu = np.zeros(n)
        self._var = np.full(n, self._gp.signal_var)
        self._V = np.zeros((0, n))
        self._lower = self._mu - self._c * np.sqrt(self._var)
        self._upper = self._mu + self._c * np.sqrt(self._var)

    # ---- state -------------------------------------------------------------------------------
    def tell(self, x, y: float) -> Observation:
        """Record the observation ``y`` (J, noisy; a finite number) at the domain point ``x`` (d,),
        update the GP; returns the :class:`~learning.optimizer.Observation`."""
        obs = observation(self.domain, len(self._y), x, y, "SafeBayesianOptimizer.tell")
        idx = self.domain.index_of(obs.x)
        if idx in self._pending:
            self._pending.remove(idx)
        self._X_idx.append(idx)
        self._y.append(obs.y)
        X = self._points[self._X_idx]
        self._mu, self._var, self._V = self._gp.posterior(X, np.array(self._y), self._points)
        sd = np.sqrt(self._var)
        lower, upper = self._mu - self._c * sd, self._mu + self._c * sd
        if self.contained_intervals:
            lower, upper = np.maximum(self._lower, lower), np.minimum(self._upper, upper)
        self._lower, self._upper = lower, upper
        return obs

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """``(l_n, u_n)`` over the flattened domain (C order), each (N,)."""
        return self._lower.copy(), self._upper.copy()

    def posterior(self) -> tuple[np.ndarray, np.ndarray]:
        """GP mean and standard deviation over the flattened domain, each (N,)."""
        return self._mu.copy(), np.sqrt(self._var)

    def safe_set(self) -> np.ndarray:
        """S_n as a boolean mask (N,) over the flattened domain in C order."""
        mask = self._lower > self.safe_threshold
        mask[self._pending] = True
        return mask

    def maximisers(self) -> np.ndarray:
        """M_n (step 4) as a boolean mask (N,)."""
        safe = self.safe_set()
        if not safe.any():
            return safe
        return safe & (self._upper > np.max(self._lower))

    def expanders(self) -> np.ndarray:
        """G_n (steps 5-6) as a boolean mask (N,)."""
        safe = self.safe_set()
        mask = np.zeros_like(safe)
        cand = np.flatnonzero(safe)
        mask[cand[self._expands(cand, np.flatnonzero(~safe))]] = True
        return mask

    def _expands(self, cand: np.ndarray, unsafe: np.ndarray) -> np.ndarray:
        """For each candidate index: would a fantasy observation u_n(a) make an unsafe point safe?"""
        out = np.zeros(cand.size, dtype=bool)
        if cand.size == 0 or unsafe.size == 0:
            return out
        P, V = self._points, self._V
        rows = max(1, _CHUNK_ELEMENTS // unsafe.size)
        mu_u, var_u = self._mu[unsafe], self._var[unsafe]
        for s in range(0, cand.size, rows):
            c = cand[s:s + rows]
            cov = self._gp.kernel(P[c], P[unsafe]) - V[:, c].T @ V[:, unsafe]
            denom = self._var[c] + self._gp.noise_var + 1e-10 * self._gp.signal_var
            mu_f = mu_u[None, :] + cov * ((self._upper[c] - self._mu[c]) / denom)[:, None]
            var_f = np.maximum(var_u[None, :] - cov * cov / denom[:, None], 0.0)
            out[s:s + rows] = np.any(mu_f - self._c * np.sqrt(var_f) > self.safe_threshold, axis=1)
        return out

    # ---- suggestions -------------------------------------------------------------------------
    def ask(self) -> np.ndarray:
        """The next point to evaluate (d,), always in :meth:`safe_set`."""
        if self._pending:
            return self._points[self._pending[0]].copy()
        safe = self.safe_set()
        if not safe.any():
            raise NoSafePointError("no domain point has a lower confidence bound above the safe threshold "
                                   f"{self.safe_threshold} (the initial points were observed unsafe)")
        width = np.maximum(self._upper - self._lower, 0.0)
        maxim = self.maximisers()
        best_m = np.max(width[maxim]) if maxim.any() else -np.inf
        tol = 1e-9 * max(1.0, abs(best_m) if np.isfinite(best_m) else 1.0)
        cand = np.flatnonzero(safe & ~maxim & (width > best_m - tol))
        chosen = maxim.copy()
        chosen[cand[self._expands(cand, np.flatnonzero(~safe))]] = True
        if not chosen.any():  # no maximiser (zero-width bounds) and no expander: best safe lower bound
            chosen = safe & (self._lower >= np.max(self._lower[safe]))
            width = self._lower
        top = np.max(width[chosen])
        ties = np.flatnonzero(chosen & (width >= top - 1e-9 * max(1.0, abs(top))))
        return self._points[int(self._rng.choice(ties))].copy()

    def observations(self) -> tuple[np.ndarray, np.ndarray]:
        """Evaluated points (n, d) and observations (n,), in order."""
        return self._points[self._X_idx].copy(), np.array(self._y)

    def best_observed(self) -> tuple[np.ndarray, float]:
        """The evaluated point with the largest observation and that observation."""
        if not self._y:
            raise InputError("SafeBayesianOptimizer.best_observed: nothing observed yet (call tell first)")
        i = best_index(self._y, self.direction)
        return self._points[self._X_idx[i]].copy(), float(self._y[i])


@dataclass(frozen=True, eq=False)
class SafeBOResult:
    """Outcome of :func:`run_safe_bo`: ``points`` (n, d), ``values`` (n,), ``stopped`` (the stop
    rule was met by the last value), ``in_safe_set`` (n,) whether each point was in S at ask time."""

    points: np.ndarray
    values: np.ndarray
    stopped: bool
    in_safe_set: np.ndarray

    @property
    def n_trials(self) -> int:
        return int(self.values.size)

    @property
    def best(self) -> tuple[np.ndarray, float]:
        i = best_index(self.values, MAXIMIZE)
        return self.points[i], float(self.values[i])


def run_safe_bo(objective: Callable[[np.ndarray], float], optimizer: SafeBayesianOptimizer, max_trials: int,
                stop: Callable[[float], bool] | None = None) -> SafeBOResult:
    """Ask-evaluate-tell until ``stop(value)`` is true or ``max_trials`` evaluations were made.

    ``objective(point (d,)) -> J``; ``stop``: e.g. the rotation task's ``|J - 90| < 5``
    (:func:`grasping.sheet.rotation_domain.rotation_stop`).
    """
    if not isinstance(max_trials, (int, np.integer)) or max_trials < 1:
        raise InputError(f"run_safe_bo: max_trials must be a positive integer, got {max_trials!r}")
    points, values, safe = [], [], []
    stopped = False
    for _ in range(int(max_trials)):
        x = optimizer.ask()
        safe.append(bool(optimizer.safe_set()[optimizer.domain.index_of(x)]))
        y = float(objective(x))
        optimizer.tell(x, y)
        points.append(x)
        values.append(y)
        if stop is not None and stop(y):
            stopped = True
            break
    return SafeBOResult(points=np.array(points), values=np.array(values), stopped=stopped,
                        in_safe_set=np.array(safe))
