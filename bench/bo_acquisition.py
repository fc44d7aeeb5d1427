"""BO acquisition benchmark on the seed's Table 1 grid (46 x 52 x 76 x 7 = 1,272,544 points).

    python bench/bo_acquisition.py [--repeats 3] [--counts 80 240] [--dense] [--no-skopt] [--json]

For each number of observations (80 and 240 by default; synthetic seed-like penalties: +100
failures and -100 ... -300 successes, 60 % random points and 40 % around a success region):

- ``fit_s``: one GP fit (Matérn 5/2 ARD, 3 restarts), median of ``--repeats``;
- ``acq_s``: exact EI maximisation over the whole grid given the fitted GP (grid tables +
  point-wise pruning), median; ``acq_cpu_s`` its CPU time (all threads);
- ``ask_s``: a full ``BayesianOptimizer.ask()`` (fit + acquisition), median; ``ask_cpu_s`` its
  CPU time (all threads: on a machine shared with other jobs the wall time can be much longer);
- ``candidates``: points whose score bound reaches the maximum (their exact std is needed);
- with ``--dense``: ``dense_s``, one dense evaluation of mean and std at every point.

With scikit-optimize installed (and no ``--no-skopt``), ``skopt_tell_s`` is the time of
``skopt.Optimizer.tell`` of the last observation at 80 observations (its fit plus its
acquisition over 10,000 *sampled* points, not the whole grid), on the same data.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from learning.acquisition import maximize_acquisition, mean_threshold  # noqa: E402
from grasping.pour.domain import hey5_domain  # noqa: E402
from learning.bo import BayesianOptimizer  # noqa: E402
from learning.gridpost import DomainPosterior  # noqa: E402
from learning.threads import default_jobs  # noqa: E402


def seed_like_penalty(X: np.ndarray) -> np.ndarray:
    """Discrete penalties (+100, -100, -150, -200, -300) from a smooth latent quality."""
    q = np.exp(-(((X[:, 0] - 4.2) / 0.9) ** 2 + ((X[:, 1] - 5.0) / 1.1) ** 2
                 + ((X[:, 2] - 6.5) / 1.6) ** 2 + (X[:, 3] / 0.012) ** 2))
    levels = np.array([100.0, -100.0, -150.0, -200.0, -300.0])
    return levels[np.digitize(q, [0.2, 0.4, 0.6, 0.8])]


def observations(domain, n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    n_rand = int(round(0.6 * n))
    X = domain.points()[rng.choice(domain.size, n_rand, replace=False)]
    centre = np.array([4.2, 5.0, 6.5, 0.0])
    near = centre + rng.normal(0.0, [0.5, 0.6, 0.8, 0.007], size=(n - n_rand, 4))
    X = np.vstack([X, [domain.snap(x) for x in near]])
    return X, seed_like_penalty(X)


def _median(f, repeats: int):
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def bench_count(domain, n: int, repeats: int, dense: bool) -> dict:
    X, y = observations(domain, n)
    opt = BayesianOptimizer(domain, random_state=0)
    for x, v in zip(X, y):
        opt.tell(x, v)
    history = opt.history_records()

    fit_s, gp = _median(lambda: BayesianOptimizer.from_history(history).fit(), repeats)

    def acquire():
        post = DomainPosterior(gp, domain)
        return maximize_acquisition(post, "ei", best=float(y.min()), xi=0.01)

    c0 = time.process_time()
    acq_s, (index, value) = _median(acquire, repeats)
    acq_cpu = (time.process_time() - c0) / repeats

    asks, ask_cpu = [], []
    for _ in range(repeats):
        fresh = BayesianOptimizer.from_history(history)    # a fresh optimiser: ask() refits the GP
        c0 = time.process_time()
        fresh.ask()
        ask_cpu.append(time.process_time() - c0)
        asks.append(fresh.last_ask)
    ask_s, last = statistics.median(a["seconds"] for a in asks), asks[-1]

    post = DomainPosterior(gp, domain)
    mean = post.mean()
    threshold = mean_threshold("ei", value - 1e-12 * max(1.0, abs(value)), post.prior_std(),
                               float(y.min()), 0.01)
    out = {"observations": n, "fit_s": round(fit_s, 4), "acq_s": round(acq_s, 4),
           "acq_cpu_s": round(acq_cpu, 4), "ask_s": round(ask_s, 4),
           "ask_cpu_s": round(statistics.median(ask_cpu), 4),
           "candidates": int(np.count_nonzero(mean <= threshold)),
           "table_path": bool(post.uses_table), "best_index": int(index),
           "ask_index_matches": int(last["index"]) == int(index)}
    if dense:
        t0 = time.perf_counter()
        post.mean_std()
        out["dense_s"] = round(time.perf_counter() - t0, 4)
    return out


def bench_skopt(domain, n: int) -> dict | None:
    try:
        from skopt import Optimizer
        from skopt.space import Integer
    except ImportError:
        return None
    X, y = observations(domain, n)
    idx = np.array([[int(np.argmin(np.abs(a - v))) for a, v in zip(domain.axes, x)] for x in X])
    dims = [Integer(0, s - 1) for s in domain.shape]
    opt = Optimizer(dims, base_estimator="GP", acq_func="EI", acq_optimizer="sampling",
                    random_state=0, n_initial_points=5)
    opt.tell(idx[:-1].tolist(), y[:-1].tolist())
    t0 = time.perf_counter()
    opt.tell(idx[-1].tolist(), float(y[-1]))
    return {"observations": n, "skopt_tell_s": round(time.perf_counter() - t0, 4),
            "skopt_candidates": 10000}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--counts", type=int, nargs="+", default=[80, 240])
    parser.add_argument("--dense", action="store_true", help="also time one dense evaluation")
    parser.add_argument("--no-skopt", action="store_true")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args(argv)
    domain = hey5_domain()
    result = {"grid_points": domain.size, "grid_shape": list(domain.shape), "n_jobs": default_jobs(),
              "cpus": os.cpu_count(), "load_avg_1m_before": round(os.getloadavg()[0], 2),
              "results": [bench_count(domain, n, args.repeats, args.dense) for n in args.counts]}
    if not args.no_skopt:
        result["skopt"] = bench_skopt(domain, 80)
    result["load_avg_1m_after"] = round(os.getloadavg()[0], 2)
    if args.json:
        sys.stdout.write(json.dumps(result, sort_keys=True) + "\n")
        return 0
    print(f"grid {domain!r}, {result['n_jobs']} threads, load {result['load_avg_1m_before']}"
          f" -> {result['load_avg_1m_after']}")
    for r in result["results"]:
        line = (f"{r['observations']:4d} obs: ask {r['ask_s']:.3f} s (cpu {r['ask_cpu_s']:.3f} s) "
                f"= fit {r['fit_s']:.3f} s + EI over the "
                f"grid {r['acq_s']:.3f} s (cpu {r['acq_cpu_s']:.3f} s, {r['candidates']} exact-std points)")
        if "dense_s" in r:
            line += f"; dense mean+std {r['dense_s']:.3f} s"
        print(line)
    if result.get("skopt"):
        print(f"skopt gp_minimize-style tell at 80 obs (fit + EI on 10,000 sampled points): "
              f"{result['skopt']['skopt_tell_s']:.3f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
