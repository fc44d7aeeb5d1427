"""Pure maths of Li et al.'s grasp adaptation (Sec. III): what to do with an unstable grasp.

The controller (in ``grasping/``) owns the robot; this module only says what to do:

1. :func:`decide_adaptation` on one normalised feature vector ``x = (K, L, S)``:
   ``"stable"`` if ``log p(x) > threshold_`` (eq. 1); else, with ``f_i`` of eq. (4) on
   ``q = (L, S)`` (eq. 5), ``"impedance"`` if ``min_i f_i < f_max`` (the seed's 2: inside two
   standard deviations of some component; :func:`f_max_for`) with the new stiffness ``E[K | q]``
   of eq. (6); otherwise ``"explore"`` towards the rest lengths ``L^c`` of the nearest component (least ``f_i``),
   kept fixed for ``n_max`` (= 5) exploration steps and then recomputed; the round's last step
   also carries ``E[K | q]``. ``rule="stiffen-first"`` chooses impedance whenever ``E[K | q]``
   exceeds the current stiffness instead of by distance.
2. :func:`exploration_step`: the gradient ``v = dJ/dP_1`` of eq. (7)
   ``J = sum_i (L_i - L^c_i)^2`` through eq. (8) with the seed's virtual frame
   (centre ``c`` = mean of the contact points, ``L_i = |P_i - c|``), in metres, and the step
   ``-alpha v`` (``alpha`` = 0.03). :func:`project_on_tangent_plane` gives the seed's
   ``v* = v - <v, n> n``; the desired position is ``P_1* = P_1 - alpha v*``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from graspchain.errors import InputError
from learning.checks import as_matrix, as_positive_int
from learning.gmm_math import two_sigma_radius2
from learning.tactile_features import FeatureLayout

F_MAX = 2.0
"""Eq. (4) threshold of the seed: ``f_i < 2`` <=> squared Mahalanobis distance < 4 (inside 2 standard
deviations); :func:`f_max_for` gives it for the estimator's ``two_sigma`` reading."""
STEP_SIZE = 0.03
"""Seed's exploration step size ``alpha`` (gradient units: metres, so a step is ``0.03 v`` metres)."""
N_MAX = 5
"""Exploration steps towards one component before the nearest component is recomputed."""

Mode = Literal["stable", "impedance", "explore"]


@dataclass(frozen=True)
class ExplorationState:
    """Carried by the controller between calls: the component explored towards and steps taken."""

    component: int | None = None
    steps: int = 0


@dataclass(frozen=True)
class AdaptationDecision:
    """What to do with one grasp.

    ``mode``: ``"stable"`` (keep going), ``"impedance"`` (set ``stiffness``) or ``"explore"``
    (move finger 1 towards ``target_rest_length``). ``log_likelihood``: eq. (1), natural log.
    ``distances`` (m,): eq. (4) on ``q = (L, S)``. ``component``: nearest component (least f_i).
    ``stiffness`` (F,): eq. (6) ``E[K | L, S]`` (impedance, and the last step of an
    exploration round; else None). ``target_rest_length`` (F,):
    ``mu_L`` of ``state.component`` (explore only). ``units``: ``"normalised"`` (feature units)
    or ``"physical"`` (N/m, m; from :meth:`StabilityPipeline.decide`). ``state``: pass it back
    on the next call (reset unless exploring).
    """

    mode: Mode
    log_likelihood: float
    distances: np.ndarray
    component: int
    stiffness: np.ndarray | None = None
    target_rest_length: np.ndarray | None = None
    units: str = "normalised"
    state: ExplorationState = field(default_factory=ExplorationState)


def f_max_for(estimator, n_dims: int) -> float:
    """Eq. (4) bound matching ``estimator.two_sigma`` on ``n_dims`` query dimensions: half the squared
    two-sigma radius (``"radius"``: the seed's 2; ``"mass"``: ``chi2_n^{-1}(0.9545) / 2``, 10.0 for 11)."""
    return 0.5 * two_sigma_radius2(n_dims, getattr(estimator, "two_sigma", "radius"))


