import numpy as np
import pytest

from graspchain.geometry import grasp_point


def test_waist_minimum():
    zg, rg = grasp_point(lambda z: 0.03 - 0.005 * np.exp(-((z - 0.09) / 0.01) ** 2), 0.2)
    assert zg == pytest.approx(0.09, abs=3e-4) and rg == pytest.approx(0.025, abs=1e-6)


def test_straight_profile_is_grasped_mid_band():
    zg, rg = grasp_point(lambda z: np.full_like(z, 0.031), 0.2)
    assert zg == pytest.approx(0.5 * (0.02 + 0.14)) and rg == 0.031


def test_minimum_outside_the_band_is_ignored():
    zg, _ = grasp_point(lambda z: 0.03 - 0.01 * (z > 0.18), 0.2)  # neck above 70 %
    assert 0.02 <= zg <= 0.14
