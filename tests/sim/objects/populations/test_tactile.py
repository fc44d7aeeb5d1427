import numpy as np
import pytest

from sim.objects import BottleSpec, BoxSpec, FrustumSpec
from sim.objects.base import base_pose
from sim.objects.files import load_object, to_toml
from sim.objects.populations import member, members, population
from sim.objects.populations import tactile

POP = population("stability")


def test_population_is_registered():
    assert POP is tactile.POPULATION and POP.name == "stability-v1" and POP.task == "stability"


def test_draws_are_deterministic():
    a, b = member(POP, 7), member(POP, 7)
    assert a.spec == b.spec and a.params == b.params and a.split == b.split
    assert member(POP, 8).params != a.params


def test_ranges_respected():
    kinds, fragile = set(), 0
    for i in range(150):
        m = member(POP, i)
        p, spec = m.params, m.spec
        kinds.add(p["kind"])
        assert tactile.HALF_WIDTH_M[0] <= p["half_width_m"] <= tactile.HALF_WIDTH_M[1]
        assert tactile.FRICTION[0] <= p["lateral_friction"] <= tactile.FRICTION[1]
        assert spec.lateral_friction == p["lateral_friction"] and spec.mass_kg == pytest.approx(p["weight_kg"], abs=1e-4)
        assert 0.0099 <= p["weight_kg"] <= 0.3501
        if p["crush_limit_n"] is not None:
            fragile += 1
            assert tactile.CRUSH_N[0] <= p["crush_limit_n"] <= tactile.CRUSH_N[1]
        assert spec.crush_limit_n == p["crush_limit_n"]
        if isinstance(spec, BoxSpec):
            assert min(spec.size_m[:2]) / 2 == pytest.approx(p["half_width_m"])
            assert max(spec.size_m[:2]) >= 1.2 * min(spec.size_m[:2]) - 1e-4
        elif isinstance(spec, FrustumSpec):
            assert float(spec.radius_at(spec.height_m / 2)) == pytest.approx(p["half_width_m"], abs=2e-4)
        else:
            assert isinstance(spec, BottleSpec) and 0.0 <= spec.fill_level <= 1.0
        assert all(isinstance(v, (int, float, str)) or v is None for v in p.values())
    assert kinds == set(tactile.KINDS)
    assert 0.25 < fragile / 150 < 0.55
    assert {m.split for m in members(POP, "test", 3)} == {"test"}


def test_round_trips_through_an_object_file(tmp_path):
    for i in range(12):
        spec = member(POP, i).spec
        path = tmp_path / f"{spec.name}.toml"
        path.write_text(to_toml(spec))
        assert load_object(path) == spec


def test_one_of_each_kind_builds_and_settles(world):
    """One member of each kind stands on the table where it was put, upright, after 1 s."""
    seen = {}
    for i in range(60):
        m = member(POP, i)
        seen.setdefault(m.params["kind"], m.spec)
    bodies = [spec.build(world.bullet, [0.15 * x, 0.0, 0.0]) for x, spec in enumerate(seen.values())]
    world.run(1.0)
    for x, body in enumerate(bodies):
        pos, orn = base_pose(world.bullet, body)
        assert np.allclose(pos, [0.15 * x, 0.0, 0.0], atol=2e-3)
        roll, pitch, _ = world.bullet.getEulerFromQuaternion(orn.tolist())
        assert abs(roll) < 0.02 and abs(pitch) < 0.02
