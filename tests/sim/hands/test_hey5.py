"""The Hey-5-like hand: free-finger kinematics of the tendon coupling and over-closure -> force."""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest

from graspchain.errors import FieldError
from sim.hands.hey5 import ACTUATOR_MAX, HandConfig, Hey5Hand


def _hand(world, config=HandConfig(position_error_m=0.0), position=(0.0, 0.0, 0.3)):
    hand = Hey5Hand(world.bullet, config, position, dt=world.dt)
    world.add_step_hook(hand.update)
    return hand


def test_free_finger_follows_the_coupling(world):
    hand = _hand(world)
    hand.set_targets(thumb=2.0, index=2.0, mrl=3.0)
    world.run(1.0)
    q = hand.joint_positions()
    act = np.array([hand.actuator[f.actuator] for f in hand.joint_finger])
    expected = np.minimum(np.array(hand.joint_coupling) * act, hand.joint_limits)
    np.testing.assert_allclose(q, expected, atol=0.03)
    assert hand.actuator == {"thumb": 2.0, "index": 2.0, "mrl": 3.0}


def test_targets_clip_to_table1_ranges(world):
    hand = _hand(world)
    hand.set_targets(thumb=99.0, index=-1.0, mrl=9.0)
    assert hand.target == {"thumb": ACTUATOR_MAX["thumb"], "index": 0.0, "mrl": 9.0}


def test_over_closure_becomes_squeezing_force(world):
    """Index against a fixed cylinder: no force before contact, then force rising with every
    radian of actuator beyond first contact (the tendon springs), phalanges wrapping."""
    cfg = HandConfig(position_error_m=0.0)
    b = world.bullet
    axis = np.array([0.0, 0.0, 0.15])
    col = b.createCollisionShape(p.GEOM_CYLINDER, radius=0.03, height=0.2)
    cyl = b.createMultiBody(0, col, -1, basePosition=axis.tolist())
    hand = _hand(world, cfg, cfg.palm_position_for(axis, 0.03, 0.003))
    forces = []
    for a in (1.0, 3.5, 4.5, 5.5):
        hand.set_targets(index=a)
        world.run(0.5)
        forces.append(hand.finger_contact_forces(cyl)["index"])
    assert forces[0] == 0.0
    assert 0.3 < forces[1] < forces[2] < forces[3]
    slope = (forces[3] - forces[1]) / 2.0
    assert 0.5 < slope < 3.0  # N per rad of over-closure (docs/bottle.md)
    q = hand.joint_positions()[hand.finger_links["index"]]
    assert q[1] > 0.3 and q[2] > 0.3  # the distal phalanges keep closing: wrapping


def test_wrist_follows_command_with_position_error(world):
    cfg = HandConfig(position_error_m=0.0035)
    hand = Hey5Hand(world.bullet, cfg, (0.0, 0.0, 0.3), rng=np.random.default_rng(3), dt=world.dt)
    world.add_step_hook(hand.update)
    assert 0 < np.linalg.norm(hand.position_error) <= 0.0035
    hand.move_to((0.05, 0.0, 0.3), (0, 0, 0, 1))
    world.run(0.5)
    pos, _ = hand.palm_pose()
    np.testing.assert_allclose(pos, np.array([0.05, 0.0, 0.3]) + hand.position_error, atol=0.002)


def test_bad_config_is_a_field_error():
    with pytest.raises(FieldError):
        HandConfig(closure_fraction=0.0)


def _fast_approach(world, cfg):
    hand = _hand(world, cfg)
    start = np.array([0.0, 0.0, 0.3])
    peak = 0.0
    n = int(round(0.35 / world.dt))
    for i in range(n + 60):
        s = min(1.0, (i + 1) / n)
        hand.move_to(start + [0.0, 0.05 * (0.5 - 0.5 * np.cos(np.pi * s)), 0.0], (0, 0, 0, 1))
        world.step()
        peak = max(peak, float(np.abs(hand.joint_positions()).max()))
    return peak


def test_band_preload_holds_open_fingers_during_the_approach(world):
    """The approach (5 cm in 0.35 s, as in the pour task) must not swing the open fingers."""
    held = _fast_approach(world, HandConfig(position_error_m=0.0))
    world.reset(world.seed)
    loose = _fast_approach(world, HandConfig(position_error_m=0.0, band_preload_nm=0.0))
    assert held < 0.05 and held < loose


def test_actuator_torque_stays_within_the_hey5_effort_limit():
    cfg = HandConfig()
    for a in ("thumb", "index", "mrl"):
        # the largest over-closure of Table 1: the whole range beyond the free closing point
        over = ACTUATOR_MAX[a] * (1 - cfg.closure_fraction)
        assert 0 < cfg.actuator_torque_per_rad(a) * over < 2.0  # N m, hey5_description URDF effort
