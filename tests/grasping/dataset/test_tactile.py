import json
from pathlib import Path

import numpy as np
import pytest

from graspchain.errors import FieldError
from grasping.dataset.runner import run_job
from grasping.dataset.spec import KINDS, load_job
from grasping.dataset.tactile import TactileJob, trial_plan

ROOT = Path(__file__).resolve().parents[3]
SMALL = ROOT / "datasets" / "tactile-small.toml"


def test_kind_is_registered_and_the_full_spec_follows_the_seed():
    assert KINDS["tactile"] == "grasping.dataset.tactile:TactileJob"
    full = load_job(ROOT / "datasets" / "tactile.toml")
    assert full.objects == ("cola-can", "food-box", "box", "cup")
    assert (full.trials_per_weight, full.duration_s, full.sample_hz, full.ramp_to, full.stiffness_noise) == \
        (5, 8.0, 100.0, 1.25, 0.10)
    assert full.items == 4 * 5 * (5 + full.negatives_per_weight)
    plans = [trial_plan(full, i) for i in range(full.items)]
    assert sum(p["positive"] for p in plans) == 100
    assert {p["negative_kind"] for p in plans if not p["positive"]} == {"low-stiffness", "overweight", "loading"}
    assert plans[0]["nominal_mass_kg"] == pytest.approx(0.016) and plans[-1]["object"] == "cup"


def test_bad_fields_name_the_file(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('kind = "tactile"\nname = "x"\nobjects = ["bottle-a"]\n')
    with pytest.raises(FieldError, match="bad.toml.*objects"):
        load_job(bad)
    bad.write_text('kind = "tactile"\nname = "x"\nobjects = ["no-such-object"]\n')
    with pytest.raises(FieldError, match="bad.toml: field 'objects': .*got 'no-such-object'"):
        load_job(bad)
    with pytest.raises(FieldError, match="weight_indices"):
        TactileJob(kind="tactile", name="x", weight_indices=(7,))


def test_tiny_job_is_deterministic_and_labelled_by_physics(tmp_path):
    spec = load_job(SMALL)
    first = run_job(spec, tmp_path / "a", progress=False)
    second = run_job(spec, tmp_path / "b", progress=False)
    assert first.made == 2 and first.content_sha256 == second.content_sha256
    pos = tmp_path / "a" / "trials" / "000000"
    neg = tmp_path / "a" / "trials" / "000001"
    meta = json.loads((pos / "trial.json").read_text())
    assert meta["positive"] and meta["initial_stiffness_npm"] == pytest.approx(1.15 * meta["k_min_npm"])
    with np.load(pos / "trial.npz", allow_pickle=False) as z:
        assert z["S"].shape == (50, 57) and z["K"].shape == (50, 3) and z["L"].shape == (50, 3)
        assert z["label"].mean() > 0.5 and not meta["lost"]
        assert z["K"][-1].mean() > z["K"][0].mean()  # the ramp
        # what the sensor was given is stored too: unit contact normals where a fingertip touches
        touching = z["normal_force"] > 0
        assert z["contact_normal"].shape == z["slip_velocity"].shape == (50, 3, 3) and touching.mean() > 0.9
        np.testing.assert_allclose(np.linalg.norm(z["contact_normal"][touching], axis=1), 1.0, atol=1e-9)
    meta_n = json.loads((neg / "trial.json").read_text())
    assert meta_n["negative_kind"] == "low-stiffness" and meta_n["lost"] and meta_n["stable_samples"] == 0
