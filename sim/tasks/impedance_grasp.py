"""An object put into the impedance hand, and the physical slip/drop monitor of the grasp.

:func:`build_grasp` reproduces the seed's data-collection start (Fig. 6): "the object is put
inside the hand and the control mode is changed to impedance mode". A scripted helper (it uses
the object's true geometry: privileged state, as the human in the seed) holds the object with
a temporary fixed constraint at the grasp centre, the fingertips are placed 1 mm off its
surface in the tripod preshape, the impedance controller closes them for ``close_s``, the
virtual frame is latched and the object is let go.

:class:`SlipMonitor` measures what the labels come from: the object's centre of mass relative
to the virtual-frame centre (the fingertips' centroid), in the world frame. Its speed over a
``window_s`` window is the *slip speed*; the grasp is *lost* when fewer than two fingertips
touch the object or the object has moved ``lost_displacement_m`` from where it was released.
"""

from __future__ import annotations

import dataclasses
from collections import deque
from dataclasses import dataclass, field

import numpy as np
import pybullet as p

from graspchain.config import require
from graspchain.errors import InputError
from sim.hands.impedance import (FingertipContact, ImpedanceHand, ImpedanceHandConfig, Preshape, fingertip_contacts,
                                 preshape_fingertips, rest_lengths_of)
from sim.objects import BottleSpec, BoxSpec, FrustumSpec, get
from sim.quaternion import about_axis
from sim.tactile import BioTacArray, BioTacConfig


@dataclass(frozen=True)
class GraspSetup:
    """One grasp of one object (SI units; rest lengths follow from ``squeeze_m``).

    ``squeeze_m`` (3,): ``δ_i``; the rest lengths are ``L_i = d_i − δ_i`` with ``d_i`` the
    fingertip-to-VF distances of the fingertips touching the surface, so the grip force of
    finger i is about ``K_i δ_i``. ``stiffness_npm`` (3,): the initial ``K_i``.
    """

    object_name: str
    mass_kg: float
    stiffness_npm: tuple[float, float, float]
    squeeze_m: tuple[float, float, float] = (0.008, 0.008, 0.008)
    preshape: Preshape = Preshape()
    palm_height_m: float = 0.25
    close_s: float = 0.3
    release_s: float = 0.3
    sensor_seed: int = 0

    def __post_init__(self) -> None:
        require(self.mass_kg > 0, "mass_kg", "a positive mass in kg", self.mass_kg)
        require(all(k >= 0 for k in self.stiffness_npm), "stiffness_npm", "three non-negative N/m values",
                self.stiffness_npm)
        require(all(0 <= s < 0.03 for s in self.squeeze_m), "squeeze_m", "three squeezes in [0, 0.03) m",
                self.squeeze_m)
        require(0.1 <= self.palm_height_m <= 1.0, "palm_height_m", "a height in [0.1, 1] m", self.palm_height_m)
        require(0 < self.close_s <= 2.0, "close_s", "a duration in (0, 2] s", self.close_s)
        require(0 <= self.release_s <= 5.0, "release_s", "a duration in [0, 5] s", self.release_s)


def grasp_geometry(spec, preshape: Preshape, fingertip_radius_m: float):
    """``(grasp height above the object's base (m), yaw of the object (rad), fingertip centres
    (3, 3) hand frame touching the surface, shape)`` for a box, frustum or bottle preset.

    The grasp height is the centre of mass height; a box is turned so that its thinner side
    faces the fingers (the opposition axis along its thinner horizontal size).
    """
    if isinstance(spec, (FrustumSpec, BottleSpec)):
        z = float(spec.mass_properties()[1][2])
        widths = tuple(float(spec.radius_at(z + h)) for h in preshape.heights_m)
        shape, yaw = "round", 0.0
    elif isinstance(spec, BoxSpec):
        sx, sy, sz = spec.size_m
        z = sz / 2.0
        widths = min(sx, sy) / 2.0
        shape, yaw = "flat", (0.0 if sx <= sy else np.pi / 2)
    else:
        raise InputError(f"impedance grasp: object {spec.name!r} is a {spec.family}; expected a box, a frustum or a bottle")
    touching = preshape_fingertips(widths, dataclasses.replace(preshape, gap_m=0.0),
                                   shape, fingertip_radius_m)
    return z, yaw, touching, shape


@dataclass
class Grasp:
    """A built grasp: the hand, the object body and spec, the tactile array, the setup."""

    setup: GraspSetup
    hand: ImpedanceHand
    body: int
    spec: object
    sensor: BioTacArray
    touching: np.ndarray
    squeeze: np.ndarray

    def contacts(self) -> list[FingertipContact]:
        return fingertip_contacts(self.hand, self.body)

    def set_mass(self, mass_kg: float) -> None:
        """Change the object's mass (pepper poured in), scaling its inertia with it."""
        set_body_mass(self.hand.bullet, self.body, mass_kg)

    @property
    def mass_kg(self) -> float:
        return float(self.hand.bullet.getDynamicsInfo(self.body, -1)[0])


def set_body_mass(bullet, body: int, mass_kg: float) -> None:
    """Set a single-link body's mass (kg), scaling its inertia with it."""
    info = bullet.getDynamicsInfo(body, -1)
    old, inertia = info[0], np.asarray(info[2])
    bullet.changeDynamics(body, -1, mass=float(mass_kg), localInertiaDiagonal=(inertia * float(mass_kg) / old).tolist())


