"""Geometry definitions shared by the simulator's labels and perception's estimates.

Both must agree exactly on what "the grasp point of a bottle" is, and neither may import the
other, so the rule lives here.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

GRASP_BAND = (0.10, 0.70)  # fraction of the height searched for the grasp point
GRASP_TIE_M = 0.0005  # radii within this of the minimum count as the narrowest band


def grasp_point(radius_at: Callable[[np.ndarray], np.ndarray], height_m: float) -> tuple[float, float]:
    """``(grasp_height_m, grasp_radius_m)`` of a radius profile ``radius_at(z)`` (m → m) of a
    bottle ``height_m`` tall: the narrowest radius of the 10 %–70 % band of the height; where
    several heights tie within 0.5 mm, the middle of the tied run around the minimum (so a
    straight bottle is grasped mid-band)."""
    lo, hi = GRASP_BAND
    z = np.linspace(lo * height_m, hi * height_m, 601)
    r = np.asarray(radius_at(z), dtype=float)
    i = int(np.argmin(r))
    tied = r <= r[i] + GRASP_TIE_M
    a = i
    while a > 0 and tied[a - 1]:
        a -= 1
    b = i
    while b < len(z) - 1 and tied[b + 1]:
        b += 1
    zg = 0.5 * (z[a] + z[b])
    return float(zg), float(np.asarray(radius_at(np.array([zg])), dtype=float)[0])
