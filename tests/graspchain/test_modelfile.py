import json
from pathlib import Path

import numpy as np
import pytest

from graspchain.errors import ModelFileError
from graspchain.modelfile import load_arrays, load_state_dict, save_arrays, save_state_dict


def test_arrays_round_trip(tmp_path):
    path = save_arrays(tmp_path / "m", {"w": np.arange(3.0), "k": np.eye(2)}, kind="toy", version=1,
                       meta={"seed": 4})
    arrays, side = load_arrays(path, kind="toy", version=1)
    np.testing.assert_array_equal(arrays["k"], np.eye(2))
    assert side["meta"]["seed"] == 4


def test_corrupt_wrong_kind_and_version(tmp_path):
    path = save_arrays(tmp_path / "m", {"w": np.arange(3.0)}, kind="toy", version=2)
    with pytest.raises(ModelFileError, match="kind"):
        load_arrays(path, kind="other", version=2)
    with pytest.raises(ModelFileError, match="format_version"):
        load_arrays(path, kind="toy", version=3)
    data = bytearray(path.read_bytes())
    data[-5] ^= 0xFF
    path.write_bytes(bytes(data))
    with pytest.raises(ModelFileError, match="sha256"):
        load_arrays(path, kind="toy", version=2)
    side = path.with_suffix(".json")
    side.write_text("{")
    with pytest.raises(ModelFileError):
        load_arrays(path, kind="toy", version=2)


def test_object_arrays_are_refused(tmp_path):
    path = save_arrays(tmp_path / "m", {"o": np.array([{"a": 1}], dtype=object)}, kind="toy", version=1)
    with pytest.raises(ModelFileError, match="cannot read arrays"):
        load_arrays(path, kind="toy", version=1)


def test_state_dict_round_trip(tmp_path):
    torch = pytest.importorskip("torch")
    net = torch.nn.Linear(3, 2)
    path = save_state_dict(tmp_path / "net", net.state_dict(), kind="net", version=1, meta={"d": 3})
    state, side = load_state_dict(path, kind="net", version=1)
    other = torch.nn.Linear(3, 2)
    other.load_state_dict(state)
    assert torch.equal(other.weight, net.weight)
    assert json.loads(path.with_suffix(".json").read_text())["kind"] == "net"


def test_unreadable_model_file_is_one_error(tmp_path, monkeypatch):
    path = save_arrays(tmp_path / "m", {"w": np.arange(3.0)}, kind="toy", version=1)
    real = Path.read_bytes

    def denied(self):
        if self == path:
            raise PermissionError(13, "Permission denied", str(self))
        return real(self)

    monkeypatch.setattr(Path, "read_bytes", denied)
    with pytest.raises(ModelFileError, match="cannot read model file") as info:
        load_arrays(path, kind="toy", version=1)
    assert str(path) in str(info.value)


def test_nan_arrays_are_refused(tmp_path):
    path = save_arrays(tmp_path / "m", {"w": np.array([1.0, np.nan])}, kind="toy", version=1)
    with pytest.raises(ModelFileError, match="'w' holds NaN"):
        load_arrays(path, kind="toy", version=1)
