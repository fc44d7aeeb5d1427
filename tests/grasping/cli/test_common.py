import os

import pytest

from graspchain.errors import OutputError
from grasping.cli.common import log_lock


def test_log_lock_refuses_a_second_run_on_the_log(tmp_path):
    log = tmp_path / "runs" / "bo.jsonl"
    with log_lock(log):
        assert (tmp_path / "runs" / "bo.jsonl.lock").is_file()
        with pytest.raises(OutputError, match=f"pid {os.getpid()}") as info:
            with log_lock(log):
                pass
        assert str(log) in str(info.value) and "--log" in str(info.value)
    assert os.listdir(tmp_path / "runs") == []


def test_ranged_flag_types_refuse_nan_inf_and_out_of_range():
    import argparse

    from grasping.cli.common import float_in, int_in

    rate = float_in(0.0, 40.0, "a force in N", low_open=True)
    assert rate("12.5") == 12.5 and rate("40") == 40.0
    for bad in ("0", "nan", "inf", "-inf", "41", "1e309", "x"):
        with pytest.raises(argparse.ArgumentTypeError, match=r"a force in N in \(0, 40\]"):
            rate(bad)
    count = int_in(1, 10, "a count")
    assert count("3") == 3
    for bad in ("0", "11", "1.5", "nan"):
        with pytest.raises(argparse.ArgumentTypeError, match=r"a count in \[1, 10\]"):
            count(bad)


@pytest.mark.parametrize("argv", [["eval", "adaptation", "--rate-gps", "nan"], ["demo", "--liquid-rate", "inf"],
                                  ["eval", "controller", "--object", "paper-cup", "--fixed-force", "1e300"],
                                  ["eval", "bottle", "--bottle", "bottle-a", "--workers", "0"],
                                  ["train", "controller", "--object", "paper-cup", "--seed", "-1"],
                                  ["infer", "--scene", "x", "--view", "-2"]])
def test_numeric_flags_out_of_range_are_one_line_errors(argv, capsys):
    from grasping.cli.main import main

    assert main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "expected" in err and "Traceback" not in err


def _subparsers(parser):
    import argparse

    return next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices


def test_every_long_command_takes_no_progress():
    """Every train, eval and bench target, dataset generate and demo accept ``--no-progress``
    (declared through ``add_progress_flag``)."""
    from grasping.cli.main import build_parser

    top = _subparsers(build_parser())
    parsers = {f"{group} {name}": p for group in ("train", "eval", "bench")
               for name, p in _subparsers(top[group]).items()}
    parsers["dataset generate"] = _subparsers(top["dataset"])["generate"]
    parsers["demo"] = top["demo"]
    assert {"train keystate", "eval sheet", "bench scale", "eval adaptation"} <= set(parsers)
    missing = [name for name, p in parsers.items() if "--no-progress" not in p._option_string_actions]
    assert missing == []


def test_progress_bar_goes_to_stderr_and_no_progress_turns_it_off(capsys):
    import argparse
    import time

    from grasping.cli.common import add_progress_flag, progress_bar

    parser = argparse.ArgumentParser()
    add_progress_flag(parser)
    for argv, drawn in (([], True), (["--no-progress"], False)):
        with progress_bar(parser.parse_args(argv), 3, "steps", "step") as bar:
            bar.update(1)
            assert capsys.readouterr().err == ""  # nothing drawn within PROGRESS_DELAY_S (0.5 s)
            time.sleep(0.6)
            bar.update(2)
        out, err = capsys.readouterr()
        assert out == "" and ("steps:" in err) == drawn, (argv, err)


def test_demo_draws_a_bar_on_stderr_only_without_no_progress(tmp_path):
    """One short command through a real process: stdout is one JSON object either way, the
    stage lines stay on stderr, the bar is there without ``--no-progress`` only."""
    import json
    import re
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[3]
    env = {k: v for k, v in os.environ.items() if k != "TQDM_DISABLE"}
    for flags, drawn in (([], True), (["--no-progress"], False)):
        proc = subprocess.run([sys.executable, "-m", "grasping.cli.main", "demo", "--out", str(tmp_path / "d"),
                               "--parts", "pour", "--json", *flags], cwd=root, capture_output=True, text=True,
                              timeout=300, env=env)
        assert proc.returncode == 0, proc.stderr
        assert len(proc.stdout.splitlines()) == 1 and set(json.loads(proc.stdout)["achieved"]) == {"pour"}
        assert "scene (seed 4)" in proc.stderr and "perceived: 2 objects" in proc.stderr
        # the pour part runs for more than the bar's 0.5 s delay, so the bar is drawn (at some count)
        assert bool(re.search(r"demo: +\d+%\|", proc.stderr)) == drawn, (flags, proc.stderr)


def test_bench_no_progress_disables_the_scripts_bars(monkeypatch):
    import subprocess

    from grasping.cli.main import main

    seen = []
    monkeypatch.setattr(subprocess, "run",
                        lambda cmd, cwd, env: seen.append((cmd, env)) or subprocess.CompletedProcess(cmd, 0))
    assert main(["bench", "scale", "--no-progress", "--", "--json"]) == 0
    assert main(["bench", "scale", "--", "--json"]) == 0
    (cmd, env), (_, plain) = seen
    assert cmd[-1] == "--json" and env["TQDM_DISABLE"] == "1" and plain is None
