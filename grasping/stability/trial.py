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
- :func:`protocol_trial`: one whole trial of the data-collection protocol
  (:class:`TactileProtocol`: configuration drawn, ``K_min`` found, positive ramp or one of the
  :data:`NEGATIVE_KINDS`), the ``tactile`` job's item and the population evaluation's trial.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from graspchain.config import require
from sim.hands.impedance import Preshape
from sim.tactile import BioTacConfig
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


def probe_stable(world, setup: GraspSetup, hold_s: float = 1.5, sample_hz: float = 100.0, spec=None) -> bool:
    """Build ``setup`` in ``world`` (reset with seed 0) and say whether it holds for ``hold_s``
    (``spec``: the object, for one that is not a preset; see :func:`build_grasp`)."""
    world.reset(seed=0)
    grasp = build_grasp(world, setup, spec=spec)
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
                             hold_s: float = 1.5, spec=None) -> float:
    """Least common stiffness (N/m) in ``[low_npm, high_npm]`` that holds ``setup`` (bisection on
    log K; ``high_npm`` if even that fails, which the caller should treat as "not graspable");
    ``spec`` as in :func:`probe_stable`."""
    lo, hi = math.log(low_npm), math.log(high_npm)
    with_k = lambda k: dataclasses.replace(setup, stiffness_npm=(k, k, k))  # noqa: E731
    if not probe_stable(world, with_k(high_npm), hold_s, spec=spec):
        return float(high_npm)
    for _ in range(iterations):
        mid = (lo + hi) / 2.0
        if probe_stable(world, with_k(math.exp(mid)), hold_s, spec=spec):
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


NEGATIVE_KINDS = ("low-stiffness", "overweight", "loading")


@dataclass(frozen=True)
class TactileProtocol:
    """The data-collection protocol of one trial (the ``tactile`` job's; lengths m, stiffness
    N/m, times s): see :func:`protocol_trial`. The defaults are ``datasets/tactile.toml``'s."""

    duration_s: float = 8.0
    sample_hz: float = 100.0
    ramp_to: float = 1.25
    stiffness_noise: float = 0.10
    margin: float = 1.15
    height_jitter_m: float = 0.010
    spread_m: tuple[float, float] = (0.018, 0.026)
    squeeze_m: tuple[float, float] = (0.005, 0.011)
    low_stiffness: tuple[float, float] = (0.4, 0.85)
    overweight: tuple[float, float] = (1.5, 2.5)
    loading_rate_per_s: float = 0.1
    stiffness_search_npm: tuple[float, float] = (2.0, 300.0)
    search_iterations: int = 6
    search_hold_s: float = 1.0


def protocol_trial(world, protocol: TactileProtocol, rng: np.random.Generator, object_name: str,
                   nominal_mass_kg: float, negative_kind: str | None, reset_seed: int, spec=None,
                   max_spread_m: float | None = None) -> tuple[TrialRecord, dict]:
    """One trial of ``protocol`` (the ``tactile`` job's, :mod:`grasping.dataset.tactile`) on
    ``object_name`` (a preset, or ``spec`` for another object) of weight ``nominal_mass_kg``:
    a varied configuration (finger heights, spread, capped at ``max_spread_m`` when given, and
    squeeze drawn from ``rng``), ``K_min`` by bisection in physics, then a positive trial
    (``negative_kind`` None: ``margin × K_min`` ramped by :class:`StiffnessSchedule`) or a
    negative one (:data:`NEGATIVE_KINDS`), recorded by :func:`record_trial` in ``world`` reset
    with ``reset_seed``. Returns the record and the trial's JSON parameters and outcome."""
    p = protocol
    heights = tuple(float(h) for h in rng.uniform(-p.height_jitter_m, p.height_jitter_m, 3))
    spread = float(rng.uniform(*p.spread_m))
    preshape = Preshape(spread_m=spread if max_spread_m is None else min(spread, max_spread_m), heights_m=heights)
    squeeze = tuple(float(s) for s in rng.uniform(*p.squeeze_m, 3))
    sensor_seed = int(rng.integers(2**31))
    schedule_seed = int(rng.integers(2**31))
    low_factor = float(rng.uniform(*p.low_stiffness))
    over_factor = float(rng.uniform(*p.overweight))
    nominal = GraspSetup(object_name, nominal_mass_kg, (1.0, 1.0, 1.0), squeeze, preshape, sensor_seed=sensor_seed)
    k_min = minimal_stable_stiffness(world, nominal, *p.stiffness_search_npm, iterations=p.search_iterations,
                                     hold_s=p.search_hold_s, spec=spec)
    mass = nominal_mass_kg
    k0 = (low_factor if negative_kind == "low-stiffness" else p.margin) * k_min
    if negative_kind == "overweight":
        mass = over_factor * mass
    loading = negative_kind == "loading"
    setup = GraspSetup(object_name, mass, (k0, k0, k0), squeeze, preshape, sensor_seed=sensor_seed)
    schedule = None if loading else StiffnessSchedule((k0, k0, k0), p.duration_s, p.ramp_to, p.stiffness_noise,
                                                      seed=schedule_seed)
    world.reset(seed=reset_seed)
    sensor = BioTacConfig()
    grasp = build_grasp(world, setup, sensor_config=sensor, spec=spec)
    record = record_trial(world, grasp, p.duration_s, p.sample_hz, schedule=schedule,
                          mass_rate_kgps=p.loading_rate_per_s * nominal_mass_kg if loading else 0.0)
    labels = record.arrays["label"]
    meta = {"mass_kg": mass, "k_min_npm": k_min, "initial_stiffness_npm": k0,
            "squeeze_m": list(squeeze), "preshape": {"spread_m": preshape.spread_m, "heights_m": list(heights)},
            "rest_length_m": record.arrays["L"][0].tolist() if record.n else None,
            "samples": record.n, "stable_samples": int(np.sum(labels == 1)),
            "unstable_samples": int(np.sum(labels == 0)), "lost": record.lost,
            "lost_at_s": record.lost_at_s, "sensor_seed": sensor_seed, "sensor": dataclasses.asdict(sensor),
            "schedule_seed": schedule_seed,
            "label_rule": "1 stable; 0 unstable: lost within 0.5 s, or slip >= 2 mm/s (0.1 s window) with > 3 mm "
                          "of slip; 2 transient: brief slip under 3 mm"}
    return record, meta
