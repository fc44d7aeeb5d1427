"""Seed-001 jobs: ``train bo``, ``train global``, ``train finetune``, ``eval bottle``, ``eval grid``.

Trial logs default to ``runs/pour/`` (one JSONL line per trial, ``--resume`` continues a log);
the global model defaults to ``trained/global-bo.npz``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from graspchain.paths import TRAINED_DIR
from grasping.cli.common import (SEED_MAX, add_backend_options, add_json_flag, add_progress_flag, int_in,
                                 log_lock)

DEFAULT_MODEL = str(TRAINED_DIR / "global-bo.npz")
RUNS = Path("runs/pour")


def _bo_log(bottle: str, seed: int) -> str:
    return str(RUNS / f"bo-{bottle}-s{seed}.jsonl")


def _name(bottle: str) -> str:
    """The bottle's name: the preset's, or an object file's ``name`` field (for paths and outputs)."""
    from sim.objects.squeezable import squeezable

    return squeezable(bottle).name


def _common(p: argparse.ArgumentParser, workers: bool = False) -> None:
    p.add_argument("--seed", type=int_in(0, SEED_MAX, "a seed"), default=0, help="job seed (default 0)")
    add_json_flag(p)
    add_progress_flag(p)
    if workers:
        add_backend_options(p, "trials")


def register(top, groups) -> None:
    bo = groups["train"].add_parser("bo", help="seed-001 BO on one bottle: 5 random + 50 + shrink + 25 trials")
    bo.add_argument("--bottle", required=True, help="bottle preset, e.g. bottle-a, or an object file (.toml)")
    bo.add_argument("--log", default=None, help="trial log (default runs/pour/bo-BOTTLE-sSEED.jsonl)")
    bo.add_argument("--resume", action="store_true", help="continue the trial log")
    bo.add_argument("--acquisition", choices=("ei", "pi", "ucb"), default="ei", help="acquisition (default ei)")
    bo.add_argument("--initial-design", choices=("maximin", "random"), default="maximin",
                    help="the 5 initial points: centre + maximin Latin hypercube (default) or uniform random (seed)")
    _common(bo)
    bo.set_defaults(func=_train_bo)

    gl = groups["train"].add_parser("global", help="global model on (theta, radius) from individual BO runs")
    gl.add_argument("--from", dest="bottles", nargs="+", default=None, metavar="BOTTLE",
                    help="bottles whose default run logs (runs/pour/bo-BOTTLE-sSEED.jsonl) to pool")
    gl.add_argument("--logs", nargs="+", default=None, help="run logs to pool (instead of --from)")
    gl.add_argument("--out", default=DEFAULT_MODEL, help="model file (default trained/global-bo.npz)")
    gl.add_argument("--no-choices", action="store_true",
                    help="do not precompute the per-radius choices (infer then computes each, about 6 s)")
    _common(gl)
    gl.set_defaults(func=_train_global)

    ch = groups["train"].add_parser("choices", help="precompute a global model's choice per perceived radius step")
    ch.add_argument("--model", default=DEFAULT_MODEL, help="global model (default trained/global-bo.npz)")
    add_json_flag(ch)
    add_progress_flag(ch)
    ch.set_defaults(func=_train_choices)

    ft = groups["train"].add_parser("finetune", help="fine-tune the global model on one bottle (transfer learning)")
    ft.add_argument("--bottle", required=True)
    ft.add_argument("--trials", type=int_in(1, 10000, "a trial count"), default=20, help="BO iterations (default 20)")
    ft.add_argument("--model", default=DEFAULT_MODEL, help="global model (default trained/global-bo.npz)")
    ft.add_argument("--log", default=None, help="trial log (default runs/pour/finetune-BOTTLE-sSEED.jsonl)")
    ft.add_argument("--resume", action="store_true")
    _common(ft)
    ft.set_defaults(func=_finetune)

    ev = groups["eval"].add_parser("bottle", help="seed-001 validation: 5 positions x 5 repetitions")
    ev.add_argument("--bottle", required=True)
    ev.add_argument("--model", default=None,
                    help="global model .npz (default trained/global-bo.npz) or a run log .jsonl (its predicted optimum)")
    ev.add_argument("--theta", type=float, nargs=4, default=None, metavar=("THUMB", "INDEX", "MRL", "DH"),
                    help="a fixed theta instead of a model (rad, rad, rad, m)")
    ev.add_argument("--repetitions", type=int_in(1, 1000, "a repetition count"), default=5, help="repetitions per position (default 5)")
    _common(ev, workers=True)
    ev.set_defaults(func=_eval_bottle)

    gr = groups["eval"].add_parser("grid", help="375 evenly spaced samples of Table 1 (the seed's grid search)")
    gr.add_argument("--bottle", required=True)
    gr.add_argument("--log", default=None, help="trial log (default runs/pour/grid-BOTTLE-sSEED.jsonl)")
    gr.add_argument("--resume", action="store_true")
    _common(gr, workers=True)
    gr.set_defaults(func=_eval_grid)


