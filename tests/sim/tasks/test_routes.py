"""Routes: durations, phases, continuity, and the shake amplitude."""

import numpy as np
import pytest

from graspchain.errors import InputError
from sim.tasks.routes import Keyframe, Route, get


def test_durations_and_phase_order():
    train, test, shake = get("train"), get("pick-place"), get("shake")
    assert train.duration_s == pytest.approx(30.0)
    assert test.duration_s != train.duration_s
    order = lambda r: [k.phase for k in r.keyframes if k.phase not in ("hold", "start")]  # noqa: E731
    assert order(train) != order(test)
    assert set(order(train)) == set(order(test)) == {"grasp", "lift", "shake", "rotate", "move", "place"}
    assert order(shake) == ["grasp", "lift", "shake", "place"]
    assert train.phase(0.5) == "grasp" and train.phase(3.0) == "lift" and train.phase(31.0) == "end"
    with pytest.raises(InputError):
        get("dance")
    with pytest.raises(InputError):
        Route("bad", [Keyframe(1.0)])


@pytest.mark.parametrize("name", ["train", "pick-place", "shake"])
def test_route_is_continuous(name):
    r = get(name)
    t = np.arange(0.0, r.duration_s, 1 / 280)
    pos = np.array([r.offsets(x)[0] for x in t])
    assert np.abs(np.diff(pos, axis=0)).max() < 0.002  # < 0.56 m/s
    np.testing.assert_allclose(pos[0], 0.0)
    assert pos[-1][2] == pytest.approx(0.004, abs=1e-6)


def test_shake_test_is_fast_and_vertical():
    r = get("shake")
    t = np.arange(4.5, 9.5, 1 / 280)
    z = np.array([r.offsets(x)[0][2] for x in t])
    acc = np.gradient(np.gradient(z, t), t)
    assert np.abs(acc).max() == pytest.approx((2 * np.pi * 2.5) ** 2 * 0.02, rel=0.05)
    xy = np.array([r.offsets(x)[0][:2] for x in t])
    np.testing.assert_allclose(xy, 0.0, atol=1e-12)
