"""A Hey-5-like underactuated, compliant hand: three actuators drive 15 finger joints through
elastic tendon couplings; the wrist is a floating base moved by a constraint.

Frames (palm frame, metres): origin at the centre of the palm's inner face; x from the wrist
towards the knuckles, y the palm normal (out of the inner face, towards a grasped object), z
across the palm from the little finger to the index (x cross y = z). In the grasp pose used by
:mod:`sim.tasks.pour` the palm frame has the world's orientation: the palm faces +y, the fingers
point +x and curl towards +y, the index is on top.

Geometry (a human-size hand; palm 90 mm long x 80 mm wide x 24 mm thick):

===========  =========  ==========================  ===============  ============
finger       actuator   phalanx lengths (mm)        closed angles    base (mm)
===========  =========  ==========================  ===============  ============
thumb        thumb      30, 30, 26                  1.2, 1.2, 1.0    x -45, z +12
index        index      45, 26, 20                  1.5, 1.6, 1.3    x +45, z +30
middle       mrl        48, 29, 21                  1.5, 1.6, 1.3    x +45, z +10
ring         mrl        45, 27, 20                  1.5, 1.6, 1.3    x +45, z -10
little       mrl        36, 21, 18                  1.5, 1.6, 1.3    x +45, z -30
===========  =========  ==========================  ===============  ============

Phalanges are capsules 17 mm thick with rubber pads (lateral friction ``pad_friction``, 1.3);
the palm is a box (friction ``palm_friction``, 1.0). Bullet multiplies the two bodies'
frictions, so a pad on a PET bottle (0.7) grips with 0.91 and on the carton juice box (0.55)
with 0.72; the palm with 0.7 and 0.55. Fingers flex about +z (towards +y); the opposed thumb
points -x, pre-flexed by 0.9 rad, and flexes about -z, so thumb and fingers wrap a vertical
cylinder from opposite sides.

Transmission (actuator angle -> tendon -> joint torques). Actuator ``a`` in rad, within the
seed's Table 1 range (thumb 0-6.1, index 0-6.7, middle-ring-little 0-9.1). The actuator pulley
(radius ``pulley_radius_m``, 6 mm) pulls the tendon by ``s = r_p a``; every joint ``j`` of the
fingers on that actuator is tied to the tendon through its own elastic band (the Hey-5's
"elastic bands acting as tendons"), with moment arm ``r_j`` and band stiffness ``k_b,j``. The
band on joint ``j`` is stretched by ``w_j s - r_j q_j`` (``w_j`` the share of tendon travel routed
to that joint), so

    tau_j = r_j k_b,j (w_j r_p a - r_j q_j) = k_j (c_j a - q_j),
    k_j = k_b,j r_j**2 (joint stiffness),  c_j = w_j r_p / r_j = closed_j / (f a_max)

(``f = closure_fraction``, 0.5). A free finger therefore follows ``q_j = c_j a`` and is fully
closed at ``f a_max``; the rest of the range is over-closure. Once a phalanx
touches the object its joint stops and every further radian of actuator becomes torque
``k_j c_j`` per rad on that joint while the distal joints keep closing: the phalanges wrap.
Joint stiffnesses ``k_j`` (N m/rad) are ``finger_stiffness`` (proximal, middle, distal); the
squeezing force per radian of over-closure is measured by ``bench/bottle.py`` (docs/bottle.md).
Realism check: with every joint blocked, one radian of over-closure loads the actuator with
``sum_j k_j c_j**2`` N m (virtual work, :meth:`HandConfig.actuator_torque_per_rad`): 0.19
(thumb), 0.09 (index) and 0.15 (middle-ring-little) N m/rad, so even the largest over-closure
of Table 1 (about 3-4.5 rad beyond first contact) asks 0.2-0.7 N m, within the 2 N m effort
limit PAL's ``hey5_description`` URDF gives each Hey-5 actuator (why these stiffnesses and not
softer ones: docs/bottle.md).

Implementation: each joint is a force-limited position motor with target ``c_j a`` and force
limit ``k_j (|c_j a - q_j| + damping_time_s |qdot_j|) + band_preload_nm`` re-set before every
step. The preload (0.01 N m, the bands' pretension) keeps an open finger in place while the
wrist accelerates (without it the limit vanishes at the target). The motor is a velocity constraint solved
implicitly, so the spring is stable at 1/240 s on 10 g phalanges, where an explicit spring
torque of that stiffness oscillates; when blocked it presses with exactly the spring torque.
Actuators move towards their targets at ``actuator_speed`` rad/s.

Wrist: the palm is the base of the multibody, held by a JOINT_FIXED constraint to the world
whose pose is commanded (:meth:`Hey5Hand.move_to`), with force ``wrist_force_n``. A positioning
error (uniform in a ball of radius ``position_error_m``, 3.5 mm like the robot's worst-case
repeatability, drawn once per hand from the seeded generator) is added to every commanded
position.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import pybullet as p

from graspchain.config import require
from sim import quaternion

ACTUATORS = ("thumb", "index", "mrl")
ACTUATOR_MAX = {"thumb": 6.1, "index": 6.7, "mrl": 9.1}  # rad, the seed's Table 1 ranges
FINGER_NAMES = ("thumb", "index", "middle", "ring", "little")


@dataclass(frozen=True)
class FingerSpec:
    """One finger: its actuator, base point and flexion sign in the palm frame, and phalanges."""

    name: str
    actuator: str
    base_m: tuple[float, float, float]
    lengths_m: tuple[float, ...]
    closed_rad: tuple[float, ...]
    flex_sign: float = 1.0  # +1: points +x, flexes about +z; -1: points -x, flexes about -z
    base_angle_rad: float = 0.0  # fixed pre-flexion of the first phalanx (the opposed thumb)

    def __post_init__(self) -> None:
        require(self.actuator in ACTUATORS, "actuator", f"one of {ACTUATORS}", self.actuator)
        require(len(self.lengths_m) == len(self.closed_rad) >= 1, "lengths_m/closed_rad",
                "equal numbers of phalanx lengths and closed angles", (self.lengths_m, self.closed_rad))
        require(all(0.01 <= v <= 0.08 for v in self.lengths_m), "lengths_m", "lengths in [0.01, 0.08] m",
                self.lengths_m)
        require(all(0 < v <= 2.0 for v in self.closed_rad), "closed_rad", "angles in (0, 2] rad",
                self.closed_rad)
        require(self.flex_sign in (1.0, -1.0), "flex_sign", "+1 or -1", self.flex_sign)


DEFAULT_FINGERS = (
    FingerSpec("thumb", "thumb", (-0.045, -0.009, 0.012), (0.030, 0.030, 0.026), (1.2, 1.2, 1.0), -1.0, 0.9),
    FingerSpec("index", "index", (0.045, -0.009, 0.030), (0.045, 0.026, 0.020), (1.5, 1.6, 1.3)),
    FingerSpec("middle", "mrl", (0.045, -0.009, 0.010), (0.048, 0.029, 0.021), (1.5, 1.6, 1.3)),
    FingerSpec("ring", "mrl", (0.045, -0.009, -0.010), (0.045, 0.027, 0.020), (1.5, 1.6, 1.3)),
    FingerSpec("little", "mrl", (0.045, -0.009, -0.030), (0.036, 0.021, 0.018), (1.5, 1.6, 1.3)),
)


@dataclass(frozen=True)
class HandConfig:
    """Hand parameters (SI units). See the module docstring for frames and the transmission."""

    fingers: tuple[FingerSpec, ...] = DEFAULT_FINGERS
    palm_size_m: tuple[float, float, float] = (0.09, 0.024, 0.08)
    palm_mass_kg: float = 0.45
    phalanx_radius_m: float = 0.0085
    phalanx_masses_kg: tuple[float, float, float] = (0.025, 0.015, 0.010)
    finger_stiffness: tuple[float, float, float] = (0.24, 0.14, 0.08)  # N m/rad per joint
    thumb_stiffness: tuple[float, float, float] = (0.64, 0.40, 0.24)  # N m/rad per joint
    pulley_radius_m: float = 0.006
    closure_fraction: float = 0.5  # share of the actuator range that closes a free finger
    joint_damping: float = 0.002
    actuator_speed: float = 8.0  # rad/s
    motor_gain: float = 0.15
    damping_time_s: float = 0.03  # joint damping = stiffness x this (N m s/rad)
    band_preload_nm: float = 0.01  # pretension of each joint's band (N m): holds an open finger still
    pad_friction: float = 1.3
    palm_friction: float = 1.0
    wrist_force_n: float = 600.0
    position_error_m: float = 0.0035
    grasp_centre_x_m: float = 0.015  # palm-frame x of a grasped cylinder's axis

    def __post_init__(self) -> None:
        require(len(self.fingers) >= 1, "fingers", "at least one finger", len(self.fingers))
        require(all(s > 0 for s in self.palm_size_m), "palm_size_m", "positive sizes in m", self.palm_size_m)
        require(self.palm_mass_kg > 0, "palm_mass_kg", "a positive mass", self.palm_mass_kg)
        for name in ("finger_stiffness", "thumb_stiffness"):
            require(all(k > 0 for k in getattr(self, name)), name, "positive stiffnesses in N m/rad",
                    getattr(self, name))
        require(0.2 <= self.closure_fraction <= 1, "closure_fraction", "a fraction in [0.2, 1]",
                self.closure_fraction)
        require(self.actuator_speed > 0, "actuator_speed", "a positive speed in rad/s", self.actuator_speed)
        require(0 < self.motor_gain <= 1, "motor_gain", "a gain in (0, 1]", self.motor_gain)
        require(0 <= self.pad_friction <= 10 and 0 <= self.palm_friction <= 10, "pad_friction/palm_friction",
                "frictions in [0, 10]", (self.pad_friction, self.palm_friction))
        require(self.position_error_m >= 0, "position_error_m", "a non-negative distance",
                self.position_error_m)
        require(0 <= self.band_preload_nm <= 0.1, "band_preload_nm", "a torque in [0, 0.1] N m",
                self.band_preload_nm)

    def replace(self, **changes) -> "HandConfig":
        return dataclasses.replace(self, **changes)

    def palm_position_for(self, axis_point, radius_m: float, clearance_m: float) -> np.ndarray:
        """Palm-frame origin (world, grasp orientation) that puts a cylinder of ``radius_m``
        whose axis passes through ``axis_point`` (world, at the index height) ``clearance_m``
        in front of the palm, at the hand's grasp centre."""
        index = next((f for f in self.fingers if f.name == "index"), self.fingers[0])
        x, y, z = (float(v) for v in axis_point)
        return np.array([x - self.grasp_centre_x_m, y - radius_m - clearance_m, z - index.base_m[2]])

    def index_above_palm_bottom_m(self) -> float:
        """Height of the index plane above the lowest point of palm and fingers (grasp pose)."""
        index = next((f for f in self.fingers if f.name == "index"), self.fingers[0])
        low = min([-self.palm_size_m[2] / 2] + [f.base_m[2] - self.phalanx_radius_m for f in self.fingers])
        return index.base_m[2] - low

    def joint_stiffness(self, finger: FingerSpec) -> tuple[float, ...]:
        ks = self.thumb_stiffness if finger.actuator == "thumb" else self.finger_stiffness
        return tuple(ks[min(i, len(ks) - 1)] for i in range(len(finger.lengths_m)))

    def coupling(self, finger: FingerSpec) -> tuple[float, ...]:
        """``c_j`` (joint rad per actuator rad) of each joint of ``finger``."""
        a_close = self.closure_fraction * ACTUATOR_MAX[finger.actuator]
        return tuple(q / a_close for q in finger.closed_rad)

    def actuator_torque_per_rad(self, actuator: str) -> float:
        """Actuator torque (N m) per radian of over-closure with every joint of its fingers
        blocked: ``sum_j k_j c_j**2`` (virtual work of the elastic couplings)."""
        require(actuator in ACTUATORS, "actuator", f"one of {ACTUATORS}", actuator)
        return float(sum(k * c * c for f in self.fingers if f.actuator == actuator
                         for k, c in zip(self.joint_stiffness(f), self.coupling(f))))

    def band_stiffness(self, finger: FingerSpec, moment_arm_m: float = 0.008) -> tuple[float, ...]:
        """Elastic-band stiffness (N/m) of each joint for moment arm ``moment_arm_m``
        (``k_j = k_b r_j**2``): the physical reading of the joint stiffness."""
        return tuple(k / moment_arm_m**2 for k in self.joint_stiffness(finger))


