"""SheetStandUp-v0: passes check_env; a seeded episode replays image for image; close + lift
stands the sheet (+1), motions that never stand it truncate at the command limit."""

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402

import graspchain.envs  # noqa: E402,F401
from graspchain.errors import InputError  # noqa: E402
from grasping.envs.sheet import SheetStandUpEnv  # noqa: E402


def test_check_env():
    check_env(gymnasium.make("graspchain/SheetStandUp-v0").unwrapped, skip_render_check=True)


def test_a_seeded_episode_replays_and_close_then_lift_stands_the_sheet():
    env = SheetStandUpEnv()
    runs = []
    for _ in range(2):
        images = [env.reset(seed=1)[0]]
        rewards = []
        for motion, amount in (("close", 0.02), ("up", 0.06)):
            image, reward, terminated, truncated, info = env.step(env.action(motion, amount))
            images.append(image)
            rewards.append(reward)
        runs.append((images, rewards, terminated, truncated, info))
    (a, ra, terminated, truncated, info), (b, rb, *_) = runs
    assert all(np.array_equal(x, y) for x, y in zip(a, b)) and ra == rb
    assert ra == [0.0, 1.0] and terminated and not truncated
    assert 65 <= info["diagnostics"]["tilt_deg"] <= 115 and info["diagnostics"]["held"]
    assert a[0].shape == (192, 256) and a[0].dtype == np.uint8 and not np.array_equal(a[0], a[2])
    assert not np.array_equal(env.reset(seed=2)[0], a[0])


def test_the_episode_is_truncated_at_the_command_limit():
    env = SheetStandUpEnv(max_commands=2)
    env.reset(seed=0)
    steps = [env.step(env.action("open", 0.002)) for _ in range(2)]
    assert [s[1:4] for s in steps] == [(0.0, False, False), (0.0, False, True)]
    with pytest.raises(InputError, match="call reset"):
        env.step(0)


def test_actions_are_motion_amount_pairs():
    env = SheetStandUpEnv(amounts_m=(0.01, 0.03))
    assert env.action_space.n == 8 and env.action("up", 0.03) == 3 and env.action("open", 0.01) == 6
    with pytest.raises(InputError):
        env.action("twist", 0.01)
    with pytest.raises(InputError):
        env.action("up", 0.02)
    with pytest.raises(InputError, match="sheet"):
        SheetStandUpEnv("paper-cup")
