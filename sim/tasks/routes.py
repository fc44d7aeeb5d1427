"""Gripper routes for seed 000's experiments: the training pick-and-place, the test
pick-and-place and the vertical shake test.

A route is a time-parametrised pose of the gripper frame (see :mod:`sim.hands.parallel`)
relative to the grasp pose: keyframes of position offset (m, world axes), yaw about world z
and tilt about the gripper's closing axis ``y_G`` (rad), joined by minimum-jerk segments, plus
sinusoidal shakes added on top with a smooth (raised-cosine) envelope. Each keyframe names the
phase that ends at it (``grasp``, ``lift``, ``shake``, ``rotate``, ``tilt``, ``move``,
``place``, ``hold``).

- ``train`` (30 s; the seed: lifting, lightly shaking, rotating and placing in about 30 s):
  grasp, lift 15 cm, shake (5 s at 2.5 Hz, 20 mm vertical and 8 mm lateral, 4.9 m/s² peak), rotate
  the object about the grasp axis to +20° (in 1.5 s), to −20° and back (1.5 s), move 25 cm,
  place. The rotations are as large and as fast as the test route's: tuned on ±15° in 2.5 s,
  the bottle's gains let it turn 11° in training and more than the 15° slip threshold in the
  test's faster −20° rotation (8 of 10 trials slipped).
- ``pick-place`` (the test route, 21 s; "differs from training, both in terms of duration and
  the order of the movements", the same kinds of motion): grasp, a faster and higher lift, a
  diagonal move, a rotation (−20° and back), a shake at 1.8 Hz, move back, place.

Rotations are about the grasp axis, not about the approach axis: Bullet cannot yaw a grasped
object (measured: a 71 mm box held at 40 N and yawed by 90° reads 20–27 N of tangential force
on both pads during the rotation, friction at its limit, where 0.4 mN m of torque would do;
the same with stiff or soft contacts, reduced or maximal coordinates, slow or fast yaw), see
``docs/reactive.md``.
- ``shake`` (14 s; "fast and rough movement in a vertical path"): grasp, lift, 6 s of
  vertical shake at 2.5 Hz with a 20 mm amplitude (peak acceleration 4.9 m/s²), place.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspchain.config import require
from graspchain.errors import InputError


@dataclass(frozen=True)
class Keyframe:
    """The pose reached at ``time_s``: offset (m, world), yaw (rad, world z), tilt (rad, about y_G)."""

    time_s: float
    offset_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    yaw_rad: float = 0.0
    tilt_rad: float = 0.0
    phase: str = "hold"


@dataclass(frozen=True)
class Shake:
    """A sinusoidal offset ``amplitude_m`` (world axes, m) at ``frequency_hz`` from ``start_s`` for
    ``duration_s``; its envelope rises and falls over ``ramp_s``."""

    start_s: float
    duration_s: float
    frequency_hz: float
    amplitude_m: tuple[float, float, float]
    ramp_s: float = 0.3

    def __post_init__(self) -> None:
        require(self.duration_s > 2 * self.ramp_s >= 0, "duration_s", "a duration longer than two ramps (s)",
                self.duration_s)
        require(self.frequency_hz > 0, "frequency_hz", "a positive frequency in Hz", self.frequency_hz)


def _min_jerk(s: float) -> float:
    s = min(max(s, 0.0), 1.0)
    return s ** 3 * (10 - 15 * s + 6 * s * s)


class Route:
    """Keyframes (the first at t = 0) and shakes; :meth:`pose` gives the gripper pose at ``t``."""

    def __init__(self, name: str, keyframes: list[Keyframe], shakes: list[Shake] = ()):
        times = [k.time_s for k in keyframes]
        if not keyframes or times[0] != 0.0 or any(b <= a for a, b in zip(times, times[1:])):
            raise InputError(f"route {name}: keyframes must start at 0 s and increase in time")
        self.name = name
        self.keyframes = list(keyframes)
        self.shakes = list(shakes)

    @property
    def duration_s(self) -> float:
        return self.keyframes[-1].time_s

    def _segment(self, t: float) -> int:
        times = [k.time_s for k in self.keyframes]
        return int(np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2))

    def phase(self, t: float) -> str:
        """The phase being executed at time ``t`` (the phase of the next keyframe)."""
        if t >= self.duration_s:
            return "end"
        return self.keyframes[self._segment(t) + 1].phase

    def phase_start(self, phase: str) -> float:
        """Start time (s) of the first segment of ``phase``."""
        for a, b in zip(self.keyframes, self.keyframes[1:]):
            if b.phase == phase:
                return a.time_s
        raise InputError(f"route {self.name} has no phase {phase!r}")

    def offsets(self, t: float) -> tuple[np.ndarray, float, float]:
        """``(offset (3,), yaw, tilt)`` at time ``t`` (clamped to the route)."""
        if len(self.keyframes) == 1:
            k = self.keyframes[0]
            pos, yaw, tilt = np.asarray(k.offset_m, float), k.yaw_rad, k.tilt_rad
        else:
            i = self._segment(t)
            a, b = self.keyframes[i], self.keyframes[i + 1]
            s = _min_jerk((t - a.time_s) / (b.time_s - a.time_s))
            pos = (1 - s) * np.asarray(a.offset_m, float) + s * np.asarray(b.offset_m, float)
            yaw = (1 - s) * a.yaw_rad + s * b.yaw_rad
            tilt = (1 - s) * a.tilt_rad + s * b.tilt_rad
        for sh in self.shakes:
            u = t - sh.start_s
            if 0 <= u <= sh.duration_s:
                env = 1.0
                if sh.ramp_s > 0:
                    env = min(1.0, u / sh.ramp_s, (sh.duration_s - u) / sh.ramp_s)
                    env = 0.5 - 0.5 * np.cos(np.pi * env)
                pos = pos + env * np.sin(2 * np.pi * sh.frequency_hz * u) * np.asarray(sh.amplitude_m, float)
        return pos, float(yaw), float(tilt)

    def pose(self, t: float, grasp_position, bullet) -> tuple[np.ndarray, list[float]]:
        """World TCP pose at ``t``: ``grasp_position`` (3,) plus the offset; orientation = yaw about
        world z, then tilt about the gripper's y axis."""
        pos, yaw, tilt = self.offsets(t)
        q_yaw = [0.0, 0.0, float(np.sin(yaw / 2)), float(np.cos(yaw / 2))]
        q_tilt = [0.0, float(np.sin(tilt / 2)), 0.0, float(np.cos(tilt / 2))]
        _, orn = bullet.multiplyTransforms([0, 0, 0], q_yaw, [0, 0, 0], q_tilt)
        return np.asarray(grasp_position, float) + pos, list(orn)


