"""What perception reports for one object: :class:`Bottle`, :class:`Sheet` or :class:`Other`.

Frozen dataclasses, validated once where they are made (:func:`perception.pipeline.analyse`),
so a consumer (the chain, the pour policy) can rely on finite numbers and positive sizes
without checking them again. Values are the reported ones: metres and radians in the result's
frame (``world`` or ``camera``, :attr:`perception.pipeline.Analysis.frame`), rounded by the
pipeline to 1 um / 1 urad (scores to 0.001). :meth:`to_json` gives the entry of the
``graspchain infer`` JSON contract (``docs/perception.md``: keys, key order and values as
stored).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from graspchain.config import require


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _vector(values, n: int, name: str) -> tuple[float, ...]:
    """``values`` as a tuple of ``n`` finite floats (or a :class:`~graspchain.errors.FieldError`)."""
    out = tuple(values) if isinstance(values, (list, tuple)) else ()
    require(len(out) == n and all(_is_number(v) for v in out), name, f"{n} finite numbers", values)
    return tuple(float(v) for v in out)


def _check_head(obs) -> None:
    require(isinstance(obs.id, int) and not isinstance(obs.id, bool) and obs.id >= 0, "id",
            "a non-negative integer", obs.id)


def _check_score(score) -> None:
    require(_is_number(score) and 0.0 <= score <= 1.0, "score", "a number in [0, 1]", score)


def _positive(value, name: str) -> None:
    require(_is_number(value) and value > 0, name, "a positive finite number (m)", value)


@dataclass(frozen=True)
class Bottle:
    """A body of revolution standing on the table.

    ``position_m`` (3,) the base centre; ``axis`` (3,) the unit symmetry axis (the table normal);
    ``height_m``, ``max_radius_m``, ``grasp_radius_m`` > 0; ``grasp_height_m`` > 0 above the base;
    ``radius_profile_m`` ``((height, radius), ...)`` every 5 mm where measured, heights above the
    base; ``score`` the revolution fit's quality in [0, 1].
    """

    id: int
    score: float
    position_m: tuple[float, float, float]
    axis: tuple[float, float, float]
    height_m: float
    max_radius_m: float
    grasp_radius_m: float
    grasp_height_m: float
    radius_profile_m: tuple[tuple[float, float], ...]
    kind: ClassVar[str] = "bottle"

    def __post_init__(self) -> None:
        _check_head(self)
        _check_score(self.score)
        object.__setattr__(self, "position_m", _vector(self.position_m, 3, "position_m"))
        axis = _vector(self.axis, 3, "axis")
        require(abs(math.hypot(*axis) - 1.0) < 1e-3, "axis", "a unit vector", self.axis)
        object.__setattr__(self, "axis", axis)
        for name in ("height_m", "max_radius_m", "grasp_radius_m", "grasp_height_m"):
            _positive(getattr(self, name), name)
        profile = self.radius_profile_m if isinstance(self.radius_profile_m, (list, tuple)) else None
        require(profile is not None, "radius_profile_m", "a sequence of (height, radius) pairs", self.radius_profile_m)
        object.__setattr__(self, "radius_profile_m",
                           tuple(_vector(pair, 2, "radius_profile_m") for pair in profile))

    def to_json(self) -> dict:
        return {"id": self.id, "class": self.kind, "score": self.score, "position_m": list(self.position_m),
                "axis": list(self.axis), "height_m": self.height_m, "max_radius_m": self.max_radius_m,
                "grasp_radius_m": self.grasp_radius_m, "grasp_height_m": self.grasp_height_m,
                "radius_profile_m": [list(pair) for pair in self.radius_profile_m]}


@dataclass(frozen=True)
class Sheet:
    """A thin flat object lying on the table.

    ``center_m`` (3,) the centre of its volume; ``yaw_rad`` the long side's direction in
    [-pi/2, pi/2] (about the table normal); ``size_m`` (length >= width > 0, thickness >= 0);
    ``thickness_is_upper_bound``: thinner than one reading's noise, the thickness is a bound;
    ``score`` the rectangle fit's quality in [0, 1].
    """

    id: int
    score: float
    center_m: tuple[float, float, float]
    yaw_rad: float
    size_m: tuple[float, float, float]
    thickness_is_upper_bound: bool
    kind: ClassVar[str] = "sheet"

    def __post_init__(self) -> None:
        _check_head(self)
        _check_score(self.score)
        object.__setattr__(self, "center_m", _vector(self.center_m, 3, "center_m"))
        require(_is_number(self.yaw_rad) and abs(self.yaw_rad) <= math.pi / 2, "yaw_rad",
                "an angle in [-pi/2, pi/2] (rad)", self.yaw_rad)
        size = _vector(self.size_m, 3, "size_m")
        require(size[0] >= size[1] > 0 and size[2] >= 0, "size_m",
                "[length, width, thickness] with length >= width > 0 and thickness >= 0 (m)", self.size_m)
        object.__setattr__(self, "size_m", size)
        require(isinstance(self.thickness_is_upper_bound, bool), "thickness_is_upper_bound", "true or false",
                self.thickness_is_upper_bound)

    def to_json(self) -> dict:
        return {"id": self.id, "class": self.kind, "score": self.score, "center_m": list(self.center_m),
                "yaw_rad": self.yaw_rad, "size_m": list(self.size_m),
                "thickness_is_upper_bound": self.thickness_is_upper_bound}


@dataclass(frozen=True)
class Other:
    """Any other object: ``position_m`` (3,) its base centre on the table."""

    id: int
    position_m: tuple[float, float, float]
    kind: ClassVar[str] = "other"

    def __post_init__(self) -> None:
        _check_head(self)
        object.__setattr__(self, "position_m", _vector(self.position_m, 3, "position_m"))

    def to_json(self) -> dict:
        return {"id": self.id, "class": self.kind, "position_m": list(self.position_m)}


Observation = Bottle | Sheet | Other
"""One perceived object."""
