"""The under-actuated soft gripper of seed 003 on an XYZ stage.

One actuator, two fingers, closing along world y:

* the **left finger** (y−) is straight and rigid, with a soft pad on its inner face and a short
  fingernail at its tip that protrudes 8 mm towards the other finger, 30 mm above its tip;
* the **right finger** (y+) has a proximal segment and a distal segment joined by a passive
  revolute joint (axis world −x, so a positive angle swings the fingertip inwards, towards the
  left finger). A torsion spring (explicit torque ``-k (q - q_rest) - c q̇`` every step; the
  joint motor is disabled) holds it at a small inward pre-bend ``q_rest``. When the fingertip is
  pressed on the table the contact force bends the joint further and a **ratchet** (pawl on
  teeth every ``tooth_deg``) keeps it from springing back: the joint's lower limit follows the
  highest tooth passed. The pawl is lifted (the finger springs straight) when the gripper is
  opened to its release width or beyond (:meth:`SoftGripper.set_width`). Straight fingers give
  the parallel mode; a bent right finger with a straight left one gives the pinching mode; a
  strongly bent finger folds round an object (enveloping).
* **soft pads**: the fluid-filled rubber pads of the real gripper are modelled as compliant
  contacts on the finger links (``contactStiffness``/``contactDamping``; stiffness in N/m of
  penetration) with rubber friction.

The actuator drives both finger sliders symmetrically from one width command (position
control with a force limit: a blocked finger presses with at most ``grip_force_n``). The
palm hangs from an XYZ linear stage: three prismatic joints from a fixed mount, stiff position
control with a speed limit (a motorised stage). The gripper position is the centre of the palm's
underside, where both fingers are attached; fingers hang ``finger_length_m`` below it.

Frames: world z up; the gripper does not rotate. Units SI.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pybullet as p

from graspchain.config import require

# link indices of the multibody
X, Y, Z, LEFT, RIGHT, DISTAL, CAP, PINCH = range(8)


@dataclass(frozen=True)
class SoftGripperConfig:
    """Geometry (m), masses (kg), actuation and contact parameters of :class:`SoftGripper`."""

    finger_width_m: float = 0.020          # along x
    finger_thickness_m: float = 0.006      # along y
    left_length_m: float = 0.100           # palm underside to the left fingertip
    finger_length_m: float = 0.080         # palm underside to the right fingertip (straight, cap included)
    proximal_length_m: float = 0.045       # right finger: palm to the passive joint
    cap_length_m: float = 0.004            # smooth cap at the right fingertip
    cap_friction: float = 0.1
    nail_length_m: float = 0.008           # left fingernail: protrusion towards +y
    nail_thickness_m: float = 0.002
    nail_height_m: float = 0.030           # nail top edge above the left fingertip
    palm_size_m: tuple[float, float, float] = (0.030, 0.100, 0.020)
    max_width_m: float = 0.090             # inner faces apart when fully open
    release_width_m: float = 0.085         # opening to this width or more lifts the ratchet pawl
    finger_mass_kg: float = 0.03
    grip_force_n: float = 6.0              # actuator force limit per finger slider
    finger_speed_mps: float = 0.02
    stage_force_n: float = 300.0
    stage_speed_mps: float = 0.03
    spring_nm_per_rad: float = 0.06        # passive joint torsion spring
    spring_damping_nms: float = 0.0005
    rest_angle_deg: float = 8.0            # inward pre-bend of the distal segment
    max_angle_deg: float = 85.0
    tooth_deg: float = 5.0                 # ratchet pitch
    pad_stiffness_npm: float = 3.0e4       # soft pad: contact stiffness (N/m)
    pad_damping_nspm: float = 60.0
    pad_friction: float = 1.2
    pinch_pad_radius_m: float = 0.003      # right finger: round soft pinch pad facing the nail
    pinch_pad_protrusion_m: float = 0.003  # its protrusion beyond the distal segment's inner face
    pinch_spin_m: float = 0.003            # torsional friction of a pad contact (spinningFriction, m)
    pinch_stiffness_npm: float = 1.0e4     # the pinch pad is the softest part of the fluid bag
    pinch_damping_nspm: float = 20.0
    pinch_viscous_ms: float = 1e-4         # viscous torsional friction of the fluid pad: N·m per (N·rad/s)
    nail_tip_protrusion_m: float = 0.0005  # the nail's rounded tip stands this far beyond its end

    def __post_init__(self) -> None:
        for name in ("finger_width_m", "finger_thickness_m", "left_length_m", "finger_length_m", "proximal_length_m",
                     "nail_length_m", "nail_thickness_m", "nail_height_m", "cap_length_m", "cap_friction", "max_width_m", "release_width_m", "finger_mass_kg",
                     "grip_force_n", "finger_speed_mps", "stage_force_n", "stage_speed_mps", "spring_nm_per_rad",
                     "tooth_deg", "pad_stiffness_npm", "pad_damping_nspm", "pad_friction", "pinch_pad_radius_m",
                     "pinch_pad_protrusion_m", "pinch_spin_m", "nail_tip_protrusion_m", "pinch_stiffness_npm",
                     "pinch_damping_nspm"):
            require(getattr(self, name) > 0, name, "a positive number", getattr(self, name))
        require(self.proximal_length_m < self.finger_length_m, "proximal_length_m",
                "shorter than finger_length_m", self.proximal_length_m)
        require(0 < self.release_width_m <= self.max_width_m, "release_width_m", "in (0, max_width_m]",
                self.release_width_m)
        require(0 <= self.rest_angle_deg < self.max_angle_deg <= 90, "rest_angle_deg/max_angle_deg",
                "0 <= rest < max <= 90 degrees", (self.rest_angle_deg, self.max_angle_deg))
        depth = self.nail_depth_m - self.proximal_length_m
        require(self.pinch_pad_radius_m <= depth <= self.distal_length_m - self.cap_length_m - self.pinch_pad_radius_m,
                "nail_height_m", "a nail level within the right finger's distal segment (the pinch pad faces it)",
                self.nail_height_m)

    @property
    def distal_length_m(self) -> float:
        """Joint to fingertip, cap included."""
        return self.finger_length_m - self.proximal_length_m

    @property
    def nail_depth_m(self) -> float:
        """Palm underside to the nail's mid-plane (the level of the pinch pad on the straight finger)."""
        return self.left_length_m - self.nail_height_m + self.nail_thickness_m / 2


