"""Deterministic, pickle-free npz bytes."""

import io
import zipfile

import numpy as np

from graspchain.npz import npz_bytes


def test_bytes_depend_only_on_the_arrays_and_their_order():
    arrays = {"a": np.arange(6).reshape(2, 3), "b": np.float64(0.5), "c": np.ones((3, 2))[:, ::-1]}
    data = npz_bytes(arrays)
    assert data == npz_bytes(dict(arrays))
    assert data != npz_bytes(dict(reversed(list(arrays.items()))))
    with zipfile.ZipFile(io.BytesIO(data)) as zf:
        assert [i.filename for i in zf.infolist()] == ["a.npy", "b.npy", "c.npy"]
        assert {i.date_time for i in zf.infolist()} == {(1980, 1, 1, 0, 0, 0)}


def test_loads_without_pickle():
    arrays = {"a": np.arange(6).reshape(2, 3), "b": np.float64(0.5), "i": np.ones((2, 3), dtype=np.int8)}
    with np.load(io.BytesIO(npz_bytes(arrays)), allow_pickle=False) as z:
        assert z["a"].tolist() == [[0, 1, 2], [3, 4, 5]] and float(z["b"]) == 0.5
        np.testing.assert_array_equal(z["i"], arrays["i"])
