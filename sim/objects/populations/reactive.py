"""``reactive-v1``: filled containers for seed 000's reactive grasping (:class:`~sim.objects.contents.FilledSpec`).

Each member is a container with moving contents (the pendulum-and-heave model of
:mod:`sim.objects.contents`), its container a rigid spec of its own (no file on disk). The
seed's four objects (a 310 g paper cup of grain, a 600 g water bottle, 660 g and 800 g half
filled cartons) span cups, bottles and cartons of 0.3-0.8 kg; the population is wider in every
respect. All lengths in m, masses in kg, SI units. Per member, in this order of draws:

- ``kind`` (box 40 %, cup 30 %, cylinder 30 %): cartons and food boxes, paper and plastic cups
  (a frustum widening upwards), cans and jars (equal radii).
- ``contents``: liquid (60 %; water, density 1000 kg/m3) or grain (40 %; rice, chickpeas,
  bulk density 750-850 kg/m3).
- ``fragile`` (cups 60 %, others 15 %: paper cups, thin PET and foil pouches) with
  ``crush_limit_n`` 8-20 N on one pad (the preset cup: 14 N).
- ``shell_mass_kg`` 0.01-0.04 (a paper cup 10 g, a carton 30 g, a can 40 g).
- shape (below) and ``total_mass_kg`` uniform in 0.2-1.0 kg (the seed's objects: 0.31-0.8 kg;
  cups and fragile members 0.2-0.5 kg: a cup holds 0.3-0.6 l, a thin wall does not carry a
  kilogram): the shape is drawn again (up to 20 times, then the mass too) until the contents
  fit (shell + at most 95 % of the volume filled), so heavy members are large ones.
  ``fill`` is the contents' share of the volume.
- shape: box width across the grasp axis 50-90 mm, depth 50-100 mm, height 120-260 mm (from a
  soup carton to a 2 l milk carton; the presets are 71 and 95 mm wide); cup bottom radius
  22-32 mm, top 5-12 mm wider, height 80-140 mm (the preset: 27/40 mm, 95 mm); cylinder radius
  25-42 mm, height 80-250 mm. Widths stay under 90 mm so that the RG2's 110 mm opens 10 mm
  on each side.
- the moving part of the contents: liquid 35-60 % of the contents' mass (the presets: 45-55 %
  of the water), grain 25-45 % (the preset cup's grain: 63 % of the contents, most of it
  packed); the pivot at the contents' surface (``fill`` x height, at least 40 % of the height);
  the pendulum 50-90 % of the width for a liquid (slosh of the first mode spans the
  container), 25-45 % for grain, at most 80 % of the pivot height; swing limits 0.5-0.7 rad
  (liquid) and 0.35-0.55 rad (grain); swing damping 0.001-0.004 (liquid), 0.003-0.008 N m s
  (grain); heave 4-7 Hz with damping ratio 0.2-0.4 (liquid), 6-10 Hz with 0.5-0.8 (grain);
  heave limits 8-16 mm (liquid), 4-8 mm (grain).
- wall compliance: ``contact_stiffness_npm`` log-uniform 10-80 kN/m (a paper cup's wall to a
  full can; the presets 15-60 kN/m), ``contact_damping`` 100-400 N s/m.
- ``lateral_friction`` 0.3-0.8 (waxed carton, PET, paper, painted can; the presets 0.45-0.6;
  the pads' rubber is 1.0).
- ``grasp_height_m``, the grasp planner's choice from the shape the robot sees: boxes 35 mm
  under the top (the presets' cartons: 35 and 40 mm), cups 20 mm under the rim (the preset),
  cylinders at 65 % of the height (the preset bottle: 67 %).
"""

from __future__ import annotations

import numpy as np

from sim.objects.contents import ContentsSpec, FilledSpec
from sim.objects.populations import Population
from sim.objects.primitives import BoxSpec, FrustumSpec

KINDS = ("box", "cup", "cylinder")
KIND_P = (0.4, 0.3, 0.3)
FRAGILE_MAX_KG = 0.5
SHAPE_TRIES = 20
_RGBA = {"box": (0.9, 0.9, 0.95, 1.0), "cup": (0.95, 0.95, 0.9, 1.0), "cylinder": (0.75, 0.8, 0.85, 1.0)}


def _shape(rng: np.random.Generator, kind: str, name: str) -> tuple[object, float, float, dict]:
    """``(container spec, volume m3, grasp height m, params)`` of a ``kind`` (mass filled in later)."""
    if kind == "box":
        w, d, h = rng.uniform(0.05, 0.09), rng.uniform(0.05, 0.10), rng.uniform(0.12, 0.26)
        w, d, h = round(w, 4), round(d, 4), round(h, 4)
        spec = BoxSpec(name=name, size_m=(d, w, h), mass=1.0, rgba=_RGBA[kind])
        return spec, d * w * h, h - 0.035, {"width_m": w, "depth_m": d, "height_m": h}
    if kind == "cup":
        r0 = round(rng.uniform(0.022, 0.032), 4)
        r1 = round(r0 + rng.uniform(0.005, 0.012), 4)
        h = round(rng.uniform(0.08, 0.14), 4)
        spec = FrustumSpec(name=name, height_m=h, bottom_radius_m=r0, top_radius_m=r1, mass=1.0, rgba=_RGBA[kind])
        volume = np.pi * h * (r0 * r0 + r0 * r1 + r1 * r1) / 3
        return spec, volume, h - 0.02, {"bottom_radius_m": r0, "top_radius_m": r1, "height_m": h}
    r = round(rng.uniform(0.025, 0.042), 4)
    h = round(rng.uniform(0.08, 0.25), 4)
    spec = FrustumSpec(name=name, height_m=h, bottom_radius_m=r, top_radius_m=r, mass=1.0, rgba=_RGBA[kind])
    return spec, np.pi * r * r * h, 0.65 * h, {"radius_m": r, "height_m": h}


