"""Six-axis fingertip force/torque sensors from pybullet contact points.

The wrench of a pad is what the touched bodies apply to it, summed over every contact point
of the pad (``getContactPoints``: the normal force along ``contactNormalOnB`` and both friction
forces along their directions; pybullet reports the friction as the force on the *other*
body, so it enters with a minus sign), with the torque taken about the pad
frame's origin and everything expressed in the pad frame (see :mod:`sim.hands.parallel`: ``z``
out of the pad towards the object, so squeezing reads a *negative* ``F_z``). Units N and N m.

A cross-check, :func:`joint_wrench`, reads Bullet's joint force/torque sensor on the fixed
finger→pad joint. It differs from the contact wrench by the pad's own weight and inertia and
is reported in the pad (child link) frame; Bullet's sign is that of the force the pad exerts on
its parent, hence the contact wrench is ``-joint_wrench`` minus the pad's gravity. What was
measured (agreement when static, spikes on impacts) is in ``docs/reactive.md``.

:class:`FingertipSensors` samples both pads at ``rate_hz`` (70 Hz like the RG2-FT) while the
physics runs faster: each sample is the mean contact wrench over the physics steps since the
previous sample (the sensor's own low-pass: a single Bullet step's contact forces jump from
step to step), plus seeded Gaussian noise, quantised to the resolution.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspchain.config import require


def _rot(bullet, quat) -> np.ndarray:
    return np.asarray(bullet.getMatrixFromQuaternion(quat), dtype=float).reshape(3, 3)


def contact_wrench(bullet, body: int, link: int, frame_pos, frame_orn, other: int | None = None) -> np.ndarray:
    """``(6,)`` wrench ``[Fx, Fy, Fz, Tx, Ty, Tz]`` applied to link ``link`` of ``body`` by the
    bodies touching it (only ``other`` if given), about ``frame_pos`` and expressed in the frame
    ``(frame_pos, frame_orn)`` (world position (3,), quaternion xyzw). From the contact points of
    the last ``stepSimulation``."""
    if other is None:
        points = bullet.getContactPoints(bodyA=body, linkIndexA=link)
    else:
        points = bullet.getContactPoints(bodyA=body, bodyB=other, linkIndexA=link)
    origin = np.asarray(frame_pos, dtype=float)
    force = np.zeros(3)
    torque = np.zeros(3)
    for cp in points:
        # the normal force pushes the link along contactNormalOnB; pybullet reports the friction
        # forces as applied to body B, so the link feels them reversed (checked against a static
        # load in tests/sim/test_ft_sensor.py)
        f = cp[9] * np.asarray(cp[7]) - cp[10] * np.asarray(cp[11]) - cp[12] * np.asarray(cp[13])
        force += f
        torque += np.cross(np.asarray(cp[5]) - origin, f)
    R = _rot(bullet, frame_orn)
    return np.concatenate([R.T @ force, R.T @ torque])


def contact_normal_force(bullet, body: int, link: int, other: int | None = None) -> float:
    """Sum of the contact normal forces (N) on a link, from the last step (no noise)."""
    if other is None:
        points = bullet.getContactPoints(bodyA=body, linkIndexA=link)
    else:
        points = bullet.getContactPoints(bodyA=body, bodyB=other, linkIndexA=link)
    return float(sum(cp[9] for cp in points))


def joint_wrench(bullet, body: int, joint: int) -> np.ndarray:
    """``(6,)`` reading of Bullet's joint force/torque sensor on ``joint`` (enable it with
    ``enableJointForceTorqueSensor``), as Bullet reports it (child link frame)."""
    return np.asarray(bullet.getJointState(body, joint)[2], dtype=float)


@dataclass(frozen=True)
class FTSensorConfig:
    """Sampling and noise of a six-axis fingertip sensor (order Fx, Fy, Fz, Tx, Ty, Tz).

    Values chosen near the RG2-FT's data sheet (nominal capacity 20 N Fxy, 40 N Fz; noise-free
    resolution of the order of 0.1 N and a few mN m); the seed gives only the 70 Hz rate.
    """

    rate_hz: float = 70.0
    noise_std: tuple[float, float, float, float, float, float] = (0.05, 0.05, 0.1, 0.002, 0.002, 0.001)
    resolution: tuple[float, float, float, float, float, float] = (0.1, 0.1, 0.2, 0.005, 0.005, 0.0025)

    def __post_init__(self) -> None:
        require(0 < self.rate_hz <= 1000, "rate_hz", "a rate in (0, 1000] Hz", self.rate_hz)
        require(len(self.noise_std) == 6 and all(s >= 0 for s in self.noise_std), "noise_std",
                "six non-negative standard deviations", self.noise_std)
        require(len(self.resolution) == 6 and all(r >= 0 for r in self.resolution), "resolution",
                "six non-negative resolutions (0 = none)", self.resolution)


class FingertipSensors:
    """Both pads' sensors of a :class:`~sim.hands.parallel.ParallelGripper`.

    Call :meth:`accumulate` after every physics step; :meth:`due` tells when the next sample is
    ready (simulated time reached its sample instant) and :meth:`read` returns it: a ``(2, 6)``
    array (left, right pad) of noisy, quantised wrenches in the pad frames.
    """

    def __init__(self, gripper, config: FTSensorConfig = FTSensorConfig(), seed: int | np.random.Generator = 0,
                 other: int | None = None):
        self.gripper = gripper
        self.config = config
        self.other = other
        self.rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
        self.period_s = 1.0 / config.rate_hz
        self._sum = np.zeros((2, 6))
        self._count = 0
        self._elapsed = 0.0
        self._noise = np.asarray(config.noise_std, dtype=float)
        self._res = np.asarray(config.resolution, dtype=float)
        self.last_true = np.zeros((2, 6))

    def true_wrenches(self) -> np.ndarray:
        """``(2, 6)`` noise-free contact wrenches of the two pads from the last step."""
        g = self.gripper
        out = np.empty((2, 6))
        for side in (0, 1):
            pos, orn = g.pad_pose(side)
            out[side] = contact_wrench(g.bullet, g.body, g.pad_link(side), pos, orn, self.other)
        return out

    def accumulate(self, dt: float) -> np.ndarray:
        """Add the last step's wrenches (returned, ``(2, 6)``) to the running sample."""
        w = self.true_wrenches()
        self._sum += w
        self._count += 1
        self._elapsed += dt
        return w

    def due(self) -> bool:
        return self._elapsed >= self.period_s - 1e-9

    def read(self) -> np.ndarray:
        """The sample: mean wrench since the last read, plus noise, quantised; ``(2, 6)``. The
        noise-free mean stays in :attr:`last_true` until the next read."""
        mean = self._sum / max(self._count, 1)
        self.last_true = mean.copy()
        noisy = mean + self.rng.normal(0.0, 1.0, size=mean.shape) * self._noise
        res = np.where(self._res > 0, self._res, 1.0)
        out = np.where(self._res > 0, np.round(noisy / res) * res, noisy)
        self._sum[:] = 0.0
        self._count = 0
        self._elapsed -= self.period_s
        return out
