"""Tests of learning.global_model: pooled GP on (theta, radius), best_for, save/load."""

from __future__ import annotations

import json

import numpy as np
import pytest

from graspchain.errors import InputError, ModelFileError
from learning.bo import BayesianOptimizer
from learning.domain import DiscreteDomain
from learning.global_model import GlobalModel

THETA = DiscreteDomain.from_ranges([(1.6, 3.0, 0.2), (1.6, 3.0, 0.2), (1.6, 3.6, 0.25), (-0.015, 0.015, 0.015)])
RADII = (0.030, 0.033, 0.036)


def penalty(theta, radius):
    """Toy: the best thumb/mrl closure grows with the bottle radius."""
    c = 2.0 + 20.0 * (radius - 0.03)
    r2 = ((theta[:, 0] - c) / 0.5) ** 2 + ((theta[:, 2] - c - 0.5) / 0.6) ** 2 + (theta[:, 1] - 2.4) ** 2
    return 100.0 - 400.0 * np.exp(-r2) + 1000.0 * theta[:, 3] ** 2


def _runs(n=20, seed=0):
    rng = np.random.default_rng(seed)
    runs = []
    for r in RADII:
        X = THETA.points()[rng.choice(THETA.size, n, replace=False)]
        runs.append((X, penalty(X, r), r))
    return runs


@pytest.fixture(scope="module")
def model():
    return GlobalModel(THETA, n_restarts=1).fit_runs(_runs())


def test_fit_shapes_and_pooled_data(model):
    assert model.gp_.X_train_.shape == (60, 5)
    np.testing.assert_allclose(model.radii_, RADII)
    mean, std = model.predict(THETA.points(0, 7), 0.031)
    assert mean.shape == (7,) and std.shape == (7,) and np.all(std >= 0)


def test_best_for_is_exact_minimum_over_grid(model):
    theta, value, std = model.best_for(0.034)
    assert theta.shape == (4,) and THETA.contains(theta)
    mean, sd = model.predict(THETA.points(), 0.034)
    i = int(np.argmin(mean))
    np.testing.assert_allclose(theta, THETA.point(i))
    assert value == pytest.approx(mean[i], rel=1e-9)
    assert std == pytest.approx(sd[i], rel=1e-7)
    np.testing.assert_allclose(model.mean_on_domain(0.034), mean, rtol=1e-9, atol=1e-8)


def test_robust_choice_minimises_mean_plus_kappa_std(model):
    mean, sd = model.predict(THETA.points(), 0.034)
    theta, value, std = model.best_for(0.034, kappa=1.0, candidates=THETA.size)
    i = int(np.argmin(mean + sd))
    np.testing.assert_allclose(theta, THETA.point(i))
    assert value == pytest.approx(mean[i], rel=1e-9) and std == pytest.approx(sd[i], rel=1e-6)
    few = model.best_for(0.034, kappa=1.0, candidates=5)
    assert few[1] <= np.sort(mean)[4] + 1e-9
    with pytest.raises(InputError):
        model.best_for(0.034, kappa=-1)


def test_save_load_round_trip(model, tmp_path):
    path = model.save(tmp_path / "global")
    assert path.suffix == ".npz"
    with np.load(path, allow_pickle=False) as npz:
        assert set(npz.files) >= {"X", "y", "lengthscale", "signal_variance", "noise_variance",
                                  "lower", "upper", "axis_0", "axis_3"}
    meta = json.loads(path.with_suffix(".json").read_text())["meta"]
    assert meta["kernel"] == "matern52" and meta["radii"] == list(RADII) and len(meta["data_hash"]) == 64
    loaded = GlobalModel.load(path)
    Xq = THETA.points(100, 160)
    for r in (0.029, 0.034):
        a, b = model.predict(Xq, r), loaded.predict(Xq, r)
        np.testing.assert_array_equal(a[0], b[0])
        np.testing.assert_array_equal(a[1], b[1])
    t1, v1, s1 = model.best_for(0.032)
    t2, v2, s2 = loaded.best_for(0.032)
    np.testing.assert_array_equal(t1, t2)
    assert (v1, s1) == (v2, s2)


def test_corrupt_file_raises_model_file_error(model, tmp_path):
    path = model.save(tmp_path / "global")
    data = bytearray(path.read_bytes())
    data[-10] ^= 0xFF
    path.write_bytes(bytes(data))
    with pytest.raises(ModelFileError, match="sha256"):
        GlobalModel.load(path)
    with pytest.raises(ModelFileError, match="not found"):
        GlobalModel.load(tmp_path / "missing")


def test_prior_for_drives_transfer(model):
    prior = model.prior_for(0.033)
    np.testing.assert_allclose(prior.on_domain(THETA), model.predict(THETA.points(), 0.033)[0],
                               rtol=1e-9, atol=1e-8)
    opt = BayesianOptimizer(THETA, prior_mean=prior)
    np.testing.assert_allclose(opt.ask(), model.best_for(0.033)[0])


def test_bad_inputs(model):
    with pytest.raises(InputError, match="not fitted"):
        GlobalModel(THETA).best_for(0.03)
    with pytest.raises(InputError, match="radius"):
        model.best_for(-0.01)
    with pytest.raises(InputError, match="4 columns"):
        model.predict(np.zeros((3, 5)), 0.03)
    with pytest.raises(InputError, match="penalty and radius"):
        GlobalModel(THETA).fit(THETA.points(0, 3), np.zeros(3), np.ones(2))
    with pytest.raises(InputError, match="at least one run"):
        GlobalModel(THETA).fit_runs([])