def _f_max(estimator, f_max: float | None, n_dims: int) -> float:
    if f_max is None:
        return f_max_for(estimator, n_dims)
    if isinstance(f_max, bool) or not isinstance(f_max, (int, float)) or not f_max > 0:
        raise InputError(f"f_max must be a positive number or None, got {f_max!r}")
    return float(f_max)


def next_exploration_state(state: ExplorationState, nearest: int, n_max: int = N_MAX) -> ExplorationState:
    """Keep the explored component for ``n_max`` steps, then recompute it as ``nearest`` (seed Sec. III-B)."""
    n_max = as_positive_int(n_max, "n_max")
    if state.component is None or state.steps >= n_max:
        return ExplorationState(int(nearest), 1)
    return ExplorationState(state.component, state.steps + 1)


RULES = ("distance", "stiffen-first")
"""How an unstable grasp chooses between the two corrective actions (:func:`decide_adaptation`)."""


def decide_adaptation(estimator, x, *, layout: FeatureLayout = FeatureLayout(), f_max: float | None = None,
                      state: ExplorationState = ExplorationState(), n_max: int = N_MAX,
                      rule: str = "distance") -> AdaptationDecision:
    """Decision of Fig. 1 for one normalised grasp ``x`` (d,) under a fitted
    :class:`~learning.stability.StabilityEstimator` (``layout`` gives the K, L, S columns).

    An unstable grasp (``log p(x) <= threshold_``) gets ``"impedance"`` (the stiffness
    ``E[K | q]`` of eq. 6) or ``"explore"``; ``rule`` chooses between them:

    - ``"distance"`` (the seed): impedance when ``min_i f_i < f_max`` (``None``:
      :func:`f_max_for`, the seed's 2 for ``two_sigma="radius"``), else explore;
    - ``"stiffen-first"``: impedance when ``E[K | q]`` is above the current stiffness for some
      finger (the model asks for a firmer grip), else explore (``f_max`` is not used).

    Explore keeps the target component for ``n_max`` steps; the round's last step also carries
    ``E[K | q]`` ("then adapt the stiffness again").
    """
    x = as_matrix(x, "decide_adaptation x", n_features=layout.n_features)
    if x.shape[0] != 1:
        raise InputError(f"decide_adaptation: expected one grasp (d,) or (1, d), got shape {x.shape}")
    if rule not in RULES:
        raise InputError(f"decide_adaptation: rule must be one of {RULES}, got {rule!r}")
    q_dims, k_dims = list(layout.q_dims), list(layout.k_dims)
    f_max = _f_max(estimator, f_max, len(q_dims))
    loglik = float(estimator.score_samples(x)[0])
    f = estimator.mahalanobis(x[:, q_dims], q_dims)[0]
    nearest = int(np.argmin(f))
    if loglik > estimator.threshold_:
        return AdaptationDecision("stable", loglik, f, nearest)
    def gmr() -> np.ndarray:  # eq. (6), only where a decision needs it (this runs at 100 Hz)
        return estimator.condition_mean(x[:, q_dims], q_dims, k_dims)[0]

    k = gmr() if rule == "stiffen-first" else None
    close = bool(np.any(k > x[0, k_dims])) if k is not None else f.min() < f_max
    if close:
        return AdaptationDecision("impedance", loglik, f, nearest, stiffness=gmr() if k is None else k)
    new_state = next_exploration_state(state, nearest, n_max)  # validates n_max
    target = estimator.means_[new_state.component, list(layout.l_dims)].copy()
    last = new_state.steps >= n_max
    if last and k is None:
        k = gmr()
    return AdaptationDecision("explore", loglik, f, nearest, stiffness=k if last else None,
                              target_rest_length=target, state=new_state)


def adaptation_modes(estimator, X, *, layout: FeatureLayout = FeatureLayout(),
                     f_max: float | None = None) -> np.ndarray:
    """Mode of every grasp in ``X`` (n, d) without exploration state: str array (n,) of
    ``"stable"``/``"impedance"``/``"explore"`` (the seed's Sec. IV-C breakdown of the negatives)."""
    X = as_matrix(X, "adaptation_modes X", n_features=layout.n_features)
    q_dims = list(layout.q_dims)
    f_max = _f_max(estimator, f_max, len(q_dims))
    stable = estimator.predict(X) == 1
    close = estimator.mahalanobis(X[:, q_dims], q_dims).min(axis=1) < f_max
    return np.where(stable, "stable", np.where(close, "impedance", "explore"))


