"""The sheet-demos job: spec checks, key states, and byte-identical items for the same index."""

import io

import numpy as np
import pytest

from graspchain.config import from_mapping
from graspchain.errors import FieldError
from grasping.dataset.sheet_demos import SheetDemosJob, key_states, make_context, make_item
from grasping.dataset.spec import KINDS, load_job

TINY = {"kind": "sheet-demos", "name": "t", "demos": 1, "seed": 5, "objects": ["ptp-sheet"], "frame_rate_hz": 2.0}


def test_registered_and_tiny_spec_loads():
    assert KINDS["sheet-demos"] == "grasping.dataset.sheet_demos:SheetDemosJob"
    spec = load_job("datasets/sheet-demos-tiny.toml")
    assert isinstance(spec, SheetDemosJob) and spec.items == 2


def test_rejects_objects_that_are_not_sheets():
    with pytest.raises(FieldError, match="objects"):
        from_mapping(SheetDemosJob, {**TINY, "objects": ["bottle-a"]})


def test_rejects_bad_size_scale_and_slip_share():
    with pytest.raises(FieldError, match="size_scale"):
        from_mapping(SheetDemosJob, {**TINY, "size_scale": [1.2, 0.9]})
    with pytest.raises(FieldError, match="slip_share"):
        from_mapping(SheetDemosJob, {**TINY, "slip_share": 1.5})
    with pytest.raises(FieldError, match="thickness_scale"):
        from_mapping(SheetDemosJob, {**TINY, "thickness_scale": [0.01, 2.0]})
    with pytest.raises(FieldError, match="lift_until_deg"):
        from_mapping(SheetDemosJob, {**TINY, "lift_until_deg": 60.0})  # below the scored standing range


def test_thickness_scale_reaches_the_task_and_scales_the_sheet():
    from sim.objects import get
    from sim.tasks.sheet import Episode

    task = from_mapping(SheetDemosJob, {**TINY, "thickness_scale": [0.1, 3.0]}).task
    assert task.thickness_scale == (0.1, 3.0)
    spec = get("ptp-sheet")
    ep = Episode.draw(spec, task, np.random.default_rng(0))
    sheet = ep.sheet(spec)
    assert 0.1 <= ep.thickness_scale <= 3.0 and ep.thickness_scale != 1.0
    assert sheet.size_m[2] == pytest.approx(spec.size_m[2] * ep.thickness_scale)
    assert sheet.mass == pytest.approx(spec.mass * ep.thickness_scale)  # size_scale off: the mass follows the volume


def test_key_states_are_the_frames_where_the_motion_changes():
    motions = np.array([1, 1, 1, 3, 3, 0, 0, 0, 0])
    assert key_states(motions) == [0, 3, 5, 8]


@pytest.mark.slow
def test_same_index_gives_the_same_bytes():
    spec = from_mapping(SheetDemosJob, TINY)
    worlds = make_context(spec)
    try:
        first = make_item(spec, 0, worlds)
        again = make_item(spec, 0, worlds)
    finally:
        for world in worlds.values():
            world.close()
    assert first == again
    with np.load(io.BytesIO(first["demo.npz"]), allow_pickle=False) as z:
        assert z["initial_image"].shape == (192, 256) and z["frames"].shape[1:] == (192, 256)
        assert z["frames"].shape[0] == z["motions"].shape[0] == z["amounts_m"].shape[0]
