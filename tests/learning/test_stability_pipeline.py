"""StabilityPipeline: raw (K, L, S) in; fit, predict, decide, save/load."""

import numpy as np
import pytest

from graspchain.errors import InputError, ModelFileError
from learning.stability import StabilityEstimator
from learning.stability_pipeline import StabilityPipeline


def _grasps(n, seed, unstable=False):
    """Stiffness (N/m) grows with rest length; tactile pressure follows stiffness (toy model)."""
    rng = np.random.default_rng(seed)
    L = rng.uniform(0.03, 0.05, size=(n, 3))
    K = 2000.0 * L + rng.normal(0, 2.0, size=(n, 3))
    if unstable:
        K = K * rng.uniform(0.2, 0.5, size=(n, 1))
    mix = np.random.default_rng(99).normal(size=(3, 19))  # fixed taxel pattern per finger
    S = np.hstack([K[:, [j]] * mix[j] / 100.0 for j in range(3)]) + rng.normal(0, 0.02, size=(n, 57))
    return K, L, S


@pytest.fixture(scope="module")
def pipe():
    est = StabilityEstimator(max_components=3, target_fpr=0.05, two_sigma="mass", threshold_bounds="eq3")
    return StabilityPipeline(estimator=est).fit(*_grasps(400, 0), unstable=_grasps(200, 1, unstable=True))


def test_fit_and_classify(pipe):
    assert pipe.estimator_.n_features_in_ == 17 and 1 <= pipe.estimator_.n_components_ <= 3
    a, b = pipe.estimator_.bounds_
    assert a <= pipe.estimator_.threshold_ <= b
    pos = pipe.predict(*_grasps(200, 5))
    neg = pipe.predict(*_grasps(200, 6, unstable=True))
    assert pos.mean() > 0.8 and neg.mean() < 0.2


def test_literal_two_sigma_bound_rejects_most_stable_grasps_in_17d():
    """The seed's e^-2 bound in 17-D sits at Mahalanobis radius 2, where P(chi2_17 < 4) = 0.05 %
    (0.5 % in the seed's 14-D). The default (no clip) keeps the held-out quantile instead."""
    literal = StabilityEstimator(n_components=1, threshold_bounds="eq3")
    pipe = StabilityPipeline(estimator=literal).fit(*_grasps(400, 0))
    assert pipe.estimator_.threshold_ == pipe.estimator_.bounds_[0]  # m = 1: a = b
    assert pipe.predict(*_grasps(200, 5)).mean() < 0.1
    default = StabilityPipeline(estimator=StabilityEstimator(n_components=1)).fit(*_grasps(400, 0))
    assert default.predict(*_grasps(200, 5)).mean() > 0.85


def test_stiffness_and_decision_in_physical_units(pipe):
    K, L, S = _grasps(20, 7)
    k_hat = pipe.stiffness(K, L, S)
    assert k_hat.shape == (20, 3)
    assert np.median(np.abs(k_hat - K)) < 10.0  # N/m, on the order of the toy noise
    Ku, Lu, Su = _grasps(1, 8, unstable=True)
    dec = pipe.decide(Ku[0], Lu[0], Su[0])
    assert dec.units == "physical" and dec.mode in ("stable", "impedance", "explore")
    if dec.mode == "impedance":
        assert dec.stiffness.shape == (3,)
    if dec.mode == "explore":
        assert np.all((dec.target_rest_length > 0.0) & (dec.target_rest_length < 0.1))
    frac = pipe.breakdown(*_grasps(50, 9, unstable=True))
    assert sum(frac.values()) == pytest.approx(1.0)


def test_save_load_round_trip(pipe, tmp_path):
    path = pipe.save(tmp_path / "pipe")
    back = StabilityPipeline.load(path)
    K, L, S = _grasps(30, 3)
    np.testing.assert_array_equal(back.score_samples(K, L, S), pipe.score_samples(K, L, S))
    np.testing.assert_array_equal(back.predict(K, L, S), pipe.predict(K, L, S))
    assert back.estimator_.two_sigma == "mass" and back.estimator_.bounds_ == pipe.estimator_.bounds_
    assert back.estimator_.threshold_rule_ == pipe.estimator_.threshold_rule_
    with pytest.raises(ModelFileError):
        StabilityEstimator.load(path)  # another kind


def test_bad_inputs(pipe):
    with pytest.raises(InputError):
        StabilityPipeline().predict(*_grasps(2, 0))
    with pytest.raises(InputError):
        pipe.predict(np.zeros((2, 3)), np.zeros((2, 3)), np.zeros((2, 50)))
    with pytest.raises(InputError):
        pipe.decide(*_grasps(2, 0))
    with pytest.raises(InputError):
        StabilityPipeline().fit(*_grasps(50, 0), unstable=np.zeros((3, 3)))
