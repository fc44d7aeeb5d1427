"""Learned sheet stand-up episodes: what the fixed-lift baseline reads."""

import numpy as np
import pytest

from grasping.sheet.models import SheetModels


def test_fixed_lift_baseline_reads_only_the_initial_image(monkeypatch):
    from grasping.sheet import standup as sheet
    from sim.tasks.sheet import SheetScene

    models = SheetModels.load()
    lift = sheet.mean_demonstrated_lift(models)
    assert lift == pytest.approx(float(np.mean(models.generator.grnns_["up"].y_)))
    reads = []
    original = SheetScene.back_image
    monkeypatch.setattr(SheetScene, "back_image", lambda self: reads.append(1) or original(self))
    result = sheet.episode("ptp-sheet", models, seed=7, fixed_lift_m=lift)
    assert result.commands == [("up", lift)] and result.judged_end
    assert len(reads) == 1  # the image of the initial grasp (eq. 1), none during the stand-up


def test_failure_mode_reads_the_scored_state():
    from grasping.sheet.standup import failure_mode
    from sim.tasks.sheet import SheetState

    def state(tilt=90.0, z=0.02, left=1, right=0):
        return SheetState(tilt_deg=tilt, lowest_m=0.0, top_m=0.05, centre=(0.0, -0.4, z), near_edge_y_m=-0.4,
                          left_contacts=left, right_contacts=right, table_contacts=1)

    assert failure_mode(state()) is None
    assert failure_mode(state(z=-0.1, left=0)) == "fell"
    assert failure_mode(state(left=0)) == "slipped"
    assert failure_mode(state(tilt=40.0)) == "not-upright"


def test_sheet_specs_and_preset_names_give_the_same_scene():
    from grasping.sheet.standup import as_sheet, new_scene
    from sim.objects import get

    assert as_sheet("ptp-sheet") is get("ptp-sheet")
    spec = get("ptp-sheet").replace(name="my-sheet")
    assert as_sheet(spec) is spec
    a, b = new_scene("ptp-sheet", 3), new_scene(spec, 3)
    try:
        assert a.episode == b.episode and a.spec.size_m == b.spec.size_m
    finally:
        a.close()
        b.close()
