"""sheet-v1: deterministic draws inside the documented ranges, object files, and sheets that rest."""

import numpy as np
import pytest

from sim.objects.base import base_pose
from sim.objects.files import load_object, to_toml
from sim.objects.populations import member, members, population
from sim.objects.populations import sheets
from sim.world import World, WorldConfig


def test_draws_are_deterministic_and_inside_the_ranges():
    a = sheets.draw(np.random.default_rng(5), "s")
    assert a == sheets.draw(np.random.default_rng(5), "s")
    assert a != sheets.draw(np.random.default_rng(6), "s")
    pop = population("sheet")
    assert pop is sheets.POPULATION and pop.name == "sheet-v1"
    rows = [member(pop, i) for i in range(300)]
    for m in rows:
        length, width, thick = m.spec.size_m
        p = m.params
        assert (p["length_m"], p["width_m"], p["thickness_m"]) == (length, width, thick)
        assert 0.040 <= length <= 0.130 and 0.030 <= width <= min(0.070, length)
        assert 0.0003 <= thick <= 0.012
        assert 0.001 <= p["mass_kg"] == m.spec.mass <= 0.030
        lo, hi = sheets.density_bounds(thick)
        assert lo * 0.97 <= p["density_kg_m3"] <= hi * 1.03  # rounding of mass and sizes
        assert 0.3 <= p["friction"] == m.spec.lateral_friction <= 0.8
        assert p["pattern"] == m.spec.pattern in sheets.PATTERNS
    lengths = [m.spec.size_m[0] for m in rows]
    thick = [m.spec.size_m[2] for m in rows]
    assert min(lengths) < 0.05 and max(lengths) > 0.12  # wider than the presets (48-110 mm)
    assert min(thick) < 0.0005 and max(thick) > 0.008
    assert {m.split for m in rows} == {"train", "val", "test"}


def test_density_bounds_hold_the_presets():
    from sim.objects import get

    for name in ("business-card", "ptp-sheet", "pillbox", "pattern-sheet", "ptp-sheet-2"):
        spec = get(name)
        length, width, thick = spec.size_m
        lo, hi = sheets.density_bounds(thick)
        assert lo <= spec.mass / (length * width * thick) <= hi, name


def test_members_round_trip_through_object_files(tmp_path):
    for m in members(population("sheet"), "val", 3):
        path = tmp_path / f"{m.name}.toml"
        path.write_text(to_toml(m.spec))
        assert load_object(path) == m.spec


@pytest.mark.parametrize("index", [0, 1])
def test_member_builds_and_rests_flat_on_the_table(index):
    from sim.tasks.sheet import SheetTaskConfig

    spec = member(population("sheet"), index).spec
    world = World(WorldConfig(timestep_s=SheetTaskConfig().timestep_for(spec.size_m[2])), seed=0)
    try:
        world.reset(0)
        body = spec.build(world.bullet, [0.0, 0.0, 0.0002])
        world.run(0.5)
        (x, y, z), _ = base_pose(world.bullet, body)
        lin, _ = world.bullet.getBaseVelocity(body)
        assert z == pytest.approx(0.0, abs=5e-5) and np.linalg.norm(lin) < 1e-3
        assert world.bullet.getDynamicsInfo(body, -1)[0] == pytest.approx(spec.mass)
    finally:
        world.close()
