"""The overlay tints every mask and draws axes, grasp rings, rectangles and labels."""

import numpy as np

from perception.overlay import COLOURS, draw
from perception.observations import Bottle
from perception.pipeline import analyse


def test_overlay_marks_every_object(render):
    from sim.objects import get

    scene = render([(get("bottle-d"), (-0.06, 0.0), 0.0, (0.5, 0.5, 0.5, 1.0)),
                    (get("ptp-sheet"), (0.08, -0.03), 0.4, (0.5, 0.5, 0.5, 1.0))], seed=11)
    an = analyse(scene.rgb, scene.depth, scene.K, scene.R, scene.t)
    out = draw(scene.rgb, an)
    assert out.shape == scene.rgb.shape and out.dtype == np.uint8
    changed = np.any(out != scene.rgb, axis=2)
    outside = np.ones(changed.shape, bool)
    for det in an.detections:
        assert changed[det.mask].mean() > 0.95
        # the tint pulls the mask towards its class colour
        tint = out[det.mask].astype(float).mean(axis=0) - scene.rgb[det.mask].astype(float).mean(axis=0)
        assert tint @ (np.asarray(COLOURS[det.observation.kind]) - 128) > 0
        outside &= ~np.asarray(
            __import__("cv2").dilate(det.mask.astype(np.uint8), np.ones((41, 41), np.uint8)), bool)
    assert changed[outside].mean() < 0.01  # labels stay next to their objects
    bottle = next(d for d in an.detections if isinstance(d.observation, Bottle))
    axis_uv = an.to_pixels(bottle.drawing["axis_line"])
    assert bottle.mask[int(round(axis_uv[:, 1].mean())), int(round(axis_uv[:, 0].mean()))]
