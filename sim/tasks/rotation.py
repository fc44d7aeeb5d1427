"""The rotation manipulation of seed 003 (Sec. III-C): a flat object held standing in the soft
gripper is loosened until gravity turns it about the grasp point.

Set-up of one trial (world frame, metres): the object stands with its long side along x, its
faces towards ±y and its mid-plane in the fingers' closing plane ``y = plane_y``, its lower edge
about ``hold_height_m - height/2`` above the table (its centre of mass at ``hold_height_m``). Until the gripper has closed on it, a fixed
constraint holds it there (a fixture; the seed instead returns the object to this posture by
touching it on the table, which this replaces). The straight, open gripper comes down so that its
right fingertip is at the requested point (the controller derives it from the grasp point
``a = [y, z]`` of eq. 20 and the side image), closes with the full actuator force, the fixture is released, and the
actuator then loosens (its force limit falls at ``loosen_rate_n_per_s``: the fingers keep their
closing target, so the squeeze is the force limit) until the caller sees the rotation start
(:meth:`RotationScene.stop_opening`).

The left finger's nail sits above the right fingertip of the straight gripper (8 mm from the
fingertip to the nail's underside with the default geometry) and cannot enter the object: the
controller must keep grasp depths within :attr:`RotationScene.max_depth_m` (the nail 0.5 mm above
the top edge) -- the seed's "upper area only, owing to the fingernail".

:meth:`RotationScene.object_state` is ground truth for scoring (falls, true angle); the
controller measures the angle from :meth:`side_image` only.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pybullet as p

from graspchain.config import require
from sim.hands.soft_gripper import LEFT, RIGHT, SoftGripper, SoftGripperConfig
from sim.ir_camera import IRCamera
from sim.objects.base import base_pose
from sim.objects.primitives import SheetSpec
from sim.tasks.sheet import side_camera
from sim.world import World, WorldConfig


@dataclass(frozen=True)
class RotationConfig:
    timestep_s: float = 1.0 / 960.0
    hold_height_m: float = 0.12
    clearance_m: float = 0.006       # open gripper: this much free space on each side of the object
    loosen_time_s: float = 0.15      # while loosening the squeeze decays as exp(-t / loosen_time_s)
    camera_rate_hz: float = 30.0
    max_open_s: float = 6.0
    settle_s: float = 1.5
    tighten_s: float = 0.3
    ir_noise_std: float = 1.0
    gripper: SoftGripperConfig = field(default_factory=SoftGripperConfig)

    def __post_init__(self) -> None:
        require(self.hold_height_m > 0.05, "hold_height_m", "a height above 0.05 m", self.hold_height_m)
        require(self.loosen_time_s > 0, "loosen_time_s", "a positive time constant in s", self.loosen_time_s)
        require(self.camera_rate_hz > 0, "camera_rate_hz", "a positive rate", self.camera_rate_hz)


@dataclass(frozen=True)
class ObjectPose:
    """Ground truth: rotation about the grasp axis (rad, from the start posture), centre (m),
    and whether the object has dropped out of the gripper."""

    rotation_rad: float
    centre: tuple[float, float, float]
    fallen: bool


class RotationScene:
    """One rotation trial set-up for ``spec`` (a sheet or the pocket box)."""

    def __init__(self, spec: SheetSpec, config: RotationConfig = RotationConfig(), seed: int = 0,
                 world: World | None = None):
        self.spec, self.config = spec, config
        self.world = world or World(WorldConfig(timestep_s=config.timestep_s), seed=seed)
        self.world.reset(seed)
        self.rng = np.random.default_rng([seed, 13])
        b = self.world.bullet
        self.edge_y = -self.world.config.table.width_m / 2
        self.plane_y = self.edge_y + 0.06
        length, height, thick = spec.size_m
        self.length, self.height, self.thickness = length, height, thick
        # standing: body y (width) -> world z, body z (thickness) -> world -y
        self._orn0 = p.getQuaternionFromEuler([np.pi / 2, 0, 0])
        self._base0 = [0.0, self.plane_y + thick / 2, config.hold_height_m]
        self.body = spec.build(b, self._base0)
        b.resetBasePositionAndOrientation(self.body, *self._com_pose(self._base0, self._orn0))
        self.fixture = b.createConstraint(self.body, -1, -1, -1, p.JOINT_FIXED, [0, 0, 0], [0, 0, 0],
                                          *self._com_pose(self._base0, self._orn0))
        b.changeConstraint(self.fixture, maxForce=50.0)
        g = config.gripper
        self.width0 = thick + g.nail_length_m + g.nail_tip_protrusion_m + self._pad_lead_m() + 2 * config.clearance_m
        self._loosening = False
        self.gripper = SoftGripper(self.world, [0.0, self.plane_y, config.hold_height_m + 0.15],
                                   width_m=self.width0, config=config.gripper)
        self.camera: IRCamera = side_camera(self.edge_y, config.hold_height_m, config.ir_noise_std, self.plane_y)
        self.world.run(0.1)

    def _com_pose(self, base, orn):
        b = self.world.bullet
        local_pos, local_orn = b.getDynamicsInfo(self.body, -1)[3:5]
        return b.multiplyTransforms(base, orn, local_pos, local_orn)

    def close(self) -> None:
        self.world.close()

    # -- geometry in the side camera's object plane --------------------------------------------
    @property
    def plane_depth_m(self) -> float:
        """Distance from the side camera to the grasp plane (known from the stage set-up)."""
        return float(abs(self.plane_y - self.camera.eye[1]))

    def _pad_lead_m(self) -> float:
        """How far the straight right finger's pinch pad face lies inside its proximal inner face (m)."""
        g = self.config.gripper
        q = np.radians(g.rest_angle_deg)
        return float((g.nail_depth_m - g.proximal_length_m) * np.tan(q) + g.pinch_pad_protrusion_m)

    @property
    def max_depth_m(self) -> float:
        """Deepest reachable grasp point below the top edge: the object's top must stay 5 mm below the
        palm underside (the pivot is at the nail level, ``nail_depth_m`` below the palm)."""
        return float(self.config.gripper.nail_depth_m - 0.005)

    def side_image(self) -> np.ndarray:
        return self.camera.render(self.world.bullet, self.rng)

    # -- the trial -----------------------------------------------------------------------------
    def park_gripper(self) -> None:
        """Lift the open gripper out of the side camera's view of the object."""
        g = self.gripper
        g.move_to([g.target[0], self.plane_y, self.config.hold_height_m + 0.15])
        self._wait()

    def grasp(self, x_m: float, pinch_z_m: float) -> None:
        """Come down with the straight open gripper so that the pinch (the left nail's tip against the
        right finger's pinch pad) is at world ``(x_m, pinch_z_m)`` in the grasp plane, close with the
        full actuator force and release the fixture (the caller chooses the point, e.g. from the side
        image)."""
        g, b = self.gripper, self.world.bullet
        palm_z = pinch_z_m + self.config.gripper.nail_depth_m
        g.set_width(self.width0)
        g.move_to([x_m, self.plane_y, palm_z + 0.03])
        self._wait()
        g.move_to([x_m, self.plane_y, palm_z])
        self._wait()
        g.set_width(0.0)
        self.world.run(0.6)
        if self.fixture is not None:
            b.removeConstraint(self.fixture)
            self.fixture = None
        self.world.run(0.5)
        self._pinch_local = self._to_object([x_m, self.plane_y, pinch_z_m])

    def start_opening(self) -> None:
        """Loosen: the actuator's force limit decays from the full ``grip_force_n`` as
        ``exp(-t / loosen_time_s)`` (the fingers keep their closing target, so the squeeze is the
        force limit; opening a fluid-filled pad at a steady speed lowers its pressure by a steady
        fraction per second)."""
        self._force = float(self.config.gripper.grip_force_n)
        if not self._loosening:
            self._loosening = True
            self.world.add_step_hook(self._loosen)

    def _loosen(self) -> None:
        self._force *= float(np.exp(-self.world.dt / self.config.loosen_time_s))
        self._apply_force(self._force)

    def _apply_force(self, force: float) -> None:
        g = self.gripper
        for j, sign in ((LEFT, -1.0), (RIGHT, 1.0)):
            self.world.bullet.setJointMotorControl2(g.body, j, p.POSITION_CONTROL,
                                                    targetPosition=sign * g.commanded_width / 2, force=force,
                                                    maxVelocity=self.config.gripper.finger_speed_mps,
                                                    positionGain=0.2, velocityGain=1.0)

    def stop_opening(self) -> None:
        """Stop loosening: the actuator keeps its present force."""
        if self._loosening:
            self._loosening = False
            self.world.remove_step_hook(self._loosen)

    def tighten(self) -> None:
        """Close again with the full actuator force (holds the object in its new posture)."""
        self.set_grip_force(self.config.gripper.grip_force_n)

    def set_grip_force(self, force_n: float) -> None:
        """Hold the actuator at ``force_n`` (N): the fingers keep their closing target, so this is
        the squeeze (e.g. the force at which a rotation started)."""
        self.stop_opening()
        self._force = float(force_n)
        self._apply_force(self._force)

    def move_gripper_by(self, dz_m: float, timeout_s: float = 4.0) -> None:
        """Move the stage by ``dz_m`` along world z (m, up positive) and wait until it is there (at
        ``stage_speed_mps``), or ``timeout_s`` (e.g. when something below stops it)."""
        self.gripper.move_by([0.0, 0.0, float(dz_m)])
        self._wait(timeout_s)

    @property
    def grip_force_n(self) -> float:
        return float(getattr(self, "_force", self.config.gripper.grip_force_n))

    def _to_object(self, point) -> np.ndarray:
        b = self.world.bullet
        pos, orn = base_pose(b, self.body)
        inv = b.invertTransform(pos.tolist(), orn.tolist())
        return np.asarray(b.multiplyTransforms(*inv, [float(v) for v in point], [0, 0, 0, 1])[0])

    def pinch_slip_m(self) -> float:
        """Ground truth (diagnostics): how far the object has slid against the pinch since the grasp,
        i.e. the distance between the object point first pinched and the point pinched now (m)."""
        g = self.gripper.position
        now = self._to_object([g[0], self.plane_y, g[2] - self.config.gripper.nail_depth_m])
        return float(np.linalg.norm((now - self._pinch_local)[[0, 1]]))

    def run(self, seconds: float) -> None:
        self.world.run(seconds)

    def object_state(self) -> ObjectPose:
        b = self.world.bullet
        pos, orn = base_pose(b, self.body)
        R = np.asarray(b.getMatrixFromQuaternion(orn)).reshape(3, 3)
        # body x (long side) in the x-z plane: its angle from world x, about world -y
        rot = float(np.arctan2(R[2, 0], R[0, 0]))
        fallen = bool(pos[2] < self.config.hold_height_m - self.height - 0.02 or
                      not b.getContactPoints(self.body, self.gripper.body))
        return ObjectPose(rotation_rad=rot, centre=tuple(float(v) for v in pos), fallen=fallen)

    def _wait(self, timeout_s: float = 4.0) -> None:
        for _ in range(int(timeout_s / self.world.dt)):
            self.world.step()
            if self.gripper.reached():
                break
        self.world.run(0.1)
