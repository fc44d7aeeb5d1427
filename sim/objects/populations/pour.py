"""``pour-v1``: squeezable bottles for the pour task (seed 001), wider than the six presets.

Each member is a :class:`~sim.objects.squeezable.SqueezableBottle` (default wall model) around a
drawn :class:`~sim.objects.bottle.BottleSpec`. Lengths m, masses kg, stiffness N/m. Draws, in
this order from the member's generator (the presets' values in brackets):

| parameter | distribution | physical reason |
|---|---|---|
| material | PET with p 0.8, else carton | most pourable household bottles are PET; cartons (juice, milk) are the stiff, smoother exception (preset: 5 PET, 1 carton) |
| shape | PET: straight, groove or waist, 1/3 each; carton: straight | blow-moulded PET bottles come plain, with a label groove or with a grip waist; a carton bottle has a straight body |
| grasp radius | uniform 19-44 mm [22.5-38 mm] | the narrowest body radius between 10 and 70 % of the height: 19 mm is the grip waist of a slim 0.25-0.33 l bottle, 44 mm the body of a 1.5 l bottle (88 mm across, still inside the Hey-5 hand's span); about 35 % of draws lie outside the global model's training radii |
| waist depth, half width | groove: 1.5-4 mm deep, 6-11 mm half width; waist: 3-10 mm deep, 25-45 mm half width [groove 2.5 mm / 8-9 mm, waist 2.5-10.5 mm / 35-45 mm] | a label groove is a shallow ring rib; a grip waist is a long dip a hand fits into; the base radius is the grasp radius plus the depth |
| waist height | 0.38-0.50 of the height [0.44-0.51] | grips and grooves sit just below the middle of the body |
| height | (2 x base radius) x aspect 2.2-4.2, clipped to 0.14-0.32 m [0.20-0.255 m] | bottles are 2-4 times as tall as wide (0.5 l: 66 mm x 215 mm, aspect 3.3) |
| shoulder height | 0.70-0.80 of the height [0.70-0.83] | where the body tapers to the neck (at or above 70 %, so the grasp band ends on the body) |
| neck radius, neck length | 12-16.5 mm, 15-26 mm [13.5-16 mm, 15-22 mm] | 26-33 mm closures and their finish |
| fill level | uniform 0.25-1.0 of the capacity [0.5-0.8] | a bottle part poured to full; the liquid is water (1000 kg/m3) |
| wall stiffness (finger patch) | PET log-uniform 450-1600 N/m [700-1100]; carton log-uniform 1800-4000 N/m [2500] | PET wall stiffness grows with wall thickness (lightweight 0.25 mm to 0.45 mm walls) and falls with radius; coated carton board is several times stiffer |
| friction (pads) | PET 0.45-0.90 [0.7]; carton 0.40-0.70 [0.55] | dry to damp PET against rubber pads; coated carton is smoother |
| shell mass | areal density x 2 pi R H: PET 0.40-0.60 kg/m2, carton 0.60-0.90 kg/m2 [0.48-0.66] | a 0.3-0.45 mm PET wall at 1380 kg/m3; carton board with its coating |
| colour | each RGB channel 0.5-0.95 | pale tinted PET and printed cartons, as the presets |

Every member's ``params`` also holds the derived grasp height, filled mass (kg), capacity (l)
and ``in_training_radii``: whether the true grasp radius lies inside the grasp radii the shipped
global model (``trained/global-bo.npz``) was trained on, the range of the perceived radii in
its JSON sidecar (``meta.radii``: 22.2-38.4 mm for the committed model).
"""

from __future__ import annotations

import functools

import numpy as np

from graspchain.io import read_json
from graspchain.paths import TRAINED_DIR
from sim.objects.bottle import BottleSpec
from sim.objects.populations import Population
from sim.objects.squeezable import SqueezableBottle

GLOBAL_MODEL_SIDECAR = TRAINED_DIR / "global-bo.json"
GRASP_RADIUS_M = (0.019, 0.044)
SHAPES = ("straight", "groove", "waist")


