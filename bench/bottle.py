"""Seed-001 benchmark: squeezable-bottle curves, hand transmission, sample efficiency, validation.

    python bench/bottle.py [--parts curves,hand,efficiency,acquisition,validation,plots]
                           [--peers random,skopt,botorch] [--trials 80] [--workers 1] [--json]

Parts (each caches its result under ``runs/pour/bench/`` and reuses it on the next run; the
training logs come from ``graspchain train bo`` in ``runs/pour/``):

- ``curves``: measured force-deflection of one wall stave of every seed-001 preset (probe
  pushed at constant forces, :func:`sim.objects.squeezable.measure_force_deflection`);
- ``hand``: squeezing force of each actuator's fingers against a fixed cylinder (r = 22.5,
  30.5 and 38 mm, the training bottles' grasp radii) per actuator angle, and its slope beyond first contact (N per rad of over-closure);
- ``efficiency``: bottle A, ours (the ``train bo`` log) versus scikit-optimize ``gp_minimize``
  (EI, 5 random starts), BoTorch (SingleTaskGP + LogEI over 20,000 random domain points per
  iteration), random search and the 375-point grid (the ``eval grid`` log): trials to the first
  full-task success and the share of successful trials within ``--trials``; every peer's trial
  ``i`` runs the same episode seed as ours;
- ``acquisition``: seconds per ``ask()`` on the full Table 1 grid with 80 (bottle A) and 240
  (A, B, C pooled) observations;
- ``modes``: failure modes of all logged bottle-a trials by closure (loose / medium / tight);
- ``validation``: 25 validation trials (5 positions x 5) of the individual models' predicted
  optima (A, B, C), two random successful grid samples (A), the global model on A-E and the
  juice box, and bottle D after fine-tuning (``train finetune`` log);
- ``plots``: the seed's Fig. 3 (samples over the domain and penalty per iteration) and the
  curves, as PNG under ``docs/img/``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from graspchain.io import atomic_write_json, read_json  # noqa: E402
from grasping.pour.episodes import Episode, run_episode  # noqa: E402
from graspchain.io import TrialLog  # noqa: E402
from grasping.pour.jobs import _summary, evaluate, resolve_policy, run_samples, train_bo  # noqa: E402
from grasping.pour.domain import hey5_domain  # noqa: E402
from learning.bo import PRE_ISSUE23, BayesianOptimizer  # noqa: E402
from sim.objects.squeezable import SEED001_BOTTLES, measure_force_deflection, squeezable  # noqa: E402
from sim.tasks.pour import SUCCESS_PENALTY  # noqa: E402
from sim.world import World  # noqa: E402

RUNS = ROOT / "runs" / "pour"
CACHE = RUNS / "bench"
IMG = ROOT / "docs" / "img"
MODEL = ROOT / "trained" / "global-bo.npz"


def _cached(name: str, make):
    path = CACHE / f"{name}.json"
    if path.is_file():
        return read_json(path)
    t0 = time.perf_counter()
    out = make()
    out["bench_seconds"] = round(time.perf_counter() - t0, 2)
    atomic_write_json(path, out)
    return out


# -- curves and hand -------------------------------------------------------------------------
def bench_curves() -> dict:
    out = {}
    with World(seed=0) as world:
        for name in SEED001_BOTTLES:
            b = squeezable(name)
            fmax = float(b.wall.force(b.wall.travel_m * 0.95, b.stiffness_npm))
            forces = np.linspace(0.0, fmax, 14)[1:]
            d = measure_force_deflection(world, b, forces)
            out[name] = {"forces_n": forces.round(4).tolist(), "deflection_m": d.round(6).tolist(),
                         "stiffness_npm": b.stiffness_npm,
                         "buckle_force_n": float(b.wall.force(b.wall.buckle_deflection_m, b.stiffness_npm)),
                         "squirt_force_n": float(b.wall.force(b.wall.squirt_deflection_m, b.stiffness_npm)),
                         "measured_stiffness_npm": float(np.polyfit(d[d < b.wall.buckle_deflection_m * 0.9],
                                                                    forces[d < b.wall.buckle_deflection_m * 0.9], 1)[0]),
                         "mass_kg": b.mass_kg, "grasp_radius_m": b.bottle.grasp_point()[1]}
    return out


def bench_hand() -> dict:
    import pybullet as p

    from sim.hands.hey5 import ACTUATOR_MAX, HandConfig, Hey5Hand

    cfg = HandConfig(position_error_m=0.0)
    out = {}
    for radius in (0.0225, 0.0305, 0.038):  # the training bottles' grasp radii
        with World(seed=0) as world:
            b = world.bullet
            axis = np.array([0.0, 0.0, 0.15])
            cyl = b.createMultiBody(0, b.createCollisionShape(p.GEOM_CYLINDER, radius=radius, height=0.2), -1,
                                    basePosition=axis.tolist())
            hand = Hey5Hand(b, cfg, cfg.palm_position_for(axis, radius, 0.003), dt=world.dt)
            world.add_step_hook(hand.update)
            for act in ("thumb", "index", "mrl"):
                angles = np.round(np.arange(0.0, ACTUATOR_MAX[act] + 1e-9, 0.5), 2)
                forces = []
                for a in angles:
                    hand.set_targets(**{k: (float(a) if k == act else 0.0) for k in ("thumb", "index", "mrl")})
                    world.run(0.4)
                    f = hand.finger_contact_forces(cyl)
                    forces.append(sum(v for k, v in f.items() if k != "palm"))
                hand.set_targets(0.0, 0.0, 0.0)
                world.run(1.0)
                forces = np.array(forces)
                touching = np.flatnonzero(forces > 0.2)
                first = float(angles[touching[0]]) if touching.size else None
                slope = float(np.polyfit(angles[touching], forces[touching], 1)[0]) if touching.size > 2 else None
                out[f"{act}_r{radius * 1000:.1f}mm"] = {"angles_rad": angles.tolist(), "force_n": forces.round(3).tolist(),
                                                        "first_contact_rad": first, "n_per_rad": slope}
    return out


# -- sample efficiency ---------------------------------------------------------------------------
def _episode_fn(bottle: str, seed: int):
    def f(i: int, x) -> dict:
        return run_episode(Episode(bottle, (0.0, 0.0), seed=seed * 10000 + i, theta=tuple(float(v) for v in x)))
    return f


def _peer_log(name: str, bottle: str, n: int, propose, seed: int = 0) -> list[dict]:
    """Run (or resume) a peer's ``n`` trials in ``runs/pour/bench/peer-NAME-BOTTLE-sSEED.jsonl``;
    trial ``i`` runs episode seed ``seed * 10000 + i`` (the same episodes as ours)."""
    log = TrialLog(CACHE / f"peer-{name}-{bottle}-s{seed}.jsonl")
    done = log.read() if log.exists() else []
    if not done:
        log.start({"event": "config", "job": {"kind": f"peer-{name}", "bottle": bottle, "seed": seed}})
    trials = [r for r in done if r.get("event") == "trial"]
    run = _episode_fn(bottle, seed)
    from tqdm import tqdm

    bar = tqdm(total=n, initial=len(trials), desc=f"{name} {bottle} s{seed}", leave=False)
    xs = [r["x"] for r in trials]
    ys = [r["y"] for r in trials]
    for i in range(len(trials), n):
        t0, c0 = time.perf_counter(), time.process_time()
        x = propose(xs, ys, i)
        ask = {"seconds": time.perf_counter() - t0, "cpu_seconds": time.process_time() - c0}
        rec = run(i, x)
        xs.append([float(v) for v in x])
        ys.append(float(rec["penalty"]))
        log.append({"event": "trial", "trial": i, "x": xs[-1], "y": ys[-1], "ask": ask, "episode": rec})
        bar.update(1)
    bar.close()
    return [r for r in log.read() if r.get("event") == "trial"]


def _random_proposer(domain, seed: int):
    idx = np.random.default_rng([seed, 101]).choice(domain.size, size=1000, replace=False)
    return lambda xs, ys, i: domain.point(int(idx[i]))


def _skopt_proposer(domain, seed: int, n_initial: int = 5):
    """scikit-optimize ``Optimizer`` (what ``gp_minimize`` runs): GP (Matern), EI, 5 random
    initial points, on the integer grid indices of the Table 1 axes; replays told points."""
    from skopt import Optimizer
    from skopt.space import Integer

    opt = Optimizer([Integer(0, a.size - 1) for a in domain.axes], base_estimator="GP", acq_func="EI",
                    n_initial_points=n_initial, random_state=seed)
    told = {"n": 0}

    def propose(xs, ys, i):
        for x, y in zip(xs[told["n"]:], ys[told["n"]:]):
            opt.tell([int(np.argmin(np.abs(a - v))) for a, v in zip(domain.axes, x)], float(y))
        told["n"] = len(xs)
        idx = opt.ask()
        return np.array([a[j] for a, j in zip(domain.axes, idx)])

    return propose


def _botorch_proposer(domain, seed: int, n_initial: int = 5, n_candidates: int = 20000):
    """BoTorch: 5 scrambled-Sobol initial points, then ``SingleTaskGP`` (Matern 5/2 with ARD,
    standardised outcomes, marginal-likelihood fit) and ``LogExpectedImprovement`` maximised over
    ``n_candidates`` random grid points per iteration (``optimize_acqf_discrete``); stateless
    given the history, so a resumed run asks the same points."""
    import torch
    from botorch.acquisition import LogExpectedImprovement
    from botorch.fit import fit_gpytorch_mll
    from botorch.models import SingleTaskGP
    from botorch.models.transforms import Standardize
    from botorch.optim import optimize_acqf_discrete
    from gpytorch.mlls import ExactMarginalLogLikelihood

    torch.set_num_threads(1)
    lo, hi = domain.lower, domain.upper
    sobol = torch.quasirandom.SobolEngine(domain.ndim, scramble=True, seed=seed).draw(n_initial).numpy()
    init = lo + sobol * (hi - lo)

    def propose(xs, ys, i):
        if i < n_initial:
            return init[i]
        torch.manual_seed(seed * 1000 + i)
        X = torch.tensor((np.array(xs) - lo) / (hi - lo), dtype=torch.float64)
        Y = -torch.tensor(ys, dtype=torch.float64).unsqueeze(-1)
        gp = SingleTaskGP(X, Y, outcome_transform=Standardize(m=1))
        fit_gpytorch_mll(ExactMarginalLogLikelihood(gp.likelihood, gp))
        rng = np.random.default_rng([seed, 202, i])
        cand = np.array([domain.point(int(j)) for j in rng.choice(domain.size, n_candidates, replace=False)])
        C = torch.tensor((cand - lo) / (hi - lo), dtype=torch.float64)
        x, _ = optimize_acqf_discrete(LogExpectedImprovement(gp, best_f=Y.max()), q=1, choices=C)
        return x.squeeze(0).numpy() * (hi - lo) + lo

    return propose


def _snap(domain, x) -> np.ndarray:
    return np.array([a[int(np.argmin(np.abs(a - v)))] for a, v in zip(domain.axes, x)])


def _efficiency_row(trials: list[dict], n: int) -> dict:
    s = _summary(trials[:n])
    return {"trials": s["trials"], "first_success_trial": s["first_success_trial"],
            "success_share": round(s["success_rate"], 4), "successes": s["successes"],
            "failures": s["failures"]}


PEERS = {"random": _random_proposer, "skopt": _skopt_proposer, "botorch": _botorch_proposer}


def _run_method(method: str, bottle: str, seed: int, n: int) -> list[dict]:
    """One method's run on ``bottle`` with job seed ``seed`` (resumable; worker-process entry)."""
    import os

    os.environ.setdefault("OMP_NUM_THREADS", "1")
    if method == "ours":
        log = RUNS / f"bo-{bottle}-s{seed}.jsonl"
        train_bo(bottle, log, seed=seed, resume=True)
        return [r for r in TrialLog(log).read() if r.get("event") == "trial"]
    domain = hey5_domain()
    base = PEERS[method](domain, seed)
    return _peer_log(method, bottle, n, lambda xs, ys, i: _snap(domain, base(xs, ys, i)), seed)


