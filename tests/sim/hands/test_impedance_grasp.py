import numpy as np
import pytest

from sim.hands.impedance_grasp import GraspSetup, SlipMonitor, build_grasp, grasp_geometry
from sim.hands.impedance import Preshape
from sim.objects import get
from sim.world import World, WorldConfig


@pytest.fixture
def world():
    w = World(WorldConfig(timestep_s=0.005))
    yield w
    w.close()


def _hold(world, setup, seconds=1.0):
    grasp = build_grasp(world, setup)
    mon = SlipMonitor(grasp, 0.01)
    for _ in range(int(seconds * 100)):
        world.step(2)
        state = mon.update(grasp.contacts())
        if state["lost"]:
            break
    return grasp, state


def test_enough_stiffness_holds_the_can_and_too_little_drops_it(world):
    grasp, state = _hold(world, GraspSetup("cola-can", 0.05, (100.0, 100.0, 100.0)))
    assert not state["lost"] and state["n_contacts"] == 3
    assert state["displacement_m"] < 0.003 and state["slip_speed_mps"] < 0.002
    # the fingertips carry the weight through friction: vertical friction sums to m g
    ft = np.array([c.tangential_force for c in grasp.contacts()])
    assert ft[:, 2].sum() == pytest.approx(0.05 * 9.81, rel=0.05)
    world.reset(0)
    _, state = _hold(world, GraspSetup("cola-can", 0.05, (15.0, 15.0, 15.0)))
    assert state["lost"]


def test_weight_added_until_the_grasp_slips(world):
    grasp, state = _hold(world, GraspSetup("cup", 0.02, (40.0, 40.0, 40.0)), 0.5)
    assert not state["lost"]
    mon = SlipMonitor(grasp, 0.01)
    for k in range(600):
        grasp.set_mass(0.02 + 0.03 * k / 100.0)  # 30 g/s
        world.step(2)
        state = mon.update(grasp.contacts())
        if state["lost"]:
            break
    assert state["lost"] and 0.03 < grasp.mass_kg < 0.2


def test_box_is_turned_so_its_thin_side_faces_the_fingers():
    z, yaw, touching, shape = grasp_geometry(get("food-box"), Preshape(), 0.015)
    assert shape == "flat" and yaw == pytest.approx(np.pi / 2) and z == pytest.approx(0.07)
    np.testing.assert_allclose(np.abs(touching[:, 0]), 0.02 + 0.015)
    bottle = get("bottle-d")  # a revolved bottle is held like a frustum, at its centre of mass
    z, yaw, touching, shape = grasp_geometry(bottle, Preshape(), 0.015)
    assert shape == "round" and yaw == 0.0 and z == pytest.approx(bottle.mass_properties()[1][2])
    radial = np.hypot(touching[:, 0], touching[:, 1])
    np.testing.assert_allclose(radial, bottle.radius_at(z + np.asarray(Preshape().heights_m)) + 0.015, atol=1e-3)


def test_gentle_release_passes_the_load_to_the_fingertips_with_less_of_a_drop(world):
    drop = {}
    for release_s in (0.0, 0.3):
        world.reset(0)
        n_before = world.bullet.getNumConstraints()
        setup = GraspSetup("box", 0.099, (80.0, 80.0, 80.0), release_s=release_s)
        grasp = build_grasp(world, setup)
        # the helper's hold is gone either way: only the hand's own constraint is added
        assert world.bullet.getNumConstraints() == n_before + 1
        world.run(0.3)
        # the object was held with its centre of mass at the palm height
        drop[release_s] = setup.palm_height_m - world.bullet.getBasePositionAndOrientation(grasp.body)[0][2]
    assert 0 < drop[0.3] < 0.6 * drop[0.0]  # measured: 4.6 mm against 11.2 mm