@functools.cache
def training_radii_m() -> tuple[float, float]:
    """``(min, max)`` grasp radius (m) of the shipped global model's training trials (its
    sidecar's ``meta.radii``, the perceived radii the model was fitted on)."""
    radii = read_json(GLOBAL_MODEL_SIDECAR, "global model sidecar")["meta"]["radii"]
    return float(min(radii)), float(max(radii))


def _log_uniform(rng: np.random.Generator, lo: float, hi: float) -> float:
    return float(np.exp(rng.uniform(np.log(lo), np.log(hi))))


def draw(rng: np.random.Generator, name: str) -> tuple[SqueezableBottle, dict]:
    """One squeezable bottle of ``pour-v1`` and its parameters (see the module docstring)."""
    carton = bool(rng.uniform() < 0.2)
    shape = "straight" if carton else SHAPES[int(rng.integers(3))]
    r_grasp = rng.uniform(*GRASP_RADIUS_M)
    if shape == "groove":
        depth, half = rng.uniform(0.0015, 0.004), rng.uniform(0.006, 0.011)
    elif shape == "waist":
        depth, half = rng.uniform(0.003, 0.010), rng.uniform(0.025, 0.045)
    else:
        depth, half = 0.0, 0.0
    base_r = r_grasp + depth
    height = float(np.clip(2 * base_r * rng.uniform(2.2, 4.2), 0.14, 0.32))
    shoulder = height * rng.uniform(0.70, 0.80)
    waist_frac = rng.uniform(0.38, 0.50)
    neck_r = min(rng.uniform(0.012, 0.0165), base_r - 0.004)
    neck_h = rng.uniform(0.015, 0.026)
    fill = rng.uniform(0.25, 1.0)
    stiffness = _log_uniform(rng, 1800.0, 4000.0) if carton else _log_uniform(rng, 450.0, 1600.0)
    friction = rng.uniform(0.40, 0.70) if carton else rng.uniform(0.45, 0.90)
    areal = rng.uniform(0.60, 0.90) if carton else rng.uniform(0.40, 0.60)
    rgba = (*np.round(rng.uniform(0.5, 0.95, 3), 3).tolist(), 1.0)

    waist = {}
    if shape != "straight":
        fillet = 0.004
        lo, hi = fillet + half + 0.002, shoulder - half - 0.002
        zc = float(np.clip(height * waist_frac, lo, hi))
        waist = dict(waist_radius_m=round(r_grasp, 5), waist_height_m=round(zc, 4),
                     waist_half_width_m=round(half, 4))
    bottle = BottleSpec(
        name=name, height_m=round(height, 4), base_radius_m=round(base_r, 5),
        shoulder_height_m=round(shoulder, 4), neck_radius_m=round(neck_r, 4), neck_height_m=round(neck_h, 4),
        empty_mass_kg=round(areal * 2 * np.pi * base_r * height, 4), fill_level=round(fill, 3),
        wall_stiffness_npm=round(stiffness, 1), material="carton" if carton else "pet",
        lateral_friction=round(friction, 3), rgba=rgba, notes=f"population pour-v1: {shape}", **waist)
    spec = SqueezableBottle(bottle)
    zg, rg = bottle.grasp_point()
    lo_r, hi_r = training_radii_m()
    params = {
        "material": bottle.material, "shape": shape, "grasp_radius_m": round(rg, 5),
        "grasp_height_m": round(zg, 4), "base_radius_m": bottle.base_radius_m,
        "waist_depth_m": round(bottle.base_radius_m - bottle.waist_radius_m, 5) if waist else 0.0,
        "waist_half_width_m": bottle.waist_half_width_m, "height_m": bottle.height_m,
        "fill_level": bottle.fill_level, "mass_kg": round(bottle.mass_kg, 4),
        "capacity_l": round(bottle.capacity_m3 * 1000, 3), "wall_stiffness_npm": bottle.wall_stiffness_npm,
        "friction": bottle.lateral_friction, "in_training_radii": bool(lo_r <= rg <= hi_r),
    }
    return spec, params


POPULATION = Population(
    name="pour-v1", task="pour", draw=draw,
    description="squeezable PET and carton bottles: grasp radius 19-44 mm (straight, groove or waist), "
                "height 0.14-0.32 m, fill 0.25-1, wall 450-4000 N/m, friction 0.40-0.90")
