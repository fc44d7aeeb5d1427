import json
from dataclasses import asdict

import numpy as np
import pytest

from graspchain.errors import InputError
from grasping.stability.data import Trial, frames, load_trials, split_trials
from sim.tactile import BioTacConfig


def _trial(obj, w, labels, contacts=None, positive=True):
    n = len(labels)
    arrays = {"K": np.full((n, 3), float(w)), "L": np.zeros((n, 3)), "S": np.zeros((n, 57)),
              "label": np.asarray(labels, dtype=np.int8),
              "n_contacts": np.asarray(contacts if contacts is not None else [3] * n, dtype=np.int8)}
    return Trial({"object": obj, "weight_index": w, "positive": positive}, arrays)


def test_split_holds_out_one_weight_of_each_training_object_and_the_whole_cup():
    trials = [_trial(o, w, [1]) for o in ("cola-can", "food-box", "box", "cup") for w in range(5)]
    parts = split_trials(trials, seed=3)
    assert len(parts["unseen"]) == 5 and all(t.object == "cup" for t in parts["unseen"])
    assert len(parts["heldout"]) == 3 and len(parts["train"]) == 12
    for t in parts["heldout"]:
        assert parts["heldout_weights"][t.object] == t.weight_index
    assert split_trials(trials, seed=3)["heldout_weights"] == parts["heldout_weights"]


def test_frames_pick_labels_and_skip_transients_and_lost_contact():
    t = _trial("box", 1, [1, 1, 0, 2, 0, 1], contacts=[3, 3, 3, 3, 1, 3])
    K, L, S = frames([t], "stable")
    assert K.shape == (3, 3) and S.shape == (3, 57)
    K, _, _ = frames([t], "unstable")
    assert K.shape == (1, 3)  # the label-0 sample with one contact left is no grasp any more
    assert frames([t], "stable", stride=2)[0].shape[0] == 2
    negative = _trial("box", 1, [1, 1, 0], positive=False)
    assert frames([t, negative], "positive")[0].shape[0] == 3  # only the positive trial's stable samples
    assert frames([t, negative], "stable")[0].shape[0] == 5
    assert frames([t, negative], "unstable")[0].shape[0] == 2
    with pytest.raises(InputError):
        frames([t], "both")


def test_load_refuses_a_folder_that_is_not_a_tactile_dataset(tmp_path):
    with pytest.raises(InputError, match="not a tactile dataset"):
        load_trials(tmp_path)


def _dataset(root, sensor):
    folder = root / "trials" / "000000"
    folder.mkdir(parents=True)
    (root / "job.json").write_text(json.dumps({"kind": "tactile", "spec": {}}))
    np.savez(folder / "trial.npz", label=np.ones(2, dtype=np.int8))
    meta = {"object": "box", "weight_index": 0, "positive": True}
    if sensor is not None:
        meta["sensor"] = sensor
    (folder / "trial.json").write_text(json.dumps(meta))
    return folder / "trial.json"


def test_load_refuses_readings_of_another_sensor_model(tmp_path):
    ok = asdict(BioTacConfig())
    _dataset(tmp_path / "ok", ok)
    assert load_trials(tmp_path / "ok")[0].meta["sensor"] == ok
    path = _dataset(tmp_path / "linear", {**ok, "compression_counts": 1e9})
    with pytest.raises(InputError, match="field 'sensor'.*compression_counts") as err:
        load_trials(tmp_path / "linear")
    assert str(path) in str(err.value)
    _dataset(tmp_path / "old", None)
    with pytest.raises(InputError, match="missing"):
        load_trials(tmp_path / "old")
