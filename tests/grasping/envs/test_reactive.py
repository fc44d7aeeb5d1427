"""ReactiveGrasp-v0: passes check_env; driven by the reactive controller it is run_trial's trial
(same outcome, same controller log); a held object earns the bonus, a dropped one the penalty."""

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402

import graspchain.envs  # noqa: E402,F401
from graspchain.errors import InputError  # noqa: E402
from grasping.envs.reactive import ReactiveGraspEnv  # noqa: E402
from grasping.reactive.controller import ReactiveController  # noqa: E402
from grasping.reactive.tuning import load_gains, run_cycle, trained_path  # noqa: E402


def _drive(env, seed, policy):
    """Run one episode; ``policy(obs, info) -> action``. Returns (return, steps, last info)."""
    obs, info = env.reset(seed=seed)
    total, steps = 0.0, 0
    while True:
        obs, reward, terminated, truncated, info = env.step(policy(obs, info))
        total, steps = total + reward, steps + 1
        assert not truncated
        if terminated:
            return total, steps, info


@pytest.mark.filterwarnings("ignore:.*normalized space")
def test_check_env():
    check_env(gymnasium.make("graspchain/ReactiveGrasp-v0", route="shake").unwrapped, skip_render_check=True)


def test_the_reactive_controller_through_the_env_is_run_trials_trial():
    gains = load_gains(trained_path("water-bottle"))
    record, expected, result = run_cycle("water-bottle", "shake", gains, seed=5)
    env = ReactiveGraspEnv("water-bottle", route="shake")
    ctrl = ReactiveController(gains)

    def policy(obs, info):
        if "plan_force_n" in info:
            ctrl.reset(info["width_m"], info["plan_force_n"])
        return np.array(ctrl.step(info["t"], info["wrenches"], obs[3]))

    total, steps, info = _drive(env, 5, policy)
    assert steps == len(result.trace["t"])
    assert info["outcome"] == record["outcome"] == "success"
    assert info["diagnostics"] == {k: v for k, v in record.items() if k not in ("wall_s", "J", "gains")}
    assert ctrl.log["u"] == expected.log["u"] and ctrl.cost() == expected.cost()
    assert 0.0 < total < env.success_reward  # the bonus less the cost J over the route


def test_letting_go_at_the_lift_drops_the_object_and_costs_the_penalty():
    env = ReactiveGraspEnv("water-bottle", route="shake")
    lift_s = env.route.phase_start("lift")
    grip = env.object_spec.grasp_width_m - 0.008

    def policy(obs, info):
        return np.array([grip if info["t"] < lift_s else 0.11, 40.0])

    total, _, info = _drive(env, 1, policy)
    assert info["outcome"] == "dropped"
    assert total < env.failure_reward  # the penalty and the cost of the samples with the object gone


def test_steps_out_of_turn_and_bad_commands_are_refused():
    env = ReactiveGraspEnv(route="shake")
    with pytest.raises(InputError, match="call reset"):
        env.step(np.array([0.05, 20.0]))
    env.reset(seed=0)
    with pytest.raises(InputError, match="action"):
        env.step(np.array([0.05, 80.0]))  # above the gripper's 40 N
    env.close()
    env.close()