def _method_task(_ctx, task: tuple) -> list[dict]:
    method, bottle, seed, n = task
    return _run_method(method, bottle, seed, n)


def bench_efficiency(peers: list[str], n: int, seeds: list[int], workers: int, bottle: str = "bottle-a",
                     backend: str = "local", address: str | None = None) -> dict:
    """Ours and every peer on ``bottle`` for every seed (the same episode seeds per trial
    index), run side by side on ``workers`` local processes or on Ray (each method x seed is one
    task; the tasks write their resumable logs under ``runs/pour/bench``, so with Ray they need
    a local instance or a shared filesystem); per method the first full-task success and the
    share of successful trials within ``n``, per seed and over the seeds. A run that never
    succeeds counts as first success ``n + 1`` in the mean."""
    from grasping.backends import imap_unordered

    methods = ["ours"] + peers
    tasks = [(m, bottle, s, n) for s in seeds for m in methods]
    results: dict = {}
    for (m, _, s, _), trials in imap_unordered(_method_task, tasks, workers=workers, backend=backend,
                                                address=address):
        results[(m, s)] = trials
    out: dict = {"bottle": bottle, "seeds": seeds, "trials": n, "methods": {}}
    for m in methods:
        rows = {str(s): _efficiency_row(results[(m, s)], n) for s in seeds}
        firsts = [r["first_success_trial"] if r["first_success_trial"] is not None else n + 1 for r in rows.values()]
        shares = [r["success_share"] for r in rows.values()]
        out["methods"][m] = {"per_seed": rows, "first_success_mean": float(np.mean(firsts)),
                             "first_success_median": float(np.median(firsts)),
                             "success_share_mean": round(float(np.mean(shares)), 4),
                             "success_share_min": round(float(np.min(shares)), 4)}
    grid_log = RUNS / f"grid-{bottle}-s0.jsonl"
    if grid_log.is_file():
        grid = sorted((r for r in TrialLog(grid_log).read() if r.get("event") == "trial"), key=lambda r: r["trial"])
        g = _efficiency_row(grid, len(grid))
        g80 = _efficiency_row(grid, n)
        out["methods"]["grid375"] = {"per_seed": {"0": g}, "first_success_mean": float(g["first_success_trial"] or len(grid) + 1),
                                     "first_success_median": float(g["first_success_trial"] or len(grid) + 1),
                                     "success_share_mean": g["success_share"], "success_share_min": g["success_share"],
                                     "first_80": g80}
    ours = out["methods"]["ours"]
    others = {k: v for k, v in out["methods"].items() if k != "ours"}
    out["ours_first_success_before_every_peer"] = bool(all(ours["first_success_mean"] < v["first_success_mean"]
                                                           for v in others.values()))
    out["success_share_ratio_vs_peers"] = {k: (round(ours["success_share_mean"] / v["success_share_mean"], 3)
                                               if v["success_share_mean"] else None) for k, v in others.items()}
    out["first_success_ratio_vs_peers"] = {k: round(v["first_success_mean"] / ours["first_success_mean"], 3)
                                           for k, v in others.items()}
    return out


