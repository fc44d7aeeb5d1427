"""Adaptation maths: decision rule of Fig. 1, exploration state, eqs. (7)-(8) gradient, projection."""

import numpy as np
import pytest

from graspchain.errors import InputError
from learning.grasp_adaptation import (N_MAX, ExplorationState, adaptation_breakdown, adaptation_modes,
                                       decide_adaptation, exploration_step, f_max_for, next_exploration_state,
                                       project_on_tangent_plane, rest_lengths)
from learning.stability import StabilityEstimator
from learning.tactile_features import FeatureLayout

# one finger, one tactile component: X = (K, L, S), d = 3
LAYOUT = FeatureLayout(n_fingers=1, n_tactile=1)
W = np.array([0.5, 0.5])
MU = np.array([[0.0, 0.0, 0.0], [1.0, 4.0, 4.0]])
COV = np.array([np.diag([0.1, 0.2, 0.2]) + 0.05, np.diag([0.1, 0.2, 0.2]) + 0.05])


@pytest.fixture
def est():
    return StabilityEstimator.from_parameters(W, MU, COV, threshold=-3.0)


def test_stable_at_a_mean(est):
    dec = decide_adaptation(est, MU[0], layout=LAYOUT)
    assert dec.mode == "stable" and dec.stiffness is None and dec.state == ExplorationState()


def test_impedance_when_q_is_close(est):
    x = np.array([3.0, 0.1, -0.1])  # stiffness far off, (L, S) near component 0
    dec = decide_adaptation(est, x, layout=LAYOUT)
    assert dec.mode == "impedance" and dec.component == 0
    assert dec.distances.min() < 2.0
    expected = est.condition_mean(x[None, 1:], [1, 2], [0])[0]
    np.testing.assert_allclose(dec.stiffness, expected)
    assert dec.target_rest_length is None


def test_explore_when_q_is_far_and_state_is_kept_for_n_max_steps(est):
    x = np.array([0.0, 2.6, 2.6])  # between the components, outside both 2-sigma regions
    dec = decide_adaptation(est, x, layout=LAYOUT)
    assert dec.mode == "explore" and dec.distances.min() >= 2.0
    assert dec.component == int(np.argmin(dec.distances)) == 1
    np.testing.assert_allclose(dec.target_rest_length, MU[1, [1]])
    assert dec.state == ExplorationState(1, 1)
    # a grasp now nearer component 0 keeps exploring towards 1 until N_MAX steps are used up
    y = np.array([0.0, 1.8, 1.8])
    state = dec.state
    for step in range(2, N_MAX + 1):
        d = decide_adaptation(est, y, layout=LAYOUT, state=state)
        assert d.component == 0 and d.state == ExplorationState(1, step)
        state = d.state
    d = decide_adaptation(est, y, layout=LAYOUT, state=state)
    assert d.state == ExplorationState(0, 1)
    np.testing.assert_allclose(d.target_rest_length, MU[0, [1]])


def test_the_last_step_of_an_exploration_round_adapts_the_stiffness_again(est):
    x = np.array([0.0, 2.6, 2.6])
    state, stiff = ExplorationState(), []
    for _ in range(2 * N_MAX):
        d = decide_adaptation(est, x, layout=LAYOUT, state=state)
        stiff.append(d.stiffness is not None)
        state = d.state
    assert stiff == ([False] * (N_MAX - 1) + [True]) * 2
    np.testing.assert_allclose(d.stiffness, est.condition_mean(x[None, 1:], [1, 2], [0])[0])


def test_stiffen_first_adapts_when_eq6_asks_for_more_and_explores_otherwise(est):
    x = np.array([0.0, 2.6, 2.6])  # far from both components: the seed's rule explores
    assert decide_adaptation(est, x, layout=LAYOUT).mode == "explore"
    k_hat = est.condition_mean(x[None, 1:], [1, 2], [0])[0, 0]
    low, high = x.copy(), x.copy()
    low[0], high[0] = k_hat - 0.5, k_hat + 0.5
    d = decide_adaptation(est, low, layout=LAYOUT, rule="stiffen-first")
    assert d.mode == "impedance" and d.stiffness[0] == pytest.approx(k_hat)
    assert decide_adaptation(est, high, layout=LAYOUT, rule="stiffen-first").mode == "explore"
    with pytest.raises(InputError, match="rule"):
        decide_adaptation(est, x, layout=LAYOUT, rule="nearest")


