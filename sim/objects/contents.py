"""Containers whose contents move: seed 000's paper cup, water bottle and milk boxes, filled.

A filled object is one pybullet multibody. The base is the container (the shape of a rigid
preset of :mod:`sim.objects.registry`, or a rigid spec of its own) carrying the container and the part
of the contents that moves with it; the moving part of the contents is a point mass on a chain
of three joints without collision shapes, the standard equivalent-pendulum model of sloshing:

- ``heave``: prismatic along the container's z axis, a spring-damper (``heave_frequency_hz``,
  ``heave_damping_ratio``, preloaded so that the mass rests at the pivot when upright), soft
  end stops at ``±heave_limit_m``;
- ``swing_x``, ``swing_y``: revolute about the container's x and y axes through the pivot at
  ``pivot_height_m``; the mass hangs ``length_m`` below the pivot, viscous damping
  ``swing_damping_nms`` and soft end stops at ``±swing_limit_rad``.

So when the container accelerates or tilts, the mass swings and bounces: the weight shifts
in the container and the fingers feel it. The springs, dampers and end stops are joint torques
applied before every physics step by :meth:`FilledObject.hook` (registered on the world by
:meth:`FilledSpec.spawn`).

The wall is compliant: ``contact_stiffness_npm`` and ``contact_damping`` on the container
(Bullet combines them in series with the pads'). Fragile containers (the paper cup) have a
``crush_limit_n``: a normal force on one pad above it crushes the container (checked by the
task, :mod:`sim.tasks.routes`).

Sizes are those of the rigid presets; the split of the mass into container, rigid contents
and moving contents, the pendulum and spring parameters and the stiffness are chosen (the
seed gives only the total masses and says "half filled with water or chickpeas").
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import pybullet as p

from graspchain.config import require
from graspchain.errors import InputError
from sim.objects.base import ObjectSpec
from sim.quaternion import about_axis
from sim.objects.bottle import COLLISION_MARGIN_M, BottleSpec
from sim.objects.meshcache import convex_pieces_obj
from sim.objects.primitives import BoxSpec, FrustumSpec, _box_inertia
from sim.objects.registry import get as get_preset

HEAVE, SWING_X, SWING_Y = 0, 1, 2
_CHAIN_MASS_KG = 0.002     # the two massless-in-spirit links of the chain
_LIMIT_STIFFNESS = 40.0    # soft end stops: N m/rad (swing) per kg m^2 of the pendulum, see hook
_GRAVITY = 9.81


@dataclass(frozen=True)
class ContentsSpec:
    """The moving part of the contents (SI units; angles in radians; body frame of the container)."""

    moving_mass_kg: float
    pivot_height_m: float
    length_m: float
    swing_limit_rad: float = 0.6
    swing_damping_nms: float = 0.002
    heave_frequency_hz: float = 6.0
    heave_damping_ratio: float = 0.3
    heave_limit_m: float = 0.01

    def __post_init__(self) -> None:
        require(self.moving_mass_kg > 0, "moving_mass_kg", "a positive mass in kg", self.moving_mass_kg)
        require(self.pivot_height_m > 0, "pivot_height_m", "a positive height in m", self.pivot_height_m)
        require(0 < self.length_m < self.pivot_height_m, "length_m", "a length below the pivot height (m)",
                self.length_m)
        require(0 < self.swing_limit_rad < 1.5, "swing_limit_rad", "an angle in (0, 1.5) rad", self.swing_limit_rad)
        require(self.swing_damping_nms >= 0, "swing_damping_nms", "a non-negative damping", self.swing_damping_nms)
        require(self.heave_frequency_hz > 0, "heave_frequency_hz", "a positive frequency in Hz",
                self.heave_frequency_hz)
        require(self.heave_damping_ratio >= 0, "heave_damping_ratio", "a non-negative ratio",
                self.heave_damping_ratio)
        require(self.heave_limit_m > 0, "heave_limit_m", "a positive length in m", self.heave_limit_m)


@dataclass(frozen=True)
class FilledSpec:
    """A container filled to ``total_mass_kg`` with ``contents``. ``container`` is a rigid preset's
    name or rigid object file (:func:`sim.objects.registry.get`), or the rigid spec itself (a
    box, frustum or bottle; in an object file a nested ``[container]`` table): only its shape
    is used, its mass and friction are this spec's. ``crush_limit_n`` is ``None`` for sturdy
    containers."""

    name: str
    container: str | BoxSpec | FrustumSpec | BottleSpec
    total_mass_kg: float
    contents: ContentsSpec
    contact_stiffness_npm: float
    contact_damping: float
    lateral_friction: float
    crush_limit_n: float | None = None
    grasp_height_m: float = 0.0
    notes: str = ""

    def __post_init__(self) -> None:
        require(self.total_mass_kg > self.contents.moving_mass_kg, "total_mass_kg",
                "a mass above the moving contents' (kg)", self.total_mass_kg)
        require(self.contact_stiffness_npm > 0, "contact_stiffness_npm", "a positive stiffness in N/m",
                self.contact_stiffness_npm)
        require(self.contact_damping > 0, "contact_damping", "a positive damping", self.contact_damping)
        require(0 <= self.lateral_friction <= 10, "lateral_friction", "a friction in [0, 10]",
                self.lateral_friction)
        require(self.crush_limit_n is None or self.crush_limit_n > 0, "crush_limit_n",
                "a positive force in N or none", self.crush_limit_n)
        require(self.grasp_height_m > 0, "grasp_height_m", "a positive height in m", self.grasp_height_m)

    # -- geometry ------------------------------------------------------------------------------
    @property
    def shape(self) -> ObjectSpec:
        """The rigid spec giving the container's shape (the preset or file it names, or itself)."""
        return get_preset(self.container) if isinstance(self.container, str) else self.container

    @property
    def height_m(self) -> float:
        s = self.shape
        return float(s.size_m[2]) if isinstance(s, BoxSpec) else float(s.height_m)

    def width_at(self, z: float) -> float:
        """Width (m) of the container across the grasp axis (body y) at height ``z``."""
        s = self.shape
        if isinstance(s, BoxSpec):
            return float(s.size_m[1])
        return float(2 * s.radius_at(z))

    @property
    def grasp_width_m(self) -> float:
        """The widest width under the pads when grasped at ``grasp_height_m`` (26 mm pads)."""
        zs = np.linspace(self.grasp_height_m - 0.013, self.grasp_height_m + 0.013, 27)
        return float(max(self.width_at(z) for z in zs))

    @property
    def rigid_mass_kg(self) -> float:
        return self.total_mass_kg - self.contents.moving_mass_kg

    def _rigid_mass_properties(self) -> tuple[np.ndarray, np.ndarray]:
        """Centre of mass (3,) and diagonal inertia (3,) of the base (container + rigid contents)."""
        s, m = self.shape, self.rigid_mass_kg
        if isinstance(s, BoxSpec):
            return np.array([0, 0, s.size_m[2] / 2]), np.array(_box_inertia(m, s.size_m))
        if isinstance(s, FrustumSpec):
            _, com, inertia = dataclasses.replace(s, mass=m).mass_properties()
            return com, inertia
        if isinstance(s, BottleSpec):
            fill = (m - s.empty_mass_kg) / (s.capacity_m3 * s.liquid_density_kgpm3)
            if not 0 <= fill <= 1:
                raise InputError(f"{self.name}: rigid mass {m:.3f} kg does not fit the bottle "
                                 f"(expected {s.empty_mass_kg:.3f}..{s.empty_mass_kg + s.capacity_m3 * 1000:.3f} kg)")
            _, com, inertia = s.replace(fill_level=float(fill)).mass_properties()
            return com, inertia
        raise InputError(f"{self.name}: container {s.name!r} is not a box, frustum or bottle")

    def _shapes(self, bullet, rgba) -> tuple[int, int]:
        s = self.shape
        color = list(rgba if rgba is not None else s.rgba)
        if isinstance(s, BoxSpec):
            half = [v / 2 for v in s.size_m]
            col = bullet.createCollisionShape(p.GEOM_BOX, halfExtents=half, collisionFramePosition=[0, 0, half[2]])
            vis = bullet.createVisualShape(p.GEOM_BOX, halfExtents=half, visualFramePosition=[0, 0, half[2]],
                                           rgbaColor=color)
            return col, vis
        if isinstance(s, BottleSpec):
            col = bullet.createCollisionShape(p.GEOM_MESH, fileName=convex_pieces_obj(s.collision_pieces()))
            verts, idx, normals, uvs = s.visual_mesh()
            vis = bullet.createVisualShape(p.GEOM_MESH, vertices=verts.tolist(), indices=idx.tolist(),
                                           normals=normals.tolist(), uvs=uvs.tolist(), rgbaColor=color)
            return col, vis
        # frustum: one hull shrunk by the collision margin, as FrustumSpec.build does
        n = s.segments
        ang = np.arange(n) * 2 * np.pi / n
        scale = np.sqrt(2 * np.pi / (n * np.sin(2 * np.pi / n)))
        mg = COLLISION_MARGIN_M
        rings = [np.c_[(r * scale - mg) * np.cos(ang), (r * scale - mg) * np.sin(ang), np.full(n, z)]
                 for z, r in ((mg, s.bottom_radius_m), (s.height_m - mg, s.top_radius_m))]
        col = bullet.createCollisionShape(p.GEOM_MESH, fileName=convex_pieces_obj([np.vstack(rings)]))
        vis = bullet.createVisualShape(p.GEOM_CYLINDER, radius=(s.bottom_radius_m + s.top_radius_m) / 2,
                                       length=s.height_m, visualFramePosition=[0, 0, s.height_m / 2],
                                       rgbaColor=color)
        return col, vis

    # -- building ------------------------------------------------------------------------------
    def spawn(self, world, position, yaw: float = 0.0, rgba=None) -> "FilledObject":
        """Create the object in ``world`` with its base centre at ``position`` (world, m), rotated
        by ``yaw`` about world z; register its contents' hook; return the handle."""
        b, c = world.bullet, self.contents
        col, vis = self._shapes(b, rgba)
        com, inertia = self._rigid_mass_properties()
        r_mass = 0.012  # the moving mass as a small sphere's inertia
        link_inertia = [_CHAIN_MASS_KG * 1e-4] * 3
        body = b.createMultiBody(
            baseMass=self.rigid_mass_kg, baseCollisionShapeIndex=col, baseVisualShapeIndex=vis,
            basePosition=[float(v) for v in position], baseOrientation=about_axis(2, yaw),
            baseInertialFramePosition=com.tolist(),
            linkMasses=[_CHAIN_MASS_KG, _CHAIN_MASS_KG, c.moving_mass_kg],
            linkCollisionShapeIndices=[-1, -1, -1], linkVisualShapeIndices=[-1, -1, -1],
            linkPositions=[[0, 0, c.pivot_height_m], [0, 0, 0], [0, 0, 0]],
            linkOrientations=[[0, 0, 0, 1]] * 3,
            linkInertialFramePositions=[[0, 0, 0], [0, 0, 0], [0, 0, -c.length_m]],
            linkInertialFrameOrientations=[[0, 0, 0, 1]] * 3,
            linkParentIndices=[0, 1, 2],
            linkJointTypes=[p.JOINT_PRISMATIC, p.JOINT_REVOLUTE, p.JOINT_REVOLUTE],
            linkJointAxis=[[0, 0, 1], [1, 0, 0], [0, 1, 0]])
        b.changeDynamics(body, -1, localInertiaDiagonal=inertia.tolist(), lateralFriction=self.lateral_friction,
                         spinningFriction=0.001, rollingFriction=0.0, restitution=0.0,
                         contactStiffness=self.contact_stiffness_npm, contactDamping=self.contact_damping,
                         linearDamping=0.0, angularDamping=0.0,
                         activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING)
        sphere = 0.4 * c.moving_mass_kg * r_mass ** 2
        for link, diag in ((HEAVE, link_inertia), (SWING_X, link_inertia), (SWING_Y, [sphere] * 3)):
            b.changeDynamics(body, link, localInertiaDiagonal=diag, linearDamping=0.0, angularDamping=0.0,
                             jointDamping=0.0)
            b.setJointMotorControl2(body, link, p.VELOCITY_CONTROL, targetVelocity=0, force=0)
        obj = FilledObject(self, world, body)
        world.add_step_hook(obj.hook)
        return obj


