"""Squeezable bottles: a rigid core carrying the liquid plus compliant wall staves on spring joints.

Model (body frame of the bottle: origin at the centre of the base, z up, metres):

- The profile is a :class:`~sim.objects.bottle.BottleSpec` (so every rigid preset has a
  squeezable twin). The body between ``band_low_m`` and the shoulder is the *squeezable band*;
  it is cut into ``rings`` x ``sectors`` wall staves (``rings`` height bands, ``sectors``
  angular sectors). Base and shoulder/neck stay rigid: they belong to the core (the base link).
- Each stave is a link on a prismatic joint along its radial direction. Joint coordinate
  ``q`` = outward displacement (m); the wall rests at ``q = 0`` (the upper limit: a pressurised
  PET wall does not bulge outward under finger loads) and can be pushed in to
  ``q = -travel_m`` (the lower limit, where the wall would touch the opposite wall).
- The wall's restoring force for an inward deflection ``d = -q`` follows the measured shape of a
  thin PET wall under a finger load: linear up to the buckling deflection, then a soft
  post-buckling branch (the wall *gives way*)::

      F(d) = preload + k d                                  d <= d_b
      F(d) = preload + k d_b + post_ratio * k (d - d_b)     d >  d_b

  ``k`` is the preset's ``wall_stiffness_npm`` times ``stiffness_scale`` (3: the preset value
  is for a finger-sized patch, a stave spans the whole band). The default is one ring of 8
  vertical staves (no ring edges for fingertips to catch on; docs/bottle.md). The law is applied by a force-limited position
  motor on each stave joint (target 0, force limit F(d) re-set before every step): the motor is
  a constraint, so the spring is stable at 1/240 s even for light staves, and a stave pushed by
  a finger deflects until the finger force equals F(d).
- The liquid is mass in the core: total mass and centre of mass are the rigid preset's (fill
  level included); each stave carries ``stave_mass_kg`` (the wall and the liquid layer that moves
  with it) and the core the rest, placed so the total centre of mass is unchanged.
- Functional limit: the bottle is open for pouring, so a wall pushed in by more than
  ``squirt_deflection_m`` anywhere makes liquid squirt out of the mouth (and creases PET); the
  task scores that as a failure. The default (8 mm, twice the buckling deflection) is about a
  third of a 0.5 l bottle's waist radius: a dent that deep displaces more than the few
  millilitres of head space a full open bottle has in its neck. The limit applies to the
  *sustained* dent: each stave's deflection low-passed with ``dent_time_constant_s`` (50 ms).
  A fingertip or the palm striking a light stave makes the contact solver push it in by up to
  7 mm for one 4 ms step, decaying within about 20 steps (measured on the juice box: 7.0 mm
  under a 2.9 N contact whose static dent is 0.35 mm); such a blip displaces liquid for a
  few milliseconds, too briefly to push it up through the neck, and is a solver transient,
  not a squeeze. The raw maximum is kept for diagnostics (``max_deflection_m``).

Why this model and not soft contact or an FEM soft body: compliant contact makes the whole
surface soft (the bottle sinks into the table too) and has no buckling; pybullet's FEM soft
bodies penetrate rigid fingers and explode (see ``notes/pybullet.md``). Spring staves give a
local, measurable force-deflection curve (``bench/bottle.py`` measures it per preset) and a
wall that gives way under a squeeze.
"""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass

import numpy as np
import pybullet as p

from graspchain.config import require
from sim.objects.base import base_pose
from sim.objects.bottle import COLLISION_MARGIN_M, BottleSpec
from sim.objects.meshcache import convex_pieces_obj, visual_obj
from sim.objects.registry import PRESETS
from sim.objects.registry import get as get_preset

SEED001_BOTTLES = ("bottle-a", "bottle-b", "bottle-c", "bottle-d", "bottle-e", "juice-box")


