"""Procedural bottles: a revolved radius profile, convex frustum slices, computed mass properties.

Profile (body frame: origin at the centre of the base, z up, metres), from the bottom up:

- a rounded base edge of radius ``base_fillet_m``;
- the body of radius ``base_radius_m``, with an optional waist: a raised-cosine dip to
  ``waist_radius_m`` centred at ``waist_height_m`` over ``±waist_half_width_m`` (a narrow groove
  when the half width is small, a waisted body when it is large);
- the shoulder from ``shoulder_height_m``, a raised-cosine taper to ``neck_radius_m``;
- the neck, ``neck_height_m`` long, up to ``height_m``.

Collision: the profile is cut into frustum slices wherever a straight frustum deviates from it
by more than ``slice_tolerance_m``; each slice is a convex hull (one OBJ group), so the waist
survives (a single dynamic GEOM_MESH would be one hull and fill it). Hulls are inflated by
Bullet's 1 mm collision margin, so slice radii are shrunk by that margin and the bottom slice
starts one margin up: the collision surface then matches the profile.

Mass: a plastic shell (``empty_mass_kg`` spread over the outer surface) plus liquid filling the
inner volume (profile minus the wall) to ``fill_level`` of the capacity below the neck. Centre
of mass and the diagonal inertia about it are integrated slice by slice and passed to Bullet
(which would otherwise use a bounding box).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pybullet as p

from graspchain.config import require
from graspchain.geometry import grasp_point as shared_grasp_point
from sim.objects.base import ObjectSpec, set_body_dynamics
from sim.objects.meshcache import convex_pieces_obj, visual_obj

COLLISION_MARGIN_M = 0.001


@dataclass(frozen=True, kw_only=True)
class BottleSpec(ObjectSpec):
    """A rotationally symmetric bottle (see the module docstring for the profile)."""

    height_m: float
    base_radius_m: float
    waist_radius_m: float | None = None
    waist_height_m: float = 0.0
    waist_half_width_m: float = 0.0
    shoulder_height_m: float
    neck_radius_m: float
    neck_height_m: float
    base_fillet_m: float = 0.004
    wall_thickness_m: float = 0.0004
    wall_stiffness_npm: float = 800.0
    empty_mass_kg: float = 0.025
    fill_level: float = 1.0
    liquid_density_kgpm3: float = 1000.0
    material: str = "pet"
    slice_tolerance_m: float = 0.0005
    ring_segments: int = 24

    family = "bottle"
    label_class = "bottle"

    def __post_init__(self) -> None:
        super().__post_init__()
        H, R = self.height_m, self.base_radius_m
        require(0.03 <= H <= 0.6, "height_m", "a bottle height in [0.03, 0.6] m", H)
        require(0.01 <= R <= 0.15, "base_radius_m", "a radius in [0.01, 0.15] m", R)
        if self.waist_radius_m is not None:
            require(0.005 < self.waist_radius_m <= R, "waist_radius_m", f"a radius in (0.005, {R}] m",
                    self.waist_radius_m)
            require(self.waist_half_width_m > 0, "waist_half_width_m", "a positive half width",
                    self.waist_half_width_m)
            require(self.waist_height_m - self.waist_half_width_m >= self.base_fillet_m
                    and self.waist_height_m + self.waist_half_width_m <= self.shoulder_height_m,
                    "waist_height_m", "a waist band between the base fillet and the shoulder",
                    self.waist_height_m)
        require(0 < self.shoulder_height_m < H - self.neck_height_m, "shoulder_height_m",
                "a height below the neck", self.shoulder_height_m)
        require(0.003 <= self.neck_radius_m <= R, "neck_radius_m", f"a radius in [0.003, {R}] m",
                self.neck_radius_m)
        require(0 <= self.neck_height_m < H / 2, "neck_height_m", "a length below half the height",
                self.neck_height_m)
        require(0 <= self.fill_level <= 1, "fill_level", "a fraction in [0, 1]", self.fill_level)
        require(self.empty_mass_kg > 0, "empty_mass_kg", "a positive mass in kg", self.empty_mass_kg)
        require(0 < self.wall_thickness_m < 0.01, "wall_thickness_m", "a thickness in (0, 0.01) m",
                self.wall_thickness_m)
        require(self.wall_stiffness_npm > 0, "wall_stiffness_npm", "a positive stiffness in N/m",
                self.wall_stiffness_npm)
        require(self.ring_segments >= 8, "ring_segments", "at least 8", self.ring_segments)

    # -- geometry ------------------------------------------------------------------------------
    def radius_at(self, z) -> np.ndarray:
        """Outer radius (m) at heights ``z`` (m, body frame); 0 outside ``[0, height_m]``."""
        z = np.asarray(z, dtype=float)
        H, R, c = self.height_m, self.base_radius_m, self.base_fillet_m
        r = np.full(z.shape, R)
        if self.waist_radius_m is not None:
            u = (z - self.waist_height_m) / self.waist_half_width_m
            dip = np.where(np.abs(u) < 1, 0.5 * (1 + np.cos(np.pi * u)), 0.0)
            r = r - (R - self.waist_radius_m) * dip
        low = z < c
        r = np.where(low, R - c + np.sqrt(np.clip(c**2 - (c - z) ** 2, 0, None)), r)
        top = H - self.neck_height_m
        t = np.clip((z - self.shoulder_height_m) / (top - self.shoulder_height_m), 0, 1)
        shoulder = self.neck_radius_m + (R - self.neck_radius_m) * 0.5 * (1 + np.cos(np.pi * t))
        r = np.where(z > self.shoulder_height_m, np.minimum(r, shoulder), r)
        r = np.where(z >= top, self.neck_radius_m, r)
        return np.where((z < 0) | (z > H), 0.0, r)

    def profile(self, step_m: float = 0.005) -> np.ndarray:
        """``(n, 2)`` array of ``[height, radius]`` from 0 to ``height_m`` (m)."""
        z = np.linspace(0, self.height_m, int(round(self.height_m / step_m)) + 1)
        return np.stack([z, self.radius_at(z)], axis=1)

    def grasp_point(self) -> tuple[float, float]:
        """``(grasp_height_m, grasp_radius_m)`` by :func:`graspchain.geometry.grasp_point` (the
        narrowest radius of the 10 %–70 % band; ties within 0.5 mm: the middle of the run)."""
        return shared_grasp_point(self.radius_at, self.height_m)

    def max_radius(self) -> float:
        return float(self.radius_at(np.linspace(0, self.height_m, 801)).max())

    def slices(self) -> list[tuple[float, float, float, float]]:
        """Frustum slices ``(z0, z1, r0, r1)`` within ``slice_tolerance_m`` of the profile.

        Greedy on a 0.5 mm grid: from the start ``i`` of a slice, its end grows one sample at a
        time until the chord to the next sample would leave the profile by more than the
        tolerance. The chords to 64 candidate ends are checked at once (the same arithmetic
        per sample, so the same slices as one by one)."""
        z = np.linspace(0, self.height_m, int(self.height_m / 0.0005) + 1)
        r = self.radius_at(z)
        out = []
        i = 0
        n = len(z)
        while i < n - 1:
            j = n - 1  # unless a chord leaves the profile first
            for first in range(i + 2, n, 64):
                k = np.arange(first, min(first + 64, n))[:, None]  # candidate ends
                m = np.arange(i, k[-1, 0] + 1)  # the samples a chord spans
                line = r[i] + (r[k] - r[i]) * (z[m] - z[i]) / (z[k] - z[i])
                deviation = np.where(m <= k, np.abs(line - r[m]), 0.0).max(axis=1)
                bad = np.flatnonzero(deviation > self.slice_tolerance_m)
                if len(bad):
                    j = int(k[bad[0], 0]) - 1
                    break
            out.append((float(z[i]), float(z[j]), float(r[i]), float(r[j])))
            i = j
        return out

    def collision_pieces(self) -> list[np.ndarray]:
        """Point sets (body frame) whose convex hulls form the collision shape."""
        n = self.ring_segments
        ang = np.arange(n) * 2 * np.pi / n
        # polygon with the circle's area, then shrunk by the hull margin
        area_scale = np.sqrt(2 * np.pi / (n * np.sin(2 * np.pi / n)))
        pieces = []
        m = COLLISION_MARGIN_M
        for z0, z1, r0, r1 in self.slices():
            z0c = max(z0, m)
            z1c = min(z1, self.height_m - m)
            if z1c <= z0c:
                continue
            rings = []
            for zc, rr in ((z0c, r0), (z1c, r1)):
                rad = max(rr * area_scale - m, 0.0005)
                rings.append(np.c_[rad * np.cos(ang), rad * np.sin(ang), np.full(n, zc)])
            pieces.append(np.vstack(rings))
        return pieces

    def visual_mesh(self, sections: int = 48, rows: int = 120):
        """Watertight revolved mesh: ``(vertices (n,3), indices (m,), normals (n,3), uvs (n,2))``."""
        z = np.linspace(0, self.height_m, rows)
        r = self.radius_at(z)
        r[0] = r[-1] = 0.0
        z = np.concatenate([[0.0], z[1:-1], [self.height_m]])
        ang = np.linspace(0, 2 * np.pi, sections + 1)
        cols = sections + 1
        rr, aa = np.meshgrid(r, ang, indexing="ij")  # (rows, cols): one ring of vertices per row
        zz = np.broadcast_to(z[:, None], rr.shape)
        verts = np.stack([rr * np.cos(aa), rr * np.sin(aa), zz], axis=-1).reshape(-1, 3)
        uvs = np.stack([aa / (2 * np.pi), zz / self.height_m], axis=-1).reshape(-1, 2)
        a = (np.arange(rows - 1)[:, None] * cols + np.arange(sections)).ravel()  # quad corners
        b, c = a + 1, a + cols
        idx = np.stack([a, b, c + 1, a, c + 1, c], axis=1).ravel()
        normals = verts.copy()
        normals[:, 2] = 0.0
        slope = np.repeat(np.gradient(r, z), cols)  # dr/dz per row
        normals[:, 2] = -slope * np.linalg.norm(verts[:, :2], axis=1)
        norm = np.linalg.norm(normals, axis=1, keepdims=True)
        normals = np.where(norm > 1e-9, normals / np.maximum(norm, 1e-12), [[0, 0, 1]])
        normals[:cols] = [0, 0, -1]
        normals[-cols:] = [0, 0, 1]
        return verts, idx, normals, uvs

    def mesh(self) -> tuple[np.ndarray, np.ndarray]:
        verts, idx, _, _ = self.visual_mesh()
        return verts, idx.reshape(-1, 3)

    def convex_parts(self) -> list[np.ndarray]:
        """Consecutive vertex rings of :meth:`visual_mesh`: each pair bounds a frustum slice of
        the revolved surface (convex), and the slices stack up to the whole bottle."""
        rings = self.visual_mesh()[0].reshape(120, -1, 3)
        return [np.vstack(rings[i:i + 2]) for i in range(len(rings) - 1)]

    def inner_radius_at(self, z) -> np.ndarray:
        return np.clip(self.radius_at(z) - self.wall_thickness_m, 0, None)

    # -- mass ----------------------------------------------------------------------------------
    def _liquid_slices(self):
        """(z centres, radii, dz) of the liquid column."""
        top = self.height_m - self.neck_height_m
        z = np.linspace(self.wall_thickness_m, top, 800)
        r = self.inner_radius_at(z)
        vol = np.pi * r**2 * np.gradient(z)
        cum = np.cumsum(vol)
        target = self.fill_level * cum[-1]
        keep = cum <= target + 1e-15
        return z[keep], r[keep], np.gradient(z)[keep]

    @property
    def capacity_m3(self) -> float:
        top = self.height_m - self.neck_height_m
        z = np.linspace(self.wall_thickness_m, top, 800)
        return float(np.sum(np.pi * self.inner_radius_at(z) ** 2 * np.gradient(z)))

    @property
    def liquid_mass_kg(self) -> float:
        return self.fill_level * self.capacity_m3 * self.liquid_density_kgpm3

    @property
    def mass_kg(self) -> float:
        return self.empty_mass_kg + self.liquid_mass_kg

    def mass_properties(self) -> tuple[float, np.ndarray, np.ndarray]:
        """``(mass kg, centre of mass (3,), diagonal inertia about it (3,) kg m²)`` in the body
        frame (shell as a thin surface, liquid as a solid of revolution)."""
        z = np.linspace(0, self.height_m, 800)
        r = self.radius_at(z)
        dz = np.gradient(z)
        ds = np.sqrt(dz**2 + np.gradient(r) ** 2)
        area = 2 * np.pi * r * ds
        shell_dm = self.empty_mass_kg * area / area.sum()
        lz, lr, ldz = self._liquid_slices()
        liquid_dm = self.liquid_density_kgpm3 * np.pi * lr**2 * ldz
        m = shell_dm.sum() + liquid_dm.sum()
        zc = (np.sum(shell_dm * z) + np.sum(liquid_dm * lz)) / m
        izz = np.sum(shell_dm * r**2) + np.sum(liquid_dm * lr**2 / 2)
        ixx = np.sum(shell_dm * (r**2 / 2 + (z - zc) ** 2)) + np.sum(
            liquid_dm * (lr**2 / 4 + (lz - zc) ** 2))
        return float(m), np.array([0.0, 0.0, zc]), np.array([ixx, ixx, izz])

    # -- ObjectSpec ----------------------------------------------------------------------------
    def dimensions(self) -> dict[str, float]:
        zg, rg = self.grasp_point()
        return {"height_m": self.height_m, "max_radius_m": self.max_radius(),
                "grasp_radius_m": rg, "grasp_height_m": zg}

    def labels(self) -> dict[str, Any]:
        zg, rg = self.grasp_point()
        return {
            "class": self.label_class,
            "height_m": self.height_m,
            "max_radius_m": self.max_radius(),
            "grasp_radius_m": rg,
            "grasp_height_m": zg,
            "radius_profile_m": np.round(self.profile(0.005), 6).tolist(),
        }

    def footprint_radius(self) -> float:
        return self.max_radius()

    def build(self, bullet, position, yaw: float = 0.0, rgba=None) -> int:
        col = bullet.createCollisionShape(p.GEOM_MESH, fileName=convex_pieces_obj(self.collision_pieces()))
        verts, idx, normals, _ = self.visual_mesh()
        # no texture coordinates: a bottle is coloured, never textured, and without them pybullet
        # renders the same pixels from a file it parses a quarter faster
        vis = bullet.createVisualShape(p.GEOM_MESH, fileName=visual_obj(verts, idx, normals),
                                       rgbaColor=list(rgba if rgba is not None else self.rgba))
        mass, com, inertia = self.mass_properties()
        body = bullet.createMultiBody(
            baseMass=mass, baseCollisionShapeIndex=col, baseVisualShapeIndex=vis,
            basePosition=[float(v) for v in position],
            baseOrientation=[0.0, 0.0, float(np.sin(yaw / 2)), float(np.cos(yaw / 2))],
            baseInertialFramePosition=com.tolist())
        set_body_dynamics(bullet, body, -1, self, inertia)
        return body
