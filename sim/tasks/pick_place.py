"""One seeded pick-and-place (or shake) trial of the parallel gripper with a filled object.

The world is rebuilt for every trial. The object (:mod:`sim.objects.contents`) stands at the
world origin; the gripper starts at the grasp pose, open by ``open_margin_m`` on each side of
the object; then the route (:mod:`sim.tasks.routes`) moves the gripper while a controller,
called at every fingertip-sensor sample (70 Hz), commands the width and the force setting.
Every trial draws (from its seed) the sensor noise and a small perturbation of the grasp:
height and sideways offsets, object yaw and friction, and the perceived width's error. The
controller is told the grasp plan (:func:`grasp_plan`): the open width and the initial grip
force it should close to before the lift. By default the plan reads nothing the robot could
not know about an unseen object: the open width comes from the perceived width, the force is
a fixed start force that the controller corrects from its sensors. ``TrialConfig.oracle_plan``
is a comparison only (the plan of the first Table 4.1): the force from the object's true mass
and friction, the open width from its true width.

Outcomes come from the physics alone, in this order of precedence:

- ``crushed``: a fragile object (``crush_limit_n``) felt more than its limit as the normal
  force on one pad (the noise-free contact force averaged over one sensor period) while it was
  still held (before a drop);
- ``dropped``: during the carry (lift start → place start) the grasped point fell more than
  ``drop_distance_m`` below the tool centre point, or the object lost contact with both pads for
  ``contact_loss_s``;
- ``slipped``: the grasped point of the object (the one at the tool centre point when the
  lift starts) slid by more than ``slip_threshold_m`` in the gripper frame, or the object
  rotated in the gripper by more than ``slip_threshold_rad`` (largest values during the carry);
- ``success`` otherwise.

A dropped object leaves the experiment: from the drop on, it no longer collides with the
gripper, so the route's placing motion cannot land the pads on the fallen object and read its
force as a crush (docs/reactive.md).
The trial still runs to the end of the route (the controller's cost counts those samples).
The time of the first failure of each kind is kept (``drop_time_s``, ``slip_time_s``,
``crush_time_s``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Generator, Protocol

import numpy as np

from graspchain.config import require
from sim.ft_sensor import FingertipSensors, FTSensorConfig
from sim.hands.parallel import ParallelGripper, ParallelGripperConfig
from sim.objects.contents import FilledSpec
from sim.tasks.routes import Route
from sim.world import World, WorldConfig

OUTCOMES = ("success", "slipped", "dropped", "crushed")
START_FORCE_N = 5.0
"""The default start force per pad (N): the same for every object (docs/reactive.md)."""
WIDTH_ERROR_M = 0.005
"""The default perception error of the width at the grasp (m, uniform in ±)."""


class GripController(Protocol):
    """What a trial drives: ``reset`` once, then ``step`` at every sensor sample."""

    def reset(self, width_m: float, plan_force_n: float) -> None:
        """Called before the first sample with the gripper's open width (m) and the grasp plan's
        initial grip force (N)."""

    def step(self, t: float, wrenches: np.ndarray, width_m: float) -> tuple[float, float]:
        """Sample at time ``t`` (s): ``wrenches`` (2, 6) left/right pad [F (N), T (N m)] in the pad
        frames, measured ``width_m``; return the commanded ``(width_m, force_n)``."""


@dataclass(frozen=True)
class TrialConfig:
    """Physics and outcome thresholds of a trial (SI units).

    The grasp plan (:func:`grasp_plan`): ``start_force_n`` (N per pad) is the start force, the
    same for every object, that the controller corrects from its sensors (5 N, chosen on the
    train members of ``reactive-v1`` and on the seed's four objects on the training route,
    docs/reactive.md). The open width is the width the
    robot perceives at the grasp height plus ``open_margin_m`` on each side; the perceived width
    is the container's width plus a perception error drawn uniformly in ``±width_error_m``.
    ``oracle_plan`` (comparison only, never a method): the plan reads the simulator's truth, the
    force of :func:`oracle_plan_force` (``plan_margin`` is its margin) and the true width
    without perception error.
    """

    timestep_s: float = 1.0 / 280.0
    solver_iterations: int = 100
    open_margin_m: float = 0.01
    settle_s: float = 0.2
    grasp_height_jitter_m: float = 0.004
    grasp_side_jitter_m: float = 0.003
    yaw_jitter_rad: float = 0.05
    friction_jitter: float = 0.1
    slip_threshold_m: float = 0.01
    slip_threshold_rad: float = 0.26
    drop_distance_m: float = 0.04
    contact_loss_s: float = 0.25
    plan_margin: float = 1.15
    start_force_n: float = START_FORCE_N
    width_error_m: float = WIDTH_ERROR_M
    oracle_plan: bool = False
    gripper: ParallelGripperConfig = ParallelGripperConfig()
    sensor: FTSensorConfig = FTSensorConfig()

    def __post_init__(self) -> None:
        require(0 < self.timestep_s <= 1 / 240, "timestep_s", "a timestep of at most 1/240 s", self.timestep_s)
        require(self.solver_iterations >= 10, "solver_iterations", "at least 10", self.solver_iterations)
        require(self.open_margin_m > 0, "open_margin_m", "a positive margin in m", self.open_margin_m)
        require(self.slip_threshold_m > 0, "slip_threshold_m", "a positive distance in m", self.slip_threshold_m)
        require(self.drop_distance_m > self.slip_threshold_m, "drop_distance_m",
                "a distance above slip_threshold_m", self.drop_distance_m)
        require(self.plan_margin > 0, "plan_margin", "a positive factor", self.plan_margin)
        require(self.start_force_n > 0, "start_force_n", "a positive force in N", self.start_force_n)
        require(0 <= self.width_error_m < self.open_margin_m, "width_error_m",
                "a perception error in [0, open_margin_m) m", self.width_error_m)


@dataclass
class TrialResult:
    """Outcome and traces of one trial. ``trace`` holds arrays per sensor sample: ``t`` (s),
    ``wrench`` (n, 2, 6), ``width_cmd`` and ``width`` (m), ``force_set`` (N), ``normal_true``
    (n, 2) noise-free pad normal forces (N), ``slip_m``, ``slip_rad`` (object displacement in
    the gripper), ``contents`` (n, 3) offset of the moving contents (m), ``phase`` (str)."""

    outcome: str
    object: str
    route: str
    seed: int
    max_normal_n: float
    max_slip_m: float
    max_slip_rad: float
    drop_time_s: float | None
    sim_s: float
    wall_s: float
    trace: dict = field(default_factory=dict)
    slip_time_s: float | None = None
    crush_time_s: float | None = None

    @property
    def failure_time_s(self) -> float | None:
        """When the trial first failed in the way its outcome names (s; ``None`` on success)."""
        return {"dropped": self.drop_time_s, "slipped": self.slip_time_s,
                "crushed": self.crush_time_s}.get(self.outcome)

    def summary(self) -> dict:
        return {"outcome": self.outcome, "object": self.object, "route": self.route, "seed": self.seed,
                "max_normal_n": round(self.max_normal_n, 3), "max_slip_m": round(self.max_slip_m, 5),
                "max_slip_rad": round(self.max_slip_rad, 4),
                "drop_time_s": None if self.drop_time_s is None else round(self.drop_time_s, 3),
                "failure_time_s": None if self.failure_time_s is None else round(self.failure_time_s, 3),
                "sim_s": round(self.sim_s, 3), "wall_s": round(self.wall_s, 3)}


def oracle_plan_force(spec: FilledSpec, config: TrialConfig = TrialConfig()) -> float:
    """ORACLE, for comparison only (it reads the object's true mass and friction, which a robot
    facing an unseen object does not know): ``plan_margin`` times the least force per pad (N)
    that holds the object still, ``m g / (2 mu)`` with ``mu`` the product of the pad's and the
    object's nominal friction. It holds the object at rest, not through the route's
    accelerations: without reactive control the grasp usually fails (seed 000, 4.1)."""
    mu = config.gripper.pad_friction * spec.lateral_friction
    return config.plan_margin * spec.total_mass_kg * WorldConfig().gravity_mps2 / (2 * mu)


def grasp_plan(spec: FilledSpec, rng: np.random.Generator, config: TrialConfig = TrialConfig()) -> tuple[float, float]:
    """``(perceived width at the grasp (m), start force per pad (N))``. By default the width is
    the container's width plus a perception error drawn from ``rng`` in ``±width_error_m`` and
    the force is ``config.start_force_n``: neither reads the object's mass or friction. With
    ``config.oracle_plan`` (comparison only) the true width and :func:`oracle_plan_force`."""
    if config.oracle_plan:
        return spec.grasp_width_m, oracle_plan_force(spec, config)
    width = spec.grasp_width_m
    if config.width_error_m > 0:  # drawn only then: a trial without the error keeps its random stream
        width += rng.uniform(-1, 1) * config.width_error_m
    return width, config.start_force_n


def plan_description(config: TrialConfig = TrialConfig()) -> dict:
    """The grasp plan of ``config`` as JSON (recorded in training logs and evaluations)."""
    if config.oracle_plan:
        return dict(ORACLE_PLAN)
    return {"start_force_n": config.start_force_n, "width_error_m": config.width_error_m}


ORACLE_PLAN = {"oracle": "true mass, friction and width"}
""":func:`plan_description` of the oracle plan; also the plan of training logs written before the
plan was recorded (they ran it)."""


def _relative_pose(bullet, tcp, obj):
    inv_pos, inv_orn = bullet.invertTransform(tcp[0].tolist(), tcp[1].tolist())
    return bullet.multiplyTransforms(inv_pos, inv_orn, obj[0].tolist(), obj[1].tolist())


def _ignore_collisions(bullet, body_a: int, body_b: int) -> None:
    """No more contacts between any link of ``body_a`` and any link of ``body_b``."""
    for la in range(-1, bullet.getNumJoints(body_a)):
        for lb in range(-1, bullet.getNumJoints(body_b)):
            bullet.setCollisionFilterPair(body_a, body_b, la, lb, 0)


def run_trial(spec: FilledSpec, route: Route, controller: GripController, seed: int = 0,
              config: TrialConfig = TrialConfig()) -> TrialResult:
    """Run ``route`` with ``spec`` under ``controller``; see the module docstring."""
    steps = trial_steps(spec, route, seed, config)
    try:
        controller.reset(*next(steps))
        sample = next(steps)
        while True:
            sample = steps.send(controller.step(*sample))
    except StopIteration as done:
        return done.value
    finally:
        steps.close()  # a controller that raised leaves the generator suspended: close its world


def trial_steps(spec: FilledSpec, route: Route, seed: int = 0,
                config: TrialConfig = TrialConfig()) -> Generator[tuple, tuple[float, float], TrialResult]:
    """The trial of :func:`run_trial` turned inside out, for a caller that issues the commands
    itself (a gymnasium environment): the generator first yields ``(width_m, plan_force_n)``
    (what :meth:`GripController.reset` gets; resume it with ``next``), then at every sensor
    sample ``(t, wrenches, width_m)`` (the arguments of :meth:`GripController.step`), to be
    resumed with ``send((width_m, force_n))``; after the route's last sample it returns the
    :class:`TrialResult` (``StopIteration.value``). Closing the generator early closes the world."""
    t_wall = time.perf_counter()
    rng = np.random.default_rng(seed)
    dz = rng.uniform(-1, 1) * config.grasp_height_jitter_m
    dx = rng.uniform(-1, 1) * config.grasp_side_jitter_m
    yaw = rng.uniform(-1, 1) * config.yaw_jitter_rad
    mu = spec.lateral_friction * (1 + rng.uniform(-1, 1) * config.friction_jitter)
    world = World(WorldConfig(timestep_s=config.timestep_s, solver_iterations=config.solver_iterations), seed=seed)
    try:
        b = world.bullet
        obj = spec.spawn(world, [0.0, 0.0, 0.0], yaw=yaw)
        b.changeDynamics(obj.body, -1, lateralFriction=mu)
        world.run(config.settle_s)
        grasp = np.array([dx, 0.0, spec.grasp_height_m + dz])
        perceived_w, force_n = grasp_plan(spec, rng, config)
        open_w = min(perceived_w + 2 * config.open_margin_m, config.gripper.max_width_m)
        gripper = ParallelGripper(world, config.gripper, grasp, width_m=open_w)
        sensors = FingertipSensors(gripper, config.sensor, seed=rng, other=obj.body)
        yield gripper.width(), force_n
        n_steps = int(round(route.duration_s / config.timestep_s))
        carry = (route.phase_start("lift"), route.phase_start("place"))
        ref_rel = None
        rows: dict[str, list] = {k: [] for k in ("t", "wrench", "width_cmd", "width", "force_set", "normal_true",
                                                 "slip_m", "slip_rad", "contents", "phase")}
        max_normal = 0.0
        max_slip_m = 0.0
        max_slip_rad = 0.0
        dropped_at = slipped_at = crushed_at = None
        lost_since = None
        limit = spec.crush_limit_n
        for k in range(n_steps):
            t = (k + 1) * config.timestep_s
            pos, orn = route.pose(k * config.timestep_s, grasp, b)
            gripper.set_pose(pos, orn)
            world.step()
            sensors.accumulate(config.timestep_s)
            if not sensors.due():
                continue
            sample = sensors.read()
            normal = -sensors.last_true[:, 2]
            width = gripper.width()
            cmd_w, cmd_f = yield t, sample, width
            gripper.command_width(cmd_w)
            gripper.set_force(cmd_f)
            if dropped_at is None:
                max_normal = max(max_normal, float(normal.max()))
                if limit is not None and crushed_at is None and normal.max() > limit:
                    crushed_at = t
            tcp = gripper.tcp_pose()
            rel_pos, rel_orn = _relative_pose(b, tcp, obj.pose())
            rel_pos = np.asarray(rel_pos)
            if ref_rel is None and t >= carry[0]:
                # the point of the object that lay at the TCP, in the object's frame
                grip_point = b.invertTransform(rel_pos.tolist(), rel_orn)[0]
                ref_rel = (rel_pos, rel_orn, grip_point)
            slip_m = slip_rad = 0.0
            if ref_rel is not None:
                moved = b.multiplyTransforms(rel_pos.tolist(), rel_orn, ref_rel[2], [0, 0, 0, 1])[0]
                slip_m = float(np.linalg.norm(moved))  # how far the grasped point slid from the TCP
                d = b.getDifferenceQuaternion(ref_rel[1], rel_orn)
                slip_rad = float(2 * np.arccos(min(1.0, abs(d[3]))))
                if carry[0] <= t < carry[1] and dropped_at is None:
                    max_slip_m = max(max_slip_m, slip_m)
                    max_slip_rad = max(max_slip_rad, slip_rad)
                    if slipped_at is None and (slip_m > config.slip_threshold_m
                                               or slip_rad > config.slip_threshold_rad):
                        slipped_at = t
                    fell = -moved[2]  # gripper z points up from the pads: a fall lowers the grasped point
                    lost = normal.max() < 0.05
                    lost_since = (lost_since if lost_since is not None else t) if lost else None
                    if fell > config.drop_distance_m or (
                            lost_since is not None and t - lost_since >= config.contact_loss_s):
                        dropped_at = t
                        _ignore_collisions(b, gripper.body, obj.body)
            rows["t"].append(t)
            rows["wrench"].append(sample)
            rows["width_cmd"].append(cmd_w)
            rows["width"].append(width)
            rows["force_set"].append(gripper.force_setting)
            rows["normal_true"].append(normal)
            rows["slip_m"].append(slip_m)
            rows["slip_rad"].append(slip_rad)
            rows["contents"].append(obj.contents_offset())
            rows["phase"].append(route.phase(t))
        world.check_physics([obj.body, gripper.body])
    finally:
        world.close()
    if crushed_at is not None:
        outcome = "crushed"
    elif dropped_at is not None:
        outcome = "dropped"
    elif slipped_at is not None:
        outcome = "slipped"
    else:
        outcome = "success"
    trace = {k: np.asarray(v) for k, v in rows.items()}
    return TrialResult(outcome=outcome, object=spec.name, route=route.name, seed=int(seed),
                       max_normal_n=max_normal, max_slip_m=max_slip_m, max_slip_rad=max_slip_rad,
                       drop_time_s=dropped_at, sim_s=route.duration_s, wall_s=time.perf_counter() - t_wall,
                       trace=trace, slip_time_s=slipped_at, crush_time_s=crushed_at)
