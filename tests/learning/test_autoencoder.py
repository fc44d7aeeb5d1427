"""Convolutional (IFEE) and dense (FEE) autoencoders: shapes, training, determinism, model files."""

import json

import numpy as np
import pytest
import torch

from graspchain.errors import InputError, ModelFileError
from learning.autoencoder import ConvAutoencoder, DenseAutoencoder

torch.set_num_threads(1)


def blobs(n, h, w, seed=0):
    """Grayscale images of one bright Gaussian blob at a random place (IR-like)."""
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:h, 0:w]
    out = np.empty((n, h, w), dtype=np.float32)
    for i in range(n):
        cy, cx = rng.uniform(0.2, 0.8) * h, rng.uniform(0.2, 0.8) * w
        out[i] = 0.1 + 0.8 * np.exp(-((yy - cy) ** 2 + (xx - cx) ** 2) / (2 * (0.15 * h) ** 2))
    return out


def test_default_shapes_forward_pass():
    imgs = blobs(2, 192, 256)
    ae = ConvAutoencoder(epochs=1, batch_size=2).fit(imgs)
    assert ae.encode(imgs).shape == (2, 50)
    rec = ae.reconstruct(imgs)
    assert rec.shape == (2, 192, 256) and rec.min() >= 0 and rec.max() <= 1
    assert ae.encode((imgs * 255).astype(np.uint8)).dtype == np.float64


def test_reconstruction_loss_drops_on_tiny_set():
    imgs = blobs(16, 24, 32)
    ae = ConvAutoencoder(24, 32, code_dim=8, channels=(4, 8, 8), epochs=30, batch_size=8, lr=3e-3, random_state=0)
    assert ae.fit(imgs) is ae
    assert ae.loss_history_[-1] < 0.5 * ae.loss_history_[0]
    assert ae.reconstruction_error(imgs) < ae.loss_history_[0]


def test_fit_is_deterministic():
    imgs = blobs(8, 16, 16, seed=1)
    a = ConvAutoencoder(16, 16, code_dim=4, channels=(4, 4), epochs=3, batch_size=4, random_state=7).fit(imgs)
    b = ConvAutoencoder(**a.get_params()).fit(imgs)
    assert a.loss_history_ == b.loss_history_
    np.testing.assert_array_equal(a.encode(imgs), b.encode(imgs))
    assert not torch.are_deterministic_algorithms_enabled()  # global flag restored


def test_conv_input_checks():
    ae = ConvAutoencoder(16, 16, code_dim=4, channels=(4, 4), epochs=1)
    with pytest.raises(InputError, match="fit"):
        ae.encode(np.zeros((1, 16, 16)))
    with pytest.raises(InputError, match=r"\(n, 16, 16\)"):
        ae.fit(np.zeros((2, 16, 12)))
    with pytest.raises(InputError, match=r"\[0, 1\]"):
        ae.fit(np.full((2, 16, 16), 3.0))
    with pytest.raises(InputError, match="divisible"):
        ConvAutoencoder(20, 16, channels=(4, 4, 4), epochs=1).fit(np.zeros((1, 20, 16)))
    for bad in ({"epochs": 0}, {"batch_size": 2.5}, {"lr": -1.0}, {"random_state": None}):
        with pytest.raises(InputError, match=next(iter(bad))):
            ae.set_params(**bad).fit(np.zeros((2, 16, 16)))
        ae.set_params(epochs=1, batch_size=32, lr=1e-3, random_state=0)


def test_conv_save_load_round_trip(tmp_path):
    imgs = blobs(4, 16, 16, seed=2)
    ae = ConvAutoencoder(16, 16, code_dim=4, channels=(4, 4), epochs=2, batch_size=2).fit(imgs)
    path = ae.save(tmp_path / "ifee", meta={"note": "test"})
    assert path.suffix == ".pt"
    side = json.loads((tmp_path / "ifee.json").read_text())
    assert side["meta"]["arch"] == {"height": 16, "width": 16, "code_dim": 4, "channels": [4, 4]}
    loaded = ConvAutoencoder.load(tmp_path / "ifee")
    np.testing.assert_array_equal(loaded.encode(imgs), ae.encode(imgs))
    np.testing.assert_array_equal(loaded.reconstruct(imgs), ae.reconstruct(imgs))
    # an architecture in the sidecar that does not fit the weights is refused by name
    side["meta"]["arch"]["code_dim"] = 5
    (tmp_path / "ifee.json").write_text(json.dumps(side))
    with pytest.raises(ModelFileError, match="do not match"):
        ConvAutoencoder.load(tmp_path / "ifee")


def test_dense_autoencoder_fee_shapes_training_and_round_trip(tmp_path):
    rng = np.random.default_rng(3)
    latent = rng.normal(size=(64, 6))
    u_if = latent @ rng.normal(size=(6, 50)) * 3.0 + 10.0
    u_gm = np.eye(4)[rng.integers(0, 4, size=64)]
    X = np.hstack([u_if, u_gm])
    fee = DenseAutoencoder(54, 40, epochs=60, batch_size=16, lr=3e-3, random_state=0).fit(X)
    codes = fee.encode(X)
    assert codes.shape == (64, 40) and np.all(np.abs(codes) < 1)
    assert fee.reconstruct(X).shape == (64, 54)
    assert fee.loss_history_[-1] < 0.5 * fee.loss_history_[0]
    fee.save(tmp_path / "fee")
    loaded = DenseAutoencoder.load(tmp_path / "fee")
    assert loaded.arch() == {"input_dim": 54, "code_dim": 40, "hidden": [48]}
    np.testing.assert_array_equal(loaded.encode(X), codes)
    with pytest.raises(InputError, match="54 columns"):
        loaded.encode(np.zeros((2, 50)))
    with pytest.raises(ModelFileError, match="not found"):
        DenseAutoencoder.load(tmp_path / "missing")


def test_fit_calls_on_epoch_after_every_epoch_and_trains_the_same():
    imgs = blobs(8, 16, 16, seed=2)
    params = dict(height=16, width=16, code_dim=4, channels=(4, 4), epochs=3, batch_size=4, random_state=3)
    calls = []
    a = ConvAutoencoder(**params).fit(imgs, on_epoch=lambda epoch, loss: calls.append((epoch, loss)))
    b = ConvAutoencoder(**params).fit(imgs)
    assert calls == list(zip((1, 2, 3), a.loss_history_)) and a.loss_history_ == b.loss_history_
    np.testing.assert_array_equal(a.encode(imgs), b.encode(imgs))
