"""``graspchain train controller`` and ``graspchain eval controller``: the reactive grasping
controller of seed 000 (see :mod:`grasping.reactive.tuning`)."""

from __future__ import annotations

import argparse
from pathlib import Path

from grasping.cli.common import (SEED_MAX, add_backend_options, add_json_flag, add_progress_flag, emit_json,
                                 float_in, int_in, log_lock, object_name, progress_bar)

OBJECTS = ("paper-cup", "water-bottle", "small-milk-box", "big-milk-box")


def register(top, groups) -> None:
    tr = groups["train"].add_parser("controller", help="tune the reactive controller's gains with BO (seed 000)")
    tr.add_argument("--object", required=True, type=object_name(OBJECTS, "a filled object"),
                    help=f"filled object to train on: {', '.join(OBJECTS)} or an object file (.toml)")
    tr.add_argument("--iterations", type=int_in(1, 10000, "a cycle count"), default=30, help="training cycles M (default 30)")
    tr.add_argument("--seed", type=int_in(0, SEED_MAX, "a seed"), default=0, help="seed of the optimiser and of the trial perturbations")
    tr.add_argument("--log", default=None, help="JSONL training log (default trained/reactive-OBJECT.jsonl)")
    tr.add_argument("--out", default=None, help="gains file to write (default trained/reactive-OBJECT.npz)")
    tr.add_argument("--resume", action="store_true", help="continue the training log")
    _add_oracle_flag(tr)
    add_json_flag(tr)
    add_progress_flag(tr)
    tr.set_defaults(func=_train)

    ev = groups["eval"].add_parser("controller", help="seeded trials of a gain set (or of the fixed-force grasp)")
    ev.add_argument("--object", required=True, type=object_name(OBJECTS, "a filled object"),
                    help=f"{', '.join(OBJECTS)} or an object file (.toml, family filled)")
    ev.add_argument("--gains", default="opt",
                    help="init (centre of the search space), opt (trained/reactive-OBJECT.npz), zero, or a "
                         "gains FILE (.npz model file or .json with {\"gains\": [...]})")
    ev.add_argument("--fixed-force", type=float_in(0.0, 40.0, "a force in N", low_open=True), default=None, metavar="N",
                    help="evaluate the usual grasp without reactive control at this force instead of gains")
    ev.add_argument("--route", default="pick-place", choices=("train", "pick-place", "shake"))
    ev.add_argument("--trials", type=int_in(1, 100000, "a trial count"), default=10)
    ev.add_argument("--seed", type=int_in(0, SEED_MAX, "a seed"), default=0, help="selects the block of trial seeds")
    _add_oracle_flag(ev)
    add_backend_options(ev, "trials")
    add_json_flag(ev)
    add_progress_flag(ev)
    ev.set_defaults(func=_eval)


def _add_oracle_flag(parser) -> None:
    parser.add_argument("--oracle-plan", action="store_true",
                        help="ORACLE, comparison only: start from the object's true mass, friction and width "
                             "(the plan of the first Table 4.1 and of the shipped training logs) instead of "
                             "the fixed 5 N start and the perceived width")


def _train(args: argparse.Namespace) -> int:
    import numpy as np

    from graspchain.errors import InputError
    from grasping.reactive.tuning import read_training, save_gains, train, trained_path
    from sim.objects.contents import get
    from sim.tasks.pick_place import TrialConfig, plan_description

    name = get(args.object).name  # a file's object: its name field in paths and outputs
    log = Path(args.log) if args.log else trained_path(name).with_suffix(".jsonl")
    out = Path(args.out) if args.out else trained_path(name)
    with log_lock(log):
        done = 0
        if args.resume and log.exists():
            try:
                done = len(read_training(log)["J"])
            except InputError:  # no iteration yet, or not this training: train() says which
                done = 0
        bar = progress_bar(args, args.iterations, f"train {name}", "trial", min(done, args.iterations))
        trial = TrialConfig(oracle_plan=args.oracle_plan)
        summary = train(args.object, log, iterations=args.iterations, seed=args.seed, resume=args.resume, trial=trial,
                        on_iteration=lambda r: (bar.update(1), bar.set_postfix(J=f"{r['J']:.1f}", out=r["outcome"])))
        bar.close()
    save_gains(out, summary["g_opt"], meta={"object": name, "seed": args.seed,
                                            "iterations": summary["iterations"], "J_opt": summary["J_opt"],
                                            "best_iteration": summary["best_iteration"], "log": log.name,
                                            "g_init": summary["g_init"], "plan": plan_description(trial),
                                            "units": "mm per N, mm per N, mm per N m"})
    result = {"object": name, "iterations": summary["iterations"], "g_init": summary["g_init"],
              "g_opt": summary["g_opt"], "J_init": summary["J_init"], "J_opt": summary["J_opt"],
              "best_iteration": summary["best_iteration"], "log": str(log), "gains_file": str(out),
              "success_rate": summary["outcomes"].count("success") / len(summary["outcomes"]),
              "trials": len(summary["outcomes"]),
              "counts": {k: summary["outcomes"].count(k) for k in ("success", "slipped", "dropped", "crushed")}}
    if args.json:
        emit_json(result)
    else:
        print(f"{name}: G_init {np.round(summary['g_init'], 4).tolist()} J {summary['J_init']:.1f}; "
              f"G_opt {np.round(summary['g_opt'], 4).tolist()} J {summary['J_opt']:.1f} "
              f"(iteration {summary['best_iteration']}); gains in {out}")
    return 0


def _eval(args: argparse.Namespace) -> int:
    import numpy as np

    from grasping.reactive.tuning import evaluate, load_gains, search_space, trained_path
    from sim.objects.contents import get
    from sim.tasks.pick_place import TrialConfig

    name = get(args.object).name  # a file's object: its name field (and its trained gains, if any)
    gains = None
    if args.fixed_force is None:
        if args.gains == "init":
            space = search_space()
            gains = space.gains(space.centre())
        elif args.gains == "zero":
            gains = np.zeros(3)
        elif args.gains == "opt":
            gains = load_gains(trained_path(name))
        else:
            gains = load_gains(args.gains)
    bar = progress_bar(args, args.trials, f"eval {name} {args.route}", "trial")
    res = evaluate(args.object, args.route, trials=args.trials, gains=gains, fixed_force_n=args.fixed_force,
                   seed=args.seed, trial=TrialConfig(oracle_plan=args.oracle_plan), on_trial=lambda r: (bar.update(1), bar.set_postfix(out=r["outcome"])),
                   workers=args.workers, backend=args.backend, address=args.address)
    bar.close()
    res["object"] = name
    res["gains_source"] = "fixed-force" if args.fixed_force is not None else args.gains
    if args.json:
        emit_json(res)
    else:
        c = res["counts"]
        plan = ", oracle plan" if args.oracle_plan else ""
        print(f"{name} {args.route} ({res['gains_source']}{plan}): success {res['success_rate']:.0%} of "
              f"{res['trials']} (slipped {c['slipped']}, dropped {c['dropped']}, crushed {c['crushed']})")
    return 0
