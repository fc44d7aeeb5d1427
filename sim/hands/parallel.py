"""A two-finger parallel gripper after the OnRobot RG2-FT, on a floating base (no arm).

Frames (metres, radians). The gripper frame ``G`` has its origin at the tool centre point, the
point midway between the two pad surfaces at mid pad length; fingers point along ``-z_G``
(identity orientation = a top-down grasp), the fingers close along ``y_G``. The palm sits above
the TCP. The base is a free body held by one fixed constraint to the world whose pose is
changed every step (:meth:`ParallelGripper.set_pose`); the constraint's force is limited by
``base_max_force_n``.

Links (``createMultiBody``): 0 left finger (prismatic along ``+y_G``), 1 left pad (fixed joint to
link 0), 2 right finger (prismatic along ``-y_G``), 3 right pad (fixed joint to link 2). A
finger's joint position is the distance of its pad surface from the TCP, so the width between
the pads is the sum of the two joint positions. The pads are the only links that touch the
object: the finger bars sit behind them.

Pad frames (the F/T sensor frames, see :mod:`sim.ft_sensor`): origin at the centre of the pad's
contact surface, ``z`` the surface normal pointing out of the pad towards the object, ``x``
along the finger towards its tip (``-z_G``), ``y = z × x``. The two frames are mirror images.

The fingers are coupled by a gear constraint (equal joint positions, like the RG2's single
motor and linkage), so the object stays centred between them.

Actuator: series elastic. The actuator's target width ramps towards the command at most at
``max_speed_mps``; each finger is pulled towards half of it by a spring-damper
(``drive_stiffness_npm``, ``drive_damping_nspm``: the compliance of the RG2's linkage and
fingers, lumped) whose force is clipped to the force setting (:meth:`ParallelGripper.set_force`,
3–40 N like the RG2). A width command inside the object's width therefore squeezes it with a
force that grows with the difference, up to the force setting. The joint forces are applied
every step (the velocity motors are disabled). The pads are rubber: a stiff compliant contact
(``pad_contact_stiffness_npm``) with friction ``pad_friction``.

Why not compliant contacts alone: with a soft Bullet contact (``contactStiffness`` of the order
of 10 kN/m) as the only compliance, the pads sink several millimetres into a squeezed object
and the contact geometry degrades (tangential readings of 20-30 N on a 600 g bottle squeezed
on the table were measured). The drive spring gives a graded force with stiff contacts.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pybullet as p

from graspchain.config import require
from sim import quaternion

LEFT, RIGHT = 0, 1
FINGER_LINKS = (0, 2)
PAD_LINKS = (1, 3)

# Pad frame axes in the gripper frame, as the columns x, y, z of a rotation matrix.
PAD_AXES = {
    LEFT: np.column_stack([[0, 0, -1], [1, 0, 0], [0, -1, 0]]).astype(float),   # z = -y_G, x = -z_G, y = +x_G
    RIGHT: np.column_stack([[0, 0, -1], [-1, 0, 0], [0, 1, 0]]).astype(float),  # z = +y_G, x = -z_G, y = -x_G
}


@dataclass(frozen=True)
class ParallelGripperConfig:
    """Dimensions (m), masses (kg), limits (N, m/s) of the RG2-FT-like gripper.

    RG2 data sheet: width 0–110 mm, grip force 3–40 N, about 0.78 kg. The width speed
    (``max_speed_mps``) was chosen at 110 mm/s (the RG2 spans 38–127 mm/s by force setting).
    Pad contact stiffness and damping are chosen for a rubber fingertip.
    """

    max_width_m: float = 0.110
    max_speed_mps: float = 0.110
    max_force_n: float = 40.0
    min_force_n: float = 3.0
    pad_width_m: float = 0.022      # along x_G
    pad_length_m: float = 0.026     # along the finger (z_G)
    pad_thickness_m: float = 0.004  # along y_G
    pad_mass_kg: float = 0.012
    finger_mass_kg: float = 0.15
    palm_mass_kg: float = 0.65
    pad_friction: float = 1.0
    pad_contact_stiffness_npm: float = 100000.0
    pad_contact_damping: float = 200.0
    drive_stiffness_npm: float = 4000.0
    drive_damping_nspm: float = 25.0
    base_max_force_n: float = 3000.0
    gear_max_force_n: float = 500.0

    def __post_init__(self) -> None:
        require(0 < self.max_width_m <= 0.3, "max_width_m", "a width in (0, 0.3] m", self.max_width_m)
        require(self.max_speed_mps > 0, "max_speed_mps", "a positive speed in m/s", self.max_speed_mps)
        require(0 < self.min_force_n <= self.max_force_n, "max_force_n", "a force above min_force_n (N)",
                self.max_force_n)
        for name in ("pad_width_m", "pad_length_m", "pad_thickness_m", "pad_mass_kg", "finger_mass_kg",
                     "palm_mass_kg", "pad_contact_stiffness_npm", "pad_contact_damping", "base_max_force_n",
                     "gear_max_force_n"):
            require(getattr(self, name) > 0, name, "a positive value", getattr(self, name))
        require(0 <= self.pad_friction <= 10, "pad_friction", "a friction in [0, 10]", self.pad_friction)
        require(self.drive_stiffness_npm > 0, "drive_stiffness_npm", "a positive stiffness in N/m",
                self.drive_stiffness_npm)
        require(self.drive_damping_nspm >= 0, "drive_damping_nspm", "a non-negative damping in N s/m",
                self.drive_damping_nspm)


def _box_inertia(m: float, size) -> list[float]:
    x, y, z = size
    return [m * (y * y + z * z) / 12, m * (x * x + z * z) / 12, m * (x * x + y * y) / 12]


class ParallelGripper:
    """The gripper in a :class:`~sim.world.World`: build, move the base, command width and force.

    The constructor adds a step hook that ramps the actuator's target width towards the
    command at the speed limit and drives both finger motors with the force setting.
    """

    def __init__(self, world, config: ParallelGripperConfig = ParallelGripperConfig(),
                 position=(0.0, 0.0, 0.3), orientation=(0.0, 0.0, 0.0, 1.0), width_m: float | None = None):
        self.world = world
        self.config = config
        self.bullet = world.bullet
        c = config
        self._width_cmd = c.max_width_m if width_m is None else float(np.clip(width_m, 0, c.max_width_m))
        self._width_act = self._width_cmd
        self._force = c.max_force_n
        self.body = self._build(position, orientation)
        # the parent frame is given relative to the base's centre of mass: put it on the TCP
        com_offset = self.bullet.getDynamicsInfo(self.body, -1)[3]
        self.constraint = self.bullet.createConstraint(
            self.body, -1, -1, -1, p.JOINT_FIXED, [0, 0, 0], [-v for v in com_offset],
            [float(v) for v in position], childFrameOrientation=[float(v) for v in orientation])
        self.set_pose(position, orientation)
        # the two fingers are coupled like the RG2's linkage: equal joint positions
        self.gear = self.bullet.createConstraint(self.body, FINGER_LINKS[0], self.body, FINGER_LINKS[1],
                                                 p.JOINT_GEAR, [0, 1, 0], [0, 0, 0], [0, 0, 0])
        self.bullet.changeConstraint(self.gear, gearRatio=-1, erp=0.2, maxForce=c.gear_max_force_n)
        world.add_step_hook(self._hook)

    # -- construction --------------------------------------------------------------------------
    def _build(self, position, orientation) -> int:
        b, c = self.bullet, self.config
        palm_size = (0.06, 0.14, 0.04)
        palm_z = 0.11  # palm centre above the TCP
        palm_half = [s / 2 for s in palm_size]
        palm_col = b.createCollisionShape(p.GEOM_BOX, halfExtents=palm_half, collisionFramePosition=[0, 0, palm_z])
        palm_vis = b.createVisualShape(p.GEOM_BOX, halfExtents=palm_half, visualFramePosition=[0, 0, palm_z],
                                       rgbaColor=[0.2, 0.2, 0.22, 1])
        bar = (0.018, 0.008, 0.085)  # finger bar behind the pad, up to the palm
        bar_z = c.pad_length_m / 2 + bar[2] / 2 - 0.012
        pad_half = [c.pad_length_m / 2, c.pad_width_m / 2, c.pad_thickness_m / 2]  # in the pad frame
        back = [0, 0, -c.pad_thickness_m / 2]  # the pad box lies behind its contact surface (-z_pad)
        links = {k: [] for k in ("mass", "col", "vis", "pos", "orn", "ipos", "parent", "type", "axis", "inertia")}
        for side, sign in ((LEFT, 1.0), (RIGHT, -1.0)):
            bp = [0.0, sign * (c.pad_thickness_m + bar[1] / 2), bar_z]
            links["col"].append(b.createCollisionShape(p.GEOM_BOX, halfExtents=[s / 2 for s in bar],
                                                       collisionFramePosition=bp))
            links["vis"].append(b.createVisualShape(p.GEOM_BOX, halfExtents=[s / 2 for s in bar],
                                                    visualFramePosition=bp, rgbaColor=[0.75, 0.75, 0.78, 1]))
            links["mass"].append(c.finger_mass_kg)
            links["pos"].append([0, 0, 0])
            links["orn"].append([0, 0, 0, 1])
            links["ipos"].append(bp)
            links["inertia"].append(_box_inertia(c.finger_mass_kg, bar))
            links["parent"].append(0)
            links["type"].append(p.JOINT_PRISMATIC)
            links["axis"].append([0, sign, 0])
            # the pad: its link frame is the sensor frame (origin on the contact surface)
            links["col"].append(b.createCollisionShape(p.GEOM_BOX, halfExtents=pad_half, collisionFramePosition=back))
            links["vis"].append(b.createVisualShape(p.GEOM_BOX, halfExtents=pad_half, visualFramePosition=back,
                                                    rgbaColor=[0.1, 0.1, 0.1, 1]))
            links["mass"].append(c.pad_mass_kg)
            links["pos"].append([0, 0, 0])
            links["orn"].append(quaternion.from_matrix(PAD_AXES[side]))
            links["ipos"].append(back)
            links["inertia"].append(_box_inertia(c.pad_mass_kg, [2 * h for h in pad_half]))
            links["parent"].append(FINGER_LINKS[side] + 1)  # linkParentIndices count the base as 0
            links["type"].append(p.JOINT_FIXED)
            links["axis"].append([0, 0, 0])
        body = b.createMultiBody(
            baseMass=c.palm_mass_kg, baseCollisionShapeIndex=palm_col, baseVisualShapeIndex=palm_vis,
            basePosition=[float(v) for v in position], baseOrientation=[float(v) for v in orientation],
            baseInertialFramePosition=[0, 0, palm_z],
            linkMasses=links["mass"], linkCollisionShapeIndices=links["col"], linkVisualShapeIndices=links["vis"],
            linkPositions=links["pos"], linkOrientations=links["orn"], linkInertialFramePositions=links["ipos"],
            linkInertialFrameOrientations=[[0, 0, 0, 1]] * 4, linkParentIndices=links["parent"],
            linkJointTypes=links["type"], linkJointAxis=links["axis"])
        b.changeDynamics(body, -1, localInertiaDiagonal=_box_inertia(c.palm_mass_kg, palm_size),
                         linearDamping=0.0, angularDamping=0.0,
                         activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING)
        for link, inertia in enumerate(links["inertia"]):
            b.changeDynamics(body, link, localInertiaDiagonal=inertia, linearDamping=0.0, angularDamping=0.0)
        for link in PAD_LINKS:
            b.changeDynamics(body, link, lateralFriction=c.pad_friction, spinningFriction=0.002,
                             rollingFriction=0.0, restitution=0.0, frictionAnchor=1,
                             contactStiffness=c.pad_contact_stiffness_npm, contactDamping=c.pad_contact_damping)
            b.enableJointForceTorqueSensor(body, link, True)
        for link in FINGER_LINKS:
            b.changeDynamics(body, link, lateralFriction=0.3)
            b.resetJointState(body, link, self._width_act / 2)
            b.setJointMotorControl2(body, link, p.VELOCITY_CONTROL, targetVelocity=0, force=0)
        return body

    # -- commands ------------------------------------------------------------------------------
    def set_pose(self, position, orientation) -> None:
        """Move the base constraint to the TCP pose ``position`` (3,), ``orientation`` (xyzw)."""
        self.bullet.changeConstraint(self.constraint, [float(v) for v in position],
                                     [float(v) for v in orientation], maxForce=self.config.base_max_force_n)

    def command_width(self, width_m: float) -> None:
        """Desired width between the pads (m), clipped to [0, max_width_m]."""
        self._width_cmd = float(np.clip(width_m, 0.0, self.config.max_width_m))

    def set_force(self, force_n: float) -> None:
        """Force setting (N) of each finger motor, clipped to [min_force_n, max_force_n]."""
        self._force = float(np.clip(force_n, self.config.min_force_n, self.config.max_force_n))

    def reset_width(self, width_m: float) -> None:
        """Teleport the fingers to ``width_m`` (before a trial starts) and command it."""
        self.command_width(width_m)
        self._width_act = self._width_cmd
        for link in FINGER_LINKS:
            self.bullet.resetJointState(self.body, link, self._width_act / 2)

    # -- state ---------------------------------------------------------------------------------
    @property
    def commanded_width(self) -> float:
        return self._width_cmd

    @property
    def actuator_width(self) -> float:
        """The actuator's current target after the speed limit (m)."""
        return self._width_act

    @property
    def force_setting(self) -> float:
        return self._force

    def width(self) -> float:
        """Measured width between the pad surfaces (m)."""
        return float(sum(self.bullet.getJointState(self.body, j)[0] for j in FINGER_LINKS))

    def pad_link(self, side: int) -> int:
        return PAD_LINKS[side]

    def pad_pose(self, side: int) -> tuple[np.ndarray, np.ndarray]:
        """World pose (position (3,), quaternion xyzw) of a pad frame (``LEFT`` or ``RIGHT``)."""
        st = self.bullet.getLinkState(self.body, PAD_LINKS[side], computeForwardKinematics=True)
        return np.asarray(st[4]), np.asarray(st[5])

    def tcp_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """World pose of the gripper frame from the simulated base (not the commanded pose)."""
        com, orn = self.bullet.getBasePositionAndOrientation(self.body)
        local_pos, local_orn = self.bullet.getDynamicsInfo(self.body, -1)[3:5]
        inv_pos, inv_orn = self.bullet.invertTransform(local_pos, local_orn)
        pos, orn = self.bullet.multiplyTransforms(com, orn, inv_pos, inv_orn)
        return np.asarray(pos), np.asarray(orn)

    # -- stepping ------------------------------------------------------------------------------
    def _hook(self) -> None:
        c = self.config
        step = c.max_speed_mps * self.world.dt
        self._width_act += float(np.clip(self._width_cmd - self._width_act, -step, step))
        target = self._width_act / 2
        states = self.bullet.getJointStates(self.body, list(FINGER_LINKS))
        forces = [float(np.clip(-c.drive_stiffness_npm * (q - target) - c.drive_damping_nspm * v,
                                -self._force, self._force)) for q, v, *_ in states]
        self.bullet.setJointMotorControlArray(self.body, list(FINGER_LINKS), p.TORQUE_CONTROL, forces=forces)
