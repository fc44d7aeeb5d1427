"""``graspchain/SheetStandUp-v0``: seed 003's initial grasp and stand-up, one step per key-state motion.

``reset`` builds the workcell of the episode's seed (:func:`grasping.sheet.standup.new_scene`,
the sheet's placement, size and friction drawn as in :func:`~grasping.sheet.standup.episode`)
and runs the initial grasp's fixed ``down`` to the ratchet-lock depth
(:func:`~grasping.sheet.standup.lock_down`); from there every step is one motion primitive run
to completion (:meth:`sim.tasks.sheet.SheetScene.execute`): the initial grasp's ``close``, then
the stand-up motions, re-grasps included, all the agent's.

Observation: the back IR camera's image, (192, 256) uint8, after each motion (the image the
learned models read; nothing of the simulator's state).

Action: Discrete(4 x len(amounts_m)): action ``a`` is primitive ``MOTIONS[a // len(amounts_m)]``
(``down``, ``up``, ``close``, ``open``) by ``amounts_m[a % len(amounts_m)]`` metres (stage
travel for ``down``/``up``, change of finger width for ``close``/``open``); :meth:`SheetStandUpEnv.action`
gives the index of a pair.

Reward and end: after each motion the task's ground truth is read (scoring only, as in the
task). A sheet that fell off the table ends the episode with -1; a sheet upright (65-115 deg)
and held goes through the task's physical check (:meth:`~sim.tasks.sheet.SheetScene.standing`:
1 s held still, then upright, held and on the table) and ends the episode with +1 when it
stands, -1 when it does not; otherwise the reward is 0 and the episode is truncated after
``max_commands`` motions. ``info["diagnostics"]`` holds the ground truth read (tilt, held,
fallen; not for a policy), ``info["motion"]`` and ``info["amount_m"]`` the motion run.
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from graspchain.config import require
from graspchain.errors import InputError
from grasping.envs.base import SeededEnv
from grasping.sheet.standup import lock_down, new_scene, sheet_preset
from sim.tasks.sheet import MOTIONS, SheetTaskConfig, back_camera

AMOUNTS_M = (0.002, 0.005, 0.01, 0.02, 0.04, 0.06)
"""The default operation amounts (m): the learned initial grasp closes by about 2.3 cm and the
demonstrated lifts average 5.7 cm (the shipped models, ``ptp-sheet``)."""


class SheetStandUpEnv(SeededEnv):
    """Stand up sheet preset ``object_name`` (see the module docstring)."""

    def __init__(self, object_name: str = "ptp-sheet", amounts_m=AMOUNTS_M, max_commands: int = 10,
                 config: SheetTaskConfig = SheetTaskConfig()):
        self.amounts_m = tuple(float(a) for a in amounts_m)
        require(len(self.amounts_m) >= 1 and all(a > 0 for a in self.amounts_m), "amounts_m",
                "one or more positive amounts in m", amounts_m)
        require(max_commands >= 1, "max_commands", "a positive number of motions", max_commands)
        sheet_preset(object_name)  # fail early on a name that is no sheet preset
        self.object_name, self.max_commands, self.config = object_name, int(max_commands), config
        self.action_space = spaces.Discrete(len(MOTIONS) * len(self.amounts_m))
        camera = back_camera(0.0, config.ir_noise_std)  # its image size (the edge only moves it)
        self.observation_space = spaces.Box(0, 255, (camera.height, camera.width), dtype=np.uint8)
        self._scene = None

    def action(self, motion: str, amount_m: float) -> int:
        """The action index of ``motion`` by ``amount_m`` (one of :attr:`amounts_m`)."""
        if motion not in MOTIONS or amount_m not in self.amounts_m:
            raise InputError(f"action: expected a motion of {MOTIONS} and an amount of {self.amounts_m} m, "
                             f"got {motion!r}, {amount_m!r}")
        return MOTIONS.index(motion) * len(self.amounts_m) + self.amounts_m.index(amount_m)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        ep_seed = self._begin(seed, options)
        self.close()
        self._scene = new_scene(self.object_name, ep_seed, self.config)
        lock_down(self._scene)
        self._commands = 0
        return self._scene.back_image(), {"seed": ep_seed}

    def step(self, action):
        if self._scene is None:
            raise InputError("step: the episode has ended (or never began): call reset() first")
        a = self._checked(action)
        motion, amount = MOTIONS[a // len(self.amounts_m)], self.amounts_m[a % len(self.amounts_m)]
        scene = self._scene
        try:
            scene.execute(motion, amount)
        except Exception:
            self.close()  # a physics blow-up ends the episode
            raise
        self._commands += 1
        s = scene.sheet_state()
        reward, terminated = 0.0, False
        if s.fallen:
            reward, terminated = -1.0, True
        elif s.vertical and s.held:
            reward, terminated = (1.0 if scene.standing() else -1.0), True
        obs = scene.back_image()
        info = {"motion": motion, "amount_m": amount, "commands": self._commands,
                "diagnostics": {"tilt_deg": s.tilt_deg, "held": s.held, "fallen": s.fallen}}
        truncated = not terminated and self._commands >= self.max_commands
        if terminated or truncated:
            self.close()
        return obs, reward, terminated, truncated, info

    def close(self) -> None:
        if self._scene is not None:
            self._scene.close()
            self._scene = None
