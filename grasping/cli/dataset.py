"""``graspchain dataset generate JOB.toml|NAME --out DIR [--workers N] [--resume]``: ``NAME`` is a shipped
spec (``tabletop-small`` for ``datasets/tabletop-small.toml``)."""

from __future__ import annotations

import argparse

from grasping.cli.common import add_backend_options, add_json_flag, add_progress_flag


def register(top, groups) -> None:
    parser = top.add_parser("dataset", help="generate datasets from job specs")
    sub = parser.add_subparsers(dest="action", metavar="ACTION")
    sub.required = True
    gen = sub.add_parser("generate", help="run a dataset job (resumable)")
    gen.add_argument("spec", help="job spec (TOML), e.g. datasets/tabletop-small.toml, or the name of a shipped "
                                 "spec, e.g. tabletop-small")
    gen.add_argument("--out", required=True, help="output folder (empty, new, or this job's for --resume)")
    add_backend_options(gen, "items")
    gen.add_argument("--resume", action="store_true", help="continue an interrupted job in --out")
    add_progress_flag(gen)
    add_json_flag(gen)
    gen.set_defaults(func=_generate)


def _generate(args: argparse.Namespace) -> int:
    from graspchain.paths import dataset_spec
    from grasping.cli.common import emit_json
    from grasping.dataset.runner import run_job
    from grasping.dataset.spec import load_job

    spec_path = dataset_spec(args.spec)
    spec = load_job(spec_path)
    result = run_job(spec, args.out, spec_path=spec_path, workers=args.workers, resume=args.resume,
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
