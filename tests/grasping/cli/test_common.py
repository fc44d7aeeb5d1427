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
