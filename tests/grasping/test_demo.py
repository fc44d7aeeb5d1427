import numpy as np
import pytest

from grasping.demo import render_demo_scene


def test_demo_scene_is_seeded_and_holds_a_bottle_and_a_sheet():
    a = render_demo_scene(seed=3)
    b = render_demo_scene(seed=3)
    try:
        assert sorted(o.spec.family for o in a.scene.objects) == ["bottle", "sheet"]
        np.testing.assert_array_equal(a.rgb, b.rgb)
        np.testing.assert_array_equal(a.depth, b.depth)
        assert (a.depth > 0).mean() > 0.95
    finally:
        a.world.close()
        b.world.close()


@pytest.mark.slow
def test_demo_runs_the_whole_chain(tmp_path):
    import json

    from grasping.cli.demo import table
    from grasping.demo import run_demo

    result = run_demo(tmp_path / "out")
    out = tmp_path / "out"
    for name in ("rgb.png", "depth.png", "camera.json", "overlay.png", "result.json", "trace.png"):
        assert (out / name).stat().st_size > 0, name
    saved = json.loads((out / "result.json").read_text())
    assert saved["infer"]["frame"] == "world"
    bottle = next(o for o in saved["infer"]["objects"] if o["class"] == "bottle")
    assert abs(bottle["grasp_radius_m"] - saved["truth"]["bottle"]["grasp_radius_m"]) < 0.002
    assert {"grasp", "impedance"} <= set(bottle)
    ach = saved["achieved"]
    assert ach["pour"]["stage"] in ("none", "grasp", "lift", "tilt45", "tilt100", "place")
    assert ach["pour"]["sim_time_s"] > 0
    for run in ("adaptive", "fixed"):
        assert ach["impedance"][run]["ended"] in ("filled", "lost", "steady-slip")
        assert "trace" not in ach["impedance"][run]  # traces go to the plot, not the JSON
    assert isinstance(ach["sheet"]["stand_up"]["success"], bool)
    assert set(saved["timings_s"]) >= {"scene_s", "perceive_and_plan_s", "pour_s", "impedance_s", "sheet_s", "total_s"}
    text = table(result)
    assert "bottle-d" in text and "pillbox" in text and "wall time" in text


def test_demo_rejects_unknown_parts(tmp_path):
    from graspchain.errors import InputError
    from grasping.demo import run_demo

    with pytest.raises(InputError, match="--parts"):
        run_demo(tmp_path, parts=("pour", "juggle"))
