"""The tripod preshape of the three-fingertip impedance hand (seed 002): its geometry alone.

Hand frame: origin at the grasp centre, x the opposition axis (towards finger 3, the thumb), z
the palm's up axis, y = z x x; positions are fingertip (sphere) centres in metres. The simulated
hand (:mod:`sim.hands.impedance`) and the impedance planner of ``graspchain infer``
(:mod:`grasping.stability.impedance_plan`) share these definitions; nothing here needs a
simulator.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspchain.config import require
from graspchain.errors import InputError

FINGERTIP_RADIUS_M = 0.015
"""The fingertip sphere's radius (about a BioTac)."""


@dataclass(frozen=True)
class Preshape:
    """The one hand preshape of the seed: a tripod precision grasp in the hand's xy plane.

    Fingers 1 and 2 touch the object's −x side at lateral offsets ``−spread_m`` and
    ``+spread_m`` (hand y), the thumb (finger 3) its +x side at y = 0; all at height
    ``heights_m`` (hand z, per finger). ``gap_m`` is the clearance left between pad and
    surface when the fingertips are placed (the grasp springs close it).
    """

    name: str = "tripod"
    spread_m: float = 0.022
    heights_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    gap_m: float = 0.001

    def __post_init__(self) -> None:
        require(0 < self.spread_m < 0.1, "spread_m", "a lateral half spacing in (0, 0.1) m", self.spread_m)
        require(all(abs(h) < 0.2 for h in self.heights_m), "heights_m", "three heights within ±0.2 m",
                self.heights_m)
        require(0 <= self.gap_m < 0.02, "gap_m", "a clearance in [0, 0.02) m", self.gap_m)


def preshape_fingertips(half_width_m: float | tuple[float, float, float], preshape: Preshape = Preshape(),
                        shape: str = "round", fingertip_radius_m: float = FINGERTIP_RADIUS_M) -> np.ndarray:
    """Fingertip centres (3, 3) in the hand frame for the preshape around an object section.

    ``half_width_m``: the object's half width along the opposition axis (the radius for a
    ``"round"`` section, half the thickness for a ``"flat"`` one), in metres; a triple gives
    it per finger (e.g. a tapered cup at each finger's height). Each centre lies on the
    surface normal at ``fingertip_radius_m + gap_m`` from the contact point.
    """
    widths = np.broadcast_to(np.asarray(half_width_m, dtype=float), (3,))
    if not np.all(widths > 0) or not np.all(np.isfinite(widths)):
        raise InputError(f"preshape_fingertips: half widths must be positive metres, got {widths.tolist()}")
    if shape not in ("round", "flat"):
        raise InputError(f"preshape_fingertips: shape must be 'round' or 'flat', got {shape!r}")
    s = preshape.spread_m
    out = np.zeros((3, 3))
    off = fingertip_radius_m + preshape.gap_m
    for i, lateral in enumerate((-s, s, 0.0)):
        w = widths[i]
        side = -1.0 if i < 2 else 1.0
        if shape == "round":
            if abs(lateral) >= w:
                raise InputError(f"preshape_fingertips: spread {s} m does not fit a radius of {w} m")
            contact = np.array([side * np.sqrt(w * w - lateral * lateral), lateral])
            normal = contact / w
        else:
            contact = np.array([side * w, lateral])
            normal = np.array([side, 0.0])
        out[i, :2] = contact + off * normal
        out[i, 2] = preshape.heights_m[i]
    return out


def rest_lengths_of(fingertips: np.ndarray) -> np.ndarray:
    """Distances ``d_i = |q_i − c|`` (3,) of fingertip centres (3, 3) to their centroid, m."""
    q = np.asarray(fingertips, dtype=float)
    return np.linalg.norm(q - q.mean(axis=0), axis=1)