@dataclass(frozen=True)
class WallModel:
    """Compliant-wall parameters (lengths m, forces N). See the module docstring for the law."""

    sectors: int = 8
    rings: int = 1
    band_low_m: float = 0.006
    thickness_m: float = 0.008
    buckle_deflection_m: float = 0.004
    post_ratio: float = 0.2
    stiffness_scale: float = 3.0
    preload_n: float = 0.3
    travel_m: float = 0.012
    squirt_deflection_m: float = 0.008
    stave_mass_kg: float = 0.006
    stave_damping: float = 0.2
    dent_time_constant_s: float = 0.05

    def __post_init__(self) -> None:
        require(4 <= self.sectors <= 16, "sectors", "an integer in [4, 16]", self.sectors)
        require(1 <= self.rings <= 8, "rings", "an integer in [1, 8]", self.rings)
        require(0 < self.band_low_m < 0.1, "band_low_m", "a height in (0, 0.1) m", self.band_low_m)
        require(0.002 <= self.thickness_m <= 0.02, "thickness_m", "a thickness in [0.002, 0.02] m",
                self.thickness_m)
        require(0 < self.buckle_deflection_m < self.travel_m, "buckle_deflection_m",
                "a deflection in (0, travel_m)", self.buckle_deflection_m)
        require(0 <= self.post_ratio <= 1, "post_ratio", "a ratio in [0, 1]", self.post_ratio)
        require(self.preload_n >= 0, "preload_n", "a non-negative force in N", self.preload_n)
        require(0 < self.travel_m <= 0.03, "travel_m", "a travel in (0, 0.03] m", self.travel_m)
        require(0 < self.squirt_deflection_m <= self.travel_m, "squirt_deflection_m",
                "a deflection in (0, travel_m]", self.squirt_deflection_m)
        require(self.stiffness_scale > 0, "stiffness_scale", "a positive factor", self.stiffness_scale)
        require(self.stave_mass_kg > 0, "stave_mass_kg", "a positive mass in kg", self.stave_mass_kg)
        require(0 < self.dent_time_constant_s <= 1, "dent_time_constant_s", "a time in (0, 1] s",
                self.dent_time_constant_s)

    def force(self, deflection_m, stiffness_npm: float) -> np.ndarray:
        """Restoring force (N) of one stave at inward deflections ``deflection_m`` (m)."""
        d = np.clip(np.asarray(deflection_m, dtype=float), 0.0, None)
        db = self.buckle_deflection_m
        lin = stiffness_npm * np.minimum(d, db)
        post = self.post_ratio * stiffness_npm * np.clip(d - db, 0.0, None)
        return self.preload_n + lin + post


