"""Reactive grasping with fingertip force/torque sensors (seed 000, chapter 3).

State (eqs. 3.1–3.2), from the two pads' six-axis wrenches in their pad frames
(:mod:`sim.ft_sensor`: ``z`` out of the pad towards the object, squeezing reads ``F_z < 0``):

    x = [F_t, F_z, tau_z],   F_t = sqrt(F_x^2 + F_y^2),

each averaged over the two fingers. ``tau_z`` is averaged as a magnitude, ``|T_z|``: the two
pad frames are mirror images, so a torque that turns the object about the grasp axis reads
``+T`` on one pad and ``-T`` on the other and a signed mean would cancel it (``F_t`` of eq. 3.2
is a magnitude as well).

Control (eq. 3.3, 3.5): ``u`` is the commanded width in millimetres; at every 70 Hz sample

    du = sum_j g_j e_j * (epsilon if e_j < 0 else 1),   e = x - x_ref,   u <- u + du,

the asymmetry applied per state. ``G`` (mm per N, mm per N, mm per N m) is negative: a state
rising above its reference (more tangential load, less squeeze, more torque) closes the
gripper at the full gain; a state falling below it opens the gripper ``epsilon`` times slower.

Reference (section 3.4): over the last ``n`` samples a line is fitted to each state; where the
magnitude of its slope is below ``kappa`` the reference becomes the window mean. ``n`` = 42
samples (0.6 s) spans a full period of every shake the routes use (1.8–2.5 Hz): a window of
half a period (the first choice, 14 samples at 2.5 Hz) passes the slope test at the crests of
an oscillating state and moves the reference up to 64 % of the amplitude off its mean (0.96 N
of ``F_t`` for the bottle); the errors below it then open the gripper step by step, and the
bottle's shake failures were that slow opening (width +3.5 mm in 1.2 s before the drop). The thesis
updates only "the states that register disturbance" and not "the states that register
pressure on the object", so by default the normal-force reference is never updated
(``update_mask``): it stays at the light initial grasp and its error eases the grasp.

Cost (eq. 3.4): ``J = 1/N sum_k e_k^T Q e_k + du_k^T R du_k + rho_k`` with ``Q = diag[10, 1, 100]``,
``R = 1`` and ``rho_k = penalty`` at the samples where the object is gone (the window mean of
``|F_z|`` below ``drop_threshold_n``).

Algorithm 1 lines 1–6 (the initial grasp): close gradually until both pads feel contact, then
close slowly until the normal force reaches the grasp plan's force (given by the task, see
:func:`sim.tasks.pick_place.run_trial`) and wait until the state is steady; then ``x_ref`` =
the window mean and the loop above runs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspchain.config import require

STATE_NAMES = ("F_t", "F_z", "tau_z")
Q_DEFAULT = (10.0, 1.0, 100.0)


def state_from_wrenches(wrenches: np.ndarray) -> np.ndarray:
    """``(3,)`` state ``[F_t, F_z, |tau_z|]`` averaged over the two pads of a ``(2, 6)`` sample."""
    w = np.asarray(wrenches, dtype=float)
    f_t = np.hypot(w[:, 0], w[:, 1])
    return np.array([f_t.mean(), w[:, 2].mean(), np.abs(w[:, 5]).mean()])


def window_slope(window: np.ndarray, period_s: float) -> np.ndarray:
    """Least-squares slope (units per second) of each column of ``window`` (n, d) sampled every
    ``period_s``."""
    w = np.asarray(window, dtype=float)
    n = w.shape[0]
    t = (np.arange(n) - (n - 1) / 2) * period_s
    return (t @ (w - w.mean(axis=0))) / float(t @ t)


class ReferenceUpdater:
    """Section 3.4: the reference of each state follows the mean of the last ``n`` samples when
    the fitted slope's magnitude is below ``kappa`` (per state, units/s); ``mask`` selects the
    states whose reference may change."""

    def __init__(self, n: int, kappa, period_s: float, mask=(True, True, True)):
        require(n >= 2, "window", "at least 2 samples", n)
        self.n = int(n)
        self.kappa = np.asarray(kappa, dtype=float)
        self.period_s = float(period_s)
        self.mask = np.asarray(mask, dtype=bool)
        self._buf: list[np.ndarray] = []
        self.ref: np.ndarray | None = None

    def push(self, x: np.ndarray) -> None:
        self._buf.append(np.asarray(x, dtype=float))
        if len(self._buf) > self.n:
            self._buf.pop(0)

    @property
    def full(self) -> bool:
        return len(self._buf) == self.n

    def window(self) -> np.ndarray:
        return np.asarray(self._buf)

    def steady(self) -> np.ndarray:
        """Per state: the window is full and its slope is below ``kappa``."""
        if not self.full:
            return np.zeros(self.kappa.shape, dtype=bool)
        return np.abs(window_slope(self.window(), self.period_s)) < self.kappa

    def initialise(self) -> np.ndarray:
        """Algorithm 1 line 10: ``x_ref`` = the window mean."""
        self.ref = self.window().mean(axis=0)
        return self.ref

    def update(self) -> np.ndarray:
        """Algorithm 1 UPDATEREFERENCE; returns the (possibly unchanged) reference."""
        if self.ref is None:
            return self.initialise()
        change = self.steady() & self.mask
        if change.any():
            self.ref = np.where(change, self.window().mean(axis=0), self.ref)
        return self.ref


def control_increment(gains, error, epsilon: float) -> float:
    """Eq. 3.5 per state: ``sum_j g_j e_j`` with the negative errors scaled by ``epsilon``."""
    g = np.asarray(gains, dtype=float)
    e = np.asarray(error, dtype=float)
    return float(np.sum(g * e * np.where(e < 0, epsilon, 1.0)))


def cost(errors, du, rho, Q=Q_DEFAULT, R: float = 1.0) -> float:
    """Eq. 3.4: ``1/N sum_k e_k^T Q e_k + R du_k^2 + rho_k`` over ``errors`` (N, 3), ``du`` (N,)
    (mm) and ``rho`` (N,)."""
    e = np.asarray(errors, dtype=float).reshape(-1, 3)
    du = np.asarray(du, dtype=float).ravel()
    rho = np.asarray(rho, dtype=float).ravel()
    if not (len(e) == len(du) == len(rho)) or len(e) == 0:
        raise ValueError(f"cost: expected equal non-zero lengths, got {len(e)}, {len(du)}, {len(rho)}")
    q = np.asarray(Q, dtype=float)
    return float(np.mean(np.sum(e * e * q, axis=1) + R * du * du + rho))


@dataclass(frozen=True)
class ReactiveConfig:
    """Parameters of the reactive controller other than the gains (units in the names; widths
    in the control law in mm). ``kappa`` per state: N/s, N/s, N m/s."""

    epsilon: float = 0.2
    window: int = 42
    kappa: tuple[float, float, float] = (1.5, 1.5, 0.01)
    update_mask: tuple[bool, bool, bool] = (True, False, True)
    penalty: float = 2000.0
    drop_threshold_n: float = 0.3
    Q: tuple[float, float, float] = Q_DEFAULT
    R: float = 1.0
    rate_hz: float = 70.0
    close_speed_mps: float = 0.03
    contact_threshold_n: float = 0.5
    squeeze_speed_mps: float = 0.004
    max_settle_s: float = 1.0
    force_n: float = 40.0
    max_width_mm: float = 110.0

    def __post_init__(self) -> None:
        require(0 <= self.epsilon < 1, "epsilon", "a factor in [0, 1)", self.epsilon)
        require(self.window >= 3, "window", "at least 3 samples", self.window)
        require(len(self.kappa) == 3 and all(k > 0 for k in self.kappa), "kappa", "three positive slopes",
                self.kappa)
        require(self.penalty >= 0, "penalty", "a non-negative penalty", self.penalty)
        require(all(q > 0 for q in self.Q) and self.R > 0, "Q", "positive weights", self.Q)
        require(self.close_speed_mps > 0, "close_speed_mps", "a positive speed in m/s", self.close_speed_mps)
        require(self.squeeze_speed_mps > 0, "squeeze_speed_mps", "a positive speed in m/s",
                self.squeeze_speed_mps)
        require(self.force_n > 0, "force_n", "a positive force in N", self.force_n)


class ReactiveController:
    """The reactive controller of eq. 3.5 with gains ``G`` (3,), run by
    :func:`sim.tasks.pick_place.run_trial`. After a trial, :attr:`log` holds per sample
    ``t``, ``x``, ``x_ref``, ``e``, ``du`` (mm), ``rho`` and ``u`` (mm) for the reactive part,
    and :meth:`cost` evaluates eq. 3.4 over it."""

    def __init__(self, gains, config: ReactiveConfig = ReactiveConfig()):
        g = np.asarray(gains, dtype=float).ravel()
        require(g.size == 3 and np.all(np.isfinite(g)), "gains", "three finite gains", gains)
        self.gains = g
        self.config = config
        self.period_s = 1.0 / config.rate_hz

    def reset(self, width_m: float, plan_force_n: float) -> None:
        c = self.config
        self.plan_force_n = float(plan_force_n)
        self.mode = "closing"
        self.u_mm = width_m * 1000.0
        self.refs = ReferenceUpdater(c.window, c.kappa, self.period_s, c.update_mask)
        self._settle_t0 = None
        self.log = {k: [] for k in ("t", "x", "x_ref", "e", "du", "rho", "u")}

    def step(self, t: float, wrenches: np.ndarray, width_m: float) -> tuple[float, float]:
        c = self.config
        x = state_from_wrenches(wrenches)
        self.refs.push(x)
        pads = -np.asarray(wrenches)[:, 2]
        if self.mode == "closing":
            if np.all(pads >= c.contact_threshold_n):
                self.mode = "squeezing"
            else:
                self.u_mm -= c.close_speed_mps * self.period_s * 1000.0
        elif self.mode == "squeezing":
            if pads.mean() >= self.plan_force_n:
                self.mode = "settling"  # hold the command that reached the plan's force
                self._settle_t0 = t
            else:
                self.u_mm -= c.squeeze_speed_mps * self.period_s * 1000.0
        elif self.mode == "settling":
            if self.refs.steady().all() or t - self._settle_t0 >= c.max_settle_s:
                self.mode = "reactive"
                self.refs.initialise()
        else:
            ref = self.refs.update()
            e = x - ref
            gone = np.abs(self.refs.window()[:, 1]).mean() < c.drop_threshold_n
            rho = c.penalty if gone else 0.0
            du = control_increment(self.gains, e, c.epsilon)
            self.u_mm += du
            for key, val in (("t", t), ("x", x), ("x_ref", ref.copy()), ("e", e), ("du", du), ("rho", rho),
                             ("u", self.u_mm)):
                self.log[key].append(val)
        self.u_mm = float(np.clip(self.u_mm, 0.0, c.max_width_mm))
        return self.u_mm / 1000.0, c.force_n

    def cost(self, gone_from_s: float | None = None) -> float:
        """Eq. 3.4 over the reactive part of the last trial; with ``gone_from_s`` (s) every sample
        from then on also carries the penalty (the object known to be lost, e.g. from the physics)."""
        c = self.config
        rho = np.asarray(self.log["rho"], dtype=float)
        if gone_from_s is not None:
            rho = np.where(np.asarray(self.log["t"]) >= gone_from_s, c.penalty, rho)
        return cost(np.asarray(self.log["e"]), self.log["du"], rho, c.Q, c.R)


class FixedForceController:
    """The usual grasp without reactive control: close to width 0 with a fixed force setting
    (N), the motor stalling against the object at that force (the grasp plan is ignored)."""

    def __init__(self, force_n: float = 20.0):
        require(force_n > 0, "force_n", "a positive force in N", force_n)
        self.force_n = float(force_n)

    def reset(self, width_m: float, plan_force_n: float) -> None:
        pass

    def step(self, t: float, wrenches: np.ndarray, width_m: float) -> tuple[float, float]:
        return 0.0, self.force_n
