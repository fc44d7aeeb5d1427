"""Filled objects: masses, the moving contents shift the weight, the cup is fragile."""

import numpy as np
import pybullet as p
import pytest

from graspchain.errors import InputError
from sim.objects.contents import FILLED, get
from sim.world import World, WorldConfig


def test_seed_masses_and_fragility():
    masses = {n: s.total_mass_kg for n, s in FILLED.items()}
    assert masses == {"paper-cup": 0.31, "water-bottle": 0.60, "small-milk-box": 0.66, "big-milk-box": 0.80}
    assert get("paper-cup").crush_limit_n is not None
    assert all(FILLED[n].crush_limit_n is None for n in ("water-bottle", "small-milk-box", "big-milk-box"))
    with pytest.raises(InputError, match="unknown filled object"):
        get("teapot")


@pytest.mark.parametrize("name", sorted(FILLED))
def test_built_mass_and_rest(name):
    spec = get(name)
    w = World(WorldConfig(timestep_s=1 / 280))
    try:
        obj = spec.spawn(w, [0.0, 0.0, 0.0])
        b = w.bullet
        total = sum(b.getDynamicsInfo(obj.body, link)[0] for link in range(-1, b.getNumJoints(obj.body)))
        assert total == pytest.approx(spec.total_mass_kg, abs=0.005)
        w.run(1.0)
        pos, orn = obj.pose()
        assert abs(pos[2]) < 0.002
        assert np.degrees(abs(np.asarray(b.getEulerFromQuaternion(orn))).max()) < 1.0
        np.testing.assert_allclose(obj.contents_offset(), 0.0, atol=0.002)
    finally:
        w.close()


def test_contents_hang_level_when_the_container_is_tilted():
    spec = get("water-bottle")
    w = World(WorldConfig(timestep_s=1 / 280))
    try:
        obj = spec.spawn(w, [0.0, 0.0, 0.3])
        b = w.bullet
        tilt = np.radians(25)
        q = b.getQuaternionFromEuler([0.0, tilt, 0.0])
        hold = b.createConstraint(obj.body, -1, -1, -1, p.JOINT_FIXED, [0, 0, 0],
                                  [0, 0, -b.getDynamicsInfo(obj.body, -1)[3][2]], [0, 0, 0.3],
                                  childFrameOrientation=q)
        b.changeConstraint(hold, [0, 0, 0.3], q, maxForce=500)
        w.run(2.0)
        off = obj.contents_offset()
        L = spec.contents.length_m
        # the pendulum stays vertical: in the tilted container frame it swings by the tilt angle
        assert off[0] == pytest.approx(L * np.sin(tilt), abs=0.004)  # down the tilt: +x
        assert abs(off[1]) < 0.002
    finally:
        w.close()
