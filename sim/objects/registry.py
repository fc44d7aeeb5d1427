"""Named object presets after the four seeds, and procedural families for randomised scenes.

Where a seed gives no dimension, a realistic one was chosen (marked "chosen" in ``notes``):
seed 001 shows its bottles only in a photo, seed 002 gives weights but not sizes, seed 003
gives only the six-pocket box's size. Masses are totals (container + contents).
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from graspchain.errors import InputError
from sim.objects.base import ObjectSpec
from sim.objects.bottle import BottleSpec
from sim.objects.primitives import BoxSpec, FrustumSpec, PocketBoxSpec, SheetSpec


def _bottles() -> list[ObjectSpec]:
    chosen = "seed 001 bottle; dimensions chosen (photo only)"
    return [
        BottleSpec(name="bottle-a", height_m=0.215, base_radius_m=0.033, waist_radius_m=0.0225,
                   waist_height_m=0.095, waist_half_width_m=0.035, shoulder_height_m=0.15,
                   neck_radius_m=0.0135, neck_height_m=0.02, empty_mass_kg=0.022, fill_level=0.8,
                   wall_stiffness_npm=700.0, rgba=(0.55, 0.8, 0.95, 1.0),
                   notes=chosen + ": 0.5 l PET with a deep waist"),
        BottleSpec(name="bottle-b", height_m=0.225, base_radius_m=0.0335, waist_radius_m=0.0305,
                   waist_height_m=0.11, waist_half_width_m=0.008, shoulder_height_m=0.16,
                   neck_radius_m=0.0135, neck_height_m=0.02, empty_mass_kg=0.024, fill_level=0.75,
                   wall_stiffness_npm=900.0, rgba=(0.6, 0.9, 0.7, 1.0),
                   notes=chosen + ": 0.5 l PET with a narrow groove"),
        BottleSpec(name="bottle-c", height_m=0.245, base_radius_m=0.0405, waist_radius_m=0.038,
                   waist_height_m=0.115, waist_half_width_m=0.009, shoulder_height_m=0.18,
                   neck_radius_m=0.014, neck_height_m=0.022, empty_mass_kg=0.03, fill_level=0.5,
                   wall_stiffness_npm=1100.0, rgba=(0.85, 0.85, 0.95, 1.0),
                   notes=chosen + ": 0.9 l PET with a groove, half full"),
        BottleSpec(name="bottle-d", height_m=0.205, base_radius_m=0.031, shoulder_height_m=0.15,
                   neck_radius_m=0.0135, neck_height_m=0.02, empty_mass_kg=0.02, fill_level=0.8,
                   wall_stiffness_npm=800.0, rgba=(0.95, 0.75, 0.55, 1.0),
                   notes=chosen + ": 0.5 l straight PET, not shaped for the grasp"),
        BottleSpec(name="bottle-e", height_m=0.255, base_radius_m=0.037, waist_radius_m=0.0345,
                   waist_height_m=0.12, waist_half_width_m=0.045, shoulder_height_m=0.185,
                   neck_radius_m=0.0145, neck_height_m=0.022, empty_mass_kg=0.03, fill_level=0.6,
                   wall_stiffness_npm=1000.0, rgba=(0.7, 0.6, 0.9, 1.0),
                   notes=chosen + ": 0.9 l PET, slightly waisted"),
        BottleSpec(name="juice-box", height_m=0.20, base_radius_m=0.036, shoulder_height_m=0.165,
                   neck_radius_m=0.016, neck_height_m=0.015, empty_mass_kg=0.03, fill_level=0.7,
                   wall_stiffness_npm=2500.0, material="carton", lateral_friction=0.55,
                   rgba=(0.95, 0.85, 0.3, 1.0),
                   notes=chosen + ": cylindrical carton juice bottle, stiffer wall, lower friction"),
        # seed 000
        BottleSpec(name="water-bottle", height_m=0.21, base_radius_m=0.035, waist_radius_m=0.032,
                   waist_height_m=0.10, waist_half_width_m=0.03, shoulder_height_m=0.155,
                   neck_radius_m=0.0135, neck_height_m=0.02, empty_mass_kg=0.02, fill_level=0.0,
                   rgba=(0.6, 0.85, 1.0, 1.0),
                   notes="seed 000 (600 g half filled in the seed); size chosen; contents added by the reactive task"),
    ]


def _seed000() -> list[ObjectSpec]:
    return [
        FrustumSpec(name="paper-cup", height_m=0.095, bottom_radius_m=0.027, top_radius_m=0.04,
                    mass=0.31, rgba=(0.95, 0.95, 0.92, 1.0), lateral_friction=0.6,
                    notes="seed 000: 310 g, filled with grain; fragile; size chosen"),
        BoxSpec(name="small-milk-box", size_m=(0.071, 0.071, 0.195), mass=0.66,
                rgba=(0.9, 0.9, 0.98, 1.0), lateral_friction=0.5,
                notes="seed 000: 660 g, half filled with water; 1 l carton size chosen"),
        BoxSpec(name="big-milk-box", size_m=(0.095, 0.095, 0.235), mass=0.80,
                rgba=(0.92, 0.95, 0.85, 1.0), lateral_friction=0.5,
                notes="seed 000: 800 g, half filled with water; 2 l carton size chosen"),
    ]


def _seed002() -> list[ObjectSpec]:
    g = 0.001
    return [
        FrustumSpec(name="cola-can", height_m=0.122, bottom_radius_m=0.033, top_radius_m=0.033,
                    mass=16 * g, seed_weights_kg=tuple(w * g for w in (16, 38, 50, 66, 80)),
                    rgba=(0.8, 0.1, 0.1, 1.0), lateral_friction=0.5,
                    notes="seed 002 Table I weights 16/38/50/66/80 g; 330 ml can size"),
        BoxSpec(name="food-box", size_m=(0.095, 0.04, 0.14), mass=10 * g,
                seed_weights_kg=tuple(w * g for w in (10, 26, 52, 68, 88)),
                rgba=(0.9, 0.6, 0.2, 1.0), lateral_friction=0.6,
                notes="seed 002 Table I weights 10/26/52/68/88 g; size chosen"),
        BoxSpec(name="box", size_m=(0.065, 0.065, 0.11), mass=34 * g,
                seed_weights_kg=tuple(w * g for w in (34, 56, 76, 99, 121)),
                rgba=(0.3, 0.5, 0.8, 1.0), lateral_friction=0.6,
                notes="seed 002 Table I weights 34/56/76/99/121 g; size chosen"),
        FrustumSpec(name="cup", height_m=0.10, bottom_radius_m=0.028, top_radius_m=0.038,
                    mass=10 * g, seed_weights_kg=tuple(w * g for w in (10, 49, 98, 135, 155)),
                    rgba=(0.3, 0.75, 0.4, 1.0), lateral_friction=0.6,
                    notes="seed 002 Table I weights 10/49/98/135/155 g; plastic cup size chosen"),
    ]


def _seed003() -> list[ObjectSpec]:
    chosen = "seed 003 {}; size and mass chosen"
    sheet = lambda name, size, mass, pattern, rgba, note, mu=0.6: SheetSpec(  # noqa: E731
        name=name, size_m=size, mass=mass, pattern=pattern, rgba=rgba, lateral_friction=mu,
        notes=chosen.format(note))
    return [
        sheet("ptp-sheet", (0.095, 0.045, 0.004), 0.006, "blister", (0.85, 0.87, 0.9, 1.0),
              "training object 1: PTP blister sheet"),
        sheet("painted-sheet-1", (0.095, 0.045, 0.004), 0.006, "painted-1", (0.9, 0.3, 0.3, 1.0),
              "training object 2: PTP sheet, painted"),
        sheet("painted-sheet-2", (0.095, 0.045, 0.004), 0.006, "painted-2", (0.3, 0.6, 0.9, 1.0),
              "training object 3: PTP sheet, painted"),
        sheet("painted-sheet-3", (0.095, 0.045, 0.004), 0.006, "painted-3", (0.3, 0.8, 0.4, 1.0),
              "training object 4: PTP sheet, painted"),
        sheet("painted-sheet-4", (0.095, 0.045, 0.004), 0.006, "painted-4", (0.95, 0.8, 0.2, 1.0),
              "training object 5: PTP sheet, painted"),
        sheet("half-sheet", (0.048, 0.045, 0.004), 0.003, "blister", (0.85, 0.87, 0.9, 1.0),
              "training object 6: PTP sheet cut in half"),
        sheet("pattern-sheet", (0.09, 0.05, 0.001), 0.004, "pattern", (0.6, 0.4, 0.8, 1.0),
              "test object 7: sheet with a dissimilar pattern"),
        sheet("pillbox", (0.085, 0.055, 0.012), 0.02, "plain", (0.95, 0.95, 0.95, 1.0),
              "test object 8: tablet pillbox"),
        sheet("ptp-sheet-2", (0.11, 0.04, 0.005), 0.007, "blister", (0.8, 0.85, 0.8, 1.0),
              "test object 9: another PTP sheet"),
        sheet("business-card", (0.091, 0.055, 0.0003), 0.0018, "card", (0.97, 0.97, 0.95, 1.0),
              "test object 10: business card 91 x 55 x 0.3 mm"),
        PocketBoxSpec(name="pocket-box", size_m=(0.07, 0.05, 0.0165), mass=0.0188, pocket=2,
                      pattern="plain", rgba=(0.8, 0.75, 0.65, 1.0), lateral_friction=0.6,
                      notes="seed 003: 70 x 50 x 16.5 mm, 18.8 g, 5 g weight (pocket 1-6, default 2)"),
    ]


PRESETS: dict[str, ObjectSpec] = {s.name: s for s in _bottles() + _seed000() + _seed002() + _seed003()}


def get(name: str) -> ObjectSpec:
    """The preset called ``name``, or the rigid object in file ``name`` (a path ending in
    ``.toml`` or an existing file, see :mod:`sim.objects.files`); :class:`InputError` listing the
    known names otherwise."""
    if name in PRESETS:
        return PRESETS[name]
    from sim.objects.files import RIGID, is_object_file, load_object  # files imports every family

    if is_object_file(name):
        return load_object(name, RIGID)
    raise InputError(f"unknown object {name!r}: expected one of {', '.join(sorted(PRESETS))} "
                     "or an object file (.toml)")


def names() -> list[str]:
    return sorted(PRESETS)


# -- procedural families -------------------------------------------------------------------------
def random_bottle(rng: np.random.Generator, name: str = "bottle") -> BottleSpec:
    """A random plausible PET bottle: 0.3–1.5 l, straight, grooved or waisted."""
    H = rng.uniform(0.17, 0.31)
    R = rng.uniform(0.028, 0.046)
    kind = rng.choice(["straight", "groove", "waist"])
    shoulder = H * rng.uniform(0.66, 0.76)
    neck_h = rng.uniform(0.015, 0.026)
    waist = {}
    if kind != "straight":
        half = rng.uniform(0.006, 0.011) if kind == "groove" else rng.uniform(0.025, 0.045)
        depth = rng.uniform(0.002, 0.004) if kind == "groove" else rng.uniform(0.003, 0.008)
        lo, hi = 0.004 + half + 0.002, shoulder - half - 0.002
        zc = float(np.clip(H * rng.uniform(0.38, 0.5), lo, hi))
        waist = dict(waist_radius_m=R - depth, waist_height_m=zc, waist_half_width_m=half)
    return BottleSpec(name=name, height_m=H, base_radius_m=R, shoulder_height_m=shoulder,
                      neck_radius_m=rng.uniform(0.012, 0.016), neck_height_m=neck_h,
                      empty_mass_kg=0.015 + 0.5 * R, fill_level=rng.uniform(0.3, 1.0),
                      lateral_friction=rng.uniform(0.5, 0.8), **waist)


def random_sheet(rng: np.random.Generator, name: str = "sheet") -> SheetSpec:
    """A random thin sheet: 40–120 mm long, 0.3–12 mm thick."""
    length = rng.uniform(0.05, 0.12)
    width = rng.uniform(0.035, min(length, 0.07))
    thickness = float(np.exp(rng.uniform(np.log(0.0003), np.log(0.012))))
    pattern = rng.choice(["plain", "blister", "painted-1", "painted-2", "pattern", "card"])
    mass = max(0.001, 700 * length * width * thickness)
    return SheetSpec(name=name, size_m=(length, width, thickness), mass=mass, pattern=str(pattern),
                     lateral_friction=rng.uniform(0.4, 0.8))


def random_clutter(rng: np.random.Generator, name: str = "clutter") -> ObjectSpec:
    """A box, can or cup that is neither a bottle nor a sheet (class ``other``)."""
    kind = rng.choice(["box", "can", "cup"])
    if kind == "box":
        size = (rng.uniform(0.04, 0.1), rng.uniform(0.03, 0.08), rng.uniform(0.03, 0.14))
        return BoxSpec(name=name, size_m=size, mass=rng.uniform(0.05, 0.4))
    h = rng.uniform(0.06, 0.13)
    rb = rng.uniform(0.025, 0.04)
    rt = rb if kind == "can" else rb + rng.uniform(0.006, 0.014)
    return FrustumSpec(name=name, height_m=h, bottom_radius_m=rb, top_radius_m=rt, mass=rng.uniform(0.02, 0.35))


FAMILIES: dict[str, Callable[[np.random.Generator, str], ObjectSpec]] = {
    "bottle": random_bottle,
    "sheet": random_sheet,
    "clutter": random_clutter,
}


def sample(family_or_preset: str, rng: np.random.Generator, name: str | None = None) -> ObjectSpec:
    """A procedural object of ``family_or_preset`` (see :data:`FAMILIES`) or the named preset."""
    if family_or_preset in FAMILIES:
        return FAMILIES[family_or_preset](rng, name or family_or_preset)
    return get(family_or_preset)
