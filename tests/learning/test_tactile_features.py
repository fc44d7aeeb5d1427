"""Tactile PCA, [-1, 1] normaliser and the (K, L, S) feature map."""

import numpy as np
import pytest
from sklearn.decomposition import PCA

from graspchain.errors import InputError
from learning.tactile_features import FeatureLayout, GraspFeatures, MinMaxNormaliser, TactilePCA


def _tactile(n=200, seed=0):
    rng = np.random.default_rng(seed)
    latent = rng.normal(size=(n, 5)) * np.array([5.0, 3.0, 2.0, 1.0, 0.5])
    return latent @ rng.normal(size=(5, 57)) + rng.normal(0, 0.05, size=(n, 57)) + 10.0


def test_pca_matches_sklearn_up_to_sign():
    S = _tactile()
    ours = TactilePCA(8).fit(S)
    ref = PCA(8, svd_solver="full").fit(S)
    np.testing.assert_allclose(ours.explained_variance_, ref.explained_variance_, rtol=1e-8)
    np.testing.assert_allclose(np.abs(ours.components_ @ ref.components_.T), np.eye(8), atol=1e-6)
    np.testing.assert_allclose(np.abs(ours.transform(S)), np.abs(ref.transform(S)), atol=1e-6)
    assert ours.explained_variance_ratio_[:5].sum() > 0.99
    assert ours.components_.shape == (8, 57) and ours.mean_.shape == (57,)


def test_pca_round_trip_and_from_parameters():
    S = _tactile(50)
    pca = TactilePCA(5).fit(S)
    np.testing.assert_allclose(pca.inverse_transform(pca.transform(S)), S, atol=0.5)
    again = TactilePCA.from_parameters(pca.mean_, pca.components_, pca.explained_variance_, pca.total_variance_)
    np.testing.assert_array_equal(again.transform(S), pca.transform(S))


def test_normaliser_maps_training_range_to_unit_interval():
    rng = np.random.default_rng(0)
    X = rng.normal([5.0, -2.0, 0.0], [2.0, 0.1, 1.0], size=(100, 3))
    X[:, 2] = 7.0  # constant column
    norm = MinMaxNormaliser().fit(X)
    Z = norm.transform(X)
    np.testing.assert_allclose(Z[:, :2].min(axis=0), -1.0)
    np.testing.assert_allclose(Z[:, :2].max(axis=0), 1.0)
    np.testing.assert_array_equal(Z[:, 2], 0.0)
    np.testing.assert_allclose(norm.inverse_transform(Z), X)
    np.testing.assert_allclose(norm.inverse_transform(Z[:, [1]], dims=[1]), X[:, [1]])
    assert norm.transform(X.max(axis=0)[None, :] + 100.0)[0, 0] > 1.0  # no clipping


def test_layout():
    lay = FeatureLayout()  # 8 components and one residual per fingertip
    assert lay.n_features == 17 and lay.k_dims == (0, 1, 2) and lay.l_dims == (3, 4, 5)
    assert lay.s_dims == tuple(range(6, 17)) and lay.q_dims == tuple(range(3, 17))
    seed = FeatureLayout(n_tactile=8)
    assert seed.n_features == 14 and seed.q_dims == tuple(range(3, 14))


def test_residual_is_the_log_mean_squared_error_per_fingertip():
    S = _tactile(60)
    pca = TactilePCA(3).fit(S)
    err = (S - pca.inverse_transform(pca.transform(S))).reshape(60, 3, 19)
    expected = np.log1p((err ** 2).sum(axis=2) / ((57 - 3) / 3))
    np.testing.assert_allclose(pca.residual(S, 3), expected, rtol=1e-10)
    np.testing.assert_allclose(pca.residual(S), np.log1p((err ** 2).sum(axis=(1, 2)) / 54)[:, None], rtol=1e-10)
    assert np.all(TactilePCA(57).fit(_tactile(80)).residual(S) == 0.0)  # nothing left out


def test_residual_rises_on_the_fingertip_whose_pattern_leaves_the_subspace():
    # a per-electrode disturbance (slip vibration) on fingertip 2 only: its residual rises; the
    # others rise far less (only what the projection onto the components spreads to them)
    S = _tactile(200)
    pca = TactilePCA(5).fit(S)
    shaken = S[:20].copy()
    shaken[:, 19:38] += np.random.default_rng(1).normal(0, 3.0, size=(20, 19))
    before, after = pca.residual(S[:20], 3), pca.residual(shaken, 3)
    assert np.all(after[:, 1] > before[:, 1] + 1.0)  # about ln(1 + 3^2) against ~0
    rise = after - before
    assert np.median(rise[:, 1]) > 5.0 * np.median(rise[:, [0, 2]])


