"""Seed-like synthetic penalty landscapes over the Table 1 grid (issue 23), for choosing and
checking the defaults of :class:`learning.bo.BayesianOptimizer` without running pour episodes.

A landscape is a smooth latent quality ``q(u)`` of the grid point ``u`` mapped to the unit cube
of :func:`~grasping.pour.domain.hey5_domain` (thumb, index, mrl, height; each axis 0 ... 1),
cut into the pour task's stages (:data:`sim.tasks.pour.PENALTY`: +100 failure, -100 lift,
-150 45° tilt, -200 100° tilt, -300 placed = :data:`~sim.tasks.pour.SUCCESS_PENALTY`) by
thresholds that are *quantiles of q over the whole grid*: the top ``success_share`` of the
points are a success, the next ones the earlier stages (:data:`STAGE_FACTORS` times the success
share), the rest +100. So every landscape has exactly its share of successful grid points,
whatever its shape.

Shapes (:data:`SHAPES`; centres, widths and orientation drawn from ``geometry_seed``, the grid
centre never a success):

- ``"blob"``: one anisotropic ellipsoidal region;
- ``"two"``: two disjoint ellipsoidal regions of equal size (the success share split between them);
- ``"ridge"``: a curved tube (a parabola in the thumb-mrl plane), long in thumb, narrow across;
- ``"offcentre"``: one region near a corner of the grid.

Noise (:data:`NOISE_LEVELS`): each evaluation adds ``sigma`` times a standard normal to the
latent (in units where 0 is the lift threshold and 1 the success threshold), and with
probability ``drop`` the trial fails outright (+100, e.g. the bottle slips). Evaluations draw
from the ``rng`` passed in (same seed, same values).
"""

from __future__ import annotations

import numpy as np

from graspchain.errors import InputError
from grasping.pour.domain import hey5_domain
from learning.domain import DiscreteDomain
from sim.tasks.pour import PENALTY, SUCCESS_PENALTY

__all__ = ["Landscape", "is_success", "SHAPES", "NOISE_LEVELS", "STAGE_FACTORS", "STAGE_PENALTIES"]

SHAPES = ("blob", "two", "ridge", "offcentre")
NOISE_LEVELS = {"none": (0.0, 0.0), "moderate": (0.15, 0.05), "high": (0.35, 0.15)}
"""``name: (sigma, drop)``: latent noise std (lift-to-success units) and outright-failure probability."""
STAGE_PENALTIES = (PENALTY["place"], PENALTY["tilt100"], PENALTY["tilt45"], PENALTY["lift"], PENALTY["none"])
"""Penalties from the best stage to failure (-300, -200, -150, -100, +100)."""
STAGE_FACTORS = (1.0, 3.0, 6.0, 15.0)
"""Grid share reaching at least place, 100° tilt, 45° tilt and lift, in success shares (a 0.5 %
success region sits in a 7.5 % lift region)."""


def _widths(rng: np.random.Generator) -> np.ndarray:
    """Unit-cube half-widths of an ellipsoid: joints 0.12-0.35, height 0.3-0.6 (7 values)."""
    return np.concatenate([rng.uniform(0.12, 0.35, 3), rng.uniform(0.3, 0.6, 1)])


def _ellipsoid(U: np.ndarray, centre: np.ndarray, width: np.ndarray) -> np.ndarray:
    return -np.sum(((U - centre) / width) ** 2, axis=1)


