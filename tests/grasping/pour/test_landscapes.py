"""Tests of grasping.pour.landscapes: the issue-23 synthetic seed-like penalty landscapes."""

from __future__ import annotations

import numpy as np
import pytest

from graspchain.errors import InputError
from grasping.pour.landscapes import SHAPES, STAGE_FACTORS, Landscape, is_success
from sim.tasks.pour import PENALTY, SUCCESS_PENALTY

POINTS = [[4.2, 4.7, 3.6, 0.015], [4.7, 4.0, 5.8, -0.01], [1.7, 4.6, 6.6, 0.005], [2.6, 5.0, 7.2, 0.0],
          [1.6, 3.3, 6.2, 0.005], [1.6, 3.7, 6.4, 0.005], [1.6, 4.2, 6.6, 0.005]]
"""Fixed Table 1 points (thumb, index, mrl rad, height offset m): two failures, two successes,
three in the intermediate stages of the blob of geometry seed 1."""


@pytest.fixture(scope="module")
def blob():
    return Landscape("blob", 1, 0.005, "moderate")


def test_fixed_points_have_fixed_values(blob):
    np.testing.assert_allclose(blob.latent(POINTS),
                               [-3.562036, -1.751692, 1.001379, 1.067683, 0.013194, 0.457347, 0.803202], atol=1e-6)
    np.testing.assert_array_equal(blob.penalty(POINTS), [100, 100, -300, -300, -100, -100, -200])
    noisy = blob.penalty(POINTS, np.random.default_rng(3))
    np.testing.assert_array_equal(noisy, [100, 100, -300, -200, 100, -100, -100])
    np.testing.assert_array_equal(blob.penalty(POINTS, np.random.default_rng(3)), noisy)
    assert Landscape("blob", 1, 0.005, "moderate").penalty(POINTS).tolist() == blob.penalty(POINTS).tolist()


def test_stage_shares_follow_the_quantiles_and_the_pour_penalties(blob):
    d = blob.describe()
    assert d["share_300"] == pytest.approx(0.005, abs=1e-5)
    assert d["share_100"] == pytest.approx(0.005 * STAGE_FACTORS[-1], abs=1e-5)
    assert blob.success_mask().sum() == pytest.approx(0.005 * blob.domain.size, abs=100)
    values = set(blob.penalty(blob.domain.points(0, 200000)).tolist())
    assert values <= set(PENALTY.values()) and SUCCESS_PENALTY in set(blob.penalty(POINTS).tolist())
    assert is_success(-300.0) and not is_success(-200.0)


@pytest.mark.parametrize("shape", SHAPES)
def test_every_shape_keeps_the_grid_centre_out_of_success(shape):
    land = Landscape(shape, 7, 0.004, "none")
    centre = [[3.8, 4.1, 5.3, 0.0]]
    assert land.penalty(centre)[0] != SUCCESS_PENALTY
    assert land.success_mask().mean() == pytest.approx(0.004, abs=2e-5)


def test_bad_arguments():
    with pytest.raises(InputError, match="shape"):
        Landscape("torus", 0)
    with pytest.raises(InputError, match="noise"):
        Landscape("blob", 0, noise="loud")
    with pytest.raises(InputError, match="success_share"):
        Landscape("blob", 0, success_share=0.2)
