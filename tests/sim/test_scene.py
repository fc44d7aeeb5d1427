import numpy as np
import pytest

from sim.scene import CameraRanges, ObjectGroup, SceneConfig, build_scene, sample_scene, sample_view, settle


def test_same_seed_same_scene():
    a = sample_scene(SceneConfig(), np.random.default_rng([1, 2]))
    b = sample_scene(SceneConfig(), np.random.default_rng([1, 2]))
    c = sample_scene(SceneConfig(), np.random.default_rng([1, 3]))
    assert a == b and a != c


def test_counts_gaps_and_edge_sheets(world):
    config = SceneConfig(objects=(ObjectGroup("bottle", (2, 2)), ObjectGroup("sheet", (1, 1))), min_objects=3,
                         sheet_at_edge=1.0)
    scene = sample_scene(config, np.random.default_rng(0))
    assert len(scene.objects) == 3
    sheet = next(o for o in scene.objects if o.spec.family == "sheet")
    edge = -world.config.table.width_m / 2
    assert 0 <= sheet.position[1] - sheet.spec.size_m[1] / 2 - edge <= 0.009
    xy = np.array([o.position[:2] for o in scene.objects])
    r = np.array([o.spec.footprint_radius() for o in scene.objects])
    for i in range(3):
        for j in range(i):
            assert np.linalg.norm(xy[i] - xy[j]) > r[i] + r[j]
    bodies = build_scene(world, scene)
    settle(world, 0.3)
    assert len(bodies) == 3


def test_view_sees_the_objects(world):
    rng = np.random.default_rng(4)
    scene = sample_scene(SceneConfig(), rng)
    bodies = build_scene(world, scene)
    ranges = CameraRanges(distance_m=(0.8, 0.8), elevation_deg=(50.0, 50.0))
    _, cam = sample_view(ranges, rng, scene)
    uid, _ = cam.render(world.bullet, scene.light).instance_ids()
    seen = set(np.unique(uid))
    assert set(bodies) <= seen


def test_legacy_light_keeps_the_old_draws_and_the_default_light_varies():
    from sim.scene import LEGACY_LIGHT, LightRanges, sample_light

    a = sample_scene(SceneConfig(), np.random.default_rng([1, 2]))
    b = sample_scene(SceneConfig(), np.random.default_rng([1, 2]), light=LEGACY_LIGHT)
    assert a == b and not a.light.shadow and a.light.color == (1.0, 1.0, 1.0)
    lights = [sample_light(LightRanges(), np.random.default_rng(i)) for i in range(40)]
    assert lights[0] == sample_light(LightRanges(), np.random.default_rng(0))
    elev = [np.degrees(np.arcsin(lt.direction[2])) for lt, _ in lights]
    assert 15 <= min(elev) < 30 and max(elev) <= 90
    assert 0.5 < np.mean([lt.shadow for lt, _ in lights]) < 1.0
    assert all(0.85 <= c <= 1.0 for lt, _ in lights for c in lt.color)
    assert len({ex.gain for _, ex in lights}) == 40


def test_fixed_light_values():
    from sim.scene import LightRanges, sample_light

    ranges = LightRanges(elevation_deg=(20.0, 20.0), azimuth_deg=(90.0, 90.0), tint=0.0, ambient=(0.3, 0.3),
                         shadow_probability=1.0, gain=(1.0, 1.0), gamma=(1.0, 1.0))
    light, exposure = sample_light(ranges, np.random.default_rng(5))
    np.testing.assert_allclose(light.direction, [0.0, np.cos(np.radians(20)), np.sin(np.radians(20))], atol=1e-12)
    assert light.color == (1.0, 1.0, 1.0) and light.ambient == 0.3 and light.shadow
    assert exposure.gain == 1.0 and exposure.gamma == 1.0


@pytest.mark.parametrize("field, value", [("elevation_deg", (2.0, 30.0)), ("elevation_deg", (40.0, 30.0)),
                                          ("tint", 0.9), ("specular", (0.0, 2.0)), ("shadow_probability", 1.5),
                                          ("gain", (0.1, 1.0)), ("gamma", (1.0,))])
def test_light_ranges_are_validated(field, value):
    from graspchain.errors import FieldError
    from sim.scene import LightRanges

    with pytest.raises(FieldError, match=field):
        LightRanges(**{field: value})