def _box(bullet, half, pos, rgba, visual=True):
    col = bullet.createCollisionShape(p.GEOM_BOX, halfExtents=half, collisionFramePosition=pos)
    vis = bullet.createVisualShape(p.GEOM_BOX, halfExtents=half, visualFramePosition=pos, rgbaColor=rgba) \
        if visual else -1
    return col, vis


class SoftGripper:
    """The gripper built in ``world`` with its stage mount at ``mount`` (world, m).

    ``position`` (3,) is the palm underside centre in world coordinates. Commands set targets
    (:meth:`move_to`, :meth:`set_width`); the world's steps move the joints there (a step hook
    applies the spring and the ratchet). Use :meth:`settle` / :meth:`wait_until_reached` to run.
    """

    PAD_RGBA = (0.04, 0.04, 0.045, 1.0)     # black rubber: low infrared albedo
    BODY_RGBA = (0.08, 0.08, 0.09, 1.0)     # black anodised frame

    def __init__(self, world, position, width_m: float | None = None,
                 config: SoftGripperConfig = SoftGripperConfig()):
        self.world = world
        self.config = c = config
        b = world.bullet
        self.mount = np.asarray(position, dtype=float).copy()
        fw, ft, fl, pl = c.finger_width_m / 2, c.finger_thickness_m / 2, c.left_length_m, c.proximal_length_m
        dl = c.distal_length_m
        palm_col, palm_vis = _box(b, [s / 2 for s in c.palm_size_m], [0, 0, c.palm_size_m[2] / 2], self.BODY_RGBA)
        # left finger: bar with its inner face at the link origin (y = 0); the nail sits on the inner
        # face with its top edge nail_height_m above the fingertip
        # the nail's end is rounded in the middle: a small sphere standing nail_tip_protrusion_m beyond it,
        # so that a face pressed on the nail touches it at one point (the rotation pivot)
        nail_z = -fl + c.nail_height_m - c.nail_thickness_m / 2
        tip_r = c.nail_thickness_m / 2
        halves = [[fw, ft, fl / 2], [fw, c.nail_length_m / 2, c.nail_thickness_m / 2]]
        frames = [[0, -ft, -fl / 2], [0, c.nail_length_m / 2, nail_z],
                  [0, c.nail_length_m + c.nail_tip_protrusion_m - tip_r, nail_z]]
        lcol = b.createCollisionShapeArray(shapeTypes=[p.GEOM_BOX] * 2 + [p.GEOM_SPHERE],
                                           halfExtents=halves + [[0, 0, 0]], radii=[0, 0, tip_r],
                                           collisionFramePositions=frames)
        lvis = b.createVisualShapeArray(shapeTypes=[p.GEOM_BOX] * 2 + [p.GEOM_SPHERE],
                                        halfExtents=halves + [[0, 0, 0]], radii=[0, 0, tip_r],
                                        visualFramePositions=frames, rgbaColors=[self.PAD_RGBA] * 3)
        rcol, rvis = _box(b, [fw, ft, pl / 2], [0, ft, -pl / 2], self.PAD_RGBA)
        bar = dl - c.cap_length_m
        dcol, dvis = _box(b, [fw, ft, bar / 2], [0, 0, -bar / 2], self.PAD_RGBA)
        ccol, cvis = _box(b, [fw, ft, c.cap_length_m / 2], [0, 0, -c.cap_length_m / 2], self.BODY_RGBA)
        # pinch pad: a round soft pad on the distal segment's inner face, level with the nail when the
        # finger is straight; its centre lies radius - protrusion behind the face
        pr = c.pinch_pad_radius_m
        pcol = b.createCollisionShape(p.GEOM_SPHERE, radius=pr)
        pvis = b.createVisualShape(p.GEOM_SPHERE, radius=pr, rgbaColor=self.PAD_RGBA)
        q0 = np.radians(c.rest_angle_deg)
        pinch_y = -ft - c.pinch_pad_protrusion_m + pr
        pinch_depth = (c.nail_depth_m - pl - pinch_y * np.sin(q0)) / np.cos(q0)  # level with the nail at rest
        w0 = c.max_width_m if width_m is None else float(width_m)
        m = c.finger_mass_kg
        mr = m / c.finger_length_m
        self.body = b.createMultiBody(
            baseMass=0, baseCollisionShapeIndex=-1, baseVisualShapeIndex=-1, basePosition=self.mount.tolist(),
            linkMasses=[0.2, 0.2, 0.3, m, mr * pl, mr * bar, mr * c.cap_length_m, 0.001],
            linkCollisionShapeIndices=[-1, -1, palm_col, lcol, rcol, dcol, ccol, pcol],
            linkVisualShapeIndices=[-1, -1, palm_vis, lvis, rvis, dvis, cvis, pvis],
            linkPositions=[[0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0], [0, ft, -pl], [0, 0, -bar],
                           [0, pinch_y, -pinch_depth]],
            linkOrientations=[[0, 0, 0, 1]] * 8,
            linkInertialFramePositions=[[0, 0, 0]] * 8,
            linkInertialFrameOrientations=[[0, 0, 0, 1]] * 8,
            linkParentIndices=[0, 1, 2, 3, 3, 5, 6, 6],
            linkJointTypes=[p.JOINT_PRISMATIC] * 5 + [p.JOINT_REVOLUTE, p.JOINT_FIXED, p.JOINT_FIXED],
            linkJointAxis=[[1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 1, 0], [0, 1, 0], [-1, 0, 0], [0, 0, 1], [0, 0, 1]])
        self.q_rest = np.radians(c.rest_angle_deg)
        self.q_max = np.radians(c.max_angle_deg)
        self._tooth = np.radians(c.tooth_deg)
        inertia = lambda mass, sx, sy, sz: [mass * (sy * sy + sz * sz) / 12, mass * (sx * sx + sz * sz) / 12,  # noqa: E731
                                           mass * (sx * sx + sy * sy) / 12]
        b.changeDynamics(self.body, LEFT, localInertiaDiagonal=inertia(m, 2 * fw, 2 * ft, fl))
        b.changeDynamics(self.body, RIGHT, localInertiaDiagonal=inertia(m * pl / c.finger_length_m, 2 * fw, 2 * ft, pl))
        # the distal segment's inertia about its joint is what the spring sees; its COM sits at the joint
        # frame here, so give it the inertia of a bar about its end (ml^2/3) to keep the swing realistic
        md = mr * bar
        b.changeDynamics(self.body, DISTAL, localInertiaDiagonal=[md * bar * bar / 3, md * bar * bar / 3,
                                                                  md * (2 * fw) ** 2 / 12])
        b.changeDynamics(self.body, CAP, localInertiaDiagonal=inertia(mr * c.cap_length_m, 2 * fw, 2 * ft, bar))
        b.changeDynamics(self.body, PINCH, localInertiaDiagonal=[0.4 * 0.001 * pr * pr] * 3)
        for link in (LEFT, RIGHT, DISTAL, PINCH):
            b.changeDynamics(self.body, link, lateralFriction=c.pad_friction, spinningFriction=0.002,
                             contactStiffness=c.pad_stiffness_npm, contactDamping=c.pad_damping_nspm,
                             frictionAnchor=1)
        # the pad's contact patch also resists tilting (rolling friction, same length as the twist)
        b.changeDynamics(self.body, PINCH, spinningFriction=c.pinch_spin_m, rollingFriction=c.pinch_spin_m,
                         contactStiffness=c.pinch_stiffness_npm, contactDamping=c.pinch_damping_nspm)
        b.changeDynamics(self.body, CAP, lateralFriction=c.cap_friction)
        b.changeDynamics(self.body, Z, lateralFriction=0.5)
        for link in range(8):
            b.changeDynamics(self.body, link, linearDamping=0.0, angularDamping=0.0, jointDamping=0.0,
                             activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING)
        # passive joint: motor off, spring by torque; ratchet = moving lower joint limit
        b.setJointMotorControl2(self.body, DISTAL, p.VELOCITY_CONTROL, force=0.0)
        b.resetJointState(self.body, DISTAL, self.q_rest)
        self._lock = self.q_rest
        self._engaged = True
        self._apply_lock()
        self._target = np.zeros(3)
        self._width = w0
        b.resetJointState(self.body, LEFT, -w0 / 2)
        b.resetJointState(self.body, RIGHT, w0 / 2)
        self._command_stage()
        self._command_fingers()
        world.add_step_hook(self._hook)

    # -- per-step mechanics ------------------------------------------------------------------------
    def _apply_lock(self) -> None:
        self.world.bullet.changeDynamics(self.body, DISTAL, jointLowerLimit=float(self._lock),
                                         jointUpperLimit=float(self.q_max))

    def _hook(self) -> None:
        b, c = self.world.bullet, self.config
        q, qd = b.getJointState(self.body, DISTAL)[:2]
        if not self._engaged and q < self.q_rest + self._tooth / 2:
            self._engaged = True  # the released finger is back at rest: the pawl drops in again
        if self._engaged:
            teeth = np.floor((q - self.q_rest) / self._tooth + 1e-9)
            lock = min(self.q_rest + teeth * self._tooth, self.q_max)
            if lock > self._lock + 1e-12:
                self._lock = lock
                self._apply_lock()
                if self._width < self.min_width():
                    self._width = self.min_width()
                    self._command_fingers()
        tau = -c.spring_nm_per_rad * (q - self.q_rest) - c.spring_damping_nms * qd
        b.setJointMotorControl2(self.body, DISTAL, p.TORQUE_CONTROL, force=float(tau))
        if c.pinch_viscous_ms > 0:
            self._pad_viscosity()

    def _pad_viscosity(self) -> None:
        """The fluid pad's viscous torsional friction (the ``mu_d`` term of the seed's eq. 9): a body
        twisting on the pinch pad about the contact normal feels ``-c f_n (w_body - w_pad) . n``
        along the normal, ``f_n`` the pad's normal force of the last step."""
        b, c = self.world.bullet, self.config
        contacts = b.getContactPoints(bodyA=self.body, linkIndexA=PINCH)
        if not contacts:
            return
        w_pad = np.asarray(b.getLinkState(self.body, PINCH, computeLinkVelocity=1)[7])
        for body in {pt[2] for pt in contacts}:
            pts = [pt for pt in contacts if pt[2] == body]
            fn = sum(pt[9] for pt in pts)
            n = np.asarray(pts[0][7])
            w = np.asarray(b.getBaseVelocity(body)[1]) if pts[0][4] == -1 else \
                np.asarray(b.getLinkState(body, pts[0][4], computeLinkVelocity=1)[7])
            twist = float((w - w_pad) @ n)
            torque = -c.pinch_viscous_ms * fn * twist * n
            if pts[0][4] == -1:
                b.applyExternalTorque(body, -1, torque.tolist(), p.WORLD_FRAME)

    # -- commands ----------------------------------------------------------------------------------
    def _command_stage(self) -> None:
        c = self.config
        for j in (X, Y, Z):
            self.world.bullet.setJointMotorControl2(self.body, j, p.POSITION_CONTROL, targetPosition=float(self._target[j]),
                                                    force=c.stage_force_n, maxVelocity=c.stage_speed_mps,
                                                    positionGain=0.2, velocityGain=1.0)

    def _command_fingers(self) -> None:
        c = self.config
        for j, sign in ((LEFT, -1.0), (RIGHT, 1.0)):
            self.world.bullet.setJointMotorControl2(self.body, j, p.POSITION_CONTROL,
                                                    targetPosition=float(sign * self._width / 2),
                                                    force=c.grip_force_n, maxVelocity=c.finger_speed_mps,
                                                    positionGain=0.2, velocityGain=1.0)

    def move_to(self, position) -> None:
        """Stage target: palm underside centre at ``position`` (world, m)."""
        self._target = np.asarray(position, dtype=float) - self.mount
        self._command_stage()

    def move_by(self, delta) -> None:
        self.move_to(self.target + np.asarray(delta, dtype=float))

    def min_width(self) -> float:
        """Closest the fingers can come at the current ratchet angle: a bent right finger reaches
        inwards and meets the left finger (the mechanical stop of the closing)."""
        c = self.config
        q = self._lock
        reach = c.distal_length_m * np.sin(q) + c.finger_thickness_m / 2 * (1 - np.cos(q))
        return float(min(max(0.0, reach - c.finger_thickness_m / 2) + 0.001, c.max_width_m))

    def set_width(self, width_m: float) -> None:
        """Actuator target: inner faces ``width_m`` apart, clipped to [:meth:`min_width`,
        ``max_width_m``]. Opening to ``release_width_m`` or more lifts the ratchet pawl."""
        c = self.config
        self._width = float(np.clip(width_m, 0.0, c.max_width_m))
        if self._width >= c.release_width_m - 1e-9:
            self.release_ratchet()
        self._width = max(self._width, self.min_width())
        self._command_fingers()

    def release_ratchet(self) -> None:
        """Lift the pawl: the spring returns the distal segment to its rest angle, where the pawl
        drops in again."""
        self._lock = self.q_rest
        self._engaged = False
        self._apply_lock()

    # -- state (the gripper's own encoders) --------------------------------------------------------
    @property
    def target(self) -> np.ndarray:
        return self._target + self.mount

    @property
    def commanded_width(self) -> float:
        return self._width

    @property
    def position(self) -> np.ndarray:
        b = self.world.bullet
        return self.mount + np.array([b.getJointState(self.body, j)[0] for j in (X, Y, Z)])

    @property
    def width(self) -> float:
        b = self.world.bullet
        return float(b.getJointState(self.body, RIGHT)[0] - b.getJointState(self.body, LEFT)[0])

    @property
    def finger_angle(self) -> float:
        """Passive joint angle (rad, positive = bent inwards)."""
        return float(self.world.bullet.getJointState(self.body, DISTAL)[0])

    @property
    def ratchet_angle(self) -> float:
        """Angle the pawl currently holds (rad); ``rest_angle`` when released."""
        return float(self._lock)

    @property
    def ratchet_locked(self) -> bool:
        return self._lock > self.q_rest + 1e-9

    def fingertip_positions(self) -> tuple[np.ndarray, np.ndarray]:
        """World positions of the left and right fingertip (bottom centre of each finger's tip)."""
        b = self.world.bullet
        st = b.getLinkState(self.body, LEFT, computeForwardKinematics=True)
        left = np.asarray(st[4]) + [0, 0, -self.config.left_length_m]
        st = b.getLinkState(self.body, CAP, computeForwardKinematics=True)
        R = np.asarray(b.getMatrixFromQuaternion(st[5])).reshape(3, 3)
        right = np.asarray(st[4]) + R @ [0, 0, -self.config.cap_length_m]
        return left, right

    def reached(self, tol_m: float = 5e-4) -> bool:
        return bool(np.all(np.abs(self.position - self.target) < tol_m))

    def links(self) -> tuple[int, ...]:
        """Links that touch objects: left finger, right proximal, right distal, right cap, pinch pad."""
        return (LEFT, RIGHT, DISTAL, CAP, PINCH)

    def remove(self) -> None:
        self.world.remove_step_hook(self._hook)
        self.world.bullet.removeBody(self.body)
