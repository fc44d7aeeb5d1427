"""One short seeded stand-up by the scripted expert (privileged state) in the real physics."""

import numpy as np
import pytest

from grasping.sheet.expert import LIFT_MARGIN_M, MAX_LIFT_M, closing_distance, run_expert
from sim.objects import get
from sim.tasks.sheet import Episode, SheetScene, SheetTaskConfig


def test_closing_distance_brings_the_nail_under_the_edge():
    cfg = SheetTaskConfig()
    spec = get("ptp-sheet")
    scene = SheetScene(spec, Episode(0.002, 0.0, 0.0, spec.lateral_friction), cfg, seed=0)
    try:
        d = closing_distance(scene)
        nail_reach = scene.config.gripper.nail_length_m
        left_face = scene.gripper_y - cfg.open_width_m / 2
        # after closing, the left face has moved d/2: the sheet edge lies between face and nail tip
        assert left_face + d / 2 - 0.002 <= scene.sheet_state().near_edge_y_m <= left_face + d / 2 + nail_reach
    finally:
        scene.close()


@pytest.mark.slow
def test_expert_stands_the_ptp_sheet_up():
    cfg = SheetTaskConfig()
    spec = get("ptp-sheet")
    scene = SheetScene(spec, Episode.draw(spec, cfg, np.random.default_rng([1, 0])), cfg, seed=0)
    try:
        trace, image, frames, motions, amounts = run_expert(scene, record=False)
        state = scene.sheet_state()
    finally:
        scene.close()
    assert trace.success, trace.reason
    assert trace.commands and trace.commands[0][0] == "up"
    # the lift ended by the expert's stop rule (upright + margin), not at the longest lift
    assert LIFT_MARGIN_M < trace.commands[0][1] < MAX_LIFT_M
    assert state.vertical and state.held
    assert image.shape == (192, 256)
