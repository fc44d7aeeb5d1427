import shutil

import pytest

from graspchain.errors import ModelFileError
from grasping.chain import GLOBAL_BO, bottle_grasp, infer_json
from perception.observations import Other, Sheet
from tests.perception.conftest import perceived_bottle

SHEET = Sheet(id=1, score=0.9, center_m=(0.1, 0.0, 0.001), yaw_rad=0.3, size_m=(0.09, 0.05, 0.002),
              thickness_is_upper_bound=False)


def test_grasp_block_inside_table_1():
    block = bottle_grasp(perceived_bottle())
    assert block["model"] == "global-bo"
    assert 0 <= block["thumb_rad"] <= 6.1 and 0 <= block["index_rad"] <= 6.7 and 0 <= block["mrl_rad"] <= 9.1
    assert -0.015 - 1e-9 <= block["height_offset_m"] <= 0.015 + 1e-9
    assert block["grasp_height_m"] == pytest.approx(0.1 + block["height_offset_m"], abs=1e-5)
    assert block["penalty_std"] >= 0


def test_infer_json_fills_bottles_only_and_reports_bad_geometry():
    """Perception's entries first (unchanged), then the blocks; a bottle lower than the tripod's
    fingertips gets an impedance error block, not an exception."""
    objects = [perceived_bottle(), SHEET, perceived_bottle(id=2, height_m=0.01, grasp_height_m=0.005),
               Other(id=3, position_m=(0.2, 0.0, 0.0))]
    result = infer_json("world", objects)
    assert result["frame"] == "world"
    first, sheet, low, other = result["objects"]
    assert list(first)[:-2] == list(objects[0].to_json()) and list(first)[-2:] == ["grasp", "impedance"]
    assert first["grasp"]["model"] == "global-bo" and first["impedance"]["model"] == "gmm-stability"
    assert len(first["impedance"]["rest_length_m"]) == 3 and len(first["impedance"]["stiffness"]) == 3
    assert sheet == SHEET.to_json() and other == objects[3].to_json()
    assert low["grasp"]["model"] == "global-bo" and "error" in low["impedance"]


def test_corrupt_model_is_refused(tmp_path):
    bad = tmp_path / "global-bo.npz"
    shutil.copyfile(GLOBAL_BO, bad)
    shutil.copyfile(GLOBAL_BO.with_suffix(".json"), bad.with_suffix(".json"))
    data = bytearray(bad.read_bytes())
    data[len(data) // 2] ^= 0xFF
    bad.write_bytes(bytes(data))
    with pytest.raises(ModelFileError, match="sha256"):
        infer_json("world", [perceived_bottle()], global_model=bad)
