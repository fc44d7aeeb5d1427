"""The pipeline end to end on rendered scenes: the JSON contract, frames, the empty table and
the refusals (no table plane, camera looking away, bad arrays)."""

import numpy as np
import pytest

from graspchain.errors import InputError, PerceptionError
from perception.pipeline import analyse, perceive

KEYS = {"bottle": {"id", "class", "score", "position_m", "axis", "height_m", "max_radius_m", "grasp_radius_m",
                   "grasp_height_m", "radius_profile_m"},
        "sheet": {"id", "class", "score", "center_m", "yaw_rad", "size_m", "thickness_is_upper_bound"},
        "other": {"id", "class", "position_m"}}


@pytest.fixture(scope="module")
def pair(render):
    from sim.objects import get

    objs = [(get("bottle-b"), (-0.05, 0.03), 0.0, (0.9, 0.4, 0.3, 1.0)),
            (get("painted-sheet-2"), (0.08, -0.05), 1.0, (0.3, 0.6, 0.9, 1.0)),
            (get("cup"), (0.09, 0.1), 0.0, (0.3, 0.75, 0.4, 1.0))]
    return render(objs, distance=0.9, elevation_deg=45.0, azimuth_deg=25.0, preset="orbbec-astra", seed=7)


def test_contract_keys_and_types(pair):
    out = perceive(pair.rgb, pair.depth, pair.K, pair.R, pair.t)
    assert set(out) == {"frame", "objects"} and out["frame"] == "world"
    assert sorted(o["class"] for o in out["objects"]) == ["bottle", "other", "sheet"]
    assert [o["id"] for o in out["objects"]] == list(range(3))
    for o in out["objects"]:
        assert set(o) == KEYS[o["class"]]
        assert 0.0 <= o.get("score", 0.0) <= 1.0
    bottle = next(o for o in out["objects"] if o["class"] == "bottle")
    prof = np.asarray(bottle["radius_profile_m"])
    assert prof.shape[1] == 2 and np.all(np.diff(prof[:, 0]) > 0)
    assert bottle["max_radius_m"] >= bottle["grasp_radius_m"]


def test_camera_frame_without_extrinsics_agrees_with_the_world_frame(pair):
    world = perceive(pair.rgb, pair.depth, pair.K, pair.R, pair.t)
    cam = perceive(pair.rgb, pair.depth, pair.K)
    assert cam["frame"] == "camera"
    wb = next(o for o in world["objects"] if o["class"] == "bottle")
    cb = next(o for o in cam["objects"] if o["class"] == "bottle")
    pos = pair.R.T @ (np.asarray(cb["position_m"]) - pair.t)
    assert np.linalg.norm(pos - wb["position_m"]) < 0.002
    assert (pair.R.T @ cb["axis"])[2] > 0.999
    assert abs(cb["grasp_radius_m"] - wb["grasp_radius_m"]) < 0.0005
    ws = next(o for o in world["objects"] if o["class"] == "sheet")
    cs = next(o for o in cam["objects"] if o["class"] == "sheet")
    np.testing.assert_allclose(cs["size_m"][:2], ws["size_m"][:2], atol=0.001)


def test_shadows_of_a_bottle_and_a_box_under_a_low_sun_are_no_sheets(render):
    from sim.camera import Light
    from sim.objects import get

    # a low (20 deg), dim, tinted, specular sun: long shadows (without the shadow test they join
    # the bottle's instance, which then is no bottle)
    el, az = np.radians(20.0), np.radians(160.0)
    sun = Light(direction=(np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)), color=(1.0, 0.85, 0.7),
                ambient=0.3, diffuse=0.45, specular=0.5, shadow=True)
    objs = [(get("bottle-b"), (-0.06, 0.04), 0.0, (0.9, 0.4, 0.3, 1.0)),
            (get("food-box"), (0.08, 0.06), 0.4, (0.3, 0.5, 0.8, 1.0))]
    scene = render(objs, distance=0.9, elevation_deg=50.0, azimuth_deg=10.0, seed=11, light=sun)
    classes = sorted(o["class"] for o in perceive(scene.rgb, scene.depth, scene.K, scene.R, scene.t)["objects"])
    assert "sheet" not in classes and classes == ["bottle", "other"]


