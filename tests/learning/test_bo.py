"""Tests of learning.bo: ask/tell, determinism, resume, shrink, history."""

from __future__ import annotations

import json

import numpy as np
import pytest

from graspchain.errors import InputError
from grasping.pour.domain import hey5_domain
from learning.bo import PRE_ISSUE23, BayesianOptimizer, DiscreteDomain, maximin_design, run_two_stage, sobol_design

DOMAIN = DiscreteDomain.from_ranges([(1.6, 3.6, 0.1), (1.6, 3.0, 0.1), (-0.015, 0.015, 0.005)])


def penalty(x):
    """Toy penalty shaped like the seed's: +100 far away, down to -300 in a success region."""
    x = np.asarray(x, dtype=float)
    r2 = ((x[0] - 2.9) / 0.5) ** 2 + ((x[1] - 2.2) / 0.4) ** 2 + (x[2] / 0.012) ** 2
    return float(100.0 - 400.0 * np.exp(-r2))


def _run(opt, n):
    for _ in range(n):
        x = opt.ask()
        opt.tell(x, penalty(x))
    return opt


def test_initial_points_are_random_domain_points_and_seeded():
    a = BayesianOptimizer(DOMAIN, random_state=1, initial_design="random")
    b = BayesianOptimizer(DOMAIN, random_state=1, initial_design="random")
    c = BayesianOptimizer(DOMAIN, random_state=2, initial_design="random")
    pa, pc = [], []
    for _ in range(5):
        xa, xb, xc = a.ask(), b.ask(), c.ask()
        np.testing.assert_array_equal(xa, xb)
        assert DOMAIN.contains(xa) and a.last_ask["how"] == "random"
        np.testing.assert_array_equal(a.ask(), xa)          # ask does not change the state
        a.tell(xa, penalty(xa))
        b.tell(xb, penalty(xb))
        c.tell(xc, penalty(xc))
        pa.append(xa)
        pc.append(xc)
    assert not np.array_equal(np.array(pa), np.array(pc))
    assert len({tuple(p) for p in pa}) == 5


def test_same_seed_same_suggestions():
    a = _run(BayesianOptimizer(DOMAIN, random_state=0, n_restarts=1), 9)
    b = _run(BayesianOptimizer(DOMAIN, random_state=0, n_restarts=1), 9)
    np.testing.assert_array_equal(a.X, b.X)
    assert a.last_ask["how"] == "ei"
    np.testing.assert_array_equal(a.ask(), b.ask())


def test_resume_from_history_gives_same_next_suggestion():
    opt = _run(BayesianOptimizer(DOMAIN, random_state=3, n_restarts=1, min_lengthscale=0.2), 8)
    assert np.all(opt.fit().lengthscale_ >= 0.2 - 1e-12)
    expected = opt.ask()
    records = json.loads(json.dumps(opt.history_records()))   # through JSON, as in a JSONL log
    again = BayesianOptimizer.from_history(records)
    np.testing.assert_array_equal(again.ask(), expected)
    state = json.loads(json.dumps(opt.serialize()))
    np.testing.assert_array_equal(BayesianOptimizer.from_history(state).ask(), expected)
    assert again.config() == opt.config()


def test_two_stage_schedule_resumes_identically():
    log = []
    full = run_two_stage(penalty, BayesianOptimizer(DOMAIN, random_state=0, n_restarts=1),
                         n_stage1=6, n_stage2=3, threshold=-100.0, callback=log.append)
    assert log[0]["event"] == "config"
    trials = [r for r in log if r["event"] == "trial"]
    assert [r["stage"] for r in trials] == ["initial"] * 5 + ["stage1"] * 6 + ["stage2"] * 3
    shrinks = [r for r in log if r["event"] == "shrink"]
    assert len(shrinks) == 1 and log.index(shrinks[0]) == 12       # after the 5 + 6 trials
    assert full.domain.size < DOMAIN.size
    # killed after 7 trials: resume from the (x, y) pairs
    pairs = [(r["x"], r["y"]) for r in trials[:7]]
    resumed_log = []
    resumed = run_two_stage(penalty, BayesianOptimizer(DOMAIN, random_state=0, n_restarts=1),
                            n_stage1=6, n_stage2=3, threshold=-100.0, history=pairs,
                            callback=resumed_log.append)
    np.testing.assert_array_equal(resumed.X, full.X)
    assert [r for r in resumed_log if r["event"] == "trial"] == trials[7:]
    # killed after the shrink: resume from the full JSONL log of 12 trials
    partial = BayesianOptimizer.from_history(log[:13] + trials[11:12])
    assert partial.domain.size == full.domain.size
    np.testing.assert_array_equal(partial.ask(), full.X[12])


