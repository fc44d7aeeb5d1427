"""Does the RGB image line up with the depth? The offset between the objects' depth edges and
their RGB edges.

The edges of the raised regions (objects standing on the table, from the depth) are compared
with the RGB image's gradient: :func:`edge_offset` shifts the depth edges by every offset up to
:data:`MAX_SHIFT_PX` pixels and takes the one along which the RGB gradient is strongest. A
registered pair gives (0, 0) (within a pixel: the depth edges are from a 5x5 median); an RGB
image shifted against the depth (an unregistered camera, a wrong crop) gives its shift, and its
object colours fall on bare table, where they read as phantom sheets.
"""

from __future__ import annotations

import cv2
import numpy as np

MAX_SHIFT_PX = 8
MIN_OFFSET_PX = 3  # an offset at least this long (pixels, max norm) is reported
MIN_GAIN = 1.4  # ... when the gradient along the shifted edges is this many times that at (0, 0)
MIN_EDGE_PIXELS = 200
MAX_SAMPLES = 3000


def edge_offset(rgb: np.ndarray, raised: np.ndarray) -> tuple[int, int, float] | None:
    """``(dx, dy, gain)``: the shift (pixels, x right, y down) from the depth edges of ``raised``
    (H, W) bool to the RGB edges of ``rgb`` (H, W, 3) uint8, and the mean RGB gradient along the
    shifted edges over that along the unshifted ones; None with too few edges to tell."""
    m8 = raised.astype(np.uint8)
    edge = (cv2.dilate(m8, np.ones((3, 3), np.uint8)) != cv2.erode(m8, np.ones((3, 3), np.uint8)))
    H, W = raised.shape
    s = MAX_SHIFT_PX
    edge[:s + 1] = edge[-s - 1:] = False
    edge[:, :s + 1] = edge[:, -s - 1:] = False
    ys, xs = np.nonzero(edge)
    if len(ys) < MIN_EDGE_PIXELS:
        return None
    step = max(1, len(ys) // MAX_SAMPLES)
    ys, xs = ys[::step], xs[::step]
    grey = rgb.astype(np.float32).sum(axis=2)
    grad = np.hypot(cv2.Sobel(grey, cv2.CV_32F, 1, 0, ksize=3), cv2.Sobel(grey, cv2.CV_32F, 0, 1, ksize=3))
    shifts = np.arange(-s, s + 1)
    score = np.array([[float(grad[ys + dy, xs + dx].mean()) for dx in shifts] for dy in shifts])
    iy, ix = np.unravel_index(int(np.argmax(score)), score.shape)
    return int(shifts[ix]), int(shifts[iy]), float(score[iy, ix] / max(score[s, s], 1e-6))


def misalignment_warning(rgb: np.ndarray, raised: np.ndarray) -> str | None:
    """A one-line warning when the RGB edges lie :data:`MIN_OFFSET_PX` or more from the depth
    edges (and clearly stronger there), else None."""
    found = edge_offset(rgb, raised)
    if found is None:
        return None
    dx, dy, gain = found
    if max(abs(dx), abs(dy)) < MIN_OFFSET_PX or gain < MIN_GAIN:
        return None
    return (f"rgb and depth disagree: the objects' RGB edges lie ({dx:+d}, {dy:+d}) px from their depth edges "
            "(is the RGB image registered to the depth?); colour-only detections may be phantoms")
