"""``graspchain report --runs DIR --out report/ [--img FOLDER]``: the reproduction report from bench outputs."""

from __future__ import annotations

import argparse

from grasping.cli.common import add_json_flag


def register(top, groups) -> None:
    parser = top.add_parser("report", help="build the reproduction report (HTML + Markdown) from bench outputs")
    parser.add_argument("--runs", required=True,
                        help="folder of bench/<topic>.py --json outputs (<topic>.json; subfolders included)")
    parser.add_argument("--out", default="report", help="output folder (default report/)")
    parser.add_argument("--img", default=None,
                        help="folder of figures, every PNG of which is shown (default: img/ beside --runs, if any)")
    add_json_flag(parser, help="print one JSON object")
    parser.set_defaults(func=_report)


def _report(args: argparse.Namespace) -> int:
    from grasping.cli.common import emit_json
    from grasping.report import build, package_versions

    paths = build(args.runs, args.out, package_versions(), img=args.img)
    if args.json:
        emit_json({k: str(v) for k, v in paths.items()})
    else:
        print(f"wrote {paths['html']} and {paths['markdown']}")
    return 0
