import numpy as np
import pytest

from graspchain.errors import InputError
from graspchain.tripod import preshape_fingertips, rest_lengths_of
from sim.hands.impedance import ImpedanceHand, ImpedanceHandConfig, vf_rotation
from sim.world import World, WorldConfig


def test_virtual_frame_rotation_is_orthonormal():
    q = preshape_fingertips(0.04)
    R = vf_rotation(q)
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(R[:, 0], [1, 0, 0], atol=1e-12)  # x towards the thumb


@pytest.fixture
def hand():
    world = World(WorldConfig(timestep_s=0.005))
    h = ImpedanceHand(world, preshape_fingertips(0.03), base_position=[0, 0, 0.3])
    yield world, h
    world.close()


def test_grasp_springs_pull_towards_the_centre_by_stiffness_times_excess(hand):
    world, h = hand
    q, qd = h.state()
    d = rest_lengths_of(q)
    h.set_rest_lengths(d - 0.01)
    h.set_stiffness([50.0, 50.0, 100.0])
    F = h.compute_forces(q, np.zeros((3, 3)))
    u = (q - q.mean(axis=0)) / d[:, None]
    np.testing.assert_allclose(np.einsum("ij,ij->i", F, u), [-0.5, -0.5, -1.0], atol=1e-9)
    with pytest.raises(InputError):
        h.set_stiffness([1.0, -1.0, 1.0])


def test_without_object_gravity_is_compensated_and_fingers_close_to_rest_lengths(hand):
    world, h = hand
    q0, _ = h.state()
    h.set_stiffness([60.0] * 3)
    h.set_rest_lengths(rest_lengths_of(q0))  # at rest: nothing should move, gravity included
    h.hold()
    world.run(1.0)
    q1, _ = h.state()
    np.testing.assert_allclose(q1, q0, atol=2e-4)
    h.set_rest_lengths(rest_lengths_of(q0) - 0.01)
    world.run(1.5)
    # the VF spring holds the centroid, so the springs settle close to (not at) their rest lengths
    np.testing.assert_allclose(h.distances(), rest_lengths_of(q0) - 0.01, atol=1.5e-3)


def test_exploration_impedance_moves_finger_one_only_in_the_tangent_plane(hand):
    world, h = hand
    q0, _ = h.state()
    h.set_stiffness([60.0] * 3)
    h.set_rest_lengths(rest_lengths_of(q0))
    h.hold()
    h.set_explore_target(q0[0] + [0.005, 0.0, 0.004], normal=[1.0, 0.0, 0.0])
    F = h.compute_forces(q0, np.zeros((3, 3)))
    cfg = ImpedanceHandConfig()
    np.testing.assert_allclose(F[0], [0.0, 0.0, cfg.explore_stiffness_npm * 0.004], atol=1e-6)
    np.testing.assert_allclose(F[1:], 0.0, atol=1e-9)
    h.clear_explore_target()  # nothing moved: back to the plain controller at rest
    np.testing.assert_allclose(h.compute_forces(q0, np.zeros((3, 3))), 0.0, atol=1e-9)
    c_d = h.c_d.copy()
    h.set_explore_target(q0[0] + [0.0, 0.0, 0.004], normal=[1.0, 0.0, 0.0])
    world.run(1.0)
    q1, _ = h.state()
    assert q1[0, 2] - q0[0, 2] > 0.003
    np.testing.assert_allclose(q1[1:], q0[1:], atol=5e-4)  # fingers 2 and 3 hold their places
    h.clear_explore_target()
    np.testing.assert_allclose(h.c_d, c_d + (q1[0] - q0[0]) / 3.0, atol=1e-9)
