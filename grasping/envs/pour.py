"""``graspchain/Pour-v0``: one pour episode of seed 001 per gymnasium episode, one step long.

``reset`` puts the bottle on the table (:func:`grasping.pour.episodes.placement`), takes the
head camera's RGBD image (:func:`~grasping.pour.episodes.render_view`) and perceives the bottle
(:func:`~grasping.pour.episodes.perceive`); ``step(theta)`` runs the pour trial with the
grasp parameters ``theta`` on the perceived target (:func:`~grasping.pour.episodes.act`) and
ends the episode. For the same seed and theta the episode is
:func:`~grasping.pour.episodes.run_episode`'s: the reward is minus its penalty.

Action: ``theta`` (4,) float64, a Box over seed Table 1's optimisation ranges: thumb, index and
middle-ring-little actuator targets (rad, 1.6-6.1, 1.6-6.7, 1.6-9.1) and the grasp-height
offset (m, -0.015-0.015) around the perceived grasp height. The task takes continuous values,
so theta is not snapped to Table 1's grid (0.1 rad, 5 mm).

Observation (``observation="rgbd"``, the default): a Dict of the camera's frame, ``rgb`` (H, W,
3) uint8, ``depth`` (H, W) float32 metres with the sensor's noise (0 = no reading), ``K`` (3, 3)
intrinsics (pixels) and ``extrinsics`` (3, 4) ``[R | t]`` world-to-camera (OpenCV camera frame,
m). With ``observation="geometry"``: the perceived bottle, (5,) float64 ``[grasp_radius_m,
grasp_height_m, base_x_m, base_y_m, base_z_m]`` (world frame; all zero when perception found
no bottle). Nothing of the simulator's ground truth is in the observation.

Reward: minus seed 001's staged penalty: -100 when the grasp failed (or perception found no
bottle), 100 lifted, 150 held at 45 deg, 200 at 100 deg, 300 placed upright. ``info`` after the
step: ``stage``, ``failure`` (``None`` after a full task), ``success``, ``penalty``, ``theta``
and ``diagnostics`` (the simulator's ground truth: the bottle's true placement and the trial's
measurements, for analysis, not for a policy). ``info`` after reset: ``seed`` and ``perceived``
(the perceived target, or ``None`` and ``perception_error``).
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from graspchain.config import require
from graspchain.errors import InputError, PerceptionError
from grasping.envs.base import SeededEnv
from grasping.pour.domain import HEY5_HEIGHT_OFFSETS, HEY5_RANGES
from grasping.pour.episodes import EpisodeConfig, act, perceive, placement, render_view
from sim.depth_sensor import camera_preset
from sim.objects.squeezable import squeezable
from sim.tasks.pour import PENALTY

OBSERVATIONS = ("rgbd", "geometry")


class PourEnv(SeededEnv):
    """Pour bottle preset ``bottle`` put at ``position_xy`` (world, m); see the module docstring."""

    def __init__(self, bottle: str = "bottle-a", position_xy=(0.0, 0.0), observation: str = "rgbd",
                 config: EpisodeConfig = EpisodeConfig()):
        require(observation in OBSERVATIONS, "observation", f"one of {', '.join(OBSERVATIONS)}", observation)
        self.bottle_name, self.bottle = bottle, squeezable(bottle)
        self.position_xy = (float(position_xy[0]), float(position_xy[1]))
        self.observation, self.config = observation, config
        lo, hi, _ = zip(*HEY5_RANGES)
        self.action_space = spaces.Box(np.array([*lo, HEY5_HEIGHT_OFFSETS[0]]), np.array([*hi, HEY5_HEIGHT_OFFSETS[1]]),
                                       dtype=np.float64)
        if observation == "geometry":
            self.observation_space = spaces.Box(np.array([0.0, 0.0, -10.0, -10.0, -10.0]),
                                                np.array([0.08, 0.4, 10.0, 10.0, 10.0]), dtype=np.float64)
        else:
            preset = camera_preset(config.camera_preset)
            H, W = preset.intrinsics.height, preset.intrinsics.width
            self.observation_space = spaces.Dict({
                "rgb": spaces.Box(0, 255, (H, W, 3), dtype=np.uint8),
                "depth": spaces.Box(0.0, preset.noise.max_range_m, (H, W), dtype=np.float32),
                "K": spaces.Box(0.0, 1e4, (3, 3), dtype=np.float64),
                "extrinsics": spaces.Box(-10.0, 10.0, (3, 4), dtype=np.float64),
            })
        self._episode = None

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        ep_seed = self._begin(seed, options)
        place = placement(self.position_xy, ep_seed, self.config)
        view = render_view(self.bottle, place, ep_seed, self.config, aim_xy=self.position_xy)
        info: dict = {"seed": ep_seed}
        try:
            target, _ = perceive(view, ep_seed, self.position_xy)
            info["perceived"] = {"grasp_radius_m": target.radius_m, "grasp_height_m": target.grasp_height_m,
                                 "base_position_m": list(target.base_position_m)}
        except PerceptionError as exc:
            target = None
            info.update(perceived=None, perception_error=str(exc))
        if self.observation == "geometry":
            obs = np.zeros(5) if target is None else \
                np.array([target.radius_m, target.grasp_height_m, *target.base_position_m])
        else:
            obs = {"rgb": view.rgb, "depth": view.depth.astype(np.float32), "K": np.asarray(view.K, dtype=float),
                   "extrinsics": np.hstack([view.R, np.reshape(view.t, (3, 1))])}
        self._episode = (ep_seed, place, target, obs)
        return _copy(obs), info

    def step(self, action):
        if self._episode is None:
            raise InputError("step: the episode has ended (or never began): call reset() first")
        theta = self._checked(action)
        ep_seed, place, target, obs = self._episode
        self._episode = None
        info: dict = {"theta": [float(v) for v in theta],
                      "diagnostics": {"true_xy": list(place.xy), "true_yaw_rad": place.yaw}}
        if target is None:
            info.update(stage="none", failure="perception", success=False, penalty=PENALTY["none"])
        else:
            result = act(self.bottle, place, target, theta, ep_seed, self.config)
            measured = {k: v for k, v in result.details.items() if k != "wall_time_s"}  # wall time: not a state
            info.update(stage=result.stage, failure=result.failure, success=result.success, penalty=result.penalty)
            info["diagnostics"].update(measured)
        return _copy(obs), -float(info["penalty"]), True, False, info


def _copy(obs):
    return {k: v.copy() for k, v in obs.items()} if isinstance(obs, dict) else obs.copy()
