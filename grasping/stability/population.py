"""``eval population --task stability``: hold a new object while it fills up (seed 002 on ``stability-v1``).

One trial (:func:`trial`, a fresh pybullet World, every random choice from ``seed``):

1. **Perceived size.** The grasp half-width (a box's thinner side, a round object's radius at mid
   height) and the height, each with the depth camera's error of the chain's perception
   (``docs/perception.md``, unoccluded bottles: grasp radius p90 0.5 mm, height p90 0.6 mm; here
   normal errors of :data:`RADIUS_ERROR_M` and :data:`HEIGHT_ERROR_M`). The perception package
   fits round objects only (a box is an ``Other`` without a size), so this stands in for it on
   every kind; nothing else about the object (mass, friction, fragility) is known to either arm.
2. **Planned impedance.** :func:`grasping.stability.impedance_plan.plan_impedance` of the perceived
   size (the GMM's ``E[K | L]``, the chain's ``impedance`` block): the initial stiffness of every
   arm. The tripod's preshape is drawn as in the supported-weight test (finger heights ±10 mm,
   spread U(18, 26) mm, narrowed to 70 % of the perceived half-width), squeeze 8 mm (the plan's).
3. **Hold while filling.** The object is put in the hand empty (:data:`START_MASS_KG`, or a bottle's
   empty mass), settles for :data:`SETTLE_S`, then its mass grows at :data:`FILL_RATE_KGPS` (the
   demo's 20 g/s) to the member's weight, which is then held for :data:`HOLD_S`. The arm's
   controller acts on every 100 Hz sample from the end of the settling on.
4. **Outcome** (physics only): ``"crush"`` once a fingertip's normal force exceeds the object's
   ``crush_limit_n`` (fragile objects); ``"drop"`` when the grasp is lost (fewer than two
   fingertips on the object, or 30 mm of slip; :class:`sim.tasks.impedance_grasp.SlipMonitor`);
   ``"slip"`` at a steady slip (slip speed above 2 mm/s for 0.3 s: the Table II rule,
   :class:`grasping.stability.supported_weight.SteadySlip`); success otherwise. The trial stops at
   the first failure.

Arms (the same stiffness range [1, 1000] N/m and the hand's 15 N fingertip force limit):

- :data:`METHOD` ``gmm-adaptation``: the shipped controller, :class:`GraspAdaptation` with the
  ``stiffness-only`` preset (the demo's and Table II's) and the pipeline in ``trained/``;
- :data:`BASELINE` ``slip-stiffening``: :class:`SlipStiffening`, no model: the stiffness of every
  finger goes up by a fixed step whenever the tactile slip signal exceeds a threshold; step and
  threshold chosen on train members (``docs/stability.md``, "Population (issue 21)");
- ``planned-fixed`` (in :data:`OTHERS`): the planned stiffness, never changed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from grasping.stability.adaptation import PRESETS, GraspAdaptation
from grasping.stability.impedance_plan import DEFAULT_MODEL, DEFAULT_SQUEEZE_M, load_pipeline, plan_impedance
from grasping.stability.supported_weight import SteadySlip
from grasping.stability.trial import record_trial
from sim.hands.impedance import Preshape
from sim.objects import BottleSpec, BoxSpec
from sim.tasks.impedance_grasp import GraspSetup, build_grasp
from sim.world import World, WorldConfig

METHOD = "gmm-adaptation"
BASELINE = "slip-stiffening"
OTHERS = ("planned-fixed",)
DEFAULT_TRIALS = 2
METHOD_PRESET = "stiffness-only"

RADIUS_ERROR_M = 0.0003
HEIGHT_ERROR_M = 0.0005
START_MASS_KG = 0.010
SETTLE_S = 0.5
FILL_RATE_KGPS = 0.02
HOLD_S = 2.0
SAMPLE_HZ = 100.0
TIMESTEP_S = 0.005
SLIP_SPEED_MPS = 0.002
STEADY_SLIP_S = 0.3
HEIGHT_JITTER_M = 0.010
SPREAD_M = (0.018, 0.026)
K_RANGE_NPM = (1.0, 1000.0)

SLIP_STEP_NPM = 10.0
SLIP_THRESHOLD = 0.6
"""The baseline's step (N/m per 100 Hz sample) and threshold (the slip signal's units, see
:class:`SlipStiffening`), chosen on train members (docs/stability.md)."""


@dataclass
class SlipStiffening:
    """Slip-triggered stiffening without a model (the baseline arm).

    The slip signal of fingertip f is the relative change of its 19 electrodes between two
    100 Hz readings, ``|S_f(t) − S_f(t−dt)| / (|S_f(t)| + noise_counts · sqrt(19))``: a sliding
    contact's stick-slip makes its whole pressure pattern jump from reading to reading, a held
    one changes only as slowly as the load (and the sensor noise, ``noise_counts`` per electrode,
    is kept out by the denominator). When the largest signal of the three exceeds
    ``threshold``, every finger's stiffness rises by ``step_npm`` (clipped to ``k_range_npm``).
    """

    step_npm: float = SLIP_STEP_NPM
    threshold: float = SLIP_THRESHOLD
    k_range_npm: tuple[float, float] = K_RANGE_NPM
    noise_counts: float = 3.0
    counts: dict = field(default_factory=lambda: {"quiet": 0, "stiffen": 0})

    def __post_init__(self) -> None:
        self._last: np.ndarray | None = None

    def signal(self, S) -> float:
        """The largest fingertip slip signal of reading ``S`` (57,) against the previous one."""
        S = np.asarray(S, dtype=float).reshape(3, 19)
        last, self._last = self._last, S
        if last is None:
            return 0.0
        change = np.linalg.norm(S - last, axis=1)
        return float(np.max(change / (np.linalg.norm(S, axis=1) + self.noise_counts * math.sqrt(19))))

    def __call__(self, grasp, sample: dict) -> None:
        if self.signal(sample["S"]) > self.threshold:
            hand = grasp.hand
            hand.set_stiffness(np.clip(hand.stiffness + self.step_npm, *self.k_range_npm))
            self.counts["stiffen"] += 1
        else:
            self.counts["quiet"] += 1


@dataclass
class _Judge:
    """``record_trial``'s stop rule: a crush (a fingertip's normal force above ``limit_n``) or a
    steady slip; keeps the largest fingertip normal force (N)."""

    limit_n: float | None
    slip: SteadySlip
    max_force_n: float = 0.0
    crushed: bool = False

    def __call__(self, sample: dict) -> bool:
        self.max_force_n = max(self.max_force_n, float(np.max(sample["normal_force"])))
        if self.limit_n is not None and self.max_force_n > self.limit_n:
            self.crushed = True
            return True
        return self.slip(sample)


def context():
    """The shipped stability pipeline (``trained/stability-gmm.npz``), loaded once per worker."""
    return load_pipeline(str(DEFAULT_MODEL))


def perceived_size(spec, rng: np.random.Generator) -> tuple[float, float]:
    """``(grasp half-width, height)`` in metres as the depth camera measures them (module doc)."""
    if isinstance(spec, BoxSpec):
        half, height = min(spec.size_m[:2]) / 2.0, spec.size_m[2]
    else:
        height = spec.height_m
        half = float(spec.radius_at(height / 2.0))
    return (float(half + rng.normal(0.0, RADIUS_ERROR_M)), float(height + rng.normal(0.0, HEIGHT_ERROR_M)))


def _controller(arm: str, pipeline):
    if arm == METHOD:
        return GraspAdaptation(pipeline, PRESETS[METHOD_PRESET], k_min_npm=K_RANGE_NPM[0], k_max_npm=K_RANGE_NPM[1])
    if arm == BASELINE:
        return SlipStiffening()
    if arm == OTHERS[0]:
        return None
    raise ValueError(f"stability population: unknown arm {arm!r}")  # programming error: the runner names arms


def trial(ctx, spec, arm: str, seed: int, controller=None) -> dict:
    """One trial of ``arm`` on ``spec`` (module doc); ``controller`` replaces the arm's (the
    baseline's settings are chosen with it). Returns success, failure and small figures."""
    rng = np.random.default_rng(seed)
    half, height = perceived_size(spec, rng)
    plan = plan_impedance(half, height, model=ctx)
    k0 = tuple(float(np.clip(k, *K_RANGE_NPM)) for k in plan["stiffness"])
    heights = tuple(float(h) for h in rng.uniform(-HEIGHT_JITTER_M, HEIGHT_JITTER_M, 3))
    lateral = half if not isinstance(spec, BoxSpec) else max(spec.size_m[:2]) / 2.0
    preshape = Preshape(spread_m=min(float(rng.uniform(*SPREAD_M)), 0.7 * lateral), heights_m=heights)
    sensor_seed = int(rng.integers(2**31))
    full = float(spec.mass_kg)
    start = min(float(spec.empty_mass_kg) if isinstance(spec, BottleSpec) else START_MASS_KG, full)
    setup = GraspSetup(spec.name, start, k0, (DEFAULT_SQUEEZE_M,) * 3, preshape, sensor_seed=sensor_seed)
    control = controller if controller is not None else _controller(arm, ctx)
    slip = SteadySlip(SLIP_SPEED_MPS, max(1, int(round(STEADY_SLIP_S * SAMPLE_HZ))))
    judge = _Judge(spec.crush_limit_n, slip)
    with World(WorldConfig(timestep_s=TIMESTEP_S), seed=seed) as world:
        grasp = build_grasp(world, setup, spec=spec)
        world.run(SETTLE_S)
        filling = _Filling(control, start, full, FILL_RATE_KGPS)
        rec = record_trial(world, grasp, (full - start) / FILL_RATE_KGPS + HOLD_S, SAMPLE_HZ, controller=filling,
                           stop=judge)
    held = float(rec.arrays["mass"][-1]) if rec.n else start
    if judge.crushed:
        failure = "crush"
    elif rec.lost:
        failure = "drop"
    elif slip.run >= slip.samples:
        failure = "slip"
    else:
        failure = None
    return {"success": failure is None, "failure": failure, "weight_kg": round(full, 4), "held_kg": round(held, 4),
            "planned_stiffness_npm": [round(k, 2) for k in k0],
            "final_stiffness_npm": [round(float(k), 1) for k in (rec.arrays["K"][-1] if rec.n else k0)],
            "max_normal_force_n": round(judge.max_force_n, 3), "sim_s": round(rec.n / SAMPLE_HZ, 2)}


@dataclass
class _Filling:
    """``record_trial``'s controller: the mass grows from ``start_kg`` at ``rate_kgps`` up to
    ``full_kg`` (then stays), and the arm's controller (None: none) acts on the sample."""

    control: object
    start_kg: float
    full_kg: float
    rate_kgps: float

    def __call__(self, grasp, sample: dict) -> None:
        grasp.set_mass(min(self.full_kg, self.start_kg + self.rate_kgps * sample["t"]))
        if self.control is not None:
            self.control(grasp, sample)
