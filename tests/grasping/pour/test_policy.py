"""The seed-001 policy: the global model's grasp block for a perceived bottle."""

from __future__ import annotations

import numpy as np
import pytest

from tests.perception.conftest import perceived_bottle


def _check_block(block, grasp_height_m):
    from grasping.pour.domain import HEY5_HEIGHT_OFFSETS, HEY5_RANGES

    assert set(block) == {"model", "thumb_rad", "index_rad", "mrl_rad", "height_offset_m", "grasp_height_m",
                          "predicted_penalty", "penalty_std"}
    for key, (lo, hi, _) in zip(("thumb_rad", "index_rad", "mrl_rad"), HEY5_RANGES):
        assert lo - 1e-9 <= block[key] <= hi + 1e-9
    lo, hi, _ = HEY5_HEIGHT_OFFSETS
    assert lo - 1e-9 <= block["height_offset_m"] <= hi + 1e-9
    assert block["grasp_height_m"] == pytest.approx(grasp_height_m + block["height_offset_m"])
    assert np.isfinite(block["predicted_penalty"]) and block["penalty_std"] >= 0


def test_grasp_block_inside_table1(tmp_path):
    from graspchain.errors import InputError
    from grasping.pour.policy import grasp_block
    from grasping.pour.domain import hey5_domain
    from learning.global_model import GlobalModel

    domain = hey5_domain()
    rng = np.random.default_rng(0)
    theta = np.array([domain.point(int(i)) for i in rng.choice(domain.size, 24, replace=False)])
    radius = np.repeat([0.0225, 0.0305, 0.038], 8)
    penalty = np.where(theta[:, 0] > 4.0, -300.0, 100.0)
    path = GlobalModel(domain).fit(theta, penalty, radius).save(tmp_path / "tiny")
    block = grasp_block(perceived_bottle(0.031, 0.082), path)
    _check_block(block, 0.082)
    assert block["model"] == "tiny" and block["thumb_rad"] > 4.0
    with pytest.raises(InputError, match="Bottle"):  # a perceived Bottle (validated where it is made)
        grasp_block({"grasp_radius_m": 0.03, "grasp_height_m": 0.08}, path)


@pytest.mark.slow
def test_grasp_block_from_the_committed_global_model():
    from grasping.pour.policy import grasp_block

    block = grasp_block(perceived_bottle(0.031, 0.082))
    _check_block(block, 0.082)
    assert block["model"] == "global-bo"
