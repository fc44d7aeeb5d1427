"""Fingertip wrenches from contact points against a known static load; sampling and noise."""

import numpy as np
import pybullet as p
import pytest

from sim.ft_sensor import FingertipSensors, FTSensorConfig, contact_wrench, joint_wrench
from sim.hands.parallel import ParallelGripper
from sim.world import World, WorldConfig

MASS = 0.66
HALF = (0.0355, 0.0355, 0.0975)


@pytest.fixture(scope="module")
def held_box():
    """A 660 g box lifted 10 cm by the gripper at 20 N and left to settle."""
    w = World(WorldConfig(timestep_s=1 / 280))
    b = w.bullet
    col = b.createCollisionShape(p.GEOM_BOX, halfExtents=list(HALF))
    body = b.createMultiBody(MASS, col, -1, [0, 0, HALF[2]])
    b.changeDynamics(body, -1, lateralFriction=0.5)
    w.run(0.2)
    g = ParallelGripper(w, position=(0, 0, 0.16), width_m=0.09)
    g.set_force(20.0)
    g.command_width(0.05)
    w.run(0.6)
    for k in range(280):
        g.set_pose((0, 0, 0.16 + 0.1 * min(1.0, k / 200)), (0, 0, 0, 1))
        w.step()
    w.run(0.7)
    yield w, g, body
    w.close()


def test_contact_wrench_carries_the_weight(held_box):
    w, g, body = held_box
    b = w.bullet
    total = np.zeros(3)
    for side in (0, 1):
        pos, orn = g.pad_pose(side)
        wrench = contact_wrench(b, g.body, g.pad_link(side), pos, orn, body)
        R = np.asarray(b.getMatrixFromQuaternion(orn)).reshape(3, 3)
        total += R @ wrench[:3]
        # squeezing reads negative F_z at the force setting; the weight pulls the pad along +x (the tip)
        assert wrench[2] == pytest.approx(-20.0, abs=0.3)
        assert wrench[0] == pytest.approx(MASS * 9.81 / 2, abs=0.6)
    # the object's weight, and nothing else, hangs on the two pads
    np.testing.assert_allclose(total, [0.0, 0.0, -MASS * 9.81], atol=0.02)


def test_joint_sensor_agrees_statically(held_box):
    w, g, body = held_box
    b = w.bullet
    for side in (0, 1):
        pos, orn = g.pad_pose(side)
        cw = contact_wrench(b, g.body, g.pad_link(side), pos, orn, body)
        jw = joint_wrench(b, g.body, g.pad_link(side))
        # Bullet reports the pad's push on the finger: minus the contact force minus the pad's weight
        pad_weight = np.array([g.config.pad_mass_kg * 9.81, 0.0, 0.0])
        np.testing.assert_allclose(-jw[:3], cw[:3] + pad_weight, atol=0.05)


def test_sampling_averages_steps_and_adds_seeded_noise(held_box):
    w, g, body = held_box
    cfg = FTSensorConfig()
    s1 = FingertipSensors(g, cfg, seed=3, other=body)
    s2 = FingertipSensors(g, cfg, seed=3, other=body)
    samples = []
    for _ in range(4):  # 280 Hz physics, 70 Hz sensor: one sample every 4 steps
        assert not s1.due()
        w.step()
        s1.accumulate(w.dt)
        s2.accumulate(w.dt)
    assert s1.due()
    samples = [s1.read(), s2.read()]
    np.testing.assert_array_equal(samples[0], samples[1])
    res = np.asarray(cfg.resolution)
    np.testing.assert_allclose(np.round(samples[0] / res) * res, samples[0], atol=1e-12)
    assert np.all(np.abs(samples[0] - s1.last_true) <= 4 * np.asarray(cfg.noise_std) + res)
    assert not s1.due()
