"""Training and evaluating the grasp-stability estimator on a tactile dataset (seed 002, Sec. IV-B).

:func:`train_stability` fits :class:`learning.stability_pipeline.StabilityPipeline` (tactile
PCA 57 → 8, [−1, 1] normalisation, one-class GMM with the component count chosen by BIC and the
eq.-(3)-bounded threshold chosen on the ROC of the training negatives) on the stable samples
of the positive training trials (:func:`grasping.stability.data.split_trials`; the seed's
positive data).
:func:`evaluate_stability` reports TPR (stable samples of positive trials predicted stable; also
over every stable sample, negative trials' included) and FPR (unstable samples predicted
stable) on the held-out weights of the first three objects and on the unseen
cup (pooled and per object), the ROC curves, and the adaptation-mode breakdown of the negatives
(Sec. IV-C); with
``svm=True`` the one-class SVM baseline (:func:`svm_baseline`) is trained on the same data and
scored the same way. New objects: :mod:`grasping.stability.estimator_population`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from graspchain.config import require
from grasping.stability.data import frames, load_trials, split_trials
from learning.grasp_adaptation import adaptation_breakdown
from learning.ocsvm_baseline import OneClassSVMBaseline
from learning.roc import auc, rates_at, roc_from_scores, threshold_for_fpr
from learning.stability import StabilityEstimator, data_sha256
from learning.stability_pipeline import StabilityPipeline
from learning.tactile_features import GraspFeatures

MODEL_KIND = "gmm-stability"


@dataclass(frozen=True)
class StabilityTrainConfig:
    """Training options: ``stride`` subsamples the stable training frames (100 Hz samples are
    strongly correlated), ``tactile_residual`` adds the tactile PCA's residual per fingertip to
    the features (:meth:`learning.tactile_features.TactilePCA.residual`), ``max_components``
    bounds the BIC search, ``reg_covar`` is the variance added to every covariance diagonal in EM
    (normalised units: the rest lengths are constant within a trial, so without it the
    components collapse onto the training configurations and any other grasp configuration
    scores as impossible) on every dimension but the tactile components', which get
    ``tactile_reg_covar`` (their pattern grows with the grip force, so a wider floor there keeps
    a grasp heavier than those trained on from reading as impossible, while the stiffness, rest
    lengths and the tactile residual, which carries the slip, keep the tight one; chosen by
    ``bench/stability_selection.py --tactile-reg``), ``target_fpr`` is the
    false-positive rate aimed at when choosing the threshold, ``threshold_trials`` the share of
    training trials kept for choosing it (see :func:`train_stability`), and
    ``threshold_bounds`` ``"none"`` (default) keeps the ROC choice and ``"eq3"`` clips it into
    eq. (3)'s ``[a, b]`` (the seed; with the literal reading the interval lies above nearly all
    stable grasps, see docs/stability.md); ``two_sigma`` is the reading of eq. (3)'s "two standard deviations"
    (``"radius"``: Mahalanobis 2, the seed's formula; ``"mass"``: the 95.45 % ellipsoid), which
    also sets the ``f_i`` bound of the adaptation decision."""

    split_seed: int = 0
    stride: int = 10
    n_tactile_components: int = 8
    tactile_residual: bool = True
    max_components: int = 20
    covariance_type: str = "full"
    reg_covar: float = 0.05
    tactile_reg_covar: float = 0.2
    target_fpr: float = 0.10
    threshold_trials: float = 0.2
    threshold_bounds: str = "none"
    two_sigma: str = "radius"
    random_state: int = 0

    def __post_init__(self) -> None:
        require(self.threshold_bounds in ("eq3", "none"), "threshold_bounds", "'eq3' or 'none'",
                self.threshold_bounds)
        require(self.two_sigma in ("radius", "mass"), "two_sigma", "'radius' or 'mass'", self.two_sigma)
        require(self.stride >= 1, "stride", "a positive integer", self.stride)
        require(1 <= self.n_tactile_components <= 57, "n_tactile_components", "an integer in [1, 57]",
                self.n_tactile_components)
        require(isinstance(self.tactile_residual, bool), "tactile_residual", "true or false", self.tactile_residual)
        require(1 <= self.max_components <= 64, "max_components", "an integer in [1, 64]", self.max_components)
        require(0 < self.reg_covar < 1, "reg_covar", "a variance in (0, 1) (normalised units)", self.reg_covar)
        require(0 < self.tactile_reg_covar < 1, "tactile_reg_covar", "a variance in (0, 1) (normalised units)",
                self.tactile_reg_covar)
        require(0 <= self.target_fpr <= 1, "target_fpr", "a fraction in [0, 1]", self.target_fpr)
        require(0 <= self.threshold_trials < 1, "threshold_trials", "a fraction in [0, 1)", self.threshold_trials)


def reg_covar_per_dimension(config: StabilityTrainConfig, features: GraspFeatures) -> list[float]:
    """The GMM's per-dimension ``reg_covar`` (layout.n_features,): ``tactile_reg_covar`` on the
    tactile PCA components, ``reg_covar`` on ``ln K``, ``L`` and the residuals."""
    lay = features.layout
    reg = np.full(lay.n_features, config.reg_covar)
    reg[list(lay.s_dims[:features.n_tactile_components])] = config.tactile_reg_covar
    return [float(v) for v in reg]


def train_stability(root, config: StabilityTrainConfig = StabilityTrainConfig(),
                    progress=None) -> tuple[StabilityPipeline, dict]:
    """Fit the pipeline on the training trials of the dataset in ``root``; returns it and a
    JSON-ready summary (sample counts, BIC choice, threshold, timings). See :func:`fit_stability`
    (``progress(done, total)`` after each component count the BIC search fits)."""
    t0 = time.perf_counter()
    parts = split_trials(load_trials(root), config.split_seed)
    pipe, info = fit_stability(parts["train"], config, progress)
    info["heldout_weights"] = parts["heldout_weights"]
    info["seconds"] = round(time.perf_counter() - t0, 2)
    return pipe, info


def fit_and_threshold_trials(train: list, config: StabilityTrainConfig) -> tuple[list, list]:
    """``(fit, held)``: the training trials the GMM is fitted on and those kept out to choose
    the threshold (``threshold_trials`` of them, drawn with ``random_state``)."""
    order = np.random.default_rng(config.random_state).permutation(len(train))
    n_thr = int(round(config.threshold_trials * len(train)))
    return [train[i] for i in sorted(order[n_thr:])], [train[i] for i in sorted(order[:n_thr])]


def fit_stability(train: list, config: StabilityTrainConfig = StabilityTrainConfig(),
                  progress=None) -> tuple[StabilityPipeline, dict]:
    """Fit the pipeline on the trials ``train`` (:class:`grasping.stability.data.Trial`).

    With ``threshold_trials > 0`` that share of the trials (seeded) is kept out of the
    fit and the threshold is chosen on their samples (ROC at ``target_fpr``, clipped into
    eq. (3)'s bounds with ``threshold_bounds="eq3"``): the estimator's own validation split is
    by sample, and samples of one trial (one grasp configuration) are near copies of each
    other, so a threshold chosen on them is far too optimistic for new configurations.
    ``progress(done, total)`` is called after each component count of the BIC search.
    """
    t0 = time.perf_counter()
    fit, held = fit_and_threshold_trials(train, config)
    pos = frames(fit, "positive", config.stride)
    neg = frames(fit, "unstable")
    feats = GraspFeatures(config.n_tactile_components, tactile_residual=config.tactile_residual)
    est = StabilityEstimator(n_components="bic", max_components=config.max_components,
                             covariance_type=config.covariance_type,
                             reg_covar=reg_covar_per_dimension(config, feats), target_fpr=config.target_fpr,
                             threshold_bounds=config.threshold_bounds, two_sigma=config.two_sigma,
                             random_state=config.random_state)
    pipe = StabilityPipeline(feats, est)
    pipe.fit(*pos, unstable=neg if neg[0].shape[0] else None, on_candidate=progress)
    e = pipe.estimator_
    held_pos, held_neg = frames(held, "positive", config.stride), frames(held, "unstable")
    if held_pos[0].shape[0] and held_neg[0].shape[0]:
        s_pos, s_neg = pipe.score_samples(*held_pos), pipe.score_samples(*held_neg)
        t = threshold_for_fpr(s_neg, config.target_fpr)
        rule = "roc-threshold-trials"
        if config.threshold_bounds == "eq3":
            lo, hi = e.bounds_
            rule += "-clipped-to-a" if t < lo else "-clipped-to-b" if t > hi else ""
            t = float(np.clip(t, lo, hi))
        e.threshold_, e.threshold_rule_ = float(t), rule
        e.validation_tpr_, e.validation_fpr_ = rates_at(s_pos, s_neg, e.threshold_)
    info = {"train_trials": len(fit), "threshold_trials": len(held), "stable_samples": int(pos[0].shape[0]),
            "unstable_samples": int(neg[0].shape[0]),
            "n_components": int(e.n_components_), "bic": [float(b) for b in e.bic_],
            "bic_components": [int(c) for c in e.bic_components_], **e.scores(),
            "tactile_variance_explained": float(np.sum(pipe.features_.pca_.explained_variance_ratio_)),
            "seconds": round(time.perf_counter() - t0, 2)}
    return pipe, info


def _rates(predict, pos, neg) -> dict:
    out = {"stable_samples": int(pos.shape[0]), "unstable_samples": int(neg.shape[0])}
    out["tpr"] = float(np.mean(predict(pos) == 1)) if pos.shape[0] else None
    out["fpr"] = float(np.mean(predict(neg) == 1)) if neg.shape[0] else None
    return out


def _roc(scores_pos, scores_neg) -> dict:
    fpr, tpr, thr = roc_from_scores(scores_pos, scores_neg)
    ok = fpr <= 0.10
    return {"auc": auc(fpr, tpr), "best_tpr_at_fpr_0.10": float(tpr[ok].max()) if ok.any() else 0.0,
            "curve": {"fpr": fpr, "tpr": tpr}}


def svm_baseline(pipe: StabilityPipeline, train: list, stride: int = 10,
                 random_state: int = 0) -> tuple[OneClassSVMBaseline, dict]:
    """The one-class SVM baseline on ``pipe``'s features, trained on the training trials
    ``train`` only (their positive frames, every ``stride``-th, and their negatives choose
    ``nu`` and ``gamma``); returns it and ``{"nu", "gamma", "seconds"}``."""
    t0 = time.perf_counter()
    feats = pipe.features_

    def X(kls) -> np.ndarray:
        return feats.transform(*kls) if kls[0].shape[0] else np.zeros((0, feats.layout.n_features))

    baseline = OneClassSVMBaseline(random_state=random_state)
    baseline.fit(X(frames(train, "positive", stride)), X(frames(train, "unstable")))
    return baseline, {"nu": baseline.nu_, "gamma": baseline.gamma_, "seconds": round(time.perf_counter() - t0, 2)}


def trained_on(pipe: StabilityPipeline, train: list, config: StabilityTrainConfig = StabilityTrainConfig()) -> bool:
    """Whether ``pipe`` was fitted on the trials ``train`` (with ``config``'s fit/threshold split
    and stride): the sha256 of their features equals the one the model file stores."""
    fit, _ = fit_and_threshold_trials(train, config)
    pos, neg = frames(fit, "positive", config.stride), frames(fit, "unstable")
    X_neg = pipe.transform(*neg) if neg[0].shape[0] else None
    return data_sha256(pipe.transform(*pos), X_neg) == pipe.estimator_.data_sha256_


def evaluate_stability(pipe: StabilityPipeline, root, split_seed: int = 0, svm: bool = False,
                       stride: int = 10, random_state: int = 0) -> dict:
    """Figures of ``pipe`` (and the SVM baseline) on the test sets of the dataset in ``root``.

    ROC curves come back as arrays under ``["sets"][name]["gmm_roc"]["curve"]`` (for plots);
    everything else is JSON-ready.
    """
    parts = split_trials(load_trials(root), split_seed)
    feats = pipe.features_

    def X(kls) -> np.ndarray:
        return feats.transform(*kls) if kls[0].shape[0] else np.zeros((0, feats.layout.n_features))

    sets = {"heldout": parts["heldout"], "unseen": parts["unseen"],
            "test": parts["heldout"] + parts["unseen"]}
    baseline = None
    if svm:
        baseline, svm_info = svm_baseline(pipe, parts["train"], stride, random_state)
    out = {"heldout_weights": parts["heldout_weights"], "sets": {}, "estimator": pipe.estimator_.scores()}
    for name, trials in sets.items():
        pos, neg = X(frames(trials, "positive")), X(frames(trials, "unstable"))
        entry = {"trials": len(trials), "gmm": _rates(pipe.estimator_.predict, pos, neg)}
        every_stable = X(frames(trials, "stable"))
        if every_stable.shape[0]:
            entry["gmm"]["tpr_every_stable_sample"] = float(np.mean(pipe.estimator_.predict(every_stable) == 1))
        if pos.shape[0] and neg.shape[0]:
            entry["gmm_roc"] = _roc(pipe.estimator_.score_samples(pos), pipe.estimator_.score_samples(neg))
        if baseline is not None:
            entry["svm"] = _rates(baseline.predict, pos, neg)
            if pos.shape[0] and neg.shape[0]:
                entry["svm_roc"] = _roc(baseline.score_samples(pos), baseline.score_samples(neg))
        if neg.shape[0]:
            entry["negatives_breakdown"] = adaptation_breakdown(pipe.estimator_, neg, layout=feats.layout)
        if name != "test":
            entry["per_object"] = {}
            for obj in sorted({t.object for t in trials}):
                mine = [t for t in trials if t.object == obj]
                p_obj, n_obj = X(frames(mine, "positive")), X(frames(mine, "unstable"))
                entry["per_object"][obj] = {"gmm": _rates(pipe.estimator_.predict, p_obj, n_obj)}
                if baseline is not None:
                    entry["per_object"][obj]["svm"] = _rates(baseline.predict, p_obj, n_obj)
        out["sets"][name] = entry
    all_neg = X(frames(parts["train"] + parts["heldout"] + parts["unseen"], "unstable"))
    if all_neg.shape[0]:
        out["all_negatives_breakdown"] = {"samples": int(all_neg.shape[0]),
                                          **adaptation_breakdown(pipe.estimator_, all_neg, layout=feats.layout)}
    if baseline is not None:
        out["svm"] = svm_info
    return out


def training_split_seed(model_path) -> int:
    """The split seed a trained pipeline file was trained with (its sidecar's ``meta``; 0 if absent)."""
    from graspchain.modelfile import load_arrays
    from learning.stability_pipeline import FORMAT_VERSION, KIND

    _, side = load_arrays(model_path, kind=KIND, version=FORMAT_VERSION)
    return int(side.get("meta", {}).get("split_seed", 0))


def strip_curves(figures: dict) -> dict:
    """``figures`` without the ROC arrays (for ``--json``)."""
    out = {k: v for k, v in figures.items() if k != "sets"}
    out["sets"] = {}
    for name, entry in figures["sets"].items():
        e = {}
        for k, v in entry.items():
            if isinstance(v, dict) and "curve" in v:
                v = {kk: vv for kk, vv in v.items() if kk != "curve"}
            e[k] = v
        out["sets"][name] = e
    return out