def _emit(args, figures: dict, line: str) -> int:
    from grasping.cli.common import emit_json

    if args.json:
        emit_json(figures)
    else:
        print(line)
    return 0


def _train_bo(args) -> int:
    from grasping.pour.jobs import train_bo

    name = _name(args.bottle)
    log = args.log or _bo_log(name, args.seed)
    with log_lock(log):
        rep = train_bo(args.bottle, log, seed=args.seed, resume=args.resume, acquisition=args.acquisition,
                       initial_design=args.initial_design, progress=not args.no_progress)
    return _emit(args, rep, f"{name}: {rep['successes']}/{rep['trials']} successful trials, first at "
                            f"{rep['first_success_trial']}; predicted optimum {rep['predicted_optimum']} "
                            f"(P {rep['predicted_penalty']:.0f}); log {rep['log']}")


def _train_global(args) -> int:
    from graspchain.errors import InputError
    from grasping.pour.jobs import train_global

    if (args.bottles is None) == (args.logs is None):
        raise InputError("train global: expected either --from BOTTLE ... or --logs LOG ...")
    logs = args.logs or [_bo_log(b, args.seed) for b in args.bottles]
    rep = train_global(logs, args.out)
    if not args.no_choices:
        from grasping.pour.jobs import build_choices

        rep["choices"] = build_choices(rep["model"], progress=not args.no_progress)
    return _emit(args, rep, f"global model on {rep['samples']} samples of {', '.join(rep['bottles'])}: {rep['model']}")


def _train_choices(args) -> int:
    from grasping.pour.jobs import build_choices

    rep = build_choices(args.model, progress=not args.no_progress)
    return _emit(args, rep, f"{rep['radii']} choices for radii {rep['radius_range_m'][0]:.4f}-"
                            f"{rep['radius_range_m'][1]:.4f} m in {rep['seconds']} s: {rep['table']}")


def _finetune(args) -> int:
    from grasping.pour.jobs import finetune

    name = _name(args.bottle)
    log = args.log or str(RUNS / f"finetune-{name}-s{args.seed}.jsonl")
    with log_lock(log):
        rep = finetune(args.bottle, args.model, log, trials=args.trials, seed=args.seed, resume=args.resume,
                       progress=not args.no_progress)
    return _emit(args, rep, f"{name}: {rep['successes']}/{rep['trials']} successful; theta before "
                            f"{rep['before']['theta']}, after {rep['predicted_optimum']}; log {rep['log']}")


def _eval_bottle(args) -> int:
    from grasping.pour.jobs import evaluate, resolve_policy

    model = args.model if (args.model is not None or args.theta is not None) else DEFAULT_MODEL
    policy = resolve_policy(model, args.theta)
    name = _name(args.bottle)
    rep = evaluate(args.bottle, policy, seed=args.seed, repetitions=args.repetitions, workers=args.workers,
                   backend=args.backend, address=args.address, progress=not args.no_progress)
    rep["bottle"] = name
    return _emit(args, rep, f"{name}: {rep['successes']}/{rep['trials']} successful "
                            f"({100 * rep['success_rate']:.0f} %), failures {rep['failures']}")


def _eval_grid(args) -> int:
    from grasping.pour.jobs import grid_search

    name = _name(args.bottle)
    log = args.log or str(RUNS / f"grid-{name}-s{args.seed}.jsonl")
    with log_lock(log):
        rep = grid_search(args.bottle, log, seed=args.seed, resume=args.resume, workers=args.workers,
                          backend=args.backend, address=args.address, progress=not args.no_progress)
    return _emit(args, rep, f"{name}: {rep['successes']}/{rep['trials']} grid samples successful; log {rep['log']}")
