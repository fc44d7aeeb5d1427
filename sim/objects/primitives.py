"""Boxes, frusta (cans, cups), thin sheets and the six-pocket box.

Sheets and boxes are ``GEOM_BOX``: Bullet keeps a box's collision margin inside its extents,
whereas a mesh hull would be inflated by 1 mm, which would make a 0.3 mm card 2.3 mm thick.
Frusta are single convex hulls shrunk by the 1 mm margin (see :mod:`sim.objects.bottle`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pybullet as p

from graspchain.config import require
from sim.objects.base import ObjectSpec, set_body_dynamics
from sim.quaternion import about_axis
from sim.objects.bottle import COLLISION_MARGIN_M
from sim.objects.meshcache import convex_pieces_obj, visual_obj


def _box_inertia(mass: float, size) -> list[float]:
    x, y, z = size
    return [mass * (y * y + z * z) / 12, mass * (x * x + z * z) / 12, mass * (x * x + y * y) / 12]


@dataclass(frozen=True, kw_only=True)
class BoxSpec(ObjectSpec):
    """A rigid cuboid standing on its ``size_m[2]`` axis; ``size_m`` = (x, y, z) in metres.

    ``seed_weights_kg`` lists the masses a seed uses for this object (e.g. seed 002 Table I);
    ``mass`` is the default one.
    """

    size_m: tuple[float, float, float]
    mass: float
    seed_weights_kg: tuple[float, ...] = ()

    family = "box"

    def __post_init__(self) -> None:
        super().__post_init__()
        require(all(0.0002 <= s <= 1.0 for s in self.size_m), "size_m", "three sizes in [0.0002, 1] m",
                self.size_m)
        require(self.mass > 0, "mass", "a positive mass in kg", self.mass)

    @property
    def mass_kg(self) -> float:
        return self.mass

    def dimensions(self) -> dict[str, float]:
        x, y, z = self.size_m
        return {"length_m": x, "width_m": y, "height_m": z}

    def labels(self) -> dict[str, Any]:
        x, y, z = self.size_m
        return {"class": self.label_class, "size_m": [x, y, z]}

    def footprint_radius(self) -> float:
        return float(np.hypot(self.size_m[0], self.size_m[1]) / 2)

    def convex_parts(self) -> list[np.ndarray]:
        x, y, z = self.size_m
        corners = np.array([[sx * x / 2, sy * y / 2, sz * z] for sz in (0, 1) for sy in (-1, 1) for sx in (-1, 1)])
        return [corners]

    def mesh(self) -> tuple[np.ndarray, np.ndarray]:
        """The cuboid's 8 corners (bottom 0-3, top 4-7, x fastest) and 12 outward triangles."""
        faces = np.array([[0, 2, 1], [1, 2, 3], [4, 5, 6], [5, 7, 6], [0, 1, 4], [1, 5, 4],
                          [2, 6, 3], [3, 6, 7], [0, 4, 2], [2, 4, 6], [1, 3, 5], [3, 7, 5]])
        return self.convex_parts()[0], faces

    def build(self, bullet, position, yaw: float = 0.0, rgba=None) -> int:
        half = [s / 2 for s in self.size_m]
        # the body frame origin is the base centre: shift the shape up by half its height
        col = bullet.createCollisionShape(p.GEOM_BOX, halfExtents=half, collisionFramePosition=[0, 0, half[2]])
        vis = bullet.createVisualShape(p.GEOM_BOX, halfExtents=half, visualFramePosition=[0, 0, half[2]],
                                       rgbaColor=list(rgba if rgba is not None else self.rgba))
        body = bullet.createMultiBody(
            baseMass=self.mass, baseCollisionShapeIndex=col, baseVisualShapeIndex=vis,
            basePosition=[float(v) for v in position], baseOrientation=about_axis(2, yaw),
            baseInertialFramePosition=[0, 0, half[2]])
        set_body_dynamics(bullet, body, -1, self, _box_inertia(self.mass, self.size_m))
        return body


