"""``graspchain train/eval controller`` through a real process: bad input, JSON output."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]


def run(*args):
    return subprocess.run([sys.executable, "-m", "grasping.cli.main", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=600)


def test_bad_input_is_one_line_exit_2(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"gains": [1, 2]}')
    for args in (["eval", "controller", "--object", "teapot"],
                 ["eval", "controller", "--object", "water-bottle", "--gains", str(tmp_path / "missing.npz")],
                 ["eval", "controller", "--object", "water-bottle", "--gains", str(bad)],
                 ["eval", "controller", "--object", "water-bottle", "--trials", "0"],
                 ["eval", "controller", "--object", "water-bottle", "--fixed-force", "90"],
                 ["train", "controller", "--object", "water-bottle", "--iterations", "0"]):
        proc = run(*args)
        assert proc.returncode == 2, (args, proc.stderr)
        assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr
        assert "Traceback" not in proc.stderr


def test_training_log_of_another_run_is_refused(tmp_path):
    log = tmp_path / "t.jsonl"
    log.write_text('{"format": "graspchain-reactive-training", "object": "paper-cup", "seed": 0}\n')
    proc = run("train", "controller", "--object", "water-bottle", "--log", str(log), "--out", str(tmp_path / "g"),
               "--resume")
    assert proc.returncode == 2 and "another object" in proc.stderr
    proc = run("train", "controller", "--object", "water-bottle", "--log", str(log), "--out", str(tmp_path / "g"))
    assert proc.returncode == 2 and "--resume" in proc.stderr


@pytest.mark.slow
def test_eval_json_counts(tmp_path):
    gains = tmp_path / "g.json"
    gains.write_text(json.dumps({"gains": [-0.2, -0.0003, -2.0]}))
    proc = run("eval", "controller", "--object", "water-bottle", "--gains", str(gains), "--route", "shake",
               "--trials", "1", "--json")
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert data["trials"] == 1 and set(data["counts"]) == {"success", "slipped", "dropped", "crushed"}
    assert sum(data["counts"].values()) == 1 and data["success_rate"] in (0.0, 1.0)
