"""Encoders for the BOP format (https://github.com/thodan/bop_toolkit/blob/master/docs/bop_datasets_format.md).

Dataset root: ``camera.json`` (``fx``, ``fy``, ``cx``, ``cy``, ``depth_scale``, ``width``,
``height``), ``models/obj_OOOOOO.ply`` (model vertices in mm) and ``models/models_info.json``
(per ``obj_id``: ``diameter``, ``min_x/y/z``, ``size_x/y/z`` in mm). Per scene folder:
``rgb/IIIIII.png``, ``depth/IIIIII.png`` (uint16, depth in mm = value x ``depth_scale``),
``mask/IIIIII_KKKKKK.png`` and ``mask_visib/IIIIII_KKKKKK.png`` (uint8, 255 = pixel of the full
silhouette / of the visible part of instance K), ``scene_camera.json`` (``cam_K``,
``depth_scale``, ``cam_R_w2c``, ``cam_t_w2c`` in mm, ``width``, ``height``), ``scene_gt.json``
(``obj_id``, ``cam_R_m2c``, ``cam_t_m2c`` in mm: the model origin in the camera frame) and
``scene_gt_info.json`` (``bbox_obj``, ``bbox_visib`` [x, y, w, h], ``px_count_all``,
``px_count_valid``, ``px_count_visib``, ``visib_fract``).
"""

from __future__ import annotations

import cv2
import numpy as np

DEPTH_SCALE = 0.1  # mm per PNG unit: 0.1 mm steps, up to 6.5535 m


def png_bytes(image: np.ndarray, level: int = 3, strategy: int = cv2.IMWRITE_PNG_STRATEGY_DEFAULT) -> bytes:
    """PNG file bytes of ``image`` with zlib compression ``level`` and ``strategy``."""
    ok, buf = cv2.imencode(".png", image, [cv2.IMWRITE_PNG_COMPRESSION, level, cv2.IMWRITE_PNG_STRATEGY, strategy])
    if not ok:  # pragma: no cover - cv2 only fails on unsupported dtypes
        raise RuntimeError("PNG encoding failed")
    return buf.tobytes()


def rgb_png(rgb: np.ndarray) -> bytes:
    return png_bytes(cv2.cvtColor(np.ascontiguousarray(rgb), cv2.COLOR_RGB2BGR))


def depth_png(depth_m: np.ndarray, depth_scale: float = DEPTH_SCALE) -> bytes:
    """16-bit depth PNG; readings beyond the 16-bit range become 0 (no reading).

    zlib level 1 with run-length matching: a noisy depth image compresses poorly whatever the
    effort (level 3 gives files 5 % smaller in twice the time: 17.8 against 9.5 ms a frame)."""
    units = np.round(np.asarray(depth_m, dtype=np.float64) * 1000.0 / depth_scale)
    units = np.where((units > 0) & (units <= 65535), units, 0).astype(np.uint16)
    return png_bytes(units, level=1, strategy=cv2.IMWRITE_PNG_STRATEGY_RLE)


def mask_png(mask: np.ndarray) -> bytes:
    return png_bytes(np.asarray(mask, dtype=bool).astype(np.uint8) * np.uint8(255))


def root_camera(K: np.ndarray, width: int, height: int, depth_scale: float = DEPTH_SCALE) -> dict:
    """The dataset root's ``camera.json``: one camera's intrinsics (px) and depth scale."""
    K = np.asarray(K, dtype=float)
    return {"cx": round(float(K[0, 2]), 6), "cy": round(float(K[1, 2]), 6), "depth_scale": depth_scale,
            "fx": round(float(K[0, 0]), 6), "fy": round(float(K[1, 1]), 6), "height": int(height),
            "width": int(width)}


def camera_entry(K: np.ndarray, R: np.ndarray, t_m: np.ndarray, width: int, height: int,
                 depth_scale: float = DEPTH_SCALE) -> dict:
    return {
        "cam_K": [round(float(v), 6) for v in np.asarray(K).ravel()],
        "depth_scale": depth_scale,
        "cam_R_w2c": [round(float(v), 9) for v in np.asarray(R).ravel()],
        "cam_t_w2c": [round(float(v) * 1000.0, 6) for v in np.asarray(t_m).ravel()],
        "width": int(width),
        "height": int(height),
    }


