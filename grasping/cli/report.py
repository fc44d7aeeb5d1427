"""``graspchain report --runs DIR --out report/``: the reproduction report from bench outputs."""

from __future__ import annotations

import argparse


def register(top, groups) -> None:
    parser = top.add_parser("report", help="build the reproduction report (HTML + Markdown) from bench outputs")
    parser.add_argument("--runs", required=True, help="folder of bench/<topic>.py --json outputs (<topic>.json)")
    parser.add_argument("--out", default="report", help="output folder (default report/)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(func=_report)


PACKAGES = ("graspchain", "numpy", "scipy", "pybullet", "opencv-python-headless", "trimesh", "open3d-cpu", "open3d",
            "scikit-learn", "torch", "tqdm", "matplotlib", "ray", "botorch", "scikit-optimize")


def package_versions() -> dict[str, str]:
    """Installed versions of graspchain's dependencies and optional extras (metadata only)."""
    from importlib.metadata import PackageNotFoundError, version

    out = {}
    for name in PACKAGES:
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            continue
    return out


def _report(args: argparse.Namespace) -> int:
    from grasping.cli.common import emit_json
    from grasping.report import build

    paths = build(args.runs, args.out, package_versions())
    if args.json:
        emit_json({k: str(v) for k, v in paths.items()})
    else:
        print(f"wrote {paths['html']} and {paths['markdown']}")
    return 0
