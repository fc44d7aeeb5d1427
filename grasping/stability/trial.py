"""Tactile grasp trials in the impedance hand: the seed's data-collection protocol (Sec. IV-A).

- :func:`minimal_stable_stiffness`: "the initial grasp stiffness is manually chosen as a minimal
  value that can grasp the object in a stable way": a bisection, in log space, on a common
  stiffness ``K`` of the three fingers; each probe builds the grasp afresh and holds it for
  ``hold_s``; a probe is stable when the grasp is not lost and the object moved less than
  ``PROBE_MAX_DISPLACEMENT_M`` relative to the fingertips (physics decides, nothing else).
- :class:`StiffnessSchedule`: the stiffness "increased linearly from the initial value to 125 %
  of the initial value with 10 % random noise": ``K_i(t) = K0_i (1 + (r − 1) t / T) (1 + n_i(t))``
  with ``n_i`` piecewise linear between knots every ``knot_s`` drawn uniformly in ±noise
  (``n_i(0) = 0``), per finger.
- :func:`record_trial`: runs a built grasp for ``duration_s`` and samples at ``sample_hz``:
  stiffness K (3), rest lengths L (3), tactile S (57), the monitor's slip speed, displacement,
  contact count, the physics label, and per fingertip what the sensor was given (normal force,
  friction force, contact normal, slip velocity; hand frame), so that the tactile readings can be
  recomputed with another sensor model; it stops early when the grasp
  is lost. :func:`physical_labels` gives the labels once the trial is over. A
  ``controller(grasp, sample) -> None`` called after every sample may change the hand's
  parameters (grasp adaptation); ``mass_rate_kgps`` adds weight gradually (pepper poured in).
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from graspchain.config import require
from sim.tasks.impedance_grasp import Grasp, GraspSetup, SlipMonitor, build_grasp

PROBE_MAX_DISPLACEMENT_M = 0.003
LABEL_SLIP_SPEED_MPS = 0.002
LABEL_SLIP_DISPLACEMENT_M = 0.003
LABEL_LOSS_HORIZON_S = 0.5
STABLE, UNSTABLE, TRANSIENT = 1, 0, 2
SAMPLE_FIELDS = ("t", "K", "L", "S", "slip_speed", "displacement", "n_contacts", "label", "normal_force",
                 "friction_force", "contact_normal", "slip_velocity", "mass", "fingertips")


@dataclass(frozen=True)
class StiffnessSchedule:
    """``K(t)`` (3,) N/m of the data-collection ramp (see module doc)."""

    initial_npm: tuple[float, float, float]
    duration_s: float
    ramp_to: float = 1.25
    noise: float = 0.10
    knot_s: float = 1.0
    seed: int = 0

    def __post_init__(self) -> None:
        require(self.duration_s > 0, "duration_s", "a positive duration in s", self.duration_s)
        require(self.ramp_to > 0, "ramp_to", "a positive ratio", self.ramp_to)
        require(0 <= self.noise < 1, "noise", "a fraction in [0, 1)", self.noise)
        require(self.knot_s > 0, "knot_s", "a positive interval in s", self.knot_s)

    def __call__(self, t) -> np.ndarray:
        n_knots = int(math.ceil(self.duration_s / self.knot_s)) + 2
        knots = np.random.default_rng(self.seed).uniform(-self.noise, self.noise, size=(n_knots, 3))
        knots[0] = 0.0
        x = np.arange(n_knots) * self.knot_s
        noise = np.array([np.interp(t, x, knots[:, i]) for i in range(3)])
        ramp = 1.0 + (self.ramp_to - 1.0) * min(max(t / self.duration_s, 0.0), 1.0)
        return np.asarray(self.initial_npm) * ramp * (1.0 + noise)


def probe_stable(world, setup: GraspSetup, hold_s: float = 1.5, sample_hz: float = 100.0) -> bool:
    """Build ``setup`` in ``world`` (reset with seed 0) and say whether it holds for ``hold_s``."""
    world.reset(seed=0)
    grasp = build_grasp(world, setup)
    dt = 1.0 / sample_hz
    steps = max(1, int(round(dt / world.dt)))
    monitor = SlipMonitor(grasp, steps * world.dt)
    for _ in range(int(round(hold_s * sample_hz))):
        world.step(steps)
        state = monitor.update(grasp.contacts())
        if state["lost"]:
            return False
    return state["displacement_m"] < PROBE_MAX_DISPLACEMENT_M


def minimal_stable_stiffness(world, setup: GraspSetup, low_npm: float, high_npm: float, iterations: int = 7,
                             hold_s: float = 1.5) -> float:
    """Least common stiffness (N/m) in ``[low_npm, high_npm]`` that holds ``setup`` (bisection on
    log K; ``high_npm`` if even that fails, which the caller should treat as "not graspable")."""
    lo, hi = math.log(low_npm), math.log(high_npm)
    with_k = lambda k: dataclasses.replace(setup, stiffness_npm=(k, k, k))  # noqa: E731
    if not probe_stable(world, with_k(high_npm), hold_s):
        return float(high_npm)
    for _ in range(iterations):
        mid = (lo + hi) / 2.0
        if probe_stable(world, with_k(math.exp(mid)), hold_s):
            hi = mid
        else:
            lo = mid
    return float(math.exp(hi))


@dataclass
class TrialRecord:
    """Samples of one trial as arrays (n rows) keyed by :data:`SAMPLE_FIELDS`, plus ``lost``
    (whether the grasp was lost), ``lost_at_s`` and ``wall_s`` (not part of any stored bytes)."""

    arrays: dict
    lost: bool
    lost_at_s: float | None
    wall_s: float

    @property
    def n(self) -> int:
        return int(self.arrays["t"].shape[0])


def record_trial(world, grasp: Grasp, duration_s: float, sample_hz: float = 100.0,
                 schedule: Callable[[float], np.ndarray] | None = None,
                 controller: Callable[[Grasp, dict], None] | None = None, mass_rate_kgps: float = 0.0,
                 stop_when_lost: bool = True, stop: Callable[[dict], bool] | None = None) -> TrialRecord:
    """Run ``grasp`` for ``duration_s`` and sample it at ``sample_hz`` (see module doc);
    ``stop(sample) -> bool`` ends the trial early after the sample it returns True for."""
    t0 = time.perf_counter()
    steps = max(1, int(round(1.0 / (sample_hz * world.dt))))
    dt = steps * world.dt
    monitor = SlipMonitor(grasp, dt)
    rows: dict[str, list] = {k: [] for k in SAMPLE_FIELDS}
    m0 = grasp.mass_kg
    lost_at = None
    hand = grasp.hand
    for k in range(int(round(duration_s * sample_hz))):
        t = (k + 1) * dt
        if schedule is not None:
            hand.set_stiffness(schedule(t))
        if mass_rate_kgps:
            grasp.set_mass(m0 + mass_rate_kgps * t)
        world.step(steps)
        contacts = grasp.contacts()
        state = monitor.update(contacts)
        sample = {"t": t, "K": hand.stiffness.copy(), "L": hand.rest_length.copy(), "S": grasp.sensor.read(contacts),
                  "slip_speed": state["slip_speed_mps"], "displacement": state["displacement_m"],
                  "n_contacts": state["n_contacts"], "label": STABLE,
                  "normal_force": np.array([c.normal_force_n for c in contacts]),
                  "friction_force": np.stack([c.tangential_force for c in contacts]),
                  "contact_normal": np.stack([c.normal for c in contacts]),
                  "slip_velocity": np.stack([c.slip_velocity for c in contacts]),
                  "mass": grasp.mass_kg, "fingertips": hand.state()[0]}
        if state["lost"]:
            lost_at = t
            if stop_when_lost:
                break
        for key in SAMPLE_FIELDS:
            rows[key].append(sample[key])
        if controller is not None:
            controller(grasp, {**sample, "contacts": contacts, "state": state})
        if stop is not None and stop(sample):
            break
    world.check_physics()
    rows["label"] = physical_labels(np.asarray(rows["t"]), np.asarray(rows["slip_speed"]),
                                    np.asarray(rows["displacement"]), np.asarray(rows["n_contacts"]), lost_at)
    arrays = {k: np.asarray(v, dtype=np.int8 if k == "label" else (np.int8 if k == "n_contacts" else float))
              for k, v in rows.items()}
    if arrays["t"].size == 0:
        arrays = {k: np.zeros((0,) + _shape(k), dtype=arrays[k].dtype) for k in SAMPLE_FIELDS}
    return TrialRecord(arrays, lost_at is not None, lost_at, time.perf_counter() - t0)


def physical_labels(t, slip_speed, displacement, n_contacts, lost_at_s: float | None) -> np.ndarray:
    """Per-sample labels from what physics measured (arrays (n,), SI units):

    - ``UNSTABLE`` (0): the grasp is lost within ``LABEL_LOSS_HORIZON_S`` (0.5 s) after the
      sample, or the object slips (slip speed >= 2 mm/s, or a fingertip off the object) with
      more than ``LABEL_SLIP_DISPLACEMENT_M`` (3 mm) of slip accumulated since the release;
    - ``TRANSIENT`` (2): a brief slip that stops within 3 mm (the object settling into the
      fingertips after release); neither stable nor unstable, left out of training and tests;
    - ``STABLE`` (1): otherwise (slip speed below 2 mm/s with all three fingertips touching).
    """
    t = np.asarray(t, dtype=float)
    slipping = (np.asarray(slip_speed) >= LABEL_SLIP_SPEED_MPS) | (np.asarray(n_contacts) < 3)
    doomed = np.zeros(t.shape, dtype=bool) if lost_at_s is None else t >= lost_at_s - LABEL_LOSS_HORIZON_S
    unstable = doomed | (slipping & (np.asarray(displacement) > LABEL_SLIP_DISPLACEMENT_M))
    return np.where(unstable, UNSTABLE, np.where(slipping, TRANSIENT, STABLE)).astype(np.int8)


def _shape(key: str) -> tuple:
    return {"K": (3,), "L": (3,), "S": (57,), "normal_force": (3,), "friction_force": (3, 3),
            "contact_normal": (3, 3), "slip_velocity": (3, 3), "fingertips": (3, 3)}.get(key, ())
