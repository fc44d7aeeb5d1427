"""GRNN (eq. 3 of the seed), epsilon selection, model files."""

import json

import numpy as np
import pytest

from graspchain.errors import InputError, ModelFileError
from learning.grnn import GRNN, select_epsilon


def eq3(X, y, x, eps):
    """Eq. (3) computed directly, one query at a time."""
    k = np.array([np.exp(-np.sum((x - xi) ** 2) / (2 * eps ** 2)) for xi in X])
    return np.sum(y * k) / np.sum(k)


def test_matches_eq3_directly():
    rng = np.random.default_rng(0)
    X = rng.normal(size=(30, 5))
    y = rng.normal(size=30)
    Q = rng.normal(size=(7, 5))
    for eps in (0.3, 1.0, 2.5):
        pred = GRNN(eps).fit(X, y).predict(Q)
        expected = np.array([eq3(X, y, q, eps) for q in Q])
        np.testing.assert_allclose(pred, expected, rtol=1e-10, atol=1e-12)


def test_multi_output_and_weights_sum_to_one():
    rng = np.random.default_rng(1)
    X, Y = rng.normal(size=(12, 3)), rng.normal(size=(12, 2))
    model = GRNN(0.8).fit(X, Y)
    Q = rng.normal(size=(4, 3))
    assert model.predict(Q).shape == (4, 2)
    np.testing.assert_allclose(model.weights(Q).sum(axis=1), 1.0)
    for j in range(2):
        np.testing.assert_allclose(model.predict(Q)[:, j], [eq3(X, Y[:, j], q, 0.8) for q in Q], rtol=1e-10)


def test_far_query_is_stable_and_tends_to_nearest_neighbour():
    X = np.array([[0.0], [1.0], [10.0]])
    y = np.array([1.0, 2.0, 3.0])
    model = GRNN(0.01).fit(X, y)
    # direct eq. (3) underflows to 0/0 here; the log-sum-exp form gives the limit
    pred = model.predict(np.array([[100.0], [0.4]]))
    np.testing.assert_allclose(pred, [3.0, 1.0])
    assert np.all(np.isfinite(pred))


def test_training_points_reproduced_with_small_epsilon():
    rng = np.random.default_rng(2)
    X = rng.uniform(size=(20, 2)) * 10
    y = rng.normal(size=20)
    np.testing.assert_allclose(GRNN(1e-3).fit(X, y).predict(X), y)


def test_sklearn_contract_and_input_checks():
    model = GRNN(epsilon=0.5)
    assert model.get_params() == {"epsilon": 0.5}
    assert model.set_params(epsilon=0.2).epsilon == 0.2
    with pytest.raises(InputError, match="fit"):
        model.predict(np.zeros((1, 2)))
    model.fit(np.zeros((3, 2)), np.arange(3.0))
    with pytest.raises(InputError, match="2 columns"):
        model.predict(np.zeros((1, 3)))
    with pytest.raises(InputError, match="match X"):
        GRNN().fit(np.zeros((3, 2)), np.zeros(4))
    with pytest.raises(InputError, match="epsilon"):
        GRNN(epsilon=0).fit(np.zeros((3, 2)), np.zeros(3))
    with pytest.raises(InputError, match="NaN"):
        GRNN().fit(np.array([[np.nan, 0.0]]), np.zeros(1))


def test_select_epsilon_picks_a_sensible_width():
    rng = np.random.default_rng(3)
    X = rng.uniform(0, 2 * np.pi, size=(120, 1))
    y = np.sin(2 * X[:, 0]) + 0.05 * rng.normal(size=120)
    grid = [0.003, 0.03, 0.1, 0.3, 1.0, 3.0]
    best, mse = select_epsilon(X, y, grid, n_folds=5, random_state=0)
    assert best in (0.03, 0.1, 0.3)
    assert mse.shape == (6,)
    assert mse[grid.index(best)] < mse[-1] and mse[grid.index(best)] <= mse[0]
    assert select_epsilon(X, y, grid, n_folds=5, random_state=0)[0] == best
    with pytest.raises(InputError, match="n_folds"):
        select_epsilon(X, y, grid, n_folds=1)


def test_save_load_round_trip(tmp_path):
    rng = np.random.default_rng(4)
    X, y = rng.normal(size=(15, 4)), rng.normal(size=15)
    model = GRNN(0.7).fit(X, y)
    path = model.save(tmp_path / "g")
    assert path.suffix == ".npz"
    loaded = GRNN.load(tmp_path / "g")
    Q = rng.normal(size=(5, 4))
    np.testing.assert_array_equal(loaded.predict(Q), model.predict(Q))
    assert loaded.epsilon == 0.7
    side = json.loads((tmp_path / "g.json").read_text())
    side["kind"] = "gmm"
    (tmp_path / "g.json").write_text(json.dumps(side))
    with pytest.raises(ModelFileError, match="kind"):
        GRNN.load(tmp_path / "g")