def test_rgb_shifted_against_the_depth_is_reported(pair):
    shifted = np.roll(pair.rgb, (0, 5), axis=(0, 1))
    out = perceive(shifted, pair.depth, pair.K, pair.R, pair.t)
    assert len(out["warnings"]) == 1 and "(+5, +0) px" in out["warnings"][0]
    assert "warnings" not in perceive(pair.rgb, pair.depth, pair.K, pair.R, pair.t)


def test_empty_table_gives_no_objects(render):
    scene = render([], distance=0.8, elevation_deg=50.0, seed=8)
    assert perceive(scene.rgb, scene.depth, scene.K, scene.R, scene.t) == {"frame": "world", "objects": []}


def test_camera_under_the_table_is_looking_away(render):
    from sim.camera import look_at

    R, t = look_at([0.0, -0.3, -0.35], [0.0, 0.1, -0.04])
    scene = render([], R=R, t=t, seed=9)
    with pytest.raises(PerceptionError, match="looking away.*below the table plane"):
        perceive(scene.rgb, scene.depth, scene.K, scene.R, scene.t)


def test_level_camera_is_looking_away(render):
    from sim.camera import look_at

    R, t = look_at([0.0, -0.7, 0.04], [0.0, 1.0, 0.0])  # 1.3 deg down: grazing the table
    scene = render([], R=R, t=t, seed=10)
    with pytest.raises(PerceptionError, match="looking away.*optical axis"):
        perceive(scene.rgb, scene.depth, scene.K, scene.R, scene.t)


def test_no_table_plane():
    rng = np.random.default_rng(0)
    K = np.array([[600.0, 0, 319.5], [0, 600.0, 239.5], [0, 0, 1]])
    depth = rng.uniform(0.5, 3.0, (480, 640)).astype(np.float32)  # no surface at all
    rgb = rng.integers(0, 255, (480, 640, 3), dtype=np.uint8)
    with pytest.raises(PerceptionError, match="no table plane"):
        perceive(rgb, depth, K, np.eye(3), np.zeros(3))
    with pytest.raises(PerceptionError, match="no table plane"):
        perceive(rgb, depth, K)


def test_bad_arrays():
    K = np.array([[600.0, 0, 319.5], [0, 600.0, 239.5], [0, 0, 1]])
    rgb = np.zeros((48, 64, 3), np.uint8)
    depth = np.ones((48, 64), np.float32)
    with pytest.raises(InputError, match="rgb"):
        analyse(rgb[..., 0], depth, K)
    with pytest.raises(InputError, match="depth: expected shape"):
        analyse(rgb, depth[:10], K)
    with pytest.raises(InputError, match="finite"):
        analyse(rgb, np.where(depth > 0, np.nan, 0).astype(np.float32), K)
    with pytest.raises(InputError, match="all pixels are 0"):
        analyse(rgb, 0 * depth, K)
    with pytest.raises(InputError, match="positive focal"):
        analyse(rgb, depth, -K)
    with pytest.raises(InputError, match="both R and t"):
        analyse(rgb, depth, K, np.eye(3), None)


def test_perception_imports_neither_sim_nor_grasping():
    import subprocess
    import sys
    from pathlib import Path

    code = ("import sys, perception.pipeline, perception.overlay, perception.io; "
            "bad = sorted(m for m in sys.modules if m.split('.')[0] in ('sim', 'grasping', 'pybullet')); "
            "print(bad); sys.exit(1 if bad else 0)")
    proc = subprocess.run([sys.executable, "-c", code], cwd=Path(__file__).resolve().parents[2],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stdout + proc.stderr
