"""One-class grasp-stability estimator of Li et al.: a GMM on stable grasps, eqs. (1)-(6).

:class:`StabilityEstimator` works on already featurised, normalised data ``X`` (n, d) (for the
seed d = 14, with the tactile residual 17, see :class:`learning.tactile_features.FeatureLayout`);
raw ``(K, L, S)`` go through :class:`learning.stability_pipeline.StabilityPipeline`.

- Fit: the number of components by BIC over ``1..max_components`` on a seeded training split of X
  (EM by scikit-learn; ``reg_covar`` one variance floor, or one per dimension), then only
  ``weights_`` (m,), ``means_`` (m, d), ``covariances_`` (m, d, d) are kept; every later number is
  computed here with numpy/scipy.
- Threshold (eq. 3): on the **natural-log** likelihood. ``bounds_ = (log a, log b)`` with
  ``log Lik_2sigma(i) = -d/2 log 2pi - 1/2 log|Sigma_i| - r2/2``, the log density of component i
  alone (no prior) at squared Mahalanobis distance ``r2`` from its mean: ``r2 = 4`` (the seed's
  ``e^{-2}``, ``two_sigma="radius"``, default) or ``chi2_d^{-1}(0.9545)`` (``two_sigma="mass"``,
  the same two-sigma probability mass as in 1-D). ``threshold_`` is the threshold
  ``t`` of highest validation TPR with validation FPR <= ``target_fpr`` (negatives
  ``X_unstable``); without negatives it is the ``1 - fallback_tpr`` quantile of held-out stable
  log-likelihoods. By default (``threshold_bounds="none"``) that choice is kept as it is;
  ``threshold_bounds="eq3"``, the seed's literal rule, clips it into ``bounds_``, which in more
  than a few dimensions lies above nearly every stable sample (see :class:`StabilityEstimator`).
- Predict: stable (1) iff ``score_samples(x) > threshold_`` (eq. 1 in log form).
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from graspchain.errors import InputError, ModelFileError
from graspchain.modelfile import load_arrays, save_arrays
from learning import gmm_math
from learning.base import ParamsMixin
from learning.checks import as_dims, as_fraction, as_matrix, as_positive_int
from learning.roc import rates_at, roc_from_scores, threshold_for_fpr

KIND = "stability-gmm"
FORMAT_VERSION = 1
COVARIANCE_TYPES = ("full", "tied", "diag", "spherical")
THRESHOLD_BOUNDS = ("eq3", "none")
TWO_SIGMA_MODES = ("radius", "mass")


def validation_split(n: int, fraction: float, random_state: int) -> tuple[np.ndarray, np.ndarray]:
    """Seeded split of ``range(n)``: ``(train_idx, val_idx)``, ``round(fraction * n)`` for validation.

    With ``fraction > 0`` both parts are kept non-empty (needs ``n >= 2``).
    """
    n_val = int(round(fraction * n))
    if fraction > 0:
        if n < 2:
            raise InputError(f"validation split needs at least 2 samples, got {n}")
        n_val = min(max(n_val, 1), n - 1)
    perm = np.random.default_rng(random_state).permutation(n)
    return np.sort(perm[n_val:]), np.sort(perm[:n_val])


def data_sha256(*arrays: np.ndarray | None) -> str:
    """sha256 over the float64 bytes and shapes of ``arrays`` (``None`` entries count as empty)."""
    h = hashlib.sha256()
    for a in arrays:
        arr = np.zeros((0,)) if a is None else np.ascontiguousarray(a, dtype=np.float64)
        h.update(str(arr.shape).encode())
        h.update(arr.tobytes())
    return h.hexdigest()


class StabilityEstimator(ParamsMixin):
    """GMM density of stable grasps with a likelihood threshold chosen from the data (eq. 1).

    Parameters
    ----------
    n_components : ``"bic"`` or int. ``"bic"``: the count in ``1..max_components`` of least BIC.
    max_components : largest count tried by BIC (capped at the number of training samples).
    covariance_type : EM covariance form (``full``, ``tied``, ``diag``, ``spherical``); stored
        as full (m, d, d) matrices either way.
    reg_covar : added to covariance diagonals during EM (units of X squared): one number for every
        dimension, or a sequence of d positive numbers, one per dimension (see :meth:`fit`).
    target_fpr : false-positive rate aimed at on the validation negatives when choosing the threshold.
    validation_fraction : share of X held out (seeded) for threshold selection; 0 uses the
        training samples (optimistic).
    fallback_tpr : without negatives, the held-out TPR aimed at by the threshold (0.95: on
        bench/stability_defaults.py's hidden mixtures 0.90 left the worst held-out TPR at 0.848,
        in 2-D, below the 0.85 aimed at).
    threshold_bounds : ``"none"`` (default: the ROC/quantile choice as it is) or ``"eq3"``, the
        seed's literal rule: clip that choice into eq. (3)'s ``bounds_ = [log a, log b]``, the
        log densities of single components at Mahalanobis radius 2. It fails in general: in d
        dimensions only ``P(chi2_d < 4)`` of a Gaussian lies inside radius 2 (59 % at d = 4,
        5 % at d = 10, 0.5 % at d = 14), the mixture's priors lower the density further, and
        components of similar spread make [a, b] narrow, so the clipped threshold rejects most
        stable samples (mean held-out TPR 0.47 at 4-D, 0.08 at 10-D, 0.01 at 20-D on
        bench/stability_defaults.py's hidden mixtures, where the unclipped default keeps 0.95).
        ``bounds_`` are computed either way.
    two_sigma : what "two standard deviations" means in eq. (3): ``"radius"`` (the seed's formula,
        Mahalanobis distance 2, ``e^{-2}``) or ``"mass"`` (the radius holding 95.45 % of a d-D
        Gaussian, ``chi2_d^{-1}(0.9545)``; same as ``"radius"`` at d = 1). See docs/stability.md:
        in 14-D only 0.5 % of a Gaussian lies within Mahalanobis distance 2.
    n_init, max_iter : EM restarts and iterations per component count.
    random_state : seed of the split and of EM.

    Learned state: ``weights_`` (m,), ``means_`` (m, d), ``covariances_`` (m, d, d),
    ``threshold_`` (log-likelihood), ``bounds_`` ((log a, log b)), ``n_components_``,
    ``bic_`` (BIC per count in ``bic_components_``), ``validation_tpr_``/``validation_fpr_``
    (NaN when not measured), ``threshold_rule_`` (how the threshold was chosen), ``roc_``
    (validation ``(fpr, tpr, thresholds)`` or None), ``data_sha256_``.
    """

    def __init__(self, n_components: int | str = "bic", max_components: int = 20, covariance_type: str = "full",
                 reg_covar: float | Sequence[float] = 1e-6, target_fpr: float = 0.10, validation_fraction: float = 0.25,
                 fallback_tpr: float = 0.95, threshold_bounds: str = "none", two_sigma: str = "radius",
                 n_init: int = 1, max_iter: int = 200, random_state: int = 0):
        self.n_components = n_components
        self.max_components = max_components
        self.covariance_type = covariance_type
        self.reg_covar = reg_covar
        self.target_fpr = target_fpr
        self.validation_fraction = validation_fraction
        self.fallback_tpr = fallback_tpr
        self.threshold_bounds = threshold_bounds
        self.two_sigma = two_sigma
        self.n_init = n_init
        self.max_iter = max_iter
        self.random_state = random_state

    # ------------------------------------------------------------------ configuration
    def config(self) -> dict[str, Any]:
        """The hyperparameters JSON-ready (a per-dimension ``reg_covar`` as a list of floats): the
        model file's ``config``."""
        params = self.get_params(deep=False)
        if not np.isscalar(params["reg_covar"]):
            params["reg_covar"] = [float(v) for v in np.asarray(params["reg_covar"], dtype=float).ravel()]
        return params

    def _reg_covar(self, d: int | None = None) -> np.ndarray | float:
        """``reg_covar`` checked: a float, or a (d,) array of positive per-dimension values."""
        r = self.reg_covar
        if isinstance(r, (bool, np.bool_, str)):
            raise InputError(f"StabilityEstimator reg_covar: expected a number >= 0 or a sequence of positive "
                             f"numbers, got {r!r}")
        if np.isscalar(r):
            if not isinstance(r, (int, float, np.integer, np.floating)) or not r >= 0:
                raise InputError(f"StabilityEstimator reg_covar: expected a number >= 0, got {r!r}")
            return float(r)
        try:
            arr = np.asarray(r, dtype=float)
        except (TypeError, ValueError):
            raise InputError(f"StabilityEstimator reg_covar: expected a number >= 0 or a sequence of positive "
                             f"numbers, got {r!r}") from None
        if arr.ndim != 1 or arr.size == 0 or not np.all(np.isfinite(arr)) or np.any(arr <= 0):
            raise InputError(f"StabilityEstimator reg_covar: a per-dimension reg_covar must be a 1-D sequence of "
                             f"positive numbers, got {r!r}")
        if d is not None and arr.size != d:
            raise InputError(f"StabilityEstimator reg_covar: expected {d} per-dimension values (one per column "
                             f"of X), got {arr.size}")
        return arr

    def _check_two_sigma(self) -> None:
        if self.two_sigma not in TWO_SIGMA_MODES:
            raise InputError(f"StabilityEstimator two_sigma: expected one of {TWO_SIGMA_MODES}, got {self.two_sigma!r}")

    def _candidates(self, n_train: int) -> list[int]:
        if self.n_components == "bic":
            top = as_positive_int(self.max_components, "StabilityEstimator max_components")
            return list(range(1, min(top, n_train) + 1))
        k = as_positive_int(self.n_components, "StabilityEstimator n_components (an integer or 'bic')")
        if k > n_train:
            raise InputError(f"StabilityEstimator: n_components={k} exceeds the {n_train} training samples")
        return [k]

    def _check_params(self) -> None:
        if self.covariance_type not in COVARIANCE_TYPES:
            raise InputError(f"StabilityEstimator covariance_type: expected one of {COVARIANCE_TYPES}, "
                             f"got {self.covariance_type!r}")
        self._reg_covar()
        as_fraction(self.target_fpr, "StabilityEstimator target_fpr")
        as_fraction(self.validation_fraction, "StabilityEstimator validation_fraction", high_open=True)
        as_fraction(self.fallback_tpr, "StabilityEstimator fallback_tpr")
        if self.threshold_bounds not in THRESHOLD_BOUNDS:
            raise InputError(f"StabilityEstimator threshold_bounds: expected one of {THRESHOLD_BOUNDS}, "
                             f"got {self.threshold_bounds!r}")
        self._check_two_sigma()
        as_positive_int(self.n_init, "StabilityEstimator n_init")
        as_positive_int(self.max_iter, "StabilityEstimator max_iter")
        if isinstance(self.random_state, bool) or not isinstance(self.random_state, (int, np.integer)):
            raise InputError(f"StabilityEstimator random_state: expected an integer seed, got {self.random_state!r}")

    # ------------------------------------------------------------------ fitting
    def fit(self, X, X_unstable=None, on_candidate=None) -> "StabilityEstimator":
        """Fit on stable grasps ``X`` (n, d); ``X_unstable`` (n_u, d) are negatives for the ROC.
        ``on_candidate(done, total)``, if given, is called after each component count BIC tries
        (for progress bars; the fit does not depend on it).

        With a per-dimension ``reg_covar`` r (d,), EM runs on ``X`` with column j scaled by
        ``c_j = sqrt(min(r) / r_j)`` and the scalar floor ``min(r)``, and the mixture is mapped
        back (means / c, covariances / (c c^T)): each M-step covariance is then the data's plus
        ``r_j`` on diagonal j in the units of ``X``. The k-means initialisation, and the shape
        constraint of a ``tied``/``diag``/``spherical`` fit, apply in the scaled space. ``bic_``
        is reported in the units of ``X`` (the scaling moves every count's BIC by the same
        ``2 n sum(ln c)``, so the choice is unchanged).

        Returns ``self``.
        """
        from sklearn.mixture import GaussianMixture

        self._check_params()
        X = as_matrix(X, "StabilityEstimator.fit X (stable grasps)", min_rows=2)
        neg = None if X_unstable is None else as_matrix(
            X_unstable, "StabilityEstimator.fit X_unstable (unstable grasps)", n_features=X.shape[1])
        if neg is not None and neg.shape[0] == 0:
            neg = None
        reg = self._reg_covar(X.shape[1])
        scale = np.ones(X.shape[1]) if np.isscalar(reg) else np.sqrt(reg.min() / reg)
        tr, va = validation_split(X.shape[0], float(self.validation_fraction), int(self.random_state))
        X_tr = X[tr]
        X_va = X[va] if va.size else X_tr
        candidates = self._candidates(X_tr.shape[0])
        bics, best = [], None
        X_em = X_tr * scale
        bic_shift = -2.0 * X_tr.shape[0] * float(np.sum(np.log(scale)))
        for k in candidates:
            gm = GaussianMixture(n_components=k, covariance_type=self.covariance_type,
                                 reg_covar=float(np.min(reg)), n_init=int(self.n_init),
                                 max_iter=int(self.max_iter), random_state=int(self.random_state))
            gm.fit(X_em)
            bics.append(float(gm.bic(X_em)) + bic_shift)
            if best is None or bics[-1] < best[0]:
                best = (bics[-1], gm)
            if on_candidate is not None:
                on_candidate(len(bics), len(candidates))
        gm = best[1]
        m, d = gm.means_.shape
        covs = gmm_math.to_full_covariances(gm.covariances_, self.covariance_type, m, d)
        self._set_parameters(gm.weights_, gm.means_ / scale, covs / np.outer(scale, scale))
        self.bic_ = np.asarray(bics)
        self.bic_components_ = np.asarray(candidates)
        score = lambda A: gmm_math.log_mixture(A, self.weights_, self.means_, self._chols)  # noqa: E731
        self._choose_threshold(score(X_va), None if neg is None else score(neg))
        self.data_sha256_ = data_sha256(X, neg)
        return self

    def _choose_threshold(self, pos: np.ndarray, neg: np.ndarray | None) -> None:
        lo, hi = self.bounds_
        if neg is not None:
            raw = threshold_for_fpr(neg, float(self.target_fpr))
            rule = "roc"
            self.roc_ = roc_from_scores(pos, neg)
        else:
            raw = float(np.quantile(pos, 1.0 - float(self.fallback_tpr)))
            rule = "fallback-quantile"
            self.roc_ = None
        if self.threshold_bounds == "eq3":
            t = float(np.clip(raw, lo, hi))
            rule += "-clipped-to-a" if t > raw else "-clipped-to-b" if t < raw else ""
        elif np.isfinite(raw):
            t = raw
        else:  # target_fpr = 1 without bounds: every threshold qualifies; take one below all scores
            t = float(min(pos.min(), neg.min() if neg is not None else np.inf)) - 1.0
        self.threshold_ = t
        self.threshold_rule_ = rule
        self.validation_tpr_ = float(np.mean(pos > t))
        self.validation_fpr_ = float("nan") if neg is None else rates_at(pos, neg, t)[1]

    def _set_parameters(self, weights, means, covariances) -> None:
        w = np.asarray(weights, dtype=float)
        mu = np.asarray(means, dtype=float)
        cov = np.asarray(covariances, dtype=float)
        if w.ndim != 1 or w.size == 0:
            raise InputError(f"StabilityEstimator: weights must be a non-empty 1-D array (m,), got shape {w.shape}")
        m = w.size
        if mu.ndim != 2 or mu.shape[0] != m:
            raise InputError(f"StabilityEstimator: means must have shape ({m}, d), got {mu.shape}")
        d = mu.shape[1]
        if cov.shape != (m, d, d):
            raise InputError(f"StabilityEstimator: covariances must have shape ({m}, {d}, {d}), got {cov.shape}")
        for name, arr in (("weights", w), ("means", mu), ("covariances", cov)):
            if not np.all(np.isfinite(arr)):
                raise InputError(f"StabilityEstimator: {name} must be finite")
        if np.any(w <= 0) or abs(w.sum() - 1.0) > 1e-6:
            raise InputError(f"StabilityEstimator: weights must be positive and sum to 1, got sum {w.sum():.6g}")
        self._chols = gmm_math.cholesky_factors(cov)
        self.weights_ = w / w.sum()
        self.means_ = mu
        self.covariances_ = cov
        self.n_components_ = m
        self.n_features_in_ = d
        self._marginal_cache: dict[tuple[int, ...], tuple[np.ndarray, np.ndarray]] = {}

    @property
    def log_lik_two_sigma_(self) -> np.ndarray:
        """Eq. (3) ``log Lik_2sigma(i)`` (m,) at the radius set by ``two_sigma``."""
        if not hasattr(self, "_chols"):
            raise InputError("StabilityEstimator is not fitted: call fit() or from_parameters() first")
        radius2 = gmm_math.two_sigma_radius2(self._chols.shape[1], self.two_sigma)
        return gmm_math.log_lik_two_sigma(self._chols, radius2)

    @property
    def bounds_(self) -> tuple[float, float]:
        """Eq. (3) ``(log a, log b)``: least and greatest ``log Lik_2sigma(i)``."""
        lik2 = self.log_lik_two_sigma_
        return float(lik2.min()), float(lik2.max())

    @classmethod
    def from_parameters(cls, weights, means, covariances, threshold: float,
                        two_sigma: str = "radius") -> "StabilityEstimator":
        """A fitted estimator from ``weights`` (m,), ``means`` (m, d), ``covariances`` (m, d, d) and a
        log-likelihood ``threshold`` (any finite value; :attr:`bounds_` are computed for reference)."""
        if isinstance(threshold, bool) or not np.isscalar(threshold) or not np.isfinite(threshold):
            raise InputError(f"StabilityEstimator: threshold must be a finite number (log-likelihood), "
                             f"got {threshold!r}")
        est = cls(n_components=int(np.asarray(weights).size) or 1, two_sigma=two_sigma)
        est._check_two_sigma()
        est._set_parameters(weights, means, covariances)
        est.threshold_ = float(threshold)
        est.threshold_rule_ = "given"
        est.bic_ = None
        est.bic_components_ = None
        est.roc_ = None
        est.validation_tpr_ = est.validation_fpr_ = float("nan")
        est.data_sha256_ = None
        return est

    # ------------------------------------------------------------------ checks
    def _check_fitted(self) -> None:
        if not hasattr(self, "threshold_"):
            raise InputError("StabilityEstimator is not fitted: call fit() or from_parameters() first")

    def _points(self, X, what: str, n_features: int | None = None) -> np.ndarray:
        self._check_fitted()
        return as_matrix(X, f"StabilityEstimator.{what}", n_features=n_features or self.n_features_in_)

    def _marginal(self, dims) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        idx = as_dims(dims, self.n_features_in_)
        key = tuple(idx.tolist())
        if key not in self._marginal_cache:
            mu, cov = gmm_math.marginal(self.means_, self.covariances_, idx)
            self._marginal_cache[key] = (mu, gmm_math.cholesky_factors(cov, "marginal covariances"))
        mu, chol = self._marginal_cache[key]
        return idx, mu, chol

    # ------------------------------------------------------------------ eq. (1)
    def score_samples(self, X) -> np.ndarray:
        """Eq. (1), natural log: ``log p(x | Omega)`` (n,) for ``X`` (n, d)."""
        X = self._points(X, "score_samples X")
        return gmm_math.log_mixture(X, self.weights_, self.means_, self._chols)

    def predict(self, X) -> np.ndarray:
        """1 (stable) where ``log p(x) > threshold_``, else 0 (unstable): int array (n,)."""
        return (self.score_samples(X) > self.threshold_).astype(int)

    def log_component_densities(self, X) -> np.ndarray:
        """``log N(x | mu_i, Sigma_i)`` without priors: (n, m)."""
        X = self._points(X, "log_component_densities X")
        return gmm_math.log_gaussians(X, self.means_, self._chols)

    # ------------------------------------------------------------------ eqs. (4)-(6)
    def mahalanobis(self, q, dims: Sequence[int]) -> np.ndarray:
        """Eq. (4): ``f_i(q) = 1/2 (q - mu_q,i)^T Sigma_q,i^{-1} (q - mu_q,i)`` (n, m), on the marginal
        Gaussians over feature indices ``dims``; ``q`` is (n, len(dims)). ``f_i < 2`` means within
        two standard deviations of component i."""
        idx, mu, chol = self._marginal(dims)
        q = self._points(q, "mahalanobis q", n_features=idx.size)
        return 0.5 * gmm_math.squared_mahalanobis(q, mu, chol)

    def nearest_component(self, q, dims: Sequence[int]) -> np.ndarray:
        """Index of the component of least eq.-(4) distance (priors ignored): int array (n,)."""
        return np.argmin(self.mahalanobis(q, dims), axis=1)

    def responsibilities(self, q, dims: Sequence[int]) -> np.ndarray:
        """``h_i(q)`` of eq. (6) on the marginal over ``dims``: (n, m), rows sum to 1."""
        idx, mu, chol = self._marginal(dims)
        q = self._points(q, "responsibilities q", n_features=idx.size)
        return gmm_math.responsibilities(q, self.weights_, mu, chol)

    def condition_mean(self, q, in_dims: Sequence[int], out_dims: Sequence[int]) -> np.ndarray:
        """Eq. (6), GMR: ``E[x_out | x_in = q]`` (n, len(out_dims)) for ``q`` (n, len(in_dims))."""
        idx_in = as_dims(in_dims, self.n_features_in_, "in_dims")
        idx_out = as_dims(out_dims, self.n_features_in_, "out_dims")
        if np.intersect1d(idx_in, idx_out).size:
            raise InputError(f"condition_mean: in_dims {idx_in.tolist()} and out_dims {idx_out.tolist()} overlap")
        q = self._points(q, "condition_mean q", n_features=idx_in.size)
        out, _ = gmm_math.gmr_mean(q, self.weights_, self.means_, self.covariances_, idx_in, idx_out)
        return out

    # ------------------------------------------------------------------ files
    def to_arrays(self, prefix: str = "") -> dict[str, np.ndarray]:
        """The model as plain arrays: weights, means, covariances, threshold (+ BIC curve if fitted)."""
        self._check_fitted()
        arrays = {prefix + "weights": self.weights_, prefix + "means": self.means_,
                  prefix + "covariances": self.covariances_, prefix + "threshold": np.asarray(self.threshold_)}
        if self.bic_ is not None:
            arrays[prefix + "bic"] = self.bic_
            arrays[prefix + "bic_components"] = self.bic_components_
        return arrays

    @classmethod
    def from_arrays(cls, arrays: Mapping[str, np.ndarray], prefix: str = "") -> "StabilityEstimator":
        try:
            est = cls.from_parameters(arrays[prefix + "weights"], arrays[prefix + "means"],
                                      arrays[prefix + "covariances"], float(arrays[prefix + "threshold"]))
        except KeyError as exc:
            raise InputError(f"StabilityEstimator: array {exc.args[0]!r} missing") from None
        if prefix + "bic" in arrays:
            est.bic_ = np.asarray(arrays[prefix + "bic"], dtype=float)
            est.bic_components_ = np.asarray(arrays.get(prefix + "bic_components"), dtype=int)
        return est

    def scores(self) -> dict[str, Any]:
        """JSON-ready summary: component count, bounds, threshold and validation rates."""
        self._check_fitted()

        def num(v: float) -> float | None:
            return None if v is None or not np.isfinite(v) else float(v)

        return {"n_components": int(self.n_components_), "log_a": self.bounds_[0], "log_b": self.bounds_[1],
                "threshold": self.threshold_, "threshold_rule": self.threshold_rule_,
                "validation_tpr": num(self.validation_tpr_), "validation_fpr": num(self.validation_fpr_)}

    def save(self, path: str | Path, meta: Mapping[str, Any] | None = None) -> Path:
        """Write ``path`` (.npz, no pickle) and its JSON sidecar (config, data hash, scores)."""
        info = {"config": self.config(), "data_sha256": self.data_sha256_, "scores": self.scores()}
        info.update(meta or {})
        return save_arrays(path, self.to_arrays(), kind=KIND, version=FORMAT_VERSION, meta=info)

    @classmethod
    def load(cls, path: str | Path) -> "StabilityEstimator":
        """Read a model written by :meth:`save` (checked kind, version and sha256)."""
        arrays, sidecar = load_arrays(path, kind=KIND, version=FORMAT_VERSION)
        try:
            est = cls.from_arrays(arrays)
        except InputError as exc:
            raise ModelFileError(exc.detail, source=str(Path(path).with_suffix(".npz"))) from None
        restore_metadata(est, sidecar.get("meta", {}), source=str(Path(path).with_suffix(".json")))
        return est


def restore_metadata(est: StabilityEstimator, meta: Mapping[str, Any], source: str | None = None) -> None:
    """Put saved hyperparameters, validation rates and data hash back onto a loaded estimator.

    Raises :class:`ModelFileError` (naming ``source``) when the saved hyperparameters are invalid.
    """
    config = meta.get("config", {}) if isinstance(meta, Mapping) else {}
    for key in est.get_params():
        value = config.get(key) if isinstance(config, Mapping) else None
        if isinstance(value, (int, float, str)) or (key == "reg_covar" and isinstance(value, list)):
            setattr(est, key, value)
    scores = meta.get("scores", {}) if isinstance(meta, Mapping) else {}
    if isinstance(scores, Mapping):
        for key in ("validation_tpr", "validation_fpr"):
            if isinstance(scores.get(key), (int, float)):
                setattr(est, key + "_", float(scores[key]))
        if isinstance(scores.get("threshold_rule"), str):
            est.threshold_rule_ = scores["threshold_rule"]
    if isinstance(meta.get("data_sha256"), str):
        est.data_sha256_ = meta["data_sha256"]
    try:
        est._check_params()
    except InputError as exc:
        raise ModelFileError(f"invalid saved config: {exc.detail}", source=source) from None
