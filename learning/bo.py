"""Bayesian optimisation over discrete domains (GP surrogate, EI/PI/UCB, transfer learning).

:class:`BayesianOptimizer` minimises a black-box penalty over a :class:`DiscreteDomain`, one
``ask()``/``tell()`` at a time, as in the seed (Methodology, "Bayesian optimization"): a GP
surrogate (Matérn 5/2, hyperparameters by marginal likelihood, refitted at every iteration)
and the next point maximising expected improvement over *every* domain point (exact,
:mod:`learning.acquisition`). With a ``prior_mean`` it is the seed's transfer learning (eqs.
3-5, :mod:`learning.transfer`). :meth:`BayesianOptimizer.shrink_to` is the seed's second stage
and :func:`run_two_stage` the whole protocol (5 random, 50 iterations, shrink to the
hyperrectangle of predicted ``P <= -200``, 25 more).

Defaults (issue 23, chosen on synthetic seed-like landscapes, docs/bo.md): the initial points
are the first points of a scrambled Sobol sequence (:func:`sobol_design`); while every
observation has the same value (only failures) the sequence goes on instead of EI; EI never
returns an already observed point. :data:`PRE_ISSUE23` holds the settings before (seed-like
random initial points, EI over every point), which the pour jobs and the reactive tuning pass
explicitly so their shipped runs replay.

Determinism: ``ask()`` is a pure function of the configuration, the current domain and the
observations (the random initial points are the first draws of ``random_state`` over the
domain; the GP restarts are seeded), so replaying a history with ``tell`` reproduces the next
suggestion exactly. :meth:`BayesianOptimizer.history_records` are JSONL-ready records (a
``config`` record, then ``trial`` and ``shrink`` events); :meth:`BayesianOptimizer.from_history`
rebuilds the optimiser from them.
"""

from __future__ import annotations

import time
from typing import Callable, Iterable, Mapping

import numpy as np

from graspchain.errors import InputError
from learning.acquisition import check_acquisition, maximize_acquisition
from learning.checks import as_matrix
from learning.domain import DiscreteDomain
from learning.gp import GaussianProcess
from learning.gridpost import DomainPosterior, prior_on_domain
from learning.kernels import check_kernel
from learning.optimizer import MINIMIZE, Observation, best_index, observation
from learning.threads import resolve_jobs

__all__ = ["DiscreteDomain", "BayesianOptimizer", "run_two_stage", "maximin_design", "HISTORY_FORMAT", "PRE_ISSUE23",
           "sobol_design"]

HISTORY_FORMAT = "graspchain-bo-history"
INITIAL_DESIGNS = ("random", "maximin", "sobol")
SOBOL_POINTS = 1024
"""Length of the cached Sobol sequence (initial design ``"sobol"`` and ``explore_while_flat``)."""
HISTORY_VERSION = 1
PRE_ISSUE23 = {"acquisition": "ei", "kernel": "matern52", "xi": 0.01, "kappa": 2.0, "noise": None,
               "n_restarts": 3, "initial_design": "random", "min_lengthscale": 0.01, "hyperprior": True,
               "exclude_observed": False, "explore_while_flat": False}
"""The :class:`BayesianOptimizer` defaults before issue 23: callers whose shipped figures and
trained models were made with them pass them explicitly (``BayesianOptimizer(d, **PRE_ISSUE23)``)."""
LEGACY_CONFIG = {"hyperprior": True, "exclude_observed": False, "explore_while_flat": False}
"""Settings added after version 1 histories were first written, with the behaviour those
histories were made with: :meth:`BayesianOptimizer.from_history` fills them in when absent."""


