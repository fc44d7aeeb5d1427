"""A three-fingertip hand under an object-level impedance controller (Li et al., seed 002).

The hand is a floating palm (no arm) held in the world by a force-limited fixed constraint, with
three fingertips. Each fingertip is a sphere (radius 15 mm, about a BioTac) at the end of three
prismatic joints along the palm's x, y and z axes, so a fingertip translates freely in the
**hand frame** and never rotates relative to the palm. The joints are force controlled
(``TORQUE_CONTROL`` on a prismatic joint is a force): the joint forces of finger i are the
hand-frame components of the Cartesian force ``F_i`` below.

Hand frame: origin at the grasp centre, x the opposition axis (towards finger 3, the thumb),
z the palm's up axis, y = z × x. Finger 1 and finger 2 oppose the thumb side by side at
lateral offsets −s and +s. All positions q_i are fingertip (sphere) centres in the hand frame,
metres; forces in newtons; stiffness in N/m.

Controller (every physics step), with the virtual frame (VF) centre ``c = (q_1 + q_2 + q_3) / 3``:

- grasp springs: ``F_i^g = −K_i (d_i − L_i) u_i − D_g,i (u_i · (q̇_i − ċ)) u_i``, with
  ``d_i = |q_i − c|``, ``u_i = (q_i − c) / d_i``, grasp stiffness ``K_i`` and rest length
  ``L_i`` (the controller's parameters); ``D_g,i = 2 ζ sqrt(K_i m_i)``.
- VF translation: ``F_i^c = (−K_c (c − c_d) − D_c ċ) / 3`` with ``c_d`` latched by :meth:`hold`.
- VF orientation: the VF rotation ``R_vf`` (x towards the thumb from the midpoint of fingers
  1 and 2, z normal to the fingertip triangle) is held at ``R_d`` by a torque
  ``τ = −K_r θ − D_r ω`` (``θ`` the rotation vector of ``R_vf R_dᵀ``), distributed as
  ``F_i^r = a × r_i`` with ``r_i = q_i − c`` and ``a = M⁻¹ τ``, ``M = Σ (|r_i|² I − r_i r_iᵀ)``
  (the least-norm forces giving that torque); ``ω = M⁻¹ Σ r_i × (q̇_i − ċ)``.
- grasp shape: the fingertips' offsets in the desired VF frame, latched with ``R_d`` by
  :meth:`hold` (or :meth:`latch_shape`), are held by springs acting only across the radial
  direction, ``F_i^s = −K_s P_i (r_i − R_d r_i^d) −
  D_s P_i (q̇_i − ċ)`` with ``P_i = I − u_i u_iᵀ`` (the springs between the fingertips and the
  virtual object of Wimböck's intrinsically passive controller; without them the radial
  springs of fingers 1 and 2, which point to the centroid and not along the surface normal,
  slide the two fingers together). Finger 1's is off while it explores.
- finger damping ``−D_f (q̇_i − ċ)`` and gravity compensation ``−m_j g`` per joint (the mass
  each joint carries times gravity in the hand frame).
- local exploration (finger 1 only, when a target ``p*`` is set): a fingertip impedance
  ``F_1^e = P (K_e (p* − q_1) − D_e q̇_1)`` with ``P = I − n nᵀ`` the projection on the
  contact tangent plane (``n`` the contact normal given with the target). While finger 1
  explores, fingers 2 and 3 hold their positions ``q_i⁰`` at the start of the exploration
  (their shape springs act on ``q_i − q_i⁰``), the VF centre target follows finger 1
  (``c_d + (q_1 − q_1⁰) / 3``) and the orientation spring is off; :meth:`latch_shape`
  afterwards makes the new configuration the held one.

Each ``F_i`` is clipped to ``max_force_n``. With an object between the fingertips, ``d_i`` stays
above ``L_i`` and the grip force of finger i is about ``K_i (d_i − L_i)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pybullet as p

from graspchain.config import require
from graspchain.errors import InputError
from graspchain.tripod import FINGERTIP_RADIUS_M, Preshape, preshape_fingertips, rest_lengths_of  # noqa: F401

N_FINGERS = 3
JOINTS_PER_FINGER = 3


@dataclass(frozen=True)
class ImpedanceHandConfig:
    """Physical and controller constants of the hand (SI units)."""

    fingertip_radius_m: float = FINGERTIP_RADIUS_M
    fingertip_mass_kg: float = 0.04
    link_mass_kg: float = 0.005
    palm_mass_kg: float = 0.5
    pad_friction: float = 1.0
    vf_stiffness_npm: float = 300.0
    vf_damping_nspm: float = 4.0
    vf_rot_stiffness_nmprad: float = 0.3
    vf_rot_damping_nmsprad: float = 0.004
    shape_stiffness_npm: float = 400.0
    shape_damping_nspm: float = 2.0
    grasp_damping_ratio: float = 0.5
    finger_damping_nspm: float = 0.6
    explore_stiffness_npm: float = 1500.0
    explore_damping_nspm: float = 5.0
    max_force_n: float = 15.0
    base_max_force_n: float = 500.0

    def __post_init__(self) -> None:
        for name in ("fingertip_radius_m", "fingertip_mass_kg", "link_mass_kg", "palm_mass_kg", "max_force_n",
                     "base_max_force_n"):
            require(getattr(self, name) > 0, name, "a positive number", getattr(self, name))
        for name in ("vf_stiffness_npm", "vf_damping_nspm", "vf_rot_stiffness_nmprad", "vf_rot_damping_nmsprad",
                     "shape_stiffness_npm", "shape_damping_nspm",
                     "grasp_damping_ratio", "finger_damping_nspm", "explore_stiffness_npm", "explore_damping_nspm"):
            require(getattr(self, name) >= 0, name, "a non-negative number", getattr(self, name))
        require(0 <= self.pad_friction <= 10, "pad_friction", "a friction in [0, 10]", self.pad_friction)


def _cross3(a, b) -> list:
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _unit3(a) -> list:
    n = max(math.sqrt(a[0] ** 2 + a[1] ** 2 + a[2] ** 2), 1e-12)
    return [x / n for x in a]


def _matvec3(A, v) -> list:
    return [A[i][0] * v[0] + A[i][1] * v[1] + A[i][2] * v[2] for i in range(3)]


def _matmul3t(A, B) -> list:
    """``A Bᵀ`` for 3 x 3 nested lists."""
    return [[sum(A[i][k] * B[j][k] for k in range(3)) for j in range(3)] for i in range(3)]


def _inv3(M) -> list:
    (a, b, c), (d, e, f), (g, h, i) = M
    A, B, C = e * i - f * h, -(d * i - f * g), d * h - e * g
    det = a * A + b * B + c * C
    if abs(det) < 1e-18:
        det = 1e-18
    return [[A / det, -(b * i - c * h) / det, (b * f - c * e) / det],
            [B / det, (a * i - c * g) / det, -(a * f - c * d) / det],
            [C / det, -(a * h - b * g) / det, (a * e - b * d) / det]]


def _rotvec(R) -> list:
    """Rotation vector (axis times angle, rad) of a rotation matrix (nested lists)."""
    cos = min(1.0, max(-1.0, (R[0][0] + R[1][1] + R[2][2] - 1.0) / 2.0))
    angle = math.acos(cos)
    w = [R[2][1] - R[1][2], R[0][2] - R[2][0], R[1][0] - R[0][1]]
    s = 0.5 if angle < 1e-6 else angle / (2.0 * math.sin(angle))
    return [x * s for x in w]


def _vf_rotation3(q) -> list:
    x = _unit3([q[2][k] - (q[0][k] + q[1][k]) / 2.0 for k in range(3)])
    z = _cross3([q[1][k] - q[0][k] for k in range(3)], [q[2][k] - q[0][k] for k in range(3)])
    zx = z[0] * x[0] + z[1] * x[1] + z[2] * x[2]
    z = _unit3([z[k] - zx * x[k] for k in range(3)])
    y = _cross3(z, x)
    return [[x[i], y[i], z[i]] for i in range(3)]


def vf_rotation(q) -> np.ndarray:
    """Virtual-frame rotation (3, 3) (columns x, y, z in the hand frame) of fingertips ``q`` (3, 3):
    x from the midpoint of fingers 1 and 2 towards the thumb, z normal to the fingertip triangle."""
    return np.asarray(_vf_rotation3(np.asarray(q, dtype=float).tolist()))


class ImpedanceHand:
    """The hand in ``world``: palm at ``base_position`` (world, m) with orientation
    ``base_orientation`` (quaternion xyzw), fingertips placed at ``fingertips`` (3, 3, hand frame).

    Parameters are set with :meth:`set_stiffness` / :meth:`set_rest_lengths`; :meth:`hold`
    latches the virtual frame's desired pose. The controller runs as a step hook of ``world``.
    """

    def __init__(self, world, fingertips, *, base_position=(0.0, 0.0, 0.3), base_orientation=(0, 0, 0, 1),
                 config: ImpedanceHandConfig = ImpedanceHandConfig()):
        self.world = world
        self.config = config
        b = self.bullet = world.bullet
        q0 = np.asarray(fingertips, dtype=float)
        if q0.shape != (3, 3) or not np.all(np.isfinite(q0)):
            raise InputError(f"ImpedanceHand: fingertips must be a finite (3, 3) array in metres, got {q0.shape}")
        self.base_position = np.asarray(base_position, dtype=float)
        self.base_orientation = np.asarray(base_orientation, dtype=float)
        self.R = np.asarray(b.getMatrixFromQuaternion(self.base_orientation.tolist())).reshape(3, 3)
        cfg = config
        r = cfg.fingertip_radius_m
        sphere_col = b.createCollisionShape(p.GEOM_SPHERE, radius=r)
        sphere_vis = b.createVisualShape(p.GEOM_SPHERE, radius=r, rgbaColor=[0.95, 0.8, 0.3, 1.0])
        palm_vis = b.createVisualShape(p.GEOM_BOX, halfExtents=[0.01, 0.01, 0.01], rgbaColor=[0.3, 0.3, 0.3, 1])
        masses, cols, viss, parents, axes = [], [], [], [], []
        for f in range(N_FINGERS):
            for j, axis in enumerate(np.eye(3)):
                last = j == JOINTS_PER_FINGER - 1
                masses.append(cfg.fingertip_mass_kg if last else cfg.link_mass_kg)
                cols.append(sphere_col if last else -1)
                viss.append(sphere_vis if last else -1)
                parents.append(0 if j == 0 else f * JOINTS_PER_FINGER + j)  # 0 = palm, k = link k-1
                axes.append(axis.tolist())
        n = len(masses)
        self.body = b.createMultiBody(
            baseMass=cfg.palm_mass_kg, baseCollisionShapeIndex=-1, baseVisualShapeIndex=palm_vis,
            basePosition=self.base_position.tolist(), baseOrientation=self.base_orientation.tolist(),
            linkMasses=masses, linkCollisionShapeIndices=cols, linkVisualShapeIndices=viss,
            linkPositions=[[0, 0, 0]] * n, linkOrientations=[[0, 0, 0, 1]] * n,
            linkInertialFramePositions=[[0, 0, 0]] * n, linkInertialFrameOrientations=[[0, 0, 0, 1]] * n,
            linkParentIndices=parents, linkJointTypes=[p.JOINT_PRISMATIC] * n, linkJointAxis=axes)
        sphere_inertia = 0.4 * cfg.fingertip_mass_kg * r * r
        b.changeDynamics(self.body, -1, linearDamping=0.0, angularDamping=0.0,
                         activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING)
        for k in range(n):
            last = k % JOINTS_PER_FINGER == JOINTS_PER_FINGER - 1
            kwargs = dict(linearDamping=0.0, angularDamping=0.0, jointDamping=0.0,
                          localInertiaDiagonal=[sphere_inertia] * 3 if last else [1e-6] * 3)
            if last:
                kwargs.update(lateralFriction=cfg.pad_friction, spinningFriction=0.001, rollingFriction=0.0,
                              restitution=0.0)
            b.changeDynamics(self.body, k, **kwargs)
        self.joints = list(range(n))
        self.tip_links = [f * JOINTS_PER_FINGER + JOINTS_PER_FINGER - 1 for f in range(N_FINGERS)]
        for k, value in enumerate(q0.ravel()):
            b.resetJointState(self.body, k, float(value), 0.0)
        b.setJointMotorControlArray(self.body, self.joints, p.VELOCITY_CONTROL, forces=[0.0] * n)
        self.constraint = b.createConstraint(self.body, -1, -1, -1, p.JOINT_FIXED, [0, 0, 0], [0, 0, 0],
                                             self.base_position.tolist(), [0, 0, 0, 1],
                                             self.base_orientation.tolist())
        b.changeConstraint(self.constraint, maxForce=cfg.base_max_force_n)
        # mass carried by joint j of a finger (x carries all three links, z only the fingertip)
        carried = np.array([2 * cfg.link_mass_kg + cfg.fingertip_mass_kg,
                            cfg.link_mass_kg + cfg.fingertip_mass_kg, cfg.fingertip_mass_kg])
        self._carried = carried.tolist()
        self._tip_mass = float(carried[0])  # mass moved along the hand x axis (the largest), for damping
        self._g_hand = (self.R.T @ np.array([0.0, 0.0, -world.config.gravity_mps2])).tolist()
        # outward pad normals (hand frame): each pad faces the grasp centre from its preshape position
        pads = -q0.copy()
        pads[:, 2] = 0.0
        self.pad_normals = pads / np.maximum(np.linalg.norm(pads, axis=1, keepdims=True), 1e-9)
        self.stiffness = np.zeros(3)
        self.rest_length = rest_lengths_of(q0)
        self.c_d: np.ndarray | None = None
        self.R_d: np.ndarray | None = None
        self.explore_target: np.ndarray | None = None
        self.explore_normal: np.ndarray | None = None
        self.last_forces = [[0.0] * 3 for _ in range(3)]
        world.add_step_hook(self._control)

    # -- parameters ----------------------------------------------------------------------------
    def set_stiffness(self, K) -> None:
        """Grasp stiffness ``K_i`` (3,) N/m (non-negative)."""
        K = np.asarray(K, dtype=float).reshape(3)
        if not np.all(np.isfinite(K)) or np.any(K < 0):
            raise InputError(f"ImpedanceHand: stiffness must be three non-negative N/m values, got {K.tolist()}")
        self.stiffness = K.copy()

    def set_rest_lengths(self, L) -> None:
        """Rest lengths ``L_i`` (3,) m: the controller's desired fingertip-to-VF distances."""
        L = np.asarray(L, dtype=float).reshape(3)
        if not np.all(np.isfinite(L)) or np.any(L < 0):
            raise InputError(f"ImpedanceHand: rest lengths must be three non-negative metres, got {L.tolist()}")
        self.rest_length = L.copy()

    def hold(self) -> None:
        """Latch the current VF centre and orientation as the desired VF pose, and the grasp shape."""
        q, _ = self.state()
        self.c_d = q.mean(axis=0)
        self._c_d = self.c_d.tolist()
        self.latch_shape()

    def latch_shape(self) -> None:
        """Latch the current VF orientation as ``R_d`` and the fingertips' offsets in it as the
        shape springs' targets (the VF centre target stays)."""
        q, _ = self.state()
        self.R_d = vf_rotation(q)
        self._R_d = self.R_d.tolist()
        self._shape = ((q - q.mean(axis=0)) @ self.R_d).tolist()

    def set_explore_target(self, target, normal) -> None:
        """Finger-1 fingertip impedance towards ``target`` (3,) hand frame, acting in the plane
        normal to ``normal`` (3,) (the contact normal, hand frame)."""
        n = np.asarray(normal, dtype=float).reshape(3)
        if self.explore_target is None:
            self._explore_q0 = self.state()[0].tolist()
        self.explore_target = np.asarray(target, dtype=float).reshape(3).copy()
        self.explore_normal = n / max(np.linalg.norm(n), 1e-9)
        self._explore_t = self.explore_target.tolist()
        self._explore_n = self.explore_normal.tolist()

    def clear_explore_target(self) -> None:
        """End the exploration; the VF centre target keeps the shift finger 1 gave it."""
        if self.explore_target is not None and self.c_d is not None:
            q, _ = self.state()
            self.c_d = self.c_d + (q[0] - np.asarray(self._explore_q0[0])) / 3.0
            self._c_d = self.c_d.tolist()
        self.explore_target = None
        self.explore_normal = None

    def move_base(self, position, orientation=None) -> None:
        """Move the palm's constraint target (world position m, quaternion xyzw)."""
        self.base_position = np.asarray(position, dtype=float)
        if orientation is not None:
            self.base_orientation = np.asarray(orientation, dtype=float)
            self.R = np.asarray(self.bullet.getMatrixFromQuaternion(self.base_orientation.tolist())).reshape(3, 3)
            self._g_hand = (self.R.T @ np.array([0.0, 0.0, -self.world.config.gravity_mps2])).tolist()
        self.bullet.changeConstraint(self.constraint, self.base_position.tolist(),
                                     jointChildFrameOrientation=self.base_orientation.tolist(),
                                     maxForce=self.config.base_max_force_n)

    # -- state ---------------------------------------------------------------------------------
    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """Fingertip centres and velocities in the hand frame: two (3, 3) arrays (m, m/s)."""
        js = self.bullet.getJointStates(self.body, self.joints)
        q = np.array([s[0] for s in js]).reshape(3, 3)
        qd = np.array([s[1] for s in js]).reshape(3, 3)
        return q, qd

    def fingertips_world(self) -> np.ndarray:
        """Fingertip centres (3, 3) in the world frame, m."""
        pos, orn = self.bullet.getBasePositionAndOrientation(self.body)
        R = np.asarray(self.bullet.getMatrixFromQuaternion(orn)).reshape(3, 3)
        q, _ = self.state()
        return np.asarray(pos) + q @ R.T

    def to_hand(self, v_world) -> np.ndarray:
        """A world direction (…, 3) expressed in the hand frame (commanded palm orientation)."""
        return np.asarray(v_world) @ self.R

    def distances(self) -> np.ndarray:
        """Current fingertip-to-VF distances ``d_i`` (3,), m."""
        q, _ = self.state()
        return rest_lengths_of(q)

    # -- controller ----------------------------------------------------------------------------
    def compute_forces(self, q, qd) -> np.ndarray:
        """The controller's Cartesian fingertip forces (3, 3) in the hand frame (see module doc)
        for fingertip centres ``q`` (3, 3) m and velocities ``qd`` (3, 3) m/s."""
        q = [list(map(float, row)) for row in np.asarray(q).reshape(3, 3)]
        qd = [list(map(float, row)) for row in np.asarray(qd).reshape(3, 3)]
        return np.asarray(self._forces(q, qd))

    def _forces(self, q: list, qd: list) -> list:
        # Plain-float arithmetic: this runs every physics step and numpy's per-call cost on
        # 3-vectors would dominate the simulation time.
        cfg = self.config
        c = [(q[0][k] + q[1][k] + q[2][k]) / 3.0 for k in range(3)]
        cd = [(qd[0][k] + qd[1][k] + qd[2][k]) / 3.0 for k in range(3)]
        r = [[q[i][k] - c[k] for k in range(3)] for i in range(3)]
        rel = [[qd[i][k] - cd[k] for k in range(3)] for i in range(3)]
        F, U = [], []
        for i in range(3):
            d = math.sqrt(r[i][0] ** 2 + r[i][1] ** 2 + r[i][2] ** 2)
            u = [x / max(d, 1e-9) for x in r[i]]
            U.append(u)
            K = float(self.stiffness[i])
            Dg = 2.0 * cfg.grasp_damping_ratio * math.sqrt(K * self._tip_mass)
            spring = -K * (d - float(self.rest_length[i])) - Dg * (u[0] * rel[i][0] + u[1] * rel[i][1] + u[2] * rel[i][2])
            F.append([spring * u[k] - cfg.finger_damping_nspm * rel[i][k] for k in range(3)])
        exploring = self.explore_target is not None
        if self.c_d is not None:
            for i in range(3):
                if exploring:
                    if i == 0:
                        continue  # finger 1 follows its fingertip impedance
                    e = [q[i][k] - self._explore_q0[i][k] for k in range(3)]  # fingers 2, 3 stay put
                else:
                    target = _matvec3(self._R_d, self._shape[i])
                    e = [r[i][k] - target[k] for k in range(3)]
                eu = e[0] * U[i][0] + e[1] * U[i][1] + e[2] * U[i][2]
                vu = rel[i][0] * U[i][0] + rel[i][1] * U[i][1] + rel[i][2] * U[i][2]
                for k in range(3):
                    F[i][k] += (-cfg.shape_stiffness_npm * (e[k] - eu * U[i][k])
                                - cfg.shape_damping_nspm * (rel[i][k] - vu * U[i][k]))
            for k in range(3):
                ref = self._c_d[k] + ((q[0][k] - self._explore_q0[0][k]) / 3.0 if exploring else 0.0)
                fc = (-cfg.vf_stiffness_npm * (c[k] - ref) - cfg.vf_damping_nspm * cd[k]) / 3.0
                for i in range(3):
                    F[i][k] += fc
        if self.c_d is not None and not exploring:
            rr = sum(x * x for row in r for x in row)
            M = [[(rr if a == b else 0.0) - sum(r[i][a] * r[i][b] for i in range(3)) for b in range(3)] for a in range(3)]
            Minv = _inv3(M)
            h = [0.0, 0.0, 0.0]
            for i in range(3):
                x = _cross3(r[i], rel[i])
                h = [h[k] + x[k] for k in range(3)]
            omega = _matvec3(Minv, h)
            theta = _rotvec(_matmul3t(_vf_rotation3(q), self._R_d))
            tau = [-cfg.vf_rot_stiffness_nmprad * theta[k] - cfg.vf_rot_damping_nmsprad * omega[k] for k in range(3)]
            a = _matvec3(Minv, tau)
            for i in range(3):
                x = _cross3(a, r[i])
                F[i] = [F[i][k] + x[k] for k in range(3)]
        if exploring:
            n = self._explore_n
            e = [cfg.explore_stiffness_npm * (self._explore_t[k] - q[0][k]) - cfg.explore_damping_nspm * qd[0][k]
                 for k in range(3)]
            en = e[0] * n[0] + e[1] * n[1] + e[2] * n[2]
            F[0] = [F[0][k] + e[k] - en * n[k] for k in range(3)]
        for i in range(3):
            norm = math.sqrt(F[i][0] ** 2 + F[i][1] ** 2 + F[i][2] ** 2)
            if norm > cfg.max_force_n:
                F[i] = [x * cfg.max_force_n / norm for x in F[i]]
        return F

    def _control(self) -> None:
        js = self.bullet.getJointStates(self.body, self.joints)
        q = [[js[3 * i + k][0] for k in range(3)] for i in range(3)]
        qd = [[js[3 * i + k][1] for k in range(3)] for i in range(3)]
        F = self._forces(q, qd)
        self.last_forces = F
        g = self._g_hand
        tau = [F[i][k] - self._carried[k] * g[k] for i in range(3) for k in range(3)]
        self.bullet.setJointMotorControlArray(self.body, self.joints, p.TORQUE_CONTROL, forces=tau)

    def remove(self) -> None:
        """Stop the controller (the bodies stay)."""
        self.world.remove_step_hook(self._control)


