"""A BioTac-like fingertip sensor: 19 electrode values per fingertip from the contact patch.

A BioTac measures the impedance of 19 electrodes on its rigid core through a conductive fluid
under an elastic skin: pressing the skin thins the fluid over the electrodes near the contact,
shear drags the skin and compresses the fluid on the leading side, and slip makes the skin
vibrate. This model produces the same kind of signal from what Bullet reports at a fingertip
(contact normal force, contact direction, friction force, slip velocity).

**Electrode sites** (:data:`ELECTRODES`): unit directions on the fingertip sphere in the pad
frame (``n`` the pad normal, facing the object in the preshape; ``up`` the hand's z; ``side``
= up × n): electrode 0 at the pad centre, electrodes 1–6 on a ring 22° from it (azimuth
0°, 60°, …), electrodes 7–18 on a ring 45° from it (azimuth 15°, 45°, …). Azimuth 0 is
``side``, 90° is ``up``.

**Mapping** of one fingertip with normal force ``F_n`` (N), contact direction ``a`` (unit
vector from the fingertip centre to the contact), friction force ``F_t`` (N, the force the
fingertip exerts on the object; the skin is dragged by ``−F_t``) and slip velocity ``v``
(m/s, the object's surface relative to the fingertip), for electrode e at site ``s_e``:

- patch width ``σ = σ_0 + σ_1 F_n^{1/3}`` (rad; a Hertz-like patch grows as the cube root of
  the force); slip drags the patch centre: ``a' = normalise(a + κ tanh(|v| / v_0) v̂)``;
- ``θ_e = angle(s_e, a')``, ``g_e = exp(−θ_e² / (2σ²))``;
- pressure ``P_e = F_n g_e``; shear ``H_e = ((−F_t) · t_e) (θ_e / σ) g_e`` with ``t_e`` the unit
  tangent at ``a'`` pointing towards ``s_e`` (the derivative-of-Gaussian pattern of a dragged
  patch: up on the side the skin is dragged to, down on the other);
- slip chatter, drawn every reading: the stick-slip of a sliding contact makes the contact
  forces jump (the friction between its static and kinetic values, the normal force with the
  object's chatter), so the whole pressure and shear patterns fluctuate together,
  ``P_e (1 + λ ξ_P)`` and ``H_e (1 + λ ξ_H)`` with ``λ = c_s tanh((|v| / v_s)²)`` (nothing
  under smooth creep well below ``v_s``, a fraction ``c_s`` once the contact slides) and
  ``ξ_P, ξ_H ~ N(0, 1)`` per fingertip; and a vibration ``V_e = c_v |v| ξ_e``, ``ξ_e ~ N(0, 1)``
  per electrode;
- reading ``E_e = c(G (P_e (1 + λ ξ_P) + h H_e (1 + λ ξ_H)) + V_e) + ε_e``, ``ε_e ~ N(0, σ_noise²)``,
  with the compressive electrode response ``c(x) = A sign(x) ln(1 + |x| / A)``
  (:func:`compress`): gain ``G`` (counts/N), shear gain ``h``, compression scale ``A``, sensor
  noise ``σ_noise``.

**Compressive response.** A BioTac electrode's impedance grows as the fluid layer over it thins,
and the layer thins less and less per newton as the skin closes onto the core, so the reading is
sublinear in the pressure: ``c`` has unit slope at no load (the noise floor and the light
contacts keep their resolution) and each doubling of a strong pressure adds about ``A ln 2``
counts.

Readings are electrode impedance changes from the untouched state, in ADC counts (the
BioTac's 12-bit scale). A fingertip out of contact reads noise only. A reading is (57,):
fingertip 1's 19 electrodes, then fingertip 2's, then fingertip 3's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from graspchain.config import require

N_ELECTRODES = 19


def _electrode_table() -> np.ndarray:
    rows = [(0.0, 0.0)]
    rows += [(22.0, 60.0 * k) for k in range(6)]
    rows += [(45.0, 15.0 + 30.0 * k) for k in range(12)]
    return np.radians(np.asarray(rows))


ELECTRODES = _electrode_table()
"""(19, 2): polar angle from the pad normal and azimuth from ``side`` of each electrode, rad."""


@dataclass(frozen=True)
class BioTacConfig:
    """Constants of the electrode model (see the module docstring for the symbols)."""

    gain_counts_per_n: float = 400.0        # G
    sigma0_rad: float = 0.30                # σ_0
    sigma_growth_rad: float = 0.12          # σ_1, per N^(1/3)
    shear_gain: float = 1.5                 # h
    slip_shift: float = 0.15                # κ
    slip_speed_scale_mps: float = 0.005     # v_0
    vibration_counts_per_mps: float = 3000.0  # c_v
    stick_slip: float = 0.6                 # c_s, relative force fluctuation of a sliding contact
    stick_slip_speed_mps: float = 0.003     # v_s
    compression_counts: float = 100.0       # A
    noise_counts: float = 3.0               # σ_noise

    def __post_init__(self) -> None:
        for name in ("gain_counts_per_n", "sigma0_rad", "slip_speed_scale_mps", "compression_counts",
                     "stick_slip_speed_mps"):
            require(getattr(self, name) > 0, name, "a positive number", getattr(self, name))
        for name in ("sigma_growth_rad", "shear_gain", "slip_shift", "vibration_counts_per_mps", "stick_slip",
                     "noise_counts"):
            require(getattr(self, name) >= 0, name, "a non-negative number", getattr(self, name))


def electrode_sites(pad_normal, up=(0.0, 0.0, 1.0)) -> np.ndarray:
    """Electrode directions (19, 3) (unit vectors, same frame as ``pad_normal`` and ``up``)."""
    n = np.asarray(pad_normal, dtype=float)
    n = n / np.linalg.norm(n)
    up = np.asarray(up, dtype=float)
    up = up - np.dot(up, n) * n
    up = up / np.linalg.norm(up)
    side = np.cross(up, n)
    polar, azim = ELECTRODES[:, 0:1], ELECTRODES[:, 1:2]
    return np.cos(polar) * n + np.sin(polar) * (np.cos(azim) * side + np.sin(azim) * up)


def electrode_patterns(sites: np.ndarray, normal_force: float, direction, tangential_force, slip_velocity,
                       config: BioTacConfig = BioTacConfig()) -> tuple[np.ndarray, np.ndarray]:
    """Noise-free pressure and shear patterns ``(G P_e, G h H_e)``, two (19,) arrays in counts."""
    fn = float(normal_force)
    if fn <= 0.0:
        return np.zeros(len(sites)), np.zeros(len(sites))
    a = np.asarray(direction, dtype=float)
    a = a / np.linalg.norm(a)
    v = np.asarray(slip_velocity, dtype=float)
    speed = float(np.linalg.norm(v))
    if speed > 1e-9:
        a = a + config.slip_shift * math.tanh(speed / config.slip_speed_scale_mps) * v / speed
        a = a / np.linalg.norm(a)
    sigma = config.sigma0_rad + config.sigma_growth_rad * fn ** (1.0 / 3.0)
    cos = np.clip(sites @ a, -1.0, 1.0)
    theta = np.arccos(cos)
    g = np.exp(-theta ** 2 / (2.0 * sigma ** 2))
    tangent = sites - cos[:, None] * a
    tn = np.linalg.norm(tangent, axis=1)
    tangent = np.where(tn[:, None] > 1e-9, tangent / np.maximum(tn, 1e-9)[:, None], 0.0)
    drag = -np.asarray(tangential_force, dtype=float)
    shear = (tangent @ drag) * (theta / sigma) * g
    return config.gain_counts_per_n * fn * g, config.gain_counts_per_n * config.shear_gain * shear


def electrode_response(sites: np.ndarray, normal_force: float, direction, tangential_force, slip_velocity,
                       config: BioTacConfig = BioTacConfig()) -> np.ndarray:
    """Noise-free ``G (P_e + h H_e)`` (19,) in counts, before vibration, compression and noise."""
    pressure, shear = electrode_patterns(sites, normal_force, direction, tangential_force, slip_velocity, config)
    return pressure + shear


def compress(x, config: BioTacConfig = BioTacConfig()) -> np.ndarray:
    """The electrode response ``A sign(x) ln(1 + |x| / A)`` of linear counts ``x`` (any shape)."""
    a = config.compression_counts
    x = np.asarray(x, dtype=float)
    return np.sign(x) * a * np.log1p(np.abs(x) / a)


def decompress(values, config: BioTacConfig = BioTacConfig()) -> np.ndarray:
    """The inverse of :func:`compress`: linear counts of electrode values (any shape)."""
    a = config.compression_counts
    values = np.asarray(values, dtype=float)
    return np.sign(values) * a * np.expm1(np.abs(values) / a)


def stick_slip_level(slip_velocity, config: BioTacConfig = BioTacConfig()) -> float:
    """``c_s tanh((|v| / v_s)^2)``: the relative fluctuation of a sliding contact's patterns."""
    speed = float(np.linalg.norm(slip_velocity))
    return config.stick_slip * math.tanh((speed / config.stick_slip_speed_mps) ** 2)


