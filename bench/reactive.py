"""Reactive grasping benchmark (seed 000): Table 4.1, the Fig. 4.7 analogue, traces like Figs.
4.4–4.6, and the fingertip-sensor cross-check.

    python bench/reactive.py [--trials 10] [--objects ...] [--train] [--skip-table] [--workers 2] [--json]

- ``ft``: the contact-point wrench against Bullet's joint force/torque sensor on the fixed
  finger→pad joint: static agreement holding a 660 g box, and the largest disagreement while
  closing on it at full speed, lifting it and shaking it;
- ``table``: success rates of ``G_init`` (centre of the search space), ``G_opt`` (the trained
  gains, ``trained/reactive-OBJECT.npz``) and the fixed-force grasp (20 N, no reactive control)
  on every object, on the test pick-and-place and the shake test, ``--trials`` seeded trials
  each, with the failure modes counted;
- ``fig47``: for the water bottle, the gains of every BO iteration (from the training log
  ``trained/reactive-water-bottle.jsonl``) against a manual coarse grid (3 x 3 x 3 gains at 1/6,
  1/2 and 5/6 of each logarithmic axis, one training cycle each, the best kept) and the first
  iteration whose ``J`` beats the grid's best;
- ``traces``: sensor values, references and width over time for ``G_init`` and ``G_opt`` on the
  big milk box (pick-and-place) and for ``G_opt`` on the paper cup (shake).

``--cache DIR`` keeps every Table 4.1 cell as JSON and reuses it (an interrupted run resumes;
``--table-only --controllers ...`` computes some columns, e.g. while training runs).
``--train`` first runs the training (``graspchain train controller``) of every object into
``trained/``. Plots go to ``docs/img/reactive_*.png``.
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

from grasping.reactive.controller import STATE_NAMES  # noqa: E402
from grasping.reactive.tuning import (evaluate, load_gains, read_training, run_cycle, save_gains,  # noqa: E402
                                      search_space, train, trained_path)
from sim.tasks.pick_place import TrialConfig, plan_description  # noqa: E402

OBJECTS = ("paper-cup", "water-bottle", "small-milk-box", "big-milk-box")
SEED_TABLE = {  # seed 000, Table 4.1: (pick-and-place G_init, G_opt, shake G_init, G_opt)
    "paper-cup": (0.4, 0.9, 0.6, 0.8), "water-bottle": (0.0, 1.0, 0.4, 1.0),
    "small-milk-box": (0.3, 1.0, 0.6, 1.0), "big-milk-box": (0.0, 1.0, 0.3, 1.0),
}
FIXED_FORCE_N = 20.0


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


# -- F/T cross-check -------------------------------------------------------------------------------
def bench_ft() -> dict:
    import pybullet as p

    from sim.ft_sensor import contact_wrench, joint_wrench
    from sim.hands.parallel import ParallelGripper
    from sim.world import World, WorldConfig

    w = World(WorldConfig(timestep_s=1 / 280))
    b = w.bullet
    half, mass = [0.0355, 0.0355, 0.0975], 0.66
    body = b.createMultiBody(mass, b.createCollisionShape(p.GEOM_BOX, halfExtents=half), -1, [0, 0, half[2]])
    b.changeDynamics(body, -1, lateralFriction=0.5)
    w.run(0.2)
    g = ParallelGripper(w, position=(0, 0, 0.16), width_m=0.09)
    g.set_force(20.0)
    pad_w = np.array([g.config.pad_mass_kg * 9.81, 0, 0])

    def diff() -> tuple[float, float, float]:
        out = []
        for side in (0, 1):
            pos, orn = g.pad_pose(side)
            cw = contact_wrench(b, g.body, g.pad_link(side), pos, orn, body)
            jw = joint_wrench(b, g.body, g.pad_link(side))
            out.append((float(np.abs(-jw[:3] - cw[:3] - pad_w).max()), float(np.abs(jw[:3]).max()),
                        float(np.abs(cw[:3]).max())))
        return max(o[0] for o in out), max(o[1] for o in out), max(o[2] for o in out)

    phases = {}
    g.command_width(0.0)  # full-speed closing impact at 20 N
    rows = []
    for _ in range(int(0.6 / w.dt)):
        w.step()
        rows.append(diff())
    phases["closing"] = rows
    rows = []
    for k in range(int(1.2 / w.dt)):
        g.set_pose((0, 0, 0.16 + 0.1 * min(1.0, k * w.dt / 1.0)), (0, 0, 0, 1))
        w.step()
        rows.append(diff())
    phases["lift"] = rows
    rows = []
    for k in range(int(2.0 / w.dt)):
        t = k * w.dt
        g.set_pose((0, 0, 0.26 + 0.02 * np.sin(2 * np.pi * 2.5 * t)), (0, 0, 0, 1))
        w.step()
        rows.append(diff())
    phases["shake"] = rows
    w.run(1.0)
    static = diff()
    total = np.zeros(3)
    for side in (0, 1):
        pos, orn = g.pad_pose(side)
        R = np.asarray(b.getMatrixFromQuaternion(orn)).reshape(3, 3)
        total += R @ contact_wrench(b, g.body, g.pad_link(side), pos, orn, body)[:3]
    w.close()
    out = {"static_contact_sum_world_n": np.round(total, 4).tolist(), "weight_n": round(mass * 9.81, 4),
           "static_max_abs_diff_n": round(static[0], 4)}
    for name, rows in phases.items():
        r = np.asarray(rows)
        out[name] = {"max_abs_diff_n": round(float(r[:, 0].max()), 3),
                     "p99_abs_diff_n": round(float(np.percentile(r[:, 0], 99)), 3),
                     "max_joint_force_n": round(float(r[:, 1].max()), 3),
                     "max_contact_force_n": round(float(r[:, 2].max()), 3),
                     "steps_over_1n": int((r[:, 0] > 1.0).sum()), "steps": len(r)}
    return out


# -- training and Table 4.1 ----------------------------------------------------------------------------
def training(objects, retrain: bool) -> dict:
    out = {}
    for obj in objects:
        logp = trained_path(obj, ROOT / "trained").with_suffix(".jsonl")
        if retrain:
            t0 = time.perf_counter()
            s = train(obj, logp, iterations=30, seed=0, resume=logp.exists(),
                      on_iteration=lambda r, o=obj: log(f"  train {o} {r['iteration']:2d} J {r['J']:8.1f} "
                                                        f"{r['outcome']}"))
            save_gains(trained_path(obj, ROOT / "trained"), s["g_opt"],
                       meta={"object": obj, "seed": 0, "iterations": s["iterations"], "J_opt": s["J_opt"],
                             "best_iteration": s["best_iteration"], "log": logp.name, "g_init": s["g_init"],
                             "units": "mm per N, mm per N, mm per N m"})
            log(f"trained {obj} in {time.perf_counter() - t0:.0f} s")
        s = read_training(logp)
        out[obj] = {"g_init": s["g_init"], "g_opt": s["g_opt"], "J_init": round(s["J_init"], 2),
                    "J_opt": round(s["J_opt"], 2), "best_iteration": s["best_iteration"],
                    "training_outcomes": {k: s["outcomes"].count(k) for k in ("success", "slipped", "dropped",
                                                                               "crushed")}}
    return out


def table(objects, trials: int, controllers=("G_init", "G_opt", "fixed_force"), cache: Path | None = None,
          workers: int = 1, oracle_plan: bool = False) -> dict:
    """Rows of Table 4.1 under the default grasp plan (a fixed start force, the perceived width)
    or, with ``oracle_plan`` (comparison only), the plan from the object's true mass, friction
    and width; with ``cache`` every (object, route, controller, plan) cell is kept as JSON there
    and reused, so an interrupted benchmark resumes (delete the folder to recompute)."""
    trial = TrialConfig(oracle_plan=oracle_plan)
    space = search_space()
    g_init = space.gains(space.centre())
    out = {}
    for obj in objects:
        out[obj] = {}
        for route in ("pick-place", "shake"):
            row = {}
            for name in controllers:
                if name == "G_init":
                    kw = {"gains": g_init}
                elif name == "G_opt":
                    kw = {"gains": load_gains(trained_path(obj, ROOT / "trained"))}
                else:
                    kw = {"fixed_force_n": FIXED_FORCE_N}
                key = f"{obj}_{route}_{name}_{trials}{'_oracle' if oracle_plan else ''}.json"
                hit = cache / key if cache is not None else None
                if hit is not None and hit.exists():
                    cell = json.loads(hit.read_text())
                else:
                    res = evaluate(obj, route, trials=trials, workers=workers, trial=trial, **kw)
                    cell = {"success_rate": res["success_rate"], "trials": res["trials"], "counts": res["counts"],
                            "max_normal_n": round(res["max_normal_n"], 2), "wall_s": res["wall_s"],
                            "controller": res["controller"], "plan": res["plan"], "J_mean": res.get("J_mean"),
                            "per_trial": res["per_trial"]}
                    if hit is not None:
                        hit.parent.mkdir(parents=True, exist_ok=True)
                        hit.write_text(json.dumps(cell, sort_keys=True))
                row[name] = cell
                log(f"  {obj:15s} {route:10s} {name:11s} {cell['success_rate']:.0%} {cell['counts']}")
            out[obj][route] = row
    return out


# -- Fig. 4.7 -----------------------------------------------------------------------------------------
def _grid_cycle(_ctx, task: tuple) -> dict:
    obj, theta, seed = task
    rec, _, _ = run_cycle(obj, "train", search_space().gains(theta), seed=seed)
    return {"theta": [float(v) for v in theta], "gains": rec["gains"], "J": rec["J"], "outcome": rec["outcome"]}


def fig47(obj: str, img: Path, workers: int = 1) -> dict:
    from grasping.backends import imap_ordered

    axes = search_space().domain().axes
    picks = [a[[len(a) // 6, len(a) // 2, len(a) - 1 - len(a) // 6]] for a in axes]
    thetas = [np.array([a, b_, c]) for a in picks[0] for b_ in picks[1] for c in picks[2]]
    grid = []
    for _, rec in imap_ordered(_grid_cycle, [(obj, th, 900_000 + i) for i, th in enumerate(thetas)], workers=workers):
        grid.append(rec)
        log(f"  grid {len(grid):2d}/27 J {rec['J']:8.1f} {rec['outcome']}")
    best = min(grid, key=lambda r: r["J"])
    s = read_training(trained_path(obj, ROOT / "trained").with_suffix(".jsonl"))
    first = next((i + 1 for i, j in enumerate(s["J"]) if j < best["J"]), None)
    running = np.minimum.accumulate(s["J"]).tolist()
    _plot_fig47(s, best, grid, img / "reactive_fig47.png")
    return {"object": obj, "grid_size": len(grid), "grid_best_J": round(best["J"], 2), "grid_best_gains": best["gains"],
            "grid_successes": sum(r["outcome"] == "success" for r in grid),
            "bo_first_beats_grid_at_iteration": first, "bo_best_J": round(min(s["J"]), 2),
            "bo_best_iteration": s["best_iteration"], "bo_running_best_J": [round(v, 2) for v in running],
            "bo_J": [round(v, 2) for v in s["J"]], "bo_successes": s["outcomes"].count("success"),
            "grid": [dict(r, J=round(r["J"], 2)) for r in grid]}


def _plot_fig47(s: dict, best: dict, grid: list, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    th = np.log10(-np.asarray(s["gains"]))
    J = np.log10(np.asarray(s["J"]))
    star = np.log10(-np.asarray(best["gains"]))
    fig, ax = plt.subplots(1, 3, figsize=(14, 4.2))
    pairs = ((0, 1), (0, 2), (1, 2))
    for k, (i, j) in enumerate(pairs):
        g = np.log10(-np.asarray([r["gains"] for r in grid]))
        ax[k].scatter(g[:, i], g[:, j], s=12, c="0.8", marker="s", label="grid")
        sc = ax[k].scatter(th[:, i], th[:, j], c=J, cmap="coolwarm", s=30 + 4 * np.arange(len(J)), edgecolor="k",
                           linewidth=0.4, label="BO iterations")
        for n, (x, y) in enumerate(th[:, [i, j]]):
            ax[k].annotate(str(n + 1), (x, y), fontsize=6, xytext=(3, 3), textcoords="offset points")
        ax[k].scatter([star[i]], [star[j]], marker="*", s=260, c="k", label="grid best")
        ax[k].set_xlabel(f"log10 |g_{STATE_NAMES[i]}|")
        ax[k].set_ylabel(f"log10 |g_{STATE_NAMES[j]}|")
    fig.colorbar(sc, ax=ax, label="log10 J")
    ax[0].legend(fontsize=7, loc="lower left")
    fig.suptitle(f"{s['object']}: BO gains per iteration (size grows with the iteration) vs the coarse grid")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)


# -- traces (Figs. 4.4–4.6) ------------------------------------------------------------------------------
def traces(img: Path) -> dict:
    space = search_space()
    cases = [("reactive_trace_big_init.png", "big-milk-box", "pick-place", space.gains(space.centre()), "G_init"),
             ("reactive_trace_big_opt.png", "big-milk-box", "pick-place", None, "G_opt"),
             ("reactive_trace_cup_shake_opt.png", "paper-cup", "shake", None, "G_opt")]
    out = {}
    for fname, obj, route, gains, label in cases:
        g = load_gains(trained_path(obj, ROOT / "trained")) if gains is None else gains
        rec, ctrl, res = run_cycle(obj, route, g, seed=777)
        _plot_trace(ctrl, res, f"{obj}, {route}, {label} = {np.round(g, 4).tolist()}: {res.outcome}", img / fname)
        out[fname] = {"object": obj, "route": route, "gains": label, "outcome": res.outcome,
                      "J": None if rec["J"] is None else round(rec["J"], 2)}
    return out


def _plot_trace(ctrl, res, title: str, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    L = ctrl.log
    t = np.asarray(L["t"])
    x, ref = np.asarray(L["x"]), np.asarray(L["x_ref"])
    fig, ax = plt.subplots(4, 1, figsize=(10, 9), sharex=True)
    names = ("F_t (N)", "F_z (N)", "|tau_z| (N m)")
    for k in range(3):
        ax[k].plot(t, x[:, k], lw=0.8, label="x")
        ax[k].plot(t, ref[:, k], lw=1.2, label="x_ref")
        ax[k].set_ylabel(names[k])
    ax[0].legend(fontsize=8, loc="upper right")
    ax[3].plot(res.trace["t"], 1000 * res.trace["width_cmd"], lw=1.0, label="commanded width")
    ax[3].plot(res.trace["t"], 1000 * res.trace["width"], lw=1.0, label="measured width")
    ax[3].set_ylabel("width (mm)")
    ax[3].set_xlabel("time (s)")
    ax[3].legend(fontsize=8, loc="upper right")
    phases = res.trace["phase"]
    for i in range(1, len(phases)):
        if phases[i] != phases[i - 1]:
            for a in ax:
                a.axvline(res.trace["t"][i], color="0.85", lw=0.6, zorder=0)
            ax[0].text(res.trace["t"][i], ax[0].get_ylim()[1], phases[i], fontsize=6, va="top")
    if res.drop_time_s is not None:
        for a in ax:
            a.axvline(res.drop_time_s, color="r", lw=1.0, ls="--")
    fig.suptitle(title, fontsize=10)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--objects", nargs="+", default=list(OBJECTS), choices=OBJECTS)
    ap.add_argument("--train", action="store_true", help="(re)run the training of every object first")
    ap.add_argument("--skip-table", action="store_true")
    ap.add_argument("--skip-grid", action="store_true")
    ap.add_argument("--img", default=str(ROOT / "docs" / "img"))
    ap.add_argument("--cache", default=None, help="folder keeping every Table 4.1 cell (resumable)")
    ap.add_argument("--controllers", nargs="+", default=["G_init", "G_opt", "fixed_force"],
                    choices=["G_init", "G_opt", "fixed_force"], help="Table 4.1 columns to compute")
    ap.add_argument("--table-only", action="store_true", help="compute the table cells and stop")
    ap.add_argument("--workers", type=int, default=1, help="local processes for the table cells and the grid")
    ap.add_argument("--oracle-plan", action="store_true",
                    help="ORACLE, comparison only: Table 4.1 with the plan from the true mass, friction and width")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    img = Path(args.img)
    t0 = time.perf_counter()
    out = {"search_space": search_space().describe(), "fixed_force_n": FIXED_FORCE_N,
           "seed_table_4_1": SEED_TABLE, "plan": plan_description(TrialConfig(oracle_plan=args.oracle_plan))}
    cache = Path(args.cache) if args.cache else None
    if args.table_only:
        out["table"] = table(args.objects, args.trials, args.controllers, cache, args.workers, args.oracle_plan)
        print(json.dumps(out, sort_keys=True))
        return 0
    log("F/T cross-check")
    out["ft"] = bench_ft()
    log("training")
    out["training"] = training(args.objects, args.train)
    if not args.skip_table:
        log("Table 4.1")
        out["table"] = table(args.objects, args.trials, args.controllers, cache, args.workers, args.oracle_plan)
    if not args.skip_grid and "water-bottle" in args.objects:
        log("Fig. 4.7")
        out["fig47"] = fig47("water-bottle", img, args.workers)
    log("traces")
    out["traces"] = traces(img)
    out["plots"] = [str(p.relative_to(ROOT)) if p.is_relative_to(ROOT) else str(p)
                    for p in [img / "reactive_fig47.png", *(img / name for name in out["traces"])] if p.is_file()]
    out["wall_s"] = round(time.perf_counter() - t0, 1)
    if args.json:
        print(json.dumps(out, sort_keys=True))
    else:
        print(json.dumps(out, indent=1, sort_keys=True))
        if "table" in out:
            print(f"\n{'object':15s} {'route':10s} {'G_init':>7s} {'G_opt':>7s} {'fixed':>7s}   seed G_init/G_opt")
            for obj, rows in out["table"].items():
                for k, route in enumerate(("pick-place", "shake")):
                    r = rows[route]
                    si, so = SEED_TABLE[obj][2 * k:2 * k + 2]
                    print(f"{obj:15s} {route:10s} {r['G_init']['success_rate']:7.0%} {r['G_opt']['success_rate']:7.0%} "
                          f"{r['fixed_force']['success_rate']:7.0%}   {si:.0%}/{so:.0%}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
