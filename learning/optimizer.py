"""The one ask/tell convention of the sequential optimisers in ``learning/``.

Both :class:`learning.bo.BayesianOptimizer` and :class:`learning.safeopt.SafeBayesianOptimizer`
work on a :class:`~learning.domain.DiscreteDomain` of ``d`` axes and are driven the same way::

    x = opt.ask()            # np.ndarray (d,): a point of the domain (the state does not change)
    obs = opt.tell(x, y)     # x (d,) a domain point, y a finite float -> Observation
    x, y = opt.best_observed()

:meth:`tell` rejects (:class:`~graspchain.errors.InputError`) an ``x`` that is not ``d`` finite
numbers on the domain's grid and a ``y`` that is not a finite number, and returns the
:class:`Observation` it recorded: ``index`` (0, 1, ... in the order told), ``x`` (the domain
point, snapped to the grid) and ``y``. :meth:`Observation.to_json` is the ``trial`` record of
the BO history logs (``{"event": "trial", "trial": index, "x": [...], "y": y}``).

The objective's direction is each optimiser's ``direction`` attribute, fixed by its method:

* ``BayesianOptimizer.direction == "minimize"``: the seed-001 penalty (and the reactive cost);
  its acquisitions (EI, PI, LCB), ``shrink_to`` threshold and history are those of a
  minimisation. To maximise ``J`` with it, tell ``-J``.
* ``SafeBayesianOptimizer.direction == "maximize"``: the seed-003 rotation criterion ``J``,
  with the safety threshold ``J > J_min``.

``best_observed()`` follows ``direction`` (the least, resp. largest ``y``; the earliest on ties).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from graspchain.errors import InputError
from learning.domain import DiscreteDomain

MINIMIZE = "minimize"
MAXIMIZE = "maximize"
Direction = Literal["minimize", "maximize"]


@dataclass(frozen=True, eq=False)
class Observation:
    """One told evaluation: ``index`` (its place in the order told, from 0), ``x`` (d,) the
    domain point (read-only), ``y`` the objective value."""

    index: int
    x: np.ndarray
    y: float

    def to_json(self) -> dict:
        """The history's ``trial`` record: ``{"event": "trial", "trial": index, "x": [...], "y": y}``."""
        return {"event": "trial", "trial": int(self.index), "x": [float(v) for v in self.x], "y": float(self.y)}


def observation(domain: DiscreteDomain, index: int, x, y, who: str) -> Observation:
    """Check a ``tell(x, y)`` against ``domain`` and make its :class:`Observation` (``x`` snapped
    to the grid). ``who`` names the caller in the :class:`InputError` messages."""
    try:
        arr = np.asarray(x, dtype=float).ravel()
    except (TypeError, ValueError):
        arr = np.zeros(0)
    if arr.size != domain.ndim or not np.all(np.isfinite(arr)):
        raise InputError(f"{who}: expected x to be {domain.ndim} finite numbers, got {x!r}")
    if not domain.contains(arr):
        raise InputError(f"{who}: x = {arr.tolist()} is not a point of the current domain {domain!r} "
                         f"(expected values from its axes)")
    try:
        value = float(y)
    except (TypeError, ValueError):
        value = float("nan")
    if not np.isfinite(value):
        raise InputError(f"{who}: expected a finite objective value y, got {y!r}")
    point = domain.snap(arr)
    point.setflags(write=False)
    return Observation(index=int(index), x=point, y=value)


def best_index(values, direction: Direction) -> int:
    """Index of the best of ``values`` (n,) under ``direction`` (the earliest on ties)."""
    if direction == MINIMIZE:
        return int(np.argmin(values))
    if direction == MAXIMIZE:
        return int(np.argmax(values))
    raise InputError(f"direction: expected {MINIMIZE!r} or {MAXIMIZE!r}, got {direction!r}")
