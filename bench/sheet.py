"""Thin-sheet benchmark (seed 003): Tables II, IV and V, key-state share, every-frame baseline,
a blind fixed-lift baseline, recoveries, and the thin-sheet stability sweep.

    python bench/sheet.py [--parts sweep,table2,baseline,fixed,table4,table5] [--trials 5]
                          [--rotation-runs 3] [--models trained/sheet] [--json] [--plot docs/img/sheet-bo.png]

Every figure comes from stepping pybullet; the learned controllers see only camera images.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # before bench/: bench/perception.py must not shadow the perception package

from grasping.dataset.sheet_demos import TEST_OBJECTS, TRAIN_OBJECTS  # noqa: E402

PARTS = ("sweep", "table2", "baseline", "fixed", "table4", "table5")


def thin_sheet_sweep(thicknesses_mm=(0.2, 0.3, 0.5, 1.0, 2.0, 3.0), masses_kg=(0.05, 0.2),
                     timesteps=(1 / 240, 1 / 480, 1 / 960)) -> dict:
    """A 90 x 50 mm, 2 g sheet on the table pressed by a 20 mm cube of each mass for 2 s: how far
    the sheet's underside ends below the table top (mm); 'stable' when less than half the sheet's
    thickness (it has not been pushed through by the penetration recovery)."""
    import pybullet as p

    from sim.objects.primitives import SheetSpec
    from sim.world import World, WorldConfig

    rows = []
    for dt in timesteps:
        for t in thicknesses_mm:
            for m in masses_kg:
                w = World(WorldConfig(timestep_s=dt))
                b = w.bullet
                sheet = SheetSpec(name="s", size_m=(0.09, 0.05, t / 1000), mass=0.002).build(b, [0, 0, 0])
                col = b.createCollisionShape(p.GEOM_BOX, halfExtents=[0.01] * 3)
                b.createMultiBody(m, col, -1, basePosition=[0, 0, t / 1000 + 0.0105])
                w.run(2.0)
                sink = -(b.getAABB(sheet)[0][2]) * 1000
                w.close()
                rows.append({"timestep_s": dt, "thickness_mm": t, "load_kg": m, "sink_mm": round(sink, 4),
                             "stable": bool(sink < 0.5 * t)})
    thinnest = {}
    for dt in timesteps:
        for m in masses_kg:
            good = [r["thickness_mm"] for r in rows if r["timestep_s"] == dt and r["load_kg"] == m and r["stable"]]
            # the thinnest thickness from which every thicker one is stable too
            bad = [r["thickness_mm"] for r in rows if r["timestep_s"] == dt and r["load_kg"] == m and not r["stable"]]
            ok = [t for t in good if all(b < t for b in bad)]
            thinnest[f"1/{round(1 / dt)} s, {m * 1000:.0f} g"] = min(ok) if ok else None
    return {"rows": rows, "thinnest_stable_mm": thinnest}


def stand_up_table(models, objects, trials: int, baseline: bool = False, seed: int = 0,
                   fixed_lift_m: float | None = None) -> dict:
    from grasping.sheet.standup import episode, summary, to_json

    out = {}
    tag = "fixed-lift" if fixed_lift_m is not None else "baseline" if baseline else "key-state"
    for name in objects:
        results = [episode(name, models, seed * 10000 + 100 * k + 7, baseline=baseline, fixed_lift_m=fixed_lift_m)
                   for k in range(trials)]
        out[name] = {**summary(results), "episodes": [to_json(r) for r in results]}
        print(f"  {tag} {name}: {out[name]['successes']}/{trials}", file=sys.stderr, flush=True)
    return out


def rotation_table(runs: int, seed: int = 0, settings=None) -> dict:
    from grasping.sheet.rotation import rotation_json, safe_bo_settings
    from grasping.sheet.rotation import optimise_rotation
    from sim.objects import get

    out = {}
    for pocket in range(1, 7):
        spec = get("pocket-box").replace(pocket=pocket)
        rows = [rotation_json(optimise_rotation(spec, seed=seed * 100 + 10 * pocket + k,
                                                settings=settings or safe_bo_settings(False))) for k in range(runs)]
        out[str(pocket)] = rows
        print(f"  pocket {pocket}: " + ", ".join(f"{'ok' if r['success'] else 'no'} {r['trials']} trials "
                                                  f"{r['falls']} falls {r['caught']} caught" for r in rows),
              file=sys.stderr, flush=True)
    return out


def combined_table(models, objects, trials: int, seed: int = 0, settings=None) -> dict:
    from grasping.sheet.rotation import rotation_json, safe_bo_settings
    from grasping.sheet.rotation import optimise_rotation
    from grasping.sheet.standup import episode, to_json
    from sim.objects import get

    out = {}
    for name in objects:
        rows, ok = [], 0
        for k in range(trials):
            s = seed * 10000 + 100 * k + 11
            r = episode(name, models, s)
            row = to_json(r)
            success = r.success
            if r.success:
                run = optimise_rotation(get(name), seed=s, settings=settings or safe_bo_settings(False))
                row["rotation"] = rotation_json(run)
                success = run.success and run.falls == 0
            row["combined_success"] = bool(success)
            ok += bool(success)
            rows.append(row)
        out[name] = {"trials": trials, "successes": ok, "episodes": rows}
        print(f"  combined {name}: {ok}/{trials}", file=sys.stderr, flush=True)
    return out


def plot_bo(table4: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 6, figsize=(18, 3.2), sharey=True)
    for ax, (pocket, runs) in zip(axes, table4.items()):
        for run in runs:
            pts = np.array([t["a_mm"] for t in run["explored"]])
            J = np.array([t["J"] for t in run["explored"]])
            sc = ax.scatter(pts[:, 0], pts[:, 1], c=J, vmin=0, vmax=90, cmap="viridis", s=30)
            ax.plot(pts[:, 0], pts[:, 1], "k-", lw=0.5, alpha=0.5)
        ax.set_title(f"pocket {pocket}")
        ax.set_xlim(0, 70)
        ax.set_ylim(30, 0)
        ax.set_xlabel("y [mm]")
    axes[0].set_ylabel("z [mm] (down from the top edge)")
    fig.colorbar(sc, ax=axes, label="J")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90, bbox_inches="tight")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--parts", default=",".join(PARTS))
    ap.add_argument("--trials", type=int, default=5, help="stand-up trials per object (Table II)")
    ap.add_argument("--baseline-trials", type=int, default=3)
    ap.add_argument("--rotation-runs", type=int, default=3)
    ap.add_argument("--combined-trials", type=int, default=3)
    ap.add_argument("--models", default="trained/sheet")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--plot", default="")
    ap.add_argument("--no-set-down", action="store_true",
                    help="safe BO without the seed's set-down on the table (the rotation alone must meet the stop rule)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    parts = [p for p in args.parts.split(",") if p]
    bad = [p for p in parts if p not in PARTS]
    if bad:
        print(f"bench/sheet.py: error: unknown part {bad[0]!r}: expected some of {', '.join(PARTS)}", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    out: dict = {"parts": parts}
    models = None
    if any(p in parts for p in ("table2", "baseline", "fixed", "table5")):
        from grasping.sheet.models import SheetModels

        models = SheetModels.load(args.models)
        out["training"] = models.info
    if "sweep" in parts:
        out["sweep"] = thin_sheet_sweep()
    if "table2" in parts:
        t2 = stand_up_table(models, TRAIN_OBJECTS + TEST_OBJECTS, args.trials, seed=args.seed)
        tr = [t2[n]["successes"] for n in TRAIN_OBJECTS]
        te = [t2[n]["successes"] for n in TEST_OBJECTS]
        out["table2"] = {"objects": t2, "train_success": sum(tr) / (len(tr) * args.trials),
                         "test_success": sum(te) / (len(te) * args.trials),
                         "recoveries": int(sum(t2[n]["recoveries"] for n in t2))}
    if "baseline" in parts:
        bl = stand_up_table(models, TRAIN_OBJECTS[:1] + TEST_OBJECTS, args.baseline_trials, baseline=True,
                            seed=args.seed)
        out["baseline"] = {"objects": bl, "success": sum(v["successes"] for v in bl.values())
                           / (len(bl) * args.baseline_trials)}
    if "fixed" in parts:  # the stand-up without vision: Table II's test episodes, one mean-sized lift
        from grasping.sheet.standup import mean_demonstrated_lift

        lift = mean_demonstrated_lift(models)
        fx = stand_up_table(models, TEST_OBJECTS, args.trials, seed=args.seed, fixed_lift_m=lift)
        out["fixed_lift"] = {"objects": fx, "lift_m": round(lift, 5), "success": sum(v["successes"] for v in fx.values())
                             / (len(fx) * args.trials)}
    from grasping.sheet.rotation import safe_bo_settings

    settings = safe_bo_settings(args.no_set_down)
    out["set_down_window_deg"] = settings.set_down_window_deg
    if "table4" in parts:
        t4 = rotation_table(args.rotation_runs, seed=args.seed, settings=settings)
        trials = [r["trials"] for runs in t4.values() for r in runs]
        out["table4"] = {"pockets": t4, "falls": int(sum(r["falls"] for runs in t4.values() for r in runs)),
                         "caught_slides": int(sum(r["caught"] for runs in t4.values() for r in runs)),
                         "successes": int(sum(r["success"] for runs in t4.values() for r in runs)),
                         "finished_by_set_down": int(sum(r["finished_by_set_down"] for runs in t4.values() for r in runs)),
                         "runs": len(trials), "median_trials": float(np.median(trials))}
        if args.plot:
            plot_bo(t4, Path(args.plot))
            out["plots"] = [args.plot]
    if "table5" in parts:
        t5 = combined_table(models, TEST_OBJECTS, args.combined_trials, seed=args.seed, settings=settings)
        out["table5"] = {"objects": t5, "success": sum(v["successes"] for v in t5.values())
                         / (len(t5) * args.combined_trials)}
    out["seconds"] = round(time.perf_counter() - t0, 1)
    if args.json:
        sys.stdout.write(json.dumps(out, sort_keys=True) + "\n")
    else:
        print(json.dumps(out, indent=1, sort_keys=True))
    return 0


if __name__ == "__main__":
    sys.exit(main())