class Landscape:
    """One synthetic seed-like penalty over ``hey5_domain()`` (see the module docstring).

    Args:
        shape: one of :data:`SHAPES`.
        geometry_seed: seed of the centres, widths and curvature.
        success_share: share of grid points that are a success, in (0, 0.05].
        noise: one of :data:`NOISE_LEVELS`.
    """

    def __init__(self, shape: str, geometry_seed: int, success_share: float = 0.005, noise: str = "none"):
        if shape not in SHAPES:
            raise InputError(f"shape: expected one of {', '.join(SHAPES)}, got {shape!r}")
        if noise not in NOISE_LEVELS:
            raise InputError(f"noise: expected one of {', '.join(NOISE_LEVELS)}, got {noise!r}")
        if not (isinstance(success_share, (int, float)) and 0 < success_share <= 0.05):
            raise InputError(f"success_share: expected a number in (0, 0.05], got {success_share!r}")
        self.shape, self.geometry_seed = shape, int(geometry_seed)
        self.success_share, self.noise = float(success_share), noise
        self.domain: DiscreteDomain = hey5_domain()
        self._lower, self._width = self.domain.lower, self.domain.upper - self.domain.lower
        rng = np.random.default_rng([self.geometry_seed, SHAPES.index(shape), 23])
        for _ in range(100):   # redraw until the grid centre is not a success
            self._params = self._draw(rng)
            grid = self._latent_unit(self._grid_unit())
            cuts = np.quantile(grid, [1.0 - self.success_share * f for f in STAGE_FACTORS])
            if self._latent_unit(np.full((1, 4), 0.5))[0] < cuts[0]:
                break
        self.thresholds = cuts
        """Latent thresholds of place, 100° tilt, 45° tilt, lift (descending)."""
        self._grid_latent = grid

    # ------------------------------------------------------------------ geometry
    def _grid_unit(self) -> np.ndarray:
        return (self.domain.points() - self._lower) / self._width

    def _draw(self, rng: np.random.Generator) -> dict:
        if self.shape == "blob":
            return {"c": rng.uniform(0.2, 0.8, 4), "w": _widths(rng)}
        if self.shape == "offcentre":
            corner = rng.integers(0, 2, 4)
            return {"c": np.where(corner == 1, rng.uniform(0.78, 0.9, 4), rng.uniform(0.1, 0.22, 4)),
                    "w": _widths(rng)}
        if self.shape == "two":
            c1 = rng.uniform(0.15, 0.85, 4)
            while True:
                c2 = rng.uniform(0.15, 0.85, 4)
                if np.linalg.norm((c2 - c1)[:3]) > 0.45:
                    break
            return {"c": c1, "c2": c2, "w": _widths(rng), "w2": _widths(rng)}
        return {"a": rng.uniform(0.3, 0.7), "b": rng.choice([-1.0, 1.0]) * rng.uniform(1.0, 2.0),
                "c1": rng.uniform(0.25, 0.75), "c3": rng.uniform(0.2, 0.8), "w": _widths(rng) * [3.0, 0.8, 0.4, 1.0]}

    def _latent_unit(self, U: np.ndarray) -> np.ndarray:
        p = self._params
        if self.shape in ("blob", "offcentre"):
            return _ellipsoid(U, p["c"], p["w"])
        if self.shape == "two":
            return np.maximum(_ellipsoid(U, p["c"], p["w"]), _ellipsoid(U, p["c2"], p["w2"]))
        w = p["w"]
        across = U[:, 2] - (p["a"] + p["b"] * (U[:, 0] - 0.5) ** 2)
        return -(((U[:, 0] - 0.5) / w[0]) ** 2 + ((U[:, 1] - p["c1"]) / w[1]) ** 2
                 + (across / w[2]) ** 2 + ((U[:, 3] - p["c3"]) / w[3]) ** 2)

    # ------------------------------------------------------------------ evaluation
    def latent(self, X) -> np.ndarray:
        """Latent quality ``(n,)`` at grid points ``X`` ``(n, 4)`` (thumb rad, index rad, mrl
        rad, height offset m), scaled so the lift threshold is 0 and the success threshold 1."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        if X.shape[1] != 4:
            raise InputError(f"Landscape: expected points of 4 values, got shape {X.shape}")
        q = self._latent_unit((X - self._lower) / self._width)
        lift, place = self.thresholds[-1], self.thresholds[0]
        return (q - lift) / (place - lift)

    def _stages(self, z: np.ndarray) -> np.ndarray:
        lift, place = self.thresholds[-1], self.thresholds[0]
        cuts = (self.thresholds - lift) / (place - lift)          # 1, ..., 0 descending
        penalties = np.array(STAGE_PENALTIES)
        return penalties[np.searchsorted(-cuts, -z, side="right")]

    def penalty(self, X, rng: np.random.Generator | None = None) -> np.ndarray:
        """Penalties ``(n,)`` at ``X`` ``(n, 4)``: noise-free without ``rng``, else with the
        landscape's noise drawn from ``rng``."""
        z = self.latent(X)
        sigma, drop = NOISE_LEVELS[self.noise]
        if rng is not None and sigma > 0:
            z = z + sigma * rng.standard_normal(z.shape)
        out = self._stages(z)
        if rng is not None and drop > 0:
            out = np.where(rng.uniform(size=z.shape) < drop, PENALTY["none"], out)
        return out

    def success_mask(self) -> np.ndarray:
        """Noise-free successes over the grid, ``(domain.size,)`` booleans (flat order)."""
        return self._grid_latent >= self.thresholds[0]

    def describe(self) -> dict:
        """JSON-ready description: shape, seed, noise, shares of each stage over the grid."""
        shares = {f"share_{int(-p)}": float(np.mean(self._grid_latent >= t))
                  for p, t in zip(STAGE_PENALTIES, self.thresholds)}
        return {"shape": self.shape, "geometry_seed": self.geometry_seed, "noise": self.noise,
                "success_share": self.success_share, **shares}


def is_success(penalty: float) -> bool:
    """A trial whose penalty is the pour task's full success (-300)."""
    return float(penalty) <= SUCCESS_PENALTY
