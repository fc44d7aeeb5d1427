"""Object files: every family round-trips through its TOML text to an equal spec and the same
physics; bad files are one :class:`FieldError` naming the file and the field."""

import dataclasses

import pytest

from graspchain.errors import FieldError, InputError
from sim.objects import get
from sim.objects.contents import get as get_filled
from sim.objects.files import load_object, to_toml
from sim.objects.squeezable import squeezable
from sim.world import World, WorldConfig

ONE_OF_EACH = {"bottle": lambda: get("bottle-a"), "box": lambda: get("food-box"), "frustum": lambda: get("cup"),
               "sheet": lambda: get("business-card"), "pocket-box": lambda: get("pocket-box"),
               "filled": lambda: get_filled("paper-cup"), "squeezable": lambda: squeezable("juice-box")}


def _settled(spec):
    """Mass, local inertia and the pose after 0.3 s resting on the table of the built body."""
    w = World(WorldConfig())
    try:
        if hasattr(spec, "spawn"):
            body = spec.spawn(w, [0.0, 0.0, 0.002]).body
        else:
            built = spec.build(w.bullet, [0.0, 0.0, 0.002])
            body = getattr(built, "body", built)
            if hasattr(built, "update"):
                w.add_step_hook(built.update)
        info = w.bullet.getDynamicsInfo(body, -1)
        w.run(0.3)
        pos, orn = w.bullet.getBasePositionAndOrientation(body)
        return info[0], info[2], pos, orn
    finally:
        w.close()


@pytest.mark.parametrize("family", sorted(ONE_OF_EACH))
def test_round_trip_gives_the_same_spec_and_physics(family, tmp_path):
    spec = ONE_OF_EACH[family]()
    path = tmp_path / f"{family}.toml"
    path.write_text(to_toml(spec))
    loaded = load_object(path)
    assert loaded == spec
    assert to_toml(loaded) == path.read_text()
    assert _settled(loaded) == _settled(spec)


def test_getters_take_files(tmp_path):
    (tmp_path / "cup.toml").write_text(to_toml(get("cup").replace(name="my-cup", mass=0.05)))
    assert get(str(tmp_path / "cup.toml")).name == "my-cup"
    (tmp_path / "b.toml").write_text(to_toml(get("bottle-b")))  # a rigid bottle: the default wall
    assert squeezable(str(tmp_path / "b.toml")) == squeezable("bottle-b")
    # a filled object whose container is another file, named relative to the filled one's folder
    (tmp_path / "f.toml").write_text(to_toml(dataclasses.replace(get_filled("paper-cup"), container="cup.toml")))
    assert get_filled(str(tmp_path / "f.toml")).shape.name == "my-cup"
    with pytest.raises(InputError, match="family"):
        get_filled(str(tmp_path / "cup.toml"))


def test_filled_object_with_its_container_inline(tmp_path):
    box = get("small-milk-box").replace(name="inline-box", size_m=(0.06, 0.08, 0.2))
    spec = dataclasses.replace(get_filled("small-milk-box"), name="inline", container=box)
    path = tmp_path / "inline.toml"
    path.write_text(to_toml(spec))
    assert "\n[container]\n" in path.read_text()  # a nested table: no second file
    loaded = load_object(path)
    assert loaded == spec and loaded.shape == box and loaded.grasp_width_m == 0.08
    assert _settled(loaded) == _settled(spec)
    path.write_text(path.read_text().replace("size_m = [0.06, 0.08, 0.2]", "size_m = [0.06, -0.08, 0.2]"))
    with pytest.raises(FieldError) as err:
        load_object(path)
    assert err.value.field == "container" and err.value.source == str(path)


@pytest.mark.parametrize("edit, field", [
    (lambda t: t + "colour = 1\n", "colour"),                                  # unknown field
    (lambda t: t.replace("mass = 0.01", 'mass = "light"'), "mass"),            # wrong type
    (lambda t: t.replace("top_radius_m = 0.038", "top_radius_m = -0.038"), "top_radius_m"),  # out of range
    (lambda t: t.replace('family = "frustum"\n', ""), "family"),               # missing family
    (lambda t: t.replace('family = "frustum"', 'family = "jar"'), "family"),    # unknown family
    (lambda t: t.replace("height_m = 0.1\n", ""), "height_m"),                  # missing field
])
def test_bad_file_names_file_and_field(edit, field, tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(edit(to_toml(get("cup"))))
    with pytest.raises(FieldError) as err:
        load_object(path)
    assert err.value.field == field and err.value.source == str(path)
    assert str(path) in str(err.value) and "\n" not in str(err.value)


def test_nested_field_is_named_by_its_path(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(to_toml(squeezable("bottle-a")).replace("fill_level = 0.8", "fill_level = 1.5"))
    with pytest.raises(FieldError, match=r"bottle\.fill_level"):
        load_object(path)
