"""``graspchain dataset generate JOB.toml --out DIR [--workers N] [--resume]``."""

from __future__ import annotations

import argparse

from grasping.cli.common import add_backend_options, add_json_flag, add_progress_flag


def register(top, groups) -> None:
    parser = top.add_parser("dataset", help="generate datasets from job specs")
    sub = parser.add_subparsers(dest="action", metavar="ACTION")
    sub.required = True
    gen = sub.add_parser("generate", help="run a dataset job (resumable)")
    gen.add_argument("spec", help="job spec (TOML), e.g. datasets/tabletop-small.toml")
    gen.add_argument("--out", required=True, help="output folder (empty, new, or this job's for --resume)")
    add_backend_options(gen, "items")
    gen.add_argument("--resume", action="store_true", help="continue an interrupted job in --out")
    add_progress_flag(gen)
    add_json_flag(gen)
    gen.set_defaults(func=_generate)


def _generate(args: argparse.Namespace) -> int:
    from graspchain.errors import InputError
    from grasping.cli.common import emit_json
    from grasping.dataset.runner import run_job
    from grasping.dataset.spec import load_job

    if args.workers < 1:
        raise InputError(f"--workers: expected a positive integer, got {args.workers}")
    spec = load_job(args.spec)
    result = run_job(spec, args.out, spec_path=args.spec, workers=args.workers, resume=args.resume,
                     progress=not args.no_progress, backend=args.backend, address=args.address)
    figures = {"job": spec.name, "kind": spec.kind, "out": str(result.out), "items": result.items,
               "made": result.made, "reused": result.reused, "repaired": result.repaired,
               "content_sha256": result.content_sha256, "seconds": round(result.seconds, 3),
               "items_per_second": round(result.made / result.seconds, 4) if result.made else None,
               "workers": args.workers, "backend": args.backend}
    if args.json:
        emit_json(figures)
    else:
        print(f"{spec.name}: {result.items} items in {result.out} ({result.made} made, {result.reused} reused, "
              f"{result.repaired} repaired) in {result.seconds:.1f} s; content sha256 {result.content_sha256[:16]}")
    return 0
