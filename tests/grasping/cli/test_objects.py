"""``graspchain objects show`` and object files on the command line, through a real process."""

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]


def run(*args):
    return subprocess.run([sys.executable, "-m", "grasping.cli.main", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=600)


def test_show_toml_loads_back_and_json_has_the_fields(tmp_path):
    out = tmp_path / "cup.toml"
    assert run("objects", "show", "cup", "--toml", "--out", str(out)).returncode == 0
    shown = run("objects", "show", str(out), "--toml")
    assert shown.returncode == 0 and shown.stdout == out.read_text()
    js = json.loads(run("objects", "show", "paper-cup", "--family", "filled", "--json").stdout)
    assert js["family"] == "filled" and js["contents"]["moving_mass_kg"] == 0.12


def test_bad_files_and_names_are_one_line_exit_2(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('family = "filled"\nname = "x"\n')
    for args in (["eval", "controller", "--object", str(bad), "--trials", "1"],
                 ["eval", "controller", "--object", "mug"],
                 ["eval", "bottle", "--bottle", str(bad), "--repetitions", "1"],
                 ["objects", "show", str(bad)]):
        r = run(*args)
        assert r.returncode == 2, args
        assert len(r.stderr.strip().splitlines()) == 1, r.stderr
    r = run("eval", "controller", "--object", "mug")
    assert "paper-cup" in r.stderr and ".toml" in r.stderr
    r = run("eval", "bottle", "--bottle", str(bad), "--repetitions", "1")
    assert str(bad) in r.stderr and "family" in r.stderr


def test_eval_controller_on_a_file_reports_its_name(tmp_path):
    obj = tmp_path / "cup.toml"
    text = run("objects", "show", "paper-cup", "--family", "filled", "--toml").stdout
    obj.write_text(text.replace('name = "paper-cup"', 'name = "my-cup"'))
    r = run("eval", "controller", "--object", str(obj), "--gains", "init", "--trials", "1", "--json",
            "--no-progress")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["object"] == "my-cup"


def test_population_members_as_object_files(tmp_path):
    listed = json.loads(run("objects", "population", "--task", "pour", "--split", "test", "--n", "2", "--json").stdout)
    assert listed["population"] == "pour-v1" and len(listed["objects"]) == 2
    assert all(o["split"] == "test" and o["params"] for o in listed["objects"])
    r = run("objects", "population", "--task", "pour", "--split", "test", "--n", "2", "--out", str(tmp_path / "objs"))
    assert r.returncode == 0
    first = tmp_path / "objs" / f"{listed['objects'][0]['name']}.toml"
    shown = run("objects", "show", str(first), "--toml")  # a member's file loads back to the same object
    assert shown.returncode == 0 and shown.stdout == first.read_text()
