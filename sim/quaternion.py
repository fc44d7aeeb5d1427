"""Unit quaternions in pybullet's order ``(x, y, z, w)``, numpy only.

Every rotation the world builds or measures by hand goes through these helpers; rotations that
pybullet computes itself (``getMatrixFromQuaternion``, ``multiplyTransforms``) stay pybullet
calls. Angles in radians unless a name says degrees.
"""

from __future__ import annotations

import numpy as np


def about_axis(axis: int, angle: float) -> list[float]:
    """Rotation by ``angle`` (rad) about the frame's axis ``axis`` (0 = x, 1 = y, 2 = z)."""
    if axis not in (0, 1, 2):
        raise ValueError(f"about_axis: expected axis 0, 1 or 2, got {axis!r}")
    q = [0.0, 0.0, 0.0, float(np.cos(angle / 2))]
    q[axis] = float(np.sin(angle / 2))
    return q


def from_matrix(R) -> list[float]:
    """Quaternion of a rotation matrix (3, 3) whose columns are a frame's axes (normalised)."""
    m = np.asarray(R, dtype=float)
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = np.sqrt(tr + 1.0) * 2
        q = [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s]
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = np.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2]) * 2
        q = [0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s]
    elif m[1, 1] > m[2, 2]:
        s = np.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2]) * 2
        q = [(m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s]
    else:
        s = np.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1]) * 2
        q = [(m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s, (m[1, 0] - m[0, 1]) / s]
    q = np.asarray(q, dtype=float)
    return (q / np.linalg.norm(q)).tolist()


def relative(q_ref, q) -> np.ndarray:
    """``q_ref^-1 * q`` (4,): the rotation from ``q_ref`` to ``q``."""
    x1, y1, z1, w1 = -q_ref[0], -q_ref[1], -q_ref[2], q_ref[3]
    x2, y2, z2, w2 = q
    return np.array([w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2, w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
                     w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2, w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2])


def angle_deg(q) -> float:
    """Rotation angle (deg, in [0, 180]) of the unit quaternion ``q``."""
    return float(2 * np.degrees(np.arccos(np.clip(abs(float(q[3])), 0.0, 1.0))))
