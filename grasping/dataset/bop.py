"""Encoders for the BOP scene format (https://github.com/thodan/bop_toolkit/blob/master/docs/bop_datasets_format.md).

Per scene folder: ``rgb/IIIIII.png``, ``depth/IIIIII.png`` (uint16, depth in mm = value x
``depth_scale``), ``mask_visib/IIIIII_KKKKKK.png`` (uint8, 255 = visible pixel of object K),
``scene_camera.json`` (``cam_K``, ``depth_scale``, ``cam_R_w2c``, ``cam_t_w2c`` in mm,
``width``, ``height``), ``scene_gt.json`` (``obj_id``, ``cam_R_m2c``, ``cam_t_m2c`` in mm) and
``scene_gt_info.json`` (``bbox_visib`` [x, y, w, h], ``px_count_visib``, ``px_count_valid``,
and with full masks ``bbox_obj``, ``px_count_all``, ``visib_fract``).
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


def gt_entry(obj_id: int, R_m2w: np.ndarray, p_w: np.ndarray, R_w2c: np.ndarray, t_w2c: np.ndarray) -> dict:
    R = R_w2c @ R_m2w
    t = R_w2c @ p_w + t_w2c
    return {"obj_id": int(obj_id), "cam_R_m2c": [round(float(v), 9) for v in R.ravel()],
            "cam_t_m2c": [round(float(v) * 1000.0, 6) for v in t]}


def bbox(mask: np.ndarray) -> list[int]:
    ys, xs = np.nonzero(mask)
    if len(xs) == 0:
        return [-1, -1, 0, 0]
    return [int(xs.min()), int(ys.min()), int(xs.max() - xs.min() + 1), int(ys.max() - ys.min() + 1)]


def gt_info_entry(visib: np.ndarray, depth_valid: np.ndarray, full: np.ndarray | None = None) -> dict:
    entry = {"bbox_visib": bbox(visib), "px_count_visib": int(visib.sum()),
             "px_count_valid": int((visib & depth_valid).sum())}
    if full is not None:
        n_all = int(full.sum())
        entry.update({"bbox_obj": bbox(full), "px_count_all": n_all,
                      "visib_fract": round(entry["px_count_visib"] / n_all, 6) if n_all else 0.0})
    return entry
