import shutil

import pytest

from graspchain.errors import ModelFileError
from grasping.chain import GLOBAL_BO, add_plans, bottle_grasp

BOTTLE = {"id": 0, "class": "bottle", "grasp_radius_m": 0.03, "grasp_height_m": 0.1, "height_m": 0.21,
          "position_m": [0, 0, 0]}


def test_grasp_block_inside_table_1():
    block = bottle_grasp(dict(BOTTLE))
    assert block["model"] == "global-bo"
    assert 0 <= block["thumb_rad"] <= 6.1 and 0 <= block["index_rad"] <= 6.7 and 0 <= block["mrl_rad"] <= 9.1
    assert -0.015 - 1e-9 <= block["height_offset_m"] <= 0.015 + 1e-9
    assert block["grasp_height_m"] == pytest.approx(0.1 + block["height_offset_m"], abs=1e-5)
    assert block["penalty_std"] >= 0


def test_add_plans_fills_bottles_only_and_reports_bad_geometry():
    result = {"frame": "world", "objects": [dict(BOTTLE), {"id": 1, "class": "sheet"},
                                            dict(BOTTLE, id=2, grasp_radius_m=-1.0)]}
    add_plans(result)
    first, sheet, odd = result["objects"]
    assert first["grasp"]["model"] == "global-bo" and first["impedance"]["model"] == "gmm-stability"
    assert len(first["impedance"]["rest_length_m"]) == 3 and len(first["impedance"]["stiffness"]) == 3
    assert "grasp" not in sheet and "error" in odd["grasp"]


def test_corrupt_model_is_refused(tmp_path):
    bad = tmp_path / "global-bo.npz"
    shutil.copyfile(GLOBAL_BO, bad)
    shutil.copyfile(GLOBAL_BO.with_suffix(".json"), bad.with_suffix(".json"))
    data = bytearray(bad.read_bytes())
    data[len(data) // 2] ^= 0xFF
    bad.write_bytes(bytes(data))
    with pytest.raises(ModelFileError, match="sha256"):
        add_plans({"objects": [dict(BOTTLE)]}, global_model=bad)
