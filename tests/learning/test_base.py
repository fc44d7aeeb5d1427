"""ParamsMixin: scikit-learn's get_params/set_params contract for every estimator of learning/."""

import inspect

import numpy as np
import pytest

from graspchain.errors import InputError
from learning.autoencoder import ConvAutoencoder, DenseAutoencoder
from learning.domain import DiscreteDomain
from learning.global_model import GlobalModel
from learning.gp import GaussianProcess
from learning.grnn import GRNN
from learning.keystate import EveryFrameMotionGenerator, KeyStateMotionGenerator
from learning.ocsvm_baseline import OneClassSVMBaseline
from learning.softmax import SoftmaxClassifier
from learning.stability import StabilityEstimator
from learning.stability_pipeline import StabilityPipeline
from learning.tactile_features import GraspFeatures, MinMaxNormaliser, TactilePCA
from learning.transfer import GlobalModelPrior, GPPriorMean

GP = GaussianProcess(n_restarts=0).fit(np.array([[0.0], [0.5], [1.0]]), np.array([0.0, 1.0, 0.0]))
ESTIMATORS = [
    ConvAutoencoder(16, 16, code_dim=4, channels=[4, 4], epochs=2), DenseAutoencoder(6, 3, hidden=[5], lr=0.01),
    GRNN(0.5), SoftmaxClassifier(3, l2=0.1), TactilePCA(4), MinMaxNormaliser(), GraspFeatures(n_fingers=2),
    StabilityEstimator(reg_covar=[0.1, 0.2], max_components=3), OneClassSVMBaseline(nus=(0.1,)),
    StabilityPipeline(features=GraspFeatures(6), estimator=StabilityEstimator(n_components=2)),
    GaussianProcess("rbf", bounds=([0.0], [1.0]), n_restarts=1),
    GlobalModel(DiscreteDomain([[0.0, 1.0]]), noise=0.1),
    KeyStateMotionGenerator(ConvAutoencoder(8, 8), fee_hidden=[7], epsilon=0.2),
    EveryFrameMotionGenerator(ConvAutoencoder(8, 8), end_frames=2),
    GPPriorMean(GP, n_jobs=1), GlobalModelPrior(GlobalModel(DiscreteDomain([[0.0, 1.0]])), np.float64(0.03)),
]


@pytest.mark.parametrize("est", ESTIMATORS, ids=lambda e: type(e).__name__)
def test_init_stores_hyperparameters_as_given_and_nothing_else(est):
    init = type(est).__init__
    names = [] if init is object.__init__ else list(inspect.signature(init).parameters)[1:]
    params = est.get_params(deep=False)
    assert list(params) == names
    assert sorted(vars(est)) == sorted(names)            # no derived or learned state in __init__
    again = type(est)(**params)
    assert all(again.get_params(deep=False)[k] is v for k, v in params.items())


def test_deep_params_and_set_params_reach_nested_estimators():
    pipe = StabilityPipeline(features=GraspFeatures(6), estimator=StabilityEstimator(n_components=2))
    deep = pipe.get_params()
    assert deep["features__n_tactile_components"] == 6 and deep["estimator__n_components"] == 2
    assert pipe.set_params(estimator__n_components=3, features__n_fingers=2) is pipe
    assert pipe.estimator.n_components == 3 and pipe.features.n_fingers == 2
    gen = KeyStateMotionGenerator(ConvAutoencoder(8, 8))
    assert gen.get_params()["image_encoder__code_dim"] == 50
    with pytest.raises(InputError, match="set_params: expected one of"):
        GRNN().set_params(eps=0.1)
    with pytest.raises(InputError, match="not an estimator"):
        GRNN().set_params(epsilon__x=0.1)


def test_stability_config_is_the_json_form_of_the_params():
    est = StabilityEstimator(reg_covar=np.array([0.1, 0.2]))
    assert isinstance(est.get_params()["reg_covar"], np.ndarray)
    assert est.config()["reg_covar"] == [0.1, 0.2]
    assert list(est.config()) == list(est.get_params())
