"""``sheet-v1``: thin flat objects for the sheet stand-up (seed 003), wider than its ten presets.

Each member is a :class:`~sim.objects.primitives.SheetSpec` (a rigid cuboid lying flat, long side
along x) drawn as below; lengths in metres in the spec (mm here for reading), mass in kg.

| parameter | distribution | physical reason |
|---|---|---|
| length ``L`` | uniform 40–130 mm | a half blister strip (the preset half-sheet, 48 mm) and small labels up to long blister strips and folded leaflets; presets 48–110 mm |
| width ``W`` | uniform 30 mm – min(70 mm, ``L``) | the height the sheet stands to: narrow blister strips to wide cards and packs (presets 40–55 mm); never more than the length (the spec's long side is x) |
| thickness ``t`` | log-uniform 0.3–12 mm | business card / film (0.3 mm) through card, blister packs (4–5 mm) to a tablet pillbox (12 mm); the classes span decades, so log |
| bulk density ``rho`` (mass / bounding box) | log-uniform in [``rho_lo(t)``, ``rho_hi(t)``], the bounds interpolated in log ``t`` from [600, 1450] kg/m^3 at 0.3 mm to [100, 500] kg/m^3 at 12 mm | thin sheets are solid (paper and card 600–1000, PVC / PET 1300–1450 kg/m^3), thick ones hollow (blister packs and card boxes: mostly air); every preset lies inside (card 1200, PTP 351, pillbox 357 kg/m^3) |
| mass | ``rho L W t``, the object redrawn until it is 1–30 g | lighter than 1 g is a scrap of film, heavier than 30 g more than a full pillbox (presets 1.8–20 g) |
| friction | uniform 0.3–0.8 | glossy PVC / PET film on the fingers' rubber (0.3–0.5) to paper and card (0.5–0.8); presets 0.6 |
| pattern | uniform over the eight :class:`SheetSpec` patterns | the printed texture of perception scenes (``sim/scene.py``); the sheet task's IR images do not use it |
| colour | r, g, b each uniform 0.25–1.0 | what the IR cameras see (albedo follows the luminance, ``sim/ir_camera.py``): from dark print to white card; presets 0.3–0.97 |

The episode (:meth:`sim.tasks.sheet.Episode.draw`, from the trial seed, as for the presets) still
draws where the sheet lies -- overhang 1–3 mm beyond the table edge, ±3 mm along x, ±2° yaw --
and scales the friction by 0.8–1.2 per trial; the population owns only the object. Drawn values
are rounded (0.1 mm lengths, 0.01 mm thickness, 0.1 g, friction to 0.001) and the spec carries the
rounded values, so the object file and the reported parameters are the same numbers.
"""

from __future__ import annotations

import numpy as np

from graspchain.errors import GraspchainError
from sim.objects.populations import Population
from sim.objects.primitives import SheetSpec

PATTERNS = ("plain", "blister", "painted-1", "painted-2", "painted-3", "painted-4", "pattern", "card")
LENGTH_M = (0.040, 0.130)
WIDTH_M = (0.030, 0.070)
THICKNESS_M = (0.0003, 0.012)
DENSITY_THIN = (600.0, 1450.0)   # kg/m^3 at THICKNESS_M[0]
DENSITY_THICK = (100.0, 500.0)   # kg/m^3 at THICKNESS_M[1]
MASS_KG = (0.001, 0.030)
FRICTION = (0.3, 0.8)
RGB = (0.25, 1.0)
MAX_DRAWS = 1000


def density_bounds(thickness_m: float) -> tuple[float, float]:
    """``(rho_lo, rho_hi)`` (kg/m^3) of a sheet ``thickness_m`` thick: interpolated in log thickness
    between :data:`DENSITY_THIN` and :data:`DENSITY_THICK` (log-linear in the bounds)."""
    s = np.log(thickness_m / THICKNESS_M[0]) / np.log(THICKNESS_M[1] / THICKNESS_M[0])
    lo = np.exp(np.log(DENSITY_THIN[0]) + s * (np.log(DENSITY_THICK[0]) - np.log(DENSITY_THIN[0])))
    hi = np.exp(np.log(DENSITY_THIN[1]) + s * (np.log(DENSITY_THICK[1]) - np.log(DENSITY_THIN[1])))
    return float(lo), float(hi)


def _log_uniform(rng: np.random.Generator, low: float, high: float) -> float:
    return float(np.exp(rng.uniform(np.log(low), np.log(high))))


def draw(rng: np.random.Generator, name: str) -> tuple[SheetSpec, dict]:
    """One sheet of ``sheet-v1`` (see the module docstring) and its drawn parameters (SI units)."""
    for _ in range(MAX_DRAWS):
        length = round(float(rng.uniform(*LENGTH_M)), 4)
        width = round(float(rng.uniform(WIDTH_M[0], min(WIDTH_M[1], length))), 4)
        thickness = round(_log_uniform(rng, *THICKNESS_M), 5)
        density = _log_uniform(rng, *density_bounds(thickness))
        mass = round(density * length * width * thickness, 4)
        if MASS_KG[0] <= mass <= MASS_KG[1]:
            break
    else:
        raise GraspchainError("sheet-v1: no sheet of 1-30 g in 1000 draws")  # programming error: about 9 in 10 draws pass
    friction = round(float(rng.uniform(*FRICTION)), 3)
    pattern = PATTERNS[int(rng.integers(len(PATTERNS)))]
    rgb = tuple(round(float(v), 3) for v in rng.uniform(*RGB, size=3))
    spec = SheetSpec(name=name, size_m=(length, width, thickness), mass=mass, pattern=pattern,
                     rgba=(*rgb, 1.0), lateral_friction=friction,
                     notes="sheet-v1 population member (sim/objects/populations/sheets.py)")
    params = {"length_m": length, "width_m": width, "thickness_m": thickness, "mass_kg": mass,
              "density_kg_m3": round(mass / (length * width * thickness), 1), "friction": friction,
              "pattern": pattern, "luminance": round(0.299 * rgb[0] + 0.587 * rgb[1] + 0.114 * rgb[2], 3)}
    return spec, params


POPULATION = Population(
    name="sheet-v1", task="sheet", draw=draw,
    description="thin flat sheets 40-130 x 30-70 mm, 0.3-12 mm thick (log), 1-30 g from a thickness-dependent "
                "bulk density, friction 0.3-0.8, any pattern and colour; placement and a x0.8-1.2 friction "
                "factor drawn per trial by the sheet episode")
