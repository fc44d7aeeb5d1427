import numpy as np
import pytest

from graspchain.errors import InputError
from grasping.stability.impedance_plan import DEFAULT_MODEL, plan_impedance, planned_rest_lengths
from learning.stability import StabilityEstimator
from learning.stability_pipeline import StabilityPipeline
from learning.tactile_features import GraspFeatures


@pytest.fixture(scope="module")
def pipe():
    rng = np.random.default_rng(0)
    L = rng.uniform(0.03, 0.05, (400, 3))
    K = 20.0 * np.exp(50.0 * (L - 0.03) + rng.normal(0, 0.05, (400, 3)))  # wider grasps were held stiffer
    S = rng.normal(0, 10.0, (400, 57)) + 100.0 * K[:, :1]
    return StabilityPipeline(GraspFeatures(8), StabilityEstimator(n_components=2, random_state=0)).fit(K, L, S)


def test_block_format_and_gmr_stiffness_follows_the_rest_lengths(pipe):
    small, big = plan_impedance(0.025, 0.12, model=pipe), plan_impedance(0.04, 0.2, model=pipe)
    assert small["model"] == "gmm-stability" and set(small) == {"model", "rest_length_m", "stiffness"}
    assert len(small["rest_length_m"]) == 3 == len(small["stiffness"])
    assert np.all(np.array(big["rest_length_m"]) > np.array(small["rest_length_m"]))
    # the synthetic model says ln K ~ ln 20 + 50 (L - 0.03): GMR (in ln K) with the tactile part
    # marginalised follows it
    for block in (small, big):
        L = np.array(block["rest_length_m"])
        np.testing.assert_allclose(block["stiffness"], 20.0 * np.exp(50.0 * (L - 0.03)), rtol=0.15)


def test_rest_lengths_are_the_preshape_distances_minus_the_squeeze():
    L = planned_rest_lengths(0.033, squeeze_m=0.008)
    assert np.all((L > 0.02) & (L < 0.06))
    np.testing.assert_allclose(planned_rest_lengths(0.033, squeeze_m=0.0) - L, 0.008)
    assert np.all(np.isfinite(planned_rest_lengths(0.012)))  # a thin object narrows the spread


def test_bad_sizes_are_input_errors(pipe):
    for radius, height in ((0.0, 0.1), (float("nan"), 0.1), (0.03, 0.01)):
        with pytest.raises(InputError):
            plan_impedance(radius, height, model=pipe)


@pytest.mark.skipif(not DEFAULT_MODEL.is_file(), reason="no trained model committed")
def test_committed_model_gives_positive_stiffness():
    block = plan_impedance(0.033, 0.122)
    assert all(k > 0 for k in block["stiffness"])
