"""Pour-v0: passes check_env in both observation modes; a seeded episode is run_episode's episode;
the observation carries the camera frame or the perceived geometry only."""

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402

import graspchain.envs  # noqa: E402,F401
from graspchain.errors import InputError  # noqa: E402
from grasping.envs.pour import PourEnv  # noqa: E402
from grasping.pour.episodes import Episode, placement, render_view, run_episode  # noqa: E402
from sim.objects.squeezable import squeezable  # noqa: E402

THETA = (3.0, 3.0, 3.0, 0.0)
NOT_NORMALISED = "ignore:.*normalized space"  # check_env's advice for Box actions: ours are Table 1's units


@pytest.mark.filterwarnings(NOT_NORMALISED)
@pytest.mark.parametrize("observation", ["geometry", pytest.param("rgbd", marks=pytest.mark.slow)])
def test_check_env(observation):
    check_env(gymnasium.make("graspchain/Pour-v0", observation=observation).unwrapped, skip_render_check=True)


def test_a_seeded_episode_is_run_episodes_episode():
    env = gymnasium.make("graspchain/Pour-v0", bottle="bottle-b", position_xy=(0.05, 0.0), observation="geometry")
    obs, info = env.reset(seed=7)
    _, reward, terminated, truncated, info = env.step(np.array(THETA))
    rec = run_episode(Episode("bottle-b", (0.05, 0.0), seed=7, theta=THETA))
    assert terminated and not truncated
    assert reward == -rec["penalty"] and info["stage"] == rec["stage"] and info["failure"] == rec["failure"]
    p = rec["perceived"]
    assert obs.tolist() == [p["grasp_radius_m"], p["grasp_height_m"], *p["position_m"]]
    assert info["diagnostics"]["true_xy"] == pytest.approx(rec["true_xy"], abs=1e-6)
    assert "wall_time_s" not in info["diagnostics"]


def test_rgbd_observation_is_the_camera_frame_only():
    env = PourEnv(observation="rgbd")
    obs, info = env.reset(seed=2)
    assert set(obs) == {"rgb", "depth", "K", "extrinsics"} and env.observation_space.contains(obs)
    view = render_view(squeezable("bottle-a"), placement((0.0, 0.0), 2), 2, aim_xy=(0.0, 0.0))
    assert np.array_equal(obs["rgb"], view.rgb) and np.array_equal(obs["depth"], view.depth)
    assert np.array_equal(obs["extrinsics"], np.hstack([view.R, view.t[:, None]]))
    assert (obs["depth"] > 0).mean() > 0.5  # a real frame, not a placeholder
    assert info["perceived"]["grasp_radius_m"] > 0.01


def test_actions_outside_table_1_and_steps_out_of_turn_are_refused():
    env = PourEnv(observation="geometry")
    with pytest.raises(InputError, match="call reset"):
        env.step(np.array(THETA))
    env.reset(seed=0)
    with pytest.raises(InputError, match="action"):
        env.step(np.array([1.0, 3.0, 3.0, 0.0]))  # thumb below Table 1's 1.6 rad
    with pytest.raises(Exception, match="observation"):
        PourEnv(observation="depth")
