"""``graspchain bench TOPIC [-- ARGS...]``: run ``bench/TOPIC.py`` of the source checkout.

The benchmark scripts live in the repository's ``bench/`` folder (they are not part of the
installed package); this command finds them next to the package and runs one with the
arguments given after ``--`` (``graspchain bench scale -- --json`` prints its one JSON
object; ``-- --help`` shows the script's own options). ``--no-progress`` (before ``--``) turns
off the script's tqdm bars (``TQDM_DISABLE=1`` in its environment).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from grasping.cli.common import add_progress_flag

BENCH_DIR = Path(__file__).resolve().parents[2] / "bench"
TOPICS = {"foundation": "world, cameras, dataset throughput (issue 2)",
          "perception": "segmentation and geometry on held-out scenes (issue 3)",
          "bo_acquisition": "acquisition time over the Table 1 grid (issue 4)",
          "bottle": "seed 001: training, peers, validation, grid (issue 4)",
          "reactive": "seed 000: Table 4.1, Fig. 4.7, traces (issue 5)",
          "stability": "seed 002: TPR/FPR, baseline, adaptation (issue 6)",
          "sheet": "seed 003: Tables II, IV, V (issue 7)",
          "scale": "backends, demo and infer costs, projections (issue 8)"}


def register(top, groups) -> None:
    for topic, help_text in TOPICS.items():
        p = groups["bench"].add_parser(topic, help=help_text, add_help=False)
        add_progress_flag(p)
        p.add_argument("args", nargs=argparse.REMAINDER, help="arguments for bench/%s.py (--help for its own)" % topic)
        p.set_defaults(func=_bench, topic=topic)


def _bench(args: argparse.Namespace) -> int:
    import os
    import subprocess
    import sys

    from graspchain.errors import InputError

    script = BENCH_DIR / f"{args.topic}.py"
    if not script.is_file():
        raise InputError("benchmark script not found (the bench/ folder of a source checkout is needed)",
                         source=str(script))
    extra = args.args[1:] if args.args[:1] == ["--"] else args.args
    env = {**os.environ, "TQDM_DISABLE": "1"} if args.no_progress else None
    return subprocess.run([sys.executable, str(script), *extra], cwd=BENCH_DIR.parent, env=env).returncode