def _train() -> Route:
    up = (0.0, 0.0, 0.15)
    moved = (0.25, 0.0, 0.15)
    tilt = np.radians(20)
    keys = [
        Keyframe(0.0, phase="start"),
        Keyframe(2.0, phase="grasp"),
        Keyframe(4.0, up, phase="lift"),
        Keyframe(5.0, up),
        Keyframe(10.0, up, phase="shake"),
        Keyframe(11.0, up),
        Keyframe(12.5, up, tilt_rad=tilt, phase="rotate"),
        Keyframe(15.5, up, tilt_rad=tilt),
        Keyframe(18.0, up, tilt_rad=-tilt, phase="rotate"),
        Keyframe(19.5, up, tilt_rad=-tilt),
        Keyframe(21.0, up, phase="rotate"),
        Keyframe(22.0, up),
        Keyframe(25.0, moved, phase="move"),
        Keyframe(26.0, moved),
        Keyframe(29.0, (0.25, 0.0, 0.004), phase="place"),
        Keyframe(30.0, (0.25, 0.0, 0.004)),
    ]
    shakes = [Shake(5.0, 5.0, 2.5, (0.0, 0.008, 0.020))]
    return Route("train", keys, shakes)


def _pick_place() -> Route:
    up = (0.0, 0.0, 0.18)
    moved = (-0.2, 0.12, 0.18)
    tilt = np.radians(-20)
    keys = [
        Keyframe(0.0, phase="start"),
        Keyframe(2.0, phase="grasp"),
        Keyframe(3.5, up, phase="lift"),
        Keyframe(4.0, up),
        Keyframe(6.5, moved, phase="move"),
        Keyframe(7.0, moved),
        Keyframe(8.5, moved, tilt_rad=tilt, phase="rotate"),
        Keyframe(10.0, moved, tilt_rad=tilt),
        Keyframe(11.5, moved, phase="rotate"),
        Keyframe(12.0, moved),
        Keyframe(15.0, moved, phase="shake"),
        Keyframe(15.5, moved),
        Keyframe(17.5, up, phase="move"),
        Keyframe(18.0, up),
        Keyframe(20.0, (0.0, 0.0, 0.004), phase="place"),
        Keyframe(21.0, (0.0, 0.0, 0.004)),
    ]
    shakes = [Shake(12.0, 3.0, 1.8, (0.01, 0.0, 0.015))]
    return Route("pick-place", keys, shakes)


def _shake() -> Route:
    up = (0.0, 0.0, 0.15)
    keys = [
        Keyframe(0.0, phase="start"),
        Keyframe(2.0, phase="grasp"),
        Keyframe(3.5, up, phase="lift"),
        Keyframe(4.0, up),
        Keyframe(10.0, up, phase="shake"),
        Keyframe(11.0, up),
        Keyframe(12.5, (0.0, 0.0, 0.004), phase="place"),
        Keyframe(13.5, (0.0, 0.0, 0.004)),
    ]
    shakes = [Shake(4.0, 6.0, 2.5, (0.0, 0.0, 0.02), ramp_s=0.4)]
    return Route("shake", keys, shakes)


ROUTES = {"train": _train, "pick-place": _pick_place, "shake": _shake}


def get(name: str) -> Route:
    """The route called ``name`` (``train``, ``pick-place``, ``shake``)."""
    try:
        return ROUTES[name]()
    except KeyError:
        raise InputError(f"unknown route {name!r}: expected one of {', '.join(ROUTES)}") from None
