"""Read and validate what a real RGBD camera gives: a colour image, a depth image and the camera.

Every problem is an :class:`~graspchain.errors.InputError` naming the file and what was
expected. Files are told apart by their signature, not their name. Image headers are checked
before decoding (size, bit depth, channels), so a decompression bomb (a tiny file declaring
100000 x 100000 pixels) is refused without allocating the image; libpng's and libjpeg's own
messages never reach stderr.

- colour: an 8-bit 3-channel PNG or JPEG (baseline or progressive, 3 components); a JPEG whose
  entropy data libjpeg reports corrupt is refused, not read half grey;
- depth: a 16-bit single-channel PNG (0 = no reading; millimetres = value x ``depth_scale``) or
  a ``.npy`` array of float32/float64 metres (H, W) (NaN or 0 = no reading, every other value in
  :data:`DEPTH_M`; read with ``allow_pickle=False`` after its header is checked; the camera's
  ``depth_scale`` is then not used).

The camera JSON is one of three forms (told apart by ``cam_K`` / ``fx``):

- a BOP ``scene_camera`` entry (one view), also this project's own ``CAMERA.json``:
  ``cam_K``: 9 numbers, the row-major 3x3 intrinsics (pixels): focal lengths ``fx, fy`` in
  :data:`FOCAL_PX`, principal point ``cx, cy`` in ``[0, MAX_SIDE_PX]``, skew ``|s| <= fx``;
  ``depth_scale``: depth in millimetres = PNG value x ``depth_scale``, in :data:`DEPTH_SCALE_MM`;
  optional ``cam_R_w2c`` (9 numbers, a rotation) and ``cam_t_w2c`` (3 numbers, mm, each within
  ``±MAX_TRANSLATION_MM``), both or neither: ``x_cam = R @ x_world + t``; optional ``width`` and
  ``height`` (pixels, at most ``MAX_SIDE_PX``), which must match the images; the other
  documented optional BOP keys (:data:`IGNORED_KEYS`: ``view_level``, T-LESS's ``elev`` and
  ``mode``) are accepted (numbers) and ignored: they describe how the view was captured;
- a BOP dataset's root ``camera.json``: ``fx``, ``fy``, ``cx``, ``cy`` (the same ranges),
  ``width``, ``height`` and, needed only for a PNG depth image, ``depth_scale``.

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
import tempfile
import tokenize
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from graspchain.errors import InputError
from graspchain.io import read_json

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
JPEG_SIGNATURE = b"\xff\xd8\xff"
NPY_SIGNATURE = b"\x93NUMPY"
MAX_SIDE_PX = 16384
MAX_PIXELS = 50_000_000
FOCAL_PX = (1.0, 1e6)
DEPTH_SCALE_MM = (1e-3, 100.0)
DEPTH_M = (1e-3, 100.0)
MAX_TRANSLATION_MM = 1e5
IGNORED_KEYS = ("view_level", "elev", "mode")
CAMERA_KEYS = ("cam_K", "depth_scale", "cam_R_w2c", "cam_t_w2c", "width", "height", *IGNORED_KEYS)
ROOT_CAMERA_KEYS = ("fx", "fy", "cx", "cy", "width", "height", "depth_scale")
_COLOR_TYPES = {0: "grey", 2: "RGB", 3: "palette", 4: "grey+alpha", 6: "RGBA"}
# JPEG start-of-frame markers (SOF0-SOF15 less DHT, JPG and DAC), which carry the image size
_JPEG_SOF = frozenset(range(0xC0, 0xD0)) - {0xC4, 0xC8, 0xCC}


@dataclass(frozen=True)
class CameraInfo:
    """Intrinsics ``K`` (3, 3) in pixels, ``depth_scale`` (mm per PNG unit; None where a root
    ``camera.json`` has none) and optional world-to-camera extrinsics ``R`` (3, 3) and ``t``
    (3,) in metres (``x_cam = R x_world + t``)."""

    K: np.ndarray
    depth_scale: float | None
    R: np.ndarray | None = None
    t: np.ndarray | None = None
    width: int | None = None
    height: int | None = None


def _file_head(path: Path, what: str, kind: str) -> bytes:
    """The first 33 bytes of ``path`` (enough for a PNG's IHDR and any signature)."""
    try:
        if not stat.S_ISREG(os.stat(path).st_mode):
            raise InputError(f"{what} is not a regular file (expected a {kind} file)", source=str(path))
        with open(path, "rb") as fh:
            return fh.read(33)
    except FileNotFoundError:
        raise InputError(f"{what} not found (expected an existing {kind} file)", source=str(path)) from None
    except OSError as exc:
        raise InputError(f"cannot read {what} ({exc.strerror})", source=str(path)) from None


def _check_pixels(width: int, height: int, path: Path, what: str) -> None:
    if not (0 < width <= MAX_SIDE_PX and 0 < height <= MAX_SIDE_PX and width * height <= MAX_PIXELS):
        raise InputError(f"{what} declares {width}x{height} pixels (expected at most {MAX_SIDE_PX} per side "
                         f"and {MAX_PIXELS} in all)", source=str(path))


def _png_ihdr(head: bytes, path: Path, what: str, kind: str) -> tuple[int, int, int, int]:
    if len(head) < 33 or head[:8] != PNG_SIGNATURE or head[12:16] != b"IHDR":
        raise InputError(f"{what} is not a {kind} file (expected a {kind} image)", source=str(path))
    width, height, depth, color = struct.unpack(">IIBB", head[16:26])
    _check_pixels(width, height, path, what)
    return width, height, depth, color


def png_header(path: Path, what: str) -> tuple[int, int, int, int]:
    """``(width, height, bit depth, colour type)`` from the IHDR chunk, without decoding."""
    path = Path(path)
    return _png_ihdr(_file_head(path, what, "PNG"), path, what, "PNG")


def jpeg_header(data: bytes, path: Path, what: str) -> tuple[int, int, int, int]:
    """``(width, height, bits per sample, components)`` from a JPEG's start-of-frame segment,
    without decoding; the segments before it are walked by their lengths."""
    i = 2
    while i + 4 <= len(data) and data[i] == 0xFF:
        marker = data[i + 1]
        if marker == 0xFF:  # fill byte
            i += 1
            continue
        if marker in (0xD9, 0xDA):  # end of image or start of scan before any frame header
            break
        if marker == 0x01 or 0xD0 <= marker <= 0xD7:  # markers without a length
            i += 2
            continue
        length = struct.unpack(">H", data[i + 2:i + 4])[0]
        if marker in _JPEG_SOF and length >= 8 and i + 10 <= len(data):
            bits, height, width, components = struct.unpack(">BHHB", data[i + 4:i + 10])
            _check_pixels(width, height, path, what)
            return width, height, bits, components
        if length < 2:
            break
        i += 2 + length
    raise InputError(f"{what} cannot be decoded (corrupt or truncated JPEG: no frame header)", source=str(path))


@contextlib.contextmanager
def _stderr_captured():
    """Route file descriptor 2 to a temporary file for the block and yield a list that then
    holds what was written there: libpng and libjpeg print their own ``libpng error: ...`` /
    ``Corrupt JPEG data: ...`` lines on fd 2, before (or instead of) our one-line error."""
    sys.stderr.flush()
    saved = os.dup(2)
    captured: list[str] = []
    with tempfile.TemporaryFile() as tmp:
        os.dup2(tmp.fileno(), 2)
        try:
            yield captured
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            captured.append(tmp.read(4096).decode("utf-8", "replace"))


def _read_bytes(path: Path, what: str) -> bytes:
    try:
        return path.read_bytes()
    except OSError as exc:
        raise InputError(f"cannot read {what} ({exc.strerror})", source=str(path)) from None


def _decode(data: bytes, path: Path, what: str, shape: tuple, dtype, kind: str = "PNG") -> np.ndarray:
    with _stderr_captured() as messages:
        image = cv2.imdecode(np.frombuffer(data, dtype=np.uint8), cv2.IMREAD_UNCHANGED)
    if image is None or image.shape != shape or image.dtype != dtype:
        raise InputError(f"{what} cannot be decoded (corrupt or truncated {kind})", source=str(path))
    if kind == "JPEG" and "Corrupt JPEG data" in messages[0]:  # libjpeg decoded it, filling in grey
        raise InputError(f"{what} cannot be decoded (corrupt JPEG data)", source=str(path))
    return image


def _read_jpeg_rgb(path: Path) -> np.ndarray:
    data = _read_bytes(path, "RGB image")
    w, h, bits, components = jpeg_header(data, path, "RGB image")
    if bits != 8 or components != 3:
        raise InputError(f"RGB image is a {bits}-bit {components}-component JPEG (expected an 8-bit "
                         f"3-component colour JPEG)", source=str(path))
    if not data.rstrip(b"\0\r\n ").endswith(b"\xff\xd9"):  # libjpeg would pad a cut file with grey
        raise InputError("RGB image cannot be decoded (truncated JPEG: no end-of-image marker)", source=str(path))
    return cv2.cvtColor(_decode(data, path, "RGB image", (h, w, 3), np.uint8, "JPEG"), cv2.COLOR_BGR2RGB)


def read_rgb(path: str | Path) -> np.ndarray:
    """(H, W, 3) uint8 RGB image from an 8-bit, 3-channel PNG or JPEG."""
    path = Path(path)
    head = _file_head(path, "RGB image", "PNG or JPEG")
    if head.startswith(JPEG_SIGNATURE):
        return _read_jpeg_rgb(path)
    w, h, depth, color = _png_ihdr(head, path, "RGB image", "PNG or JPEG")
    if depth != 8 or color != 2:
        raise InputError(f"RGB image is {depth}-bit {_COLOR_TYPES.get(color, f'colour type {color}')} "
                         f"(expected an 8-bit 3-channel RGB PNG)", source=str(path))
    image = _decode(_read_bytes(path, "RGB image"), path, "RGB image", (h, w, 3), np.uint8)
    return cv2.cvtColor(image, cv2.COLOR_BGR2RGB)


def read_gray(path: str | Path, what: str = "IR image", size: tuple[int, int] | None = None) -> np.ndarray:
    """(H, W) uint8 image from an 8-bit single-channel PNG; ``size = (width, height)`` it must have."""
    path = Path(path)
    w, h, depth, color = png_header(path, what)
    if depth != 8 or color != 0:
        raise InputError(f"{what} is {depth}-bit {_COLOR_TYPES.get(color, f'colour type {color}')} "
                         f"(expected an 8-bit single-channel PNG)", source=str(path))
    if size is not None and (w, h) != tuple(size):
        raise InputError(f"{what} is {w}x{h} pixels (expected {size[0]}x{size[1]})", source=str(path))
    return _decode(_read_bytes(path, what), path, what, (h, w), np.uint8)


def _size_error(w: int, h: int, size: tuple[int, int], path: Path) -> InputError:
    return InputError(f"depth image is {w}x{h} pixels (expected {size[0]}x{size[1]}, the RGB image's size)",
                      source=str(path))


def _read_npy_depth(path: Path, size: tuple[int, int] | None) -> np.ndarray:
    """(H, W) float32 metres (0 = no reading) from a ``.npy`` of float metres; the header (dtype,
    shape, length) is checked before the data are read."""
    fmt = np.lib.format
    try:
        with open(path, "rb") as fh:
            version = fmt.read_magic(fh)
            if version not in ((1, 0), (2, 0)):
                raise ValueError(f"version {version}")
            read_header = fmt.read_array_header_1_0 if version == (1, 0) else fmt.read_array_header_2_0
            shape, fortran, dtype = read_header(fh)
            offset = fh.tell()
    except OSError as exc:
        raise InputError(f"cannot read depth image ({exc.strerror})", source=str(path)) from None
    except (ValueError, SyntaxError, TypeError, tokenize.TokenError):  # what numpy's header parser raises
        raise InputError("depth image is not a valid .npy file (corrupt header)", source=str(path)) from None
    if dtype.kind != "f" or dtype.itemsize not in (4, 8):
        what = "an object array (pickled)" if dtype.hasobject else f"dtype {dtype}"
        raise InputError(f"depth image (.npy) holds {what} (expected float32 or float64 metres)", source=str(path))
    if len(shape) != 2:
        raise InputError(f"depth image (.npy) has shape {shape} (expected (H, W))", source=str(path))
    h, w = shape
    _check_pixels(w, h, path, "depth image")
    if size is not None and (w, h) != tuple(size):
        raise _size_error(w, h, size, path)
    if os.path.getsize(path) != offset + w * h * dtype.itemsize:
        raise InputError("depth image (.npy) is truncated or has trailing data", source=str(path))
    try:
        depth = np.load(path, allow_pickle=False)
    except (OSError, ValueError):  # pragma: no cover - the header and the length were checked
        raise InputError("depth image is not a valid .npy file", source=str(path)) from None
    reading = ~np.isnan(depth) & (depth != 0)
    outside = reading & ~((depth >= DEPTH_M[0]) & (depth <= DEPTH_M[1]))
    if outside.any():
        row, col = np.argwhere(outside)[0]
        raise InputError(f"depth image: expected depth in metres in [{DEPTH_M[0]:g}, {DEPTH_M[1]:g}] (NaN or 0 = "
                         f"no reading), got {float(depth[row, col]):g} at row {row}, column {col}", source=str(path))
    if not reading.any():
        raise InputError("depth image has no valid reading (all pixels are NaN or 0)", source=str(path))
    return np.where(reading, depth, 0).astype(np.float32)


def read_depth(path: str | Path, size: tuple[int, int] | None = None) -> np.ndarray:
    """(H, W) depth; ``size = (width, height)`` it must have. A 16-bit PNG gives uint16 PNG units
    (0 = no reading); a ``.npy`` of float metres gives float32 metres (NaN and 0 become 0 = no
    reading). :func:`depth_in_metres` turns either into metres."""
    path = Path(path)
    head = _file_head(path, "depth image", "PNG or .npy")
    if head.startswith(NPY_SIGNATURE):
        return _read_npy_depth(path, size)
    w, h, depth, color = _png_ihdr(head, path, "depth image", "PNG or .npy")
    if depth != 16 or color != 0:
        raise InputError(f"depth image is {depth}-bit {_COLOR_TYPES.get(color, f'colour type {color}')} "
                         f"(expected a 16-bit single-channel PNG)", source=str(path))
    if size is not None and (w, h) != tuple(size):
        raise _size_error(w, h, size, path)
    image = _decode(_read_bytes(path, "depth image"), path, "depth image", (h, w), np.uint16)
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


def _number(entry: dict, key: str, what: str, source: str) -> float:
    """``entry[key]`` as a finite float (``what`` says what it is), else one line naming it."""
    value = entry[key]
    if not isinstance(value, (int, float)) or isinstance(value, bool) or not (
            abs(value) < 1e300 and math.isfinite(value)):
        raise InputError(f"'{key}': expected {what}, got {_short(value)}", source=source)
    return float(value)


def _check_range(value: float, lo: float, hi: float, field: str, what: str, source: str) -> None:
    """One-line InputError naming ``field``, the range ``[lo, hi]`` and ``value`` unless it lies inside."""
    if not lo <= value <= hi:
        raise InputError(f"{field}: expected {what} in [{lo:g}, {hi:g}], got {value:g}", source=source)


def _short(value) -> str:
    text = json.dumps(value) if not isinstance(value, float) or math.isfinite(value) else repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def _check_keys(entry: dict, allowed: tuple, source: str) -> None:
    unknown = sorted(set(entry) - set(allowed))
    if unknown:
        raise InputError(f"unknown key(s) {', '.join(repr(k) for k in unknown)} (expected only "
                         f"{', '.join(allowed)})", source=source)


def _check_intrinsics(K: np.ndarray, field, source: str) -> None:
    """Focal lengths, principal point and skew of ``K`` in range; ``field(name)`` labels each."""
    for name, value in (("fx", K[0, 0]), ("fy", K[1, 1])):
        _check_range(value, *FOCAL_PX, field(name), "a focal length (px)", source)
    for name, value in (("cx", K[0, 2]), ("cy", K[1, 2])):
        _check_range(value, 0, MAX_SIDE_PX, field(name), "a principal point (px)", source)
    _check_range(K[0, 1], -K[0, 0], K[0, 0], field("s"), "a skew within ±fx (px)", source)


def _depth_scale(entry: dict, source: str) -> float:
    scale = _number(entry, "depth_scale", "a positive number (mm per depth unit)", source)
    if not scale > 0:
        raise InputError(f"'depth_scale': expected a positive number (mm per depth unit), got {_short(scale)}",
                         source=source)
    _check_range(scale, *DEPTH_SCALE_MM, "'depth_scale'", "a positive number (mm per depth unit)", source)
    return scale


def _image_size(entry: dict, source: str) -> dict:
    size = {}
    for key in ("width", "height"):
        if key in entry:
            v = entry[key]
            if not isinstance(v, int) or isinstance(v, bool) or not 0 < v <= MAX_SIDE_PX:
                raise InputError(f"'{key}': expected a positive integer (pixels) in [1, {MAX_SIDE_PX}], "
                                 f"got {_short(v)}", source=source)
            size[key] = v
    return size


def _parse_root_camera(entry: dict, source: str) -> CameraInfo:
    """A BOP dataset's root ``camera.json`` (``fx, fy, cx, cy, width, height``, optional ``depth_scale``)."""
    _check_keys(entry, ROOT_CAMERA_KEYS, source)
    for key in ROOT_CAMERA_KEYS[:6]:
        if key not in entry:
            raise InputError(f"'{key}' is missing (expected BOP camera.json keys {', '.join(ROOT_CAMERA_KEYS[:6])} "
                             f"and optional depth_scale)", source=source)
    v = {k: _number(entry, k, "a number (px)", source) for k in ROOT_CAMERA_KEYS[:4]}
    K = np.array([[v["fx"], 0.0, v["cx"]], [0.0, v["fy"], v["cy"]], [0.0, 0.0, 1.0]])
    _check_intrinsics(K, lambda name: f"'{name}'", source)
    scale = _depth_scale(entry, source) if "depth_scale" in entry else None
    size = _image_size(entry, source)
    return CameraInfo(K, scale, None, None, size["width"], size["height"])


def parse_camera(entry, source: str) -> CameraInfo:
    """Validate one camera: a ``scene_camera`` entry or a root ``camera.json`` (a dict, see the
    module docstring)."""
    if not isinstance(entry, dict):
        raise InputError(f"expected a JSON object with {', '.join(CAMERA_KEYS[:2])}, got {_short(entry)}",
                         source=source)
    if "cam_K" not in entry and any(k in entry for k in ROOT_CAMERA_KEYS[:4]):
        return _parse_root_camera(entry, source)
    if entry and all(isinstance(k, str) and k.isdigit() for k in entry):
        raise InputError("expected one view's camera, got a whole scene_camera.json (keys are view ids): "
                         "use --scene DIR --view N", source=source)
    _check_keys(entry, CAMERA_KEYS, source)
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
    _check_intrinsics(K, lambda name: f"'cam_K' {name}", source)
    scale = _depth_scale(entry, source)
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
    size = _image_size(entry, source)
    for key in IGNORED_KEYS:
        if key in entry:
            _number(entry, key, "a number", source)
    return CameraInfo(K, scale, R, t, size.get("width"), size.get("height"))


def read_camera(path: str | Path) -> CameraInfo:
    """Camera of one view from a camera JSON file (see the module docstring for its forms)."""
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


def depth_in_metres(depth: np.ndarray, camera: CameraInfo, source: str) -> np.ndarray:
    """(H, W) float32 metres from what :func:`read_depth` gave: PNG units are scaled by the
    camera's ``depth_scale`` (which a root ``camera.json`` may lack: one line naming ``source``),
    float metres pass through."""
    if depth.dtype == np.float32:
        return depth
    if camera.depth_scale is None:
        raise InputError("'depth_scale' is missing (expected mm per depth unit: the depth image is a 16-bit PNG)",
                         source=source)
    return depth_to_metres(depth, camera.depth_scale)


def ply_bytes(points: np.ndarray, colours: np.ndarray, frame: str) -> bytes:
    """A binary little-endian PLY of ``points`` (n, 3) metres (float32 x, y, z) in ``frame``
    (named in a header comment) and ``colours`` (n, 3) uint8 (red, green, blue): the format
    open3d, MeshLab and CloudCompare read."""
    n = len(points)
    vertex = np.empty(n, dtype=[("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("red", "u1"), ("green", "u1"),
                                ("blue", "u1")])
    for i, axis in enumerate("xyz"):
        vertex[axis] = points[:, i]
    for i, channel in enumerate(("red", "green", "blue")):
        vertex[channel] = colours[:, i]
    header = ("ply\nformat binary_little_endian 1.0\n"
              f"comment graspchain infer: points of the segmented objects, metres, {frame} frame\n"
              f"element vertex {n}\nproperty float x\nproperty float y\nproperty float z\n"
              "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n")
    return header.encode("ascii") + vertex.tobytes()
