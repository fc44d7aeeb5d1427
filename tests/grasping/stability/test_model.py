from pathlib import Path

import numpy as np
import pytest

from graspchain.errors import FieldError
from grasping.dataset.runner import run_job
from grasping.dataset.spec import load_job
from grasping.stability.data import load_trials, split_trials
from grasping.stability.model import (StabilityTrainConfig, evaluate_stability, fit_stability, reg_covar_per_dimension,
                                      strip_curves, svm_baseline, train_stability, trained_on)
from learning.tactile_features import GraspFeatures

ROOT = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    out = tmp_path_factory.mktemp("tactile") / "small"
    run_job(load_job(ROOT / "datasets" / "tactile-small.toml"), out, progress=False)
    return out


def test_train_and_evaluate_on_the_tiny_dataset(data):
    pipe, info = train_stability(data, StabilityTrainConfig(stride=1, max_components=2, threshold_bounds="none"))
    assert info["stable_samples"] > 10 and info["n_components"] in (1, 2)
    assert pipe.features_.pca_.components_.shape == (8, 57)
    figures = evaluate_stability(pipe, data)
    assert set(figures["sets"]) == {"heldout", "unseen", "test"}
    # per-object rates: the tiny job holds no cup, and one cola-can weight (held out or trained on)
    assert figures["sets"]["unseen"]["per_object"] == {}
    assert set(figures["sets"]["heldout"]["per_object"]) <= {"cola-can"}
    stripped = strip_curves(figures)
    for entry in stripped["sets"].values():
        for value in entry.values():
            assert not (isinstance(value, dict) and "curve" in value)
    assert np.isfinite(pipe.score_samples(*[np.full((1, 3), 20.0), np.full((1, 3), 0.04), np.zeros((1, 57))])).all()


def test_trained_on_recognises_the_fit_data_and_the_svm_baseline_fits_on_given_trials(data):
    config = StabilityTrainConfig(stride=1, max_components=2)
    trials = load_trials(data)
    pipe, _ = fit_stability(trials, config)
    assert trained_on(pipe, trials, config) and not trained_on(pipe, trials[:1], config)
    svm, info = svm_baseline(pipe, trials, stride=1)
    assert info["nu"] in svm.nus and svm.n_features_in_ == pipe.layout.n_features


def test_train_without_the_tactile_residual_gives_the_seeds_14_features(data):
    config = StabilityTrainConfig(stride=1, max_components=2, tactile_residual=False)
    pipe, _ = train_stability(data, config)
    assert pipe.estimator_.n_features_in_ == 14 and pipe.layout.s_dims == tuple(range(6, 14))
    full, _ = train_stability(data, StabilityTrainConfig(stride=1, max_components=2))
    assert full.estimator_.n_features_in_ == 17


def test_the_tactile_components_get_their_own_variance_floor(data):
    config = StabilityTrainConfig(stride=1, max_components=2, reg_covar=0.05, tactile_reg_covar=0.3)
    assert reg_covar_per_dimension(config, GraspFeatures()) == [0.05] * 6 + [0.3] * 8 + [0.05] * 3
    assert reg_covar_per_dimension(config, GraspFeatures(tactile_residual=False)) == [0.05] * 6 + [0.3] * 8
    pipe, _ = train_stability(data, config)
    assert pipe.estimator_.get_params()["reg_covar"] == reg_covar_per_dimension(config, GraspFeatures())
    # each component's variance on a dimension is at least that dimension's floor
    diag = np.diagonal(pipe.estimator_.covariances_, axis1=1, axis2=2)
    assert np.all(diag[:, 6:14] >= 0.3 - 1e-9) and np.all(diag >= 0.05 - 1e-9)
    # fit_stability on the training trials is what train_stability fits
    again, _ = fit_stability(split_trials(load_trials(data), 0)["train"], config)
    np.testing.assert_array_equal(again.estimator_.covariances_, pipe.estimator_.covariances_)
    assert again.estimator_.threshold_ == pipe.estimator_.threshold_


def test_config_checks():
    with pytest.raises(FieldError):
        StabilityTrainConfig(threshold_bounds="clip")
    with pytest.raises(FieldError):
        StabilityTrainConfig(reg_covar=0.0)
    with pytest.raises(FieldError):
        StabilityTrainConfig(tactile_residual="yes")
    with pytest.raises(FieldError):
        StabilityTrainConfig(tactile_reg_covar=1.5)