def bench_acquisition(repeats: int = 3) -> dict:
    """Seconds per ``ask()`` (GP refit + exact EI over all 1,272,544 Table 1 points) with the
    80 observations of the bottle-A run and the 240 of A, B and C pooled: wall and CPU time
    (all threads of the process) and the machine's load average around each measurement."""
    import os

    out = {}
    domain = hey5_domain()
    logs = [RUNS / f"bo-{b}-s0.jsonl" for b in ("bottle-a", "bottle-b", "bottle-c")]
    pools = {80: [logs[0]], 240: logs}
    for n, paths in pools.items():
        if not all(p.is_file() for p in paths):
            continue
        X = np.vstack([run_samples(p)[0] for p in paths])
        y = np.concatenate([run_samples(p)[1] for p in paths])
        opt = BayesianOptimizer(domain, n_initial=0, **PRE_ISSUE23)
        for x, v in zip(X, y):
            opt.tell(x, v)
        walls, cpus, loads = [], [], []
        for _ in range(repeats):
            opt._gp = None  # refit as every iteration does
            loads.append(os.getloadavg()[0])
            t0, c0 = time.perf_counter(), time.process_time()
            opt.ask()
            walls.append(time.perf_counter() - t0)
            cpus.append(time.process_time() - c0)
        out[f"ask_s_{n}_obs"] = {"wall_median": round(float(np.median(walls)), 4), "wall_max": round(max(walls), 4),
                                 "cpu_median": round(float(np.median(cpus)), 4), "threads": opt.n_jobs,
                                 "load_average_1min": [round(v, 2) for v in loads], "cpus": os.cpu_count(),
                                 "n_obs": int(len(y)), "domain_points": domain.size}
    return out


