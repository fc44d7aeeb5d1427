"""``graspchain train stability``, ``graspchain eval stability`` and ``graspchain eval adaptation``.

- ``train stability --data DIR [--out trained/stability-gmm]``: fit the GMM stability estimator
  on a ``tactile`` dataset (``graspchain dataset generate datasets/tactile.toml --out DIR``).
- ``eval stability --data DIR [--model M] [--svm] [--plots FOLDER]``: TPR/FPR on the held-out
  weights and the unseen cup, ROC AUC, negatives' adaptation breakdown; plots the ROC and the
  density over the first two tactile components.
- ``eval stability --population val|test --n N [--positives P] [--negatives Q] [--data DIR --svm]``:
  tactile trials recorded on ``stability-v1`` members, the estimator scored on them
  (:mod:`grasping.stability.estimator_population`).
- ``eval adaptation --object cup --runs 5 [--model M]``: the seed's Table II protocol (weight
  added gradually until steady slip), with and without adaptation.
"""

from __future__ import annotations

import argparse

from graspchain.paths import TRAINED_DIR
from grasping.cli.common import add_backend_options, add_progress_flag, progress_bar

DEFAULT_MODEL = str(TRAINED_DIR / "stability-gmm.npz")


def register(top, groups) -> None:
    from grasping.cli.common import SEED_MAX, add_json_flag, float_in, int_in

    seed = int_in(0, SEED_MAX, "a seed")
    train = groups["train"].add_parser("stability", help="fit the GMM grasp-stability estimator (seed 002)")
    train.add_argument("--data", required=True, help="a tactile dataset folder (job kind 'tactile')")
    train.add_argument("--out", default="trained/stability-gmm", help="model path without suffix (.npz + .json)")
    train.add_argument("--stride", type=int, default=10, help="use every N-th stable training sample (default 10)")
    train.add_argument("--max-components", type=int, default=20, help="largest component count BIC tries")
    train.add_argument("--target-fpr", type=float, default=0.10, help="FPR aimed at when choosing the threshold")
    train.add_argument("--threshold-trials", type=float, default=0.2,
                       help="share of training trials kept out of the fit to choose the threshold (default 0.2)")
    train.add_argument("--split-seed", type=seed, default=0, help="seed of the held-out weight choice")
    train.add_argument("--threshold-bounds", choices=("eq3", "none"), default="none",
                       help="clip the ROC threshold into eq. (3)'s [a, b] (eq3, the seed) or not (none, default)")
    train.add_argument("--two-sigma", choices=("radius", "mass"), default="radius",
                       help="eq. (3)'s two standard deviations: Mahalanobis 2 (radius, the seed) or the 95.45 %% "
                            "ellipsoid (mass)")
    train.add_argument("--reg-covar", type=float, default=0.05,
                       help="EM variance floor on ln K, L and the tactile residuals (normalised units; default 0.05)")
    train.add_argument("--tactile-reg-covar", type=float, default=0.2,
                       help="EM variance floor on the tactile PCA components (default 0.2; 0.05 = one floor for all)")
    train.add_argument("--no-tactile-residual", action="store_true",
                       help="leave the tactile PCA's residual out of the features (the seed's 14 numbers)")
    add_json_flag(train)
    add_progress_flag(train)
    train.set_defaults(func=_train)

    ev = groups["eval"].add_parser("stability", help="TPR/FPR and ROC of the stability estimator")
    ev.add_argument("--data", default=None, help="the tactile dataset folder it was trained on (required, except "
                                                 "with --population without --svm)")
    ev.add_argument("--model", default=DEFAULT_MODEL,
                    help="trained estimator (default: the shipped trained/stability-gmm.npz)")
    ev.add_argument("--svm", action="store_true", help="also train (on --data's training trials) and score the "
                                                       "one-class SVM baseline")
    ev.add_argument("--plots", default=None, help="folder for the ROC and density PNGs")
    ev.add_argument("--split-seed", type=seed, default=None, help="held-out weight seed (default: the model's)")
    ev.add_argument("--population", choices=("train", "val", "test"), default=None,
                    help="instead: record tactile trials on the first --n members of this stability-v1 split and "
                         "score the estimator on them (issue 25)")
    ev.add_argument("--n", type=int_in(1, 10_000, "a number of objects"), default=4,
                    help="population members (default 4)")
    ev.add_argument("--positives", type=int_in(0, 100, "a trial count"), default=2,
                    help="positive trials per member (default 2)")
    ev.add_argument("--negatives", type=int_in(0, 100, "a trial count"), default=2,
                    help="negative trials per member (default 2)")
    ev.add_argument("--seed", type=seed, default=0, help="seed of the population trials")
    ev.add_argument("--out", default=None, help="also write the population figures to this JSON file")
    add_json_flag(ev)
    add_progress_flag(ev)
    ev.set_defaults(func=_eval)

    ad = groups["eval"].add_parser("adaptation", help="supported weight with and without grasp adaptation")
    ad.add_argument("--object", default="cup",
                    help="cola-can, food-box, box or cup (default cup), or an object file (.toml) with seed_weights_kg")
    ad.add_argument("--runs", type=int_in(1, 10000, "a run count"), default=5, help="runs per condition (default 5)")
    ad.add_argument("--model", default=DEFAULT_MODEL,
                    help="trained estimator (default: the shipped trained/stability-gmm.npz)")
    ad.add_argument("--rate-gps", type=float_in(0.0, 1000.0, "a rate in g/s", low_open=True), default=5.0,
                    help="weight added per second, g/s (default 5)")
    ad.add_argument("--seed", type=seed, default=0, help="seed of the grasp configurations")
    ad.add_argument("--controller", default="seed", choices=("seed", "stiffen-first", "stiffness-only"),
                    help="how an unstable grasp is corrected (default seed: impedance when some f_i < 2, else "
                         "local exploration; see docs/stability.md)")
    add_progress_flag(ad)
    add_backend_options(ad, "runs")
    add_json_flag(ad)
    ad.set_defaults(func=_adaptation)


