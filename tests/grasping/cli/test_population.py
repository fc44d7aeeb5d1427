"""``graspchain eval population`` on the command line, through a real process: bad requests are one
line and exit 2 before anything runs (real runs: tests/grasping/*/test_population.py)."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]


def run(*args):
    return subprocess.run([sys.executable, "-m", "grasping.cli.main", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=600)


def test_bad_requests_are_one_line_exit_2(tmp_path):
    log = tmp_path / "taken.jsonl"
    log.write_text('{"event": "config"}\n')
    for args, text in ((["--task", "cook", "--split", "val", "--n", "2"], "invalid choice: 'cook'"),
                       (["--task", "pour", "--split", "train", "--n", "2"], "invalid choice: 'train'"),
                       (["--task", "pour", "--split", "val", "--n", "0"], "expected a number of objects in [1, 10000]"),
                       (["--task", "pour", "--split", "val", "--n", "2", "--trials", "x"], "a number of trials"),
                       (["--task", "pour", "--split", "val", "--n", "2", "--resume"], "--resume needs --log"),
                       (["--task", "pour", "--split", "val", "--n", "2", "--workers", "0"], "a worker count")):
        r = run("eval", "population", *args)
        assert r.returncode == 2, (args, r.stderr)
        assert len(r.stderr.strip().splitlines()) == 1 and text in r.stderr, r.stderr
    assert log.read_text() == '{"event": "config"}\n'
