import dataclasses
import json
from pathlib import Path

import cv2
import numpy as np

from grasping.dataset.spec import load_job
from grasping.dataset.tabletop import make_item

ROOT = Path(__file__).resolve().parents[3]


def test_item_labels_match_the_masks(world):
    spec = load_job(ROOT / "datasets/tabletop-small.toml")  # full masks by default
    files = make_item(spec, 1, world)
    labels = json.loads(files["scene_labels.json"])["0"]
    info = json.loads(files["scene_gt_info.json"])["0"]
    gt = json.loads(files["scene_gt.json"])["0"]
    assert len(labels["objects"]) == len(info) == len(gt) >= 1
    for k, (lab, inf) in enumerate(zip(labels["objects"], info)):
        mask = cv2.imdecode(np.frombuffer(files[f"mask_visib/000000_{k:06d}.png"], np.uint8), 0) > 0
        full = cv2.imdecode(np.frombuffer(files[f"mask/000000_{k:06d}.png"], np.uint8), 0) > 0
        assert mask.sum() == inf["px_count_visib"] and not (mask & ~full).any()
        assert inf["px_count_all"] >= full.sum() >= inf["px_count_visib"] and 0 <= inf["visib_fract"] <= 1
        assert lab["obj_id"] == gt[k]["obj_id"] == 1000 + 10 * 1 + k  # procedural: scene 1, object k
        assert lab["class"] in ("bottle", "sheet", "other")
    cam = json.loads(files["scene_camera.json"])["0"]
    # the model-to-camera translation is the world base position seen through the camera
    R, t = np.reshape(cam["cam_R_w2c"], (3, 3)), np.asarray(cam["cam_t_w2c"]) / 1000
    p = np.asarray(labels["objects"][0]["position_m"])
    np.testing.assert_allclose(np.asarray(gt[0]["cam_t_m2c"]) / 1000, R @ p + t, atol=1e-5)
    assert files == make_item(spec, 1, world)  # deterministic
    lean = make_item(dataclasses.replace(spec, full_masks=False), 1, world)
    assert not any(name.startswith("mask/") for name in lean)
    assert "visib_fract" not in json.loads(lean["scene_gt_info.json"])["0"][0]
