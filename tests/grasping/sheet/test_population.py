"""The sheet population trial: one real episode per arm on fixed sheet-v1 members and seeds."""

import pytest

from grasping.sheet import population as sheet_pop
from sim.objects.populations import member, population


@pytest.fixture(scope="module")
def ctx():
    return sheet_pop.context()


def _spec(index):
    return member(population("sheet"), index).spec


def test_arms_and_defaults():
    assert (sheet_pop.METHOD, sheet_pop.BASELINE, sheet_pop.OTHERS) == ("key-state", "blind-fixed-lift",
                                                                        ("every-frame",))
    assert sheet_pop.DEFAULT_TRIALS == 2


def test_key_state_and_blind_lift_stand_a_thin_sheet(ctx):
    spec = _spec(1)  # 100 x 60 x 0.43 mm, 2.4 g
    a = sheet_pop.trial(ctx, spec, "key-state", 123)
    assert a["success"] and a["failure"] is None and a["judged_end"] and a["commands"] == 1
    assert 50 < a["up_mm"] < 65 and 65 <= a["tilt_deg"] <= 115
    assert sheet_pop.trial(ctx, spec, "key-state", 123) == a  # same seed, same record
    b = sheet_pop.trial(ctx, spec, "blind-fixed-lift", 123)
    assert b["success"] and b["up_mm"] == pytest.approx(ctx.lift_m * 1000, abs=0.01)
    assert b["d_close_mm"] == a["d_close_mm"]  # the same learned initial grasp on the same image


@pytest.mark.slow
def test_every_frame_drops_a_light_sheet(ctx):
    r = sheet_pop.trial(ctx, _spec(3), "every-frame", 123)  # 74 x 36 x 1.9 mm, 2.3 g
    assert not r["success"] and r["failure"] == "fell" and not r["judged_end"]
    assert sheet_pop.trial(ctx, _spec(3), "every-frame", 123) == r


def test_unknown_arm_is_an_input_error(ctx):
    from graspchain.errors import InputError

    with pytest.raises(InputError, match="arm"):
        sheet_pop.trial(ctx, _spec(1), "open-loop", 0)
