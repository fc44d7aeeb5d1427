"""Overlay image of an :class:`~perception.pipeline.Analysis`: tinted masks and outlines, bottle
axes with the grasp ring (the grasp radius at the grasp height), sheet rectangles and labels."""

from __future__ import annotations

import cv2
import numpy as np

from perception.observations import Bottle, Observation, Sheet

# RGB per class
COLOURS = {"bottle": (255, 140, 0), "sheet": (0, 200, 255), "other": (200, 60, 200)}


def _poly(points_uv: np.ndarray) -> np.ndarray:
    return np.round(points_uv).astype(np.int32).reshape(-1, 1, 2)


def draw(rgb: np.ndarray, analysis) -> np.ndarray:
    """(H, W, 3) uint8 RGB overlay of ``analysis`` on ``rgb``."""
    out = rgb.astype(np.float32)
    for det in analysis.detections:
        colour = np.array(COLOURS[det.observation.kind], dtype=np.float32)
        out[det.mask] = 0.55 * out[det.mask] + 0.45 * colour
    out = np.clip(out, 0, 255).astype(np.uint8)
    for det in analysis.detections:
        colour = tuple(int(c) for c in COLOURS[det.observation.kind])
        contours, _ = cv2.findContours(det.mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        cv2.drawContours(out, contours, -1, colour, 1, cv2.LINE_AA)
        if "axis_line" in det.drawing:
            uv = analysis.to_pixels(det.drawing["axis_line"])
            cv2.polylines(out, [_poly(uv)], False, (255, 255, 255), 2, cv2.LINE_AA)
            ring = analysis.to_pixels(det.drawing["grasp_ring"])
            cv2.polylines(out, [_poly(ring)], True, (255, 255, 0), 2, cv2.LINE_AA)
        if "corners" in det.drawing:
            uv = analysis.to_pixels(det.drawing["corners"])
            cv2.polylines(out, [_poly(uv)], True, (255, 255, 255), 2, cv2.LINE_AA)
        v, u = np.nonzero(det.mask)
        if len(u) == 0:
            continue
        text = _label(det.observation)
        org = (int(np.clip(u.min(), 2, out.shape[1] - 150)), int(np.clip(v.min() - 6, 12, out.shape[0] - 4)))
        (tw, th), base = cv2.getTextSize(text, cv2.FONT_HERSHEY_SIMPLEX, 0.4, 1)
        cv2.rectangle(out, (org[0] - 2, org[1] - th - 3), (org[0] + tw + 2, org[1] + base), (0, 0, 0), -1)
        cv2.putText(out, text, org, cv2.FONT_HERSHEY_SIMPLEX, 0.4, colour, 1, cv2.LINE_AA)
    return out


def _label(obs: Observation) -> str:
    head = f"{obs.id} {obs.kind}"
    if isinstance(obs, Bottle):
        return f"{head} h{1e3 * obs.height_m:.0f} rmax{1e3 * obs.max_radius_m:.1f} rg{1e3 * obs.grasp_radius_m:.1f}"
    if isinstance(obs, Sheet):
        length, width, thick = (1e3 * v for v in obs.size_m)
        mark = "<" if obs.thickness_is_upper_bound else ""
        return f"{head} {length:.0f}x{width:.0f}x{mark}{thick:.1f}"
    return head