@dataclass(frozen=True)
class SqueezableBottle:
    """A squeezable twin of a rigid :class:`BottleSpec` (``bottle``) with wall model ``wall``."""

    bottle: BottleSpec
    wall: WallModel = WallModel()

    def __post_init__(self) -> None:
        require(isinstance(self.bottle, BottleSpec), "bottle", "a BottleSpec", type(self.bottle).__name__)
        require(self.band_high_m - self.band_low_m >= 0.02 * self.wall.rings, "wall.rings",
                "rings at least 2 cm tall", self.wall.rings)

    @classmethod
    def from_preset(cls, name: str, wall: WallModel | None = None) -> "SqueezableBottle":
        spec = get_preset(name)
        if not isinstance(spec, BottleSpec):
            from graspchain.errors import InputError

            raise InputError(f"object {name!r} is not a bottle: expected one of {', '.join(SEED001_BOTTLES)}")
        return cls(spec, wall or WallModel())

    def replace(self, **changes) -> "SqueezableBottle":
        return dataclasses.replace(self, **changes)

    # -- geometry ------------------------------------------------------------------------------
    @property
    def name(self) -> str:
        return self.bottle.name

    @property
    def stiffness_npm(self) -> float:
        """Radial stiffness of one stave (N/m): the preset's ``wall_stiffness_npm`` (a finger-sized
        patch) times ``wall.stiffness_scale`` (a stave spans the whole squeezable band)."""
        return self.bottle.wall_stiffness_npm * self.wall.stiffness_scale

    @property
    def band_low_m(self) -> float:
        return max(self.wall.band_low_m, self.bottle.base_fillet_m + 0.002)

    @property
    def band_high_m(self) -> float:
        return self.bottle.shoulder_height_m

    def ring_edges(self) -> np.ndarray:
        """``(rings + 1,)`` heights (m) of the ring boundaries."""
        return np.linspace(self.band_low_m, self.band_high_m, self.wall.rings + 1)

    def stave_angles(self) -> np.ndarray:
        """``(sectors,)`` centre angle (rad) of each sector about the bottle axis."""
        return (np.arange(self.wall.sectors) + 0.5) * 2 * np.pi / self.wall.sectors

    def _slices_between(self, z0: float, z1: float) -> list[tuple[float, float, float, float]]:
        out = []
        for a, b, _, _ in self.bottle.slices():
            lo, hi = max(a, z0), min(b, z1)
            if hi - lo > 1e-5:
                r = self.bottle.radius_at(np.array([lo, hi]))
                out.append((lo, hi, float(r[0]), float(r[1])))
        return out

    def stave_pieces(self, ring: int, sector: int, arc_points: int = 5) -> list[np.ndarray]:
        """Convex point sets (bottle frame, rest pose) of one stave: per profile slice, the outer
        arc (shrunk by the hull margin) and the inner chord ``thickness_m`` further in."""
        z_edges = self.ring_edges()
        half = np.pi / self.wall.sectors
        phi = self.stave_angles()[sector]
        ang = phi + np.linspace(-half, half, arc_points)
        m = COLLISION_MARGIN_M
        pieces = []
        for z0, z1, r0, r1 in self._slices_between(z_edges[ring], z_edges[ring + 1]):
            pts = []
            for z, r in ((z0, r0), (z1, r1)):
                ro = max(r - m, 0.002)
                ri = max(ro - self.wall.thickness_m, 0.001)
                pts.append(np.c_[ro * np.cos(ang), ro * np.sin(ang), np.full(arc_points, z)])
                pts.append(np.c_[ri * np.cos(ang[[0, -1]]), ri * np.sin(ang[[0, -1]]), np.full(2, z)])
            pieces.append(np.vstack(pts))
        return pieces

    def core_pieces(self) -> list[np.ndarray]:
        """Convex point sets of the rigid parts: base (below the band) and shoulder and neck
        (above it), built like the rigid bottle's slices."""
        n = self.bottle.ring_segments
        ang = np.arange(n) * 2 * np.pi / n
        scale = np.sqrt(2 * np.pi / (n * np.sin(2 * np.pi / n)))
        m = COLLISION_MARGIN_M
        pieces = []
        for z_lo, z_hi in ((m, self.band_low_m), (self.band_high_m, self.bottle.height_m - m)):
            for z0, z1, r0, r1 in self._slices_between(z_lo, z_hi):
                rings = [np.c_[max(rr * scale - m, 0.0005) * np.cos(ang), max(rr * scale - m, 0.0005) * np.sin(ang),
                               np.full(n, zc)] for zc, rr in ((z0, r0), (z1, r1))]
                pieces.append(np.vstack(rings))
        return pieces

    def stave_area_m2(self, ring: int) -> float:
        """Outer area (m²) of one stave of ``ring``."""
        z = np.linspace(*self.ring_edges()[ring:ring + 2], 50)
        return float(np.trapezoid(self.bottle.radius_at(z), z) * 2 * np.pi / self.wall.sectors)

    # -- mass ----------------------------------------------------------------------------------
    def mass_layout(self):
        """Cached :meth:`_compute_mass_layout`."""
        return _mass_layout(self)

    def _compute_mass_layout(self):
        """``(core mass, core COM (3,), core inertia diag (3,), stave mass, stave COMs (n, 3))``
        in the bottle frame; staves ordered ring-major (ring, sector)."""
        M, com, inertia = self.bottle.mass_properties()
        ms = self.wall.stave_mass_kg
        z_edges = self.ring_edges()
        coms = []
        for k in range(self.wall.rings):
            zc = 0.5 * (z_edges[k] + z_edges[k + 1])
            rc = float(self.bottle.radius_at(zc)) - 0.5 * self.wall.thickness_m
            for phi in self.stave_angles():
                coms.append([rc * np.cos(phi), rc * np.sin(phi), zc])
        coms = np.asarray(coms)
        n = len(coms)
        require(M - n * ms > 0.2 * M, "wall.stave_mass_kg", f"staves lighter than 80 % of {M:.3f} kg in all",
                ms)
        mc = M - n * ms
        core_com = (M * com - ms * coms.sum(axis=0)) / mc
        # parallel-axis bookkeeping: subtract the staves' share of the inertia about the total COM
        d = coms - com
        stave_i = ms * np.array([np.sum(d[:, 1] ** 2 + d[:, 2] ** 2), np.sum(d[:, 0] ** 2 + d[:, 2] ** 2),
                                 np.sum(d[:, 0] ** 2 + d[:, 1] ** 2)])
        shift = mc * np.array([np.sum((core_com - com)[[1, 2]] ** 2), np.sum((core_com - com)[[0, 2]] ** 2),
                               np.sum((core_com - com)[[0, 1]] ** 2)])
        core_i = np.maximum(inertia - stave_i - shift, 0.2 * inertia)
        return mc, core_com, core_i, ms, coms

    @property
    def mass_kg(self) -> float:
        return self.bottle.mass_kg

    def headspace_m3(self) -> float:
        """Air volume above the liquid in the upright bottle (m³), neck included."""
        return self.bottle.capacity_m3 * (1 - self.bottle.fill_level)

    # -- building ------------------------------------------------------------------------------
    def geometry_files(self) -> tuple[str, tuple[str, ...], str]:
        """``(core OBJ, stave OBJs (ring-major), visual OBJ)`` paths in the mesh cache, computed
        once per process and spec."""
        return _geometry_files(self)

    def build(self, bullet, position, yaw: float = 0.0, rgba=None, visual: bool = True) -> "PlacedSqueezable":
        """Create the bottle with its base centre at ``position`` (world, m), rotated ``yaw`` about
        z (``visual=False``: no visual shape, for trials nobody renders); returns the handle whose
        :meth:`PlacedSqueezable.update` must run before every step."""
        b = self.bottle
        mc, core_com, core_i, ms, coms = self.mass_layout()
        core_file, stave_files, visual_file = self.geometry_files()
        core_col = bullet.createCollisionShape(p.GEOM_MESH, fileName=core_file)
        vis = -1
        if visual:
            vis = bullet.createVisualShape(p.GEOM_MESH, fileName=visual_file,
                                           rgbaColor=list(rgba if rgba is not None else b.rgba))
        cols = [bullet.createCollisionShape(p.GEOM_MESH, fileName=f) for f in stave_files]
        axes = [[float(np.cos(phi)), float(np.sin(phi)), 0.0] for _ in range(self.wall.rings)
                for phi in self.stave_angles()]
        n = len(cols)
        # links: frames on the bottle axis (parent = base link frame); inertial frame at the stave
        # centroid (createMultiBody takes link positions in the parent link frame).
        body = bullet.createMultiBody(
            baseMass=mc, baseCollisionShapeIndex=core_col, baseVisualShapeIndex=vis,
            basePosition=[float(v) for v in position],
            baseOrientation=[0.0, 0.0, float(np.sin(yaw / 2)), float(np.cos(yaw / 2))],
            baseInertialFramePosition=core_com.tolist(),
            linkMasses=[ms] * n, linkCollisionShapeIndices=cols, linkVisualShapeIndices=[-1] * n,
            linkPositions=[[0.0, 0.0, 0.0]] * n, linkOrientations=[[0, 0, 0, 1]] * n,
            linkInertialFramePositions=coms.tolist(), linkInertialFrameOrientations=[[0, 0, 0, 1]] * n,
            linkParentIndices=[0] * n, linkJointTypes=[p.JOINT_PRISMATIC] * n, linkJointAxis=axes)
        bullet.changeDynamics(body, -1, lateralFriction=b.lateral_friction, restitution=0.0,
                              rollingFriction=0.0, spinningFriction=0.001,
                              localInertiaDiagonal=core_i.tolist(),
                              activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING)
        t = self.wall.thickness_m
        stave_i = [ms * (t * t + 0.03**2) / 12] * 3
        for j in range(n):
            bullet.changeDynamics(body, j, lateralFriction=b.lateral_friction, restitution=0.0,
                                  rollingFriction=0.0, spinningFriction=0.001, localInertiaDiagonal=stave_i,
                                  jointLowerLimit=-self.wall.travel_m, jointUpperLimit=0.0,
                                  jointDamping=self.wall.stave_damping, linearDamping=0.0, angularDamping=0.0)
        placed = PlacedSqueezable(self, bullet, body)
        placed.update()
        return placed