def adaptation_breakdown(estimator, X, *, layout: FeatureLayout = FeatureLayout(),
                         f_max: float | None = None) -> dict[str, float]:
    """Fractions of ``X`` (n, d) per mode (the seed: 8.70 % stable, 33.70 % impedance, 57.60 % explore)."""
    modes = adaptation_modes(estimator, X, layout=layout, f_max=f_max)
    return {m: float(np.mean(modes == m)) for m in ("stable", "impedance", "explore")}


@dataclass(frozen=True)
class ExplorationStep:
    """Eqs. (7)-(8) at the current contacts: ``objective`` J (m^2), ``rest_length`` (F,) current
    ``L_i`` (m), ``gradient`` v = dJ/dP_finger (3,) (m), ``displacement`` ``-alpha v`` (3,) (m,
    not yet projected on the tangent plane)."""

    objective: float
    rest_length: np.ndarray
    gradient: np.ndarray
    displacement: np.ndarray


def rest_lengths(contacts) -> np.ndarray:
    """``L_i = |P_i - c|`` (F,) with the virtual-frame centre ``c`` = mean of ``contacts`` (F, 3), m."""
    P = as_matrix(contacts, "rest_lengths contacts (F, 3) m", n_features=3, min_rows=2)
    return np.linalg.norm(P - P.mean(axis=0), axis=1)


def exploration_step(contacts, target_rest_length, *, finger: int = 0,
                     step_size: float = STEP_SIZE) -> ExplorationStep:
    """Gradient of eq. (7) w.r.t. the position of ``finger`` (eq. 8) and the step ``-step_size * v``.

    ``contacts`` (F, 3): fingertip contact positions in one frame (object frame), m.
    ``target_rest_length`` (F,): ``L^c`` in m. With ``c = mean_j P_j`` and ``u_i = (P_i - c) / L_i``,
    ``dL_i/dP_f = (delta_if - 1/F) u_i^T`` and ``v = sum_i 2 (L_i - L^c_i) dL_i/dP_f``.
    """
    P = as_matrix(contacts, "exploration_step contacts (F, 3) m", n_features=3, min_rows=2)
    F = P.shape[0]
    Lc = np.asarray(target_rest_length, dtype=float).ravel()
    if Lc.size != F or not np.all(np.isfinite(Lc)):
        raise InputError(f"exploration_step: target_rest_length must be {F} finite values (m), got {Lc.size}")
    if isinstance(finger, bool) or not isinstance(finger, (int, np.integer)) or not 0 <= finger < F:
        raise InputError(f"exploration_step: finger must be an index in [0, {F - 1}], got {finger!r}")
    if isinstance(step_size, bool) or not isinstance(step_size, (int, float)) or step_size <= 0:
        raise InputError(f"exploration_step: step_size must be a positive number, got {step_size!r}")
    offsets = P - P.mean(axis=0)
    L = np.linalg.norm(offsets, axis=1)
    if np.any(L <= 1e-12):
        raise InputError("exploration_step: a contact coincides with the virtual-frame centre (rest length 0)")
    u = offsets / L[:, None]
    coeff = np.full(F, -1.0 / F)
    coeff[finger] += 1.0
    v = np.sum((2.0 * (L - Lc) * coeff)[:, None] * u, axis=0)
    return ExplorationStep(float(np.sum((L - Lc) ** 2)), L, v, -float(step_size) * v)


def project_on_tangent_plane(v, normal) -> np.ndarray:
    """``v - <v, n> n`` (3,) with ``n`` the unit contact normal (``normal`` is normalised here)."""
    v = np.asarray(v, dtype=float).ravel()
    n = np.asarray(normal, dtype=float).ravel()
    if v.size != 3 or n.size != 3 or not (np.all(np.isfinite(v)) and np.all(np.isfinite(n))):
        raise InputError(f"project_on_tangent_plane: expected two finite 3-vectors, got sizes {v.size} and {n.size}")
    norm = np.linalg.norm(n)
    if norm <= 1e-12:
        raise InputError("project_on_tangent_plane: the contact normal has zero length")
    n = n / norm
    return v - np.dot(v, n) * n
