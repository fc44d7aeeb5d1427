import numpy as np
import pytest

from graspchain.errors import FieldError
from sim.objects import BottleSpec, get


def test_convex_pieces_keep_the_waist(world):
    spec = get("bottle-a")
    body = spec.build(world.bullet, [0, 0, 0])
    assert len(world.bullet.getCollisionShapeData(body, -1)) > 3
    for z in (0.03, spec.waist_height_m, 0.13):
        hit = world.bullet.rayTest([0.2, 0, z], [0, 0, z])[0]
        assert hit[0] == body
        assert abs(hit[3][0] - float(spec.radius_at(z))) < 0.0012  # within the polygon/margin error
    # the groove is really there: a probe at the waist hits about 7.5 mm deeper than the body
    hit_body = world.bullet.rayTest([0.2, 0, 0.03], [0, 0, 0.03])[0][3][0]
    hit_waist = world.bullet.rayTest([0.2, 0, spec.waist_height_m], [0, 0, spec.waist_height_m])[0][3][0]
    assert hit_body - hit_waist > 0.006


def test_grasp_point_is_the_waist_and_labels():
    spec = get("bottle-a")
    zg, rg = spec.grasp_point()
    assert abs(zg - spec.waist_height_m) < 0.002 and abs(rg - spec.waist_radius_m) < 1e-4
    labels = spec.labels()
    assert labels["class"] == "bottle" and labels["max_radius_m"] == pytest.approx(spec.base_radius_m)
    prof = np.asarray(labels["radius_profile_m"])
    assert prof[0, 0] == 0 and prof[-1, 0] == pytest.approx(spec.height_m)


def test_straight_bottle_grasps_mid_band():
    spec = get("bottle-d")
    zg, rg = spec.grasp_point()
    assert 0.1 * spec.height_m < zg < 0.7 * spec.height_m and rg == pytest.approx(spec.base_radius_m)


def test_mass_properties():
    spec = get("bottle-a")
    m, com, inertia = spec.mass_properties()
    assert m == pytest.approx(spec.mass_kg, rel=1e-3)
    # 90 % filled 0.5 l-class bottle: liquid mass ~ 0.5 kg, COM below the middle
    assert 0.4 < spec.liquid_mass_kg < 0.6 and 0.05 < com[2] < 0.5 * spec.height_m
    # a solid cylinder of the same mass and radius bounds Izz from above
    assert inertia[2] < m * spec.base_radius_m**2
    empty = spec.replace(fill_level=0.0)
    assert empty.mass_kg == pytest.approx(spec.empty_mass_kg)


def test_validation():
    with pytest.raises(FieldError, match="waist_height_m"):
        BottleSpec(name="x", height_m=0.2, base_radius_m=0.03, waist_radius_m=0.025, waist_height_m=0.18,
                   waist_half_width_m=0.03, shoulder_height_m=0.15, neck_radius_m=0.012, neck_height_m=0.02)


def test_a_bottle_without_texture_coordinates_renders_the_same_pixels(world):
    import pybullet as p

    from sim.camera import Camera, look_at
    from sim.depth_sensor import PRESETS
    from sim.objects.meshcache import visual_obj

    spec = get("bottle-a")
    R, t = look_at([0.0, -0.45, 0.35], [0.0, 0.0, 0.1])
    camera = Camera(PRESETS["realsense-d435"].intrinsics.scaled(320, 240), R, t)
    body = spec.build(world.bullet, [0, 0, 0], rgba=(0.3, 0.5, 0.7, 1))
    built = camera.render(world.bullet)
    world.bullet.removeBody(body)
    verts, idx, normals, uvs = spec.visual_mesh()
    vis = world.bullet.createVisualShape(p.GEOM_MESH, fileName=visual_obj(verts, idx, normals, uvs),
                                         rgbaColor=[0.3, 0.5, 0.7, 1])
    mass, com, _ = spec.mass_properties()
    world.bullet.createMultiBody(mass, -1, vis, basePosition=[0, 0, 0], baseInertialFramePosition=com.tolist())
    with_uvs = camera.render(world.bullet)
    assert (built.seg != -1).sum() > 1000  # the bottle is in view
    assert np.array_equal(built.rgb, with_uvs.rgb) and np.array_equal(built.depth, with_uvs.depth)


def _slices_one_by_one(spec):
    z = np.linspace(0, spec.height_m, int(spec.height_m / 0.0005) + 1)
    r = spec.radius_at(z)
    out, i, n = [], 0, len(z)
    while i < n - 1:
        j = i + 1
        while j + 1 < n:
            k = j + 1
            line = r[i] + (r[k] - r[i]) * (z[i:k + 1] - z[i]) / (z[k] - z[i])
            if np.max(np.abs(line - r[i:k + 1])) > spec.slice_tolerance_m:
                break
            j = k
        out.append((float(z[i]), float(z[j]), float(r[i]), float(r[j])))
        i = j
    return out


def test_slices_are_the_one_by_one_greedy_slices():
    from sim.objects.registry import random_bottle

    specs = [get("bottle-a"), get("bottle-d")] + [random_bottle(np.random.default_rng(i)) for i in range(8)]
    specs.append(get("bottle-b").replace(slice_tolerance_m=0.00002))  # many short slices
    for spec in specs:
        assert spec.slices() == _slices_one_by_one(spec)