def _train(args: argparse.Namespace) -> int:
    from graspchain.config import from_mapping
    from grasping.cli.common import emit_json, progress_bar
    from grasping.stability.model import StabilityTrainConfig, train_stability

    config = from_mapping(StabilityTrainConfig, {"split_seed": args.split_seed, "stride": args.stride,
                                                 "max_components": args.max_components,
                                                 "target_fpr": args.target_fpr,
                                                 "threshold_trials": args.threshold_trials,
                                                 "threshold_bounds": args.threshold_bounds,
                                                 "two_sigma": args.two_sigma,
                                                 "reg_covar": args.reg_covar,
                                                 "tactile_reg_covar": args.tactile_reg_covar,
                                                 "tactile_residual": not args.no_tactile_residual},
                              source="command line")
    with progress_bar(args, config.max_components, "train stability (BIC)", "fit") as bar:
        def progress(done: int, total: int) -> None:
            bar.total = total
            bar.update(done - bar.n)

        pipe, info = train_stability(args.data, config, progress)
    path = pipe.save(args.out, meta={"train": info, "data": str(args.data), "split_seed": args.split_seed})
    figures = {"model": str(path), **info}
    if args.json:
        emit_json(figures)
    else:
        print(f"stability GMM: {info['n_components']} components (BIC), threshold {info['threshold']:.2f} "
              f"({info['threshold_rule']}), validation TPR {info['validation_tpr']:.3f} FPR "
              f"{info['validation_fpr']:.3f}; {info['stable_samples']} stable / {info['unstable_samples']} "
              f"unstable samples; saved {path}")
    return 0


