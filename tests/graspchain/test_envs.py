"""graspchain.envs registers the three IDs with string entry points and imports nothing of ours."""

import subprocess
import sys
from pathlib import Path

import pytest

gymnasium = pytest.importorskip("gymnasium")

import graspchain.envs  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def test_the_three_environments_are_registered():
    assert sorted(graspchain.envs.ENVIRONMENTS) == ["graspchain/Pour-v0", "graspchain/ReactiveGrasp-v0",
                                                     "graspchain/SheetStandUp-v0"]
    for env_id, entry in graspchain.envs.ENVIRONMENTS.items():
        assert gymnasium.spec(env_id).entry_point == entry
        module, _, name = entry.partition(":")
        assert name and module.startswith("grasping.envs.")


def test_importing_registers_without_importing_grasping_or_sim():
    code = ("import sys, graspchain.envs, gymnasium; "
            "assert 'graspchain/Pour-v0' in gymnasium.registry; "
            "print(sorted(m for m in sys.modules if m.split('.')[0] in ('grasping', 'sim', 'perception', 'learning')))")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True,
                         timeout=120).stdout
    assert out.strip() == "[]"


def test_a_second_import_registers_nothing_twice():
    import importlib
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # gymnasium warns when an ID is overridden
        importlib.reload(graspchain.envs)
