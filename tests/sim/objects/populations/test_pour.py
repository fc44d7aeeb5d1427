"""The pour-v1 population: deterministic draws within the documented ranges, object files, physics."""

from __future__ import annotations

import numpy as np
import pytest

from graspchain.io import read_json
from sim.objects.files import load_object, to_toml
from sim.objects.populations import member, population
from sim.objects.populations.pour import GLOBAL_MODEL_SIDECAR, GRASP_RADIUS_M, POPULATION, training_radii_m
from sim.objects.squeezable import SqueezableBottle

DRAWS = [member(POPULATION, i) for i in range(150)]


def test_population_is_registered_for_the_pour_task():
    assert population("pour") is POPULATION and POPULATION.name == "pour-v1" and POPULATION.task == "pour"


def test_draws_are_deterministic():
    for i in (0, 7, 33):
        a, b = member(POPULATION, i), member(POPULATION, i)
        assert a.spec == b.spec and a.params == b.params and a.name == f"pour-v1-{i:04d}"
    assert DRAWS[0].spec != DRAWS[1].spec


def test_draws_respect_the_documented_ranges():
    for m in DRAWS:
        p, b = m.params, m.spec.bottle
        assert isinstance(m.spec, SqueezableBottle)
        assert GRASP_RADIUS_M[0] - 1e-5 <= p["grasp_radius_m"] <= GRASP_RADIUS_M[1] + 1e-5
        assert 0.14 <= p["height_m"] <= 0.32 and 0.25 <= p["fill_level"] <= 1.0
        if p["material"] == "carton":
            assert p["shape"] == "straight" and 1800 <= p["wall_stiffness_npm"] <= 4000
            assert 0.40 <= p["friction"] <= 0.70
        else:
            assert p["material"] == "pet" and 450 <= p["wall_stiffness_npm"] <= 1600
            assert 0.45 <= p["friction"] <= 0.90
        depth = {"straight": (0.0, 0.0), "groove": (0.0015, 0.004), "waist": (0.003, 0.010)}[p["shape"]]
        assert depth[0] - 1e-5 <= p["waist_depth_m"] <= depth[1] + 1e-5
        zg, rg = b.grasp_point()  # the grasp is on the body, at the drawn radius
        assert rg == pytest.approx(b.waist_radius_m or b.base_radius_m, abs=2e-4)
        assert p["mass_kg"] == pytest.approx(b.mass_kg, abs=1e-4)
        assert all(isinstance(v, (int, float, str)) for v in p.values())
    shapes = {(m.params["material"], m.params["shape"]) for m in DRAWS}
    assert shapes == {("pet", "straight"), ("pet", "groove"), ("pet", "waist"), ("carton", "straight")}


def test_in_training_radii_reads_the_global_models_sidecar():
    radii = read_json(GLOBAL_MODEL_SIDECAR)["meta"]["radii"]
    lo, hi = training_radii_m()
    assert (lo, hi) == (min(radii), max(radii)) and 0.022 < lo < 0.023 and 0.038 < hi < 0.039
    flags = [m.params["in_training_radii"] for m in DRAWS]
    for m, inside in zip(DRAWS, flags):
        assert inside == (lo <= m.params["grasp_radius_m"] <= hi)
    assert 0.2 < 1 - np.mean(flags) < 0.5  # some members inside the training radii, some outside


def test_members_round_trip_through_object_files(tmp_path):
    for m in DRAWS[:6]:
        path = tmp_path / f"{m.name}.toml"
        path.write_text(to_toml(m.spec))
        assert load_object(path) == m.spec


def test_members_build_and_settle_upright(world):
    picks = {}
    for m in DRAWS:
        picks.setdefault((m.params["material"], m.params["shape"]), m)
    bodies = []
    for x, m in zip((-0.15, -0.05, 0.05, 0.15), picks.values()):
        placed = m.spec.build(world.bullet, [x, 0.0, 0.0005], 0.3, visual=False)
        world.add_step_hook(placed.update)
        bodies.append(placed)
    world.run(0.5)
    for placed in bodies:
        pos, orn = placed.pose()
        tilt = np.degrees(np.arccos(np.clip(world.bullet.getMatrixFromQuaternion(orn)[8], -1, 1)))
        assert abs(pos[2]) < 0.003 and tilt < 2.0
