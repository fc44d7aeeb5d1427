"""One-class SVM baseline of the seed's Sec. IV-B (benchmark only; not saveable).

RBF one-class SVM (scikit-learn) on the same normalised features and the same seeded
validation split as :class:`learning.stability.StabilityEstimator`. ``nu`` and ``gamma`` come
from a multi-scale grid: ``gamma = f / (d * Var(X_train))`` for ``f`` in ``gamma_factors``
(scikit-learn's ``"scale"`` gamma times f). The pair kept maximises validation ``TPR - FPR``
(Youden), or, with ``target_fpr`` set, the highest TPR with FPR <= target_fpr (falling back to
the least FPR); ties go to the smaller FPR, then to grid order.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from graspchain.errors import InputError
from learning.base import ParamsMixin
from learning.checks import as_fraction, as_matrix, as_positive_int
from learning.stability import validation_split


class OneClassSVMBaseline(ParamsMixin):
    """Grid-searched RBF one-class SVM; ``predict`` gives 1 (stable) / 0 (unstable).

    Learned: ``svm_`` (the scikit-learn model), ``nu_``, ``gamma_``, ``grid_`` (list of
    ``(nu, gamma, tpr, fpr)``), ``validation_tpr_``, ``validation_fpr_``.
    """

    def __init__(self, nus: Sequence[float] = (0.01, 0.02, 0.05, 0.1, 0.2),
                 gamma_factors: Sequence[float] = (0.1, 0.3, 1.0, 3.0, 10.0), target_fpr: float | None = None,
                 validation_fraction: float = 0.25, max_train: int = 3000, random_state: int = 0):
        self.nus = nus
        self.gamma_factors = gamma_factors
        self.target_fpr = target_fpr
        self.validation_fraction = validation_fraction
        self.max_train = max_train
        self.random_state = random_state

    def fit(self, X, X_unstable) -> "OneClassSVMBaseline":
        """Fit on stable ``X`` (n, d); ``X_unstable`` (n_u, d) are the negatives the grid is scored on."""
        from sklearn.svm import OneClassSVM

        X = as_matrix(X, "OneClassSVMBaseline.fit X (stable grasps)", min_rows=2)
        if X_unstable is None:
            raise InputError("OneClassSVMBaseline.fit: X_unstable (negatives) is needed to choose nu and gamma")
        neg = as_matrix(X_unstable, "OneClassSVMBaseline.fit X_unstable", n_features=X.shape[1])
        vf = as_fraction(self.validation_fraction, "OneClassSVMBaseline validation_fraction",
                         low_open=True, high_open=True)
        nus = [as_fraction(v, "OneClassSVMBaseline nus", low_open=True) for v in self.nus]
        factors = [float(f) for f in self.gamma_factors]
        if not nus or not factors or min(factors) <= 0:
            raise InputError("OneClassSVMBaseline: nus and gamma_factors must be non-empty, gamma_factors > 0")
        if self.target_fpr is not None:
            as_fraction(self.target_fpr, "OneClassSVMBaseline target_fpr")
        tr, va = validation_split(X.shape[0], vf, int(self.random_state))
        rng = np.random.default_rng(self.random_state)
        cap = as_positive_int(self.max_train, "OneClassSVMBaseline max_train")
        if tr.size > cap:
            tr = np.sort(rng.choice(tr, cap, replace=False))
        X_tr, X_va = X[tr], X[va]
        var = float(X_tr.var())
        base = 1.0 / (X.shape[1] * var) if var > 0 else 1.0
        grid, best = [], None
        for nu in nus:
            for f in factors:
                svm = OneClassSVM(kernel="rbf", nu=nu, gamma=base * f).fit(X_tr)
                tpr = float(np.mean(svm.predict(X_va) == 1))
                fpr = float(np.mean(svm.predict(neg) == 1))
                grid.append((nu, base * f, tpr, fpr))
                key = self._key(tpr, fpr)
                if best is None or key > best[0]:
                    best = (key, svm, nu, base * f, tpr, fpr)
        _, self.svm_, self.nu_, self.gamma_, self.validation_tpr_, self.validation_fpr_ = best
        self.grid_ = grid
        self.n_features_in_ = X.shape[1]
        return self

    def _key(self, tpr: float, fpr: float) -> tuple:
        if self.target_fpr is None:
            return (tpr - fpr, -fpr)
        ok = fpr <= self.target_fpr
        return (ok, tpr if ok else -fpr, -fpr)

    def _check(self, X, what: str) -> np.ndarray:
        if not hasattr(self, "svm_"):
            raise InputError("OneClassSVMBaseline is not fitted: call fit() first")
        return as_matrix(X, f"OneClassSVMBaseline.{what}", n_features=self.n_features_in_)

    def score_samples(self, X) -> np.ndarray:
        """Signed distance to the SVM boundary (n,); > 0 means stable."""
        X = self._check(X, "score_samples X")
        return self.svm_.decision_function(X)

    def predict(self, X) -> np.ndarray:
        """1 (stable) / 0 (unstable) int array (n,)."""
        X = self._check(X, "predict X")
        return (self.svm_.predict(X) == 1).astype(int)
