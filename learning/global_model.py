"""The seed's *global model*: one GP on ``(theta, radius)`` pooled over several bottles.

Each individual (object-specific) model contributes its samples ``(theta_i, P_i)`` (4 grasp
parameters: thumb, index, middle-ring-little joint targets in rad and the grasp-height offset in
m; ``P`` the penalty) plus the bottle's radius at the grasp point (m) as a fifth input. Given a
new bottle's radius, :meth:`GlobalModel.best_for` returns the grasp parameters minimising the
predicted penalty over the whole theta grid (exact, chunked, :mod:`learning.gridpost`).

Inputs are normalised to the theta domain's bounds and, for the radius, to
``[min radius - radius_margin, max radius + radius_margin]`` of the training bottles.

Saved with :func:`graspchain.modelfile.save_arrays` (kind ``learning.global_model``, version 1):
arrays ``X`` ``(n, 5)``, ``y`` ``(n,)``, ``lengthscale`` ``(5,)``, ``signal_variance``,
``noise_variance``, ``lower``/``upper`` ``(5,)`` (normalisation box), ``axis_0``..``axis_3``
(theta domain); JSON meta: kernel, version, data hash, training radii. Loading refits nothing:
the stored hyperparameters rebuild the same Cholesky factor, so predictions are identical.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np

from graspchain.errors import InputError, ModelFileError
from graspchain.modelfile import load_arrays, save_arrays
from learning.domain import DiscreteDomain
from learning.base import ParamsMixin
from learning.checks import as_matrix
from learning.gp import GaussianProcess
from learning.gridpost import DomainPosterior
from learning.kernels import check_kernel

KIND = "learning.global_model"
VERSION = 1


def data_hash(X: np.ndarray, y: np.ndarray) -> str:
    """sha256 of the float64 bytes of ``X`` and ``y`` (identifies the training data)."""
    h = hashlib.sha256()
    h.update(np.ascontiguousarray(X, dtype=np.float64).tobytes())
    h.update(np.ascontiguousarray(y, dtype=np.float64).tobytes())
    return h.hexdigest()


class GlobalModel(ParamsMixin):
    """GP surrogate of the penalty over ``(theta, radius)``.

    Args:
        theta_domain: the grid of grasp parameters (e.g. :func:`grasping.pour.domain.hey5_domain`).
        kernel: ``"matern52"`` (the seed's choice) or ``"rbf"``.
        noise: fixed noise variance (fraction of the penalty variance) or ``None`` (learned).
        n_restarts, random_state: of the hyperparameter fit.
        radius_margin: widening (m) of the training radius range for the normalisation.
        n_jobs: threads of the grid evaluation (``None``: automatic).

    Learned state: ``gp_`` (the fitted :class:`GaussianProcess`), ``radii_`` (sorted distinct
    training radii, m), ``data_hash_``.
    """

    def __init__(self, theta_domain: DiscreteDomain, kernel: str = "matern52", *,
                 noise: float | None = None, n_restarts: int = 3, random_state: int = 0,
                 radius_margin: float = 0.005, n_jobs: int | None = None):
        self.theta_domain = theta_domain
        self.kernel = kernel
        self.noise = noise
        self.n_restarts = n_restarts
        self.random_state = random_state
        self.radius_margin = radius_margin
        self.n_jobs = n_jobs

    def _check_domain(self) -> DiscreteDomain:
        if not isinstance(self.theta_domain, DiscreteDomain):
            raise InputError(f"GlobalModel: expected theta_domain to be a DiscreteDomain, "
                             f"got {type(self.theta_domain).__name__}")
        return self.theta_domain

    def fit(self, theta, penalty, radius) -> "GlobalModel":
        """Fit on pooled samples: ``theta`` ``(n, d)``, ``penalty`` ``(n,)``, ``radius`` ``(n,)`` (m)."""
        domain = self._check_domain()
        theta = as_matrix(theta, "GlobalModel.fit theta", domain.ndim, min_rows=0)
        n = theta.shape[0]
        penalty = np.asarray(penalty, dtype=float)
        radius = np.asarray(radius, dtype=float)
        if penalty.shape != (n,) or radius.shape != (n,):
            raise InputError(f"GlobalModel.fit: expected penalty and radius of shape ({n},), "
                             f"got {penalty.shape} and {radius.shape}")
        if not np.all(np.isfinite(radius)) or np.any(radius <= 0):
            raise InputError("GlobalModel.fit: expected positive finite radii (m)")
        margin = float(self.radius_margin)
        if not np.isfinite(margin) or margin <= 0:
            raise InputError(f"radius_margin: expected a positive number (m), got {self.radius_margin!r}")
        X = np.column_stack([theta, radius])
        lower = np.append(domain.lower, radius.min() - margin)
        upper = np.append(domain.upper, radius.max() + margin)
        gp = GaussianProcess(check_kernel(self.kernel), bounds=(lower, upper), noise_variance=self.noise,
                             n_restarts=self.n_restarts, random_state=self.random_state)
        self.gp_ = gp.fit(X, penalty)
        self.radii_ = np.unique(radius)
        self.data_hash_ = data_hash(X, penalty)
        return self

    def fit_runs(self, runs) -> "GlobalModel":
        """Fit on individual runs: an iterable of ``(theta (k, d), penalty (k,), radius float)``."""
        thetas, penalties, radii = [], [], []
        for i, run in enumerate(runs):
            try:
                theta, penalty, radius = run
            except (TypeError, ValueError):
                raise InputError(f"GlobalModel.fit_runs: run {i}: expected (theta, penalty, radius)") from None
            theta = as_matrix(theta, f"GlobalModel.fit_runs run {i} theta", min_rows=0)
            thetas.append(theta)
            penalties.append(np.asarray(penalty, dtype=float).ravel())
            radii.append(np.full(theta.shape[0], float(radius)))
        if not thetas:
            raise InputError("GlobalModel.fit_runs: expected at least one run, got none")
        return self.fit(np.vstack(thetas), np.concatenate(penalties), np.concatenate(radii))

    def _check_fitted(self) -> None:
        if not hasattr(self, "gp_"):
            raise InputError("GlobalModel is not fitted: call fit(...) or GlobalModel.load(path) first")

    @staticmethod
    def _radius(radius) -> float:
        try:
            r = float(radius)
        except (TypeError, ValueError):
            r = float("nan")
        if not np.isfinite(r) or r <= 0:
            raise InputError(f"radius: expected a positive number of metres, got {radius!r}")
        return r

    def predict(self, theta, radius) -> tuple[np.ndarray, np.ndarray]:
        """Predicted penalty mean and std ``(n,)`` at ``theta`` ``(n, d)`` for one radius (m)."""
        self._check_fitted()
        theta = as_matrix(theta, "GlobalModel.predict theta", self.theta_domain.ndim, min_rows=0)
        X = np.column_stack([theta, np.full(theta.shape[0], self._radius(radius))])
        return self.gp_.predict(X, return_std=True)

    def _posterior(self, radius: float, domain: DiscreteDomain | None) -> DomainPosterior:
        domain = self.theta_domain if domain is None else domain
        if not isinstance(domain, DiscreteDomain) or domain.ndim != self.theta_domain.ndim:
            raise InputError(f"GlobalModel: expected a DiscreteDomain of {self.theta_domain.ndim} axes")
        full = DiscreteDomain(list(domain.axes) + [[self._radius(radius)]])
        return DomainPosterior(self.gp_, full, n_jobs=self.n_jobs)

    def mean_on_domain(self, radius, domain: DiscreteDomain | None = None) -> np.ndarray:
        """Predicted penalty at every point of ``domain`` (default: the theta domain) for one
        radius (m); ``(domain.size,)`` in the domain's flat order."""
        self._check_fitted()
        return self._posterior(radius, domain).mean()

    def best_for(self, radius, kappa: float = 0.0, candidates: int = 4096) -> tuple[np.ndarray, float, float]:
        """``(theta_star (d,), predicted penalty, its std)`` for a bottle of grasp radius
        ``radius`` (m): the theta-domain point of least predicted penalty (``kappa = 0``, lowest
        index on ties), or with ``kappa > 0`` the point of least ``mean + kappa * std`` among
        the ``candidates`` lowest-mean points (a pessimistic choice that prefers well-sampled
        good regions over an isolated low mean; the std is exact at those points)."""
        self._check_fitted()
        try:
            k = float(kappa)
        except (TypeError, ValueError):
            k = float("nan")
        if not np.isfinite(k) or k < 0:
            raise InputError(f"kappa: expected a non-negative number, got {kappa!r}")
        post = self._posterior(radius, None)
        mean = post.mean()
        if k == 0:
            i = int(np.argmin(mean))
            std = float(post.std_at([i])[0])
            return self.theta_domain.point(i), float(mean[i]), std
        m = int(min(max(int(candidates), 1), mean.size))
        idx = np.argpartition(mean, m - 1)[:m] if m < mean.size else np.arange(mean.size)
        idx = np.sort(idx)
        std = post.std_at(idx)
        j = int(np.argmin(mean[idx] + k * std))
        return self.theta_domain.point(int(idx[j])), float(mean[idx[j]]), float(std[j])

    def prior_for(self, radius):
        """The transfer-learning prior mean (seed eqs. 3-5) at ``radius``: a
        :class:`~learning.transfer.GlobalModelPrior`."""
        from learning.transfer import GlobalModelPrior

        self._check_fitted()
        return GlobalModelPrior(self, self._radius(radius))

    # ------------------------------------------------------------------ files
    def save(self, path: str | Path) -> Path:
        """Write ``path`` (``.npz``) and its JSON sidecar; returns the ``.npz`` path."""
        self._check_fitted()
        gp = self.gp_
        arrays = {
            "X": gp.X_train_, "y": gp.y_train_,
            "lengthscale": gp.lengthscale_,
            "signal_variance": np.array(gp.signal_variance_),
            "noise_variance": np.array(gp.noise_variance_),
            "lower": np.asarray(gp.bounds[0], dtype=float), "upper": np.asarray(gp.bounds[1], dtype=float),
        }
        for k, axis in enumerate(self.theta_domain.axes):
            arrays[f"axis_{k}"] = axis
        meta = {
            "kernel": gp.kernel_, "version": VERSION, "data_hash": self.data_hash_,
            "radii": [float(r) for r in self.radii_], "n_samples": int(gp.X_train_.shape[0]),
            "n_axes": self.theta_domain.ndim, "noise": self.noise, "random_state": self.random_state,
            "radius_margin": float(self.radius_margin),
        }
        return save_arrays(path, arrays, kind=KIND, version=VERSION, meta=meta)

    @classmethod
    def load(cls, path: str | Path, n_jobs: int | None = None) -> "GlobalModel":
        """Read a model written by :meth:`save` (no refit: identical predictions)."""
        f = cls.check_file(path)
        meta = f["meta"]
        model = cls(DiscreteDomain(f["axes"]), f["kernel"], noise=meta.get("noise"),
                    random_state=meta.get("random_state", 0),
                    radius_margin=meta.get("radius_margin", 0.005), n_jobs=n_jobs)
        model.gp_ = GaussianProcess(f["kernel"], bounds=(f["lower"], f["upper"]), lengthscale=f["lengthscale"],
                                    signal_variance=f["signal_variance"], noise_variance=f["noise_variance"],
                                    optimize=False).fit(f["X"], f["y"])
        model.radii_ = np.unique(f["X"][:, -1])
        model.data_hash_ = meta["data_hash"]
        return model

    @staticmethod
    def check_file(path: str | Path) -> dict:
        """Every check :meth:`load` makes on a model file (format, version, sha256, complete
        arrays, training-data hash) without building the GP (so no scipy): the file's parts
        ``{"meta", "axes", "kernel", "X", "y", "lengthscale", "lower", "upper",
        "signal_variance", "noise_variance"}``. Raises :class:`~graspchain.errors.ModelFileError`
        naming the file."""
        arrays, side = load_arrays(path, kind=KIND, version=VERSION)
        meta = side.get("meta", {})
        src = str(Path(path).with_suffix(".npz"))
        try:
            parts = {"meta": meta, "axes": [arrays[f"axis_{k}"] for k in range(int(meta["n_axes"]))],
                     "kernel": check_kernel(meta["kernel"]), "X": arrays["X"], "y": arrays["y"],
                     "lengthscale": arrays["lengthscale"], "lower": arrays["lower"], "upper": arrays["upper"],
                     "signal_variance": float(arrays["signal_variance"]),
                     "noise_variance": float(arrays["noise_variance"])}
        except (KeyError, TypeError, ValueError, InputError) as exc:
            raise ModelFileError(f"incomplete global model ({exc.__class__.__name__}: {exc})", source=src) from None
        if data_hash(parts["X"], parts["y"]) != meta.get("data_hash"):
            raise ModelFileError("training data do not match the data_hash in the metadata", source=src)
        return parts
