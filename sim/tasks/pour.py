"""The pouring task of seed 001 (its Fig. 1) with the Hey-5-like hand and a squeezable bottle.

Given a *grasp target* (where the bottle is and its radius and grasp height, as perceived; the
task never reads the simulator's ground truth to place the hand) and grasp parameters
``theta = (thumb, index, mrl, height offset)``, a trial runs the stages

1. pre-shape and position: the hand opens (thumb opposed by construction), waits
   ``approach_m`` behind the grasp point (robot side, -y) and moves in until the palm is
   ``palm_clearance_m`` from the perceived wall, the index plane at the grasp height plus the
   offset;
2. grasp: actuators close to theta and the grasp settles;
3. lift: the hand rises ``lift_m``;
4. 45 deg tilt: the wrist turns 45 deg about the palm's x axis (the forearm axis) through the
   grasp point, the bottle's top tipping away from the palm (pouring);
5. 100 deg tilt: on to 100 deg;
6. place: back upright, down to the grasp height, open the hand, move away.

The outcome is read from the bottle's pose during the task (the analogue of the seed's ArUco
marker ring): after the grasp settles, the bottle pose in the palm frame is the reference.
While held, a stage fails when the bottle has moved in the hand by more than ``slip_limit_m``
or turned in the hand by more than ``inhand_tilt_limit_deg`` (it slipped, dropped or tilted
in the hand), or when the wall is dented beyond the preset's squirt deflection (liquid would
squirt: squeezed too tight). Before the lift the bottle must still stand (axis within
``knocked_limit_deg`` of vertical). The place succeeds when, after the hand has moved away and
``settle_s`` has passed, the bottle stands on the table (base below ``placed_height_m``) upright
(axis within ``upright_limit_deg``). A physics blow-up (``World.check_physics``) ends the
trial as a failure with reason ``physics``.

Penalty (seed 001): +100 for a failure before or at the lift, -100 lifted, -150 45 deg tilt
held, -200 100 deg tilt held, -300 placed upright.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

import numpy as np

from graspchain.config import require
from graspchain.errors import SimulationError
from sim.hands.hey5 import ACTUATOR_MAX, HandConfig, Hey5Hand
from sim import quaternion
from sim.objects.squeezable import PlacedSqueezable, SqueezableBottle
from sim.world import World, WorldConfig

STAGES = ("grasp", "lift", "tilt45", "tilt100", "place")
PENALTY = {"none": 100.0, "grasp": 100.0, "lift": -100.0, "tilt45": -150.0, "tilt100": -200.0, "place": -300.0}
SUCCESS_PENALTY = PENALTY["place"]


@dataclass(frozen=True)
class GraspTarget:
    """Perceived bottle: base centre ``base_position_m`` (world, m, on the table), grasp height
    above the base (m) and the radius there (m)."""

    base_position_m: tuple[float, float, float]
    grasp_height_m: float
    radius_m: float

    def __post_init__(self) -> None:
        require(len(self.base_position_m) == 3 and all(np.isfinite(self.base_position_m)), "base_position_m",
                "three finite coordinates in m", self.base_position_m)
        require(0.01 <= self.grasp_height_m <= 0.4, "grasp_height_m", "a height in [0.01, 0.4] m",
                self.grasp_height_m)
        require(0.01 <= self.radius_m <= 0.08, "radius_m", "a radius in [0.01, 0.08] m", self.radius_m)


@dataclass(frozen=True)
class GraspParams:
    """theta: actuator targets (rad; Table 1 ranges) and the grasp-height offset (m)."""

    thumb_rad: float
    index_rad: float
    mrl_rad: float
    height_offset_m: float = 0.0

    def __post_init__(self) -> None:
        for name, key in (("thumb_rad", "thumb"), ("index_rad", "index"), ("mrl_rad", "mrl")):
            v = getattr(self, name)
            require(0 <= v <= ACTUATOR_MAX[key] + 1e-9, name, f"an angle in [0, {ACTUATOR_MAX[key]}] rad", v)
        require(abs(self.height_offset_m) <= 0.05, "height_offset_m", "an offset in [-0.05, 0.05] m",
                self.height_offset_m)

    @classmethod
    def from_array(cls, x) -> "GraspParams":
        x = np.asarray(x, dtype=float).ravel()
        require(x.size == 4, "theta", "4 values (thumb, index, mrl rad, height offset m)", x.size)
        return cls(*(float(v) for v in x))

    def to_array(self) -> np.ndarray:
        return np.array([self.thumb_rad, self.index_rad, self.mrl_rad, self.height_offset_m])


@dataclass(frozen=True)
class PourConfig:
    """Task timing (s), motions (m, deg) and outcome thresholds."""

    world: WorldConfig = WorldConfig(solver_iterations=60)
    hand: HandConfig = HandConfig()
    table_margin_m: float = 0.010
    palm_clearance_m: float = 0.003
    approach_m: float = 0.05
    approach_s: float = 0.35
    close_settle_s: float = 0.35
    lift_m: float = 0.10
    lift_s: float = 0.6
    tilt1_deg: float = 45.0
    tilt2_deg: float = 100.0
    tilt_s: float = 0.6
    hold_s: float = 0.4
    return_s: float = 0.8
    place_clearance_m: float = 0.002
    release_s: float = 0.8
    away_m: float = 0.06
    away_s: float = 0.35
    settle_s: float = 0.5
    check_every: int = 8
    slip_limit_m: float = 0.035
    inhand_tilt_limit_deg: float = 35.0
    knocked_limit_deg: float = 20.0
    upright_limit_deg: float = 12.0
    placed_height_m: float = 0.01

    def __post_init__(self) -> None:
        for name in ("approach_s", "close_settle_s", "lift_s", "tilt_s", "hold_s", "return_s", "release_s",
                     "away_s", "settle_s"):
            require(getattr(self, name) > 0, name, "a positive duration in s", getattr(self, name))
        require(self.check_every >= 1, "check_every", "a positive step count", self.check_every)
        require(0 < self.tilt1_deg < self.tilt2_deg <= 135, "tilt1_deg/tilt2_deg",
                "0 < tilt1 < tilt2 <= 135 deg", (self.tilt1_deg, self.tilt2_deg))

    def replace(self, **changes) -> "PourConfig":
        return dataclasses.replace(self, **changes)


@dataclass
class TrialResult:
    """Outcome of one trial: ``stage`` is the most advanced stage held (``"none"`` if the grasp
    already failed), ``failure`` the reason the next stage failed (``None`` after a full task)."""

    penalty: float
    stage: str
    failure: str | None
    details: dict = field(default_factory=dict)

    @property
    def success(self) -> bool:
        return self.stage == "place"

    def to_dict(self) -> dict:
        return {"penalty": self.penalty, "stage": self.stage, "failure": self.failure, "success": self.success,
                **self.details}


class _Failed(Exception):
    def __init__(self, reason: str):
        super().__init__(reason)
        self.reason = reason


class OutcomeMonitor:
    """The marker-ring analogue: judges the task from bottle poses (and the wall's dent).

    Feed it the bottle's pose at the grasp point in the palm frame (``pos`` m, ``quat`` xyzw),
    the bottle base height above the table (m), its axis tilt from vertical (deg) and the
    largest wall dent so far (m); it raises the failure of the running stage (an exception
    caught by :class:`PourTrial`) and tracks the most advanced stage held and the penalty.
    """

    def __init__(self, config: "PourConfig", squirt_deflection_m: float):
        self.config = config
        self.squirt_m = float(squirt_deflection_m)
        self.stage = "none"
        self.failure: str | None = None
        self.ref: tuple[np.ndarray, np.ndarray] | None = None
        self.max_slip_m = 0.0
        self.max_inhand_tilt_deg = 0.0

    @property
    def penalty(self) -> float:
        return PENALTY[self.stage]

    def advance(self, stage: str) -> None:
        """The stage ``stage`` was held (stages are passed in the order of :data:`STAGES`)."""
        if STAGES.index(stage) != (STAGES.index(self.stage) + 1 if self.stage != "none" else 0):
            raise ValueError(f"stage {stage!r} cannot follow {self.stage!r}")
        self.stage = stage

    def fail(self, reason: str) -> None:
        raise _Failed(reason)

    def squeeze(self, max_deflection_m: float) -> None:
        if max_deflection_m > self.squirt_m:
            self.fail("squirt")

    def standing(self, tilt_deg: float) -> None:
        """Before the lift: the bottle must not have been knocked over by the approach or grasp."""
        if tilt_deg > self.config.knocked_limit_deg:
            self.fail("knocked_over")

    def grasped(self, pos, quat) -> None:
        """The grasp settled: the pose in the palm becomes the reference; stage ``grasp``."""
        self.ref = (np.asarray(pos, float), np.asarray(quat, float))
        self.advance("grasp")

    def held(self, pos, quat, base_height_m: float) -> None:
        """While carried: slip and in-hand rotation relative to the reference."""
        slip = float(np.linalg.norm(np.asarray(pos, float) - self.ref[0]))
        tilt = quaternion.angle_deg(quaternion.relative(self.ref[1], np.asarray(quat, float)))
        self.max_slip_m = max(self.max_slip_m, slip)
        self.max_inhand_tilt_deg = max(self.max_inhand_tilt_deg, tilt)
        if slip > self.config.slip_limit_m:
            self.fail("dropped" if base_height_m < 0.02 else "slipped")
        if tilt > self.config.inhand_tilt_limit_deg:
            self.fail("tilted_in_hand")

    def lifted(self, base_height_m: float) -> None:
        if base_height_m < self.config.lift_m / 2:
            self.fail("not_lifted")
        self.advance("lift")

    def placed(self, base_height_m: float, tilt_deg: float) -> None:
        if tilt_deg > self.config.upright_limit_deg:
            self.fail("fell_at_place")
        if base_height_m > self.config.placed_height_m:
            self.fail("not_placed")
        self.advance("place")


def _tilt_quat(deg: float) -> list[float]:
    """Rotation by ``deg`` about -x (palm frame = world in the grasp pose): bottle top -> +y."""
    return quaternion.about_axis(0, -np.radians(deg))


class PourTrial:
    """One trial in ``world`` (reset by the constructor) with bottle ``bottle`` standing at
    ``true_position`` (world, m; where the physics puts it, never read by the controller)."""

    def __init__(self, world: World, bottle: SqueezableBottle, true_position, target: GraspTarget,
                 theta: GraspParams, config: PourConfig = PourConfig(), yaw: float = 0.0, seed: int = 0):
        self.world, self.config, self.target, self.theta = world, config, target, theta
        world.reset(seed)
        self.b = world.bullet
        self.bottle: PlacedSqueezable = bottle.build(self.b, [true_position[0], true_position[1], 0.0005], yaw,
                                                     visual=False)
        world.add_step_hook(self.bottle.update)
        base = np.asarray(target.base_position_m, float)
        # the hand never aims so low that the palm would hit the table (perceived table height)
        lowest = config.hand.index_above_palm_bottom_m() + config.table_margin_m
        index_z = base[2] + max(target.grasp_height_m + theta.height_offset_m, lowest)
        # grasp point: the perceived bottle axis at the index height; palm frame = world axes
        self.pivot = np.array([base[0], base[1], index_z])
        self.grasp_z = index_z - base[2]
        self.grasp_palm = config.hand.palm_position_for(self.pivot, target.radius_m, config.palm_clearance_m)
        start = self.grasp_palm - [0.0, config.approach_m, 0.0]
        self.hand = Hey5Hand(self.b, config.hand, start, [0, 0, 0, 1], rng=np.random.default_rng([seed, 7]),
                             dt=world.dt)
        self.hand.move_to(start, [0, 0, 0, 1])
        world.add_step_hook(self.hand.update)
        self.monitor = OutcomeMonitor(config, bottle.wall.squirt_deflection_m)
        self.physics_error: str | None = None
        self._steps = 0

    # -- observation ---------------------------------------------------------------------------
    def bottle_in_palm(self):
        """Pose (position, quaternion) in the palm frame of the bottle frame moved up to the
        grasp point (the height the hand aimed at): slip is measured where the hand holds."""
        pos, orn = self.bottle.pose()
        pos, orn = self.b.multiplyTransforms(pos.tolist(), orn.tolist(), [0.0, 0.0, self.grasp_z], [0, 0, 0, 1])
        ppos, porn = self.hand.palm_pose()
        inv_p, inv_o = self.b.invertTransform(ppos.tolist(), porn.tolist())
        return self.b.multiplyTransforms(inv_p, inv_o, pos, orn)

    def bottle_tilt_deg(self) -> float:
        _, orn = self.bottle.pose()
        z = np.asarray(self.b.getMatrixFromQuaternion(orn.tolist())).reshape(3, 3)[:, 2]
        return float(np.degrees(np.arccos(np.clip(z[2], -1, 1))))

    def _check(self, held: bool) -> None:
        self.world.check_physics([self.bottle.body, self.hand.body])
        self.monitor.squeeze(self.bottle.max_dent_m)
        if held:
            pos, orn = self.bottle_in_palm()
            self.monitor.held(pos, orn, float(self.bottle.pose()[0][2]))

    def _run(self, seconds: float, held: bool, motion=None) -> None:
        n = max(1, int(round(seconds / self.world.dt)))
        for i in range(n):
            if motion is not None:
                motion((i + 1) / n)
            self.world.step()
            self._steps += 1
            if self._steps % self.config.check_every == 0 or i == n - 1:
                self._check(held)

    def _move(self, seconds: float, p0, p1, q0_deg: float, q1_deg: float, held: bool) -> None:
        p0, p1 = np.asarray(p0, float), np.asarray(p1, float)

        def motion(s: float) -> None:
            s = 0.5 - 0.5 * np.cos(np.pi * s)  # smooth start and stop
            deg = q0_deg + (q1_deg - q0_deg) * s
            self.hand.move_to(p0 + (p1 - p0) * s, _tilt_quat(deg))

        self._run(seconds, held, motion)

    def _tilted_palm(self, lifted: np.ndarray, deg: float) -> np.ndarray:
        """Palm position after turning by ``deg`` about the pivot (lifted with the hand)."""
        pivot = self.pivot + (lifted - self.grasp_palm)
        R = np.asarray(self.b.getMatrixFromQuaternion(_tilt_quat(deg))).reshape(3, 3)
        return pivot + R @ (lifted - pivot)

    # -- the task ------------------------------------------------------------------------------
    def run(self) -> TrialResult:
        c, th, mon = self.config, self.theta, self.monitor
        t0 = time.perf_counter()
        try:
            start = self.hand.commanded[0].copy()
            self._move(c.approach_s, start, self.grasp_palm, 0, 0, held=False)
            self.hand.set_targets(th.thumb_rad, th.index_rad, th.mrl_rad)
            close_s = max(th.thumb_rad, th.index_rad, th.mrl_rad) / c.hand.actuator_speed
            self._run(close_s + c.close_settle_s, held=False)
            mon.standing(self.bottle_tilt_deg())
            mon.grasped(*self.bottle_in_palm())
            lifted = self.grasp_palm + [0.0, 0.0, c.lift_m]
            self._move(c.lift_s, self.grasp_palm, lifted, 0, 0, held=True)
            self._run(c.hold_s / 2, held=True)
            mon.lifted(float(self.bottle.pose()[0][2]))
            p45 = self._tilted_palm(lifted, c.tilt1_deg)
            self._move(c.tilt_s, lifted, p45, 0, c.tilt1_deg, held=True)
            self._run(c.hold_s, held=True)
            mon.advance("tilt45")
            p100 = self._tilted_palm(lifted, c.tilt2_deg)
            self._move(c.tilt_s, p45, p100, c.tilt1_deg, c.tilt2_deg, held=True)
            self._run(c.hold_s, held=True)
            mon.advance("tilt100")
            self._move(c.return_s, p100, lifted, c.tilt2_deg, 0, held=True)
            down = self.grasp_palm + [0.0, 0.0, c.place_clearance_m]
            self._move(c.lift_s, lifted, down, 0, 0, held=False)
            self.hand.set_targets(0.0, 0.0, 0.0)
            self._run(c.release_s, held=False)
            away = down - [0.0, c.away_m, 0.0]
            self._move(c.away_s, down, away, 0, 0, held=False)
            self._run(c.settle_s, held=False)
            mon.placed(float(self.bottle.pose()[0][2]), self.bottle_tilt_deg())
        except _Failed as exc:
            mon.failure = exc.reason
        except SimulationError as exc:
            mon.failure = "physics"
            self.physics_error = str(exc)
        details = {
            "max_deflection_m": round(self.bottle.max_deflection_m, 6),
            "max_dent_m": round(self.bottle.max_dent_m, 6),
            "max_slip_m": round(mon.max_slip_m, 6),
            "max_inhand_tilt_deg": round(mon.max_inhand_tilt_deg, 3),
            "sim_time_s": round(self._steps * self.world.dt, 4),
            "wall_time_s": round(time.perf_counter() - t0, 4),
        }
        if self.physics_error is not None:
            details["physics_error"] = self.physics_error
        return TrialResult(mon.penalty, mon.stage, mon.failure, details)


def run_trial(bottle: SqueezableBottle, true_position, target: GraspTarget, theta: GraspParams,
              config: PourConfig = PourConfig(), yaw: float = 0.0, seed: int = 0) -> TrialResult:
    """Run one pour trial in a fresh world (closed afterwards); deterministic for ``seed``."""
    with World(config.world, seed=seed) as world:
        return PourTrial(world, bottle, true_position, target, theta, config, yaw, seed).run()
