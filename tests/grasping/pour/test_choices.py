"""Precomputed global-model choices: exact copies of the model's own decisions, used only for
the model file they were made from."""

from __future__ import annotations

import numpy as np
import pytest

import grasping.pour.policy as pour
from grasping.pour.choices import build, load, table_path
from learning.domain import DiscreteDomain
from learning.global_model import GlobalModel
from tests.perception.conftest import perceived_bottle


def _model(tmp_path, seed: int):
    rng = np.random.default_rng(seed)
    domain = DiscreteDomain([np.linspace(1.6, 6.1, 6), np.linspace(1.6, 6.7, 6), np.linspace(1.6, 9.1, 6),
                             np.array([-0.01, 0.0, 0.01])])
    theta = np.column_stack([rng.choice(a, 30) for a in domain.axes])
    radius = rng.choice([0.025, 0.03], 30)
    penalty = -300 + 40 * (theta[:, 0] - 4) ** 2 + 3000 * (radius - 0.027) + rng.normal(0, 5, 30)
    path = GlobalModel(domain, random_state=0).fit(theta, penalty, radius).save(tmp_path / "gm.npz")
    return path


def test_table_holds_the_models_own_choices_and_only_for_that_model(tmp_path):
    path = _model(tmp_path, 0)
    rep = build(path, 1.0, 0.0005, progress=False)
    table = load(path, 1.0, 0.0005)
    lo, hi = rep["radius_range_m"]
    assert rep["radii"] == len(table) and min(table) >= lo - 1e-9 and max(table) <= hi + 1e-9
    model = GlobalModel.load(path)
    for r in (0.025, 0.0275, 0.03):
        theta, mean, std = model.best_for(r, kappa=1.0)
        t, m, s = table[round(r, 6)]
        np.testing.assert_array_equal(t, theta)
        assert m == pytest.approx(mean) and s == pytest.approx(std)
    assert load(path, 0.0, 0.0005) is None and load(path, 1.0, 0.001) is None  # another policy
    _model(tmp_path, 1)  # the model file is replaced: its old table is stale
    assert load(path, 1.0, 0.0005) is None
    table_path(path).write_bytes(b"garbage")
    assert load(path, 1.0, 0.0005) is None


def test_grasp_block_uses_the_table(tmp_path, monkeypatch):
    path = _model(tmp_path, 2)
    build(path, pour.ROBUST_KAPPA, pour.RADIUS_QUANTUM_M, progress=False)
    expected = GlobalModel.load(path).best_for(0.0265, kappa=pour.ROBUST_KAPPA)
    monkeypatch.setattr(pour, "_CHOICES", {})
    monkeypatch.setattr(pour, "_TABLES", {})

    def no_grid_pass(self, *a, **k):
        raise AssertionError("the table should have answered")

    monkeypatch.setattr(GlobalModel, "best_for", no_grid_pass)
    block = pour.grasp_block(perceived_bottle(0.02651, 0.1), str(path))
    assert [block["thumb_rad"], block["index_rad"], block["mrl_rad"], block["height_offset_m"]] == list(expected[0])
