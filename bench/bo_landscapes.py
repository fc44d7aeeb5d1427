"""Sample efficiency of BO on seed-like synthetic landscapes over the Table 1 grid (issue 23).

    python bench/bo_landscapes.py [--set design|heldout|both] [--seeds N] [--trials 100]
                                  [--methods ours-new,ours-old,exact-ei,botorch,skopt,random]
                                  [--starts shared,own] [--ours-config JSON] [--quick] [--json]

Landscapes: :class:`grasping.pour.landscapes.Landscape` (staged pour penalties +100 ... -300,
a success region of 0.3-1 % of the 1,272,544 grid points, four shapes, three noise levels).
:data:`DESIGN` is the set the BO defaults were chosen on; :data:`HELDOUT` (other geometry
seeds, shares, shape/noise pairings and run seeds) is only reported. No pour episode is run.

Methods (every trial ``i`` of run seed ``s`` draws its noise from the same generator, so the
methods see common random numbers):

- ``ours-new``: ``BayesianOptimizer(hey5_domain(), random_state=s)`` with its defaults and the
  seed's protocol (:func:`learning.bo.run_two_stage`: 5 initial, 50, shrink to predicted
  ``<= -200``, the rest of the budget);
- ``ours-old``: the same with the settings before issue 23 (:data:`OLD_DEFAULTS`);
- ``exact-ei``: the plain reference: Matérn 5/2 GP with maximum-marginal-likelihood
  hyperparameters (no hyperpriors, noise learned), EI (``xi = 0``) maximised exactly over the
  whole grid, no shrink;
- ``botorch``: ``SingleTaskGP`` + ``LogExpectedImprovement`` over 20,000 random grid points per
  iteration (``optimize_acqf_discrete``), as in ``bench/bottle.py``;
- ``skopt``: ``skopt.Optimizer`` (what ``gp_minimize`` runs; GP, EI, ``acq_optimizer="sampling"``)
  on the integer grid indices;
- ``random``: uniform grid points without repetition.

Starts: ``shared``: every method is first told the same 5 uniform grid points drawn from the
run seed; ``own``: each method's default start (ours: its ``initial_design``; exact-ei and
skopt: 5 uniform random; botorch: 5 scrambled Sobol points snapped to the grid).

Figures: per run the share of successful trials (-300) and the first successful trial
(1-based; a run without one counts ``trials + 1``); per landscape and over each set, the mean
share and the median first success per method and start, and their ratios against exact-ei
and botorch (share: method / reference; first success: reference / method, so > 1 is better).
``--quick``: 2 landscapes per set, 1 seed, 40 trials (for development only).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from grasping.pour.domain import hey5_domain  # noqa: E402
from grasping.pour.landscapes import Landscape, is_success  # noqa: E402
from learning.acquisition import maximize_acquisition  # noqa: E402
from learning.bo import PRE_ISSUE23, BayesianOptimizer, run_two_stage  # noqa: E402
from learning.gp import GaussianProcess  # noqa: E402
from learning.gridpost import DomainPosterior  # noqa: E402

DESIGN = [("blob", 1, 0.005, "moderate"), ("two", 2, 0.006, "none"), ("ridge", 3, 0.004, "high"),
          ("offcentre", 4, 0.008, "moderate")]
"""(shape, geometry seed, success share, noise) of the landscapes the defaults were chosen on."""
HELDOUT = [("blob", 101, 0.004, "high"), ("two", 102, 0.008, "moderate"), ("ridge", 103, 0.006, "moderate"),
           ("offcentre", 104, 0.003, "none")]
"""Held-out landscapes: only reported."""
RUN_SEEDS = {"design": 0, "heldout": 1000}
"""First run seed of each set (seeds ``base, base + 1, ...``)."""
N_INITIAL, N_STAGE1, THRESHOLD = 5, 50, -200.0
OLD_DEFAULTS = PRE_ISSUE23
"""``BayesianOptimizer`` settings before issue 23 (:data:`learning.bo.PRE_ISSUE23`)."""
METHODS = ("ours-new", "ours-old", "exact-ei", "botorch", "skopt", "random")
REFERENCES = ("exact-ei", "botorch")


def _noise(seed: int, trial: int) -> np.random.Generator:
    return np.random.default_rng([seed, 7, trial])


def shared_start(domain, seed: int) -> np.ndarray:
    """The 5 shared initial points: uniform grid points (without repetition) of run seed ``seed``."""
    return domain.points()[np.random.default_rng([seed, 5]).choice(domain.size, N_INITIAL, replace=False)]


# -- proposers: propose(xs, ys, i) -> grid point ---------------------------------------------------
def _exact_ei(domain, seed: int):
    def propose(xs, ys, i):
        gp = GaussianProcess("matern52", bounds=(domain.lower, domain.upper), hyperprior=False,
                             n_restarts=3, random_state=seed).fit(np.array(xs), np.array(ys))
        index, _ = maximize_acquisition(DomainPosterior(gp, domain, n_jobs=1), "ei", best=min(ys), xi=0.0)
        return domain.point(index)
    return propose


def _botorch(domain, seed: int, n_candidates: int = 20000):
    import torch
    from botorch.acquisition import LogExpectedImprovement
    from botorch.fit import fit_gpytorch_mll
    from botorch.models import SingleTaskGP
    from botorch.models.transforms import Standardize
    from botorch.optim import optimize_acqf_discrete
    from gpytorch.mlls import ExactMarginalLogLikelihood

    torch.set_num_threads(1)
    lo, hi = domain.lower, domain.upper

    def propose(xs, ys, i):
        torch.manual_seed(seed * 1000 + i)
        X = torch.tensor((np.array(xs) - lo) / (hi - lo), dtype=torch.float64)
        Y = -torch.tensor(ys, dtype=torch.float64).unsqueeze(-1)
        gp = SingleTaskGP(X, Y, outcome_transform=Standardize(m=1))
        fit_gpytorch_mll(ExactMarginalLogLikelihood(gp.likelihood, gp))
        cand = domain.points()[np.random.default_rng([seed, 202, i]).choice(domain.size, n_candidates, replace=False)]
        C = torch.tensor((cand - lo) / (hi - lo), dtype=torch.float64)
        x, _ = optimize_acqf_discrete(LogExpectedImprovement(gp, best_f=Y.max()), q=1, choices=C)
        return x.squeeze(0).numpy() * (hi - lo) + lo
    return propose


def _botorch_start(domain, seed: int) -> np.ndarray:
    import torch

    sobol = torch.quasirandom.SobolEngine(domain.ndim, scramble=True, seed=seed).draw(N_INITIAL).numpy()
    return domain.lower + sobol * (domain.upper - domain.lower)


def _skopt(domain, seed: int, own_start: bool):
    from skopt import Optimizer
    from skopt.space import Integer

    opt = Optimizer([Integer(0, a.size - 1) for a in domain.axes], base_estimator="GP", acq_func="EI",
                    acq_optimizer="sampling", n_initial_points=N_INITIAL if own_start else 0, random_state=seed)
    told = {"n": 0}

    def propose(xs, ys, i):
        for x, y in zip(xs[told["n"]:], ys[told["n"]:]):
            opt.tell([int(np.argmin(np.abs(a - v))) for a, v in zip(domain.axes, x)], float(y))
        told["n"] = len(xs)
        return np.array([a[j] for a, j in zip(domain.axes, opt.ask())])
    return propose


def _random(domain, seed: int):
    idx = np.random.default_rng([seed, 101]).choice(domain.size, 1000, replace=False)
    return lambda xs, ys, i: domain.point(int(idx[i]))


# -- runs -------------------------------------------------------------------------------------------
def _snap(domain, x) -> np.ndarray:
    return np.array([a[int(np.argmin(np.abs(a - v)))] for a, v in zip(domain.axes, x)])


def _run_peer(method: str, land: Landscape, seed: int, trials: int, start: str) -> list[float]:
    domain = land.domain
    init = shared_start(domain, seed) if start == "shared" else None
    if method == "exact-ei":
        base = _exact_ei(domain, seed)
        if init is None:
            init = domain.points()[np.random.default_rng([seed, 303]).choice(domain.size, N_INITIAL, replace=False)]
    elif method == "botorch":
        base = _botorch(domain, seed)
        if init is None:
            init = _botorch_start(domain, seed)
    elif method == "skopt":
        base = _skopt(domain, seed, own_start=init is None)
    else:
        base = _random(domain, seed)
    xs, ys = [], []
    for i in range(trials):
        x = init[i] if init is not None and i < len(init) else base(xs, ys, i)
        x = _snap(domain, x)
        xs.append(x.tolist())
        ys.append(float(land.penalty(x[None], _noise(seed, i))[0]))
    return ys


def _run_ours(config: dict | None, land: Landscape, seed: int, trials: int, start: str) -> list[float]:
    domain = land.domain
    opt = BayesianOptimizer(domain, random_state=seed, n_jobs=1, **(config or {}))
    history = []
    if start == "shared":
        for i, x in enumerate(shared_start(domain, seed)):
            history.append((x, float(land.penalty(x[None], _noise(seed, i))[0])))

    def objective(x):
        return float(land.penalty(np.asarray(x)[None], _noise(seed, opt.n_observations))[0])

    n_initial = len(history) if start == "shared" else opt.n_initial
    opt.n_initial = n_initial
    run_two_stage(objective, opt, n_stage1=N_STAGE1, n_stage2=max(0, trials - n_initial - N_STAGE1),
                  threshold=THRESHOLD, history=history)
    return opt.y.tolist()[:trials]


def run_method(method: str, land: Landscape, seed: int, trials: int, start: str,
               ours: dict | None = None) -> list[float]:
    """Penalties of ``trials`` trials of ``method`` on ``land`` (run seed ``seed``, ``start``
    ``"shared"`` or ``"own"``); ``ours``: settings of a ``BayesianOptimizer`` variant."""
    if method == "ours-new":
        return _run_ours(ours, land, seed, trials, start)
    if method == "ours-old":
        return _run_ours(OLD_DEFAULTS, land, seed, trials, start)
    return _run_peer(method, land, seed, trials, start)


def run_figures(ys: list[float]) -> dict:
    hits = [i + 1 for i, y in enumerate(ys) if is_success(y)]
    return {"share": round(len(hits) / len(ys), 4), "first": hits[0] if hits else None}


def _summary(runs: list[dict], trials: int) -> dict:
    firsts = [r["first"] if r["first"] is not None else trials + 1 for r in runs]
    return {"share_mean": round(float(np.mean([r["share"] for r in runs])), 4),
            "first_median": float(np.median(firsts)), "first_mean": round(float(np.mean(firsts)), 2),
            "never": int(sum(r["first"] is None for r in runs)), "runs": len(runs)}


def _ratios(summary: dict, methods: list[str]) -> dict:
    out = {}
    for ref in REFERENCES:
        if ref not in summary:
            continue
        r = summary[ref]
        out[ref] = {m: {"share": round(summary[m]["share_mean"] / r["share_mean"], 3) if r["share_mean"] else None,
                        "first": round(r["first_median"] / summary[m]["first_median"], 3)}
                    for m in methods if m != ref}
    return out


def bench(sets: list[str], n_seeds: int, trials: int, methods: list[str], starts: list[str],
          n_landscapes: int | None = None, ours: dict | None = None, progress: bool = True) -> dict:
    out: dict = {"trials": trials, "seeds": n_seeds, "methods": methods, "starts": starts,
                 "old_defaults": OLD_DEFAULTS, "new_defaults": BayesianOptimizer(hey5_domain()).config(),
                 "sets": {}, "cpu_s": {}}
    cpu = {m: 0.0 for m in methods}
    for name in sets:
        specs = (DESIGN if name == "design" else HELDOUT)[:n_landscapes]
        seeds = [RUN_SEEDS[name] + k for k in range(n_seeds)]
        runs = {(m, s): [] for m in methods for s in starts}
        lands = []
        for spec in specs:
            land = Landscape(*spec)
            row = {"landscape": land.describe(), "runs": {}, "summary": {}}
            for start in starts:
                for m in methods:
                    per = []
                    for seed in seeds:
                        c0 = time.process_time()
                        fig = run_figures(run_method(m, land, seed, trials, start, ours))
                        cpu[m] += time.process_time() - c0
                        per.append(dict(fig, seed=seed))
                        runs[(m, start)].append(fig)
                        if progress:
                            print(f"{name} {spec[0]}-{spec[1]} {start} {m} s{seed}: {fig}", file=sys.stderr, flush=True)
                    row["runs"].setdefault(start, {})[m] = per
                    row["summary"].setdefault(start, {})[m] = _summary(per, trials)
                row["summary"][start]["ratios"] = _ratios(row["summary"][start], methods)
            lands.append(row)
        overall = {}
        for start in starts:
            overall[start] = {m: _summary(runs[(m, start)], trials) for m in methods}
            overall[start]["ratios"] = _ratios(overall[start], methods)
        out["sets"][name] = {"seeds": seeds, "landscapes": lands, "overall": overall}
    out["cpu_s"] = {m: round(v, 1) for m, v in cpu.items()}
    return out


def _table(result: dict) -> str:
    lines = []
    for name, s in result["sets"].items():
        for start, ov in s["overall"].items():
            lines.append(f"{name} ({start} start): " + "; ".join(
                f"{m} share {v['share_mean']:.3f} first {v['first_median']:.0f}"
                for m, v in ov.items() if m != "ratios"))
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--set", default="both", choices=["design", "heldout", "both"])
    parser.add_argument("--seeds", type=int, default=1)
    parser.add_argument("--trials", type=int, default=100)
    parser.add_argument("--methods", default=",".join(METHODS))
    parser.add_argument("--starts", default="shared,own")
    parser.add_argument("--quick", action="store_true", help="2 landscapes per set, 1 seed, 40 trials")
    parser.add_argument("--ours-config", default=None,
                        help="JSON object of BayesianOptimizer settings for ours-new (design exploration)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args(argv)
    methods = [m for m in args.methods.split(",") if m]
    starts = [s for s in args.starts.split(",") if s]
    bad = [m for m in methods if m not in METHODS] + [s for s in starts if s not in ("shared", "own")]
    if bad or args.seeds < 1 or args.trials < N_INITIAL + 1:
        print(f"bo_landscapes: expected methods from {', '.join(METHODS)}, starts shared/own, --seeds >= 1, "
              f"--trials > {N_INITIAL}; got {bad or (args.seeds, args.trials)}", file=sys.stderr)
        return 2
    try:
        ours = None if args.ours_config is None else dict(json.loads(args.ours_config))
    except (ValueError, TypeError):
        print(f"bo_landscapes: --ours-config: expected a JSON object, got {args.ours_config!r}", file=sys.stderr)
        return 2
    sets = ["design", "heldout"] if args.set == "both" else [args.set]
    seeds, trials, n_land = (1, 40, 2) if args.quick else (args.seeds, args.trials, None)
    t0 = time.perf_counter()
    result = bench(sets, seeds, trials, methods, starts, n_land, ours)
    result["ours_config"] = ours
    result.update(wall_s=round(time.perf_counter() - t0, 1), cpu_total_s=round(time.process_time(), 1),
                  cpus=os.cpu_count(), quick=bool(args.quick))
    if args.json:
        sys.stdout.write(json.dumps(result, sort_keys=True) + "\n")
    else:
        print(_table(result))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
