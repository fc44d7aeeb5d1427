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
