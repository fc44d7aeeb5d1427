"""``python -m graspchain`` is the ``graspchain`` command."""

import subprocess
import sys
from pathlib import Path

import graspchain

ROOT = Path(__file__).resolve().parents[2]


def test_python_m_graspchain_runs_the_cli():
    proc = subprocess.run([sys.executable, "-m", "graspchain", "--version"], cwd=ROOT, capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 0 and proc.stdout == f"graspchain {graspchain.__version__}\n", proc.stderr
    proc = subprocess.run([sys.executable, "-m", "graspchain", "dataset", "generate", "no-such-spec", "--out",
                           "unused"], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1 and "no-such-spec" in proc.stderr
