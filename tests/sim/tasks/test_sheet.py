"""The sheet workcell's primitives: a stop rule ends a motion where the stage is, plus an overrun."""

import pytest

from sim.objects import get
from sim.tasks.sheet import Episode, SheetScene, SheetTaskConfig


@pytest.fixture()
def scene():
    spec = get("ptp-sheet")
    s = SheetScene(spec, Episode(0.002, 0.0, 0.0, spec.lateral_friction), SheetTaskConfig(), seed=0)
    yield s
    s.close()


def test_up_without_stop_goes_the_whole_amount(scene):
    z0 = scene.gripper.target[2]
    scene.execute("up", 0.02)
    assert scene.gripper.target[2] - z0 == pytest.approx(0.02)
    assert scene.gripper.position[2] - z0 == pytest.approx(0.02, abs=6e-4)


def test_stop_halts_the_lift_and_adds_the_overrun(scene):
    z0 = scene.gripper.target[2]

    def stop():  # ends the lift 5 mm up, with 4 mm more to go
        return 0.004 if scene.gripper.position[2] >= z0 + 0.005 else None

    scene.execute("up", 0.05, stop=stop)
    went = scene.gripper.target[2] - z0
    assert 0.009 <= went <= 0.0105  # 5 mm + 4 mm, plus at most one check interval of travel
    assert scene.gripper.position[2] - z0 == pytest.approx(went, abs=6e-4)


def test_stop_with_zero_overrun_halts_where_the_stage_is(scene):
    z0 = scene.gripper.target[2]
    scene.execute("up", 0.05, stop=lambda: 0.0 if scene.gripper.position[2] >= z0 + 0.01 else None)
    assert 0.01 <= scene.gripper.target[2] - z0 <= 0.0115
