"""Read and validate what a real RGBD camera gives: an RGB PNG, a 16-bit depth PNG and the camera.

Every problem is an :class:`~graspchain.errors.InputError` naming the file and what was
expected. PNG headers are checked before decoding (size, bit depth, colour type), so a
decompression bomb (a tiny file declaring 100000 x 100000 pixels) is refused without
allocating the image.

``CAMERA.json`` holds the BOP ``scene_camera`` keys of one view:

- ``cam_K``: 9 numbers, the row-major 3x3 intrinsics (pixels): focal lengths ``fx, fy`` in
  :data:`FOCAL_PX`, principal point ``cx, cy`` in ``[0, MAX_SIDE_PX]``, skew ``|s| <= fx``;
- ``depth_scale``: depth in millimetres = PNG value x ``depth_scale``, in :data:`DEPTH_SCALE_MM`;
- optional ``cam_R_w2c`` (9 numbers, a rotation) and ``cam_t_w2c`` (3 numbers, mm, each within
  ``±MAX_TRANSLATION_MM``), both or neither: ``x_cam = R @ x_world + t``;
- optional ``width`` and ``height`` (pixels, at most ``MAX_SIDE_PX``), which must match the images.

Any other key is refused (a typo such as ``cam_k`` would otherwise silently drop data). A value
outside its range is refused with one line naming the file, the field, the range and the value,
before any arithmetic on it (so no overflow warning precedes the error).
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import stat
import struct
import sys
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from graspchain.errors import InputError
from graspchain.io import read_json

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
MAX_SIDE_PX = 16384
MAX_PIXELS = 50_000_000
FOCAL_PX = (1.0, 1e6)
DEPTH_SCALE_MM = (1e-3, 100.0)
MAX_TRANSLATION_MM = 1e5
CAMERA_KEYS = ("cam_K", "depth_scale", "cam_R_w2c", "cam_t_w2c", "width", "height")
_COLOR_TYPES = {0: "grey", 2: "RGB", 3: "palette", 4: "grey+alpha", 6: "RGBA"}


@dataclass(frozen=True)
class CameraInfo:
    """Intrinsics ``K`` (3, 3) in pixels, ``depth_scale`` (mm per PNG unit) and optional
    world-to-camera extrinsics ``R`` (3, 3) and ``t`` (3,) in metres (``x_cam = R x_world + t``)."""

    K: np.ndarray
    depth_scale: float
    R: np.ndarray | None = None
    t: np.ndarray | None = None
    width: int | None = None
    height: int | None = None


def png_header(path: Path, what: str) -> tuple[int, int, int, int]:
    """``(width, height, bit depth, colour type)`` from the IHDR chunk, without decoding."""
    path = Path(path)
    try:
        if not stat.S_ISREG(os.stat(path).st_mode):
            raise InputError(f"{what} is not a regular file (expected a PNG file)", source=str(path))
        with open(path, "rb") as fh:
            head = fh.read(33)
    except FileNotFoundError:
        raise InputError(f"{what} not found (expected an existing PNG file)", source=str(path)) from None
    except OSError as exc:
        raise InputError(f"cannot read {what} ({exc.strerror})", source=str(path)) from None
    if len(head) < 33 or head[:8] != PNG_SIGNATURE or head[12:16] != b"IHDR":
        raise InputError(f"{what} is not a PNG file (expected a PNG image)", source=str(path))
    width, height, depth, color = struct.unpack(">IIBB", head[16:26])
    if not (0 < width <= MAX_SIDE_PX and 0 < height <= MAX_SIDE_PX and width * height <= MAX_PIXELS):
        raise InputError(f"{what} declares {width}x{height} pixels (expected at most {MAX_SIDE_PX} per side "
                         f"and {MAX_PIXELS} in all)", source=str(path))
    return width, height, depth, color


@contextlib.contextmanager
def _stderr_silenced():
    """Route file descriptor 2 to ``/dev/null`` for the block: libpng prints its own
    ``libpng error: ...`` line there on a corrupt PNG, before our one-line error."""
    sys.stderr.flush()
    saved = os.dup(2)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 2)
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(devnull)


def _decode(path: Path, what: str, shape: tuple, dtype) -> np.ndarray:
    try:
        data = np.frombuffer(path.read_bytes(), dtype=np.uint8)
    except OSError as exc:
        raise InputError(f"cannot read {what} ({exc.strerror})", source=str(path)) from None
    with _stderr_silenced():
        image = cv2.imdecode(data, cv2.IMREAD_UNCHANGED)
    if image is None or image.shape != shape or image.dtype != dtype:
        raise InputError(f"{what} cannot be decoded (corrupt or truncated PNG)", source=str(path))
    return image


def read_rgb(path: str | Path) -> np.ndarray:
    """(H, W, 3) uint8 RGB image from an 8-bit, 3-channel PNG."""
    path = Path(path)
    w, h, depth, color = png_header(path, "RGB image")
    if depth != 8 or color != 2:
        raise InputError(f"RGB image is {depth}-bit {_COLOR_TYPES.get(color, f'colour type {color}')} "
                         f"(expected an 8-bit 3-channel RGB PNG)", source=str(path))
    return cv2.cvtColor(_decode(path, "RGB image", (h, w, 3), np.uint8), cv2.COLOR_BGR2RGB)


def read_gray(path: str | Path, what: str = "IR image", size: tuple[int, int] | None = None) -> np.ndarray:
    """(H, W) uint8 image from an 8-bit single-channel PNG; ``size = (width, height)`` it must have."""
    path = Path(path)
    w, h, depth, color = png_header(path, what)
    if depth != 8 or color != 0:
        raise InputError(f"{what} is {depth}-bit {_COLOR_TYPES.get(color, f'colour type {color}')} "
                         f"(expected an 8-bit single-channel PNG)", source=str(path))
    if size is not None and (w, h) != tuple(size):
        raise InputError(f"{what} is {w}x{h} pixels (expected {size[0]}x{size[1]})", source=str(path))
    return _decode(path, what, (h, w), np.uint8)


def read_depth(path: str | Path, size: tuple[int, int] | None = None) -> np.ndarray:
    """(H, W) uint16 depth PNG (0 = no reading); ``size = (width, height)`` it must have."""
    path = Path(path)
    w, h, depth, color = png_header(path, "depth image")
    if depth != 16 or color != 0:
        raise InputError(f"depth image is {depth}-bit {_COLOR_TYPES.get(color, f'colour type {color}')} "
                         f"(expected a 16-bit single-channel PNG)", source=str(path))
    if size is not None and (w, h) != tuple(size):
        raise InputError(f"depth image is {w}x{h} pixels (expected {size[0]}x{size[1]}, the RGB image's size)",
                         source=str(path))
    image = _decode(path, "depth image", (h, w), np.uint16)
    if not image.any():
        raise InputError("depth image has no valid reading (all pixels are 0)", source=str(path))
    return image


def _numbers(entry: dict, key: str, count: int, source: str) -> np.ndarray:
    value = entry[key]
    ok = isinstance(value, list) and len(value) == count and all(
        isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
    if not ok:
        raise InputError(f"'{key}': expected a list of {count} numbers, got {_short(value)}", source=source)
    try:
        arr = np.asarray(value, dtype=float)
    except OverflowError:  # an integer beyond the float range
        arr = np.full(count, np.inf)
    if not np.all(np.isfinite(arr)):
        raise InputError(f"'{key}': expected finite numbers, got {_short(value)}", source=source)
    return arr


def _check_range(value: float, lo: float, hi: float, field: str, what: str, source: str) -> None:
    """One-line InputError naming ``field``, the range ``[lo, hi]`` and ``value`` unless it lies inside."""
    if not lo <= value <= hi:
        raise InputError(f"{field}: expected {what} in [{lo:g}, {hi:g}], got {value:g}", source=source)


def _short(value) -> str:
    text = json.dumps(value) if not isinstance(value, float) or math.isfinite(value) else repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def parse_camera(entry, source: str) -> CameraInfo:
    """Validate one ``scene_camera`` entry (a dict, see the module docstring)."""
    if not isinstance(entry, dict):
        raise InputError(f"expected a JSON object with {', '.join(CAMERA_KEYS[:2])}, got {_short(entry)}",
                         source=source)
    unknown = sorted(set(entry) - set(CAMERA_KEYS))
    if unknown:
        raise InputError(f"unknown key(s) {', '.join(repr(k) for k in unknown)} (expected only "
                         f"{', '.join(CAMERA_KEYS)})", source=source)
    for key in ("cam_K", "depth_scale"):
        if key not in entry:
            raise InputError(f"'{key}' is missing (expected {'9 numbers, row-major' if key == 'cam_K' else 'mm per depth unit'})",
                             source=source)
    K = _numbers(entry, "cam_K", 9, source).reshape(3, 3)
    if not (K[0, 0] > 0 and K[1, 1] > 0):
        raise InputError(f"'cam_K': expected positive focal lengths fx, fy, got {K[0, 0]:g}, {K[1, 1]:g}",
                         source=source)
    if not (K[1, 0] == 0 and K[2, 0] == 0 and K[2, 1] == 0 and K[2, 2] == 1):
        raise InputError("'cam_K': expected [fx, s, cx, 0, fy, cy, 0, 0, 1]", source=source)
    for name, value in (("fx", K[0, 0]), ("fy", K[1, 1])):
        _check_range(value, *FOCAL_PX, f"'cam_K' {name}", "a focal length (px)", source)
    for name, value in (("cx", K[0, 2]), ("cy", K[1, 2])):
        _check_range(value, 0, MAX_SIDE_PX, f"'cam_K' {name}", "a principal point (px)", source)
    _check_range(K[0, 1], -K[0, 0], K[0, 0], "'cam_K' s", "a skew within ±fx (px)", source)
    scale = entry["depth_scale"]
    if not isinstance(scale, (int, float)) or isinstance(scale, bool) or not (
            abs(scale) < 1e300 and math.isfinite(scale) and scale > 0):
        raise InputError(f"'depth_scale': expected a positive number (mm per depth unit), got {_short(scale)}",
                         source=source)
    _check_range(scale, *DEPTH_SCALE_MM, "'depth_scale'", "a positive number (mm per depth unit)", source)
    R = t = None
    has_R, has_t = "cam_R_w2c" in entry, "cam_t_w2c" in entry
    if has_R != has_t:
        raise InputError("expected both 'cam_R_w2c' and 'cam_t_w2c' or neither", source=source)
    if has_R:
        R = _numbers(entry, "cam_R_w2c", 9, source).reshape(3, 3)
        if np.abs(R).max() > 1 + 1e-4 or np.abs(R @ R.T - np.eye(3)).max() > 1e-4 or np.linalg.det(R) < 0:
            raise InputError("'cam_R_w2c': expected a rotation matrix (orthonormal, determinant +1)", source=source)
        t = _numbers(entry, "cam_t_w2c", 3, source)
        for i, value in enumerate(t):
            _check_range(value, -MAX_TRANSLATION_MM, MAX_TRANSLATION_MM, f"'cam_t_w2c'[{i}]", "a translation (mm)",
                         source)
        t = t / 1000.0
    size = {}
    for key in ("width", "height"):
        if key in entry:
            v = entry[key]
            if not isinstance(v, int) or isinstance(v, bool) or not 0 < v <= MAX_SIDE_PX:
                raise InputError(f"'{key}': expected a positive integer (pixels) in [1, {MAX_SIDE_PX}], "
                                 f"got {_short(v)}", source=source)
            size[key] = v
    return CameraInfo(K, float(scale), R, t, size.get("width"), size.get("height"))


def read_camera(path: str | Path) -> CameraInfo:
    """Camera of one view from ``CAMERA.json`` (see the module docstring)."""
    return parse_camera(read_json(path, "camera file"), str(path))


def read_scene_camera(path: str | Path, view: int) -> CameraInfo:
    """Camera of view ``view`` from a BOP ``scene_camera.json`` (keys are view ids)."""
    data = read_json(path, "scene camera file")
    if not isinstance(data, dict) or str(view) not in data:
        views = ", ".join(sorted(data, key=lambda k: int(k) if k.isdigit() else 0)[:10]) if isinstance(data, dict) else ""
        raise InputError(f"no view {view} (expected one of: {views or 'none'})", source=str(path))
    return parse_camera(data[str(view)], f"{path} (view {view})")


def check_size(camera: CameraInfo, rgb: np.ndarray, source: str) -> None:
    """The camera's optional ``width``/``height`` must match the image."""
    h, w = rgb.shape[:2]
    if camera.width is not None and camera.width != w or camera.height is not None and camera.height != h:
        raise InputError(f"camera is {camera.width}x{camera.height} pixels but the images are {w}x{h} "
                         f"(expected equal sizes)", source=source)


def depth_to_metres(depth: np.ndarray, depth_scale: float) -> np.ndarray:
    """(H, W) float32 depth in metres (0 = no reading) from PNG units."""
    return depth.astype(np.float32) * np.float32(depth_scale / 1000.0)
