"""The shipped grasp-stability estimator on ``stability-v1`` members (issue 25): TPR / FPR on new objects.

    python bench/stability_estimator_population.py --split val|test [--n 4] [--positives 2] [--negatives 2]
                                                   [--data DIR] [--model trained/stability-gmm.npz] [--json]

Tactile trials of the ``tactile`` job's protocol on the first ``--n`` members of the split
(:mod:`grasping.stability.estimator_population`), scored with the model's stored threshold;
with ``--data`` (the tactile training dataset, ``graspchain dataset generate datasets/tactile.toml``)
the one-class SVM baseline is trained on its training trials and scored on the same frames.
One process. Prints the overall, per-kind and per-weight-band TPR / FPR (frames and trials).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from grasping.stability.data import load_trials, split_trials  # noqa: E402
from grasping.stability.estimator_population import evaluate_population  # noqa: E402
from grasping.stability.model import svm_baseline, trained_on, training_split_seed  # noqa: E402
from learning.stability_pipeline import StabilityPipeline  # noqa: E402


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--split", choices=("train", "val", "test"), default="val")
    parser.add_argument("--n", type=int, default=4)
    parser.add_argument("--positives", type=int, default=2)
    parser.add_argument("--negatives", type=int, default=2)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--data", default=None, help="tactile training dataset (for the SVM baseline)")
    parser.add_argument("--model", default=str(ROOT / "trained" / "stability-gmm.npz"))
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    pipe = StabilityPipeline.load(args.model)
    svm, svm_info = None, None
    if args.data:
        train = split_trials(load_trials(args.data), training_split_seed(args.model))["train"]
        svm, svm_info = svm_baseline(pipe, train)
        svm_info.update(data=args.data, model_trained_on_data=trained_on(pipe, train))
    figures = evaluate_population(pipe, args.split, args.n, args.positives, args.negatives, args.seed, svm=svm)
    figures["svm"] = svm_info
    if args.json:
        print(json.dumps(figures, sort_keys=True, allow_nan=False))
        return 0
    for part in ("overall", *(f"per_kind/{k}" for k in figures["per_kind"]),
                 *(f"per_band/{b}" for b in figures["per_band"])):
        entry = figures["overall"] if part == "overall" else figures[part.split("/")[0]][part.split("/")[1]]
        for name in ("gmm", "svm"):
            if name in entry:
                e = entry[name]
                print(f"{part:22s} {name}: TPR {e['tpr_frames']['rate']} {e['tpr_frames']['wilson95']} "
                      f"FPR {e['fpr_frames']['rate']} {e['fpr_frames']['wilson95']}; stable trials accepted "
                      f"{e['stable_trials_accepted']['accepted']}/{e['stable_trials_accepted']['n']}, "
                      f"unstable trials missed {e['unstable_trials_missed']['accepted']}/"
                      f"{e['unstable_trials_missed']['n']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
