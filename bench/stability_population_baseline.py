"""Choose the slip-stiffening baseline's step and threshold on ``stability-v1`` train members.

    python bench/stability_population_baseline.py [--n 16] [--steps 3 10 30] [--thresholds 0.08 0.15 0.3 0.6]
                                                  [--seed 0] [--json]

Every (step, threshold) pair runs the baseline arm of :mod:`grasping.stability.population` on the
first ``--n`` train members, one trial each, with the seeds ``eval population`` gives trial 0
(common random numbers); prints the success count and the failure modes per pair, best first.
Train members only: val and test are not read.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from grasping.population import trial_seed  # noqa: E402
from grasping.stability import population as sp  # noqa: E402
from sim.objects.populations import members, population  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=16)
    ap.add_argument("--steps", type=float, nargs="+", default=[3.0, 10.0, 30.0])
    ap.add_argument("--thresholds", type=float, nargs="+", default=[0.08, 0.15, 0.3, 0.6])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    pop = population("stability")
    chosen = members(pop, "train", args.n)
    ctx = sp.context()
    rows = []
    for step in args.steps:
        for thr in args.thresholds:
            modes: dict[str, int] = {}
            wins = 0
            for m in chosen:
                r = sp.trial(ctx, m.spec, sp.BASELINE, trial_seed(args.seed, pop.name, m.index, 0),
                             controller=sp.SlipStiffening(step_npm=step, threshold=thr))
                wins += r["success"]
                if not r["success"]:
                    modes[r["failure"]] = modes.get(r["failure"], 0) + 1
            rows.append({"step_npm": step, "threshold": thr, "successes": wins, "trials": len(chosen),
                         "failures": dict(sorted(modes.items()))})
            if not args.json:
                print(f"step {step:6.1f} N/m  threshold {thr:5.2f}: {wins}/{len(chosen)}  {rows[-1]['failures']}",
                      file=sys.stderr, flush=True)
    rows.sort(key=lambda r: -r["successes"])
    out = {"population": pop.name, "split": "train", "n_objects": len(chosen), "seed": args.seed, "grid": rows,
           "seconds": round(time.perf_counter() - t0, 1)}
    if args.json:
        print(json.dumps(out))
    else:
        for r in rows:
            print(f"{r['step_npm']:6.1f} {r['threshold']:5.2f} {r['successes']}/{r['trials']} {r['failures']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
