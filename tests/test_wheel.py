"""The built wheel works without the source tree: it carries the shipped models and dataset specs.

The fast test checks pyproject's package list against the source tree (the list is written out
because ``trained/`` and ``datasets/`` are mapped into the package). The slow test builds the
wheel with the venv's setuptools (nothing is downloaded), installs it into a temporary folder and
runs ``python -m graspchain`` from another folder with only that folder on ``PYTHONPATH``.
"""

import json
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from graspchain.config import read_toml

ROOT = Path(__file__).resolve().parents[1]
OURS = ("graspchain", "sim", "perception", "learning", "grasping")
SHIPPED = {"trained": "graspchain.trained", "datasets": "graspchain.datasets"}

PROBE = """\
import json, runpy, sys
report, sys.argv = sys.argv[1], ["graspchain", *sys.argv[2:]]
code = 0
try:
    runpy.run_module("graspchain", run_name="__main__", alter_sys=True)
except SystemExit as exc:
    code = exc.code
from graspchain.paths import DATASETS_DIR, TRAINED_DIR
files = {name: getattr(m, "__file__", None) for name, m in sys.modules.items()
         if name.split(".")[0] in {"graspchain", "sim", "perception", "learning", "grasping"}}
with open(report, "w") as fh:
    json.dump({"code": code, "modules": files, "trained": str(TRAINED_DIR), "datasets": str(DATASETS_DIR)}, fh)
"""
"""``python probe.py REPORT.json ARGS...`` runs ``python -m graspchain ARGS...`` and writes the
exit code, every loaded module of ours with its file, and the folders the models come from."""


def _dotted(folder: Path, base: Path, prefix: str) -> str:
    return ".".join((prefix, *folder.relative_to(base).parts))


def test_pyproject_lists_every_package_and_shipped_folder():
    config = read_toml(ROOT / "pyproject.toml")["tool"]["setuptools"]
    code = {_dotted(init.parent, ROOT, "")[1:] for top in OURS for init in (ROOT / top).rglob("__init__.py")}
    data = {_dotted(d, ROOT / folder, package) for folder, package in SHIPPED.items()
            for d in [ROOT / folder, *(ROOT / folder).rglob("*")] if d.is_dir()}
    assert sorted(config["packages"]) == sorted(code | data)
    assert config["package-dir"] == {package: folder for folder, package in SHIPPED.items()}


def _python(*args, cwd: Path, site: Path | None = None, timeout: int = 120) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    if site is not None:
        env["PYTHONPATH"] = str(site)
    proc = subprocess.run([sys.executable, *map(str, args)], cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=timeout)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return proc


@pytest.mark.slow
def test_the_wheel_runs_outside_the_source_tree(tmp_path):
    src, dist, site, run = (tmp_path / d for d in ("src", "dist", "site", "run"))
    src.mkdir()  # build from a copy: the build writes build/ and an egg-info next to pyproject
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy2(ROOT / name, src / name)
    for folder in (*OURS, *SHIPPED):
        shutil.copytree(ROOT / folder, src / folder, ignore=shutil.ignore_patterns("__pycache__"))
    pip = ("-m", "pip", "--disable-pip-version-check", "--no-input")
    _python(*pip, "wheel", "--no-deps", "--no-build-isolation", "--no-index", "-w", dist, src, cwd=tmp_path)
    wheel = next(dist.glob("graspchain-*.whl"))
    with zipfile.ZipFile(wheel) as zf:
        names = set(zf.namelist())
    for folder, package in SHIPPED.items():
        files = {p.relative_to(ROOT / folder).as_posix() for p in (ROOT / folder).rglob("*") if p.is_file()}
        assert {f"graspchain/{folder}/{f}" for f in files} <= names, folder
    assert any(n.endswith(".dist-info/licenses/LICENSE") for n in names)
    _python(*pip, "install", "--no-deps", "--no-index", "--target", site, wheel, cwd=tmp_path)
    run.mkdir()

    presets = json.loads(_python("-m", "graspchain", "objects", "list", "--json", cwd=run, site=site).stdout)
    assert "bottle-a" in {row["name"] for row in presets["presets"]}
    job = json.loads(_python("-m", "graspchain", "dataset", "generate", "tabletop-small", "--out", "data",
                             "--no-progress", "--json", cwd=run, site=site).stdout)
    assert job["job"] == "tabletop-small" and job["items"] == 4 and job["made"] == 4
    # the demo scene (bottle + sheet) and the sheet part: the learned sheet models load from the wheel
    demo = json.loads(_python("-m", "graspchain", "demo", "--parts", "sheet", "--out", "scene", "--json",
                              cwd=run, site=site).stdout)
    assert demo["achieved"]["sheet"]["stand_up"]["d_close_m"] > 0  # the AE + GRNN initial grasp ran

    (run / "probe.py").write_text(PROBE)
    _python("probe.py", "report.json", "infer", "--rgb", "scene/rgb.png", "--depth", "scene/depth.png",
            "--camera", "scene/camera.json", "--out", "infer.json", cwd=run, site=site)
    report = json.loads((run / "report.json").read_text())
    assert report["code"] == 0
    assert report["trained"] == str(site / "graspchain" / "trained")
    assert report["datasets"] == str(site / "graspchain" / "datasets")
    outside = {name: f for name, f in report["modules"].items() if f is None or not Path(f).is_relative_to(site)}
    assert not outside and "grasping.chain" in report["modules"]
    objects = json.loads((run / "infer.json").read_text())["objects"]
    assert sorted(o["class"] for o in objects) == ["bottle", "sheet"]
    bottle = next(o for o in objects if o["class"] == "bottle")
    assert bottle["grasp"]["model"] == "global-bo" and bottle["impedance"]["model"] == "gmm-stability"
    assert abs(bottle["grasp_radius_m"] - demo["truth"]["bottle"]["grasp_radius_m"]) < 0.001
    assert objects == demo["infer"]["objects"]  # the wheel's infer = the demo's chain on the same files
