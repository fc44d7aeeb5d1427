"""Quaternion helpers against pybullet's own conversions."""

import numpy as np
import pybullet as p
import pytest

from sim import quaternion


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_about_axis_matches_pybullet_euler(axis):
    for angle in (-2.0, -0.3, 0.0, 0.7, np.pi / 2, 3.0):
        euler = [0.0, 0.0, 0.0]
        euler[axis] = angle
        assert np.allclose(quaternion.about_axis(axis, angle), p.getQuaternionFromEuler(euler), atol=1e-12)


def test_about_axis_rejects_other_axes():
    with pytest.raises(ValueError, match="axis 0, 1 or 2"):
        quaternion.about_axis(3, 0.1)


def test_from_matrix_inverts_pybullet_matrix_in_every_branch():
    rng = np.random.default_rng(0)
    quats = [quaternion.about_axis(a, ang) for a in range(3) for ang in (0.2, 3.0)] + \
        [list(q / np.linalg.norm(q)) for q in rng.normal(size=(6, 4))]
    for q in quats:
        R = np.asarray(p.getMatrixFromQuaternion(q)).reshape(3, 3)
        back = quaternion.from_matrix(R)
        assert min(np.abs(np.subtract(back, q)).max(), np.abs(np.add(back, q)).max()) < 1e-9


def test_relative_and_angle():
    q_ref = quaternion.about_axis(2, 0.4)
    q = quaternion.about_axis(2, 1.0)
    rel = quaternion.relative(q_ref, q)
    assert np.allclose(rel, quaternion.about_axis(2, 0.6))
    assert quaternion.angle_deg(rel) == pytest.approx(np.degrees(0.6))
    assert quaternion.angle_deg(quaternion.relative(q, q)) == pytest.approx(0.0, abs=1e-6)
