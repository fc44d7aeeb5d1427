from pathlib import Path

import pytest

from graspchain.errors import FieldError, InputError
from grasping.dataset.spec import TabletopJob, load_job

ROOT = Path(__file__).resolve().parents[3]


@pytest.mark.parametrize("name", ["tabletop-small.toml", "tabletop.toml"])
def test_shipped_specs_load(name):
    spec = load_job(ROOT / "datasets" / name)
    assert isinstance(spec, TabletopJob) and spec.scenes in (4, 1000)


def test_perception_specs_light():
    """The benchmark's three light conditions: the old light, shadows always, a low sun."""
    none, shadows, low = (load_job(ROOT / "datasets" / f"perception-bench{s}.toml") for s in ("", "-shadows", "-lowsun"))
    assert none.light.legacy and not shadows.light.legacy and shadows.light.shadow_probability == 1.0
    assert low.light.elevation_deg == (15.0, 30.0) and low.light.shadow_probability == 1.0
    assert len({none.seed, shadows.seed, low.seed, load_job(ROOT / "datasets" / "perception-dev.toml").seed}) == 4


@pytest.mark.parametrize("text, field", [
    ('name = "x"\nscenes = 3\n', "kind"),
    ('kind = "tabletop"\nscenes = 3\n', "name"),
    ('kind = "tabletop"\nname = "x"\nscenes = "3"\n', "scenes"),
    ('kind = "tabletop"\nname = "x"\nscenes = 0\n', "scenes"),
    ('kind = "tabletop"\nname = "x"\nscenes = 3\n[camera]\npresets = ["kinect"]\n', "camera.presets"),
    ('kind = "tabletop"\nname = "x"\nscenes = 3\n[camera]\ndistance_m = [1.0]\n', "camera.distance_m"),
    ('kind = "tabletop"\nname = "x"\nscenes = 3\n[scene]\nobjects = [{name = "bottle-z"}]\n', "scene.objects[0].name"),
    ('kind = "tabletop"\nname = "x"\nscenes = 3\nscenez = 1\n', "scenez"),
    ('kind = "tabletop"\nname = "x"\nscenes = 3\n[camera]\nazimuth_deg = [-inf, inf]\n', "camera.azimuth_deg[0]"),
    ('kind = "tabletop"\nname = "x"\nscenes = 3\n[camera]\nazimuth_deg = [-1e299, 1e299]\n', "camera.azimuth_deg"),
    ('kind = "tabletop"\nname = "x"\nscenes = 3\n[camera]\nroll_deg = [0, 720]\n', "camera.roll_deg"),
    ('kind = "tabletop"\nname = "x"\nscenes = 3\n[scene]\nsettle_s = nan\n', "scene.settle_s"),
    ('kind = "tabletop"\nname = "x"\nscenes = 3\n[light]\nelevation_deg = [0, 30]\n', "light.elevation_deg"),
    ('kind = "tabletop"\nname = "x"\nscenes = 3\n[light]\nshadow_probability = 2\n', "light.shadow_probability"),
    ('kind = "tabletop"\nname = "x"\nscenes = 3\n[light]\nsun = 1\n', "light.sun"),
])
def test_bad_fields_are_named(tmp_path, text, field):
    path = tmp_path / "job.toml"
    path.write_text(text)
    with pytest.raises(FieldError) as info:
        load_job(path)
    assert info.value.field == field and str(path) in str(info.value)


def test_missing_file_and_bad_toml(tmp_path):
    with pytest.raises(InputError, match="not found"):
        load_job(tmp_path / "none.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("kind = \n")
    with pytest.raises(InputError, match="TOML"):
        load_job(bad)
