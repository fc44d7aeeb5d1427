"""The thin-sheet workcell of seed 003: a sheet lying flat at the table edge, the soft gripper on
its XYZ stage above the edge, a back and a side IR camera, and the four motion primitives.

Geometry (world frame, metres): the table's −y edge is the line ``y = edge_y`` (−0.4 for the
default table), its top is ``z = 0``. A sheet lies flat with its long side along x and its near
long edge overhanging the edge by ``overhang_m`` (drawn per episode). The gripper's fingers close
along y: the open gripper stands with its left (straight, nailed) finger outside the table,
``left_face_offset_m`` beyond the edge, and its right (ratchet) finger over the sheet.

Motion primitives (eq. 4 of the seed: down, up, close, open), each with an operation amount in
metres: ``down``/``up`` move the stage by the amount, ``close``/``open`` change the commanded
finger width by the amount. A primitive runs until the stage and fingers have stopped (or a
timeout) and then settles; frames of the back camera are recorded at ``frame_rate_hz`` of
simulated time while it runs.

:meth:`SheetScene.sheet_state` reads the simulator's ground truth (pose, contacts). It exists for
the scripted expert that makes demonstrations and for scoring trials; learned controllers never
see it.

Timestep: 1/960 s. Measured (``bench/sheet.py``, press test): at 1/240 s a 0.3 mm sheet under a
50 g block sinks through the table (the contact solver's penetration recovery with a light body
under a heavy one) and even 3 mm sheets sink 1 mm under 200 g; at 1/960 s every thickness from
0.2 mm up stays on the table within 0.03 mm, so the business card keeps its true 0.3 mm collision
box.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from graspchain.config import require
from graspchain.errors import InputError
from sim.hands.soft_gripper import CAP, DISTAL, LEFT, PINCH, RIGHT, SoftGripper, SoftGripperConfig
from sim.ir_camera import IRCamera, IRModel
from sim.objects.base import base_pose
from sim.objects.primitives import SheetSpec
from sim.world import World, WorldConfig

MOTIONS = ("down", "up", "close", "open")
STOP_CHECK_S = 1.0 / 60.0  # how often a running primitive asks its stop condition


@dataclass(frozen=True)
class SheetTaskConfig:
    """Workcell and episode randomisation (metres, seconds, degrees)."""

    timestep_s: float = 1.0 / 960.0
    thick_timestep_s: float = 1.0 / 480.0
    thick_sheet_m: float = 0.002
    overhang_m: tuple[float, float] = (0.001, 0.003)  # below the open left nail's tip, 3.5 mm beyond the edge
    x_offset_m: float = 0.003
    yaw_deg: float = 2.0
    friction_scale: tuple[float, float] = (0.8, 1.2)
    size_scale: tuple[float, float] = (1.0, 1.0)
    thickness_scale: tuple[float, float] = (1.0, 1.0)
    open_width_m: float = 0.045
    left_face_offset_m: float = 0.012
    approach_height_m: float = 0.10
    down_height_m: float = 0.0677      # palm height after the initial down: the left nail just under the table top
    max_height_m: float = 0.20
    frame_rate_hz: float = 10.0
    settle_s: float = 0.3
    motion_timeout_s: float = 4.0
    ir_noise_std: float = 1.0
    gripper: SoftGripperConfig = field(default_factory=SoftGripperConfig)

    def __post_init__(self) -> None:
        require(0 < self.timestep_s <= 1 / 240, "timestep_s", "a timestep in (0, 1/240] s", self.timestep_s)
        require(0 <= self.overhang_m[0] <= self.overhang_m[1] <= 0.02, "overhang_m",
                "[low, high] within 0–0.02 m", list(self.overhang_m))
        require(0 < self.friction_scale[0] <= self.friction_scale[1], "friction_scale", "[low, high] > 0",
                list(self.friction_scale))
        require(0.5 <= self.size_scale[0] <= self.size_scale[1] <= 1.5, "size_scale", "[low, high] within 0.5–1.5",
                list(self.size_scale))
        require(0.05 <= self.thickness_scale[0] <= self.thickness_scale[1] <= 4.0, "thickness_scale",
                "[low, high] within 0.05–4", list(self.thickness_scale))
        require(0 < self.thick_timestep_s <= 1 / 240, "thick_timestep_s", "a timestep in (0, 1/240] s",
                self.thick_timestep_s)
        require(self.frame_rate_hz > 0, "frame_rate_hz", "a positive rate", self.frame_rate_hz)
        require(self.down_height_m < self.approach_height_m < self.max_height_m, "down_height_m",
                "down < approach < max height", (self.down_height_m, self.approach_height_m, self.max_height_m))

    def timestep_for(self, thickness_m: float) -> float:
        """The physics step for a sheet: ``timestep_s`` for thin sheets, the coarser
        ``thick_timestep_s`` from ``thick_sheet_m`` up (measured: bench/sheet.py's press test)."""
        return self.thick_timestep_s if thickness_m >= self.thick_sheet_m else self.timestep_s


@dataclass(frozen=True)
class Episode:
    """The random draw of one episode: where the sheet lies, how slippery it is and how its size
    differs from the preset (``length_scale``/``width_scale``/``thickness_scale``: factors on the
    length, width and thickness; the mass scales with the volume)."""

    overhang_m: float
    x_offset_m: float
    yaw_rad: float
    friction: float
    length_scale: float = 1.0
    width_scale: float = 1.0
    thickness_scale: float = 1.0

    @classmethod
    def draw(cls, spec: SheetSpec, config: SheetTaskConfig, rng: np.random.Generator) -> "Episode":
        ep = dict(overhang_m=float(rng.uniform(*config.overhang_m)),
                  x_offset_m=float(rng.uniform(-config.x_offset_m, config.x_offset_m)),
                  yaw_rad=float(np.radians(rng.uniform(-config.yaw_deg, config.yaw_deg))),
                  friction=float(spec.lateral_friction * rng.uniform(*config.friction_scale)))
        if config.size_scale[1] > config.size_scale[0]:
            ep.update(length_scale=float(rng.uniform(*config.size_scale)),
                      width_scale=float(rng.uniform(*config.size_scale)))
        if config.thickness_scale[1] > config.thickness_scale[0]:
            ep.update(thickness_scale=float(rng.uniform(*config.thickness_scale)))
        return cls(**ep)

    def sheet(self, spec: SheetSpec) -> SheetSpec:
        """The preset resized and with this episode's friction."""
        length, width, thick = spec.size_m
        length, width = length * self.length_scale, width * self.width_scale
        if width > length:
            length, width = width, length
        return spec.replace(size_m=(length, width, thick * self.thickness_scale), lateral_friction=self.friction,
                            mass=spec.mass * self.length_scale * self.width_scale * self.thickness_scale)


@dataclass(frozen=True)
class SheetState:
    """Ground truth of the sheet (expert and scoring only). ``tilt_deg`` in [0, 180]: the angle
    between the sheet's width axis and the table plane measured about the long axis (0 = flat as
    placed, 90 = standing, 180 = flipped over); ``lowest_m``/``top_m``: lowest/highest point above the table top;
    ``near_edge_y_m``: the y of the sheet's edge nearest the table edge (world); contacts count
    points with the left finger, the right finger (any segment) and the table."""

    tilt_deg: float
    lowest_m: float
    top_m: float
    centre: tuple[float, float, float]
    near_edge_y_m: float
    left_contacts: int
    right_contacts: int
    table_contacts: int

    @property
    def fallen(self) -> bool:
        """Dropped off the table (below its top)."""
        return self.centre[2] < -0.02

    @property
    def held(self) -> bool:
        return self.left_contacts + self.right_contacts > 0

    @property
    def vertical(self) -> bool:
        return 65.0 <= self.tilt_deg <= 115.0


def back_camera(edge_y: float, noise_std: float) -> IRCamera:
    """Behind the gripper (−x), slightly above, looking along +x at the fingers and the edge."""
    return IRCamera(eye=(-0.20, edge_y + 0.005, 0.12), target=(0.0, edge_y + 0.01, 0.035), hfov_deg=55.0,
                    model=IRModel(noise_std=noise_std))


def side_camera(edge_y: float, height: float, noise_std: float, plane_y: float | None = None) -> IRCamera:
    """On the right finger's side (+y, on a post over the table), level with the held object, looking
    along −y at the grasp plane ``plane_y`` (default 6 cm inside the edge), 30 cm away; the IR
    falloff is referenced to that plane. From this side the straight right finger hides the object
    only down to its fingertip, a little below the pinch (the longer left finger is behind the object).
    World +x appears towards the image's left."""
    plane = edge_y + 0.06 if plane_y is None else plane_y
    eye_y = plane + 0.30
    return IRCamera(eye=(0.0, eye_y, height), target=(0.0, plane, height), hfov_deg=30.0,
                    model=IRModel(reference_distance_m=eye_y - plane, noise_std=noise_std))


class SheetScene:
    """One episode: ``world`` reset, the sheet ``spec`` placed per ``episode``, the gripper open
    above the table edge. ``seed`` drives the IR noise."""

    def __init__(self, spec: SheetSpec, episode: Episode, config: SheetTaskConfig = SheetTaskConfig(),
                 seed: int = 0, world: World | None = None):
        if not isinstance(spec, SheetSpec):
            raise InputError(f"sheet task: expected a sheet object (SheetSpec), got {type(spec).__name__}")
        self.preset = spec
        self.spec = spec = episode.sheet(spec)
        self.episode, self.config = episode, config
        dt = config.timestep_for(spec.size_m[2])
        if world is not None and abs(world.config.timestep_s - dt) > 1e-12:
            raise InputError(f"sheet task: a {spec.size_m[2] * 1000:.1f} mm sheet needs a {dt:.6f} s world, "
                             f"got {world.config.timestep_s:.6f} s")
        self.world = world or World(WorldConfig(timestep_s=dt), seed=seed)
        self.world.reset(seed)
        self.rng = np.random.default_rng([seed, 7])
        self.edge_y = -self.world.config.table.width_m / 2
        length, width, _ = spec.size_m
        b = self.world.bullet
        centre = [episode.x_offset_m, self.edge_y - episode.overhang_m + width / 2, 0.0]
        self.body = spec.build(b, centre, episode.yaw_rad)
        self._slips: list[tuple[float, float, float]] = []
        self.world.add_step_hook(self._slip_hook)
        w0 = config.open_width_m
        self.gripper_y = self.edge_y - config.left_face_offset_m + w0 / 2
        self.gripper = SoftGripper(self.world, [0.0, self.gripper_y, config.approach_height_m], width_m=w0,
                                   config=config.gripper)
        self.back = back_camera(self.edge_y, config.ir_noise_std)
        self.world.run(0.2)
        self.frames: list[np.ndarray] = []

    def close(self) -> None:
        self.world.close()

    # -- disturbances (demonstrations: unexpected states for the expert to recover from) -------------
    def schedule_slip(self, after_s: float, duration_s: float, friction_scale: float) -> None:
        """From ``after_s`` seconds from now, for ``duration_s``, the sheet's friction is multiplied by
        ``friction_scale`` (a slippery spot, a fingerprint): what it does then is up to the physics."""
        t0 = self.world.sim_time_s + float(after_s)
        self._slips.append((t0, t0 + float(duration_s), float(friction_scale)))

    def _slip_hook(self) -> None:
        if not self._slips:
            return
        t = self.world.sim_time_s
        active = [k for t0, t1, k in self._slips if t0 <= t < t1]
        mu = self.spec.lateral_friction * (min(active) if active else 1.0)
        self.world.bullet.changeDynamics(self.body, -1, lateralFriction=float(mu))
        self._slips = [s for s in self._slips if s[1] > t] if not active else self._slips

    # -- images ------------------------------------------------------------------------------------
    def back_image(self) -> np.ndarray:
        """(192, 256) uint8 IR image of the back camera."""
        return self.back.render(self.world.bullet, self.rng)

    # -- motions -----------------------------------------------------------------------------------
    def execute(self, motion: str, amount_m: float, record: bool = False, stop=None) -> list[np.ndarray]:
        """Run one primitive; return the back-camera frames recorded while it ran (``record``).

        ``stop``: an optional callable without arguments, asked every ``STOP_CHECK_S`` while the
        primitive moves. It returns ``None`` to let the motion go on, or a distance ``d`` (m,
        >= 0) to end it: the target becomes ``d`` beyond where the stage (or the fingers) are at
        that moment -- 0 halts it there, like an operator letting go of the button -- and the
        primitive settles. ``amount_m`` is then the most it may move; the amount actually
        commanded is the change of ``gripper.target`` / ``commanded_width``."""
        self._command(motion, amount_m)
        g, c = self.gripper, self.config
        frames: list[np.ndarray] = []
        every = max(1, int(round(1.0 / (c.frame_rate_hz * self.world.dt))))
        steps = 0
        min_steps = int(0.15 / self.world.dt)
        max_steps = int(c.motion_timeout_s / self.world.dt)
        still = 0
        settle = int(c.settle_s / self.world.dt)
        check = max(1, int(round(STOP_CHECK_S / self.world.dt)))
        while steps < max_steps + settle:
            if record and steps % every == 0:
                frames.append(self.back_image())
            if stop is not None and steps % check == 0:
                overrun = stop()
                if overrun is not None:
                    self._halt(motion, float(overrun))
                    stop = None
            self.world.step()
            steps += 1
            moving = not g.reached() or abs(self._finger_speed()) > 2e-4
            still = 0 if moving else still + 1
            if steps >= min_steps and still >= settle:
                break
        self.world.check_physics([self.body])
        return frames

    def _command(self, motion: str, amount_m: float) -> None:
        """Shift the stage target (up/down) or the commanded finger width (close/open) by
        ``amount_m`` (m, negative taken as 0; the height within the stage's range)."""
        if motion not in MOTIONS:
            raise InputError(f"unknown motion {motion!r}: expected one of {', '.join(MOTIONS)}")
        amount = float(max(0.0, amount_m))
        g = self.gripper
        if motion in ("down", "up"):
            target = g.target.copy()
            target[2] = float(np.clip(target[2] + (amount if motion == "up" else -amount), 0.0,
                                      self.config.max_height_m))
            g.move_to(target)
        else:
            g.set_width(g.commanded_width + (amount if motion == "open" else -amount))

    def _halt(self, motion: str, overrun_m: float) -> None:
        """Retarget a running primitive ``overrun_m`` beyond the stage height (up/down) or the
        finger width (close/open) it has now reached (within the actuator's range)."""
        g = self.gripper
        if motion in ("down", "up"):
            target = g.target.copy()
            step = overrun_m if motion == "up" else -overrun_m
            target[2] = float(np.clip(g.position[2] + step, 0.0, self.config.max_height_m))
            g.move_to(target)
        else:
            g.set_width(g.width + (overrun_m if motion == "open" else -overrun_m))

    def step_motion(self, motion: str, amount_m: float, duration_s: float) -> None:
        """Shift the target by ``amount_m`` and run exactly ``duration_s`` (no waiting for the
        motion to finish): the per-frame command of the every-frame baseline."""
        self._command(motion, amount_m)
        self.world.run(duration_s)
        self.world.check_physics([self.body])

    def _finger_speed(self) -> float:
        b = self.world.bullet
        return float(b.getJointState(self.gripper.body, RIGHT)[1] - b.getJointState(self.gripper.body, LEFT)[1])

    # -- ground truth (expert and scoring only) ---------------------------------------------------
    def sheet_state(self) -> SheetState:
        b = self.world.bullet
        pos, orn = base_pose(b, self.body)
        R = np.asarray(b.getMatrixFromQuaternion(orn)).reshape(3, 3)
        tilt = float(np.degrees(np.arctan2(R[2, 1], R[1, 1])))
        tilt_abs = abs(tilt)
        lo, hi = b.getAABB(self.body)
        half_w = self.spec.size_m[1] / 2
        near_y = float(min(pos[1] + R[1, 1] * half_w, pos[1] - R[1, 1] * half_w))
        g = self.gripper.body
        count = lambda link: len(b.getContactPoints(self.body, g, -1, link))  # noqa: E731
        return SheetState(tilt_deg=tilt_abs, lowest_m=float(lo[2]), top_m=float(hi[2]), centre=tuple(float(v) for v in pos),
                          near_edge_y_m=near_y, left_contacts=count(LEFT),
                          right_contacts=count(RIGHT) + count(DISTAL) + count(CAP) + count(PINCH),
                          table_contacts=len(b.getContactPoints(self.body, self.world.table_id)))

    def right_gap_m(self) -> float:
        """Smallest distance between the sheet and the right finger's distal segment (m)."""
        b = self.world.bullet
        d = [pt[8] for link in (DISTAL, CAP)
             for pt in b.getClosestPoints(self.body, self.gripper.body, 0.06, -1, link)]
        return float(min(d)) if d else 0.06

    def standing(self, hold_s: float = 1.0) -> bool:
        """Score: after ``hold_s`` of holding still, is the sheet standing (65–115 degrees) and
        touching the gripper (it may rest on the table: the rotation then grasps and lifts it)?"""
        self.world.run(hold_s)
        s = self.sheet_state()
        return bool(s.vertical and s.held and not s.fallen)
