"""The perceived objects: validated where they are made, ``to_json`` the infer contract (keys,
key order and values), a round trip through JSON gives the same object."""

import dataclasses
import json
import math

import pytest

from graspchain.errors import FieldError
from perception.observations import Bottle, Other, Sheet

# entries of `graspchain infer` on the demo scene (seed 4), as the pipeline reported them
BOTTLE_JSON = ('{"id": 1, "class": "bottle", "score": 0.904, "position_m": [0.14078, -0.005674, 5e-06], '
               '"axis": [-3e-05, 4.9e-05, 1.0], "height_m": 0.205437, "max_radius_m": 0.031088, '
               '"grasp_radius_m": 0.0309, "grasp_height_m": 0.08577, '
               '"radius_profile_m": [[0.01, 0.030864], [0.015, 0.03107], [0.155, 0.030017], [0.2, 0.013465]]}')
SHEET_JSON = ('{"id": 0, "class": "sheet", "score": 1.0, "center_m": [-0.043301, -0.367564, 0.005975], '
              '"yaw_rad": 0.031831, "size_m": [0.085019, 0.055174, 0.011917], "thickness_is_upper_bound": false}')
OTHER_JSON = '{"id": 2, "class": "other", "position_m": [0.12, 0.02, -1e-06]}'
KINDS = {"bottle": Bottle, "sheet": Sheet, "other": Other}


def _from_json(text: str):
    data = json.loads(text)
    return KINDS[data.pop("class")](**data)


@pytest.mark.parametrize("text", [BOTTLE_JSON, SHEET_JSON, OTHER_JSON])
def test_to_json_is_the_contract_byte_for_byte(text):
    obs = _from_json(text)
    assert json.dumps(obs.to_json()) == text  # same keys, key order and values
    assert _from_json(json.dumps(obs.to_json())) == obs
    with pytest.raises(dataclasses.FrozenInstanceError):
        obs.id = 5


def test_fields_are_tuples_of_floats():
    b = _from_json(BOTTLE_JSON)
    assert b.position_m == (0.14078, -0.005674, 5e-06) and b.radius_profile_m[0] == (0.01, 0.030864)
    assert isinstance(b.to_json()["position_m"], list) and isinstance(b.to_json()["radius_profile_m"][0], list)
    assert dataclasses.replace(b, id=3).to_json()["id"] == 3


@pytest.mark.parametrize("field, value", [
    ("grasp_radius_m", 0.0), ("grasp_radius_m", -0.03), ("grasp_radius_m", math.nan), ("height_m", math.inf),
    ("grasp_height_m", 0.0), ("max_radius_m", "0.03"), ("score", 1.2), ("id", -1), ("id", True),
    ("position_m", [0.0, 0.0]), ("position_m", [0.0, math.nan, 0.0]), ("axis", [0.0, 0.0, 2.0]),
    ("radius_profile_m", [[0.01]]), ("radius_profile_m", [[0.01, math.inf]]), ("radius_profile_m", None)])
def test_bottle_refuses_degenerate_geometry(field, value):
    b = _from_json(BOTTLE_JSON)
    with pytest.raises(FieldError, match=field):
        dataclasses.replace(b, **{field: value})


@pytest.mark.parametrize("field, value", [
    ("size_m", [0.05, 0.09, 0.001]), ("size_m", [0.09, 0.0, 0.001]), ("size_m", [0.09, 0.05, -0.001]),
    ("yaw_rad", 2.0), ("yaw_rad", math.nan), ("center_m", [0.0, 0.0, math.inf]), ("score", -0.1),
    ("thickness_is_upper_bound", 1)])
def test_sheet_refuses_degenerate_geometry(field, value):
    s = _from_json(SHEET_JSON)
    with pytest.raises(FieldError, match=field):
        dataclasses.replace(s, **{field: value})


def test_other_refuses_a_non_finite_position():
    with pytest.raises(FieldError, match="position_m"):
        Other(id=0, position_m=(0.0, math.nan, 0.0))
