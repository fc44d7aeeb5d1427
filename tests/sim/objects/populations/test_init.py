from collections import Counter

import numpy as np
import pytest

from graspchain.errors import InputError
from sim.objects.bottle import BottleSpec
from sim.objects.populations import SPLITS, Population, member, members, population, split_of
from sim.objects.registry import random_bottle


def _draw(rng, name):
    spec = random_bottle(rng, name)
    return spec, {"radius_m": round(spec.base_radius_m, 4)}


POP = Population(name="test-bottles-v1", task="pour", draw=_draw, description="random PET bottles")


def test_split_shares_and_stability():
    counts = Counter(split_of(POP.name, i) for i in range(5000))
    assert set(counts) == set(SPLITS)
    assert abs(counts["train"] / 5000 - 0.6) < 0.03 and abs(counts["test"] / 5000 - 0.2) < 0.03
    # the split is a pure function of (population, index): another name gives another split
    assert [split_of("test-bottles-v1", i) for i in range(40)] == [split_of(POP.name, i) for i in range(40)]
    assert [split_of("test-bottles-v2", i) for i in range(40)] != [split_of(POP.name, i) for i in range(40)]


def test_members_are_drawn_not_picked_and_repeat_exactly():
    a = members(POP, "test", 5)
    b = members(POP, "test", 5)
    assert [m.index for m in a] == [m.index for m in b] and [m.spec for m in a] == [m.spec for m in b]
    assert all(m.split == "test" for m in a) and all(isinstance(m.spec, BottleSpec) for m in a)
    assert a[0].name == f"test-bottles-v1-{a[0].index:04d}"
    assert len({m.spec.base_radius_m for m in a}) == 5  # each index its own draw
    # a member drawn alone equals the same member in a list; start skips lower indices
    assert member(POP, a[2].index).spec == a[2].spec
    assert [m.index for m in members(POP, "test", 3, start=a[1].index)] == [m.index for m in a[1:4]]
    # the draw does not depend on the split a list was made for
    assert member(POP, a[0].index).params == {"radius_m": round(a[0].spec.base_radius_m, 4)}
    rng_free = member(POP, 0).spec
    assert rng_free == member(POP, 0).spec and isinstance(np.float64(rng_free.height_m), np.floating)


def test_bad_requests():
    with pytest.raises(InputError, match="split"):
        members(POP, "holdout", 3)
    with pytest.raises(InputError, match="positive"):
        members(POP, "val", 0)
    with pytest.raises(InputError, match="unknown task 'cook'"):
        population("cook")