def build_grasp(world, setup: GraspSetup, hand_config: ImpedanceHandConfig = ImpedanceHandConfig(),
                sensor_config: BioTacConfig = BioTacConfig(), spec=None) -> Grasp:
    """Put the object of ``setup`` into a new hand in ``world`` and let it go (see module doc);
    ``spec`` (a box, frustum or bottle spec) is the object when given, else the preset or object
    file ``setup.object_name``."""
    spec = get(setup.object_name) if spec is None else spec
    if hasattr(spec, "mass"):
        spec = spec.replace(mass=float(setup.mass_kg))
    r = hand_config.fingertip_radius_m
    z, yaw, touching, shape = grasp_geometry(spec, setup.preshape, r)
    palm = np.array([0.0, 0.0, setup.palm_height_m])
    b = world.bullet
    body = spec.build(b, palm - [0.0, 0.0, z], yaw=yaw)
    if not hasattr(spec, "mass"):  # a bottle: its mass follows its fill; set the one asked for
        set_body_mass(b, body, setup.mass_kg)
    com = np.asarray(b.getBasePositionAndOrientation(body)[0])
    holder = b.createConstraint(body, -1, -1, -1, p.JOINT_FIXED, [0, 0, 0], [0, 0, 0], com.tolist(),
                                childFrameOrientation=about_axis(2, yaw))
    placed = touching.copy()
    outward = placed.copy()
    outward[:, 2] = 0.0
    outward /= np.linalg.norm(outward, axis=1, keepdims=True)
    placed += setup.preshape.gap_m * outward
    hand = ImpedanceHand(world, placed, base_position=palm, config=hand_config)
    squeeze = np.asarray(setup.squeeze_m, dtype=float)
    hand.set_rest_lengths(rest_lengths_of(touching) - squeeze)
    hand.set_stiffness(setup.stiffness_npm)
    hand.hold()
    world.run(setup.close_s)
    hand.hold()
    release(world, holder, setup.mass_kg, setup.release_s)
    sensor = BioTacArray(hand.pad_normals, config=sensor_config, seed=setup.sensor_seed)
    return Grasp(setup, hand, body, spec, sensor, touching, squeeze)


def release(world, holder: int, mass_kg: float, release_s: float) -> None:
    """Let go of the object gently: the helper's hold (a force-limited fixed constraint) weakens
    linearly from twice the object's weight to nothing over ``release_s``, then goes, so the
    load passes to the fingertips without a drop (a hand letting go of a held cup)."""
    b = world.bullet
    n = int(round(release_s / world.dt))
    top = 2.0 * float(mass_kg) * world.config.gravity_mps2
    for k in range(n):
        b.changeConstraint(holder, maxForce=top * (1.0 - (k + 1) / n))
        world.step()
    b.removeConstraint(holder)


@dataclass
class SlipMonitor:
    """Slip speed and loss of the grasp, sampled by :meth:`update` (call at a fixed rate).

    The slip is the motion of the object's centre of mass relative to the fingertips that hold
    it: all three, except while finger 1 is moved by the hand's exploration target (then fingers
    2 and 3; the exploring finger slides over the surface on purpose, and its motion would read
    as slip of the object relative to the three-finger centroid). The window's speed uses the
    two-finger reference whenever an exploring sample is in it, and the displacement from the
    release uses it once an exploration has happened. Thresholds: ``stable_speed_mps`` (a
    sample is *stable* when the slip speed over ``window_s`` is below it and all three
    fingertips touch), ``lost_displacement_m``.
    """

    grasp: Grasp
    sample_dt: float
    window_s: float = 0.1
    stable_speed_mps: float = 0.002
    lost_displacement_m: float = 0.03
    history: deque = field(default_factory=deque)

    def __post_init__(self) -> None:
        self.origin = self._relative()
        self.explored = False
        self.history = deque(maxlen=max(2, int(round(self.window_s / self.sample_dt)) + 1))
        self.history.append((*self.origin, False))

    def _relative(self) -> tuple[np.ndarray, np.ndarray]:
        """The centre of mass relative to the centroid of all fingertips and of fingertips 2-3."""
        b = self.grasp.hand.bullet
        com = np.asarray(b.getBasePositionAndOrientation(self.grasp.body)[0])
        tips = self.grasp.hand.fingertips_world()
        return com - tips.mean(axis=0), com - tips[1:].mean(axis=0)

    def update(self, contacts: list[FingertipContact]) -> dict:
        """Measure now: ``{"slip_speed_mps", "displacement_m", "n_contacts", "stable", "lost"}``."""
        rel_all, rel_hold = self._relative()
        exploring = self.grasp.hand.explore_target is not None
        self.explored = self.explored or exploring
        self.history.append((rel_all, rel_hold, exploring))
        span = (len(self.history) - 1) * self.sample_dt
        k = 1 if any(h[2] for h in self.history) else 0
        speed = float(np.linalg.norm(self.history[-1][k] - self.history[0][k]) / span)
        k = 1 if self.explored else 0
        disp = float(np.linalg.norm((rel_all, rel_hold)[k] - self.origin[k]))
        n = sum(c.in_contact for c in contacts)
        lost = n < 2 or disp > self.lost_displacement_m
        return {"slip_speed_mps": speed, "displacement_m": disp, "n_contacts": n,
                "stable": (not lost) and n == 3 and speed < self.stable_speed_mps, "lost": lost}
