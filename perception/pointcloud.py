"""Back-projection of a depth image to an organised point cloud, projection and frame changes.

Camera frame: OpenCV (x right, y down, z forward), pixel ``(u, v)`` with the centre of the
top-left pixel at ``(0, 0)``. A pixel with depth ``z`` (metres along the optical axis) maps to
``z * K^-1 [u, v, 1]``. Everything here is plain numpy on (H, W) grids: for one 640x480 image
that is a few milliseconds, faster than building an ``open3d`` cloud (measured in
``bench/perception.py``).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np


@lru_cache(maxsize=8)
def _rays(K_key: tuple, width: int, height: int) -> np.ndarray:
    K = np.asarray(K_key, dtype=float).reshape(3, 3)
    Kinv = np.linalg.inv(K)
    u, v = np.meshgrid(np.arange(width, dtype=float), np.arange(height, dtype=float))
    pix = np.stack([u, v, np.ones_like(u)], axis=-1)
    rays = (pix @ Kinv.T).astype(np.float32)
    rays.setflags(write=False)
    return rays


def pixel_rays(K: np.ndarray, width: int, height: int) -> np.ndarray:
    """(H, W, 3) float32 rays ``K^-1 [u, v, 1]`` (z = 1) of every pixel; cached per camera."""
    return _rays(tuple(float(v) for v in np.asarray(K).ravel()), int(width), int(height))


@lru_cache(maxsize=8)
def _lengths(K_key: tuple, width: int, height: int) -> np.ndarray:
    out = np.linalg.norm(_rays(K_key, width, height), axis=2)
    out.setflags(write=False)
    return out


def ray_lengths(K: np.ndarray, width: int, height: int) -> np.ndarray:
    """(H, W) float32 lengths of :func:`pixel_rays` (distance per metre of depth)."""
    return _lengths(tuple(float(v) for v in np.asarray(K).ravel()), int(width), int(height))


def backproject(depth_m: np.ndarray, K: np.ndarray) -> np.ndarray:
    """(H, W, 3) float32 camera-frame points of a depth image ((H, W) metres, 0 = no reading);
    pixels without a reading give (0, 0, 0)."""
    h, w = depth_m.shape
    return pixel_rays(K, w, h) * depth_m[..., None].astype(np.float32)


def frame_to_camera(points: np.ndarray, R: np.ndarray | None, t: np.ndarray | None) -> np.ndarray:
    """Points (..., 3) of the frame whose world-to-camera extrinsics are ``x_cam = R x + t`` in
    the camera frame; unchanged (as floats) when ``R`` is None."""
    if R is None:
        return np.asarray(points, dtype=float)
    return np.asarray(points, dtype=float) @ np.asarray(R, dtype=float).T + np.asarray(t, dtype=float)


def project(points_cam: np.ndarray, K: np.ndarray) -> np.ndarray:
    """Pixel coordinates (n, 2) of camera-frame points (n, 3) with ``z > 0``."""
    p = np.asarray(points_cam, dtype=float) @ np.asarray(K, dtype=float).T
    return p[:, :2] / p[:, 2:3]


def coloured_cloud(rgb: np.ndarray, depth_m: np.ndarray, K: np.ndarray, R: np.ndarray | None, t: np.ndarray | None,
                   mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The pixels of ``mask`` (H, W) bool that have a reading, as points (n, 3) float32 metres in
    the output frame (world when ``R`` (3, 3), ``t`` (3,) metres are given, ``x_cam = R x + t``;
    else camera) and their colours (n, 3) uint8 from ``rgb`` (H, W, 3), in row-major pixel order."""
    keep = mask & (depth_m > 0)
    points = backproject(depth_m, K)[keep].astype(float)
    if R is not None:
        points = (points - np.asarray(t, dtype=float)) @ np.asarray(R, dtype=float)
    return points.astype(np.float32), rgb[keep]