def _eval(args: argparse.Namespace) -> int:
    from graspchain.errors import InputError
    from grasping.cli.common import emit_json
    from grasping.stability.model import evaluate_stability, strip_curves, training_split_seed
    from learning.stability_pipeline import StabilityPipeline

    if args.data is None and (args.population is None or args.svm):
        raise InputError("eval stability: --data (the tactile dataset the model was trained on) is required"
                         + (" for --svm" if args.population else "; or give --population SPLIT"))
    pipe = StabilityPipeline.load(args.model)
    split_seed = training_split_seed(args.model) if args.split_seed is None else args.split_seed
    if args.population is not None:
        return _eval_population(args, pipe, split_seed)
    figures = evaluate_stability(pipe, args.data, split_seed, svm=args.svm)
    if args.plots:
        from grasping.stability.plots import plot_density, plot_roc

        figures["plots"] = [str(plot_roc(figures, args.plots)), str(plot_density(pipe, args.data, args.plots,
                                                                                 split_seed))]
    out = strip_curves(figures)
    if args.json:
        emit_json(out)
    else:
        for name, entry in out["sets"].items():
            g = entry["gmm"]
            line = f"{name}: GMM TPR {g['tpr']:.3f} FPR {g['fpr']:.3f}"
            if "svm" in entry:
                line += f"; SVM TPR {entry['svm']['tpr']:.3f} FPR {entry['svm']['fpr']:.3f}"
            print(line)
    return 0


def _eval_population(args: argparse.Namespace, pipe, split_seed: int) -> int:
    from graspchain.io import atomic_write_json
    from grasping.cli.common import emit_json
    from grasping.stability.data import load_trials, split_trials
    from grasping.stability.estimator_population import evaluate_population
    from grasping.stability.model import svm_baseline, trained_on

    svm, svm_info = None, None
    if args.svm:
        train = split_trials(load_trials(args.data), split_seed)["train"]
        svm, svm_info = svm_baseline(pipe, train)
        svm_info.update(data=str(args.data), model_trained_on_data=trained_on(pipe, train))
    total = args.n * (args.positives + args.negatives)
    with progress_bar(args, total, f"stability estimator on {args.population}", "trial") as bar:
        figures = evaluate_population(pipe, args.population, args.n, args.positives, args.negatives, args.seed,
                                      svm=svm, on_trial=lambda t: bar.update(1))
    figures.update(model=str(args.model), svm=svm_info)
    if args.out:
        atomic_write_json(args.out, figures)
    if args.json:
        emit_json(figures)
    else:
        for name in ("gmm", "svm") if svm is not None else ("gmm",):
            o = figures["overall"][name]
            print(f"{name}: TPR {o['tpr_frames']['rate']} FPR {o['fpr_frames']['rate']} (frames); stable trials "
                  f"accepted {o['stable_trials_accepted']['rate']}, unstable trials missed "
                  f"{o['unstable_trials_missed']['rate']} ({figures['overall']['trials']} trials, {args.n} objects)")
    return 0


def _adaptation(args: argparse.Namespace) -> int:
    from graspchain.errors import InputError
    from grasping.cli.common import emit_json
    from grasping.stability.adaptation import PRESETS
    from grasping.stability.supported_weight import WeightTestConfig, paired_runs, summarise
    from learning.stability_pipeline import StabilityPipeline
    from sim.objects import get

    spec = get(args.object)
    if not getattr(spec, "seed_weights_kg", ()):
        raise InputError(f"--object: expected an object with Table I weights (cola-can, food-box, box, cup, "
                         f"or a box or frustum file with seed_weights_kg), got {args.object!r}")
    StabilityPipeline.load(args.model)  # a missing or corrupt model: one line, exit 2, before any physics
    config = WeightTestConfig(rate_kgps=args.rate_gps / 1000.0, seed=args.seed)
    with progress_bar(args, args.runs, f"adaptation {spec.name}", "run") as bar:
        runs = paired_runs(args.object, args.runs, args.model, config, variants={"with": PRESETS[args.controller]},
                           workers=args.workers, backend=args.backend, address=args.address,
                           on_run=lambda r: bar.update(1))
    figures = summarise(spec.name, runs)
    figures["controller"] = args.controller
    if args.json:
        emit_json(figures)
    else:
        w, a = figures["without"], figures["with"]
        print(f"{spec.name}: supported {w['mean_g']:.1f} ± {w['std_g']:.1f} g without adaptation, "
              f"{a['mean_g']:.1f} ± {a['std_g']:.1f} g with (x{figures['ratio']:.2f}), {args.runs} runs")
    return 0
