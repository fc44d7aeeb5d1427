"""SeededEnv: a seeded reset runs that seed's episode, unseeded resets replay from the last seed,
options and actions outside the space are refused."""

import numpy as np
import pytest

pytest.importorskip("gymnasium")

from gymnasium import spaces  # noqa: E402

from graspchain.errors import InputError  # noqa: E402
from grasping.envs.base import SeededEnv  # noqa: E402


class Echo(SeededEnv):
    def __init__(self, action_space):
        self.action_space = action_space
        self.observation_space = spaces.Discrete(2**31 - 1)

    def reset(self, *, seed=None, options=None):
        return self._begin(seed, options), {}


def test_seeded_reset_is_that_seed_and_unseeded_resets_replay():
    env = Echo(spaces.Discrete(3))
    assert env.reset(seed=7)[0] == 7
    first = [env.reset()[0] for _ in range(3)]
    assert env.reset(seed=7)[0] == 7
    assert [env.reset()[0] for _ in range(3)] == first
    assert len(set(first)) == 3 and env.reset(seed=8)[0] == 8
    env.reset(seed=8)
    assert env.reset()[0] != first[0]


def test_reset_options_are_refused():
    env = Echo(spaces.Discrete(3))
    env.reset(options={})
    with pytest.raises(InputError, match="reset options"):
        env.reset(options={"bottle": "bottle-b"})


def test_actions_are_checked_against_the_space():
    box = Echo(spaces.Box(np.zeros(2), np.ones(2), dtype=np.float64))
    assert box._checked([0.5, 1.0]).dtype == np.float64
    for bad in ([0.5, 1.5], [0.5], [0.1, 0.2, 0.3]):
        with pytest.raises(InputError, match="action"):
            box._checked(bad)
    discrete = Echo(spaces.Discrete(3))
    assert discrete._checked(np.int64(2)) == 2
    with pytest.raises(InputError):
        discrete._checked(3)
