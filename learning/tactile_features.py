"""Grasp features of Li et al.: tactile PCA (57 -> 8), its residual, the [-1, 1] min-max normaliser.

The feature vector of a grasp is ``X = (K_1..K_F, L_1..L_F, S_1..S_k, R_1..R_F)``
(:class:`FeatureLayout`, F = 3 fingers, k = 8 tactile components and F residuals: 17 numbers):

- ``K`` (n, F): object-level grasp stiffness at each fingertip, N/m, entering as ``ln K``: a
  stiffness is a scale (the grasps of a 10 g and a 150 g object differ by a factor, not by an
  offset), and in ``ln K`` a component's spread is a relative one at every load;
- ``L`` (n, F): rest lengths, the distance of each fingertip to the virtual-frame centre, m;
- ``S`` (n, F * taxels) raw tactile readings (sensor units, 19 taxels a finger: 57 numbers),
  reduced to k components by :class:`TactilePCA`;
- ``R`` (n, F): :meth:`TactilePCA.residual` per fingertip, the log of the mean squared reading
  the k components leave out of that fingertip's taxels (ln counts^2). The components span the
  stable training grasps' patterns; per-electrode slip vibration and patterns unlike any stable
  grasp lie outside them, so R tells slip apart at every load (docs/stability.md).
  ``GraspFeatures(tactile_residual=False)`` leaves it out (the seed's 14 numbers).

:class:`GraspFeatures` fits the PCA and the normaliser on the stable training grasps and maps
raw ``(K, L, S)`` to normalised ``X``. All state is plain numpy arrays (no pickle).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graspchain.errors import InputError
from learning.base import ParamsMixin
from learning.checks import as_dims, as_matrix, as_positive_int


class TactilePCA(ParamsMixin):
    """Principal component analysis of raw tactile readings, fitted with numpy's SVD.

    Learned state: ``mean_`` (p,), ``components_`` (k, p) (orthonormal rows, sign fixed so the
    largest-magnitude loading of each row is positive), ``explained_variance_`` (k,) (sample
    variance, ``n - 1`` denominator, in squared sensor units) and ``total_variance_`` (scalar).
    """

    def __init__(self, n_components: int = 8):
        self.n_components = n_components

    def fit(self, S) -> "TactilePCA":
        """Fit on raw tactile readings ``S`` (n, p); needs ``n >= 2`` and ``k <= min(n, p)``."""
        k = as_positive_int(self.n_components, "TactilePCA n_components")
        S = as_matrix(S, "TactilePCA.fit S", min_rows=2)
        n, p = S.shape
        if k > min(n, p):
            raise InputError(f"TactilePCA: n_components={k} must not exceed min(n_samples, n_features)="
                             f"{min(n, p)} (S has shape {S.shape})")
        mean = S.mean(axis=0)
        _, sing, vt = np.linalg.svd(S - mean, full_matrices=False)
        comps = vt[:k]
        flip = np.sign(comps[np.arange(k), np.argmax(np.abs(comps), axis=1)])
        flip[flip == 0] = 1.0
        self.mean_ = mean
        self.components_ = comps * flip[:, None]
        self.explained_variance_ = sing[:k] ** 2 / (n - 1)
        self.total_variance_ = float(np.sum(sing ** 2) / (n - 1))
        return self

    @classmethod
    def from_parameters(cls, mean, components, explained_variance, total_variance=None) -> "TactilePCA":
        """A fitted PCA from arrays ``mean`` (p,), ``components`` (k, p), ``explained_variance`` (k,)."""
        mean = np.asarray(mean, dtype=float)
        comps = as_matrix(components, "TactilePCA components")
        var = np.asarray(explained_variance, dtype=float)
        if mean.ndim != 1 or mean.size != comps.shape[1]:
            raise InputError(f"TactilePCA: mean must have shape ({comps.shape[1]},), got {mean.shape}")
        if var.shape != (comps.shape[0],) or np.any(var < 0):
            raise InputError(f"TactilePCA: explained_variance must be {comps.shape[0]} non-negative values, "
                             f"got shape {var.shape}")
        pca = cls(n_components=comps.shape[0])
        pca.mean_, pca.components_, pca.explained_variance_ = mean, comps, var
        pca.total_variance_ = float(var.sum() if total_variance is None else total_variance)
        return pca

    def _check_fitted(self) -> None:
        if not hasattr(self, "components_"):
            raise InputError("TactilePCA is not fitted: call fit() or from_parameters() first")

    @property
    def explained_variance_ratio_(self) -> np.ndarray:
        """Fraction of the total tactile variance per component (k,)."""
        self._check_fitted()
        return self.explained_variance_ / self.total_variance_ if self.total_variance_ > 0 else \
            np.zeros_like(self.explained_variance_)

    def transform(self, S) -> np.ndarray:
        """Project raw readings ``S`` (n, p) onto the components: (n, k)."""
        self._check_fitted()
        S = as_matrix(S, "TactilePCA.transform S", n_features=self.mean_.size)
        return (S - self.mean_) @ self.components_.T

    def inverse_transform(self, Z) -> np.ndarray:
        """Back-project component scores ``Z`` (n, k) to raw readings (n, p)."""
        self._check_fitted()
        Z = as_matrix(Z, "TactilePCA.inverse_transform Z", n_features=self.components_.shape[0])
        return Z @ self.components_ + self.mean_

    def residual(self, S, n_groups: int = 1) -> np.ndarray:
        """The log of the mean squared reconstruction error of raw readings ``S`` (n, p), per group
        of ``p / n_groups`` consecutive readings (a fingertip's taxels): (n, n_groups),
        ``ln(1 + |S_g - S_hat_g|^2 / ((p - k) / n_groups))`` in ln (sensor units)^2, where ``S_hat``
        is the projection onto the k components; 0 when they keep every dimension. The 1 (sensor
        unit)^2 keeps it finite; sensor noise of standard deviation s alone gives about
        ``ln(1 + s^2)``."""
        return self.transform_with_residual(S, n_groups)[1]

    def transform_with_residual(self, S, n_groups: int = 1) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`transform` (n, k) and :meth:`residual` (n, n_groups) of ``S`` from one projection."""
        self._check_fitted()
        S = as_matrix(S, "TactilePCA.residual S", n_features=self.mean_.size)
        k, p = self.components_.shape
        g = as_positive_int(n_groups, "TactilePCA.residual n_groups")
        if p % g:
            raise InputError(f"TactilePCA.residual: n_groups={g} must divide the {p} readings")
        centred = S - self.mean_
        Z = centred @ self.components_.T
        if k >= p:
            return Z, np.zeros((S.shape[0], g))
        err = centred - Z @ self.components_
        return Z, np.log1p(np.sum(err.reshape(S.shape[0], g, p // g) ** 2, axis=2) / ((p - k) / g))


class MinMaxNormaliser(ParamsMixin):
    """Per-column affine map of the training range ``[lower_, upper_]`` onto ``[-1, 1]``.

    ``z = 2 (x - lower) / (upper - lower) - 1``. A constant training column (zero span) maps to 0
    and back to ``lower``. Values outside the training range map outside [-1, 1] (no clipping):
    unstable grasps are expected to lie there.
    """

    def fit(self, X) -> "MinMaxNormaliser":
        """Learn ``lower_``/``upper_`` (d,) as column minima/maxima of ``X`` (n, d)."""
        X = as_matrix(X, "MinMaxNormaliser.fit X")
        self.lower_ = X.min(axis=0)
        self.upper_ = X.max(axis=0)
        return self

    @classmethod
    def from_parameters(cls, lower, upper) -> "MinMaxNormaliser":
        lower = np.asarray(lower, dtype=float)
        upper = np.asarray(upper, dtype=float)
        if lower.ndim != 1 or lower.shape != upper.shape or not np.all(upper >= lower):
            raise InputError(f"MinMaxNormaliser: lower/upper must be 1-D of equal shape with upper >= lower, "
                             f"got shapes {lower.shape} and {upper.shape}")
        norm = cls()
        norm.lower_, norm.upper_ = lower, upper
        return norm

    def _span(self, dims) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        if not hasattr(self, "lower_"):
            raise InputError("MinMaxNormaliser is not fitted: call fit() or from_parameters() first")
        idx = np.arange(self.lower_.size) if dims is None else as_dims(dims, self.lower_.size)
        lo, span = self.lower_[idx], self.upper_[idx] - self.lower_[idx]
        return idx, lo, span

    def transform(self, X, dims=None) -> np.ndarray:
        """Normalise ``X`` (n, len(dims)); ``dims`` (default: all) says which columns it holds."""
        idx, lo, span = self._span(dims)
        X = as_matrix(X, "MinMaxNormaliser.transform X", n_features=idx.size)
        safe = np.where(span > 0, span, 1.0)
        return np.where(span > 0, 2.0 * (X - lo) / safe - 1.0, 0.0)

    def inverse_transform(self, Z, dims=None) -> np.ndarray:
        """Map normalised ``Z`` (n, len(dims)) back to the original units."""
        idx, lo, span = self._span(dims)
        Z = as_matrix(Z, "MinMaxNormaliser.inverse_transform Z", n_features=idx.size)
        return lo + (Z + 1.0) * span / 2.0


@dataclass(frozen=True)
class FeatureLayout:
    """Column indices of ``X = (K, L, S)``: ``n_fingers`` stiffnesses, ``n_fingers`` rest lengths,
    ``n_tactile`` tactile columns (defaults: 3 + 3 + 11 = 17: 8 components and 3 residuals)."""

    n_fingers: int = 3
    n_tactile: int = 11

    def __post_init__(self) -> None:
        as_positive_int(self.n_fingers, "FeatureLayout n_fingers")
        as_positive_int(self.n_tactile, "FeatureLayout n_tactile")

    @property
    def k_dims(self) -> tuple[int, ...]:
        return tuple(range(self.n_fingers))

    @property
    def l_dims(self) -> tuple[int, ...]:
        return tuple(range(self.n_fingers, 2 * self.n_fingers))

    @property
    def s_dims(self) -> tuple[int, ...]:
        return tuple(range(2 * self.n_fingers, 2 * self.n_fingers + self.n_tactile))

    @property
    def q_dims(self) -> tuple[int, ...]:
        """The query ``q = (L, S)`` of eqs. (4)-(6)."""
        return self.l_dims + self.s_dims

    @property
    def n_features(self) -> int:
        return 2 * self.n_fingers + self.n_tactile


class GraspFeatures(ParamsMixin):
    """Raw ``(K, L, S)`` -> normalised ``X`` (n, 3F + k): ``ln K``, ``L``, the tactile PCA and its
    residual per fingertip (:meth:`TactilePCA.residual`; left out with ``tactile_residual=False``:
    2F + k columns), then min-max to [-1, 1].

    Fitted on stable training grasps only (the seed's one-class setting). State: ``pca_``
    (:class:`TactilePCA`) and ``normaliser_`` (:class:`MinMaxNormaliser` over all of X).
    """

    def __init__(self, n_tactile_components: int = 8, n_fingers: int = 3, taxels_per_finger: int = 19,
                 tactile_residual: bool = True):
        self.n_tactile_components = n_tactile_components
        self.n_fingers = n_fingers
        self.taxels_per_finger = taxels_per_finger
        self.tactile_residual = tactile_residual

    @property
    def layout(self) -> FeatureLayout:
        residuals = self.n_fingers if self.tactile_residual else 0
        return FeatureLayout(self.n_fingers, self.n_tactile_components + residuals)

    def _raw(self, K, L, S) -> np.ndarray:
        """``(ln K, L, PCA(S)[, residual(S)])`` before normalisation (n, 2F + layout.n_tactile)."""
        if not self.tactile_residual:
            return np.hstack([np.log(K), L, self.pca_.transform(S)])
        return np.hstack([np.log(K), L, *self.pca_.transform_with_residual(S, self.n_fingers)])

    def _blocks(self, K, L, S, what: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        F = as_positive_int(self.n_fingers, "GraspFeatures n_fingers")
        p = F * as_positive_int(self.taxels_per_finger, "GraspFeatures taxels_per_finger")
        K = as_matrix(K, f"{what} K (stiffness, N/m)", n_features=F)
        L = as_matrix(L, f"{what} L (rest lengths, m)", n_features=F)
        S = as_matrix(S, f"{what} S (raw tactile)", n_features=p)
        if not np.all(K > 0):
            raise InputError(f"{what} K (stiffness, N/m): expected positive stiffnesses, got a minimum of {K.min()!r}")
        if not K.shape[0] == L.shape[0] == S.shape[0]:
            raise InputError(f"{what}: K, L and S must have the same number of rows, got "
                             f"{K.shape[0]}, {L.shape[0]} and {S.shape[0]}")
        return K, L, S

    def fit(self, K, L, S) -> "GraspFeatures":
        """Fit on stable grasps: ``K`` (n, F) N/m, ``L`` (n, F) m, ``S`` (n, F * taxels) raw."""
        K, L, S = self._blocks(K, L, S, "GraspFeatures.fit")
        if not isinstance(self.tactile_residual, (bool, np.bool_)):
            raise InputError(f"GraspFeatures tactile_residual: expected True or False, got {self.tactile_residual!r}")
        self.pca_ = TactilePCA(self.n_tactile_components).fit(S)
        self.normaliser_ = MinMaxNormaliser().fit(self._raw(K, L, S))
        return self

    def _check_fitted(self) -> None:
        if not hasattr(self, "normaliser_"):
            raise InputError("GraspFeatures is not fitted: call fit() or from_arrays() first")

    def transform(self, K, L, S) -> np.ndarray:
        """Normalised features ``X`` (n, layout.n_features) of raw ``K`` (n, F), ``L`` (n, F),
        ``S`` (n, F * taxels)."""
        self._check_fitted()
        K, L, S = self._blocks(K, L, S, "GraspFeatures.transform")
        return self.normaliser_.transform(self._raw(K, L, S))

    def stiffness_to_physical(self, K_norm) -> np.ndarray:
        """Normalised stiffness (n, F) -> N/m (n, F) (``exp`` of the de-normalised ``ln K``)."""
        self._check_fitted()
        return np.exp(self.normaliser_.inverse_transform(K_norm, self.layout.k_dims))

    def rest_length_to_physical(self, L_norm) -> np.ndarray:
        """Normalised rest lengths (n, F) -> m (n, F)."""
        self._check_fitted()
        return self.normaliser_.inverse_transform(L_norm, self.layout.l_dims)

    def to_arrays(self, prefix: str = "features_") -> dict[str, np.ndarray]:
        """The fitted state as plain arrays (for :func:`graspchain.modelfile.save_arrays`)."""
        self._check_fitted()
        return {
            prefix + "pca_mean": self.pca_.mean_,
            prefix + "pca_components": self.pca_.components_,
            prefix + "pca_explained_variance": self.pca_.explained_variance_,
            prefix + "pca_total_variance": np.asarray(self.pca_.total_variance_),
            prefix + "norm_lower": self.normaliser_.lower_,
            prefix + "norm_upper": self.normaliser_.upper_,
            prefix + "tactile_residual": np.asarray(bool(self.tactile_residual)),
        }

    @classmethod
    def from_arrays(cls, arrays, prefix: str = "features_", n_fingers: int = 3) -> "GraspFeatures":
        """Rebuild from :meth:`to_arrays` output; the taxel count follows from the PCA mean."""
        try:
            pca = TactilePCA.from_parameters(arrays[prefix + "pca_mean"], arrays[prefix + "pca_components"],
                                             arrays[prefix + "pca_explained_variance"],
                                             float(arrays[prefix + "pca_total_variance"]))
            norm = MinMaxNormaliser.from_parameters(arrays[prefix + "norm_lower"], arrays[prefix + "norm_upper"])
            residual = np.asarray(arrays[prefix + "tactile_residual"])
        except KeyError as exc:
            raise InputError(f"GraspFeatures: array {exc.args[0]!r} missing") from None
        if residual.shape != () or residual.dtype != bool:
            raise InputError(f"GraspFeatures: array {prefix + 'tactile_residual'!r} must be one boolean, "
                             f"got dtype {residual.dtype} shape {residual.shape}")
        p, k = pca.mean_.size, pca.components_.shape[0]
        if p % n_fingers or norm.lower_.size != (2 + bool(residual)) * n_fingers + k:
            raise InputError(f"GraspFeatures: arrays do not fit {n_fingers} fingers (tactile size {p}, "
                             f"{k} components, residual {bool(residual)}, {norm.lower_.size} normalised features)")
        feats = cls(n_tactile_components=k, n_fingers=n_fingers, taxels_per_finger=p // n_fingers,
                    tactile_residual=bool(residual))
        feats.pca_, feats.normaliser_ = pca, norm
        return feats
