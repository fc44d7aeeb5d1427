"""Rotation helpers: the side-image extent, the first grasp point of eqs. (18)-(19), the set-down."""

import numpy as np
import pytest

from grasping.sheet.rotation import Extent, SafeBOSettings, extent_from_view, first_point, lowest_point_z, rotation_trial
from graspchain.errors import GraspchainError
from perception.side_view import measure
from sim.objects import get
from sim.tasks.rotation import RotationScene


def test_first_point_halfway_to_the_far_end_at_the_centroid_height():
    ext = Extent(left_x=-0.035, right_x=0.035, top_z=0.15, bottom_z=0.10, centroid=(0.0, 0.125))
    a1 = first_point(ext)
    assert a1[0] == pytest.approx(0.052) and a1[1] == pytest.approx(0.024)  # the seed's first point (52, 24) mm


def test_extent_from_the_side_image_matches_the_box():
    scene = RotationScene(get("pocket-box"))
    try:
        scene.park_gripper()
        view = measure(scene.side_image())
        ext = extent_from_view(view, scene.camera.camera, scene.plane_y)
        lo, hi = scene.world.bullet.getAABB(scene.body)
    finally:
        scene.close()
    assert ext.left_x == pytest.approx(lo[0], abs=0.002) and ext.right_x == pytest.approx(hi[0], abs=0.002)
    assert ext.top_z == pytest.approx(hi[2], abs=0.002) and ext.bottom_z == pytest.approx(lo[2], abs=0.002)


@pytest.mark.slow
def test_grasp_near_the_centre_of_mass_drops_the_box():
    trial = rotation_trial(get("pocket-box").replace(pocket=0), (0.036, 0.004))
    assert trial.J == 0.0 and trial.fallen


@pytest.mark.slow
def test_a_slide_seen_in_the_side_images_is_caught():
    # near the centre of mass the box slides before it turns; deep enough, the re-closing gripper catches it
    trial = rotation_trial(get("pocket-box").replace(pocket=1), (0.036, 0.026))
    assert trial.caught and not trial.fallen and trial.J < 30.0
    assert trial.slip_m > 0.005  # it did slide (ground truth)


@pytest.mark.slow
def test_a_long_sheet_hanging_out_of_the_image_is_not_caught_as_sliding():
    # ptp-sheet-2 (110 mm) pinched 28 mm from its end swings down past the side image's border: its
    # cut silhouette's centroid moves, the pinch does not; the turn is measured and nothing is caught
    trial = rotation_trial(get("ptp-sheet-2"), (0.028, 0.020), seed=11000)
    assert not trial.caught and not trial.fallen and trial.slip_m < 0.002
    assert trial.theta_deg == pytest.approx(trial.true_theta_deg, abs=2.0) and trial.theta_deg > 80.0


def test_lowest_point_of_a_rectangle_turned_about_its_pinch():
    # 70 x 50 mm standing, pinched 10 mm below the top at 20 mm from the right end: gravity turns the
    # centroid (left of the pinch) down, so after 90 degrees the left end hangs below the pinch
    ext = Extent(left_x=-0.035, right_x=0.035, top_z=0.15, bottom_z=0.10, centroid=(0.0, 0.125))
    pinch = (0.015, 0.14)
    assert lowest_point_z(ext, pinch, np.radians(90.0)) == pytest.approx(0.14 - 0.050)
    assert lowest_point_z(ext, pinch, -np.radians(90.0)) == pytest.approx(0.14 - 0.050)  # the sign of theta is not used
    assert lowest_point_z(ext, pinch, 0.0) == pytest.approx(0.10)


def test_set_down_window_is_validated():
    assert SafeBOSettings(set_down_window_deg=None).set_down_window_deg is None
    with pytest.raises(GraspchainError, match="set_down_window_deg"):
        SafeBOSettings(set_down_window_deg=3.0)


@pytest.mark.slow
def test_set_down_on_the_table_turns_a_card_onto_its_edge():
    # the card pinched at (66, 26) mm stops at about 81 degrees; set on the table it turns to 90
    trial = rotation_trial(get("business-card"), (0.066, 0.026), seed=111000, set_down_window_deg=20.0)
    assert 75.0 < trial.theta_deg < 85.0 and trial.set_down and not trial.fallen
    assert abs(trial.set_down_theta_deg - 90.0) < 5.0 and abs(trial.true_set_down_theta_deg - 90.0) < 5.0
    assert trial.completed
    no = rotation_trial(get("business-card"), (0.066, 0.026), seed=111000)
    assert not no.set_down and not no.completed and no.theta_deg == pytest.approx(trial.theta_deg, abs=0.5)