class FilledObject:
    """A spawned :class:`FilledSpec`: the body id and the contents' joint torques."""

    def __init__(self, spec: FilledSpec, world, body: int):
        self.spec = spec
        self.world = world
        self.body = body
        c = spec.contents
        m = c.moving_mass_kg + 2 * _CHAIN_MASS_KG
        self._k_heave = m * (2 * np.pi * c.heave_frequency_hz) ** 2
        self._c_heave = 2 * c.heave_damping_ratio * np.sqrt(self._k_heave * m)
        self._preload = m * world.config.gravity_mps2
        self._k_swing_limit = _LIMIT_STIFFNESS * c.moving_mass_kg * c.length_m * world.config.gravity_mps2
        self._k_heave_limit = 20 * self._k_heave

    def hook(self) -> None:
        """Spring, damper and end-stop forces of the contents' joints for the next step."""
        b, c = self.world.bullet, self.spec.contents
        (qh, vh, *_), (qx, vx, *_), (qy, vy, *_) = b.getJointStates(self.body, [HEAVE, SWING_X, SWING_Y])
        f_heave = -self._k_heave * qh - self._c_heave * vh + self._preload * self._up_z()
        over = abs(qh) - c.heave_limit_m
        if over > 0:
            f_heave -= np.sign(qh) * self._k_heave_limit * over
        torques = []
        for q, v in ((qx, vx), (qy, vy)):
            t = -c.swing_damping_nms * v
            over = abs(q) - c.swing_limit_rad
            if over > 0:
                t -= np.sign(q) * self._k_swing_limit * over
            torques.append(t)
        b.setJointMotorControlArray(self.body, [HEAVE, SWING_X, SWING_Y], p.TORQUE_CONTROL,
                                    forces=[float(f_heave), float(torques[0]), float(torques[1])])

    def _up_z(self) -> float:
        """World z component of the container's up axis (the heave spring's preload follows it)."""
        _, orn = self.world.bullet.getBasePositionAndOrientation(self.body)
        x, y, _, _ = orn
        return float(1 - 2 * (x * x + y * y))

    def contents_offset(self) -> np.ndarray:
        """Position (3,) of the moving mass in the container frame relative to its rest point
        (m): how far the weight has shifted."""
        c = self.spec.contents
        qh, qx, qy = (s[0] for s in self.world.bullet.getJointStates(self.body, [HEAVE, SWING_X, SWING_Y]))
        L = c.length_m
        # the mass at R_x(qx) R_y(qy) (0, 0, -L) below the heaved pivot; at rest (0, 0, -L)
        return np.array([-L * np.sin(qy), L * np.cos(qy) * np.sin(qx),
                         L - L * np.cos(qy) * np.cos(qx) + qh])

    def pose(self) -> tuple[np.ndarray, np.ndarray]:
        """World pose of the container's body frame (base centre), as :func:`sim.objects.base.base_pose`."""
        from sim.objects.base import base_pose

        return base_pose(self.world.bullet, self.body)


