"""Side-camera image processing for the rotation manipulation (seed 003, Sec. III-C, Fig. 10).

Input: an IR-like grayscale image (H, W) uint8 of the held object seen along the grasp axis.
The object is the bright region (near the camera, light surface); the dark rubber fingers, the
far table and the background are darker. The silhouette is the union of the connected components
above ``threshold`` of at least a tenth of the largest one's area (a finger in front of the object
can split it), closed morphologically and replaced by its convex hull, which also fills
the notch the front finger cuts into it. From it:

* ``angle_rad``: direction of the long side of the minimum-area rectangle, in (−pi/2, pi/2],
  measured counter-clockwise from the image's +u axis as seen in the image (v points down, so
  a counter-clockwise angle in the image is clockwise in the world seen from the camera);
* the centroid and extents in metres on the object plane (``metres_per_pixel`` = depth / f).

:class:`AngleTracker` unwraps successive angles (a rectangle's axis is defined modulo pi) into
a continuous rotation, so that rotations past 90 degrees are measured; :func:`carried_point`
says where an image point fixed to the object in the first view has moved (to see the object
slide against the grasp, not only turn about it).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from graspchain.errors import PerceptionError


@dataclass(frozen=True)
class SideView:
    """Silhouette measurements. Pixels: ``centroid_px`` (u, v), ``bbox_px`` (u0, v0, u1, v1);
    ``angle_rad`` as in the module docstring; ``area_px``; ``long_px``/``short_px`` side lengths;
    ``clipped``: the silhouette reaches the image border, so part of the object may lie outside
    the image and the centroid is not the object's (the angle of a straight edge still is);
    ``clipped_sides``: how many of the image's four borders it reaches (cut by two, an image corner
    is a vertex of the silhouette and its minimum-area rectangle may follow the image axes)."""

    centroid_px: tuple[float, float]
    bbox_px: tuple[int, int, int, int]
    angle_rad: float
    long_px: float
    short_px: float
    area_px: int
    clipped: bool = False
    clipped_sides: int = 0


def silhouette(image: np.ndarray, threshold: int = 105) -> np.ndarray:
    """Boolean mask (H, W): the convex hull of the bright components of at least a tenth of the
    largest one's area (a finger in front of the object may split it)."""
    img = np.asarray(image)
    if img.ndim != 2 or img.dtype != np.uint8:
        raise PerceptionError(f"side view: expected a (H, W) uint8 IR image, got {img.shape} {img.dtype}")
    mask = (img >= threshold).astype(np.uint8)
    mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    if n <= 1:
        return np.zeros(img.shape, bool)
    areas = stats[1:, cv2.CC_STAT_AREA]
    # a finger in front of the object can cut its silhouette in two: keep every large part
    keep = 1 + np.flatnonzero(areas >= 0.1 * areas.max())
    comp = np.isin(labels, keep).astype(np.uint8)
    pts = cv2.findNonZero(comp)
    hull = cv2.convexHull(pts)
    out = np.zeros_like(comp)
    cv2.fillConvexPoly(out, hull, 1)
    return out.astype(bool)


def measure(image: np.ndarray, threshold: int = 105, min_area_px: int = 80) -> SideView | None:
    """Measure the silhouette; ``None`` when no object is visible (fewer than ``min_area_px``)."""
    mask = silhouette(image, threshold)
    area = int(mask.sum())
    if area < min_area_px:
        return None
    v, u = np.nonzero(mask)
    pts = np.stack([u, v], 1).astype(np.float32)
    (cu, cv_), (w, h), deg = cv2.minAreaRect(pts)
    # OpenCV's angle is that of the side of length w, measured towards +v (clockwise on screen)
    ang = -np.radians(deg) if w >= h else -np.radians(deg + 90.0)
    ang = float((ang + np.pi / 2) % np.pi - np.pi / 2)
    if ang <= -np.pi / 2 + 1e-9:
        ang += np.pi
    sides = int(u.min() == 0) + int(v.min() == 0) + int(u.max() == mask.shape[1] - 1) + int(v.max() == mask.shape[0] - 1)
    return SideView(centroid_px=(float(u.mean()), float(v.mean())),
                    bbox_px=(int(u.min()), int(v.min()), int(u.max()), int(v.max())),
                    angle_rad=ang, long_px=float(max(w, h)), short_px=float(min(w, h)), area_px=area,
                    clipped=sides > 0, clipped_sides=sides)


class AngleTracker:
    """Continuous rotation (rad) of the silhouette's long axis from the first measurement."""

    def __init__(self, first: SideView):
        self.reference = first.angle_rad
        self.rotation = 0.0

    def update(self, view: SideView) -> float:
        raw = view.angle_rad - self.reference
        # choose the branch of raw + k*pi nearest the current estimate
        k = np.round((self.rotation - raw) / np.pi)
        self.rotation = float(raw + k * np.pi)
        return self.rotation


def carried_point(first: SideView, view: SideView, rotation_rad: float, point_px) -> np.ndarray:
    """Where the image point ``point_px`` (u, v) of the object in ``first`` lies in ``view`` (u, v),
    if the object moved rigidly in the image plane: turned by ``rotation_rad`` (the sense of
    ``angle_rad``: counter-clockwise with v up) about its centroid and translated with it."""
    d = np.asarray(point_px, float) - first.centroid_px
    c, s = np.cos(rotation_rad), np.sin(rotation_rad)
    x, y = d[0], -d[1]  # v up
    return np.array([view.centroid_px[0] + c * x - s * y, view.centroid_px[1] - (s * x + c * y)])
