"""What every object family shares: the spec interface and the placed-object handle."""

from __future__ import annotations

import abc
import dataclasses
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from graspchain.config import require

# Perception classes every object maps to (the ``class`` of scene labels and of ``infer``).
CLASSES = ("bottle", "sheet", "other")


@dataclass(frozen=True, kw_only=True)
class ObjectSpec(abc.ABC):
    """Base of all object specs. Lengths in metres, mass in kilograms.

    ``crush_limit_n``: the largest normal force (N) one fingertip may press on the object before
    it crushes or deforms for good (a paper cup, a thin PET bottle); ``None`` for sturdy objects.
    Only a task's outcome reads it (as :class:`sim.objects.contents.FilledSpec`'s), never a
    controller.

    Subclasses set ``family`` and ``label_class`` and implement :meth:`build`, :meth:`dimensions`
    and :meth:`labels`. The body frame of every object has its origin at the centre of its
    base (the face resting on the table) with z along the object's up axis.
    """

    name: str
    lateral_friction: float = 0.7
    rgba: tuple[float, float, float, float] = (0.8, 0.8, 0.8, 1.0)
    notes: str = ""
    crush_limit_n: float | None = None

    family: ClassVar[str] = "object"
    label_class: ClassVar[str] = "other"

    def __post_init__(self) -> None:
        require(bool(self.name), "name", "a non-empty string", self.name)
        require(0 <= self.lateral_friction <= 10, "lateral_friction", "a friction in [0, 10]",
                self.lateral_friction)
        require(self.crush_limit_n is None or (isinstance(self.crush_limit_n, (int, float))
                                               and not isinstance(self.crush_limit_n, bool) and self.crush_limit_n > 0),
                "crush_limit_n", "a positive force in N or none", self.crush_limit_n)

    def replace(self, **changes: Any) -> "ObjectSpec":
        return dataclasses.replace(self, **changes)

    # -- interface -----------------------------------------------------------------------------
    @property
    @abc.abstractmethod
    def mass_kg(self) -> float:
        """Total mass in kilograms."""

    @abc.abstractmethod
    def dimensions(self) -> dict[str, float]:
        """Named dimensions in metres (for ``graspchain objects list``)."""

    def labels(self) -> dict[str, Any]:
        """Geometry labels in the object's frame (class, radius profile, sizes...)."""
        return {"class": self.label_class}

    @abc.abstractmethod
    def build(self, bullet, position, yaw: float = 0.0, rgba=None) -> int:
        """Create the body in ``bullet`` with its base centre at ``position`` (world, m) rotated
        by ``yaw`` (rad) about world z; return the body unique id."""

    @abc.abstractmethod
    def mesh(self) -> tuple[np.ndarray, np.ndarray]:
        """The rendered surface as ``(vertices (n, 3) m, faces (m, 3) int)`` in the body frame
        (origin at the base centre, z up), faces wound outwards: what model files export."""

    @abc.abstractmethod
    def convex_parts(self) -> list[np.ndarray]:
        """Point sets (body frame, m) whose convex hulls together cover exactly the rendered
        surface: the silhouette of the object is the union of their projected hulls."""

    @abc.abstractmethod
    def footprint_radius(self) -> float:
        """Radius of a circle in the table plane that covers the object (m), for placement."""


def set_body_dynamics(bullet, body: int, link: int, spec: ObjectSpec, inertia_diagonal=None) -> None:
    """Friction, restitution and sleeping for a freshly built object body."""
    import pybullet as p

    kwargs: dict[str, Any] = dict(lateralFriction=spec.lateral_friction, restitution=0.0,
                                  rollingFriction=0.0, spinningFriction=0.001,
                                  activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING)
    if inertia_diagonal is not None:
        kwargs["localInertiaDiagonal"] = [float(v) for v in inertia_diagonal]
    bullet.changeDynamics(body, link, **kwargs)


def base_pose(bullet, body: int) -> tuple[np.ndarray, np.ndarray]:
    """World pose ``(position (3,), quaternion xyzw (4,))`` of the object's body frame (the
    centre of its base). ``getBasePositionAndOrientation`` returns the centre-of-mass frame
    instead; this removes the local inertial offset."""
    com_pos, com_orn = bullet.getBasePositionAndOrientation(body)
    local_pos, local_orn = bullet.getDynamicsInfo(body, -1)[3:5]
    inv_pos, inv_orn = bullet.invertTransform(local_pos, local_orn)
    pos, orn = bullet.multiplyTransforms(com_pos, com_orn, inv_pos, inv_orn)
    return np.asarray(pos), np.asarray(orn)


def up_axis(bullet, body: int) -> np.ndarray:
    """The object's up axis (body z) in world coordinates."""
    _, orn = bullet.getBasePositionAndOrientation(body)
    return np.asarray(bullet.getMatrixFromQuaternion(orn)).reshape(3, 3)[:, 2]
