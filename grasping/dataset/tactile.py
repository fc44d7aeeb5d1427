"""The ``tactile`` job: seed 002's grasp-stability data, one impedance-hand trial per item.

Items are ordered object by object, weight by weight (the preset's ``seed_weights_kg``, i.e.
Table I), and per weight ``trials_per_weight`` positive trials then ``negatives_per_weight``
negative ones. Item ``i`` draws everything from ``numpy.random.default_rng([seed, i])`` in a
world reset with seed ``i``, so its bytes depend only on the spec and ``i``.

A trial (see :mod:`grasping.stability.trial`):

1. the grasp configuration is varied: finger heights (± ``height_jitter_m``), the lateral
   spread of fingers 1 and 2 (``spread_m``) and the squeeze ``δ_i`` (``squeeze_m``) that sets
   the rest lengths ``L_i = d_i − δ_i``;
2. the minimal stable common stiffness ``K_min`` of that configuration and weight is found by
   bisection in physics; the initial stiffness is ``margin × K_min``;
3. positive trials ramp it to ``ramp_to`` × with ``stiffness_noise`` for ``duration_s`` at
   ``sample_hz``; negative trials, in turn, start from too low a stiffness
   (``low_stiffness`` × K_min), carry too much weight (``overweight`` × the mass, with the
   stiffness of the nominal mass), or are loaded gradually (``loading_rate_per_s`` of the
   nominal mass per second, pepper
   poured in, the stiffness held at its initial value) until they slip; all end when the grasp
   is lost.

Files of an item: ``trial.npz`` (arrays of :data:`grasping.stability.trial.SAMPLE_FIELDS`, one
row per sample, written byte-for-byte deterministically) and ``trial.json`` (the trial's
parameters and outcome, and under ``sensor`` the tactile model's constants,
:class:`sim.tactile.BioTacConfig`, so that readings of another sensor model are recognised).
Labels are physical (:func:`grasping.stability.trial.physical_labels`): 1 stable, 0 unstable
(lost within 0.5 s, or slipping with more than 3 mm of slip), 2 transient (a brief slip that
stops within 3 mm).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from graspchain.config import require
from graspchain.errors import InputError
from graspchain.io import dumps_json
from graspchain.npz import npz_bytes
from grasping.stability.trial import NEGATIVE_KINDS, TactileProtocol, protocol_trial
from sim.objects import get
from sim.world import World, WorldConfig

__all__ = ["TactileJob", "make_item", "make_context", "trial_plan", "NEGATIVE_KINDS"]

@dataclass(frozen=True)
class TactileJob:
    """Tactile grasp-stability trials (``datasets/tactile*.toml``); lengths m, stiffness N/m."""

    kind: str
    name: str
    seed: int = 0
    objects: tuple[str, ...] = ("cola-can", "food-box", "box", "cup")
    weight_indices: tuple[int, ...] = (0, 1, 2, 3, 4)
    trials_per_weight: int = 5
    negatives_per_weight: int = 2
    duration_s: float = 25.0
    sample_hz: float = 100.0
    timestep_s: float = 0.005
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
    split: str = "trials"

    def __post_init__(self) -> None:
        require(self.kind == "tactile", "kind", "'tactile'", self.kind)
        require(bool(self.name) and "/" not in self.name, "name", "a non-empty name without '/'", self.name)
        require(0 <= self.seed < 2**63, "seed", "a non-negative integer", self.seed)
        require(len(self.objects) > 0, "objects", "a non-empty list of object presets", self.objects)
        for name in self.objects:
            try:
                spec = get(name)
            except InputError:  # an unknown preset: reported as this field's value
                spec = None
            require(len(getattr(spec, "seed_weights_kg", ())) > 0, "objects",
                    "presets with seed_weights_kg (cola-can, food-box, box, cup)", name)
        require(len(self.weight_indices) > 0 and all(0 <= w < 5 for w in self.weight_indices), "weight_indices",
                "indices into Table I's five weights (0-4)", self.weight_indices)
        require(self.trials_per_weight >= 0 and self.negatives_per_weight >= 0
                and self.trials_per_weight + self.negatives_per_weight > 0, "trials_per_weight",
                "non-negative trial counts, at least one trial per weight", self.trials_per_weight)
        require(0 < self.duration_s <= 600, "duration_s", "a duration in (0, 600] s", self.duration_s)
        require(1 <= self.sample_hz <= 1000, "sample_hz", "a rate in [1, 1000] Hz", self.sample_hz)
        require(0 < self.timestep_s <= 0.01, "timestep_s", "a physics step in (0, 0.01] s", self.timestep_s)
        require(self.ramp_to >= 1, "ramp_to", "a ratio >= 1", self.ramp_to)
        require(0 <= self.stiffness_noise < 0.5, "stiffness_noise", "a fraction in [0, 0.5)", self.stiffness_noise)
        require(self.margin >= 1, "margin", "a ratio >= 1", self.margin)
        require(0 <= self.height_jitter_m <= 0.03, "height_jitter_m", "a jitter in [0, 0.03] m", self.height_jitter_m)
        for field, (lo, hi), top in (("spread_m", self.spread_m, 0.04), ("squeeze_m", self.squeeze_m, 0.03),
                                     ("low_stiffness", self.low_stiffness, 1.0), ("overweight", self.overweight, 10),
                                     ("stiffness_search_npm", self.stiffness_search_npm, 1e5)):
            require(0 < lo <= hi <= top, field, f"a range [lo, hi] with 0 < lo <= hi <= {top}", (lo, hi))
        require(self.overweight[0] > 1, "overweight", "a range of ratios above 1", self.overweight)
        require(0 < self.loading_rate_per_s <= 1, "loading_rate_per_s", "a share of the nominal mass per second in (0, 1]",
                self.loading_rate_per_s)
        require(1 <= self.search_iterations <= 20, "search_iterations", "an integer in [1, 20]",
                self.search_iterations)
        require(0 < self.search_hold_s <= 10, "search_hold_s", "a duration in (0, 10] s", self.search_hold_s)
        require(self.split.isidentifier(), "split", "a folder name such as 'trials'", self.split)

    @property
    def protocol(self) -> TactileProtocol:
        """The per-trial protocol these fields set (:class:`grasping.stability.trial.TactileProtocol`)."""
        return TactileProtocol(**{f.name: getattr(self, f.name) for f in fields(TactileProtocol)})

    @property
    def trials_per_object_weight(self) -> int:
        return self.trials_per_weight + self.negatives_per_weight

    @property
    def items(self) -> int:
        return len(self.objects) * len(self.weight_indices) * self.trials_per_object_weight


def trial_plan(spec: TactileJob, index: int) -> dict:
    """What item ``index`` is: object, weight index and mass, trial number, positive or negative
    (and which kind of negative)."""
    per = spec.trials_per_object_weight
    ow, trial = divmod(index, per)
    o, w = divmod(ow, len(spec.weight_indices))
    name = spec.objects[o]
    w_index = spec.weight_indices[w]
    mass = float(get(name).seed_weights_kg[w_index])
    positive = trial < spec.trials_per_weight
    negative_kind = None if positive else NEGATIVE_KINDS[(trial - spec.trials_per_weight) % len(NEGATIVE_KINDS)]
    return {"object": name, "weight_index": w_index, "nominal_mass_kg": mass, "trial": trial,
            "positive": positive, "negative_kind": negative_kind}


def make_context(spec: TactileJob) -> World:
    return World(WorldConfig(timestep_s=spec.timestep_s))


def make_item(spec: TactileJob, index: int, world: World) -> dict[str, bytes]:
    """Run trial ``index`` (see module doc) and return ``{"trial.npz": ..., "trial.json": ...}``."""
    plan = trial_plan(spec, index)
    rng = np.random.default_rng([spec.seed, index])
    record, outcome = protocol_trial(world, spec.protocol, rng, plan["object"], plan["nominal_mass_kg"],
                                     plan["negative_kind"], reset_seed=index)
    meta = {**plan, **outcome}
    return {"trial.npz": npz_bytes({k: record.arrays[k] for k in sorted(record.arrays)}), "trial.json": dumps_json(meta).encode()}
