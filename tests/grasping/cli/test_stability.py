import json
import subprocess
import sys
from pathlib import Path

import pytest

from grasping.cli.main import main

ROOT = Path(__file__).resolve().parents[3]


def _cli(*args):
    proc = subprocess.run([sys.executable, "-m", "grasping.cli.main", *args], cwd=ROOT, capture_output=True,
                          text=True)
    return proc.returncode, proc.stdout, proc.stderr


def test_bad_inputs_are_one_line_errors_with_exit_code_2(tmp_path):
    code, out, err = _cli("train", "stability", "--data", str(tmp_path), "--json")
    assert code == 2 and out == "" and "not a tactile dataset" in err and "Traceback" not in err
    code, _, err = _cli("eval", "adaptation", "--object", "bottle-a", "--model", str(tmp_path / "none.npz"))
    assert code == 2 and "Traceback" not in err
    assert main(["eval", "adaptation", "--runs", "0"]) == 2
    code, out, err = _cli("train", "stability", "--data", str(tmp_path), "--tactile-reg-covar", "1.5")
    assert code == 2 and out == "" and "tactile_reg_covar" in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1
    code, out, err = _cli("eval", "stability", "--json")
    assert code == 2 and out == "" and "--data" in err and "--population" in err and "Traceback" not in err
    code, out, err = _cli("eval", "stability", "--population", "val", "--svm", "--json")
    assert code == 2 and out == "" and "required for --svm" in err and len(err.strip().splitlines()) == 1


@pytest.mark.slow
def test_train_and_eval_on_the_small_dataset_print_one_json_object(tmp_path):
    data = tmp_path / "data"
    code, _, err = _cli("dataset", "generate", "datasets/tactile-small.toml", "--out", str(data), "--no-progress")
    assert code == 0, err
    model = tmp_path / "m"
    code, out, err = _cli("train", "stability", "--data", str(data), "--out", str(model), "--stride", "1",
                          "--max-components", "2", "--json")
    assert code == 0, err
    info = json.loads(out)
    assert info["n_components"] in (1, 2) and info["stable_samples"] > 10
    code, out, err = _cli("eval", "stability", "--data", str(data), "--model", str(model) + ".npz", "--json")
    assert code == 0, err
    figures = json.loads(out)
    assert len(out.strip().splitlines()) == 1 and "sets" in figures and "estimator" in figures
    seed = tmp_path / "seed"
    code, out, err = _cli("train", "stability", "--data", str(data), "--out", str(seed), "--stride", "1",
                          "--max-components", "2", "--no-tactile-residual", "--json")
    assert code == 0, err
    meta = json.loads((tmp_path / "seed.json").read_text())["meta"]["features"]
    assert meta["tactile_residual"] is False
    side = json.loads((tmp_path / "m.json").read_text())["meta"]
    assert side["features"]["tactile_residual"] is True
    assert side["config"]["reg_covar"] == [0.05] * 6 + [0.2] * 8 + [0.05] * 3


@pytest.mark.slow
def test_eval_adaptation_with_the_stiffness_controller_holds_more_than_without():
    code, out, err = _cli("eval", "adaptation", "--object", "cola-can", "--runs", "1", "--rate-gps", "20",
                          "--controller", "stiffness-only", "--no-progress", "--json")
    assert code == 0, err
    figures = json.loads(out)
    assert figures["controller"] == "stiffness-only" and figures["with"]["mode_counts"]["explore"] == 0
    assert figures["with"]["mean_g"] > 1.5 * figures["without"]["mean_g"]