def _seed000() -> dict[str, FilledSpec]:
    chosen = "mass split, pendulum, springs, wall stiffness chosen"
    specs = [
        FilledSpec(name="paper-cup", container="paper-cup", total_mass_kg=0.31,
                   contents=ContentsSpec(moving_mass_kg=0.12, pivot_height_m=0.07, length_m=0.025,
                                         swing_limit_rad=0.5, swing_damping_nms=0.004,
                                         heave_frequency_hz=8.0, heave_damping_ratio=0.6, heave_limit_m=0.006),
                   contact_stiffness_npm=15000.0, contact_damping=150.0, lateral_friction=0.45,
                   crush_limit_n=14.0, grasp_height_m=0.075,  # pad top 88 ± 4 mm: under the 95 mm rim
                   notes="seed 000: 310 g paper cup filled with grain (grain shifts, heavily damped); " + chosen),
        FilledSpec(name="water-bottle", container="water-bottle", total_mass_kg=0.60,
                   contents=ContentsSpec(moving_mass_kg=0.22, pivot_height_m=0.12, length_m=0.05,
                                         swing_limit_rad=0.6, swing_damping_nms=0.002,
                                         heave_frequency_hz=6.0, heave_damping_ratio=0.3, heave_limit_m=0.01),
                   contact_stiffness_npm=60000.0, contact_damping=300.0, lateral_friction=0.6,
                   grasp_height_m=0.141,
                   notes="seed 000: 600 g PET bottle of water (92 % of its 631 ml); " + chosen),
        FilledSpec(name="small-milk-box", container="small-milk-box", total_mass_kg=0.66,
                   contents=ContentsSpec(moving_mass_kg=0.30, pivot_height_m=0.11, length_m=0.055,
                                         swing_limit_rad=0.6, swing_damping_nms=0.003,
                                         heave_frequency_hz=5.0, heave_damping_ratio=0.3, heave_limit_m=0.012),
                   contact_stiffness_npm=50000.0, contact_damping=300.0, lateral_friction=0.5,
                   grasp_height_m=0.16,
                   notes="seed 000: 660 g 1 l carton, 63 % full of water; " + chosen),
        FilledSpec(name="big-milk-box", container="big-milk-box", total_mass_kg=0.80,
                   contents=ContentsSpec(moving_mass_kg=0.40, pivot_height_m=0.12, length_m=0.065,
                                         swing_limit_rad=0.6, swing_damping_nms=0.004,
                                         heave_frequency_hz=4.5, heave_damping_ratio=0.3, heave_limit_m=0.015),
                   contact_stiffness_npm=50000.0, contact_damping=300.0, lateral_friction=0.5,
                   grasp_height_m=0.195,
                   notes="seed 000: 800 g 2 l carton, 36 % full of water; " + chosen),
    ]
    return {s.name: s for s in specs}


FILLED: dict[str, FilledSpec] = _seed000()


def get(name: str) -> FilledSpec:
    """The filled object called ``name``, or the one in object file ``name`` (family ``filled``,
    see :mod:`sim.objects.files`); :class:`InputError` listing the known names otherwise."""
    if name in FILLED:
        return FILLED[name]
    from sim.objects.files import is_object_file, load_object  # files imports this module

    if is_object_file(name):
        return load_object(name, ("filled",))
    raise InputError(f"unknown filled object {name!r}: expected one of {', '.join(sorted(FILLED))} "
                     "or an object file (.toml)")
