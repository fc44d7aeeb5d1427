"""Sheet pose and size from the mask outline, and the thickness upper bound for a card."""

import numpy as np
import pytest

from perception.observations import Sheet
from perception.pipeline import analyse
from perception.sheet import edge_midpoints


def test_edge_midpoints_of_a_square():
    mask = np.zeros((20, 30), bool)
    mask[5:15, 8:18] = True
    ins, outs = edge_midpoints(mask)
    assert len(ins) == 40  # 10 pixels on each of the 4 sides
    assert mask.ravel()[ins].all() and not mask.ravel()[outs].any()
    iy, ix = np.divmod(ins, 30)
    oy, ox = np.divmod(outs, 30)
    assert np.all(np.abs(iy - oy) + np.abs(ix - ox) == 1)


def _yaw_err(a, b):
    return abs((a - b + np.pi / 2) % np.pi - np.pi / 2)


@pytest.mark.parametrize("name, yaw, preset", [("ptp-sheet", 0.5, "realsense-d435"),
                                              ("pillbox", -1.1, "orbbec-astra")])
def test_rendered_sheet_pose_and_size(render, name, yaw, preset):
    from sim.objects import get

    spec = get(name)
    scene = render([(spec, (0.03, -0.02), yaw, (0.2, 0.4, 0.9, 1.0))], distance=0.8, elevation_deg=55.0,
                   azimuth_deg=-20.0, preset=preset, seed=5)
    an = analyse(scene.rgb, scene.depth, scene.K, scene.R, scene.t)
    assert len(an.detections) == 1
    s = an.detections[0].observation
    length, width, thick = spec.size_m
    assert isinstance(s, Sheet) and not s.thickness_is_upper_bound
    assert abs(s.size_m[0] - length) < 0.0015 and abs(s.size_m[1] - width) < 0.0015
    assert abs(s.size_m[2] - thick) < 0.0015
    assert np.degrees(_yaw_err(s.yaw_rad, scene.labels[0]["yaw_rad"])) < 1.0
    assert np.linalg.norm(np.asarray(s.center_m) - scene.labels[0]["center_m"]) < 0.0015


def test_business_card_thickness_is_an_upper_bound(render):
    from sim.objects import get

    card = get("business-card")
    scene = render([(card, (0.0, 0.02), 0.2, (0.97, 0.97, 0.95, 1.0))], distance=0.7, elevation_deg=60.0,
                   seed=6, table_rgba=(0.35, 0.3, 0.25, 1.0))
    an = analyse(scene.rgb, scene.depth, scene.K, scene.R, scene.t)
    s = an.detections[0].observation
    assert isinstance(s, Sheet) and s.thickness_is_upper_bound
    assert 0.0003 <= s.size_m[2] < 0.004  # a bound at the depth noise level
    assert abs(s.size_m[0] - 0.091) < 0.0015 and abs(s.size_m[1] - 0.055) < 0.0015
