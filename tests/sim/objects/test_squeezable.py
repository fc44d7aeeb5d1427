"""Squeezable bottles: the wall law, its measured force-deflection, the squirt limit, mass."""

from __future__ import annotations

import numpy as np
import pytest

from graspchain.errors import InputError
from sim.objects.squeezable import SEED001_BOTTLES, WallModel, measure_force_deflection, squeezable


def test_wall_law_is_linear_then_gives_way():
    wall = WallModel()
    k = 2000.0
    d = np.array([0.0, 0.002, wall.buckle_deflection_m, wall.buckle_deflection_m + 0.004])
    f = wall.force(d, k)
    assert f[0] == pytest.approx(wall.preload_n)
    assert f[1] == pytest.approx(wall.preload_n + k * 0.002)
    post_slope = (f[3] - f[2]) / 0.004
    assert post_slope == pytest.approx(wall.post_ratio * k)
    assert post_slope < 0.5 * k  # the wall gives way beyond buckling


def test_measured_force_deflection_matches_the_law(world):
    bottle = squeezable("bottle-a")
    wall, k = bottle.wall, bottle.stiffness_npm
    expected = np.array([0.25, 0.5, 0.9]) * wall.buckle_deflection_m
    d = measure_force_deflection(world, bottle, wall.force(expected, k))
    np.testing.assert_allclose(d, expected, atol=0.0005)


def test_squeezing_past_buckling_squirts(world):
    bottle = squeezable("bottle-a")
    wall, k = bottle.wall, bottle.stiffness_npm
    f_big = float(wall.force(wall.squirt_deflection_m, k)) * 1.15
    d = measure_force_deflection(world, bottle, [f_big])
    assert d[0] > wall.squirt_deflection_m


@pytest.mark.parametrize("name", SEED001_BOTTLES)
def test_presets_keep_mass_and_com(name):
    bottle = squeezable(name)
    mc, core_com, _, ms, coms = bottle.mass_layout()
    M, com, _ = bottle.bottle.mass_properties()
    assert mc + ms * len(coms) == pytest.approx(M)
    np.testing.assert_allclose((mc * core_com + ms * coms.sum(axis=0)) / M, com, atol=1e-9)
    assert len(coms) == bottle.wall.rings * bottle.wall.sectors


def test_bottle_stands_and_rests(world):
    placed = squeezable("bottle-b").build(world.bullet, [0.1, 0.0, 0.0005], 0.4)
    world.add_step_hook(placed.update)
    world.run(0.5)
    pos, orn = placed.pose()
    assert abs(pos[2]) < 0.002 and placed.deflections().max() < 0.0005


def test_not_a_bottle_is_an_input_error():
    with pytest.raises(InputError):
        squeezable("cola-can")


def test_squirt_limit_reads_the_sustained_dent_not_a_one_step_blip(world):
    """A stave knocked in for one step (a contact-solver transient) leaves the sustained dent
    small; a held squeeze (the probe at constant force) drives it past the limit."""
    bottle = squeezable("juice-box")
    placed = bottle.build(world.bullet, [0.0, 0.0, 0.0005], visual=False)
    world.add_step_hook(placed.update)
    world.run(0.1)
    world.bullet.resetJointState(placed.body, 0, -0.007)
    world.run(0.3)
    assert placed.max_deflection_m > 0.0065
    assert placed.max_dent_m < 0.5 * placed.max_deflection_m


def test_sustained_squeeze_passes_the_squirt_limit(world):
    bottle = squeezable("bottle-a")
    placed = bottle.build(world.bullet, [0.0, 0.0, 0.0005], visual=False)
    world.add_step_hook(lambda: world.bullet.resetJointState(placed.body, 0, -0.009))
    world.add_step_hook(placed.update)
    world.run(0.3)
    assert placed.max_dent_m > bottle.wall.squirt_deflection_m