def test_shrink_to_smallest_box_of_predicted_good_points():
    opt = _run(BayesianOptimizer(DOMAIN, random_state=0, n_restarts=1), 14)
    before = opt.domain
    mean = opt.posterior().mean()
    good = before.points()[mean <= -100.0]
    assert good.shape[0] > 0
    new = opt.shrink_to(-100.0)
    assert opt.domain is new
    np.testing.assert_allclose(new.lower, good.min(axis=0))
    np.testing.assert_allclose(new.upper, good.max(axis=0))
    assert opt.n_observations == 14                        # all observations kept
    outside = [x for x in opt.X if not new.contains(x)]
    assert outside, "toy run should have observations outside the shrunk box"
    with pytest.raises(InputError, match="not a point of the current domain"):
        opt.tell(outside[0], 0.0)
    assert new.contains(opt.ask())
    assert opt.events[-1]["event"] == "shrink"


def test_shrink_with_no_qualifying_point():
    opt = _run(BayesianOptimizer(DOMAIN, random_state=0, n_restarts=1), 5)
    assert opt.shrink_to(-1e6) is opt.domain
    assert opt.domain.size == DOMAIN.size
    with pytest.raises(InputError, match="no domain point"):
        opt.shrink_to(-1e6, on_empty="raise")


def test_prior_mean_first_ask_is_prior_minimum():
    def prior(X):
        return (X[:, 0] - 2.0) ** 2 + (X[:, 1] - 2.5) ** 2 + X[:, 2] ** 2

    opt = BayesianOptimizer(DOMAIN, prior_mean=prior)
    assert opt.n_initial == 0
    np.testing.assert_allclose(opt.ask(), [2.0, 2.5, 0.0], atol=1e-12)
    assert opt.last_ask["how"] == "prior-minimum"
    opt.tell(opt.ask(), 1.0)
    opt.ask()
    assert opt.last_ask["how"] == "ei"
    with pytest.raises(InputError, match="prior mean"):
        BayesianOptimizer.from_history(opt.history_records())
    again = BayesianOptimizer.from_history(opt.history_records(), prior_mean=prior)
    np.testing.assert_array_equal(again.ask(), opt.ask())


def test_predict_and_best_observed():
    opt = BayesianOptimizer(DOMAIN, random_state=0, n_restarts=1)
    with pytest.raises(InputError, match="no observations"):
        opt.best_observed()
    with pytest.raises(InputError, match="no observations"):
        opt.predict(DOMAIN.points(0, 2))
    _run(opt, 6)
    x, y = opt.best_observed()
    assert y == opt.y.min() and DOMAIN.contains(x)
    mean, std = opt.predict(DOMAIN.points(0, 4))
    assert mean.shape == (4,) and std.shape == (4,) and np.all(std >= 0)


@pytest.mark.parametrize("kwargs, match", [
    ({"acquisition": "foo"}, "acquisition"), ({"kernel": "linear"}, "kernel"),
    ({"n_initial": -1}, "n_initial"), ({"random_state": 1.5}, "random_state"),
    ({"xi": -0.1}, "xi"), ({"kappa": "big"}, "kappa"), ({"noise": -1.0}, "noise"),
    ({"prior_mean": 3}, "prior_mean"), ({"n_jobs": 0}, "n_jobs"),
    ({"hyperprior": "yes"}, "hyperprior"), ({"exclude_observed": 1}, "exclude_observed"),
])
def test_bad_config_raises(kwargs, match):
    with pytest.raises(InputError, match=match):
        BayesianOptimizer(DOMAIN, **kwargs)


def test_bad_tell_raises():
    opt = BayesianOptimizer(DOMAIN)
    with pytest.raises(InputError, match="3 finite numbers"):
        opt.tell([1.6, 1.6], 0.0)
    with pytest.raises(InputError, match="not a point"):
        opt.tell([1.65, 1.6, 0.0], 0.0)
    with pytest.raises(InputError, match="finite objective"):
        opt.tell([1.6, 1.6, 0.0], float("nan"))
    with pytest.raises(InputError, match="DiscreteDomain"):
        BayesianOptimizer([[0.0, 1.0]])
    with pytest.raises(InputError, match="config"):
        BayesianOptimizer.from_history([{"event": "trial"}])


def test_ask_on_the_full_table1_grid():
    d = hey5_domain()
    opt = BayesianOptimizer(d, random_state=0, n_restarts=1)
    for _ in range(6):
        x = opt.ask()
        opt.tell(x, 100.0 - 50.0 * x[0] + 10.0 * x[2] + 2000.0 * x[3])
    x = opt.ask()
    assert opt.last_ask["how"] == "ei" and d.contains(x)


