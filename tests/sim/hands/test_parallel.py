"""The parallel gripper: width limits, speed limit, force setting, finger coupling."""

import numpy as np
import pybullet as p
import pytest

from sim.hands.parallel import PAD_AXES, ParallelGripper, ParallelGripperConfig
from sim.world import World, WorldConfig


@pytest.fixture
def w():
    world = World(WorldConfig(timestep_s=1 / 280))
    yield world
    world.close()


def test_pad_frames_are_right_handed_mirrors():
    for side in (0, 1):
        R = PAD_AXES[side]
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0)
    # the normals face each other, both x axes point down the fingers
    np.testing.assert_allclose(PAD_AXES[0][:, 2], -PAD_AXES[1][:, 2])
    np.testing.assert_allclose(PAD_AXES[0][:, 0], PAD_AXES[1][:, 0])


def test_width_follows_at_the_speed_limit_and_clips(w):
    cfg = ParallelGripperConfig()
    g = ParallelGripper(w, cfg, position=(0, 0, 0.3), width_m=0.11)
    g.command_width(-1.0)
    assert g.commanded_width == 0.0
    g.command_width(0.05)
    w.run(0.25)
    # 0.25 s at 110 mm/s closes 27.5 mm of the 60 mm
    assert g.width() == pytest.approx(0.11 - 0.0275, abs=0.002)
    w.run(0.6)
    assert g.width() == pytest.approx(0.05, abs=0.0005)


def test_force_setting_limits_the_squeeze_and_fingers_stay_centred(w):
    b = w.bullet
    col = b.createCollisionShape(p.GEOM_BOX, halfExtents=[0.03, 0.03, 0.05])
    box = b.createMultiBody(0.2, col, -1, [0.0, 0.0, 0.05])
    b.changeDynamics(box, -1, lateralFriction=0.5)
    g = ParallelGripper(w, position=(0, 0, 0.08), width_m=0.09)
    g.set_force(12.0)
    g.command_width(0.0)
    w.run(1.0)
    for side in (0, 1):
        normal = sum(cp[9] for cp in b.getContactPoints(bodyA=g.body, bodyB=box, linkIndexA=g.pad_link(side)))
        assert normal == pytest.approx(12.0, rel=0.03)
    q = [b.getJointState(g.body, j)[0] for j in (0, 2)]
    assert q[0] == pytest.approx(q[1], abs=2e-4)
    assert g.width() == pytest.approx(0.06, abs=0.002)