class Hey5Hand:
    """The hand in one pybullet client. Call :meth:`update` before every physics step (a World
    step hook); command the wrist with :meth:`move_to` and the actuators with :meth:`set_targets`.
    """

    def __init__(self, bullet, config: HandConfig = HandConfig(), position=(0, 0, 0.3),
                 orientation=(0, 0, 0, 1), rng: np.random.Generator | None = None, dt: float = 1 / 240):
        self.bullet = bullet
        self.config = config
        self.dt = float(dt)
        rng = rng if rng is not None else np.random.default_rng(0)
        v = rng.normal(size=3)
        self.position_error = (v / max(np.linalg.norm(v), 1e-12)) * config.position_error_m * rng.uniform() ** (1 / 3)
        self.actuator = {a: 0.0 for a in ACTUATORS}
        self.target = {a: 0.0 for a in ACTUATORS}
        self._build(position, orientation)

    # -- building ------------------------------------------------------------------------------
    def _build(self, position, orientation) -> None:
        b, c = self.bullet, self.config
        half = [s / 2 for s in c.palm_size_m]
        palm_col = b.createCollisionShape(p.GEOM_BOX, halfExtents=half,
                                          collisionFramePosition=[0, -half[1], 0])
        palm_vis = b.createVisualShape(p.GEOM_BOX, halfExtents=half, visualFramePosition=[0, -half[1], 0],
                                       rgbaColor=[0.25, 0.25, 0.28, 1])
        masses, cols, viss, pos, orns, parents, axes, inertial = [], [], [], [], [], [], [], []
        self.joint_finger: list[FingerSpec] = []
        self.joint_coupling: list[float] = []
        self.joint_stiffness: list[float] = []
        self.joint_limits: list[float] = []
        self.finger_links: dict[str, list[int]] = {}
        r = c.phalanx_radius_m
        for finger in c.fingers:
            ks = c.joint_stiffness(finger)
            cs = c.coupling(finger)
            links = []
            for i, (length, closed) in enumerate(zip(finger.lengths_m, finger.closed_rad)):
                sgn = finger.flex_sign
                centre = [sgn * length / 2, 0.0, 0.0]
                cols.append(b.createCollisionShape(p.GEOM_CAPSULE, radius=r, height=max(length - 2 * r, 0.001),
                                                   collisionFramePosition=centre,
                                                   collisionFrameOrientation=quaternion.about_axis(1, np.pi / 2)))
                viss.append(b.createVisualShape(p.GEOM_CAPSULE, radius=r, length=max(length - 2 * r, 0.001),
                                                visualFramePosition=centre,
                                                visualFrameOrientation=quaternion.about_axis(1, np.pi / 2),
                                                rgbaColor=[0.85, 0.85, 0.85, 1]))
                masses.append(c.phalanx_masses_kg[min(i, 2)])
                inertial.append(centre)
                if i == 0:
                    parents.append(0)
                    pos.append(list(finger.base_m))
                    orns.append(list(p.getQuaternionFromEuler([0.0, 0.0, sgn * finger.base_angle_rad])))
                else:
                    parents.append(len(masses) - 1)  # the previous link (1-based link index)
                    pos.append([sgn * finger.lengths_m[i - 1], 0.0, 0.0])
                    orns.append([0.0, 0.0, 0.0, 1.0])
                axes.append([0.0, 0.0, sgn])
                links.append(len(masses) - 1)
                self.joint_finger.append(finger)
                self.joint_coupling.append(cs[i])
                self.joint_stiffness.append(ks[i])
                self.joint_limits.append(closed)
            self.finger_links[finger.name] = links
        n = len(masses)
        self.body = b.createMultiBody(
            baseMass=c.palm_mass_kg, baseCollisionShapeIndex=palm_col, baseVisualShapeIndex=palm_vis,
            basePosition=list(position), baseOrientation=list(orientation),
            linkMasses=masses, linkCollisionShapeIndices=cols, linkVisualShapeIndices=viss,
            linkPositions=pos, linkOrientations=orns, linkInertialFramePositions=inertial,
            linkInertialFrameOrientations=[[0, 0, 0, 1]] * n, linkParentIndices=parents,
            linkJointTypes=[p.JOINT_REVOLUTE] * n, linkJointAxis=axes)
        b.changeDynamics(self.body, -1, lateralFriction=c.palm_friction, restitution=0.0,
                         activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING)
        for j in range(n):
            b.changeDynamics(self.body, j, lateralFriction=c.pad_friction, restitution=0.0,
                             spinningFriction=0.002, jointLowerLimit=0.0, jointUpperLimit=self.joint_limits[j],
                             jointDamping=c.joint_damping, linearDamping=0.0, angularDamping=0.0)
        self.joints = list(range(n))
        self._coupling = np.array(self.joint_coupling)
        self._stiffness = np.array(self.joint_stiffness)
        self._joint_actuator = [f.actuator for f in self.joint_finger]
        self.wrist = b.createConstraint(self.body, -1, -1, -1, p.JOINT_FIXED, [0, 0, 0], [0, 0, 0],
                                        list(position), childFrameOrientation=list(orientation))
        b.changeConstraint(self.wrist, list(position), list(orientation), maxForce=c.wrist_force_n)
        self.commanded = (np.asarray(position, float), np.asarray(orientation, float))
        self.update()

    # -- commands ------------------------------------------------------------------------------
    def move_to(self, position, orientation) -> None:
        """Command the palm frame to ``position`` (world, m; the positioning error is added) and
        ``orientation`` (quaternion xyzw)."""
        self.commanded = (np.asarray(position, float), np.asarray(orientation, float))
        target = self.commanded[0] + self.position_error
        self.bullet.changeConstraint(self.wrist, target.tolist(), list(orientation),
                                     maxForce=self.config.wrist_force_n)

    def set_targets(self, thumb: float | None = None, index: float | None = None,
                    mrl: float | None = None) -> None:
        """Actuator targets (rad), clipped to the Table 1 ranges; ``None`` keeps a target."""
        for name, value in (("thumb", thumb), ("index", index), ("mrl", mrl)):
            if value is not None:
                self.target[name] = float(np.clip(value, 0.0, ACTUATOR_MAX[name]))

    def update(self) -> None:
        """Advance the actuators one step towards their targets and set the tendon torques."""
        step = self.config.actuator_speed * self.dt
        for a in ACTUATORS:
            self.actuator[a] += float(np.clip(self.target[a] - self.actuator[a], -step, step))
        act = np.array([self.actuator[a] for a in self._joint_actuator])
        states = self.bullet.getJointStates(self.body, self.joints)
        q = np.array([s[0] for s in states])
        qd = np.array([s[1] for s in states])
        goal = self._coupling * act
        force = (self._stiffness * (np.abs(goal - q) + self.config.damping_time_s * np.abs(qd))
                 + self.config.band_preload_nm)
        self.bullet.setJointMotorControlArray(self.body, self.joints, p.POSITION_CONTROL,
                                              targetPositions=goal.tolist(), forces=force.tolist(),
                                              positionGains=[self.config.motor_gain] * len(self.joints))

    # -- state ---------------------------------------------------------------------------------
    def joint_positions(self) -> np.ndarray:
        return np.array([s[0] for s in self.bullet.getJointStates(self.body, self.joints)])

    def palm_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """World pose of the palm frame (position (3,), quaternion xyzw (4,))."""
        pos, orn = self.bullet.getBasePositionAndOrientation(self.body)
        return np.asarray(pos), np.asarray(orn)

    def joint_torques(self) -> np.ndarray:
        """Spring torques (N m) the tendon couplings apply now, one per joint."""
        act = np.array([self.actuator[a] for a in self._joint_actuator])
        return self._stiffness * (self._coupling * act - self.joint_positions())

    def contact_force(self, body: int) -> float:
        """Sum of normal contact forces (N) between the hand and ``body``."""
        return float(sum(c[9] for c in self.bullet.getContactPoints(self.body, body)))

    def finger_contact_forces(self, body: int) -> dict[str, float]:
        """Normal force (N) each finger (and the palm) applies to ``body``."""
        out = {name: 0.0 for name in self.finger_links}
        out["palm"] = 0.0
        owner = {link: name for name, links in self.finger_links.items() for link in links}
        for c in self.bullet.getContactPoints(self.body, body):
            out[owner.get(c[3], "palm")] += c[9]
        return out
