"""``graspchain/ReactiveGrasp-v0``: seed 000's pick-and-place trial, one step per F/T sample.

The trial of :func:`sim.tasks.pick_place.run_trial` (a filled object, the parallel gripper, a
route) runs step-wise (:func:`sim.tasks.pick_place.trial_steps`): at every fingertip-sensor
sample (70 Hz) the agent issues the command a :class:`~sim.tasks.pick_place.GripController`
would. The same commands give the same trial: driven by a
:class:`~grasping.reactive.controller.ReactiveController`, the outcome and every trace equal
``run_trial``'s. The episode ends with the route (about 30 s of ``train``: 2,100 steps).

Observation: (4,) float64 ``[F_t, F_z, tau_z, width_m]``, the controller's state (eqs.
3.1-3.2: N, N, N m; :func:`~grasping.reactive.controller.state_from_wrenches`) and the measured
gripper width (m), clipped to the space's bounds. ``info`` holds the sample's time ``t`` (s),
the route's ``phase`` and the raw ``wrenches`` (2, 6) of both pads (sensor readings, what a
:class:`~grasping.reactive.controller.ReactiveController` reads); after reset also the open
``width_m`` and the grasp plan's ``plan_force_n`` (the controller's ``reset`` arguments).

Action: (2,) float64 ``[width_m, force_n]``, the commanded width (0-0.11 m) and the force
setting (3-40 N) of the RG2-like gripper.

Reward: minus the per-sample term of eq. 3.4, ``(e^T Q e + R du^2 + rho) / N``, with ``N`` the
route's nominal sample count (duration x rate), so the return over an episode is ``-J`` over
the whole route: ``du`` is the change of the commanded width (mm); from the lift on, ``e = x -
x_ref`` with the reference following section 3.4 (:class:`~grasping.reactive.controller.
ReferenceUpdater`, initialised to the window mean at the lift) and ``rho`` the penalty while the
window's mean ``|F_z|`` says the object is gone; before the lift only ``du`` counts. The last
step adds ``success_reward`` when the physics judged the trial a success, else
``failure_reward`` (slipped, dropped or crushed; ``info["outcome"]``, with the trial's summary
in ``info["diagnostics"]``, measured from the simulator's ground truth).
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from graspchain.config import require
from graspchain.errors import InputError
from grasping.envs.base import SeededEnv
from grasping.reactive.controller import ReactiveConfig, ReferenceUpdater, cost, state_from_wrenches
from sim.objects.contents import get as get_object
from sim.tasks.pick_place import TrialConfig, trial_steps
from sim.tasks.routes import get as get_route

OBS_HIGH = np.array([1000.0, 1000.0, 100.0, 1.0])
OBS_LOW = np.array([0.0, -1000.0, 0.0, 0.0])


class ReactiveGraspEnv(SeededEnv):
    """Carry ``object_name`` (:mod:`sim.objects.contents`) along ``route`` (:mod:`sim.tasks.routes`)."""

    def __init__(self, object_name: str = "water-bottle", route: str = "train",
                 control: ReactiveConfig = ReactiveConfig(), trial: TrialConfig = TrialConfig(),
                 success_reward: float = 100.0, failure_reward: float = -2000.0):
        require(np.isfinite(success_reward) and np.isfinite(failure_reward), "success_reward/failure_reward",
                "finite rewards", (success_reward, failure_reward))
        self.object_spec, self.route = get_object(object_name), get_route(route)
        self.control, self.trial = control, trial
        self.success_reward, self.failure_reward = float(success_reward), float(failure_reward)
        self.samples = self.route.duration_s * trial.sensor.rate_hz
        g = trial.gripper
        self.action_space = spaces.Box(np.array([0.0, g.min_force_n]), np.array([g.max_width_m, g.max_force_n]),
                                       dtype=np.float64)
        self.observation_space = spaces.Box(OBS_LOW, OBS_HIGH, dtype=np.float64)
        self._steps = None

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        ep_seed = self._begin(seed, options)
        self.close()
        self._steps = trial_steps(self.object_spec, self.route, ep_seed, self.trial)
        width_m, plan_force_n = next(self._steps)
        c = self.control
        self._refs = ReferenceUpdater(c.window, c.kappa, 1.0 / self.trial.sensor.rate_hz, c.update_mask)
        self._width_cmd_m = width_m
        obs, info = self._observe(next(self._steps))
        info.update(seed=ep_seed, width_m=width_m, plan_force_n=plan_force_n)
        return obs, info

    def _view(self, sample) -> tuple[np.ndarray, np.ndarray, dict]:
        """State ``x`` (3,), observation and info of a sensor sample ``(t, wrenches, width_m)``."""
        t, wrenches, width_m = sample
        x = state_from_wrenches(wrenches)
        obs = np.clip(np.append(x, width_m), OBS_LOW, OBS_HIGH)
        return x, obs, {"t": t, "phase": self.route.phase(t), "wrenches": np.array(wrenches)}

    def _observe(self, sample) -> tuple[np.ndarray, dict]:
        """Take ``sample`` as the current one: the reference window sees its state."""
        self._sample = sample
        self._x, obs, info = self._view(sample)
        self._refs.push(self._x)
        return obs, info

    def _cost(self, t: float, width_cmd_m: float) -> float:
        """Eq. 3.4's term of this sample, divided by the route's sample count."""
        c = self.control
        du = 1000.0 * (width_cmd_m - self._width_cmd_m)
        e, rho = np.zeros(3), 0.0
        if t >= self.route.phase_start("lift"):
            e = self._x - self._refs.update()
            rho = c.penalty if np.abs(self._refs.window()[:, 1]).mean() < c.drop_threshold_n else 0.0
        return cost([e], [du], [rho], c.Q, c.R) / self.samples

    def step(self, action):
        if self._steps is None:
            raise InputError("step: the episode has ended (or never began): call reset() first")
        width_cmd_m, force_n = self._checked(action)
        reward = -self._cost(self._sample[0], width_cmd_m)
        self._width_cmd_m = width_cmd_m
        try:
            obs, info = self._observe(self._steps.send((float(width_cmd_m), float(force_n))))
            return obs, reward, False, False, info
        except StopIteration as done:
            result = done.value
        except Exception:
            self._steps = None  # the trial raised (a physics blow-up): its world is closed, the episode over
            raise
        self._steps = None
        _, obs, info = self._view(self._sample)  # the route is over: the last sample's observation
        reward += self.success_reward if result.outcome == "success" else self.failure_reward
        info.update(outcome=result.outcome,  # wall time is no state: left out
                    diagnostics={k: v for k, v in result.summary().items() if k != "wall_s"})
        return obs, reward, True, False, info

    def close(self) -> None:
        if self._steps is not None:
            self._steps.close()  # closes the trial's world
            self._steps = None
