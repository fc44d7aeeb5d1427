"""Sheet models: demonstrations to key-state samples, the infer block's input check."""

import numpy as np
import pytest

from graspchain.errors import InputError
from grasping.sheet.models import DemoRecord, SheetModels, grasp_block, read_demos
from learning.autoencoder import ConvAutoencoder
from learning.grnn import GRNN


def _record(motions, amounts):
    T = len(motions)
    return DemoRecord(meta={"success": True}, initial_image=np.zeros((192, 256), np.uint8), d_close_m=0.02,
                      frames=np.zeros((T, 8, 8), np.uint8), motions=np.array(motions), amounts_m=np.array(amounts))


def test_consecutive_commands_of_one_type_merge_into_one_key_state():
    # up 30 mm (3 frames), up 20 mm (2 frames), close 5 mm (2 frames) + the final frame
    rec = _record([1, 1, 1, 1, 1, 2, 2, 2], [0.03, 0.03, 0.03, 0.02, 0.02, 0.005, 0.005, 0.005])
    demo = rec.demonstration()
    assert demo.key_states.tolist() == [0, 5, 7]
    assert demo.amounts_m[0] == pytest.approx(0.05) and demo.amounts_m[5] == pytest.approx(0.005)


def test_read_demos_reports_an_empty_folder(tmp_path):
    with pytest.raises(InputError, match="no sheet demonstrations"):
        read_demos(tmp_path)


def test_grasp_block_checks_the_image_and_returns_the_distance():
    rng = np.random.default_rng(0)
    images = rng.integers(0, 255, (4, 32, 48), dtype=np.uint8)
    ae = ConvAutoencoder(height=32, width=48, code_dim=50, channels=(4, 8), epochs=1, batch_size=4).fit(images)
    grnn = GRNN(1.0).fit(ae.encode(images), np.array([0.01, 0.02, 0.03, 0.02]))
    models = SheetModels(ifee=ae, grnn_initial=grnn, generator=None, baseline=None)
    block = grasp_block(images[0], models)
    assert block["model"] == "ae-grnn" and 0.0 <= block["close_distance_m"] <= 0.05
    assert block["features_dim"] == 50
    with pytest.raises(InputError, match="back image"):
        grasp_block(images[0, :16], models)


def test_the_shipped_models_load_from_any_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # the default folder is the shipped one, not ./trained/sheet
    models = SheetModels.load()
    block = grasp_block(np.zeros((192, 256), np.uint8), models)
    assert block["model"] == "ae-grnn" and 0.0 <= block["close_distance_m"] <= 0.05
