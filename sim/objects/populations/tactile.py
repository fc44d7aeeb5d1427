"""``stability-v1``: objects for the three-fingertip impedance hand (seed 002's task), beyond its four.

The GMM was trained on four objects (cola can, food box, box, cup; ``sim.objects.registry``) at
the Table I weights 10-155 g and frictions 0.5-0.6. A member is one rigid object held at its
centre-of-mass height by the tripod; its ``mass`` is the weight the grasp must end up holding
(the task fills it up to that weight, :mod:`grasping.stability.population`). Per member, in
this order from the member's generator:

| parameter | distribution | why |
|---|---|---|
| ``kind`` | box 0.3, cylinder 0.25, frustum 0.25, bottle 0.2 | the trained kinds' families and a new one (a bottle: grasp on a curved, COM-dependent section) |
| grasp half-width ``half_width_m`` | U(0.018, 0.045) m | the tripod's 15 mm fingertips need a half-width above ~17 mm for the lateral fingers to stay on the face; above ~45 mm the rest lengths leave the hand's reach; trained 20-38 mm |
| ``height_m`` | U(0.06, 0.22) m (bottles U(0.14, 0.24)) | from a yoghurt cup to a tall carton; the grasp height (the COM) stays above the 30 mm fingertip diameter |
| box: other side | half-width x U(1.2, 2.5) | cereal / tea / milk cartons; at least 1.2 x so the fingers 1-2 fit side by side on the wide face |
| frustum: ``top/bottom`` radius ratio | U(0.7, 1.45) | tapered vases and bottles-in-sleeve (< 1) to drinking cups (> 1; the trained cup is 1.36) |
| bottle | straight body, shoulder at U(0.62, 0.75) x height, neck radius U(0.4, 0.55) x body, empty U(15, 35) g, fill from the weight | PET / glass-free plastic bottles of 0.15-1.4 l |
| weight (``mass``) | log-uniform [10, 350] g (bottles: empty mass + the water the drawn weight asks for, capped at full) | the trained 10-155 g and beyond (about a quarter of the draws above 155 g): a can refilled, a full 0.33 l bottle |
| ``lateral_friction`` | U(0.3, 0.9) | glossy coated cardboard or wet plastic (0.3) to paper and rubberised coatings (0.9); trained 0.5-0.6 |
| fragile | probability 0.4 | thin-walled paper / PET / cardboard objects; the rest are sturdy (``crush_limit_n`` None) |
| ``crush_limit_n`` (fragile) | log-uniform [2, 10] N per fingertip | a 15 mm fingertip dents a thin paper cup or a 0.2 mm PET wall at a few newtons; a carton buckles near 10 N; holding 155 g at friction 0.5 takes about 1 N per fingertip, so the limit leaves room for a careful grasp but not for a stiff one |

Colours are drawn too (render only). Nothing here is picked by hand; a change is ``stability-v2``.
"""

from __future__ import annotations

import math

import numpy as np

from sim.objects.bottle import BottleSpec
from sim.objects.populations import Population
from sim.objects.primitives import BoxSpec, FrustumSpec

KINDS = ("box", "cylinder", "frustum", "bottle")
KIND_P = (0.3, 0.25, 0.25, 0.2)
HALF_WIDTH_M = (0.018, 0.045)
HEIGHT_M = (0.06, 0.22)
BOTTLE_HEIGHT_M = (0.14, 0.24)
BOX_ASPECT = (1.2, 2.5)
FRUSTUM_RATIO = (0.7, 1.45)
WEIGHT_KG = (0.010, 0.350)
FRICTION = (0.3, 0.9)
FRAGILE_P = 0.4
CRUSH_N = (2.0, 10.0)


def _log_uniform(rng: np.random.Generator, lo: float, hi: float) -> float:
    return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))


def draw(rng: np.random.Generator, name: str):
    """One member (see the module doc): ``(spec, params)``, params in SI units."""
    kind = str(rng.choice(KINDS, p=KIND_P))
    r = round(float(rng.uniform(*HALF_WIDTH_M)), 4)
    h = round(float(rng.uniform(*(BOTTLE_HEIGHT_M if kind == "bottle" else HEIGHT_M))), 3)
    shape_u = float(rng.uniform())  # box aspect, frustum taper or bottle shoulder, by kind
    weight = round(_log_uniform(rng, *WEIGHT_KG), 4)
    mu = round(float(rng.uniform(*FRICTION)), 3)
    fragile = bool(rng.uniform() < FRAGILE_P)
    crush = round(_log_uniform(rng, *CRUSH_N), 2) if fragile else None
    rgba = tuple(round(float(c), 3) for c in rng.uniform(0.2, 0.95, 3)) + (1.0,)
    common = dict(name=name, lateral_friction=mu, rgba=rgba, crush_limit_n=crush, notes=f"stability-v1 {kind}")
    params = {"kind": kind, "half_width_m": r, "height_m": h}
    if kind == "box":
        other = round(r * (BOX_ASPECT[0] + shape_u * (BOX_ASPECT[1] - BOX_ASPECT[0])), 4)
        spec = BoxSpec(size_m=(2 * r, 2 * other, h), mass=weight, **common)
        params["other_half_m"] = other
    elif kind in ("cylinder", "frustum"):
        ratio = 1.0 if kind == "cylinder" else round(FRUSTUM_RATIO[0] + shape_u * (FRUSTUM_RATIO[1] - FRUSTUM_RATIO[0]), 3)
        # the grasp half-width is the radius at mid height (about the COM): bottom and top around it
        bottom = round(2 * r / (1 + ratio), 4)
        spec = FrustumSpec(height_m=h, bottom_radius_m=bottom, top_radius_m=round(bottom * ratio, 4), mass=weight,
                           **common)
        params["top_bottom_ratio"] = ratio
    else:
        empty = round(float(rng.uniform(0.015, 0.035)), 4)
        shell = BottleSpec(height_m=h, base_radius_m=r, shoulder_height_m=round(h * (0.62 + 0.13 * shape_u), 3),
                           neck_radius_m=round(r * float(rng.uniform(0.4, 0.55)), 4),
                           neck_height_m=round(h * 0.1, 3), empty_mass_kg=empty, fill_level=1.0, **common)
        fill = round(float(np.clip((weight - empty) / shell.liquid_mass_kg, 0.0, 1.0)), 3)
        spec = shell.replace(fill_level=fill)
        weight = round(float(spec.mass_kg), 4)
        params.update(empty_mass_kg=empty, fill_level=fill)
    params.update(weight_kg=weight, lateral_friction=mu, crush_limit_n=crush)
    return spec, params


POPULATION = Population(
    name="stability-v1", task="stability", draw=draw,
    description="boxes, cylinders, frusta and bottles of half-width 18-45 mm for the impedance hand, weights "
                "10-350 g (log-uniform), friction 0.3-0.9, 40 % fragile with a 2-10 N fingertip crush limit")
