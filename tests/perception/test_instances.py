"""Instances: occluding objects are split at the depth jump, and a business card below the
depth noise is found by its colour against the table."""

import numpy as np
import pytest

from perception.instances import colour_mask, raised_dark
from perception.observations import Bottle, Sheet
from perception.pipeline import analyse


def test_colour_mask_ignores_texture_brightness_and_finds_other_chroma():
    rng = np.random.default_rng(0)
    table = np.array([120.0, 90.0, 70.0])
    shade = rng.uniform(0.8, 1.0, (60, 80, 1))  # a speckled texture only changes brightness
    img = np.clip(table * shade, 0, 255).astype(np.uint8)
    img[20:30, 30:50] = (90, 110, 70)  # a greenish sheet of the same brightness
    img[40:50, 10:20] = (240, 240, 235)  # a white card
    table_px = np.ones((60, 80), bool)
    table_px[15:55, 5:55] = False
    img[5:15, 60:75] = np.clip(table * shade[5:15, 60:75] * 0.55, 0, 255).astype(np.uint8)  # a shadow
    found, dark = colour_mask(img, table_px, np.ones((60, 80), bool))
    assert found[20:30, 30:50].all() and found[40:50, 10:20].all()
    background = np.ones((60, 80), bool)
    background[20:30, 30:50] = background[40:50, 10:20] = False
    assert found[background].mean() < 0.002
    assert dark[5:15, 60:75].mean() > 0.95 and not dark[20:30, 30:50].any()


def test_a_dark_region_of_the_table_colour_is_a_sheet_only_when_raised():
    dark = np.zeros((60, 80), bool)
    dark[10:30, 10:30] = dark[35:55, 40:70] = True
    rng = np.random.default_rng(1)
    sigma = np.full((60, 80), 0.001)
    h = rng.normal(0.0, 0.001, (60, 80))
    h[10:30, 10:30] += 0.002  # a 2 mm sheet; the other region is a shadow on the table
    out = raised_dark(dark, h, sigma)
    assert out[10:30, 10:30].all() and not out[35:55, 40:70].any()


@pytest.fixture(scope="module")
def occluded(render):
    from sim.objects import get
    from sim.objects.primitives import BoxSpec

    box = BoxSpec(name="box", size_m=(0.08, 0.06, 0.12), mass=0.2)
    grey = (0.5, 0.5, 0.55, 1.0)
    # the bottle stands in front of the box as seen from the camera (which is on the -y side)
    return render([(get("bottle-d"), (0.0, -0.05), 0.0, grey), (box, (0.01, 0.06), 0.3, grey)],
                  distance=0.75, elevation_deg=40.0, azimuth_deg=5.0, seed=1)


def test_occluding_objects_of_one_colour_are_split(occluded):
    an = analyse(occluded.rgb, occluded.depth, occluded.K, occluded.R, occluded.t)
    assert len(an.detections) == 2
    for det, gt in zip(sorted(an.detections, key=lambda d: -d.mask.sum()),
                       sorted(occluded.visible, key=lambda m: -m.sum())):
        iou = (det.mask & gt).sum() / (det.mask | gt).sum()
        assert iou > 0.9


def test_business_card_is_found_by_colour(render):
    from sim.objects import get

    card = get("business-card")  # 91 x 55 x 0.3 mm
    scene = render([(card, (0.0, 0.0), 0.7, (0.97, 0.97, 0.95, 1.0))], distance=0.9, elevation_deg=45.0,
                   preset="orbbec-astra", seed=2)
    an = analyse(scene.rgb, scene.depth, scene.K, scene.R, scene.t)
    assert not an.segmentation.raised[scene.visible[0]].any() or \
        an.segmentation.raised[scene.visible[0]].mean() < 0.05  # invisible in depth
    assert len(an.detections) == 1
    det = an.detections[0]
    assert isinstance(det.observation, Sheet)
    iou = (det.mask & scene.visible[0]).sum() / (det.mask | scene.visible[0]).sum()
    assert iou > 0.95


def test_part_nearer_than_the_sensor_range_joins_its_object(render):
    """A tall bottle right under the camera: its shoulder and neck are nearer than the
    Astra's 0.4 m minimum range and read 0; they still belong to the bottle."""
    from sim.objects import get

    spec = get("bottle-e").replace(height_m=0.30, shoulder_height_m=0.215, waist_height_m=0.14)  # 30 cm tall
    scene = render([(spec, (0.0, -0.05), 0.0, (0.2, 0.3, 0.7, 1.0))], distance=0.6, elevation_deg=68.0,
                   target=(0.0, 0.05, 0.0), preset="orbbec-astra", seed=3)
    gt = scene.visible[0]
    assert (scene.depth[gt] == 0).mean() > 0.1  # a real hole in the depth
    an = analyse(scene.rgb, scene.depth, scene.K, scene.R, scene.t)
    assert len(an.detections) == 1
    det = an.detections[0]
    assert (det.mask & gt).sum() / (det.mask | gt).sum() > 0.9
    assert isinstance(det.observation, Bottle)
