"""Pinhole RGBD cameras rendered with pybullet's TinyRenderer.

Conventions (the BOP / OpenCV ones):

- intrinsics ``K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]`` in pixels, pixel ``(u, v)`` with
  ``u`` to the right and ``v`` down, the centre of the top-left pixel at ``(0, 0)``;
- extrinsics world-to-camera ``x_cam = R @ x_world + t`` (metres here; BOP files store ``t``
  in millimetres), camera frame x right, y down, z forward (the optical axis);
- depth is the z coordinate in the camera frame (metres), 0 where there is no reading.

The OpenGL matrices pybullet needs are built from ``K`` exactly, so a point projected with K
lands on the pixel the renderer draws it on. The depth buffer ``d`` is converted with
``z = far * near / (far - (far - near) * d)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pybullet as p

from graspchain.config import require

# pybullet segmentation with ER_SEGMENTATION_MASK_OBJECT_AND_LINKINDEX packs uid and link
_UID_BITS = 24


@dataclass(frozen=True)
class Intrinsics:
    """Pinhole intrinsics in pixels for a ``width`` x ``height`` image."""

    fx: float
    fy: float
    cx: float
    cy: float
    width: int
    height: int

    def __post_init__(self) -> None:
        require(self.fx > 0 and self.fy > 0, "fx/fy", "positive focal lengths in pixels", (self.fx, self.fy))
        require(self.width > 0 and self.height > 0, "width/height", "a positive image size",
                (self.width, self.height))

    @property
    def K(self) -> np.ndarray:
        return np.array([[self.fx, 0, self.cx], [0, self.fy, self.cy], [0, 0, 1.0]])

    @classmethod
    def from_fov(cls, width: int, height: int, hfov_deg: float) -> "Intrinsics":
        fx = (width / 2) / np.tan(np.radians(hfov_deg) / 2)
        return cls(fx, fx, (width - 1) / 2, (height - 1) / 2, width, height)

    def scaled(self, width: int, height: int) -> "Intrinsics":
        sx, sy = width / self.width, height / self.height
        return Intrinsics(self.fx * sx, self.fy * sy, (self.cx + 0.5) * sx - 0.5, (self.cy + 0.5) * sy - 0.5,
                          width, height)


def look_at(eye, target, up=(0.0, 0.0, 1.0)) -> tuple[np.ndarray, np.ndarray]:
    """World-to-camera ``(R, t)`` (OpenCV frame) for a camera at ``eye`` looking at ``target``."""
    eye, target, up = (np.asarray(v, dtype=float) for v in (eye, target, up))
    z = target - eye
    z /= np.linalg.norm(z)
    x = np.cross(z, up)
    if np.linalg.norm(x) < 1e-9:  # looking straight down/up: pick world x as image right
        x = np.cross(z, [0.0, 1.0, 0.0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    R = np.stack([x, y, z])  # rows: camera axes in world coordinates
    return R, -R @ eye


def orbit_pose(target, distance: float, elevation_rad: float, azimuth_rad: float,
               roll_rad: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """``(R, t)`` of a camera ``distance`` metres from ``target``, ``elevation`` above the table
    plane, at ``azimuth`` about world z (0 = camera on the −y side looking towards +y)."""
    target = np.asarray(target, dtype=float)
    ce = np.cos(elevation_rad)
    eye = target + distance * np.array([ce * np.sin(azimuth_rad), -ce * np.cos(azimuth_rad), np.sin(elevation_rad)])
    R, _ = look_at(eye, target)
    if roll_rad:
        c, s = np.cos(roll_rad), np.sin(roll_rad)
        R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ R
    return R, -R @ eye


@dataclass(frozen=True)
class Light:
    """TinyRenderer lighting: direction (towards the light, world), colour and coefficients."""

    direction: tuple[float, float, float] = (0.4, -0.3, 1.0)
    color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    ambient: float = 0.55
    diffuse: float = 0.5
    specular: float = 0.05
    shadow: bool = False


@dataclass(frozen=True)
class Exposure:
    """The camera's exposure applied to a rendered 8-bit RGB image: each channel ``x`` in [0, 1]
    becomes ``clip(gain * x, 0, 1) ** gamma`` (rounded back to 8 bits). A uniform darkening
    (a shadow) stays uniform across the channels under it: ``(s x)^g = s^g x^g``."""

    gain: float = 1.0
    gamma: float = 1.0

    def __post_init__(self) -> None:
        require(0 < self.gain <= 10, "gain", "a gain in (0, 10]", self.gain)
        require(0 < self.gamma <= 10, "gamma", "a gamma in (0, 10]", self.gamma)

    def apply(self, rgb: np.ndarray) -> np.ndarray:
        """``rgb`` (H, W, 3) uint8 -> (H, W, 3) uint8; the input itself when gain and gamma are 1."""
        if self.gain == 1.0 and self.gamma == 1.0:
            return rgb
        lut = np.clip(self.gain * np.arange(256) / 255.0, 0.0, 1.0) ** self.gamma
        return np.round(255.0 * lut).astype(np.uint8)[rgb]


@dataclass
class Frame:
    """One rendered view: ``rgb`` (H, W, 3) uint8, ``depth`` (H, W) float32 metres (0 = no
    reading), ``seg`` (H, W) int32 raw segmentation, with the camera that took it."""

    rgb: np.ndarray
    depth: np.ndarray
    seg: np.ndarray
    intrinsics: Intrinsics
    R: np.ndarray
    t: np.ndarray

    def instance_ids(self) -> tuple[np.ndarray, np.ndarray]:
        """``(body uid, link index)`` images; background is ``(-1, -1)``."""
        return decode_segmentation(self.seg)


def decode_segmentation(seg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Split a pybullet ``OBJECT_AND_LINKINDEX`` mask into ``(uid, link)`` arrays.

    pybullet stores ``uid + ((link + 1) << 24)``; background pixels are −1 (both outputs −1)."""
    seg = np.asarray(seg).astype(np.int64)
    background = seg < 0
    uid = np.where(background, -1, seg & ((1 << _UID_BITS) - 1))
    link = np.where(background, -1, (seg >> _UID_BITS) - 1)
    return uid.astype(np.int32), link.astype(np.int32)


