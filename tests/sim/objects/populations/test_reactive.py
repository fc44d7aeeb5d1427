"""reactive-v1: deterministic draws inside the documented ranges; members build, settle and
round-trip through object files."""

import numpy as np
import pytest

from sim.objects.files import load_object, to_toml
from sim.objects.populations import member, members, population
from sim.objects.populations.reactive import POPULATION
from sim.objects.primitives import BoxSpec, FrustumSpec
from sim.world import World, WorldConfig


def test_registered_and_deterministic():
    assert population("reactive") is POPULATION and POPULATION.name == "reactive-v1"
    a, b = member(POPULATION, 7), member(POPULATION, 7)
    assert a.spec == b.spec and a.params == b.params and a.name == "reactive-v1-0007"
    assert member(POPULATION, 8).spec != a.spec


def test_ranges_respected():
    ms = members(POPULATION, "train", 40)
    for m in ms:
        s, p = m.spec, m.params
        assert 0.2 <= s.total_mass_kg <= 1.0 and p["total_mass_kg"] == s.total_mass_kg
        assert 0.05 <= s.grasp_width_m <= 0.09
        assert 0.3 <= s.lateral_friction <= 0.8 and 1e4 <= s.contact_stiffness_npm <= 8e4
        assert 0 < p["fill"] <= 0.95 and s.contents.moving_mass_kg < s.total_mass_kg
        assert 0 < s.grasp_height_m < s.height_m
        assert (s.crush_limit_n is not None) == p["fragile"]
        if p["fragile"]:
            assert 8 <= s.crush_limit_n <= 20 and s.total_mass_kg <= 0.5
        if p["kind"] == "box":
            assert isinstance(s.container, BoxSpec)
        else:
            assert isinstance(s.container, FrustumSpec)
            assert (s.container.top_radius_m == s.container.bottom_radius_m) == (p["kind"] == "cylinder")
        assert all(isinstance(v, (int, float, str, bool)) for v in p.values())
    assert {m.params["kind"] for m in ms} == {"box", "cup", "cylinder"}
    assert {m.params["contents"] for m in ms} == {"liquid", "grain"}
    assert max(m.spec.total_mass_kg for m in ms) > 0.8 and any(m.params["fragile"] for m in ms)


@pytest.mark.parametrize("index", [0, 1, 3])  # a cylinder, a box, a cup
def test_member_builds_settles_and_round_trips(index, tmp_path):
    spec = member(POPULATION, index).spec
    path = tmp_path / "m.toml"
    path.write_text(to_toml(spec))
    assert load_object(path) == spec
    w = World(WorldConfig(timestep_s=1 / 280))
    try:
        obj = spec.spawn(w, [0.0, 0.0, 0.0])
        b = w.bullet
        total = sum(b.getDynamicsInfo(obj.body, link)[0] for link in range(-1, b.getNumJoints(obj.body)))
        assert total == pytest.approx(spec.total_mass_kg, abs=0.005)
        w.run(1.0)
        pos, orn = obj.pose()
        assert abs(pos[2]) < 0.002
        assert np.degrees(abs(np.asarray(b.getEulerFromQuaternion(orn))).max()) < 1.0
    finally:
        w.close()