@dataclass(frozen=True, kw_only=True)
class SheetSpec(BoxSpec):
    """A thin flat object lying on the table: ``size_m`` = (length, width, thickness).

    ``pattern`` names the printed texture used by scene randomisation (``plain``, ``blister``,
    ``painted-1`` … ``painted-4``, ``pattern``, ``card``).
    """

    pattern: str = "plain"

    family = "sheet"
    label_class = "sheet"

    def __post_init__(self) -> None:
        super().__post_init__()
        require(self.size_m[0] >= self.size_m[1] >= self.size_m[2], "size_m",
                "(length, width, thickness) with length >= width >= thickness", self.size_m)
        require(self.size_m[2] <= 0.02, "size_m", "a thickness of at most 0.02 m", self.size_m)

    def dimensions(self) -> dict[str, float]:
        x, y, z = self.size_m
        return {"length_m": x, "width_m": y, "thickness_m": z}

    def labels(self) -> dict[str, Any]:
        x, y, z = self.size_m
        return {"class": "sheet", "length_m": x, "width_m": y, "thickness_m": z}


@dataclass(frozen=True, kw_only=True)
class PocketBoxSpec(SheetSpec):
    """Seed 003's box with six pockets (70 x 50 x 16.5 mm, 18.8 g) and a movable 5 g weight.

    Pockets are numbered 1–3 along +x in the +y row and 4–6 along +x in the −y row, centres at
    x ∈ {−23.3, 0, +23.3} mm and y = ±12.5 mm; ``pocket = 0`` means no weight. The weight is
    rigidly held in its pocket: it shifts the centre of mass and the inertia.
    """

    pocket: int = 0
    weight_kg: float = 0.005

    def __post_init__(self) -> None:
        super().__post_init__()
        require(0 <= self.pocket <= 6, "pocket", "a pocket number 0–6", self.pocket)

    def pocket_center(self, pocket: int | None = None) -> np.ndarray:
        k = self.pocket if pocket is None else pocket
        if k == 0:
            return np.zeros(3)
        col = (k - 1) % 3
        row = (k - 1) // 3
        x = (col - 1) * self.size_m[0] / 3
        y = self.size_m[1] / 4 * (1 if row == 0 else -1)
        return np.array([x, y, self.size_m[2] / 2])

    @property
    def mass_kg(self) -> float:
        return self.mass + (self.weight_kg if self.pocket else 0.0)

    def build(self, bullet, position, yaw: float = 0.0, rgba=None) -> int:
        half = [s / 2 for s in self.size_m]
        col = bullet.createCollisionShape(p.GEOM_BOX, halfExtents=half, collisionFramePosition=[0, 0, half[2]])
        vis = bullet.createVisualShape(p.GEOM_BOX, halfExtents=half, visualFramePosition=[0, 0, half[2]],
                                       rgbaColor=list(rgba if rgba is not None else self.rgba))
        box_com = np.array([0, 0, half[2]])
        w = self.weight_kg if self.pocket else 0.0
        wpos = self.pocket_center()
        m = self.mass + w
        com = (self.mass * box_com + w * wpos) / m
        inertia = np.array(_box_inertia(self.mass, self.size_m))
        inertia += self.mass * np.array([(box_com - com)[[1, 2]] @ (box_com - com)[[1, 2]],
                                         (box_com - com)[[0, 2]] @ (box_com - com)[[0, 2]],
                                         (box_com - com)[[0, 1]] @ (box_com - com)[[0, 1]]])
        d = wpos - com
        inertia += w * np.array([d[1] ** 2 + d[2] ** 2, d[0] ** 2 + d[2] ** 2, d[0] ** 2 + d[1] ** 2])
        body = bullet.createMultiBody(
            baseMass=m, baseCollisionShapeIndex=col, baseVisualShapeIndex=vis,
            basePosition=[float(v) for v in position], baseOrientation=about_axis(2, yaw),
            baseInertialFramePosition=com.tolist())
        set_body_dynamics(bullet, body, -1, self, inertia)
        return body


