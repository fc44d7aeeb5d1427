from dataclasses import dataclass

import pytest

from graspchain.config import from_mapping, load_toml, require, to_mapping
from graspchain.errors import FieldError


@dataclass(frozen=True)
class Inner:
    size: tuple[float, float] = (1.0, 2.0)
    label: str = "x"


@dataclass(frozen=True)
class Outer:
    count: int
    ratio: float = 0.5
    inner: Inner = Inner()
    groups: tuple[Inner, ...] = ()

    def __post_init__(self):
        require(self.count > 0, "count", "a positive integer", self.count)


def test_round_trip_and_int_to_float():
    cfg = from_mapping(Outer, {"count": 3, "ratio": 1, "inner": {"size": [3, 4]}, "groups": [{"label": "a"}]})
    assert cfg.ratio == 1.0 and isinstance(cfg.ratio, float)
    assert cfg.inner.size == (3.0, 4.0) and cfg.groups[0].label == "a"
    assert from_mapping(Outer, to_mapping(cfg)) == cfg


@pytest.mark.parametrize("data, field, text", [
    ({}, "count", "missing"),
    ({"count": "3"}, "count", "expected an integer"),
    ({"count": True}, "count", "expected an integer"),
    ({"count": 0}, "count", "positive"),
    ({"count": 1, "inner": {"size": [1]}}, "inner.size", "2 values"),
    ({"count": 1, "groups": [{"label": 5}]}, "groups[0].label", "a string"),
    ({"count": 1, "extra": 1}, "extra", "unknown"),
    ({"count": 1, "ratio": float("nan")}, "ratio", "a finite number, got nan"),
    ({"count": 1, "ratio": 1e300}, "ratio", "a finite number, got 1e+300"),
    ({"count": 1, "inner": {"size": [float("-inf"), float("inf")]}}, "inner.size[0]", "a finite number, got -inf"),
])
def test_errors_name_the_field(data, field, text):
    with pytest.raises(FieldError) as info:
        from_mapping(Outer, data, source="spec.toml")
    assert info.value.field == field
    assert str(info.value).startswith("spec.toml: field")
    assert text in str(info.value)


def test_load_toml_reports_syntax_errors(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("count = = 3\n")
    with pytest.raises(Exception) as info:
        load_toml(Outer, bad)
    assert str(bad) in str(info.value) and "TOML" in str(info.value)


def test_dumps_toml_parses_back_to_equal_values(tmp_path):
    from graspchain.config import dumps_toml, read_toml

    data = {"a": 0.1 + 0.2, "b": [1, 2.5e-07], "s": 'quote " ± \\ \x7f', "t": True, "n": None,
            "sub": {"x": 3, "deeper": {"y": "z"}}}
    path = tmp_path / "x.toml"
    path.write_text(dumps_toml(data), encoding="utf-8")
    assert read_toml(path) == {k: v for k, v in data.items() if v is not None}