def gt_entry(obj_id: int, R_m2c: np.ndarray, t_m2c: np.ndarray) -> dict:
    """One ``scene_gt`` entry: the model's pose in the camera frame (``t_m2c`` in m, written in mm)."""
    return {"obj_id": int(obj_id), "cam_R_m2c": [round(float(v), 9) for v in np.asarray(R_m2c).ravel()],
            "cam_t_m2c": [round(float(v) * 1000.0, 6) for v in np.asarray(t_m2c)]}


def bbox(mask: np.ndarray) -> list[int]:
    ys, xs = np.nonzero(mask)
    if len(xs) == 0:
        return [-1, -1, 0, 0]
    return [int(xs.min()), int(ys.min()), int(xs.max() - xs.min() + 1), int(ys.max() - ys.min() + 1)]


def _spans(hulls: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pixel rows ``v`` and inclusive column ranges ``[u0, u1]`` whose pixel centres lie in one
    of the convex polygons ``hulls`` (each (n, 2) px, vertices in order): the pixels the renderer
    covers, as it samples each pixel at its OpenCV coordinates (see :mod:`sim.camera`). All
    edges at once: each edge gives its x at every pixel row it crosses; per polygon and row the
    span runs from the smallest to the largest."""
    a = np.concatenate(hulls)
    b = np.concatenate([np.roll(h, -1, axis=0) for h in hulls])
    part = np.repeat(np.arange(len(hulls)), [len(h) for h in hulls])
    lo, hi = np.minimum(a[:, 1], b[:, 1]), np.maximum(a[:, 1], b[:, 1])
    r0, r1 = np.ceil(lo).astype(np.int64), np.floor(hi).astype(np.int64)
    count = np.where((hi > lo), np.maximum(r1 - r0 + 1, 0), 0)
    edge = np.repeat(np.arange(len(a)), count)
    v = r0[edge] + (np.arange(len(edge)) - np.repeat(np.cumsum(count) - count, count))
    t = (v - a[edge, 1]) / (b[edge, 1] - a[edge, 1])
    x = a[edge, 0] + t * (b[edge, 0] - a[edge, 0])
    key, inverse = np.unique(part[edge] * (1 << 32) + (v + (1 << 31)), return_inverse=True)
    u0 = np.full(len(key), np.inf)
    u1 = np.full(len(key), -np.inf)
    np.minimum.at(u0, inverse, x)
    np.maximum.at(u1, inverse, x)
    u0, u1 = np.ceil(u0), np.floor(u1)
    keep = u0 <= u1
    rows = (key % (1 << 32)) - (1 << 31)
    return rows[keep].astype(int), u0[keep].astype(int), u1[keep].astype(int)


def silhouette(parts: list[np.ndarray], R_m2c: np.ndarray, t_m2c: np.ndarray, K: np.ndarray, width: int,
               height: int) -> tuple[np.ndarray, list[int], int]:
    """Full silhouette of a model placed at ``R_m2c``, ``t_m2c`` (m) in a ``width`` x ``height``
    camera ``K``: the union of the projected convex hulls of ``parts`` (model points (n, 3), m,
    see :meth:`sim.objects.base.ObjectSpec.convex_parts`), a pixel set where its centre falls
    inside. Returns ``(mask (height, width) bool, bbox_obj [x, y, w, h], px_count_all)``; like
    bop_toolkit's ``calc_gt_info`` the box and the count cover the silhouette beyond the image
    too, up to one image size past each border (so a cut object has ``visib_fract`` < 1).

    No render: the parts' pixel spans row by row (:func:`_spans`), summed as +1/-1 steps on a
    canvas the size of the silhouette's box and accumulated along the rows. Measured against
    rendering each object alone (21 objects of 8 scenes of ``tabletop.toml``): 1 pixel different
    in 138418, 3 ms against 74 ms per object."""
    K = np.asarray(K, dtype=float)
    hulls = []
    for pts in parts:
        pc = np.asarray(pts, dtype=float) @ np.asarray(R_m2c).T + np.asarray(t_m2c)
        pc = pc[pc[:, 2] > 1e-3]  # in front of the camera
        if len(pc) >= 3:
            uv = pc[:, :2] / pc[:, 2:3] * [K[0, 0], K[1, 1]] + [K[0, 2], K[1, 2]]
            hulls.append(cv2.convexHull(uv.astype(np.float32)).reshape(-1, 2).astype(np.float64))
    v, u0, u1 = _spans(hulls) if hulls else (np.zeros(0, int),) * 3
    inside = (v >= -height) & (v < 2 * height)
    v, u0, u1 = v[inside], np.maximum(u0[inside], -width), np.minimum(u1[inside], 2 * width - 1)
    keep = u0 <= u1
    v, u0, u1 = v[keep], u0[keep], u1[keep]
    if len(v) == 0:
        return np.zeros((height, width), bool), [-1, -1, 0, 0], 0
    x0, y0 = int(u0.min()), int(v.min())
    steps = np.zeros((int(v.max()) - y0 + 1, int(u1.max()) - x0 + 2), np.int32)
    np.add.at(steps, (v - y0, u0 - x0), 1)
    np.add.at(steps, (v - y0, u1 - x0 + 1), -1)
    canvas = np.cumsum(steps, axis=1)[:, :-1] > 0
    ys, xs = np.nonzero(canvas)
    box = [int(xs.min() + x0), int(ys.min() + y0), int(xs.max() - xs.min() + 1), int(ys.max() - ys.min() + 1)]
    mask = np.zeros((height, width), bool)
    cx0, cy0 = max(x0, 0), max(y0, 0)
    cx1, cy1 = min(x0 + canvas.shape[1], width), min(y0 + canvas.shape[0], height)
    if cx1 > cx0 and cy1 > cy0:
        mask[cy0:cy1, cx0:cx1] = canvas[cy0 - y0:cy1 - y0, cx0 - x0:cx1 - x0]
    return mask, box, len(xs)


def gt_info_entry(visib: np.ndarray, depth_valid: np.ndarray, full: np.ndarray | None = None,
                  bbox_obj: list[int] | None = None, px_count_all: int | None = None) -> dict:
    """One ``scene_gt_info`` entry. ``visib``, ``full``: the visible part and the full silhouette
    within the image (bool (H, W)); ``bbox_obj`` and ``px_count_all`` default to those of
    ``full`` (pass those of :func:`silhouette`, which reach past the image). Without ``full``
    only ``bbox_visib``, ``px_count_visib`` and ``px_count_valid`` (of the visible part)."""
    entry = {"bbox_visib": bbox(visib), "px_count_visib": int(visib.sum())}
    if full is None:
        entry["px_count_valid"] = int((visib & depth_valid).sum())
        return entry
    n_all = int(full.sum()) if px_count_all is None else int(px_count_all)
    entry.update({"bbox_obj": bbox(full) if bbox_obj is None else list(bbox_obj), "px_count_all": n_all,
                  "px_count_valid": int((full & depth_valid).sum()),
                  "visib_fract": round(entry["px_count_visib"] / n_all, 6) if n_all else 0.0})
    return entry


def ply_bytes(vertices_mm: np.ndarray, faces: np.ndarray, comment: str = "") -> bytes:
    """A binary little-endian PLY: ``vertices_mm`` (n, 3) as float32 ``x y z``, ``faces`` (m, 3)
    as ``vertex_indices`` (uchar count, int32 indices). Plain numpy; same input, same bytes."""
    v = np.asarray(vertices_mm, dtype="<f4")
    f = np.asarray(faces, dtype=np.int64)
    header = ["ply", "format binary_little_endian 1.0"] + [f"comment {c}" for c in comment.splitlines()] + [
        f"element vertex {len(v)}", "property float x", "property float y", "property float z",
        f"element face {len(f)}", "property list uchar int vertex_indices", "end_header"]
    rows = np.zeros(len(f), dtype=[("n", "u1"), ("i", "<i4", (3,))])
    rows["n"], rows["i"] = 3, f
    return ("\n".join(header) + "\n").encode("ascii") + v.tobytes() + rows.tobytes()


def model_info(vertices_mm: np.ndarray) -> dict:
    """A ``models_info`` entry (mm): ``diameter`` (the largest distance between two vertices,
    taken over the convex hull's vertices), ``min_x/y/z`` and ``size_x/y/z`` of the bounding box."""
    from scipy.spatial import ConvexHull
    from scipy.spatial.distance import pdist

    v = np.asarray(vertices_mm, dtype=float)
    diameter = float(pdist(v[ConvexHull(v).vertices]).max())
    lo, size = v.min(axis=0), v.max(axis=0) - v.min(axis=0)
    info = {"diameter": round(diameter, 6)}
    for axis, a, s in zip("xyz", lo, size):
        info[f"min_{axis}"], info[f"size_{axis}"] = round(float(a), 6), round(float(s), 6)
    return info
