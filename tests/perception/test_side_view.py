"""Side-camera angle measurement on a rendered sheet at known angles."""

import cv2
import numpy as np
import pybullet as p
import pytest

from perception.side_view import AngleTracker, carried_point, measure
from sim.objects import get
from sim.tasks.sheet import side_camera


@pytest.mark.parametrize("name", ["ptp-sheet", "pocket-box"])
def test_rotation_measured_within_two_degrees(world, name):
    b = world.bullet
    edge = -world.config.table.width_m / 2
    plane_y, height = edge + 0.06, 0.15
    spec = get(name)
    body = spec.build(b, [0, plane_y, height])
    cam = side_camera(edge, height, noise_std=1.0, plane_y=plane_y)
    rng = np.random.default_rng(0)

    def render(angle_deg):
        # stand the object up (width vertical, faces towards the camera), then turn it about y
        orn = p.getQuaternionFromEuler([np.pi / 2, np.radians(angle_deg), 0])
        b.resetBasePositionAndOrientation(body, [0, plane_y, height], orn)
        return measure(cam.render(b, rng))

    first = render(0.0)
    assert first is not None and abs(np.degrees(first.angle_rad)) < 1.5
    tracker = AngleTracker(first)
    measured = {}
    for angle in range(5, 125, 5):  # 20 Hz camera: a few degrees between frames
        view = render(angle)
        assert view is not None
        measured[angle] = np.degrees(abs(tracker.update(view)))
    for angle in (30, 60, 90, 120):
        assert measured[angle] == pytest.approx(angle, abs=2.0)


def test_nothing_visible_gives_none():
    assert measure(np.zeros((192, 256), np.uint8)) is None


def _square(centre, angle_deg, half=30):
    img = np.zeros((192, 256), np.uint8)
    box = cv2.boxPoints(((float(centre[0]), float(centre[1])), (2 * half, half), -angle_deg))
    cv2.fillConvexPoly(img, np.round(box).astype(np.int32), 200)
    return img


def test_carried_point_follows_a_rigid_turn_and_shows_a_slide():
    first = measure(_square((128, 96), 0.0))
    pivot = np.array([150.0, 90.0])
    # turn the rectangle by 30 degrees (counter-clockwise, v up) about the pivot: the pivot stays put
    t = np.radians(30.0)
    d = np.array([128.0, 96.0]) - pivot
    x, y = d[0], -d[1]
    centre = pivot + [np.cos(t) * x - np.sin(t) * y, -(np.sin(t) * x + np.cos(t) * y)]
    turned = measure(_square(centre, 30.0))
    rot = AngleTracker(first).update(turned)
    assert np.degrees(rot) == pytest.approx(30.0, abs=1.5)
    assert np.linalg.norm(carried_point(first, turned, rot, pivot) - pivot) < 1.5
    slid = measure(_square(centre + [0, 12], 30.0))  # the same turn, then 12 px down
    assert np.linalg.norm(carried_point(first, slid, rot, pivot) - pivot) == pytest.approx(12.0, abs=1.5)


def test_a_silhouette_cut_by_the_image_border_is_flagged():
    assert not measure(_square((128, 96), 0.0)).clipped
    assert measure(_square((240, 96), 0.0)).clipped  # reaches past the right border
    assert measure(_square((128, 180), 90.0)).clipped  # hangs out of the bottom
    assert measure(_square((128, 96), 0.0)).clipped_sides == 0
    assert measure(_square((128, 180), 90.0)).clipped_sides == 1
    assert measure(_square((10, 180), 30.0)).clipped_sides == 2  # out of the bottom-left corner
