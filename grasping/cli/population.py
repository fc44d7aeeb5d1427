"""``graspchain eval population --task T --split val|test --n N [--trials K] [--seed S] ...``: the
task's shipped learned method beside its strongest non-learned baseline on N objects of a
population split (see :mod:`grasping.population`; ``graspchain objects population`` lists them)."""

from __future__ import annotations

import argparse

from grasping.cli.common import (SEED_MAX, add_backend_options, add_json_flag, add_population_options, add_progress_flag,
                                 emit_json, int_in, log_lock, progress_bar)


def register(top, groups) -> None:
    ev = groups["eval"].add_parser("population", help="learned method vs its strongest non-learned baseline on a "
                                                      "population split (Wilson 95 % intervals)")
    add_population_options(ev, ("val", "test"))
    ev.add_argument("--trials", type=int_in(1, 100, "a number of trials"), default=None,
                    help="trials per object and arm (default: the task's)")
    ev.add_argument("--seed", type=int_in(0, SEED_MAX, "a seed"), default=0, help="seed of the trials (default 0)")
    ev.add_argument("--log", default=None, help="resumable JSONL trial log (one record per trial)")
    ev.add_argument("--resume", action="store_true", help="continue the trials of --log")
    ev.add_argument("--out", default=None, metavar="FILE", help="also write the JSON summary to FILE atomically")
    add_backend_options(ev)
    add_progress_flag(ev)
    add_json_flag(ev)
    ev.set_defaults(func=_eval)


def _eval(args: argparse.Namespace) -> int:
    from contextlib import nullcontext

    from graspchain.io import atomic_write_json
    from grasping.population import evaluate

    if args.resume and not args.log:
        from graspchain.errors import InputError

        raise InputError("--resume needs --log (the trial log to continue)")
    with (log_lock(args.log) if args.log else nullcontext()), \
            progress_bar(args, None, f"{args.task} {args.split}", unit="trial") as bar:
        def progress(done: int, total: int) -> None:
            bar.total = total
            bar.n = done
            bar.refresh()

        out = evaluate(args.task, args.split, args.n, trials=args.trials, seed=args.seed, start=args.start,
                       workers=args.workers, backend=args.backend, address=args.address, log=args.log,
                       resume=args.resume, progress=progress)
    if args.out:
        atomic_write_json(args.out, out)
    if args.json:
        emit_json(out)
        return 0
    print(f"{out['task']} {out['split']}: {out['n_objects']} objects x {out['trials_per_object']} trials "
          f"({out['population']}, seed {out['seed']}, {out['seconds']} s)")
    for arm in (out["method"], out["baseline"], *out["others"]):
        lo, hi = arm["wilson95"]
        print(f"  {arm['name']:28s} {arm['successes']:4d}/{arm['trials']:<4d} = {100 * arm['rate']:5.1f} %  "
              f"(95 % Wilson {100 * lo:.1f}-{100 * hi:.1f} %)")
    return 0