class BioTacArray:
    """Three BioTac-like fingertips; ``pad_normals`` (3, 3) and ``up`` in the hand frame.

    :meth:`read` takes the three fingertips' contacts (objects with ``normal_force_n``,
    ``normal`` (from the object into the fingertip), ``tangential_force`` and
    ``slip_velocity``, hand frame, e.g. :class:`sim.hands.impedance.FingertipContact`) and
    returns the (57,) reading; noise comes from the generator seeded by ``seed``.
    """

    def __init__(self, pad_normals, up=(0.0, 0.0, 1.0), config: BioTacConfig = BioTacConfig(), seed: int = 0):
        pads = np.asarray(pad_normals, dtype=float).reshape(-1, 3)
        self.config = config
        self.sites = [electrode_sites(n, up) for n in pads]
        self.rng = np.random.default_rng(seed)

    @property
    def size(self) -> int:
        return N_ELECTRODES * len(self.sites)

    def read(self, contacts) -> np.ndarray:
        cfg = self.config
        out = np.zeros(self.size)
        for f, (sites, c) in enumerate(zip(self.sites, contacts)):
            vib = self.rng.standard_normal(N_ELECTRODES)
            jolt = self.rng.standard_normal(2)
            noise = self.rng.standard_normal(N_ELECTRODES) * cfg.noise_counts
            fn = float(c.normal_force_n)
            if fn > 1e-6:
                pressure, shear = electrode_patterns(sites, fn, -np.asarray(c.normal), c.tangential_force,
                                                     c.slip_velocity, cfg)
                level = stick_slip_level(c.slip_velocity, cfg)
                raw = (pressure * (1.0 + level * jolt[0]) + shear * (1.0 + level * jolt[1])
                       + cfg.vibration_counts_per_mps * float(np.linalg.norm(c.slip_velocity)) * vib)
                values = compress(raw, cfg)
            else:
                values = np.zeros(N_ELECTRODES)
            out[f * N_ELECTRODES:(f + 1) * N_ELECTRODES] = values + noise
        return out
