"""Acquisition functions for *minimisation*, and their exact maximisation over a whole domain.

With posterior mean ``mu`` and standard deviation ``sigma`` (output units), the best observed
value ``best`` and ``imp = best - mu - xi``:

- expected improvement (Jones et al. 1998), the seed's choice::

      EI = imp * Phi(imp / sigma) + sigma * phi(imp / sigma)      (EI = max(imp, 0) at sigma = 0)

- probability of improvement: ``PI = Phi(imp / sigma)`` (``1[imp > 0]`` at ``sigma = 0``);
- lower confidence bound ``LCB = mu - kappa * sigma``, to be minimised (the minimisation form
  of UCB; ``"ucb"`` is accepted as an alias).

:func:`score` turns each into a value to *maximise* (``EI``, ``PI``, ``-LCB``).

:func:`maximize_acquisition` returns the exact maximiser over every domain point without
computing the (expensive, ``O(n^2)`` per point) posterior std everywhere. The posterior std never
exceeds the prior std ``sigma_max``, and EI, ``-LCB`` and PI grow with ``sigma`` (PI up to 1
where ``imp > 0``), so ``u(mu) = score(mu, sigma_max)`` bounds the score from above; ``u`` is
non-increasing in ``mu``. With the exact mean at every point (one cheap pass), the exact score
at the lowest-mean points gives a lower bound ``L`` of the maximum; only points with
``mu <= u^-1(L)`` can reach it. Those are evaluated exactly in rounds (lowest mean first,
raising ``L`` and lowering the threshold as it goes) until none is left. When the mean says
little (e.g. all first observations equal) and too many points remain, a per-point std bound
(the posterior given only the most correlated observation,
:meth:`~learning.gridpost.DomainPosterior.std_bound`) prunes them; if a quarter of the domain
still remains, everything is evaluated densely. The result is the maximiser of a full
evaluation (lowest flat index among ties, up to rounding in exact ties).
"""

from __future__ import annotations

import numpy as np
from scipy.special import ndtr, ndtri

from graspchain.errors import InputError
from learning.gridpost import DomainPosterior

ACQUISITIONS = ("ei", "pi", "lcb")
ALIASES = {"ucb": "lcb"}
TOP_POINTS = 256
"""Lowest-mean points evaluated exactly to get the first lower bound of the maximum."""
ROUND_POINTS = 32768
"""Most candidate points evaluated exactly per round (the lowest means first)."""
LEVEL2_POINTS = 131072
"""More candidates than this after the mean threshold: tighten with the per-point std bound."""
DENSE_FRACTION = 0.25
"""If more than this fraction of the domain survives the bound, evaluate everything densely."""

_INV_SQRT_2PI = 1.0 / np.sqrt(2.0 * np.pi)


def check_acquisition(name: object) -> str:
    """Canonical acquisition name (``"ei"``, ``"pi"``, ``"lcb"``), or :class:`InputError`."""
    key = ALIASES.get(name, name) if isinstance(name, str) else name
    if key not in ACQUISITIONS:
        raise InputError(f"acquisition: expected one of 'ei', 'pi', 'lcb' (or 'ucb'), got {name!r}")
    return key


def expected_improvement(mean, std, best: float, xi: float = 0.01) -> np.ndarray:
    """EI for minimisation at points with posterior ``mean``/``std`` ``(m,)``; ``(m,)``."""
    mean, std = np.asarray(mean, dtype=float), np.asarray(std, dtype=float)
    imp = best - mean - xi
    with np.errstate(divide="ignore", invalid="ignore"):
        z = np.where(std > 0, imp / std, 0.0)
    ei = imp * ndtr(z) + std * _INV_SQRT_2PI * np.exp(-0.5 * z * z)
    return np.where(std > 0, ei, np.maximum(imp, 0.0))


def probability_of_improvement(mean, std, best: float, xi: float = 0.01) -> np.ndarray:
    """PI for minimisation, ``P(f < best - xi)``; ``(m,)``."""
    mean, std = np.asarray(mean, dtype=float), np.asarray(std, dtype=float)
    imp = best - mean - xi
    with np.errstate(divide="ignore", invalid="ignore"):
        z = np.where(std > 0, imp / std, 0.0)
    return np.where(std > 0, ndtr(z), (imp > 0).astype(float))


def lower_confidence_bound(mean, std, kappa: float = 2.0) -> np.ndarray:
    """``mean - kappa * std`` ``(m,)`` (smaller is more promising)."""
    return np.asarray(mean, dtype=float) - kappa * np.asarray(std, dtype=float)


def score(kind: str, mean, std, best: float, xi: float = 0.01, kappa: float = 2.0) -> np.ndarray:
    """The acquisition ``kind`` as a value to maximise: EI, PI or ``-LCB``; ``(m,)``."""
    kind = check_acquisition(kind)
    if kind == "ei":
        return expected_improvement(mean, std, best, xi)
    if kind == "pi":
        return probability_of_improvement(mean, std, best, xi)
    return -lower_confidence_bound(mean, std, kappa)


def score_upper_bound(kind: str, mean, std_bound, best: float, xi: float = 0.01,
                      kappa: float = 2.0) -> np.ndarray:
    """An upper bound of :func:`score` at points whose std is at most ``std_bound``."""
    kind = check_acquisition(kind)
    if kind == "pi":
        pi = probability_of_improvement(mean, std_bound, best, xi)
        return np.where(best - np.asarray(mean) - xi > 0, 1.0, pi)
    return score(kind, mean, std_bound, best, xi, kappa)


