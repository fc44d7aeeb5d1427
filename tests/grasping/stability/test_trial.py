import numpy as np
import pytest

from grasping.stability.trial import StiffnessSchedule, minimal_stable_stiffness, record_trial
from sim.tasks.impedance_grasp import GraspSetup, build_grasp
from sim.world import World, WorldConfig


def test_schedule_ramps_to_125_percent_with_bounded_noise():
    s = StiffnessSchedule((10.0, 20.0, 30.0), 25.0, seed=4)
    np.testing.assert_allclose(s(0.0), [10.0, 20.0, 30.0])
    ts = np.linspace(0, 25, 251)
    K = np.array([s(t) for t in ts])
    nominal = np.outer(1 + 0.25 * ts / 25, [10.0, 20.0, 30.0])
    ratio = K / nominal
    assert np.all(np.abs(ratio - 1) <= 0.1 + 1e-12) and np.abs(ratio - 1).max() > 0.03
    np.testing.assert_array_equal(K, np.array([StiffnessSchedule((10.0, 20.0, 30.0), 25.0, seed=4)(t) for t in ts]))


def test_minimal_stable_stiffness_separates_holding_from_dropping():
    world = World(WorldConfig(timestep_s=0.005))
    setup = GraspSetup("cola-can", 0.03, (1.0, 1.0, 1.0))
    k = minimal_stable_stiffness(world, setup, 2.0, 400.0, iterations=5, hold_s=0.5)
    assert 5.0 < k < 200.0
    world.reset(0)
    grasp = build_grasp(world, GraspSetup("cola-can", 0.03, (1.3 * k,) * 3))
    rec = record_trial(world, grasp, 0.5)
    assert not rec.lost and rec.n == 50 and rec.arrays["S"].shape == (50, 57)
    world.reset(0)
    grasp = build_grasp(world, GraspSetup("cola-can", 0.03, (0.5 * k,) * 3))
    rec = record_trial(world, grasp, 0.5)
    assert rec.lost and rec.n < 50 and rec.arrays["label"].sum() == 0
    world.close()


def test_controller_and_stop_are_called_every_sample():
    world = World(WorldConfig(timestep_s=0.005))
    grasp = build_grasp(world, GraspSetup("cup", 0.02, (60.0,) * 3))
    seen = []
    rec = record_trial(world, grasp, 1.0, controller=lambda g, s: seen.append(s["t"]),
                       stop=lambda s: s["t"] >= 0.2 - 1e-9, mass_rate_kgps=0.01)
    assert rec.n == len(seen) == 20
    assert rec.arrays["mass"][-1] == pytest.approx(0.02 + 0.01 * 0.2)
    world.close()
