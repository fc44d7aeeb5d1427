import numpy as np
import pytest

from sim.tasks.impedance_grasp import GraspSetup, SlipMonitor, build_grasp, grasp_geometry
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


class _ScriptedHand:
    """Fingertip positions set by the test; ``explore_target`` as the hand has it."""

    def __init__(self, tips):
        self.tips, self.explore_target = np.array(tips, dtype=float), None
        self.bullet = self

    def fingertips_world(self):
        return self.tips.copy()

    def getBasePositionAndOrientation(self, body):  # noqa: N802 (the pybullet name)
        return (0.0, 0.0, 0.1), (0.0, 0.0, 0.0, 1.0)


class _ScriptedGrasp:
    def __init__(self, hand):
        self.hand, self.body = hand, 0


class _Touching:
    in_contact = True


def test_slip_is_measured_against_the_holding_fingers_while_finger_one_explores():
    hand = _ScriptedHand([[-0.03, -0.02, 0.1], [-0.03, 0.02, 0.1], [0.04, 0.0, 0.1]])
    mon = SlipMonitor(_ScriptedGrasp(hand), 0.01)
    touching = [_Touching()] * 3
    hand.explore_target = np.zeros(3)
    for _ in range(20):  # finger 1 slides at 10 mm/s, the object stays still
        hand.tips[0, 1] += 0.0001
        state = mon.update(touching)
    assert state["slip_speed_mps"] == pytest.approx(0.0, abs=1e-9) and state["displacement_m"] < 1e-9
    hand.explore_target = None
    for _ in range(20):  # after the exploration the three-finger reference comes back
        state = mon.update(touching)
    assert state["slip_speed_mps"] == pytest.approx(0.0, abs=1e-9)
    hand.tips += [0.0, 0.0, 0.0001]  # the whole hand moves up 0.1 mm in 10 ms: the object slips down
    assert mon.update(touching)["slip_speed_mps"] == pytest.approx(0.001)