def _check_common(posterior: DomainPosterior, best: float) -> float:
    if not isinstance(posterior, DomainPosterior):
        raise InputError(f"expected a DomainPosterior, got {type(posterior).__name__}")
    best = float(best)
    if not np.isfinite(best):
        raise InputError(f"best: expected a finite number, got {best!r}")
    return best


def evaluate_acquisition(posterior: DomainPosterior, kind: str, best: float, xi: float = 0.01,
                         kappa: float = 2.0) -> np.ndarray:
    """:func:`score` at every domain point (exact, dense), ``(domain.size,)``."""
    best = _check_common(posterior, best)
    mean, std = posterior.mean_std()
    return score(kind, mean, std, best, xi, kappa)


def mean_threshold(kind: str, lower: float, sigma_max: float, best: float, xi: float = 0.01,
                   kappa: float = 2.0) -> float:
    """The largest mean ``m`` with ``score_upper_bound(kind, m, sigma_max) >= lower`` (``inf`` if
    every mean qualifies), widened by a relative 1e-9 against rounding."""
    kind = check_acquisition(kind)
    if not np.isfinite(lower):
        return np.inf
    if kind == "lcb":
        m = kappa * sigma_max - lower
    elif kind == "pi":
        if lower <= 0.0:
            return np.inf
        # the bound is 1 wherever imp > 0, else Phi(imp / sigma_max)
        m = max(best - xi, best - xi - sigma_max * float(ndtri(min(lower, 1.0))))
    else:
        if lower <= 0.0:
            return np.inf
        # EI(m) = sigma * g((best - xi - m) / sigma), g(z) = z Phi(z) + phi(z) increasing
        target = lower / sigma_max
        lo, hi = -40.0, max(40.0, target + 1.0)
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            if mid * ndtr(mid) + _INV_SQRT_2PI * np.exp(-0.5 * mid * mid) >= target:
                hi = mid
            else:
                lo = mid
        m = best - xi - sigma_max * lo
    return float(m + 1e-9 * max(1.0, abs(m), sigma_max))


def maximize_acquisition(posterior: DomainPosterior, kind: str, best: float, xi: float = 0.01,
                         kappa: float = 2.0, prune: bool = True, exclude=None) -> tuple[int, float]:
    """Flat index and value of the exact maximiser of :func:`score` over the whole domain.

    Ties go to the lowest flat index. ``prune=True`` (default) computes the exact std only
    where the bound of the module docstring can reach the maximum; ``prune=False`` evaluates
    every point densely. Both give the same maximiser (up to rounding in exact ties).
    ``exclude``: flat indices never to return (e.g. the observed points); if it holds every
    point, the maximiser over the whole domain is returned.
    """
    kind = check_acquisition(kind)
    best = _check_common(posterior, best)
    size = posterior.domain.size
    blocked = np.zeros(size, dtype=bool)
    if exclude is not None:
        idx = np.asarray(exclude, dtype=int).ravel()
        if idx.size and (idx.min() < 0 or idx.max() >= size):
            raise InputError(f"exclude: expected flat indices in [0, {size}), got {idx.min()} ... {idx.max()}")
        blocked[idx] = True
        if blocked.all():
            blocked[:] = False
    if not prune:
        values = evaluate_acquisition(posterior, kind, best, xi, kappa)
        values[blocked] = -np.inf
        i = int(np.argmax(values))
        return i, float(values[i])
    mean = posterior.mean()
    sigma_max = posterior.prior_std()
    done = blocked.copy()
    state = [-np.inf, -1]                     # best exact value so far, its flat index

    def evaluate(batch: np.ndarray) -> None:
        batch = batch[~blocked[batch]]
        if batch.size == 0:
            return
        values = score(kind, mean[batch], posterior.std_at(batch), best, xi, kappa)
        done[batch] = True
        i = int(np.argmax(values))
        if values[i] > state[0] or (values[i] == state[0] and batch[i] < state[1]):
            state[0], state[1] = float(values[i]), int(batch[i])

    def lower() -> float:
        return state[0] - 1e-12 * max(1.0, abs(state[0]))

    def smallest(idx: np.ndarray, key: np.ndarray, k: int) -> np.ndarray:
        return idx if idx.size <= k else np.sort(idx[np.argpartition(key, k - 1)[:k]])

    # level 1: the prior std bounds every std, so the bound is a threshold on the mean
    free = np.flatnonzero(~blocked)
    evaluate(smallest(free, mean[free], TOP_POINTS))
    while True:
        cand = np.flatnonzero((mean <= mean_threshold(kind, lower(), sigma_max, best, xi, kappa)) & ~done)
        if cand.size == 0:
            return state[1], state[0]
        if cand.size > LEVEL2_POINTS:
            break
        evaluate(smallest(cand, mean[cand], ROUND_POINTS))
    # level 2: a per-point std bound (one more gather pass) for flat or uninformative means
    upper = score_upper_bound(kind, mean, posterior.std_bound(), best, xi, kappa)
    upper[done] = -np.inf
    evaluate(smallest(free, -upper[free], TOP_POINTS))
    cand = np.flatnonzero((upper >= lower()) & ~done)
    if cand.size > DENSE_FRACTION * size:
        values = score(kind, mean, posterior.mean_std()[1], best, xi, kappa)
        values[blocked] = -np.inf
        i = int(np.argmax(values))
        return i, float(values[i])
    if cand.size:
        evaluate(cand)
    return state[1], state[0]
