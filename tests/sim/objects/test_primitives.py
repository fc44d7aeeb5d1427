import numpy as np
import pytest

from sim.objects import get
from sim.objects.base import base_pose


def test_sheet_keeps_its_thickness(world):
    """A box keeps its collision margin inside its extents: a cube resting on a 1 mm sheet sits
    1 mm up (a mesh hull would add the 1 mm margin on each side), and a lone 0.3 mm card rests
    on the table top."""
    from sim.objects import BoxSpec

    sheet = get("pattern-sheet")
    sheet.build(world.bullet, [0, 0, 0.0002])
    cube = BoxSpec(name="cube", size_m=(0.02, 0.02, 0.02), mass=0.05).build(world.bullet, [0, 0, 0.0013])
    card = get("business-card").build(world.bullet, [0.2, 0, 0.0002])
    world.run(0.5)
    assert base_pose(world.bullet, cube)[0][2] == pytest.approx(0.001, abs=5e-5)
    assert base_pose(world.bullet, card)[0][2] == pytest.approx(0.0, abs=3e-5)


def test_pocket_weight_shifts_the_centre_of_mass(world):
    box = get("pocket-box")
    coms = {}
    for pocket in (0, 1, 6):
        spec = box.replace(pocket=pocket)
        body = spec.build(world.bullet, [0, 0, 0.0005])
        coms[pocket] = np.asarray(world.bullet.getDynamicsInfo(body, -1)[3])
        world.bullet.removeBody(body)
    assert np.allclose(coms[0][:2], 0)
    assert coms[1][0] < -0.003 and coms[1][1] > 0.001
    assert coms[6][0] > 0.003 and coms[6][1] < -0.001
    assert box.replace(pocket=2).mass_kg == pytest.approx(0.0238)


def test_frustum_com_and_base_frame(world):
    cup = get("cup")
    _, com, _ = cup.mass_properties()
    assert 0.4 * cup.height_m < com[2] < 0.6 * cup.height_m  # wider top: COM above mid-height
    body = cup.build(world.bullet, [0.1, 0.1, 0.0005], yaw=1.0)
    world.run(0.3)
    pos, _ = base_pose(world.bullet, body)
    np.testing.assert_allclose(pos, [0.1, 0.1, 0.0], atol=6e-4)


def _signed_volume(vertices, faces):
    tri = vertices[faces]
    return float(np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum() / 6)


def test_meshes_are_closed_outward_and_match_the_convex_parts():
    from scipy.spatial import ConvexHull

    for name, volume in (("box", 0.065 * 0.065 * 0.11), ("cup", None), ("bottle-a", None)):
        spec = get(name)
        v, f = spec.mesh()
        parts_volume = sum(ConvexHull(p).volume for p in spec.convex_parts())
        assert _signed_volume(v, f) > 0  # wound outwards
        np.testing.assert_allclose(_signed_volume(v, f), parts_volume, rtol=1e-6)
        if volume is not None:
            np.testing.assert_allclose(parts_volume, volume, rtol=1e-9)
        assert abs(v[:, 2].min()) < 1e-12  # origin at the base centre, z up
