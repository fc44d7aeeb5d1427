"""Generalized Regression Neural Network (GRNN): Nadaraya–Watson regression, eq. (3) of the seed.

For training pairs ``(x_i, y_i)``, ``i = 1..n``, and a query ``x`` the prediction is

    y(x) = sum_i y_i exp(-||x - x_i||^2 / (2 eps^2)) / sum_i exp(-||x - x_i||^2 / (2 eps^2))

(Specht 1991; eq. (3) of "Thin plate manipulation by an under-actuated robotic soft gripper").
There is no training beyond storing the data. The weights are evaluated as a softmax of the
log-kernel values (log-sum-exp), so that a query far from every training point (all kernel
values underflowing to 0 in eq. (3), which would give 0/0) returns the limit of eq. (3): the mean
of the targets of its nearest training points.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np
from scipy.spatial.distance import cdist

from graspchain.errors import InputError, ModelFileError
from graspchain.modelfile import load_arrays, save_arrays
from learning.base import ParamsMixin
from learning.checks import as_matrix

KIND = "grnn"
VERSION = 1
_CHUNK_ELEMENTS = 4_000_000  # rows x training points per distance block (~32 MB of float64)


def _check_epsilon(epsilon) -> float:
    try:
        eps = float(epsilon)
    except (TypeError, ValueError):
        raise InputError(f"GRNN: epsilon must be a positive number, got {epsilon!r}") from None
    if not np.isfinite(eps) or eps <= 0:
        raise InputError(f"GRNN: epsilon must be a positive finite number, got {epsilon!r}")
    return eps


class GRNN(ParamsMixin):
    """GRNN regressor of eq. (3) with Gaussian kernel width ``epsilon`` (the seed uses 0.3).

    ``epsilon`` is in the units of the input features (for the motion generator: FEE code units).
    Follows the scikit-learn contract (``get_params``/``set_params``).
    """

    def __init__(self, epsilon: float = 0.3):
        self.epsilon = epsilon

    def fit(self, X, y) -> "GRNN":
        """Store the training set. ``X``: (n, d) features; ``y``: (n,) or (n, k) targets."""
        _check_epsilon(self.epsilon)
        X = as_matrix(X, "GRNN.fit X")
        y_arr = np.asarray(y, dtype=float)
        if y_arr.ndim not in (1, 2) or y_arr.shape[0] != X.shape[0]:
            raise InputError(f"GRNN: y must have shape ({X.shape[0]},) or ({X.shape[0]}, k) to match X, "
                             f"got {y_arr.shape}")
        if not np.all(np.isfinite(y_arr)):
            raise InputError("GRNN: y holds NaN or infinite values")
        self.X_ = X.copy()
        self.y_ = y_arr.copy()
        self.n_features_in_ = X.shape[1]
        return self

    def _check_fitted(self) -> None:
        if not hasattr(self, "X_"):
            raise InputError("GRNN: call fit() (or load()) before predict()")

    def weights(self, X) -> np.ndarray:
        """Normalised kernel weights of eq. (3): (m, n), each row sums to 1."""
        self._check_fitted()
        X = as_matrix(X, "GRNN.weights X", self.n_features_in_)
        eps = _check_epsilon(self.epsilon)
        n = self.X_.shape[0]
        rows = max(1, _CHUNK_ELEMENTS // n)
        out = np.empty((X.shape[0], n))
        for start in range(0, X.shape[0], rows):
            block = X[start:start + rows]
            logk = -cdist(block, self.X_, "sqeuclidean") / (2.0 * eps * eps)
            logk -= logk.max(axis=1, keepdims=True)
            w = np.exp(logk)
            out[start:start + rows] = w / w.sum(axis=1, keepdims=True)
        return out

    def predict(self, X) -> np.ndarray:
        """Eq. (3) at the queries ``X`` (m, d): (m,) for 1-D targets, (m, k) for 2-D targets."""
        self._check_fitted()
        X = as_matrix(X, "GRNN.predict X", self.n_features_in_)
        n = self.X_.shape[0]
        rows = max(1, _CHUNK_ELEMENTS // n)
        parts = [self.weights(X[s:s + rows]) @ self.y_ for s in range(0, X.shape[0], rows)]
        return np.concatenate(parts, axis=0)

    # ---- model files -------------------------------------------------------------------------
    def save(self, path: str | Path, meta: dict | None = None) -> Path:
        """Write ``path.npz`` (training set, epsilon) and ``path.json``; returns the ``.npz`` path."""
        self._check_fitted()
        arrays = {"X": self.X_, "y": self.y_, "epsilon": np.array(_check_epsilon(self.epsilon))}
        return save_arrays(path, arrays, kind=KIND, version=VERSION, meta=meta)

    @classmethod
    def load(cls, path: str | Path) -> "GRNN":
        arrays, _ = load_arrays(path, kind=KIND, version=VERSION)
        return cls.from_arrays(arrays, source=str(path))

    @classmethod
    def from_arrays(cls, arrays: dict, prefix: str = "", source: str | None = None) -> "GRNN":
        """Rebuild from arrays named ``{prefix}X``, ``{prefix}y``, ``{prefix}epsilon``."""
        try:
            X, y, eps = arrays[prefix + "X"], arrays[prefix + "y"], arrays[prefix + "epsilon"]
        except KeyError as exc:
            raise ModelFileError(f"GRNN arrays lack {exc.args[0]!r}", source=source) from None
        try:
            return cls(epsilon=float(eps)).fit(X, y)
        except InputError as exc:
            raise ModelFileError(f"GRNN arrays are invalid: {exc.detail}", source=source) from None

    def to_arrays(self, prefix: str = "") -> dict[str, np.ndarray]:
        self._check_fitted()
        return {prefix + "X": self.X_, prefix + "y": self.y_,
                prefix + "epsilon": np.array(_check_epsilon(self.epsilon))}


def select_epsilon(X, y, grid: Sequence[float], n_folds: int = 5,
                   random_state: int = 0) -> tuple[float, np.ndarray]:
    """Grid search of the GRNN width by shuffled ``n_folds``-fold cross-validation.

    ``X``: (n, d); ``y``: (n,) or (n, k); ``grid``: candidate epsilons (> 0). Returns
    ``(best_epsilon, mse)`` where ``mse[j]`` is the mean squared validation error (averaged over
    folds and target columns) of ``grid[j]``. Ties go to the larger epsilon (the smoother model).
    """
    X = as_matrix(X, "select_epsilon X")
    y = np.asarray(y, dtype=float)
    if y.shape[:1] != (X.shape[0],):
        raise InputError(f"select_epsilon: y must have {X.shape[0]} rows to match X, got shape {y.shape}")
    grid_arr = np.array([_check_epsilon(e) for e in grid], dtype=float)
    if grid_arr.size == 0:
        raise InputError("select_epsilon: expected a non-empty grid of epsilons, got none")
    if not isinstance(n_folds, (int, np.integer)) or n_folds < 2 or n_folds > X.shape[0]:
        raise InputError(f"select_epsilon: n_folds must be an integer in [2, {X.shape[0]}], got {n_folds!r}")
    from sklearn.model_selection import KFold  # training only: inference never loads scikit-learn

    folds = list(KFold(n_splits=int(n_folds), shuffle=True, random_state=random_state).split(X))
    mse = np.zeros(grid_arr.size)
    for j, eps in enumerate(grid_arr):
        for train, test in folds:
            pred = GRNN(eps).fit(X[train], y[train]).predict(X[test])
            mse[j] += np.mean((pred - y[test]) ** 2) / len(folds)
    best = np.flatnonzero(mse <= mse.min() * (1 + 1e-12) + 1e-300)
    return float(grid_arr[best].max()), mse
