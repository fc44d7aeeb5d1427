"""The seed-001 grasp-parameter domain of the TIAGo Hey-5 hand (seed Table 1).

:func:`hey5_domain` is the grid :class:`~learning.bo.BayesianOptimizer` searches for the pour
task: three actuator targets (rad) and the grasp-height offset (m) around the perceived grasp
height, axes :data:`HEY5_AXES`.
"""

from __future__ import annotations

import numpy as np

from graspchain.errors import InputError
from learning.domain import DiscreteDomain

__all__ = ["hey5_domain", "HEY5_AXES", "HEY5_JOINT_LIMITS", "HEY5_RANGES", "HEY5_HEIGHT_OFFSETS"]

HEY5_AXES = ("thumb_rad", "index_rad", "mrl_rad", "height_offset_m")
"""Axis names of :func:`hey5_domain` (mrl: the middle-ring-little actuator)."""
HEY5_JOINT_LIMITS = {"thumb_rad": (0.0, 6.1), "index_rad": (0.0, 6.7), "mrl_rad": (0.0, 9.1)}
"""Full actuator ranges of the TIAGo Hey-5 hand (rad), seed Table 1 "Range"."""
HEY5_RANGES = ((1.6, 6.1, 0.1), (1.6, 6.7, 0.1), (1.6, 9.1, 0.1))
"""Seed Table 1 "Optimization range" and "Step" of the three joints: ``(low, high, step)`` rad
(46, 52 and 76 values)."""
HEY5_HEIGHT_OFFSETS = (-0.015, 0.015, 0.005)
"""Grasp-height offsets (m) around the perceived grasp height: 7 values, 5 mm apart. Table 1
prints the range as "-1.5 ± 1.5" cm; the text ("from 1.5 cm below to 1.5 cm above said point")
and the step (0.5 cm, 7 values for the 46 x 52 x 76 x 7 grid) give -1.5 ... +1.5 cm."""


def hey5_domain(center_height_offset: float = 0.0) -> DiscreteDomain:
    """The seed's Table 1 domain: 46 x 52 x 76 x 7 = 1,272,544 points.

    Axes :data:`HEY5_AXES`: thumb, index and middle-ring-little joint targets (rad, 1.6 ... 6.1,
    6.7, 9.1 by 0.1) and the grasp-height offset (m) ``center_height_offset + (-0.015 ...
    +0.015 by 0.005)`` relative to the perceived grasp height.
    """
    c = float(center_height_offset)
    if not np.isfinite(c):
        raise InputError(f"center_height_offset: expected a finite number (m), got {center_height_offset!r}")
    lo, hi, step = HEY5_HEIGHT_OFFSETS
    return DiscreteDomain.from_ranges(list(HEY5_RANGES) + [(c + lo, c + hi, step)])