def maximin_design(domain: DiscreteDomain, n: int, random_state: int = 0, candidates: int = 256) -> np.ndarray:
    """Flat indices of ``n`` space-filling points of ``domain``: its centre (the middle grid value
    of every axis), then the Latin hypercube of ``n - 1`` points (one per stratum of each axis,
    strata centres jittered uniformly inside) whose smallest pairwise distance in the unit cube,
    the centre included, is largest among ``candidates`` seeded ones. Points that snap onto an
    already chosen grid point are replaced by the nearest free one of a random draw, so the
    indices are distinct (for ``n <= domain.size``)."""
    n = min(int(n), domain.size)
    if n <= 0:
        return np.zeros(0, dtype=int)
    rng = np.random.default_rng([int(random_state), 4242])
    centre = np.full(domain.ndim, 0.5)
    best, best_d = None, -1.0
    for _ in range(candidates if n > 2 else 1):
        u = np.stack([(rng.permutation(n - 1) + rng.uniform(size=n - 1)) / (n - 1) for _ in range(domain.ndim)],
                     axis=1) if n > 1 else np.zeros((0, domain.ndim))
        pts = np.vstack([centre, u])
        d = np.sqrt(((pts[:, None, :] - pts[None, :, :]) ** 2).sum(-1))
        dmin = float(d[np.triu_indices(len(pts), 1)].min()) if len(pts) > 1 else 0.0
        if dmin > best_d:
            best, best_d = pts, dmin
    out: list[int] = []
    for q in best:
        idx = [min(int(np.floor(v * a.size)), a.size - 1) if v < 1 else a.size - 1 for v, a in zip(q, domain.axes)]
        if np.allclose(q, centre):
            idx = [(a.size - 1) // 2 for a in domain.axes]
        flat = int(np.ravel_multi_index(idx, domain.shape))
        while flat in out:
            flat = int(rng.integers(domain.size))
        out.append(flat)
    return np.array(out, dtype=int)


def sobol_design(domain: DiscreteDomain, n: int, random_state: int = 0) -> np.ndarray:
    """Flat indices of the first ``n`` distinct grid points of the scrambled Sobol sequence of
    seed ``random_state`` (Owen scrambling, :class:`scipy.stats.qmc.Sobol`), each unit-cube
    point snapped to the grid cell it falls in; a point landing on an already taken grid point
    is skipped. Nested: the first ``k`` of ``sobol_design(d, n)`` are ``sobol_design(d, k)``."""
    from scipy.stats import qmc

    n = min(int(n), domain.size)
    if n <= 0:
        return np.zeros(0, dtype=int)
    m = max(1, int(np.ceil(np.log2(2 * n))))
    shape = np.array(domain.shape)
    while True:
        u = qmc.Sobol(domain.ndim, scramble=True, seed=int(random_state)).random_base2(m)
        out: list[int] = []
        taken: set[int] = set()
        cells = np.minimum(np.floor(u * shape).astype(int), shape - 1)
        for flat in np.ravel_multi_index(cells.T, domain.shape):
            if int(flat) not in taken:
                taken.add(int(flat))
                out.append(int(flat))
                if len(out) == n:
                    return np.array(out, dtype=int)
        if m >= 30:
            return np.array(out, dtype=int)
        m += 1


def _int_at_least(value: object, low: int, what: str) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
        raise InputError(f"{what}: expected an integer >= {low}, got {value!r}")
    return int(value)


def _number_at_least(value: object, low: float, what: str) -> float:
    try:
        out = float(value)
    except (TypeError, ValueError):
        out = float("nan")
    if isinstance(value, bool) or not np.isfinite(out) or out < low:
        raise InputError(f"{what}: expected a number >= {low}, got {value!r}")
    return out


def _describe_prior(prior_mean) -> str | None:
    if prior_mean is None:
        return None
    if hasattr(prior_mean, "describe"):
        return str(prior_mean.describe())
    return getattr(prior_mean, "__qualname__", type(prior_mean).__name__)


class BayesianOptimizer:
    """Sequential GP-based minimisation over a :class:`DiscreteDomain` (``direction`` is
    ``"minimize"``; the ask/tell convention of :mod:`learning.optimizer`).

    Args:
        domain: the grid of candidate points (``d`` axes).
        acquisition: ``"ei"`` (seed), ``"pi"`` or ``"lcb"`` (alias ``"ucb"``), all for minimisation.
        kernel: ``"matern52"`` (seed) or ``"rbf"``.
        prior_mean: ``None`` or a callable ``(n, d) -> (n,)`` in objective units, the transfer-
            learning prior (seed eqs. 3-5), e.g. :class:`~learning.transfer.GPPriorMean`.
        n_initial: random domain points asked first; ``None``: 5 without a prior mean, 0 with
            one (then the first ask is the prior mean's minimiser and the acquisition is used
            from the second ask on).
        random_state: seed of the initial points and of the GP restarts.
        xi: EI/PI margin (objective units); kappa: LCB weight.
        noise: fixed GP noise variance (fraction of the objective variance); ``None``: learned.
        n_restarts: extra hyperparameter starts per fit.
        n_jobs: threads of the grid evaluation (``None``: automatic; results do not depend on it).
        initial_design: ``"random"`` (seed: the initial points are independent uniform draws of
            the domain) or ``"maximin"`` (a space-filling design: the domain's centre, then a
            Latin hypercube of the other ``n_initial - 1`` points, the one of 256 seeded
            candidates whose smallest pairwise distance, centre included, in the unit cube is
            largest; snapped to the grid) or ``"sobol"`` (the first points of a scrambled Sobol
            sequence, :func:`sobol_design`).
        min_lengthscale: lower bound of the GP's fitted lengthscales (fractions of the domain
            width; see :class:`~learning.gp.GaussianProcess`).
        hyperprior: the GP's weak log-normal hyperpriors (MAP); ``False``: maximum marginal
            likelihood.
        exclude_observed: the acquisition never returns a point of the current domain already
            observed (while unobserved ones remain).
        explore_while_flat: after the initial points and without a prior mean, while every
            observed value is the same (e.g. only +100 failures), ask the next unobserved point
            of the Sobol sequence of ``random_state`` (:func:`sobol_design`) instead of the
            acquisition: on a constant surrogate EI only maximises the std, which sends it to
            the corners of the grid.
    """

    direction = MINIMIZE
    """The objective is minimised (a penalty); see :mod:`learning.optimizer`."""

    def __init__(self, domain: DiscreteDomain, acquisition: str = "ei", kernel: str = "matern52",
                 prior_mean: Callable[[np.ndarray], np.ndarray] | None = None,
                 n_initial: int | None = None, random_state: int = 0, xi: float = 0.01,
                 kappa: float = 2.0, noise: float | None = None, n_restarts: int = 3,
                 n_jobs: int | None = None, initial_design: str = "sobol", min_lengthscale: float = 0.01,
                 hyperprior: bool = True, exclude_observed: bool = True, explore_while_flat: bool = True):
        if not isinstance(domain, DiscreteDomain):
            raise InputError(f"BayesianOptimizer: expected a DiscreteDomain, got {type(domain).__name__}")
        if prior_mean is not None and not callable(prior_mean):
            raise InputError(f"prior_mean: expected None or a callable (n, d) -> (n,), got {prior_mean!r}")
        self.acquisition = check_acquisition(acquisition)
        self.kernel = check_kernel(kernel)
        self.prior_mean = prior_mean
        default_initial = 5 if prior_mean is None else 0
        self.n_initial = default_initial if n_initial is None else _int_at_least(n_initial, 0, "n_initial")
        self.random_state = _int_at_least(random_state, 0, "random_state")
        self.xi = _number_at_least(xi, 0.0, "xi")
        self.kappa = _number_at_least(kappa, 0.0, "kappa")
        self.noise = None if noise is None else _number_at_least(noise, 0.0, "noise")
        self.n_restarts = _int_at_least(n_restarts, 0, "n_restarts")
        self.n_jobs = resolve_jobs(n_jobs)
        if initial_design not in INITIAL_DESIGNS:
            raise InputError(f"initial_design: expected one of {', '.join(INITIAL_DESIGNS)}, got {initial_design!r}")
        self.initial_design = initial_design
        self.min_lengthscale = _number_at_least(min_lengthscale, 0.01, "min_lengthscale")
        if not isinstance(hyperprior, (bool, np.bool_)):
            raise InputError(f"hyperprior: expected True or False, got {hyperprior!r}")
        for name, flag in (("exclude_observed", exclude_observed), ("explore_while_flat", explore_while_flat)):
            if not isinstance(flag, (bool, np.bool_)):
                raise InputError(f"{name}: expected True or False, got {flag!r}")
        self.explore_while_flat = bool(explore_while_flat)
        self.hyperprior = bool(hyperprior)
        self.exclude_observed = bool(exclude_observed)
        self._initial_domain = domain
        self._domain = domain
        self._X: list[np.ndarray] = []
        self._y: list[float] = []
        self._events: list[dict] = []
        self._gp: GaussianProcess | None = None
        self._prior_cache: tuple[DiscreteDomain, np.ndarray] | None = None
        self._initial_cache: tuple[DiscreteDomain, np.ndarray] | None = None
        self._sobol_cache: tuple[DiscreteDomain, np.ndarray] | None = None
        self.last_ask: dict = {}

    # ------------------------------------------------------------------ state
    @property
    def domain(self) -> DiscreteDomain:
        """The current domain (the initial one, or the result of :meth:`shrink_to`)."""
        return self._domain

    @property
    def initial_domain(self) -> DiscreteDomain:
        return self._initial_domain

    @property
    def n_observations(self) -> int:
        return len(self._y)

    @property
    def X(self) -> np.ndarray:
        """Observed points ``(n, d)`` (all of them, also those outside a shrunk domain)."""
        return np.array(self._X).reshape(len(self._X), self._domain.ndim)

    @property
    def y(self) -> np.ndarray:
        """Observed values ``(n,)``."""
        return np.array(self._y, dtype=float)

    def config(self) -> dict:
        """JSON-ready configuration (what :meth:`from_history` passes back to ``__init__``)."""
        return {"acquisition": self.acquisition, "kernel": self.kernel, "n_initial": self.n_initial,
                "random_state": self.random_state, "xi": self.xi, "kappa": self.kappa,
                "noise": self.noise, "n_restarts": self.n_restarts,
                "prior_mean": _describe_prior(self.prior_mean), "initial_design": self.initial_design,
                "min_lengthscale": self.min_lengthscale, "hyperprior": self.hyperprior,
                "exclude_observed": self.exclude_observed, "explore_while_flat": self.explore_while_flat}

    # ------------------------------------------------------------------ model
    def fit(self) -> GaussianProcess:
        """The GP fitted on all observations (cached until the next :meth:`tell`)."""
        if not self._y:
            raise InputError("BayesianOptimizer: no observations yet (tell at least one result first)")
        if self._gp is None:
            gp = GaussianProcess(self.kernel, bounds=(self._initial_domain.lower, self._initial_domain.upper),
                                 noise_variance=self.noise, n_restarts=self.n_restarts,
                                 prior_mean=self.prior_mean, random_state=self.random_state,
                                 min_lengthscale=self.min_lengthscale, hyperprior=self.hyperprior)
            self._gp = gp.fit(self.X, self.y)
        return self._gp

    def _prior_values(self) -> np.ndarray | None:
        if self.prior_mean is None:
            return None
        if self._prior_cache is None or self._prior_cache[0] is not self._domain:
            self._prior_cache = (self._domain, prior_on_domain(self.prior_mean, self._domain))
        return self._prior_cache[1]

    def posterior(self) -> DomainPosterior:
        """The exact grid posterior of the current GP over the current domain."""
        return DomainPosterior(self.fit(), self._domain, prior_values=self._prior_values(),
                               n_jobs=self.n_jobs)

    def predict(self, X) -> tuple[np.ndarray, np.ndarray]:
        """Surrogate mean and std ``(m,)`` at ``X`` ``(m, d)``, prior mean included."""
        X = as_matrix(X, "BayesianOptimizer.predict X", self._domain.ndim, min_rows=0)
        return self.fit().predict(X, return_std=True)

    # ------------------------------------------------------------------ ask / tell
    def _initial_indices(self) -> np.ndarray:
        if self._initial_cache is None or self._initial_cache[0] is not self._domain:
            k = min(self.n_initial, self._domain.size)
            if self.initial_design == "maximin":
                idx = maximin_design(self._domain, k, self.random_state)
            elif self.initial_design == "sobol":
                idx = self._sobol()[:k]
            else:
                idx = np.random.default_rng(self.random_state).choice(self._domain.size, size=k, replace=False)
            self._initial_cache = (self._domain, idx)
        return self._initial_cache[1]

    def _sobol(self) -> np.ndarray:
        if self._sobol_cache is None or self._sobol_cache[0] is not self._domain:
            self._sobol_cache = (self._domain, sobol_design(self._domain, SOBOL_POINTS, self.random_state))
        return self._sobol_cache[1]

    def _flat_point(self) -> int | None:
        """The next unobserved Sobol point while all observations are equal, else ``None``."""
        if not self.explore_while_flat or self.prior_mean is not None or not self._y or np.ptp(self._y) > 0:
            return None
        observed = {self._domain.index_of(x) for x in self._X if self._domain.contains(x)}
        return next((int(i) for i in self._sobol() if int(i) not in observed), None)

    def ask_index(self) -> int:
        """Flat index (in the current domain) of the next point to evaluate."""
        start = time.perf_counter()
        n = len(self._y)
        initial = self._initial_indices()
        if n < initial.size:
            index, value = int(initial[n]), None
            how = "sobol" if self.initial_design == "sobol" else "random"
        elif n == 0:
            if self.prior_mean is None:   # n_initial = 0 and no prior: nothing to go on
                rng = np.random.default_rng(self.random_state)
                index, how, value = int(rng.integers(self._domain.size)), "random", None
            else:
                prior = self._prior_values()
                index, how, value = int(np.argmin(prior)), "prior-minimum", float(np.min(prior))
        elif (flat := self._flat_point()) is not None:
            index, how, value = flat, "flat-sobol", None
        else:
            index, value = maximize_acquisition(self.posterior(), self.acquisition, best=min(self._y),
                                                xi=self.xi, kappa=self.kappa, exclude=self._observed_indices())
            how = self.acquisition
        self.last_ask = {"index": index, "how": how, "acquisition": value,
                         "seconds": time.perf_counter() - start}
        return index

    def _observed_indices(self) -> np.ndarray | None:
        """Flat indices (current domain) of the observed points inside it, if they are excluded."""
        if not self.exclude_observed:
            return None
        inside = [x for x in self._X if self._domain.contains(x)]
        return np.array([self._domain.index_of(x) for x in inside], dtype=int)

    def ask(self) -> np.ndarray:
        """The next point to evaluate, a domain point ``(d,)`` (does not change the state)."""
        return self._domain.point(self.ask_index())

    def tell(self, x, y: float) -> Observation:
        """Record that the objective at domain point ``x`` ``(d,)`` was ``y`` (a finite number);
        returns the :class:`~learning.optimizer.Observation` (its ``to_json()`` is the history's
        ``trial`` record)."""
        obs = observation(self._domain, len(self._y), x, y, "BayesianOptimizer.tell")
        self._X.append(obs.x)
        self._y.append(obs.y)
        self._gp = None
        self._events.append(obs.to_json())
        return obs

    def best_observed(self) -> tuple[np.ndarray, float]:
        """``(x (d,), y)`` of the least observed value (the earliest on ties)."""
        if not self._y:
            raise InputError("best_observed: no observations yet")
        i = best_index(self._y, self.direction)
        return self._X[i].copy(), float(self._y[i])

    # ------------------------------------------------------------------ second stage
    def shrink_to(self, threshold: float, on_empty: str = "keep") -> DiscreteDomain:
        """Shrink the domain to the smallest hyperrectangle of the current domain holding every
        point whose predicted mean is ``<= threshold`` (the seed's second stage, ``-200``).

        All observations are kept for the GP. If no point qualifies, ``on_empty="keep"`` keeps
        the domain (and records it), ``"raise"`` raises :class:`InputError`. Returns the new
        current domain.
        """
        t = float(threshold)
        if not np.isfinite(t):
            raise InputError(f"shrink_to: expected a finite threshold, got {threshold!r}")
        if on_empty not in ("keep", "raise"):
            raise InputError(f"shrink_to: on_empty must be 'keep' or 'raise', got {on_empty!r}")
        domain = self._domain
        mask = (self.posterior().mean() <= t).reshape(domain.shape)
        n_points = int(mask.sum())
        if n_points == 0:
            if on_empty == "raise":
                raise InputError(f"shrink_to: no domain point has a predicted mean <= {t}")
            lower, upper = domain.lower, domain.upper
        else:
            lower, upper = [], []
            for k, axis in enumerate(domain.axes):
                present = np.flatnonzero(mask.any(axis=tuple(j for j in range(domain.ndim) if j != k)))
                lower.append(axis[present[0]])
                upper.append(axis[present[-1]])
        event = {"event": "shrink", "threshold": t, "n_points": n_points,
                 "lower": [float(v) for v in lower], "upper": [float(v) for v in upper]}
        self._apply_shrink(event)
        return self._domain

    def _apply_shrink(self, event: Mapping) -> None:
        try:
            lower, upper = event["lower"], event["upper"]
        except (KeyError, TypeError):
            raise InputError("shrink event: expected 'lower' and 'upper' lists") from None
        self._domain = self._domain.shrink(lower, upper)
        record = {"event": "shrink", "threshold": event.get("threshold"), "n_points": event.get("n_points"),
                  "lower": [float(v) for v in lower], "upper": [float(v) for v in upper],
                  "size": self._domain.size}
        self._events.append(record)

    @property
    def events(self) -> list[dict]:
        """Copies of the ``trial`` and ``shrink`` event records, in order."""
        return [dict(e) for e in self._events]

    # ------------------------------------------------------------------ history
    def _header(self) -> dict:
        return {"format": HISTORY_FORMAT, "version": HISTORY_VERSION, "config": self.config(),
                "domain": {"axes": [[float(v) for v in a] for a in self._initial_domain.axes]}}

    def serialize(self) -> dict:
        """The whole state as one JSON-ready dict: format, version, config, initial domain, events."""
        out = self._header()
        out["events"] = self.events
        return out

    def history_records(self) -> list[dict]:
        """JSONL-ready records: ``{"event": "config", ...}`` then the events."""
        return [dict(self._header(), event="config")] + self.events

    @classmethod
    def from_history(cls, history, *, prior_mean=None, n_jobs: int | None = None) -> "BayesianOptimizer":
        """Rebuild an optimiser from :meth:`serialize` output or :meth:`history_records` (e.g.
        the parsed lines of a JSONL log), replaying trials with ``tell`` and shrinks as recorded.

        A history made with a prior mean needs the same ``prior_mean`` passed again.
        """
        if isinstance(history, Mapping):
            header, events = history, history.get("events", [])
        else:
            records = list(history)
            if not records or not isinstance(records[0], Mapping) or records[0].get("event") != "config":
                raise InputError("from_history: expected the first record to be the 'config' record")
            header, events = records[0], records[1:]
        if header.get("format") != HISTORY_FORMAT or header.get("version") != HISTORY_VERSION:
            raise InputError(f"from_history: expected format {HISTORY_FORMAT!r} version {HISTORY_VERSION}, "
                             f"got {header.get('format')!r} version {header.get('version')!r}")
        try:
            config = dict(header["config"])
            domain = DiscreteDomain(header["domain"]["axes"])
        except (KeyError, TypeError):
            raise InputError("from_history: expected 'config' and 'domain': {'axes': [...]}") from None
        for key, value in LEGACY_CONFIG.items():   # keys a history written before them lacks
            config.setdefault(key, value)
        described = config.pop("prior_mean", None)
        if described is not None and prior_mean is None:
            raise InputError(f"from_history: the run used a prior mean ({described}); pass prior_mean=")
        if described is None and prior_mean is not None:
            raise InputError("from_history: the run used no prior mean, but prior_mean was given")
        opt = cls(domain, prior_mean=prior_mean, n_jobs=n_jobs, **config)
        for i, event in enumerate(events):
            kind = event.get("event") if isinstance(event, Mapping) else None
            if kind == "trial":
                opt.tell(event.get("x"), event.get("y"))
            elif kind == "shrink":
                opt._apply_shrink(event)
            else:
                raise InputError(f"from_history: event {i}: expected 'trial' or 'shrink', got {kind!r}")
        return opt


def _stage(i: int, n_initial: int, n_first: int) -> str:
    return "initial" if i < n_initial else ("stage1" if i < n_first else "stage2")


def run_two_stage(objective: Callable[[np.ndarray], float], optimizer: BayesianOptimizer, *,
                  n_stage1: int = 50, n_stage2: int = 25, threshold: float = -200.0,
                  history: Iterable = (), callback: Callable[[dict], None] | None = None,
                  on_empty: str = "keep") -> BayesianOptimizer:
    """The seed's protocol on ``optimizer``: its ``n_initial`` random points (5), ``n_stage1``
    BO iterations (50), :meth:`~BayesianOptimizer.shrink_to` ``threshold`` (-200), then
    ``n_stage2`` iterations (25) on the shrunk domain: 80 evaluations in all.

    ``objective(x (d,)) -> float`` is the penalty. ``history``: already evaluated ``(x, y)``
    pairs of this run, in order; they are told again (the shrink replayed at its place) and not
    re-evaluated, so a killed job resumes with the same next suggestions. ``callback(record)``
    gets every *new* JSON-ready record: the ``config`` record (only when the optimiser starts
    empty), each ``trial`` (with ``stage`` and ``best_y``) and the ``shrink``; writing them as
    JSONL gives a log that :meth:`BayesianOptimizer.from_history` reads back. Returns
    ``optimizer``.
    """
    n_stage1 = _int_at_least(n_stage1, 0, "n_stage1")
    n_stage2 = _int_at_least(n_stage2, 0, "n_stage2")
    history = list(history)
    n_first = optimizer.n_initial + n_stage1
    total = n_first + n_stage2
    shrunk = any(e["event"] == "shrink" for e in optimizer.events)
    if callback is not None and not optimizer.events and not history:
        callback(optimizer.history_records()[0])
    for i, pair in enumerate(history):
        try:
            x, y = pair
        except (TypeError, ValueError):
            raise InputError(f"run_two_stage: history item {i}: expected an (x, y) pair") from None
        if not shrunk and optimizer.n_observations == n_first:
            optimizer.shrink_to(threshold, on_empty=on_empty)
            shrunk = True
        if optimizer.n_observations >= total:
            raise InputError(f"run_two_stage: history holds more than the {total} trials of the schedule")
        optimizer.tell(x, y)
    while optimizer.n_observations < total:
        if not shrunk and optimizer.n_observations == n_first:
            optimizer.shrink_to(threshold, on_empty=on_empty)
            shrunk = True
            if callback is not None:
                callback(optimizer.events[-1])
        x = optimizer.ask()
        record = optimizer.tell(x, objective(x)).to_json()
        record["stage"] = _stage(record["trial"], optimizer.n_initial, n_first)
        record["best_y"] = optimizer.best_observed()[1]
        if callback is not None:
            callback(record)
    return optimizer