@dataclass(frozen=True, kw_only=True)
class FrustumSpec(ObjectSpec):
    """A solid of revolution with straight sides: cans (equal radii) and cups (wider top).

    ``bottom_radius_m`` at z = 0, ``top_radius_m`` at ``height_m``; one convex hull shrunk by
    the collision margin. Mass is spread as a uniform solid (contents fill it).
    """

    height_m: float
    bottom_radius_m: float
    top_radius_m: float
    mass: float
    seed_weights_kg: tuple[float, ...] = ()
    segments: int = 32

    family = "frustum"

    def __post_init__(self) -> None:
        super().__post_init__()
        require(0.01 <= self.height_m <= 0.6, "height_m", "a height in [0.01, 0.6] m", self.height_m)
        require(0.005 <= self.bottom_radius_m <= 0.2, "bottom_radius_m", "a radius in [0.005, 0.2] m",
                self.bottom_radius_m)
        require(0.005 <= self.top_radius_m <= 0.2, "top_radius_m", "a radius in [0.005, 0.2] m",
                self.top_radius_m)
        require(self.mass > 0, "mass", "a positive mass in kg", self.mass)

    @property
    def mass_kg(self) -> float:
        return self.mass

    def radius_at(self, z) -> np.ndarray:
        z = np.asarray(z, dtype=float)
        r = self.bottom_radius_m + (self.top_radius_m - self.bottom_radius_m) * z / self.height_m
        return np.where((z < 0) | (z > self.height_m), 0.0, r)

    def dimensions(self) -> dict[str, float]:
        return {"height_m": self.height_m, "bottom_radius_m": self.bottom_radius_m,
                "top_radius_m": self.top_radius_m}

    def labels(self) -> dict[str, Any]:
        z = np.linspace(0, self.height_m, int(round(self.height_m / 0.005)) + 1)
        return {"class": self.label_class, "height_m": self.height_m,
                "max_radius_m": max(self.bottom_radius_m, self.top_radius_m),
                "radius_profile_m": np.round(np.stack([z, self.radius_at(z)], 1), 6).tolist()}

    def footprint_radius(self) -> float:
        return max(self.bottom_radius_m, self.top_radius_m)

    def mesh(self) -> tuple[np.ndarray, np.ndarray]:
        """The visual mesh: base centre, 49 bottom and 49 top ring vertices (48 sections, the
        seam doubled), top centre; 192 outward triangles."""
        sec = 48
        a = np.linspace(0, 2 * np.pi, sec + 1)
        verts = [[0, 0, 0]] + [[self.bottom_radius_m * np.cos(t), self.bottom_radius_m * np.sin(t), 0] for t in a] \
            + [[self.top_radius_m * np.cos(t), self.top_radius_m * np.sin(t), self.height_m] for t in a] \
            + [[0, 0, self.height_m]]
        top_c = len(verts) - 1
        idx = []
        for j in range(sec):
            b0, b1, t0, t1 = 1 + j, 2 + j, 2 + sec + j, 3 + sec + j
            idx += [0, b1, b0, b0, b1, t1, b0, t1, t0, t0, t1, top_c]
        return np.asarray(verts), np.asarray(idx).reshape(-1, 3)

    def convex_parts(self) -> list[np.ndarray]:
        return [self.mesh()[0]]

    def mass_properties(self) -> tuple[float, np.ndarray, np.ndarray]:
        z = np.linspace(0, self.height_m, 400)
        r = self.radius_at(z)
        dv = np.pi * r**2 * np.gradient(z)
        dm = self.mass * dv / dv.sum()
        zc = float(np.sum(dm * z) / self.mass)
        izz = float(np.sum(dm * r**2 / 2))
        ixx = float(np.sum(dm * (r**2 / 4 + (z - zc) ** 2)))
        return self.mass, np.array([0, 0, zc]), np.array([ixx, ixx, izz])

    def build(self, bullet, position, yaw: float = 0.0, rgba=None) -> int:
        n = self.segments
        ang = np.arange(n) * 2 * np.pi / n
        scale = np.sqrt(2 * np.pi / (n * np.sin(2 * np.pi / n)))
        m = COLLISION_MARGIN_M
        rings = [np.c_[(r * scale - m) * np.cos(ang), (r * scale - m) * np.sin(ang), np.full(n, z)]
                 for z, r in ((m, self.bottom_radius_m), (self.height_m - m, self.top_radius_m))]
        col = bullet.createCollisionShape(p.GEOM_MESH, fileName=convex_pieces_obj([np.vstack(rings)]))
        verts, faces = self.mesh()
        vis = bullet.createVisualShape(p.GEOM_MESH, fileName=visual_obj(verts, faces.ravel()),
                                       rgbaColor=list(rgba if rgba is not None else self.rgba))
        mass, com, inertia = self.mass_properties()
        body = bullet.createMultiBody(
            baseMass=mass, baseCollisionShapeIndex=col, baseVisualShapeIndex=vis,
            basePosition=[float(v) for v in position], baseOrientation=about_axis(2, yaw),
            baseInertialFramePosition=com.tolist())
        set_body_dynamics(bullet, body, -1, self, inertia)
        return body
