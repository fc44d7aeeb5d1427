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
