"""Confidence intervals for success rates."""

from __future__ import annotations

import math

Z95 = 1.959963984540054
"""The standard normal quantile at 0.975 (a two-sided 95 % interval)."""


def wilson_interval(successes: int, trials: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval ``(low, high)`` of a binomial rate ``successes / trials``
    (95 % for the default ``z``); ``(0.0, 1.0)`` for no trials. Unlike the normal approximation
    it stays inside [0, 1] and is not empty at 0 or ``trials`` successes."""
    if trials == 0:
        return 0.0, 1.0
    if not 0 <= successes <= trials:
        raise ValueError(f"successes must lie in [0, {trials}], got {successes}")
    p = successes / trials
    z2 = z * z
    centre = (p + z2 / (2 * trials)) / (1 + z2 / trials)
    half = z * math.sqrt(p * (1 - p) / trials + z2 / (4 * trials * trials)) / (1 + z2 / trials)
    return max(0.0, centre - half), min(1.0, centre + half)
