"""Raw grasps in, stability and adaptation out: :class:`GraspFeatures` + :class:`StabilityEstimator`.

Inputs are raw per-grasp blocks: ``K`` (n, 3) stiffness N/m, ``L`` (n, 3) rest lengths m,
``S`` (n, 57) raw tactile readings. The pipeline fits the PCA and the [-1, 1] normaliser on the
stable grasps, maps negatives with the same maps, and fits the GMM on the result. One model
file holds both (``kind = "stability-pipeline"``, arrays ``features_*`` and ``gmm_*``).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from graspchain.errors import InputError, ModelFileError
from graspchain.modelfile import load_arrays, save_arrays
from learning.base import ParamsMixin
from learning.grasp_adaptation import (N_MAX, AdaptationDecision, ExplorationState,
                                       adaptation_breakdown, decide_adaptation)
from learning.stability import StabilityEstimator, restore_metadata
from learning.tactile_features import GraspFeatures

KIND = "stability-pipeline"
FORMAT_VERSION = 3  # 3: the tactile PCA residual is a feature; 2: the stiffness feature is ln K (1 held K)


class StabilityPipeline(ParamsMixin):
    """Tactile PCA + min-max normalisation + GMM stability estimator.

    ``features`` (:class:`learning.tactile_features.GraspFeatures`) and ``estimator``
    (:class:`StabilityEstimator`) are unfitted templates (defaults: 8 tactile components, 3
    fingers, 19 taxels; BIC up to 20 components). Learned: ``features_``, ``estimator_``.
    """

    def __init__(self, features: GraspFeatures | None = None, estimator: StabilityEstimator | None = None):
        self.features = features
        self.estimator = estimator

    def fit(self, K, L, S, unstable: Sequence | None = None, on_candidate=None) -> "StabilityPipeline":
        """Fit on stable ``(K, L, S)``; ``unstable`` is an optional ``(K_u, L_u, S_u)`` of negatives;
        ``on_candidate`` goes to :meth:`StabilityEstimator.fit` (progress of the BIC search)."""
        template = self.features if self.features is not None else GraspFeatures()
        feats = GraspFeatures(**template.get_params(deep=False))
        feats.fit(K, L, S)
        neg = None
        if unstable is not None:
            if not isinstance(unstable, (tuple, list)) or len(unstable) != 3:
                raise InputError("StabilityPipeline.fit: unstable must be a (K, L, S) triple of arrays")
            neg = feats.transform(*unstable)
        est = StabilityEstimator(**(self.estimator or StabilityEstimator()).get_params(deep=False))
        est.fit(feats.transform(K, L, S), neg, on_candidate=on_candidate)
        self.features_, self.estimator_ = feats, est
        return self

    def _check_fitted(self) -> None:
        if not hasattr(self, "estimator_"):
            raise InputError("StabilityPipeline is not fitted: call fit() or load() first")

    @property
    def layout(self):
        self._check_fitted()
        return self.features_.layout

    def transform(self, K, L, S) -> np.ndarray:
        """Normalised features ``X`` (n, layout.n_features): 17 by default, 14 without the residuals."""
        self._check_fitted()
        return self.features_.transform(K, L, S)

    def score_samples(self, K, L, S) -> np.ndarray:
        """Eq. (1) natural-log likelihood (n,) of raw grasps."""
        X = self.transform(K, L, S)
        return self.estimator_.score_samples(X)

    def predict(self, K, L, S) -> np.ndarray:
        """1 stable / 0 unstable (n,) for raw grasps."""
        X = self.transform(K, L, S)
        return self.estimator_.predict(X)

    def stiffness(self, K, L, S) -> np.ndarray:
        """Eq. (6) stiffness ``E[K | L, S]`` in N/m (n, F); ``K`` only fills the feature vector."""
        X = self.transform(K, L, S)
        lay = self.layout
        k_norm = self.estimator_.condition_mean(X[:, list(lay.q_dims)], lay.q_dims, lay.k_dims)
        return self.features_.stiffness_to_physical(k_norm)

    def decide(self, K, L, S, state: ExplorationState = ExplorationState(), *, f_max: float | None = None,
               n_max: int = N_MAX, rule: str = "distance") -> AdaptationDecision:
        """:func:`learning.grasp_adaptation.decide_adaptation` for one raw grasp (K (3,), L (3,),
        S (57,)), with the stiffness (N/m) and target rest lengths (m) in physical units."""
        X = self.transform(K, L, S)
        if X.shape[0] != 1:
            raise InputError(f"StabilityPipeline.decide: expected one grasp, got {X.shape[0]}")
        dec = decide_adaptation(self.estimator_, X[0], layout=self.layout, f_max=f_max, state=state, n_max=n_max,
                                rule=rule)
        stiff = None if dec.stiffness is None else self.features_.stiffness_to_physical(dec.stiffness)[0]
        target = None if dec.target_rest_length is None else \
            self.features_.rest_length_to_physical(dec.target_rest_length)[0]
        return dataclasses.replace(dec, stiffness=stiff, target_rest_length=target, units="physical")

    def breakdown(self, K, L, S, *, f_max: float | None = None) -> dict[str, float]:
        """Fractions of raw grasps per adaptation mode (see :func:`adaptation_breakdown`)."""
        X = self.transform(K, L, S)
        return adaptation_breakdown(self.estimator_, X, layout=self.layout, f_max=f_max)

    def save(self, path: str | Path, meta: Mapping[str, Any] | None = None) -> Path:
        """Write features and GMM to one ``.npz`` (no pickle) + JSON sidecar."""
        self._check_fitted()
        arrays = {**self.features_.to_arrays("features_"), **self.estimator_.to_arrays("gmm_")}
        f = self.features_
        info = {"config": self.estimator_.config(), "data_sha256": self.estimator_.data_sha256_,
                "scores": self.estimator_.scores(),
                "features": {"n_tactile_components": f.n_tactile_components, "n_fingers": f.n_fingers,
                             "taxels_per_finger": f.taxels_per_finger, "tactile_residual": bool(f.tactile_residual),
                             "stiffness": "ln K (K in N/m)"}}
        info.update(meta or {})
        return save_arrays(path, arrays, kind=KIND, version=FORMAT_VERSION, meta=info)

    @classmethod
    def load(cls, path: str | Path) -> "StabilityPipeline":
        """Read a pipeline written by :meth:`save`."""
        arrays, sidecar = load_arrays(path, kind=KIND, version=FORMAT_VERSION)
        meta = sidecar.get("meta", {})
        n_fingers = meta.get("features", {}).get("n_fingers", 3) if isinstance(meta, Mapping) else 3
        try:
            feats = GraspFeatures.from_arrays(arrays, "features_", n_fingers=int(n_fingers))
            est = StabilityEstimator.from_arrays(arrays, "gmm_")
        except (InputError, TypeError, ValueError) as exc:
            raise ModelFileError(str(exc), source=str(Path(path).with_suffix(".npz"))) from None
        if est.n_features_in_ != feats.layout.n_features:
            raise ModelFileError(f"GMM has {est.n_features_in_} features, the feature maps give "
                                 f"{feats.layout.n_features}", source=str(Path(path).with_suffix(".npz")))
        restore_metadata(est, meta if isinstance(meta, Mapping) else {}, source=str(Path(path).with_suffix(".json")))
        pipe = cls(features=feats, estimator=None)
        pipe.features_, pipe.estimator_ = feats, est
        return pipe
