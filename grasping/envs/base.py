"""What the three environments share: seeding, reset options, action checks.

Seeds: ``reset(seed=s)`` runs the episode of seed ``s`` (the same episode the library's own
functions run for ``s``); ``reset()`` without a seed draws the episode's seed from the
environment's generator (``np_random``, seeded by the last seeded reset), so a seeded reset
followed by unseeded ones replays the same sequence of episodes.
"""

from __future__ import annotations

import numpy as np

import graspchain.envs  # noqa: F401  (registers the IDs; the install hint when gymnasium is missing)
import gymnasium

from graspchain.errors import InputError


class SeededEnv(gymnasium.Env):
    """A :class:`gymnasium.Env` whose episodes are seeded library episodes (module docstring)."""

    metadata = {"render_modes": []}

    def _begin(self, seed: int | None, options: dict | None) -> int:
        """Seed the generator (``gymnasium.Env.reset``), check ``options`` (none are taken) and
        return the episode's seed."""
        super().reset(seed=seed)
        if options:
            raise InputError(f"reset options: expected none, got {sorted(options)}")
        return int(seed) if seed is not None else int(self.np_random.integers(2**31 - 1))

    def _checked(self, action) -> np.ndarray | int:
        """``action`` as the action space's type; :class:`InputError` when it lies outside it."""
        space = self.action_space
        value = int(action) if isinstance(space, gymnasium.spaces.Discrete) else np.asarray(action, dtype=space.dtype)
        if not space.contains(value):
            raise InputError(f"action: expected an element of {space}, got {action!r}")
        return value
