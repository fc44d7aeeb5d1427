"""A linear softmax layer (multinomial logistic regression): the output heads of eq. (7).

    p_i(x) = exp(w_i^T x + gamma_i) / sum_j exp(w_j^T x + gamma_j),   i = 1..k

(the seed prints ``w_i`` in the denominator of eq. (7); the normalisation needs ``w_j``).
Trained by minimising the (optionally class-weighted) mean cross-entropy plus
``l2 / 2 * ||W||^2`` with L-BFGS in float64: a convex problem, so the result is deterministic.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import minimize
from scipy.special import log_softmax

from graspchain.errors import InputError, ModelFileError
from learning.base import ParamsMixin
from learning.checks import as_matrix


class SoftmaxClassifier(ParamsMixin):
    """Linear softmax over ``n_classes`` classes on (n, d) features.

    ``class_weight``: ``None`` (every sample weighs 1) or ``"balanced"`` (each class present in
    the training labels weighs ``n / (n_present * count)``). Classes absent from the training
    labels get probability 0 at prediction (``classes_seen_``).
    """

    def __init__(self, n_classes: int, l2: float = 1e-3, class_weight: str | None = None,
                 max_iter: int = 500):
        self.n_classes = n_classes
        self.l2 = l2
        self.class_weight = class_weight
        self.max_iter = max_iter

    def _validate(self) -> None:
        if not isinstance(self.n_classes, (int, np.integer)) or self.n_classes < 2:
            raise InputError(f"SoftmaxClassifier: n_classes must be an integer >= 2, got {self.n_classes!r}")
        if not np.isfinite(self.l2) or self.l2 < 0:
            raise InputError(f"SoftmaxClassifier: l2 must be >= 0, got {self.l2!r}")
        if self.class_weight not in (None, "balanced"):
            raise InputError(f"SoftmaxClassifier: class_weight must be None or 'balanced', got {self.class_weight!r}")

    def fit(self, X, labels) -> "SoftmaxClassifier":
        """``X``: (n, d) features; ``labels``: (n,) integers in ``[0, n_classes)``."""
        self._validate()
        X = as_matrix(X, "SoftmaxClassifier.fit X")
        y = np.asarray(labels)
        if y.shape != (X.shape[0],):
            raise InputError(f"SoftmaxClassifier.fit: expected labels of shape ({X.shape[0]},) to match X, "
                             f"got {y.shape}")
        if not np.issubdtype(y.dtype, np.integer) or y.min() < 0 or y.max() >= self.n_classes:
            raise InputError(f"SoftmaxClassifier: labels must be integers in [0, {self.n_classes}), got {np.unique(y)!r}")
        n, d = X.shape
        k = int(self.n_classes)
        counts = np.bincount(y, minlength=k)
        if self.class_weight == "balanced":
            present = np.count_nonzero(counts)
            cw = np.where(counts > 0, n / (present * np.maximum(counts, 1)), 0.0)
            sw = cw[y]
        else:
            sw = np.ones(n)
        sw = sw / sw.sum()
        onehot = np.eye(k)[y]
        l2 = float(self.l2)

        def objective(theta):
            W = theta[: k * d].reshape(k, d)
            b = theta[k * d:]
            logp = log_softmax(X @ W.T + b, axis=1)
            loss = -np.sum(sw * np.sum(onehot * logp, axis=1)) + 0.5 * l2 * np.sum(W * W)
            resid = (np.exp(logp) - onehot) * sw[:, None]
            grad_W = resid.T @ X + l2 * W
            return loss, np.concatenate([grad_W.ravel(), resid.sum(axis=0)])

        res = minimize(objective, np.zeros(k * (d + 1)), jac=True, method="L-BFGS-B",
                       options={"maxiter": int(self.max_iter), "gtol": 1e-10, "ftol": 1e-15})
        self.coef_ = res.x[: k * d].reshape(k, d)
        self.intercept_ = res.x[k * d:]
        self.classes_seen_ = counts > 0
        self.n_features_in_ = d
        return self

    def predict_proba(self, X) -> np.ndarray:
        """(m, d) -> (m, n_classes) probabilities (rows sum to 1; unseen classes are 0)."""
        if not hasattr(self, "coef_"):
            raise InputError("SoftmaxClassifier: call fit() first")
        X = as_matrix(X, "SoftmaxClassifier.predict_proba X", self.n_features_in_)
        logits = X @ self.coef_.T + self.intercept_
        logits = np.where(self.classes_seen_, logits, -np.inf)
        return np.exp(log_softmax(logits, axis=1))

    def predict(self, X) -> np.ndarray:
        """(m, d) -> (m,) most probable class index."""
        return np.argmax(self.predict_proba(X), axis=1)

    def to_arrays(self, prefix: str) -> dict[str, np.ndarray]:
        return {prefix + "coef": self.coef_, prefix + "intercept": self.intercept_,
                prefix + "seen": self.classes_seen_.astype(np.int8)}

    @classmethod
    def from_arrays(cls, arrays: dict, prefix: str, source: str | None = None) -> "SoftmaxClassifier":
        try:
            coef = np.asarray(arrays[prefix + "coef"], dtype=float)
            intercept = np.asarray(arrays[prefix + "intercept"], dtype=float)
            seen = np.asarray(arrays[prefix + "seen"]).astype(bool)
        except KeyError as exc:
            raise ModelFileError(f"softmax arrays lack {exc.args[0]!r}", source=source) from None
        if coef.ndim != 2 or intercept.shape != (coef.shape[0],) or seen.shape != (coef.shape[0],):
            raise ModelFileError(f"softmax arrays {prefix!r} have inconsistent shapes", source=source)
        model = cls(n_classes=coef.shape[0])
        model.coef_, model.intercept_, model.classes_seen_ = coef, intercept, seen
        model.n_features_in_ = coef.shape[1]
        return model
