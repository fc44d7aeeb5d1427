"""How the tactile response, the stiffness feature and ``reg_covar`` were chosen (seed 002).

    python bench/stability_selection.py --data DIR [--json]
    python bench/stability_selection.py --data DIR --blocks [--json]   # K / L / S block weights
    python bench/stability_selection.py --data DIR --residual [--json] # the tactile PCA residual
    python bench/stability_selection.py --data DIR --tactile-reg [--json] # the tactile components' floor

``DIR`` is a ``tactile`` dataset. Its trials store what the sensor was given (per-fingertip normal
force, contact normal, friction force and slip velocity), so they are re-read here with other
electrode responses (``compression_counts`` A of :func:`sim.tactile.compress`; ``linear`` is A =
1e9, i.e. no compression within the data) and each reading is scored with the stiffness feature
``ln K`` (the library's) or ``K`` (the features before this choice) and two ``reg_covar`` values.

The selection criterion uses the **training objects only**: leave one training object out
(cola-can, food-box, box; the training split's trials), fit the GMM on the other two, and score
the left-out object's stable and unstable samples: ROC AUC and the best TPR at FPR <= 10 %
(the issue's target, on an object the model has not seen), averaged over the three. The unseen
cup's figures (the model fitted on all training trials, no threshold) are printed next to them
for reference; they did not take part in the choice.

The response grid and the block weights were run before the features had the tactile PCA's
residual (``GraspFeatures(tactile_residual=False)``, the seed's 14 numbers) and still use those
features, so they reproduce the figures they were chosen by. ``--residual`` compares the
features with and without the per-fingertip residual (the library's default now) on the job's own
readings, at three ``reg_covar`` values, by the same criterion.

``--tactile-reg`` chooses the EM variance floor of the tactile PCA components
(``StabilityTrainConfig.tactile_reg_covar``; the other dimensions keep 0.05) with the library's
whole training path (:func:`grasping.stability.model.fit_stability`: the threshold chosen on
held-out training trials) in six folds of the training trials: each training object left out,
and each training object's heaviest training weight left out (the unseen cup's failure: grasps
heavier than any trained on). Each fold's model scores the left-out trials at its own threshold;
the criterion is the mean TPR over the six folds, among floors whose mean FPR stays <= 10 %.

The re-read takes the pad normals from the first sample's fingertip positions (the hand's own
normals come from the preshape placement 1 mm further out), so the readings differ slightly from
those the job writes with the same A.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import types
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from grasping.stability.data import Trial, frames, load_trials, split_trials  # noqa: E402
from grasping.stability.model import StabilityTrainConfig, fit_stability  # noqa: E402
from learning.roc import auc, roc_from_scores  # noqa: E402
from learning.stability import StabilityEstimator  # noqa: E402
from learning.stability_pipeline import StabilityPipeline  # noqa: E402
from learning.tactile_features import GraspFeatures  # noqa: E402
from sim.tactile import BioTacArray, BioTacConfig  # noqa: E402

RESPONSES = {"A=10": 10.0, "A=30": 30.0, "A=100": 100.0, "linear": 1e9}
LINEAR_K_SCALE = 100.0  # K enters as ln(exp(K / 100)) = K / 100: the min-max map makes that K itself


def reread(trials: list[Trial], compression: float) -> list[Trial]:
    """The trials with ``S`` recomputed from the stored contacts under ``compression_counts``."""
    cfg = BioTacConfig(compression_counts=compression)
    out = []
    for t in trials:
        a = dict(t.arrays)
        pads = -np.asarray(a["fingertips"][0], dtype=float)
        pads[:, 2] = 0.0
        sensor = BioTacArray(pads / np.linalg.norm(pads, axis=1, keepdims=True), config=cfg,
                             seed=int(t.meta["sensor_seed"]))
        S = np.empty_like(a["S"])
        for i in range(S.shape[0]):
            S[i] = sensor.read([types.SimpleNamespace(normal_force_n=a["normal_force"][i, f],
                                                      normal=a["contact_normal"][i, f],
                                                      tangential_force=a["friction_force"][i, f],
                                                      slip_velocity=a["slip_velocity"][i, f]) for f in range(3)])
        a["S"] = S
        out.append(Trial(t.meta, a))
    return out


def _blocks(trials, which: str, stride: int, log_k: bool):
    K, L, S = frames(trials, which, stride)
    return (K if log_k else np.exp(K / LINEAR_K_SCALE)), L, S


def _fit(trials, reg: float, log_k: bool, residual: bool = False) -> StabilityPipeline:
    est = StabilityEstimator(n_components="bic", max_components=20, reg_covar=reg, threshold_bounds="none",
                             random_state=0)
    pipe = StabilityPipeline(GraspFeatures(8, tactile_residual=residual), est)
    return pipe.fit(*_blocks(trials, "positive", 10, log_k), unstable=_blocks(trials, "unstable", 1, log_k))


def _roc(pipe, trials, log_k: bool) -> tuple[float, float]:
    pos = pipe.score_samples(*_blocks(trials, "positive", 10, log_k))
    neg = pipe.score_samples(*_blocks(trials, "unstable", 1, log_k))
    fpr, tpr, _ = roc_from_scores(pos, neg)
    return auc(fpr, tpr), float(tpr[fpr <= 0.10].max())


def evaluate(parts: dict, reg: float, log_k: bool, residual: bool = False) -> dict:
    train = parts["train"]
    loo = {}
    for obj in ("cola-can", "food-box", "box"):
        pipe = _fit([t for t in train if t.object != obj], reg, log_k, residual)
        a, b = _roc(pipe, [t for t in train if t.object == obj], log_k)
        loo[obj] = {"auc": round(a, 4), "best_tpr_at_fpr_0.10": round(b, 4)}
    cup_auc, cup_b10 = _roc(_fit(train, reg, log_k, residual), parts["unseen"], log_k)
    return {"loo": loo, "loo_auc_mean": round(float(np.mean([v["auc"] for v in loo.values()])), 4),
            "loo_best_tpr_at_fpr_0.10_mean": round(float(np.mean([v["best_tpr_at_fpr_0.10"] for v in loo.values()])), 4),
            "cup_auc": round(cup_auc, 4), "cup_best_tpr_at_fpr_0.10": round(cup_b10, 4)}


# (K, L, S) block scales and reg_covar: scaling a block by c before a fit with reg_covar r is a fit
# with r / c^2 on that block (the log-likelihood moves by a constant, so the ROC is that fit's)
BLOCK_VARIANTS = [(1, 1, 1, 0.05), (1, 0.5, 1, 0.05), (1, 0.3, 1, 0.05), (1, 0.2, 1, 0.05), (1, 1, 0.5, 0.05),
                  (1, 1, 2, 0.05), (0.5, 1, 1, 0.05), (2, 1, 1, 0.05), (2, 0.5, 1, 0.05), (1, 0.5, 0.5, 0.05),
                  (1, 1, 1, 0.02), (1, 1, 1, 0.1), (1, 1, 1, 0.2), (1, 0.5, 1, 0.1)]


def _block_roc(fit_trials, eval_trials, scales, reg: float) -> tuple[float, float, int]:
    """Fit the features without the residual and a GMM with the K, L, S blocks scaled; ROC on ``eval_trials``."""
    feats = GraspFeatures(8, tactile_residual=False).fit(*frames(fit_trials, "positive", 10))
    lay = feats.layout
    c = np.ones(lay.n_features)
    for dims, v in zip((lay.k_dims, lay.l_dims, lay.s_dims), scales):
        c[list(dims)] = v
    est = StabilityEstimator(n_components="bic", max_components=20, reg_covar=reg, threshold_bounds="none",
                             random_state=0).fit(feats.transform(*frames(fit_trials, "positive", 10)) * c)
    pos = est.score_samples(feats.transform(*frames(eval_trials, "positive", 10)) * c)
    neg = est.score_samples(feats.transform(*frames(eval_trials, "unstable", 1)) * c)
    fpr, tpr, _ = roc_from_scores(pos, neg)
    return auc(fpr, tpr), float(tpr[fpr <= 0.10].max()), int(est.weights_.size)


def block_rows(parts: dict) -> list[dict]:
    """Leave-one-training-object-out (and, for reference, the cup) for each of :data:`BLOCK_VARIANTS`."""
    train, rows = parts["train"], []
    for *scales, reg in BLOCK_VARIANTS:
        loo = [_block_roc([t for t in train if t.object != o], [t for t in train if t.object == o], scales, reg)
               for o in ("cola-can", "food-box", "box")]
        cup = _block_roc(train, parts["unseen"], scales, reg)
        rows.append({"scales_K_L_S": scales, "reg_covar": reg,
                     "loo_auc_mean": round(float(np.mean([r[0] for r in loo])), 4),
                     "loo_best_tpr_at_fpr_0.10_mean": round(float(np.mean([r[1] for r in loo])), 4),
                     "cup_auc": round(cup[0], 4), "cup_best_tpr_at_fpr_0.10": round(cup[1], 4),
                     "components": [r[2] for r in loo] + [cup[2]]})
    return rows


TACTILE_REG = (0.05, 0.1, 0.2, 0.4)
TRAINING_OBJECTS = ("cola-can", "food-box", "box")


def _rates_at_threshold(pipe: StabilityPipeline, trials) -> dict:
    pos, neg = frames(trials, "positive"), frames(trials, "unstable")
    return {"tpr": round(float(np.mean(pipe.predict(*pos) == 1)), 4),
            "fpr": round(float(np.mean(pipe.predict(*neg) == 1)), 4) if neg[0].shape[0] else None}


def tactile_reg_rows(parts: dict) -> list[dict]:
    """The six folds (object left out, heaviest training weight left out) for each of :data:`TACTILE_REG`."""
    train, rows = parts["train"], []
    folds = {f"without {o}": ([t for t in train if t.object != o], [t for t in train if t.object == o])
             for o in TRAINING_OBJECTS}
    for o in TRAINING_OBJECTS:
        w = max(t.weight_index for t in train if t.object == o)
        out = [t for t in train if t.object == o and t.weight_index == w]
        folds[f"{o} heaviest ({1000 * out[0].meta['nominal_mass_kg']:.0f} g)"] = (
            [t for t in train if not (t.object == o and t.weight_index == w)], out)
    for reg in TACTILE_REG:
        config = StabilityTrainConfig(tactile_reg_covar=reg)
        row = {"tactile_reg_covar": reg, "folds": {}}
        for name, (fit_on, left_out) in folds.items():
            pipe, info = fit_stability(fit_on, config)
            row["folds"][name] = {**_rates_at_threshold(pipe, left_out), "components": info["n_components"]}
        row["mean_tpr"] = round(float(np.mean([f["tpr"] for f in row["folds"].values()])), 4)
        row["mean_fpr"] = round(float(np.mean([f["fpr"] for f in row["folds"].values()])), 4)
        pipe, info = fit_stability(train, config)
        row["cup"] = {**_rates_at_threshold(pipe, parts["unseen"]), "components": info["n_components"]}
        rows.append(row)
    return rows


def _report(out: dict, label, as_json: bool) -> None:
    """One JSON object, or one line per row: ``label(row)`` and its criterion and cup figures."""
    if as_json:
        print(json.dumps(out))
        return
    for r in out["rows"]:
        print(f"{label(r)}  leave-one-object-out AUC {r['loo_auc_mean']:.3f} TPR@10% "
              f"{r['loo_best_tpr_at_fpr_0.10_mean']:.3f} | cup AUC {r['cup_auc']:.3f} TPR@10% "
              f"{r['cup_best_tpr_at_fpr_0.10']:.3f}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", required=True, help="tactile dataset folder")
    ap.add_argument("--json", action="store_true", help="print one JSON object with the figures")
    ap.add_argument("--blocks", action="store_true",
                    help="instead: the library's reading and features with the K, L, S blocks weighted "
                         "(per-block reg_covar), by the same criterion")
    ap.add_argument("--residual", action="store_true",
                    help="instead: the job's readings with and without the per-fingertip tactile PCA residual, "
                         "reg_covar 0.02 / 0.05 / 0.1, by the same criterion")
    ap.add_argument("--tactile-reg", action="store_true",
                    help="instead: the EM variance floor of the tactile PCA components, by six folds of the "
                         "whole training path (objects and heaviest weights left out)")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    trials = load_trials(args.data)
    if args.tactile_reg:
        rows = tactile_reg_rows(split_trials(trials, 0))
        ok = [r for r in rows if r["mean_fpr"] <= 0.10]
        out = {"rows": rows, "chosen": max(ok, key=lambda r: r["mean_tpr"])["tactile_reg_covar"] if ok else None,
               "seconds": round(time.perf_counter() - t0, 1)}
        if args.json:
            print(json.dumps(out))
            return 0
        for r in rows:
            folds = ", ".join(f"{k} {v['tpr']:.3f}/{v['fpr']:.3f}" for k, v in r["folds"].items())
            print(f"tactile reg {r['tactile_reg_covar']:.2f}  mean TPR {r['mean_tpr']:.3f} FPR {r['mean_fpr']:.3f} "
                  f"({folds}) | cup {r['cup']['tpr']:.3f}/{r['cup']['fpr']:.3f}")
        print(f"chosen: tactile_reg_covar {out['chosen']} ({out['seconds']} s)")
        return 0
    if args.residual:
        parts = split_trials(trials, 0)
        rows = [{"tactile_residual": res, "reg_covar": reg, **evaluate(parts, reg, True, res)}
                for res in (False, True) for reg in (0.02, 0.05, 0.1)]
        out = {"rows": rows, "best_by_criterion": max(rows, key=lambda r: r["loo_best_tpr_at_fpr_0.10_mean"]),
               "seconds": round(time.perf_counter() - t0, 1)}
        _report(out, lambda r: f"residual {str(r['tactile_residual']):5s} reg {r['reg_covar']:.2f}", args.json)
        return 0
    if args.blocks:
        rows = block_rows(split_trials(trials, 0))
        out = {"rows": rows, "best_by_criterion": max(rows, key=lambda r: r["loo_best_tpr_at_fpr_0.10_mean"]),
               "seconds": round(time.perf_counter() - t0, 1)}
        _report(out, lambda r: f"K,L,S x{r['scales_K_L_S']} reg {r['reg_covar']:.2f}", args.json)
        return 0
    rows = []
    try:
        from tqdm import tqdm
    except ImportError:  # tqdm is optional here
        def tqdm(x, **_):
            return x
    grid = [(r, k, reg) for r in RESPONSES for k in (True, False) for reg in (0.01, 0.05)]
    parts_of = {}
    for name, k, reg in tqdm(grid, desc="variants", disable=args.json):
        if name not in parts_of:
            parts_of[name] = split_trials(reread(trials, RESPONSES[name]), 0)
        rows.append({"response": name, "stiffness": "ln K" if k else "K", "reg_covar": reg,
                     **evaluate(parts_of[name], reg, k)})
    best = max(rows, key=lambda r: r["loo_best_tpr_at_fpr_0.10_mean"])
    out = {"rows": rows, "chosen": {k: best[k] for k in ("response", "stiffness", "reg_covar")},
           "seconds": round(time.perf_counter() - t0, 1)}
    _report(out, lambda r: f"{r['response']:7s} {r['stiffness']:5s} reg {r['reg_covar']:.2f}", args.json)
    if not args.json:
        print("chosen by the leave-one-object-out TPR at FPR <= 10 %:", out["chosen"], f"({out['seconds']} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