def test_grasp_features_fit_transform_and_arrays():
    rng = np.random.default_rng(2)
    K = rng.uniform(50, 150, size=(80, 3))
    L = rng.uniform(0.03, 0.06, size=(80, 3))
    S = _tactile(80)
    feats = GraspFeatures().fit(K, L, S)
    X = feats.transform(K, L, S)
    assert X.shape == (80, 17) and feats.layout == FeatureLayout()
    np.testing.assert_allclose(X.min(axis=0), -1.0)
    np.testing.assert_allclose(X.max(axis=0), 1.0)
    np.testing.assert_allclose(feats.stiffness_to_physical(X[:, :3]), K)
    np.testing.assert_allclose(feats.rest_length_to_physical(X[:, 3:6]), L)
    np.testing.assert_allclose(feats.normaliser_.inverse_transform(X[:, 14:], range(14, 17)),
                               feats.pca_.residual(S, 3))
    arrays = feats.to_arrays()
    assert all(isinstance(v, np.ndarray) and v.dtype != object for v in arrays.values())
    again = GraspFeatures.from_arrays(arrays)
    np.testing.assert_array_equal(again.transform(K, L, S), X)
    seed = GraspFeatures(tactile_residual=False).fit(K, L, S)
    assert seed.transform(K, L, S).shape == (80, 14) and seed.layout == FeatureLayout(n_tactile=8)
    np.testing.assert_array_equal(seed.transform(K, L, S), X[:, :14])
    again = GraspFeatures.from_arrays(seed.to_arrays())
    assert again.tactile_residual is False and again.transform(K, L, S).shape == (80, 14)


def test_stiffness_enters_as_its_logarithm():
    # K spans 10-160 N/m: doubling it moves the feature by the same amount at every load
    K = np.repeat(np.array([[10.0], [20.0], [40.0], [80.0], [160.0]]), 3, axis=1)
    L = np.full((5, 3), 0.04) + np.arange(5)[:, None] * 1e-3
    feats = GraspFeatures(n_tactile_components=2).fit(K, L, _tactile(5))
    k = feats.transform(K, L, _tactile(5))[:, 0]
    np.testing.assert_allclose(k, [-1.0, -0.5, 0.0, 0.5, 1.0])
    np.testing.assert_allclose(feats.stiffness_to_physical(np.zeros((1, 3))), [[40.0, 40.0, 40.0]])
    with pytest.raises(InputError, match="positive stiffnesses"):
        feats.transform(np.zeros((1, 3)), L[:1], _tactile(1))


@pytest.mark.parametrize("call", [
    lambda: TactilePCA(8).fit(np.zeros((5, 57))),                # fewer samples than components
    lambda: TactilePCA(0).fit(np.zeros((20, 57))),
    lambda: TactilePCA(2).transform(np.zeros((3, 4))),           # not fitted
    lambda: TactilePCA(2).fit(np.random.default_rng(0).normal(size=(9, 4))).transform(np.zeros((3, 5))),
    lambda: MinMaxNormaliser().transform(np.zeros((2, 2))),      # not fitted
    lambda: MinMaxNormaliser.from_parameters([0.0, 1.0], [1.0, 0.0]),
    lambda: GraspFeatures().fit(np.ones((20, 3)), np.zeros((20, 3)), np.zeros((20, 56))),
    lambda: GraspFeatures().fit(np.ones((20, 3)), np.zeros((19, 3)), np.zeros((20, 57))),
    lambda: GraspFeatures().fit(-np.ones((20, 3)), np.zeros((20, 3)), np.zeros((20, 57))),
    lambda: GraspFeatures.from_arrays({}),
    lambda: TactilePCA(2).fit(np.random.default_rng(0).normal(size=(9, 4))).residual(np.zeros((3, 4)), 3),
    lambda: GraspFeatures(tactile_residual="yes").fit(np.ones((20, 3)), np.zeros((20, 3)), np.zeros((20, 57))),
])
def test_bad_inputs_raise(call):
    with pytest.raises(InputError):
        call()
