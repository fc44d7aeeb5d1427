import dataclasses
from pathlib import Path

import numpy as np

from grasping.dataset import models
from grasping.dataset.spec import load_job
from sim import objects as objreg

ROOT = Path(__file__).resolve().parents[3]


def test_every_preset_has_a_fixed_id():
    assert sorted(models.PRESET_IDS) == sorted(objreg.PRESETS) and len(set(models.PRESET_IDS)) == len(models.PRESET_IDS)
    assert models.obj_id(objreg.get("bottle-a"), 5, 3) == 1 and models.obj_id(objreg.get("pocket-box"), 0, 0) == 25
    assert len(models.PRESET_IDS) < models.PROCEDURAL_BASE


def test_procedural_models_get_their_own_ids_and_meshes_in_mm():
    spec = load_job(ROOT / "datasets" / "tabletop-small.toml")
    found = models.dataset_models(spec)
    per_scene = [[models.obj_id(o.spec, i, k) for k, o in enumerate(models.item_scene(spec, i)[1].objects)]
                 for i in range(spec.scenes)]
    ids = [oid for scene in per_scene for oid in scene]
    assert len(ids) == len(set(ids)) == len(found) and sorted(found) == sorted(ids)  # one model, one id
    files = models.model_files(spec)
    assert set(files) == {f"models/obj_{oid:06d}.ply" for oid in ids} | {"models/models_info.json"}
    oid, spec_ = next(iter(found.items()))
    ply = files[f"models/obj_{oid:06d}.ply"]
    n = int(ply.split(b"element vertex ")[1].split(b"\n")[0])
    v = np.frombuffer(ply.split(b"end_header\n")[1][: 12 * n], "<f4").reshape(n, 3)
    np.testing.assert_allclose(v, spec_.mesh()[0] * 1000, rtol=1e-6, atol=1e-3)
    assert models.model_files(spec) == files  # from the spec alone


def test_a_preset_keeps_its_id_across_scenes():
    spec = load_job(ROOT / "datasets" / "tabletop-small.toml")
    groups = (dataclasses.replace(spec.scene.objects[0], name="bottle-c", count=(1, 1)),)
    spec = dataclasses.replace(spec, scene=dataclasses.replace(spec.scene, objects=groups, min_objects=1))
    assert list(models.dataset_models(spec)) == [models.PRESET_IDS.index("bottle-c") + 1]