def test_maximin_design_starts_at_the_centre_and_fills_the_domain():
    d = hey5_domain()
    idx = maximin_design(d, 5, random_state=3)
    pts = np.array([d.point(i) for i in idx])
    assert len(set(idx.tolist())) == 5
    np.testing.assert_allclose(pts[0], [3.8, 4.1, 5.3, 0.0], atol=1e-9)
    u = (pts - d.lower) / (d.upper - d.lower)
    dist = np.sqrt(((u[:, None] - u[None]) ** 2).sum(-1))[np.triu_indices(5, 1)]
    rand = np.array([d.point(i) for i in np.random.default_rng(3).choice(d.size, 5, replace=False)])
    ur = (rand - d.lower) / (d.upper - d.lower)
    dist_r = np.sqrt(((ur[:, None] - ur[None]) ** 2).sum(-1))[np.triu_indices(5, 1)]
    assert dist.min() > 0.5 and dist.min() > dist_r.min()
    # one stratum per axis for the Latin hypercube part
    for k in range(3):
        assert len(set(np.floor(u[1:, k] * 4 - 1e-9).astype(int).tolist())) == 4
    np.testing.assert_array_equal(idx, maximin_design(d, 5, random_state=3))
    opt = BayesianOptimizer(d, initial_design="maximin", random_state=3)
    np.testing.assert_allclose(opt.ask(), pts[0])
    assert opt.config()["initial_design"] == "maximin"
    with pytest.raises(InputError):
        BayesianOptimizer(d, initial_design="lhs")


SMALL = DiscreteDomain.from_ranges([(0.0, 0.4, 0.1), (0.0, 0.3, 0.1), (0.0, 0.2, 0.1)])   # 60 points


def test_exclude_observed_never_asks_an_observed_point_while_unobserved_remain():
    """Noisy objective whose best region is a single point: with ``exclude_observed`` every ask
    is a new point until all 60 are observed; then asks may repeat (still domain points)."""
    rng = np.random.default_rng(0)

    def noisy(x):
        return float(100.0 - 400.0 * np.exp(-np.sum((np.asarray(x) - 0.2) ** 2) / 0.01) + 30 * rng.standard_normal())

    opt = BayesianOptimizer(SMALL, random_state=0, n_restarts=0, exclude_observed=True)
    seen = set()
    for _ in range(SMALL.size):
        i = opt.ask_index()
        assert i not in seen
        seen.add(i)
        opt.tell(SMALL.point(i), noisy(SMALL.point(i)))
    assert SMALL.contains(opt.ask())
    legacy = BayesianOptimizer(SMALL, random_state=0, n_restarts=0, exclude_observed=False)
    for x, y in zip(opt.X[:30], opt.y[:30]):
        legacy.tell(x, y)
    assert legacy.config()["exclude_observed"] is False


def test_history_without_the_issue23_keys_replays_the_old_settings():
    """A version-1 history written before ``hyperprior``/``exclude_observed`` existed (its config
    lacks them) is rebuilt with the settings it was made with, not with today's defaults."""
    opt = _run(BayesianOptimizer(DOMAIN, random_state=2, n_restarts=1, hyperprior=True, exclude_observed=False), 7)
    records = opt.history_records()
    for key in ("hyperprior", "exclude_observed"):
        del records[0]["config"][key]
    again = BayesianOptimizer.from_history(records)
    assert again.hyperprior is True and again.exclude_observed is False
    np.testing.assert_array_equal(again.ask(), opt.ask())


def test_issue23_defaults():
    """The defaults chosen on the synthetic landscapes (docs/bo.md, issue 23): Sobol initial
    points, Sobol exploration while every observation is equal, EI that skips observed points;
    PRE_ISSUE23 gives back the old optimiser exactly."""
    opt = BayesianOptimizer(DOMAIN, random_state=4, n_restarts=1)
    assert {k: v for k, v in opt.config().items() if k in PRE_ISSUE23} == dict(
        PRE_ISSUE23, n_restarts=1, initial_design="sobol", exclude_observed=True, explore_while_flat=True)
    sobol = sobol_design(DOMAIN, 8, random_state=4)
    hows, asked = [], []
    for k in range(8):                               # all failures: the Sobol sequence goes on
        i = opt.ask_index()
        hows.append(opt.last_ask["how"])
        asked.append(i)
        opt.tell(DOMAIN.point(i), 100.0)
    assert hows == ["sobol"] * 5 + ["flat-sobol"] * 3 and asked == sobol.tolist()
    opt.tell(opt.ask(), -100.0)                      # one lift: EI from now on
    for _ in range(6):
        x = opt.ask()
        assert opt.last_ask["how"] == "ei" and not any(np.array_equal(x, seen) for seen in opt.X)
        opt.tell(x, penalty(x))
    old = BayesianOptimizer(DOMAIN, random_state=4, n_restarts=1, **{k: v for k, v in PRE_ISSUE23.items()
                                                                     if k != "n_restarts"})
    ref = np.random.default_rng(4).choice(DOMAIN.size, size=5, replace=False)
    assert old.ask_index() == int(ref[0]) and old.last_ask["how"] == "random"
