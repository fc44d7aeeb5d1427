import numpy as np
import pytest

from grasping.stability.adaptation import AdaptationSettings, GraspAdaptation
from graspchain.errors import FieldError
from grasping.stability.trial import record_trial
from learning.grasp_adaptation import AdaptationDecision, ExplorationState
from sim.tasks.impedance_grasp import GraspSetup, build_grasp
from sim.world import World, WorldConfig


class ScriptedPipeline:
    """Stands in for a StabilityPipeline: returns the decisions of a script, one per call."""

    def __init__(self, modes, stiffness=(80.0, 80.0, 80.0), target=None):
        self.modes, self.stiffness, self.target, self.calls = list(modes), np.asarray(stiffness), target, 0

    def decide(self, K, L, S, state, f_max, n_max, rule):
        mode = self.modes[min(self.calls, len(self.modes) - 1)]
        self.calls += 1
        f = np.array([5.0 if mode == "explore" else 1.0])
        if mode == "impedance":
            return AdaptationDecision(mode, -10.0, f, 0, stiffness=self.stiffness, units="physical")
        if mode == "explore":
            nxt = ExplorationState(0, state.steps + 1)
            return AdaptationDecision(mode, -50.0, f, 0, target_rest_length=self.target, units="physical", state=nxt)
        return AdaptationDecision(mode, 0.0, f, 0)


@pytest.fixture
def grasp():
    world = World(WorldConfig(timestep_s=0.005))
    g = build_grasp(world, GraspSetup("cola-can", 0.03, (60.0, 60.0, 60.0)))
    yield world, g
    world.close()


def test_impedance_adaptation_sets_the_gmr_stiffness_clipped(grasp):
    world, g = grasp
    ctrl = GraspAdaptation(ScriptedPipeline(["stable", "impedance"], stiffness=(90.0, -5.0, 5000.0)),
                           AdaptationSettings(raise_only=False))
    record_trial(world, g, 0.02, controller=ctrl)
    np.testing.assert_allclose(g.hand.stiffness, [90.0, 1.0, 1000.0])
    assert ctrl.counts == {"stable": 1, "impedance": 1, "explore": 0}
    assert [e["mode"] for e in ctrl.log] == ["stable", "impedance"]


def test_raise_only_keeps_an_unstable_grasp_from_being_loosened(grasp):
    world, g = grasp
    ctrl = GraspAdaptation(ScriptedPipeline(["impedance"], stiffness=(90.0, 20.0, 60.0)))
    record_trial(world, g, 0.01, controller=ctrl)
    np.testing.assert_allclose(g.hand.stiffness, [90.0, 60.0, 60.0])
    loose = GraspAdaptation(ScriptedPipeline(["impedance"], stiffness=(90.0, 20.0, 60.0)),
                            AdaptationSettings(raise_only=False))
    record_trial(world, g, 0.01, controller=loose)
    np.testing.assert_allclose(g.hand.stiffness, [90.0, 20.0, 60.0])


def test_adaptation_settings_are_validated():
    for bad in (dict(rule="nearest"), dict(f_max=0.0), dict(f_max=True), dict(raise_only=1)):
        with pytest.raises(FieldError):
            AdaptationSettings(**bad)


def test_exploration_moves_finger_one_along_the_surface_towards_the_target_rest_lengths(grasp):
    world, g = grasp
    from sim.hands.impedance import rest_lengths_of

    L0 = g.hand.rest_length.copy()
    q0 = g.hand.state()[0]
    squeeze = rest_lengths_of(q0) - L0
    moved = q0.copy()
    a = -0.2  # the configuration with finger 1 turned 0.2 rad round the can (towards finger 2)
    moved[0, :2] = [np.cos(a) * q0[0, 0] - np.sin(a) * q0[0, 1], np.sin(a) * q0[0, 0] + np.cos(a) * q0[0, 1]]
    target = rest_lengths_of(moved) - squeeze
    ctrl = GraspAdaptation(ScriptedPipeline(["explore"] * 100 + ["stable"], target=target))
    J0 = np.sum((L0 - target) ** 2)
    rec = record_trial(world, g, 1.1, controller=ctrl)
    assert not rec.lost and ctrl.counts["explore"] == 100
    q1 = g.hand.state()[0]
    moved = np.linalg.norm(q1 - q0, axis=1)
    assert moved[0] > 0.004 and moved[0] > 1.5 * moved[1:].max()  # finger 1 slid round the can
    assert np.sum((g.hand.rest_length - target) ** 2) < 0.7 * J0  # eq. (7) decreased
    assert g.hand.explore_target is None  # the final 'stable' ended the exploration
