"""Classes from shape: bottle (round with a neck), sheet (flat), other (boxes, cans, cups)."""

import numpy as np
import pytest

from perception.bottle import Revolution
from perception.classify import classify, neck_ratio
from perception.observations import Other
from perception.pipeline import analyse


def _rev(height, top_radius, body_radius=0.035, rms=1.0, top_seen=True):
    z = np.arange(0.006, height, 0.0025)
    r = np.where(z > 0.8 * height, top_radius, body_radius)
    return Revolution(np.zeros(2), z, r, np.full_like(z, 1e-4), rms, height, top_seen, 0.95)


def test_rules():
    assert classify(0.004, None) == "sheet"
    assert classify(0.2, _rev(0.2, 0.014)) == "bottle"
    assert neck_ratio(_rev(0.2, 0.014)) == pytest.approx(0.4)
    assert classify(0.12, _rev(0.12, 0.035)) == "other"  # a can: no neck
    assert classify(0.2, _rev(0.2, 0.014, rms=5.0)) == "other"  # not round: a box
    # cut off by the image border, no top face seen: a round object taller than what is visible
    assert classify(0.1, _rev(0.1, 0.035, top_seen=False), cut=True) == "bottle"
    assert classify(0.1, _rev(0.1, 0.035, top_seen=False), cut=False) == "other"


@pytest.fixture(scope="module")
def four(render):
    from sim.objects import get

    objs = [(get("bottle-d"), (-0.12, 0.02), 0.0, (0.9, 0.5, 0.2, 1.0)),
            (get("cola-can"), (0.0, 0.08), 0.0, (0.8, 0.1, 0.1, 1.0)),
            (get("box"), (0.12, 0.02), 0.5, (0.3, 0.5, 0.8, 1.0)),
            (get("ptp-sheet"), (0.0, -0.1), 0.3, (0.2, 0.8, 0.3, 1.0))]
    return objs, render(objs, distance=0.85, elevation_deg=50.0, azimuth_deg=0.0, seed=4)


def test_rendered_objects_get_their_classes(four):
    objs, scene = four
    an = analyse(scene.rgb, scene.depth, scene.K, scene.R, scene.t)
    assert len(an.detections) == 4
    expected = {"bottle-d": "bottle", "cola-can": "other", "box": "other", "ptp-sheet": "sheet"}
    for (spec, *_), gt in zip(objs, scene.visible):
        det = max(an.detections, key=lambda d: (d.mask & gt).sum())
        assert det.observation.kind == expected[spec.name], spec.name
    others = [o for o in an.objects if isinstance(o, Other)]
    for d, (x, y) in zip(sorted(others, key=lambda o: o.position_m[0]), [(0.0, 0.08), (0.12, 0.02)]):
        assert np.hypot(d.position_m[0] - x, d.position_m[1] - y) < 0.005
