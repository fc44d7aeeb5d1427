"""The pour CLI: commands registered, bad input is one line with exit code 2."""

from __future__ import annotations

from grasping.cli.main import build_parser, main


def test_commands_are_registered():
    parser = build_parser()
    for argv in (["train", "bo", "--bottle", "bottle-a"], ["train", "global", "--from", "bottle-a"],
                 ["train", "finetune", "--bottle", "bottle-d"], ["eval", "bottle", "--bottle", "bottle-d"],
                 ["eval", "grid", "--bottle", "bottle-a"]):
        assert callable(parser.parse_args(argv).func)


def test_bad_inputs_exit_2(tmp_path, capsys):
    assert main(["train", "bo", "--bottle", "cola-can", "--log", str(tmp_path / "x.jsonl")]) == 2
    assert main(["eval", "bottle", "--bottle", "bottle-d", "--theta", "9", "1", "1", "0"]) == 2
    assert main(["eval", "bottle", "--bottle", "bottle-d", "--model", str(tmp_path / "none.npz")]) == 2
    assert main(["train", "global", "--logs", str(tmp_path / "missing.jsonl")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 4 and all(line.startswith("graspchain: error:") for line in err)


def _trials(log) -> list[int]:
    import json

    out = []
    for line in log.read_text().splitlines():
        try:
            rec = json.loads(line)
        except ValueError:
            continue  # the line the kill tore
        if rec.get("event") == "trial":
            out.append(int(rec["trial"]))
    return out


def _run_until(argv, log, n_trials: int, timeout_s: float = 240.0) -> None:
    """Start the CLI in a subprocess and SIGKILL it once ``log`` holds ``n_trials`` trials."""
    import os
    import signal
    import subprocess
    import sys
    import time

    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    proc = subprocess.Popen([sys.executable, "-m", "grasping.cli.main", *argv], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, env=env)
    deadline = time.time() + timeout_s
    try:
        while time.time() < deadline and proc.poll() is None:
            if log.exists() and len(_trials(log)) >= n_trials:
                break
            time.sleep(0.2)
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    assert len(_trials(log)) >= n_trials, f"{argv[:2]} logged no trial within {timeout_s} s"


import pytest  # noqa: E402


@pytest.mark.slow
@pytest.mark.parametrize("command", ["eval grid", "train bo"])
def test_kill_9_then_resume_loses_and_duplicates_nothing(tmp_path, command):
    """kill -9 during an evaluation (the grid) and a training job (BO), then ``--resume``: the
    log continues where it stopped, no trial lost or repeated, a torn last line dropped."""
    import json

    log = tmp_path / "run.jsonl"
    argv = [*command.split(), "--bottle", "bottle-a", "--log", str(log)]
    _run_until(argv, log, 1)
    first = _trials(log)
    with open(log, "a") as fh:
        fh.write('{"event": "trial", "tr')  # as if the kill had cut a write
    assert main(argv) == 2  # a log already there needs --resume
    _run_until([*argv, "--resume"], log, len(first) + 1)
    got = _trials(log)
    assert got[: len(first)] == first
    assert got == list(range(len(got)))
    header = json.loads(log.read_text().splitlines()[0])
    assert header["event"] == "config"
