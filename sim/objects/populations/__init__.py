"""Object populations per task, each split into train / val / test by a hash of (population, index).

A :class:`Population` is a named, versioned distribution of objects for one task
(:data:`TASK_MODULES`): member ``index`` is drawn by ``draw(rng, name)`` from a generator seeded
by a hash of ``(population name, index)``, and its split by another hash of the same pair, so
member 17 of ``pour-v1`` is the same bottle in the same split on every machine, and no member
is picked by hand. Shares: :data:`SPLIT_SHARES` (60 / 20 / 20 %).

Protocol (docs/generalisation.md): train is for training and demonstrations, val for choosing
methods, features and thresholds, test for reporting only. A change to a population's
distribution is a new population name (``pour-v2``): it draws a new test split, and the docs say
so. A draw function returns the spec and its drawn parameters as plain JSON data (what
``graspchain eval population`` reports per object).
"""

from __future__ import annotations

import hashlib
import importlib
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from graspchain.errors import InputError

SPLITS = ("train", "val", "test")
SPLIT_SHARES = (0.6, 0.2, 0.2)

TASK_MODULES = {
    "pour": "sim.objects.populations.pour",
    "reactive": "sim.objects.populations.reactive",
    "stability": "sim.objects.populations.tactile",
    "sheet": "sim.objects.populations.sheets",
}
"""The population module of each task; each defines ``POPULATION``."""


@dataclass(frozen=True)
class Population:
    """A named distribution of objects for ``task``; ``draw(rng, name) -> (spec, params)``."""

    name: str
    task: str
    draw: Callable[[np.random.Generator, str], tuple[Any, dict]]
    description: str


@dataclass(frozen=True)
class Member:
    """Member ``index`` of ``population``: its split, spec and drawn parameters (JSON data)."""

    population: str
    index: int
    split: str
    spec: Any
    params: dict

    @property
    def name(self) -> str:
        return self.spec.name


def _unit(population: str, index: int, purpose: str) -> int:
    """A 64-bit integer from the hash of ``(population, index, purpose)``."""
    digest = hashlib.sha256(f"{population}/{index}/{purpose}".encode()).digest()
    return int.from_bytes(digest[:8], "little")


def split_of(population: str, index: int) -> str:
    """The split (``train``, ``val`` or ``test``) of member ``index`` of ``population``."""
    u = _unit(population, index, "split") / 2.0**64
    edges = np.cumsum(SPLIT_SHARES)
    return SPLITS[int(np.searchsorted(edges, u, side="right"))]


def population(task: str) -> Population:
    """The population of ``task`` (one of :data:`TASK_MODULES`)."""
    if task not in TASK_MODULES:
        raise InputError(f"unknown task {task!r}: expected one of {', '.join(TASK_MODULES)}")
    return importlib.import_module(TASK_MODULES[task]).POPULATION


def member(pop: Population, index: int) -> Member:
    """Member ``index`` (>= 0) of ``pop``, named ``<population>-<index:04d>``."""
    if index < 0:
        raise InputError(f"population index: expected a non-negative integer, got {index}")
    rng = np.random.default_rng(_unit(pop.name, index, "draw"))
    spec, params = pop.draw(rng, f"{pop.name}-{index:04d}")
    return Member(pop.name, index, split_of(pop.name, index), spec, params)


def members(pop: Population, split: str, n: int, start: int = 0) -> list[Member]:
    """The first ``n`` members of ``split`` with index ``>= start``, in index order."""
    if split not in SPLITS:
        raise InputError(f"split: expected one of {', '.join(SPLITS)}, got {split!r}")
    if n < 1:
        raise InputError(f"n: expected a positive number of objects, got {n}")
    out, index = [], start
    while len(out) < n:
        if split_of(pop.name, index) == split:
            out.append(member(pop, index))
        index += 1
    return out