def test_f_max_follows_two_sigma_reading(est):
    from scipy.stats import chi2

    assert f_max_for(est, 11) == 2.0
    mass = StabilityEstimator.from_parameters(W, MU, COV, -3.0, two_sigma="mass")
    assert f_max_for(mass, 11) == pytest.approx(chi2.ppf(0.9544997361036416, 11) / 2)
    assert f_max_for(mass, 1) == pytest.approx(2.0)
    # the same far grasp becomes an impedance case under the wider reading
    x = np.array([-2.0, 3.2, 3.2])  # f_1 = 2.13: outside f < 2, inside f < chi2_2(0.9545) / 2 = 3.09
    assert decide_adaptation(mass, x, layout=LAYOUT).mode == "impedance"
    assert decide_adaptation(mass, x, layout=LAYOUT, f_max=2.0).mode == "explore"


def test_next_exploration_state():
    s = next_exploration_state(ExplorationState(), 3, n_max=2)
    assert s == ExplorationState(3, 1)
    s = next_exploration_state(s, 0, n_max=2)
    assert s == ExplorationState(3, 2)
    assert next_exploration_state(s, 0, n_max=2) == ExplorationState(0, 1)


def test_modes_and_breakdown(est):
    X = np.array([MU[0], [3.0, 0.1, -0.1], [0.0, 2.6, 2.6], [0.0, 2.5, 2.7]])
    np.testing.assert_array_equal(adaptation_modes(est, X, layout=LAYOUT),
                                  ["stable", "impedance", "explore", "explore"])
    assert adaptation_breakdown(est, X, layout=LAYOUT) == {"stable": 0.25, "impedance": 0.25, "explore": 0.5}


CONTACTS = np.array([[0.03, 0.0, 0.01], [-0.02, 0.025, 0.0], [-0.015, -0.03, -0.005]])


def _objective(P, target):
    return np.sum((rest_lengths(P) - target) ** 2)


def test_rest_lengths_are_distances_to_the_centroid():
    c = CONTACTS.mean(axis=0)
    np.testing.assert_allclose(rest_lengths(CONTACTS), np.linalg.norm(CONTACTS - c, axis=1))


@pytest.mark.parametrize("finger", [0, 1, 2])
def test_eq8_gradient_matches_finite_differences(finger):
    target = np.array([0.02, 0.035, 0.03])
    step = exploration_step(CONTACTS, target, finger=finger)
    eps = 1e-7
    fd = np.zeros(3)
    for k in range(3):
        plus, minus = CONTACTS.copy(), CONTACTS.copy()
        plus[finger, k] += eps
        minus[finger, k] -= eps
        fd[k] = (_objective(plus, target) - _objective(minus, target)) / (2 * eps)
    np.testing.assert_allclose(step.gradient, fd, rtol=1e-5, atol=1e-10)
    assert step.objective == pytest.approx(_objective(CONTACTS, target))
    np.testing.assert_allclose(step.displacement, -0.03 * step.gradient)


def test_projected_steps_reduce_the_objective():
    target = np.array([0.02, 0.035, 0.03])
    normal = np.array([1.0, 0.2, 0.1])
    P = CONTACTS.copy()
    j0 = _objective(P, target)
    for _ in range(20):
        s = exploration_step(P, target, step_size=1.0)
        v_star = project_on_tangent_plane(s.gradient, normal)
        P[0] = P[0] - 1.0 * v_star
    assert _objective(P, target) < j0


def test_projection_is_tangent():
    v = np.array([0.3, -0.2, 0.5])
    n = np.array([0.0, 0.0, 2.0])
    out = project_on_tangent_plane(v, n)
    np.testing.assert_allclose(out, [0.3, -0.2, 0.0])
    assert np.dot(project_on_tangent_plane(v, [1.0, 1.0, 0.0]), [1.0, 1.0, 0.0]) == pytest.approx(0.0)


@pytest.mark.parametrize("call", [
    lambda e: decide_adaptation(e, np.zeros(4), layout=LAYOUT),
    lambda e: decide_adaptation(e, np.zeros((2, 3)), layout=LAYOUT),
    lambda e: exploration_step(CONTACTS, [0.1, 0.1]),
    lambda e: exploration_step(CONTACTS, [0.1, 0.1, 0.1], finger=3),
    lambda e: exploration_step(CONTACTS, [0.1, 0.1, 0.1], step_size=0.0),
    lambda e: exploration_step(np.zeros((3, 3)), [0.1, 0.1, 0.1]),
    lambda e: exploration_step(np.zeros((3, 2)), [0.1, 0.1, 0.1]),
    lambda e: project_on_tangent_plane([1.0, 0.0, 0.0], [0.0, 0.0, 0.0]),
    lambda e: next_exploration_state(ExplorationState(), 0, n_max=0),
    lambda e: decide_adaptation(e, np.zeros(3), layout=LAYOUT, f_max=-1.0),
])
def test_bad_inputs_raise(est, call):
    with pytest.raises(InputError):
        call(est)