def projection_matrix(intr: Intrinsics, near: float, far: float) -> list[float]:
    """OpenGL projection (column-major, 16 floats) reproducing ``K`` exactly.

    TinyRenderer samples each pixel at its integer corner, not its centre, and flips rows:
    image pixel ``(u, v)`` sees normalised device coordinates ``x = 2u/W − 1`` and
    ``y = 1 − 2(v + 1)/H``. The principal-point terms below are chosen so that this sample is
    exactly the OpenCV ray through ``(u, v)`` (measured: a rendered table plane back-projects to
    z = 0 within 0.001 mm; half-pixel variants leave 0.4–0.8 mm).
    """
    W, H = intr.width, intr.height
    M = np.array([
        [2 * intr.fx / W, 0, 1 - 2 * intr.cx / W, 0],
        [0, 2 * intr.fy / H, 2 * (intr.cy + 1) / H - 1, 0],
        [0, 0, -(far + near) / (far - near), -2 * far * near / (far - near)],
        [0, 0, -1, 0],
    ])
    return M.T.ravel().tolist()


def view_matrix(R: np.ndarray, t: np.ndarray) -> list[float]:
    """OpenGL view matrix (column-major) for OpenCV extrinsics: flip the y and z axes."""
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = t
    V = np.diag([1.0, -1.0, -1.0, 1.0]) @ T
    return V.T.ravel().tolist()


def depth_from_buffer(buffer: np.ndarray, near: float, far: float) -> np.ndarray:
    """Metric depth (z along the optical axis, metres) from an OpenGL depth buffer in [0, 1];
    pixels at the far plane (nothing drawn) become 0."""
    d = np.asarray(buffer, dtype=np.float64)
    z = far * near / (far - (far - near) * d)
    return np.where(d >= 1.0 - 1e-7, 0.0, z).astype(np.float32)


@dataclass(frozen=True)
class Camera:
    """A camera: intrinsics, world-to-camera pose and clip planes (metres)."""

    intrinsics: Intrinsics
    R: np.ndarray
    t: np.ndarray
    near: float = 0.05
    far: float = 6.0

    @property
    def position(self) -> np.ndarray:
        """Optical centre in world coordinates."""
        return -self.R.T @ self.t

    def render(self, bullet, light: Light = Light()) -> Frame:
        """Render RGB, metric depth and the instance segmentation with TinyRenderer."""
        intr = self.intrinsics
        w, h, rgba, depth, seg = bullet.getCameraImage(
            intr.width, intr.height,
            viewMatrix=view_matrix(self.R, self.t),
            projectionMatrix=projection_matrix(intr, self.near, self.far),
            lightDirection=list(light.direction), lightColor=list(light.color),
            lightAmbientCoeff=light.ambient, lightDiffuseCoeff=light.diffuse,
            lightSpecularCoeff=light.specular, shadow=int(light.shadow),
            renderer=p.ER_TINY_RENDERER,
            flags=p.ER_SEGMENTATION_MASK_OBJECT_AND_LINKINDEX,
        )
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(h, w, 4)[:, :, :3].copy()
        depth = depth_from_buffer(np.asarray(depth, dtype=np.float64).reshape(h, w), self.near, self.far)
        seg = np.asarray(seg, dtype=np.int64).reshape(h, w).astype(np.int32)
        return Frame(rgb, depth, seg, intr, self.R.copy(), self.t.copy())

    def project(self, points_world: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pixel coordinates ``(n, 2)`` and depths ``(n,)`` of world points ``(n, 3)``."""
        pc = np.asarray(points_world, dtype=float) @ self.R.T + self.t
        uv = pc[:, :2] / pc[:, 2:3] * [self.intrinsics.fx, self.intrinsics.fy] + [self.intrinsics.cx,
                                                                                 self.intrinsics.cy]
        return uv, pc[:, 2]