@dataclass(frozen=True)
class FingertipContact:
    """What one fingertip feels from one object (hand frame; all zero without contact).

    ``normal_force_n``: sum of the contact normal forces (N). ``tangential_force`` (3,): the
    friction force on the fingertip (N). ``point`` (3,): force-weighted contact point on the
    fingertip (m). ``normal`` (3,): unit contact normal pointing from the object into the
    fingertip. ``slip_velocity`` (3,): tangential velocity of the object's surface relative to
    the fingertip at the contact point (m/s). ``n_points``: contact points Bullet reported.
    """

    normal_force_n: float
    tangential_force: np.ndarray
    point: np.ndarray
    normal: np.ndarray
    slip_velocity: np.ndarray
    n_points: int

    @property
    def in_contact(self) -> bool:
        return self.n_points > 0 and self.normal_force_n > 1e-6


def fingertip_contacts(hand: ImpedanceHand, body: int) -> list[FingertipContact]:
    """The three fingertips' contacts with ``body`` from the last physics step."""
    b = hand.bullet
    pos, orn = b.getBasePositionAndOrientation(hand.body)
    R = np.asarray(b.getMatrixFromQuaternion(orn)).reshape(3, 3)
    origin = np.asarray(pos)
    obj_com = np.asarray(b.getBasePositionAndOrientation(body)[0])
    v_lin, v_ang = (np.asarray(v) for v in b.getBaseVelocity(body))
    _, qd = hand.state()
    out = []
    points = b.getContactPoints(bodyA=hand.body, bodyB=body)
    for f, link in enumerate(hand.tip_links):
        mine = [c for c in points if c[3] == link]
        fn, ft, wp, wn = 0.0, np.zeros(3), np.zeros(3), np.zeros(3)
        for c in mine:
            n_b = np.asarray(c[7])  # contact normal on B (object), pointing towards A (fingertip)
            force = float(c[9])
            friction = c[10] * np.asarray(c[11]) + c[12] * np.asarray(c[13])
            fn += force
            ft += friction
            wp += force * np.asarray(c[5])
            wn += force * n_b
        if fn > 1e-9:
            point_w = wp / fn
            normal_w = wn / max(np.linalg.norm(wn), 1e-12)
            v_obj = v_lin + np.cross(v_ang, point_w - obj_com)
            v_tip = R @ qd[f]
            rel = v_obj - v_tip
            rel -= np.dot(rel, normal_w) * normal_w
            out.append(FingertipContact(fn, R.T @ ft, R.T @ (point_w - origin), R.T @ normal_w, R.T @ rel, len(mine)))
        else:
            out.append(FingertipContact(0.0, np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3), len(mine)))
    return out
