"""The rooms of the layout (docs/CONVENTIONS.md): which package may import which.

Every import statement in the source tree is read with ``ast`` (module level and inside
functions), so a lazy import breaks a rule as surely as a top-level one.
"""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
OURS = ("graspchain", "sim", "perception", "learning", "grasping")
CAPABILITIES = ("pour", "reactive", "stability", "sheet")
ALLOWED = {"graspchain": {"graspchain"}, "sim": {"graspchain", "sim"}, "perception": {"graspchain", "perception"},
           "learning": {"graspchain", "learning"}}
ENTRY_POINTS = {Path("graspchain/__main__.py")}
"""``python -m graspchain`` runs the CLI: an entry point that nothing imports, not part of the base."""


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(), filename=str(path))
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module)
            names.update(f"{node.module}.{alias.name}" for alias in node.names)
    return {n for n in names if n.split(".")[0] in OURS}


def _files(package: str) -> list[Path]:
    return sorted((ROOT / package).rglob("*.py"))


@pytest.mark.parametrize("package", sorted(ALLOWED))
def test_base_stages_import_only_what_they_may(package):
    bad = {f"{f.relative_to(ROOT)}: {name}" for f in _files(package) if f.relative_to(ROOT) not in ENTRY_POINTS
           for name in _imports(f) if name.split(".")[0] not in ALLOWED[package]}
    assert not bad, sorted(bad)


@pytest.mark.parametrize("capability", CAPABILITIES)
def test_a_capability_imports_no_other_capability_nor_the_cli(capability):
    others = [f"grasping.{c}" for c in CAPABILITIES if c != capability] + ["grasping.cli", "grasping.chain",
                                                                          "grasping.demo"]
    bad = {f"{f.relative_to(ROOT)}: {name}" for f in _files(f"grasping/{capability}") for name in _imports(f)
           if any(name == o or name.startswith(o + ".") for o in others)}
    assert not bad, sorted(bad)


def test_library_and_benchmarks_never_import_the_cli():
    files = [f for f in _files("grasping") if "cli" not in f.relative_to(ROOT).parts] + _files("bench")
    bad = {f"{f.relative_to(ROOT)}: {name}" for f in files for name in _imports(f)
           if name == "grasping.cli" or name.startswith("grasping.cli.")}
    assert not bad, sorted(bad)


def test_nothing_imports_the_entry_point():
    files = [f for package in OURS for f in _files(package)] + _files("bench") + _files("tests")
    bad = {f"{f.relative_to(ROOT)}: {name}" for f in files for name in _imports(f) if name == "graspchain.__main__"}
    assert not bad, sorted(bad)


def test_hands_folder_holds_hands_only():
    assert sorted(p.stem for p in (ROOT / "sim" / "hands").glob("*.py")) == \
        ["__init__", "hey5", "impedance", "parallel", "soft_gripper"]