def bench_modes() -> dict:
    """Failure modes of every logged bottle-a trial (BO, peers, grid) by closure: the mean of
    the three actuator targets as a fraction of their Table 1 optimisation ranges."""
    domain = hey5_domain()
    trials = []
    for path in [RUNS / "bo-bottle-a-s0.jsonl", RUNS / "grid-bottle-a-s0.jsonl", *sorted(CACHE.glob("peer-*-bottle-a-s0.jsonl"))]:
        if path.is_file():
            trials += [r for r in TrialLog(path).read() if r.get("event") == "trial"]
    bins = {"loose (< 0.33)": [], "medium": [], "tight (> 0.66)": []}
    for r in trials:
        x = np.asarray(r["x"])[:3]
        c = float(np.mean((x - domain.lower[:3]) / (domain.upper[:3] - domain.lower[:3])))
        key = "loose (< 0.33)" if c < 1 / 3 else ("tight (> 0.66)" if c > 2 / 3 else "medium")
        bins[key].append(r["episode"].get("failure") or "success")
    out = {}
    for key, modes in bins.items():
        counts: dict[str, int] = {}
        for m in modes:
            counts[m] = counts.get(m, 0) + 1
        out[key] = {"trials": len(modes), "modes": counts}
    return out


# -- validation -----------------------------------------------------------------------------------
def bench_validation(workers: int) -> dict:
    rows = {}

    def row(key: str, bottle: str, policy: dict) -> None:
        res = _cached(f"val-{key}", lambda: evaluate(bottle, policy, workers=workers))
        rows[key] = {"bottle": bottle, "success_rate": res["success_rate"], "successes": res["successes"],
                     "trials": res["trials"], "failures": res["failures"], "thetas": res["thetas"][:3]}

    if MODEL.is_file():
        for b in ("bottle-d", "bottle-e", "juice-box", "bottle-a", "bottle-b", "bottle-c"):
            row(f"global-{b}", b, {"model": str(MODEL), "source": "global"})
    for b in ("bottle-a", "bottle-b", "bottle-c"):
        log = RUNS / f"bo-{b}-s0.jsonl"
        if log.is_file():
            row(f"individual-{b}", b, resolve_policy(str(log), None))
    ft = RUNS / "finetune-bottle-d-s0.jsonl"
    if ft.is_file():
        row("finetuned-bottle-d", "bottle-d", resolve_policy(str(ft), None))
    grid_log = RUNS / "grid-bottle-a-s0.jsonl"
    if grid_log.is_file():
        succ = [r["x"] for r in TrialLog(grid_log).read() if r.get("event") == "trial" and r["y"] <= SUCCESS_PENALTY]
        pick = np.random.default_rng(0).choice(len(succ), size=min(2, len(succ)), replace=False) if succ else []
        for k, j in enumerate(pick):
            for b in ("bottle-a", "bottle-d"):
                row(f"grid{k + 1}-{b}", b, {"theta": succ[int(j)], "source": "grid"})
    unseen = [rows[k] for k in ("global-bottle-d", "global-bottle-e", "global-juice-box") if k in rows]
    if unseen:
        rows["global_unseen_success_rate"] = float(sum(r["successes"] for r in unseen) / sum(r["trials"] for r in unseen))
    return rows


