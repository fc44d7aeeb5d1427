"""The seed-003 rotation task's definitions for safe BO (seed Sec. III-C, eqs. 11, 18-20).

The grasp-point domain (:func:`rotation_domain`, eq. 20), the criterion ``J`` that
:class:`~learning.safeopt.SafeBayesianOptimizer` maximises (:func:`rotation_criterion`, eq. 11),
the stopping rule (:func:`rotation_stop`) and the first grasp point from the side-camera
silhouette (:func:`initial_grasp_point`, eqs. 18-19). Lengths in metres, in the coordinates of
the rotation domain (y along the object, z up).
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from graspchain.errors import InputError
from learning.domain import DiscreteDomain

__all__ = ["rotation_domain", "rotation_criterion", "rotation_stop", "initial_grasp_point"]


def rotation_domain() -> DiscreteDomain:
    """The seed's domain (eq. 20) in metres: y in [0, 0.070], z in [0, 0.030], step 0.002 (36 x 16)."""
    return DiscreteDomain.from_ranges([(0.0, 0.070, 0.002), (0.0, 0.030, 0.002)])


def rotation_criterion(theta_rad: float) -> float:
    """Eq. (11): ``J = 90 - |90 - theta|`` in degrees, for a rotation angle ``theta`` in radians."""
    theta = float(np.degrees(theta_rad))
    if not np.isfinite(theta):
        raise InputError(f"rotation_criterion: expected a finite angle in radians, got {theta_rad!r}")
    return 90.0 - abs(90.0 - theta)


def rotation_stop(target: float = 90.0, tol: float = 5.0) -> Callable[[float], bool]:
    """The seed's stopping rule as a callable: ``stop(J)`` is ``|J - target| < tol`` (degrees)."""
    if not np.isfinite(target) or not np.isfinite(tol) or tol <= 0:
        raise InputError(f"rotation_stop: expected a finite target and tol > 0, got {target!r}, {tol!r}")
    return lambda value: abs(float(value) - float(target)) < float(tol)


def initial_grasp_point(y_c: float, z_c: float, l_1: float, l_2: float,
                        domain: DiscreteDomain | None = None) -> np.ndarray:
    """Eqs. (18)-(19): ``a_1 = [y_c + (m - 1.5) l_m, z_c]``, ``m = argmax_{m in {1, 2}} |l_m|``.

    Inputs (metres, in the coordinates of the rotation domain, from the side-camera image):
    ``(y_c, z_c)`` the centroid of the object's silhouette; ``l_1 >= 0`` / ``l_2 >= 0`` its extent
    from the centroid towards -y / +y. The point lies halfway between the centroid and the far
    end of the longer side (never the centroid itself, which would not rotate the object). On a
    tie ``m = 2`` (+y), which reproduces the seed's first point (52, 24) mm on its 70 mm box.

    With ``domain`` the argmax runs over the sides whose point lies inside the domain (then
    snapped to the nearest domain point): on an object longer than the domain, e.g. a 110 mm
    sheet on the seed's 0-70 mm, the +y point (82 mm) is not a grasp point of the domain and
    snapping it to the domain's edge would put it within 15 mm of the centre of mass, where the
    rotation barely starts before the object slides out; the -y point (28 mm) is the eq. (18)
    point of the same object. When neither side's point is inside, the argmax side's point is
    snapped. Returns shape (2,).
    """
    vals = np.array([y_c, z_c, l_1, l_2], dtype=float)
    if not np.all(np.isfinite(vals)) or l_1 < 0 or l_2 < 0:
        raise InputError(f"initial_grasp_point: expected finite y_c, z_c and l_1, l_2 >= 0 (metres), "
                         f"got {y_c!r}, {z_c!r}, {l_1!r}, {l_2!r}")
    candidates = {1: np.array([y_c - 0.5 * l_1, z_c]), 2: np.array([y_c + 0.5 * l_2, z_c])}
    order = [1, 2] if abs(l_1) > abs(l_2) else [2, 1]
    if domain is None:
        return candidates[order[0]]
    inside = [m for m in order if np.all((domain.lower <= candidates[m]) & (candidates[m] <= domain.upper))]
    return domain.snap(candidates[inside[0] if inside else order[0]])