class PlacedSqueezable:
    """A built squeezable bottle: run :meth:`update` before every physics step (a World step hook)."""

    def __init__(self, spec: SqueezableBottle, bullet, body: int):
        self.spec = spec
        self.bullet = bullet
        self.body = body
        self.joints = list(range(bullet.getNumJoints(body)))
        self.max_deflection_m = 0.0
        self.max_dent_m = 0.0
        self._dent = np.zeros(len(self.joints))
        self._dt = float(bullet.getPhysicsEngineParameters()["fixedTimeStep"])

    def deflections(self) -> np.ndarray:
        """``(rings * sectors,)`` inward wall deflections (m), ring-major."""
        states = self.bullet.getJointStates(self.body, self.joints)
        return np.clip(-np.array([s[0] for s in states]), 0.0, None)

    def update(self) -> None:
        """Set each stave's spring force for its current deflection (the wall law)."""
        d = self.deflections()
        self.max_deflection_m = max(self.max_deflection_m, float(d.max(initial=0.0)))
        self._dent += (d - self._dent) * min(1.0, self._dt / self.spec.wall.dent_time_constant_s)
        self.max_dent_m = max(self.max_dent_m, float(self._dent.max(initial=0.0)))
        forces = self.spec.wall.force(d, self.spec.stiffness_npm)
        self.bullet.setJointMotorControlArray(self.body, self.joints, p.POSITION_CONTROL,
                                              targetPositions=[0.0] * len(self.joints),
                                              forces=forces.tolist(),
                                              positionGains=[0.2] * len(self.joints))

    def squeezed_volume_m3(self) -> float:
        """Volume (m³) displaced by the dented wall: sum of stave area x inward deflection."""
        d = self.deflections().reshape(self.spec.wall.rings, self.spec.wall.sectors)
        areas = np.array([self.spec.stave_area_m2(k) for k in range(self.spec.wall.rings)])
        return float(np.sum(areas[:, None] * d))

    def pose(self) -> tuple[np.ndarray, np.ndarray]:
        """World pose of the bottle frame (base centre, quaternion xyzw)."""
        return base_pose(self.bullet, self.body)


