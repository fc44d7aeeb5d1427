"""Run benchmarks and keep their JSON outputs for ``graspchain report``.

    python bench/run_all.py [--only scale,foundation] [--runs docs/runs] [--report report/]

Each ``bench/<topic>.py --json`` prints one JSON object; it is written to ``RUNS/<topic>.json``
(atomically) and, at the end, ``graspchain report --runs RUNS --out REPORT`` is built. The full
set takes hours on 2 cores (the seed protocols run thousands of physics trials; the long ones
cache their finished parts and resume); ``--only`` picks topics.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

TOPICS = ("foundation", "perception", "bo_acquisition", "bottle", "reactive", "stability", "sheet", "scale")


def main(argv=None) -> int:
    from graspchain.io import atomic_write_json

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", default=",".join(TOPICS), help="comma-separated topics (default: all)")
    ap.add_argument("--runs", default=str(ROOT / "docs" / "runs"), help="folder for the JSON outputs")
    ap.add_argument("--report", default=str(ROOT / "report"), help="report folder")
    args = ap.parse_args(argv)
    topics = [t for t in args.only.split(",") if t]
    unknown = [t for t in topics if t not in TOPICS]
    if unknown:
        print(f"run_all: error: --only: unknown topics {', '.join(unknown)} (expected some of {', '.join(TOPICS)})",
              file=sys.stderr)
        return 2
    failed = []
    for topic in topics:
        t0 = time.perf_counter()
        proc = subprocess.run([sys.executable, str(ROOT / "bench" / f"{topic}.py"), "--json"], cwd=ROOT,
                              stdout=subprocess.PIPE, text=True)
        if proc.returncode != 0:
            failed.append(topic)
            print(f"{topic}: exit code {proc.returncode}", file=sys.stderr)
            continue
        atomic_write_json(Path(args.runs) / f"{topic}.json", json.loads(proc.stdout.strip().splitlines()[-1]))
        print(f"{topic}: {time.perf_counter() - t0:.0f} s -> {args.runs}/{topic}.json", file=sys.stderr)
    subprocess.run([sys.executable, "-m", "grasping.cli.main", "report", "--runs", args.runs, "--out", args.report],
                   cwd=ROOT, check=False)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