# -- plots --------------------------------------------------------------------------------------------
def plots(curves: dict | None, hand: dict | None) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    IMG.mkdir(parents=True, exist_ok=True)
    made = []
    if curves:
        fig, ax = plt.subplots(figsize=(6, 4))
        for name, c in ((k, v) for k, v in curves.items() if isinstance(v, dict)):
            ax.plot(np.array(c["deflection_m"]) * 1000, c["forces_n"], "o-", ms=3, label=name)
        ax.axvline(squeezable("bottle-a").wall.squirt_deflection_m * 1000, color="k", ls="--", lw=1, label="squirt limit")
        ax.set_xlabel("inward wall deflection (mm)")
        ax.set_ylabel("probe force (N)")
        ax.set_title("Measured force-deflection of one wall stave")
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(IMG / "bottle_force_deflection.png", dpi=110)
        plt.close(fig)
        made.append("docs/img/bottle_force_deflection.png")
    if hand:
        fig, ax = plt.subplots(figsize=(6, 4))
        for key, c in ((k, v) for k, v in hand.items() if isinstance(v, dict)):
            ax.plot(c["angles_rad"], c["force_n"], "o-", ms=3, label=key)
        ax.set_xlabel("actuator angle (rad)")
        ax.set_ylabel("squeezing force on a fixed cylinder (N)")
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(IMG / "hey5_transmission.png", dpi=110)
        plt.close(fig)
        made.append("docs/img/hey5_transmission.png")
    runs = []
    for b in ("bottle-a", "bottle-b", "bottle-c"):
        log = RUNS / f"bo-{b}-s0.jsonl"
        if log.is_file():
            runs.append((f"BO {b}", [r for r in TrialLog(log).read() if r.get("event") == "trial"], True))
    grid_log = RUNS / "grid-bottle-a-s0.jsonl"
    if grid_log.is_file():
        runs.append(("grid (375) bottle-a", sorted((r for r in TrialLog(grid_log).read() if r.get("event") == "trial"),
                                                  key=lambda r: r["trial"]), False))
    if runs:
        fig, axes = plt.subplots(2, len(runs), figsize=(4 * len(runs), 7), squeeze=False)
        for k, (title, trials, staged) in enumerate(runs):
            X = np.array([t["x"] for t in trials])
            y = np.array([t["y"] for t in trials])
            ok = y <= SUCCESS_PENALTY
            sc = axes[0, k].scatter(X[:, 0], X[:, 2], c=y, cmap="RdYlGn_r", vmin=-300, vmax=100, s=18)
            axes[0, k].scatter(X[ok, 0], X[ok, 2], facecolors="none", edgecolors="k", s=40, lw=0.6)
            axes[0, k].set_xlabel("thumb (rad)")
            axes[0, k].set_ylabel("middle-ring-little (rad)")
            axes[0, k].set_title(f"{title}: {int(ok.sum())}/{len(y)} successful", fontsize=9)
            axes[1, k].plot(np.arange(1, len(y) + 1), y, ".-", lw=0.8)
            axes[1, k].set_xlabel("iteration")
            axes[1, k].set_ylabel("penalty P")
            if staged:
                for v in (5.5, 55.5):
                    axes[1, k].axvline(v, color="k", ls="--", lw=0.8)
        fig.colorbar(sc, ax=axes[0, :].tolist(), label="P (circled: full task)")
        fig.savefig(IMG / "bottle_fig3.png", dpi=100)
        plt.close(fig)
        made.append("docs/img/bottle_fig3.png")
    eff = _maybe("efficiency")
    if eff:
        methods = list(eff["methods"])
        fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
        for k, m in enumerate(methods):
            rows = eff["methods"][m]["per_seed"].values()
            firsts = [r["first_success_trial"] or eff["trials"] + 1 for r in rows]
            shares = [100 * r["success_share"] for r in rows]
            axes[0].scatter([k] * len(firsts), firsts, color="C0", s=20)
            axes[0].scatter([k], [eff["methods"][m]["first_success_mean"]], color="C3", marker="_", s=400)
            axes[1].scatter([k] * len(shares), shares, color="C0", s=20)
            axes[1].scatter([k], [100 * eff["methods"][m]["success_share_mean"]], color="C3", marker="_", s=400)
        for ax, label in zip(axes, ("trials to the first full-task success", "successful trials (%)")):
            ax.set_xticks(range(len(methods)))
            ax.set_xticklabels(methods, fontsize=8)
            ax.set_ylabel(label)
        axes[0].set_yscale("log")
        fig.suptitle(f"Bottle A, {eff['trials']} trials, seeds {eff['seeds']} (dots: seeds, bars: mean)", fontsize=9)
        fig.tight_layout()
        fig.savefig(IMG / "bottle_efficiency.png", dpi=100)
        plt.close(fig)
        made.append("docs/img/bottle_efficiency.png")
    return made


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--parts", default="curves,hand,efficiency,acquisition,modes,validation,plots")
    ap.add_argument("--peers", default="random,skopt,botorch")
    ap.add_argument("--trials", type=int, default=80)
    ap.add_argument("--seeds", default="0,1,2", help="job seeds of the efficiency runs (default 0,1,2)")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--backend", choices=("local", "ray"), default="local",
                    help="run the efficiency runs (method x seed) on local processes or on Ray")
    ap.add_argument("--address", default=None, help="Ray cluster address (default: a local ray.init())")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    parts = set(args.parts.split(","))
    CACHE.mkdir(parents=True, exist_ok=True)
    out: dict = {}
    if "curves" in parts:
        out["curves"] = _cached("curves", bench_curves)
    if "hand" in parts:
        out["hand"] = _cached("hand", bench_hand)
    if "acquisition" in parts:
        out["acquisition"] = bench_acquisition()
    if "efficiency" in parts:
        out["efficiency"] = bench_efficiency([p for p in args.peers.split(",") if p], args.trials,
                                             [int(v) for v in args.seeds.split(",")], args.workers,
                                             backend=args.backend, address=args.address)
        atomic_write_json(CACHE / "efficiency.json", out["efficiency"])
    if "modes" in parts:
        out["modes"] = bench_modes()
    if "validation" in parts:
        out["validation"] = bench_validation(args.workers)
    if "plots" in parts:
        out["plots"] = plots(out.get("curves") or _maybe("curves"), out.get("hand") or _maybe("hand"))
    if args.json:
        print(json.dumps(out, sort_keys=True, default=float))
    else:
        print(json.dumps(out, indent=1, sort_keys=True, default=float))
    return 0


def _maybe(name: str):
    path = CACHE / f"{name}.json"
    return read_json(path) if path.is_file() else None


if __name__ == "__main__":
    sys.exit(main())