@functools.lru_cache(maxsize=32)
def _geometry_files(spec: SqueezableBottle) -> tuple[str, tuple[str, ...], str]:
    staves = tuple(convex_pieces_obj(spec.stave_pieces(k, s)) for k in range(spec.wall.rings)
                   for s in range(spec.wall.sectors))
    verts, idx, normals, uvs = spec.bottle.visual_mesh()
    return convex_pieces_obj(spec.core_pieces()), staves, visual_obj(verts, idx, normals, uvs)


@functools.lru_cache(maxsize=32)
def _mass_layout(spec: SqueezableBottle):
    return spec._compute_mass_layout()


def squeezable(name: str, wall: WallModel | None = None) -> SqueezableBottle:
    """The squeezable twin of bottle preset ``name`` (e.g. ``"bottle-a"``), or the bottle in
    object file ``name`` (family ``squeezable``, or ``bottle`` with the default wall; see
    :mod:`sim.objects.files`); ``wall`` replaces the wall model when given."""
    from sim.objects.files import is_object_file, load_object  # files imports this module

    if name in PRESETS or not is_object_file(name):
        return SqueezableBottle.from_preset(name, wall)
    spec = load_object(name, ("squeezable", "bottle"))
    if isinstance(spec, BottleSpec):
        return SqueezableBottle(spec, wall or WallModel())
    return spec if wall is None else spec.replace(wall=wall)


def measure_force_deflection(world, bottle: SqueezableBottle, forces_n, settle_s: float = 0.8,
                             sector: int = 0) -> np.ndarray:
    """Bench: press stave ``sector`` at the grasp height with a 10 x 20 mm flat probe pushed
    radially at each constant force of ``forces_n`` (N) in turn, the core held fixed; return the
    measured inward deflections (m), one per force. ``world`` is reset first."""
    import pybullet as pb

    world.reset(world.seed)
    b = world.bullet
    placed = bottle.build(b, [0.0, 0.0, 0.0005], visual=False)
    world.add_step_hook(placed.update)
    b.changeDynamics(placed.body, -1, mass=0)
    zg, rg = bottle.bottle.grasp_point()
    phi = bottle.stave_angles()[sector]
    u = np.array([np.cos(phi), np.sin(phi), 0.0])
    start = u * (rg + 0.006) + [0.0, 0.0, zg]
    col = b.createCollisionShape(pb.GEOM_BOX, halfExtents=[0.005, 0.005, 0.01])
    orn = b.getQuaternionFromEuler([0.0, 0.0, float(phi)])
    probe = b.createMultiBody(0.05, col, -1, basePosition=start.tolist(), baseOrientation=orn)
    b.changeDynamics(probe, -1, linearDamping=5.0, lateralFriction=0.0)
    cid = b.createConstraint(probe, -1, -1, -1, pb.JOINT_PRISMATIC, [1, 0, 0], [0, 0, 0], start.tolist(),
                             childFrameOrientation=orn)
    b.changeConstraint(cid, maxForce=1000)
    force = {"n": 0.0}
    world.add_step_hook(lambda: b.applyExternalForce(probe, -1, (-u * force["n"]).tolist(), start.tolist(),
                                                     pb.WORLD_FRAME))
    out = []
    for f in forces_n:
        force["n"] = float(f)
        world.run(settle_s)
        out.append(float(placed.deflections()[sector]))
    return np.array(out)
