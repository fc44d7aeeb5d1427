"""Grasp-stability benchmark (seed 002, Li et al.): estimators, negatives, Table II.

    python bench/stability.py --data DIR [--model trained/stability-gmm.npz] [--runs 5]
                              [--objects cola-can food-box box cup] [--plots docs/img] [--json]

``DIR`` is a ``tactile`` dataset (``graspchain dataset generate datasets/tactile.toml --out DIR``).

1. Estimators, side by side on the same split (held-out weights of cola-can, food-box and box;
   the unseen cup): the GMM with its ROC threshold clipped into eq. (3)'s [a, b] with the
   literal "two standard deviations" (``eq3_radius``, the seed) and with the 95.45 % ellipsoid
   (``eq3_mass``), the GMM with the unclipped ROC threshold (``roc_unclipped``), the model
   given by ``--model`` (``chosen``), and the one-class SVM baseline: TPR, FPR, ROC AUC, the
   best TPR at FPR <= 10 % on the test ROC, the BIC component count. Seed: GMM 82.27 % /
   15.01 %, SVM 84.66 % / 29.72 %.
2. Negatives: the share classified stable and the impedance/exploration split of the rest
   (seed: 8.70 %, 33.70 %, 57.60 %).
3. Table II: the supported weight without adaptation and with each controller of
   ``grasping.stability.adaptation.PRESETS`` (the seed's rule, stiffen-first, stiffness-only) on the same
   grasps, ``--runs`` runs per object, mean ± std and the ratios (seed: cola can 17.2/69.0, food box 12.8/84.0, box 37.2/121.2,
   cup 15.0/146.4 g).
4. The response of eq. (6) to weight poured in at constant stiffness (the loading negatives).
Plots: ROC, the density over the first two tactile components (Fig. 7), the adaptation path
of the first cup run (Fig. 11), Table II bars.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from grasping.stability.supported_weight import summarise  # noqa: E402
from grasping.stability.model import StabilityTrainConfig, evaluate_stability, strip_curves, train_stability  # noqa
from grasping.stability.data import load_trials  # noqa: E402
from grasping.stability.adaptation import PRESETS  # noqa: E402
from grasping.stability.supported_weight import WeightTestConfig, paired_runs  # noqa: E402
from learning.stability_pipeline import StabilityPipeline  # noqa: E402

SEED = {"gmm": {"tpr": 0.8227, "fpr": 0.1501}, "svm": {"tpr": 0.8466, "fpr": 0.2972},
        "negatives": {"stable": 0.087, "impedance": 0.337, "explore": 0.576},
        "table2_g": {"cola-can": (17.2, 69.0), "food-box": (12.8, 84.0), "box": (37.2, 121.2), "cup": (15.0, 146.4)}}


VARIANTS = {"eq3_radius": dict(threshold_bounds="eq3", two_sigma="radius"),
            "eq3_mass": dict(threshold_bounds="eq3", two_sigma="mass"),
            "roc_unclipped": dict(threshold_bounds="none")}


def bench_estimators(data: str, model: str | None, plots: str | None,
                     max_components: int = 20) -> tuple[dict, StabilityPipeline]:
    """Train the three threshold variants (and take ``model`` as the chosen one if given), score
    them and the SVM on the test sets."""
    out = {"variants": {}}
    trained = {}
    for name, kw in VARIANTS.items():
        pipe, info = train_stability(data, StabilityTrainConfig(max_components=max_components, **kw))
        trained[name] = pipe
        figures = evaluate_stability(pipe, data, svm=name == "roc_unclipped")
        out["variants"][name] = {"train": {k: v for k, v in info.items() if k != "bic"}, **strip_curves(figures)}
        if name == "roc_unclipped":
            roc_figures = figures
            out["bic_curve"] = dict(zip(map(str, info["bic_components"]), [round(b, 1) for b in info["bic"]]))
    chosen = StabilityPipeline.load(model) if model else trained["roc_unclipped"]
    if model:
        out["chosen"] = {"model": model, **strip_curves(evaluate_stability(chosen, data))}
    if plots:
        from grasping.stability.plots import plot_density, plot_roc

        out["plots"] = [str(plot_roc(roc_figures, plots)), str(plot_density(chosen, data, plots))]
    return out, chosen


def bench_gmr_response(pipe, data: str) -> dict:
    """How eq. (6) responds to weight poured in at constant stiffness (the loading negatives):
    ``E[K | L, S] / K`` at the first sample and at the last stable sample before the slip, and
    the least-squares slope of that ratio against ``mass / initial mass`` over the stable samples.
    A prescriptive regression would rise with the load (the seed's Fig. 11)."""
    first, last, xs, ys = [], [], [], []
    for t in load_trials(data):
        if t.meta.get("negative_kind") != "loading":
            continue
        a = t.arrays
        stable = np.flatnonzero(a["label"] == 1)
        if stable.size < 5:
            continue
        ratio = pipe.stiffness(a["K"][stable], a["L"][stable], a["S"][stable]).mean(axis=1) / a["K"][stable].mean(axis=1)
        load = a["mass"][stable] / a["mass"][0]
        first.append(ratio[0])
        last.append(ratio[-1])
        xs.append(load)
        ys.append(ratio)
    x, y = np.concatenate(xs), np.concatenate(ys)
    slope = float(np.polyfit(x, y, 1)[0])
    return {"trials": len(first), "gmr_over_k_first": float(np.mean(first)), "gmr_over_k_last_stable": float(np.mean(last)),
            "load_ratio_last_stable": float(np.mean([v[-1] for v in xs])), "slope_per_unit_load_ratio": slope}


def bench_table2(model: str, objects, runs: int, rate_gps: float, plots: str | None, workers: int = 2) -> dict:
    """Table II: every run without adaptation and with each controller of
    :data:`grasping.stability.adaptation.PRESETS`, on the same grasps (same ``K_min``)."""
    config = WeightTestConfig(rate_kgps=rate_gps / 1000.0)
    table, logs = {}, {}
    for name in objects:
        res = paired_runs(name, runs, model, config, variants=PRESETS, workers=workers)
        for run in range(runs):
            print(f"  {name} run {run}: " + ", ".join(f"{c} {res[c][run]['supported_kg'] * 1000:.1f} g" for c in res),
                  file=sys.stderr)
        logs[name] = res["seed"][0]["log"]
        table[name] = summarise(name, res)
        seed_wo, seed_with = SEED["table2_g"][name]
        table[name]["seed_g"] = {"without": seed_wo, "with": seed_with, "ratio": round(seed_with / seed_wo, 2)}
    min_ratio = {c: min(t["ratios"][c] for t in table.values()) for c in PRESETS}
    out = {"objects": table, "min_ratio": min_ratio, "rate_gps": rate_gps, "runs": runs,
           "controllers": {c: {**dataclasses.asdict(s), "f_max": None if s.f_max is None else str(s.f_max)}
                           for c, s in PRESETS.items()}}
    if plots:
        from grasping.stability.plots import plot_adaptation_path, plot_supported_weight

        first = "cup" if "cup" in logs else objects[0]
        pipe = StabilityPipeline.load(model)
        out["plots"] = [str(plot_supported_weight(table, plots)),
                        str(plot_adaptation_path(pipe, logs[first], plots,
                                                 title=f"Seed rule, {first} run 0, +{rate_gps:g} g/s"))]
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", required=True, help="tactile dataset folder")
    parser.add_argument("--model", default=None, help="the trained estimator used for adaptation (default: "
                                                      "train one with the unclipped ROC threshold)")
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--objects", nargs="+", default=["cola-can", "food-box", "box", "cup"])
    parser.add_argument("--rate-gps", type=float, default=5.0)
    parser.add_argument("--plots", default=None, help="folder for PNGs (e.g. docs/img)")
    parser.add_argument("--max-components", type=int, default=20, help="largest GMM component count BIC tries")
    parser.add_argument("--workers", type=int, default=2, help="processes for the Table II runs")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    est, pipe = bench_estimators(args.data, args.model, args.plots, args.max_components)
    est["gmr_response"] = bench_gmr_response(pipe, args.data)
    with tempfile.TemporaryDirectory() as tmp:
        model = args.model or str(pipe.save(Path(tmp) / "stability-gmm"))
        table2 = bench_table2(model, args.objects, args.runs, args.rate_gps, args.plots, args.workers)
    figures = {"estimators": est, "table2": table2, "seed": SEED, "seconds": round(time.perf_counter() - t0, 1)}
    unseen = (est.get("chosen") or est["variants"]["roc_unclipped"])["sets"]["unseen"]["gmm"]
    met = unseen["tpr"] is not None and unseen["fpr"] is not None and unseen["tpr"] >= 0.9 and unseen["fpr"] <= 0.1
    figures["targets"] = {"unseen_tpr>=0.90_at_fpr<=0.10": bool(met),
                          "adaptation_ratio>=4_on_every_object": {c: bool(r is not None and r >= 4.0)
                                                                  for c, r in table2["min_ratio"].items()}}
    if args.json:
        print(json.dumps(figures, sort_keys=True, allow_nan=False, default=float))
    else:
        print(json.dumps(figures, indent=1, sort_keys=True, default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main())
