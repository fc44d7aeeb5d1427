"""The seed's Table II protocol: the largest weight a grasp supports, with and without adaptation.

For each run the grasp is set up as in data collection for the object's lightest Table I weight
(the same distributions of finger heights, spread and squeeze, drawn from
``default_rng([seed, crc32(object), run])``), with the initial stiffness ``margin × K_min`` of
that configuration found in physics. Weight is then added at ``rate_kgps`` (pepper poured in)
until a *steady slip*: the object's slip speed relative to the fingertips stays above
``slip_speed_mps`` for ``steady_slip_s``, or the grasp is lost (see
:class:`sim.tasks.impedance_grasp.SlipMonitor`). The supported weight is the mass when that
slip began. Runs are capped at ``max_mass_factor`` × the heaviest Table I weight. With
adaptation, :class:`grasping.stability.adaptation.GraspAdaptation` acts on every 100 Hz sample.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass

import numpy as np

from graspchain.config import require
from grasping.stability.adaptation import AdaptationSettings, GraspAdaptation
from grasping.stability.trial import minimal_stable_stiffness, record_trial
from sim.hands.impedance import Preshape
from sim.tasks.impedance_grasp import GraspSetup, build_grasp
from sim.objects import get


@dataclass(frozen=True)
class WeightTestConfig:
    """Protocol constants (SI units); the grasp distributions match ``datasets/tactile.toml``."""

    rate_kgps: float = 0.005
    settle_s: float = 0.5
    max_mass_factor: float = 3.0
    steady_slip_s: float = 0.3
    slip_speed_mps: float = 0.002
    margin: float = 1.15
    height_jitter_m: float = 0.010
    spread_m: tuple[float, float] = (0.018, 0.026)
    squeeze_m: tuple[float, float] = (0.005, 0.011)
    stiffness_search_npm: tuple[float, float] = (2.0, 300.0)
    search_iterations: int = 6
    search_hold_s: float = 1.0
    sample_hz: float = 100.0
    seed: int = 0

    def __post_init__(self) -> None:
        require(self.rate_kgps > 0, "rate_kgps", "a positive rate in kg/s", self.rate_kgps)
        require(self.settle_s >= 0, "settle_s", "a non-negative duration in s", self.settle_s)
        require(self.max_mass_factor > 1, "max_mass_factor", "a ratio above 1", self.max_mass_factor)
        require(self.steady_slip_s > 0, "steady_slip_s", "a positive duration in s", self.steady_slip_s)
        require(self.slip_speed_mps > 0, "slip_speed_mps", "a positive speed in m/s", self.slip_speed_mps)
        require(self.margin >= 1, "margin", "a ratio >= 1", self.margin)


@dataclass
class SteadySlip:
    """Stop rule of a loading run (``record_trial``'s ``stop``): the object's slip speed stays
    above ``speed_mps`` for ``samples`` consecutive samples; ``onset_mass`` is the mass (kg)
    when that run of slipping samples began."""

    speed_mps: float
    samples: int
    run: int = 0
    onset_mass: float | None = None

    def __call__(self, sample: dict) -> bool:
        if sample["slip_speed"] > self.speed_mps:
            if self.run == 0:
                self.onset_mass = sample["mass"]
            self.run += 1
        else:
            self.run = 0
        return self.run >= self.samples

    def outcome(self, record, start_mass_kg: float, unbroken: str) -> tuple[str, float]:
        """``(how the run ended, the mass held in kg)``: ``"lost"``, ``"steady-slip"`` (held: the
        mass when the slip began) or ``unbroken`` (the run reached its end; held: the last mass)."""
        masses = record.arrays["mass"]
        last = float(masses[-1]) if masses.size else float(start_mass_kg)
        if record.lost:
            return "lost", float(self.onset_mass) if self.run else last
        if self.run >= self.samples:
            return "steady-slip", float(self.onset_mass)
        return unbroken, last


def run_setup(object_name: str, run: int, config: WeightTestConfig) -> tuple[GraspSetup, int]:
    """The grasp of ``run`` for ``object_name`` at its lightest weight (stiffness still unset)
    and the seed of its tactile noise."""
    rng = np.random.default_rng([config.seed, zlib.crc32(object_name.encode()), run])
    heights = tuple(float(h) for h in rng.uniform(-config.height_jitter_m, config.height_jitter_m, 3))
    preshape = Preshape(spread_m=float(rng.uniform(*config.spread_m)), heights_m=heights)
    squeeze = tuple(float(s) for s in rng.uniform(*config.squeeze_m, 3))
    sensor_seed = int(rng.integers(2**31))
    mass = float(get(object_name).seed_weights_kg[0])
    return GraspSetup(object_name, mass, (1.0, 1.0, 1.0), squeeze, preshape, sensor_seed=sensor_seed), sensor_seed


def weight_test(world, object_name: str, run: int, pipeline=None, config: WeightTestConfig = WeightTestConfig(),
                k_min: float | None = None, settings: AdaptationSettings = AdaptationSettings()) -> dict:
    """One run of the protocol; ``pipeline`` None runs without adaptation, else the controller
    :class:`grasping.stability.adaptation.GraspAdaptation` with ``settings``. The grasp settles for
    ``config.settle_s`` after the release before the weight is added (and before the controller
    starts). Returns the supported weight (kg), how the run ended, the adaptation counts and log,
    and the stiffness used."""
    setup, _ = run_setup(object_name, run, config)
    if k_min is None:
        k_min = minimal_stable_stiffness(world, setup, *config.stiffness_search_npm,
                                         iterations=config.search_iterations, hold_s=config.search_hold_s)
    k0 = config.margin * k_min
    setup = GraspSetup(setup.object_name, setup.mass_kg, (k0, k0, k0), setup.squeeze_m, setup.preshape,
                       sensor_seed=setup.sensor_seed)
    world.reset(seed=run)
    grasp = build_grasp(world, setup)
    world.run(config.settle_s)
    heaviest = float(max(get(object_name).seed_weights_kg))
    duration = (config.max_mass_factor * heaviest - setup.mass_kg) / config.rate_kgps
    adaptation = GraspAdaptation(pipeline, settings) if pipeline is not None else None
    slip = SteadySlip(config.slip_speed_mps, max(1, int(round(config.steady_slip_s * config.sample_hz))))
    record = record_trial(world, grasp, duration, config.sample_hz, controller=adaptation,
                          mass_rate_kgps=config.rate_kgps, stop=slip)
    ended, supported = slip.outcome(record, setup.mass_kg, unbroken="cap")
    return {"object": object_name, "run": run, "adaptation": pipeline is not None, "supported_kg": float(supported),
            "ended": ended, "k_min_npm": k_min, "initial_stiffness_npm": k0,
            "final_stiffness_npm": record.arrays["K"][-1].tolist() if record.n else [k0] * 3,
            "sim_s": float(record.arrays["t"][-1]) if record.n else 0.0, "wall_s": record.wall_s,
            "counts": adaptation.counts if adaptation else None, "log": adaptation.log if adaptation else None}


def _pipeline(model_path: str):
    from learning.stability_pipeline import StabilityPipeline

    return StabilityPipeline.load(model_path)


def _paired_run(pipeline, task: tuple) -> dict[str, dict]:
    from sim.world import World, WorldConfig

    object_name, run, config, variants = task
    world = World(WorldConfig(timestep_s=0.005))
    try:
        out = {"without": weight_test(world, object_name, run, None, config)}
        for name, settings in variants.items():
            out[name] = weight_test(world, object_name, run, pipeline, config, k_min=out["without"]["k_min_npm"],
                                    settings=settings)
    finally:
        world.close()
    return out


def paired_runs(object_name: str, runs: int, model_path: str, config: WeightTestConfig = WeightTestConfig(), *,
                variants: dict[str, AdaptationSettings] | None = None, workers: int = 1, backend: str = "local",
                address: str | None = None, on_run=None) -> dict[str, list[dict]]:
    """``runs`` runs of the protocol, each without and then with every controller of
    ``variants`` (default ``{"with": AdaptationSettings()}``; the same grasp and the same
    ``K_min``), on ``workers`` local processes or on Ray (:mod:`grasping.backends`); every run is
    independent and seeded, so the results do not depend on the backend.
    Returns ``{"without": [...], name: [...], ...}`` in run order."""
    from grasping.backends import imap_ordered

    variants = {"with": AdaptationSettings()} if variants is None else dict(variants)
    runs_out: dict[str, list[dict]] = {"without": [], **{name: [] for name in variants}}
    tasks = [(object_name, r, config, variants) for r in range(runs)]
    for (_, run, _, _), results in imap_ordered(_paired_run, tasks, workers=workers, backend=backend,
                                                address=address, init=_pipeline, init_args=(str(model_path),)):
        for name, result in results.items():
            runs_out[name].append(result)
        if on_run is not None:
            on_run(run)
    return runs_out


def summarise(name: str, runs: dict) -> dict:
    """Mean ± std (g) per condition, per-run values, adaptation mode counts, and the ratio to
    ``"without"``: ``ratio`` when the one other condition is ``"with"``, else ``ratios`` per condition."""
    out = {"object": name, "runs": len(runs["without"])}
    for cond, results in runs.items():
        grams = np.array([r["supported_kg"] * 1000.0 for r in results])
        counts = {}
        for r in results:
            for k, v in (r["counts"] or {}).items():
                counts[k] = counts.get(k, 0) + v
        out[cond] = {"mean_g": float(grams.mean()), "std_g": float(grams.std(ddof=1)) if grams.size > 1 else 0.0,
                     "per_run_g": [round(float(g), 2) for g in grams], "ended": [r["ended"] for r in results],
                     "mode_counts": counts or None, "wall_s": round(sum(r["wall_s"] for r in results), 2)}
    base = out["without"]["mean_g"]
    ratios = {c: (out[c]["mean_g"] / base if base > 0 else None) for c in runs if c != "without"}
    if "with" in ratios:
        out["ratio"] = ratios["with"]
    else:
        out["ratios"] = ratios
    return out
