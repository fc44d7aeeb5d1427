import numpy as np

from perception.alignment import edge_offset, misalignment_warning


def _scene():
    """A grey table with two raised boxes, drawn 2 grey levels of noise apart (seeded)."""
    rgb = np.full((120, 160, 3), 120, np.uint8)
    raised = np.zeros((120, 160), bool)
    for y0, x0 in ((30, 30), (60, 95)):
        raised[y0:y0 + 30, x0:x0 + 35] = True
    rgb[raised] = (200, 60, 40)
    noise = np.random.default_rng(0).integers(-2, 3, rgb.shape)
    return np.clip(rgb.astype(int) + noise, 0, 255).astype(np.uint8), raised


def test_registered_images_have_no_offset():
    rgb, raised = _scene()
    assert edge_offset(rgb, raised)[:2] == (0, 0)
    assert misalignment_warning(rgb, raised) is None


def test_a_shifted_rgb_image_is_measured_and_reported():
    rgb, raised = _scene()
    shifted = np.roll(rgb, (-4, 6), axis=(0, 1))
    assert edge_offset(shifted, raised)[:2] == (6, -4)
    assert "(+6, -4) px" in misalignment_warning(shifted, raised)
    assert misalignment_warning(np.roll(rgb, (1, 1), axis=(0, 1)), raised) is None  # within the depth's blur


def test_too_few_edges_tell_nothing():
    rgb, _ = _scene()
    assert edge_offset(rgb, np.zeros(rgb.shape[:2], bool)) is None