def draw(rng: np.random.Generator, name: str) -> tuple[FilledSpec, dict]:
    """One member (see the module docstring): its spec and drawn parameters (SI units)."""
    kind = KINDS[int(rng.choice(3, p=KIND_P))]
    liquid = bool(rng.random() < 0.6)
    density = 1000.0 if liquid else round(rng.uniform(750.0, 850.0), 1)
    fragile = bool(rng.random() < (0.6 if kind == "cup" else 0.15))
    shell = round(rng.uniform(0.01, 0.04), 4)
    high = FRAGILE_MAX_KG if fragile or kind == "cup" else 1.0
    fits = False
    while not fits:  # up to SHAPE_TRIES shapes per mass, then a new mass, until the contents fit
        total = round(rng.uniform(0.2, high), 3)
        for _ in range(SHAPE_TRIES):
            container, volume, grasp_h, shape_params = _shape(rng, kind, name + "-container")
            fits = total <= shell + 0.95 * volume * density
            if fits:
                break
    contents_kg = total - shell
    fill = contents_kg / (volume * density)
    height = shape_params["height_m"]
    width = shape_params.get("width_m", 2 * shape_params.get("radius_m", shape_params.get("top_radius_m", 0.0)))
    if liquid:
        moving = contents_kg * rng.uniform(0.35, 0.6)
        length_frac, swing = rng.uniform(0.5, 0.9), rng.uniform(0.5, 0.7)
        swing_damping, heave_hz = rng.uniform(0.001, 0.004), rng.uniform(4.0, 7.0)
        heave_zeta, heave_limit = rng.uniform(0.2, 0.4), rng.uniform(0.008, 0.016)
    else:
        moving = contents_kg * rng.uniform(0.25, 0.45)
        length_frac, swing = rng.uniform(0.25, 0.45), rng.uniform(0.35, 0.55)
        swing_damping, heave_hz = rng.uniform(0.003, 0.008), rng.uniform(6.0, 10.0)
        heave_zeta, heave_limit = rng.uniform(0.5, 0.8), rng.uniform(0.004, 0.008)
    pivot = round(max(fill, 0.4) * height, 4)
    length = round(min(length_frac * width, 0.8 * pivot), 4)
    stiffness = round(float(np.exp(rng.uniform(np.log(1e4), np.log(8e4)))), -1)
    damping = round(rng.uniform(100.0, 400.0), 1)
    friction = round(rng.uniform(0.3, 0.8), 3)
    crush = round(rng.uniform(8.0, 20.0), 2) if fragile else None
    contents = ContentsSpec(moving_mass_kg=round(moving, 4), pivot_height_m=pivot, length_m=length,
                            swing_limit_rad=round(swing, 3), swing_damping_nms=round(swing_damping, 5),
                            heave_frequency_hz=round(heave_hz, 2), heave_damping_ratio=round(heave_zeta, 3),
                            heave_limit_m=round(heave_limit, 4))
    container = container.replace(mass=total, lateral_friction=friction)
    spec = FilledSpec(name=name, container=container, total_mass_kg=total, contents=contents,
                      contact_stiffness_npm=stiffness, contact_damping=damping, lateral_friction=friction,
                      crush_limit_n=crush, grasp_height_m=round(grasp_h, 4),
                      notes=f"reactive-v1: {kind} of {'liquid' if liquid else 'grain'}")
    params = {"kind": kind, "contents": "liquid" if liquid else "grain", "density_kgpm3": density,
              **shape_params, "grasp_width_m": round(spec.grasp_width_m, 4), "grasp_height_m": spec.grasp_height_m,
              "shell_mass_kg": shell, "total_mass_kg": total, "fill": round(fill, 3),
              "moving_mass_kg": contents.moving_mass_kg, "pivot_height_m": pivot, "length_m": length,
              "contact_stiffness_npm": stiffness, "contact_damping": damping, "lateral_friction": friction,
              "fragile": fragile}
    if crush is not None:
        params["crush_limit_n"] = crush
    return spec, params


POPULATION = Population(
    name="reactive-v1", task="reactive", draw=draw,
    description="filled boxes, cups and cylinders (0.2-1.0 kg, liquid or grain, 10-80 kN/m walls, "
                "friction 0.3-0.8, some fragile with 8-20 N crush limits) for the reactive grasp")
