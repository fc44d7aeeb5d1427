"""The shared ask/tell convention: Observation records, tell's checks, the objective's direction."""

import json

import numpy as np
import pytest

from graspchain.errors import InputError
from learning.bo import BayesianOptimizer
from learning.domain import DiscreteDomain
from learning.optimizer import MAXIMIZE, MINIMIZE, Observation, best_index, observation
from learning.safeopt import SafeBayesianOptimizer

DOMAIN = DiscreteDomain.from_ranges([(0.0, 1.0, 0.25), (0.0, 0.5, 0.1)])


def test_observation_snaps_checks_and_is_the_history_trial_record():
    obs = observation(DOMAIN, 3, [0.25 + 1e-12, 0.3], np.float64(-2.5), "t")
    assert isinstance(obs, Observation) and obs.index == 3 and obs.y == -2.5
    np.testing.assert_array_equal(obs.x, [0.25, 0.3])
    assert not obs.x.flags.writeable
    assert json.dumps(obs.to_json()) == '{"event": "trial", "trial": 3, "x": [0.25, 0.3], "y": -2.5}'
    with pytest.raises(InputError, match="t: expected x to be 2 finite numbers"):
        observation(DOMAIN, 0, [0.25], 1.0, "t")
    with pytest.raises(InputError, match="2 finite numbers"):
        observation(DOMAIN, 0, ["a", "b"], 1.0, "t")
    with pytest.raises(InputError, match="not a point"):
        observation(DOMAIN, 0, [0.3, 0.3], 1.0, "t")
    for bad in (float("inf"), "high", None):
        with pytest.raises(InputError, match="finite objective value"):
            observation(DOMAIN, 0, [0.25, 0.3], bad, "t")


def test_best_index_follows_the_direction_earliest_on_ties():
    values = [3.0, 1.0, 5.0, 1.0, 5.0]
    assert best_index(values, MINIMIZE) == 1
    assert best_index(values, MAXIMIZE) == 2
    with pytest.raises(InputError, match="direction"):
        best_index(values, "max")


def test_both_optimisers_share_ask_tell_and_state_their_direction():
    bo = BayesianOptimizer(DOMAIN, n_restarts=0)
    safe = SafeBayesianOptimizer(DOMAIN, 0.0, [[0.5, 0.2]], lengthscale=0.3)
    assert (bo.direction, safe.direction) == (MINIMIZE, MAXIMIZE)
    for opt in (bo, safe):
        for i, y in enumerate((1.0, 2.0)):
            x = opt.ask()
            assert x.shape == (DOMAIN.ndim,) and DOMAIN.contains(x)
            obs = opt.tell(x, y)
            assert isinstance(obs, Observation) and obs.index == i and obs.y == y
            np.testing.assert_array_equal(obs.x, x)
    assert bo.best_observed()[1] == 1.0 and safe.best_observed()[1] == 2.0
    record = bo.tell(bo.ask(), 0.5).to_json()
    assert bo.events[-1] == record and record["trial"] == 2
    for opt in (bo, safe):
        with pytest.raises(InputError, match="finite objective value"):
            opt.tell(opt.ask(), float("nan"))
