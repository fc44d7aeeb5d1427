"""Autoencoders of the seed: IFEE (image -> 50-d feature) and FEE ([u_if, u_gm] 54 -> 40).

* :class:`ConvAutoencoder` -- convolutional autoencoder for single-channel (infrared-like)
  images, default 192 rows x 256 columns (the seed's 256 x 192 back-camera image), code 50-d.
  Its encoder is the IFEE of eq. (2): ``u_if = IFEE(u_i)``.
* :class:`DenseAutoencoder` -- fully connected autoencoder on feature vectors; with
  ``input_dim=54, code_dim=40`` its encoder is the FEE of eq. (6): ``u_cf = FEE([u_if, u_gm])``.

Both train with mean-squared reconstruction error (Adam, mini-batches), deterministically on CPU
for a given ``random_state`` (torch and numpy seeded, ``torch.use_deterministic_algorithms``
switched on for the duration of ``fit``). Model files: ``NAME.pt`` (``state_dict``, loaded with
``weights_only=True``) + ``NAME.json`` whose ``meta.arch`` rebuilds the architecture.
"""

from __future__ import annotations

import contextlib
import numbers
from pathlib import Path
from typing import Any, Callable, Iterator, Sequence

import numpy as np
import torch
from torch import nn

from graspchain.errors import InputError, ModelFileError
from graspchain.modelfile import load_state_dict, save_state_dict
from learning.base import ParamsMixin
from learning.checks import as_matrix

CONV_KIND = "conv-autoencoder"
DENSE_KIND = "dense-autoencoder"
VERSION = 1
_EVAL_BATCH = 128


@contextlib.contextmanager
def _deterministic(seed: int) -> Iterator[np.random.Generator]:
    """Seed torch/numpy and turn on deterministic algorithms; restore the global flag after."""
    previous = torch.are_deterministic_algorithms_enabled()
    torch.use_deterministic_algorithms(True, warn_only=True)
    torch.manual_seed(int(seed))
    try:
        yield np.random.default_rng(int(seed))
    finally:
        torch.use_deterministic_algorithms(previous)


def _check_training_args(model) -> None:
    name = type(model).__name__
    for key in ("epochs", "batch_size"):
        v = getattr(model, key)
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
            raise InputError(f"{name}: {key} must be a positive integer, got {v!r}")
    if not isinstance(model.lr, numbers.Real) or not np.isfinite(model.lr) or model.lr <= 0:
        raise InputError(f"{name}: lr must be a positive number, got {model.lr!r}")
    if isinstance(model.random_state, bool) or not isinstance(model.random_state, (int, np.integer)):
        raise InputError(f"{name}: random_state must be an integer seed, got {model.random_state!r}")


def _train(net: nn.Module, data: torch.Tensor, epochs: int, batch_size: int, lr: float,
           rng: np.random.Generator, on_epoch: Callable[[int, float], None] | None = None) -> list[float]:
    """Adam on the MSE reconstruction loss; returns the mean training loss of every epoch and
    calls ``on_epoch(epochs_done, loss)`` after each (it changes nothing in the training)."""
    opt = torch.optim.Adam(net.parameters(), lr=float(lr))
    n = data.shape[0]
    history = []
    net.train()
    for _ in range(int(epochs)):
        order = torch.from_numpy(rng.permutation(n))
        total = 0.0
        for start in range(0, n, int(batch_size)):
            batch = data[order[start:start + int(batch_size)]]
            opt.zero_grad()
            loss = torch.mean((net(batch) - batch) ** 2)
            loss.backward()
            opt.step()
            total += float(loss.detach()) * batch.shape[0]
        history.append(total / n)
        if on_epoch is not None:
            on_epoch(len(history), history[-1])
    net.eval()
    return history


def _run_batched(fn, data: torch.Tensor) -> np.ndarray:
    with torch.no_grad():
        parts = [fn(data[s:s + _EVAL_BATCH]) for s in range(0, data.shape[0], _EVAL_BATCH)]
    return torch.cat(parts, dim=0).double().numpy()


class _Reshape(nn.Module):
    def __init__(self, *shape: int):
        super().__init__()
        self.shape = shape

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return x.reshape(x.shape[0], *self.shape)


class _ConvNet(nn.Module):
    def __init__(self, height: int, width: int, code_dim: int, channels: Sequence[int]):
        super().__init__()
        depth = len(channels)
        h, w = height >> depth, width >> depth
        enc: list[nn.Module] = []
        c_in = 1
        for c in channels:
            enc += [nn.Conv2d(c_in, c, 3, stride=2, padding=1), nn.ReLU()]
            c_in = c
        enc += [nn.Flatten(), nn.Linear(c_in * h * w, code_dim)]
        dec: list[nn.Module] = [nn.Linear(code_dim, c_in * h * w), nn.ReLU(), _Reshape(c_in, h, w)]
        outs = list(channels[-2::-1]) + [1]
        for i, c in enumerate(outs):
            dec.append(nn.ConvTranspose2d(c_in, c, 4, stride=2, padding=1))
            dec.append(nn.ReLU() if i < len(outs) - 1 else nn.Sigmoid())
            c_in = c
        self.encoder = nn.Sequential(*enc)
        self.decoder = nn.Sequential(*dec)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.decoder(self.encoder(x))


class ConvAutoencoder(ParamsMixin):
    """Convolutional autoencoder for (n, height, width) grayscale images -> (n, code_dim) codes.

    ``channels``: output channels of the stride-2 3x3 convolutions (each halves both sides), so
    ``height`` and ``width`` must be divisible by ``2 ** len(channels)``. The default
    (192 x 256, channels (4, 8, 16, 32, 32), code 50) has about 0.2 M parameters; one epoch costs
    about 10 ms per image on one CPU thread (3000 images x 20 epochs: about 10 min on one thread,
    less on several). Images: ``uint8`` (scaled by 1/255) or floats in [0, 1].
    The decoder mirrors the encoder (transposed convolutions) and ends in a sigmoid.
    Training: ``epochs`` passes of Adam (learning rate ``lr``) over shuffled mini-batches of
    ``batch_size`` images, seeded by ``random_state``.
    """

    def __init__(self, height: int = 192, width: int = 256, code_dim: int = 50,
                 channels: Sequence[int] = (4, 8, 16, 32, 32), epochs: int = 30, batch_size: int = 32,
                 lr: float = 1e-3, random_state: int = 0):
        self.height = height
        self.width = width
        self.code_dim = code_dim
        self.channels = channels
        self.epochs = epochs
        self.batch_size = batch_size
        self.lr = lr
        self.random_state = random_state

    def _validate(self) -> None:
        for name in ("height", "width", "code_dim"):
            v = getattr(self, name)
            if not isinstance(v, (int, np.integer)) or v < 1:
                raise InputError(f"ConvAutoencoder: {name} must be a positive integer, got {v!r}")
        if not len(self.channels) or not all(isinstance(c, (int, np.integer)) and c > 0 for c in self.channels):
            raise InputError(f"ConvAutoencoder: channels must be positive integers, got {self.channels!r}")
        step = 2 ** len(self.channels)
        if self.height % step or self.width % step:
            raise InputError(f"ConvAutoencoder: height and width must be divisible by 2**len(channels) = "
                             f"{step}, got {self.height} x {self.width}")

    def arch(self) -> dict[str, Any]:
        """Architecture hyperparameters (the JSON sidecar's ``meta.arch``)."""
        return {"height": int(self.height), "width": int(self.width), "code_dim": int(self.code_dim),
                "channels": [int(c) for c in self.channels]}

    def _images(self, images) -> torch.Tensor:
        arr = np.asarray(images)
        if arr.ndim != 3 or arr.shape[1:] != (self.height, self.width) or arr.shape[0] == 0:
            raise InputError(f"ConvAutoencoder: expected images of shape (n, {self.height}, {self.width}), "
                             f"got {arr.shape}")
        if arr.dtype == np.uint8:
            arr = arr.astype(np.float32) / 255.0
        else:
            arr = arr.astype(np.float32)
            if not np.all(np.isfinite(arr)) or arr.min() < 0.0 or arr.max() > 1.0:
                raise InputError("ConvAutoencoder: float images must hold finite values in [0, 1] "
                                 "(or pass uint8 images)")
        return torch.from_numpy(np.ascontiguousarray(arr[:, None]))

    def _check_fitted(self) -> nn.Module:
        net = getattr(self, "net_", None)
        if net is None:
            raise InputError("ConvAutoencoder: call fit() (or load()) first")
        return net

    def fit(self, images, on_epoch: Callable[[int, float], None] | None = None) -> "ConvAutoencoder":
        """Train on ``images`` (n, height, width); sets ``net_`` and ``loss_history_`` (MSE per epoch).
        ``on_epoch(epochs_done, loss)``, if given, is called after every epoch (e.g. a progress bar)."""
        self._validate()
        _check_training_args(self)
        data = self._images(images)
        with _deterministic(self.random_state) as rng:
            self.net_ = _ConvNet(self.height, self.width, self.code_dim, self.channels)
            self.loss_history_ = _train(self.net_, data, self.epochs, self.batch_size, self.lr, rng, on_epoch)
        return self

    def encode(self, images) -> np.ndarray:
        """IFEE, eq. (2): (n, height, width) images -> (n, code_dim) float64 codes."""
        net = self._check_fitted()
        return _run_batched(net.encoder, self._images(images))

    def reconstruct(self, images) -> np.ndarray:
        """(n, height, width) images -> (n, height, width) reconstructions in [0, 1] (float64)."""
        net = self._check_fitted()
        return _run_batched(net, self._images(images))[:, 0]

    def reconstruction_error(self, images) -> float:
        """Mean squared reconstruction error over all pixels (images scaled to [0, 1])."""
        target = self._images(images).double().numpy()[:, 0]
        return float(np.mean((self.reconstruct(images) - target) ** 2))

    def save(self, path: str | Path, meta: dict | None = None) -> Path:
        """Write ``path.pt`` + ``path.json`` (``meta.arch`` rebuilds the network)."""
        net = self._check_fitted()
        return save_state_dict(path, net.state_dict(), kind=CONV_KIND, version=VERSION,
                               meta={**(meta or {}), "arch": self.arch()})

    @classmethod
    def load(cls, path: str | Path) -> "ConvAutoencoder":
        state, side = load_state_dict(path, kind=CONV_KIND, version=VERSION)
        arch = _arch(side, ("height", "width", "code_dim", "channels"), path)
        try:
            model = cls(**arch)
            model._validate()
        except InputError as exc:
            raise ModelFileError(f"invalid architecture in metadata: {exc.detail}", source=str(path)) from None
        model.net_ = _ConvNet(model.height, model.width, model.code_dim, model.channels)
        _load_into(model.net_, state, path)
        return model


class _DenseNet(nn.Module):
    def __init__(self, input_dim: int, code_dim: int, hidden: Sequence[int]):
        super().__init__()
        sizes = [input_dim, *hidden]
        enc: list[nn.Module] = []
        for a, b in zip(sizes[:-1], sizes[1:]):
            enc += [nn.Linear(a, b), nn.Tanh()]
        enc += [nn.Linear(sizes[-1], code_dim), nn.Tanh()]
        dec: list[nn.Module] = []
        back = [code_dim, *hidden[::-1]]
        for a, b in zip(back[:-1], back[1:]):
            dec += [nn.Linear(a, b), nn.Tanh()]
        dec.append(nn.Linear(back[-1], input_dim))
        self.encoder = nn.Sequential(*enc)
        self.decoder = nn.Sequential(*dec)
        self.register_buffer("mean", torch.zeros(input_dim))
        self.register_buffer("scale", torch.ones(input_dim))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.decoder(self.encoder(x))


class DenseAutoencoder(ParamsMixin):
    """Fully connected autoencoder: (n, input_dim) vectors -> (n, code_dim) codes in (-1, 1).

    Inputs are standardised per column with the training mean and standard deviation (kept in
    the ``state_dict`` as buffers ``mean``/``scale``); the network reconstructs the standardised
    vector. Layers: ``input_dim -> hidden... -> code_dim`` (tanh after each, so codes lie in
    (-1, 1)) and the mirror image back. The FEE of the seed is ``DenseAutoencoder(54, 40)``.
    Training as :class:`ConvAutoencoder` (``epochs``, ``batch_size``, ``lr``, ``random_state``).
    """

    def __init__(self, input_dim: int = 54, code_dim: int = 40, hidden: Sequence[int] = (48,), epochs: int = 200,
                 batch_size: int = 64, lr: float = 1e-3, random_state: int = 0):
        self.input_dim = input_dim
        self.code_dim = code_dim
        self.hidden = hidden
        self.epochs = epochs
        self.batch_size = batch_size
        self.lr = lr
        self.random_state = random_state

    def _validate(self) -> None:
        for name in ("input_dim", "code_dim"):
            v = getattr(self, name)
            if not isinstance(v, (int, np.integer)) or v < 1:
                raise InputError(f"DenseAutoencoder: {name} must be a positive integer, got {v!r}")
        if not all(isinstance(h, (int, np.integer)) and h > 0 for h in self.hidden):
            raise InputError(f"DenseAutoencoder: hidden must be positive integers, got {self.hidden!r}")

    def arch(self) -> dict[str, Any]:
        return {"input_dim": int(self.input_dim), "code_dim": int(self.code_dim),
                "hidden": [int(h) for h in self.hidden]}

    def _vectors(self, X) -> np.ndarray:
        return as_matrix(X, "DenseAutoencoder X", self.input_dim)

    def _standardised(self, X) -> torch.Tensor:
        net = self._check_fitted()
        x = torch.from_numpy(self._vectors(X).astype(np.float32))
        return (x - net.mean) / net.scale

    def _check_fitted(self) -> nn.Module:
        net = getattr(self, "net_", None)
        if net is None:
            raise InputError("DenseAutoencoder: call fit() (or load()) first")
        return net

    def fit(self, X) -> "DenseAutoencoder":
        """Train on ``X`` (n, input_dim); sets ``net_`` and ``loss_history_`` (standardised MSE per epoch)."""
        self._validate()
        _check_training_args(self)
        arr = self._vectors(X)
        mean = arr.mean(axis=0)
        scale = arr.std(axis=0)
        scale[scale < 1e-8] = 1.0
        with _deterministic(self.random_state) as rng:
            self.net_ = _DenseNet(self.input_dim, self.code_dim, self.hidden)
            self.net_.mean.copy_(torch.from_numpy(mean.astype(np.float32)))
            self.net_.scale.copy_(torch.from_numpy(scale.astype(np.float32)))
            self.loss_history_ = _train(self.net_, self._standardised(arr), self.epochs, self.batch_size, self.lr,
                                        rng)
        return self

    def encode(self, X) -> np.ndarray:
        """FEE, eq. (6): (n, input_dim) -> (n, code_dim) float64 codes."""
        return _run_batched(self._check_fitted().encoder, self._standardised(X))

    def reconstruct(self, X) -> np.ndarray:
        """(n, input_dim) -> (n, input_dim) reconstructions in the original (unstandardised) units."""
        net = self._check_fitted()
        out = _run_batched(net, self._standardised(X))
        return out * net.scale.double().numpy() + net.mean.double().numpy()

    def save(self, path: str | Path, meta: dict | None = None) -> Path:
        net = self._check_fitted()
        return save_state_dict(path, net.state_dict(), kind=DENSE_KIND, version=VERSION,
                               meta={**(meta or {}), "arch": self.arch()})

    @classmethod
    def load(cls, path: str | Path) -> "DenseAutoencoder":
        state, side = load_state_dict(path, kind=DENSE_KIND, version=VERSION)
        arch = _arch(side, ("input_dim", "code_dim", "hidden"), path)
        try:
            model = cls(**arch)
            model._validate()
        except InputError as exc:
            raise ModelFileError(f"invalid architecture in metadata: {exc.detail}", source=str(path)) from None
        model.net_ = _DenseNet(model.input_dim, model.code_dim, model.hidden)
        _load_into(model.net_, state, path)
        return model


def _arch(side: dict, keys: Sequence[str], path) -> dict[str, Any]:
    arch = side.get("meta", {}).get("arch") if isinstance(side.get("meta"), dict) else None
    if not isinstance(arch, dict) or any(k not in arch for k in keys):
        raise ModelFileError(f"metadata lacks meta.arch with keys {list(keys)}", source=str(path))
    return {k: (tuple(arch[k]) if isinstance(arch[k], list) else arch[k]) for k in keys}


def _load_into(net: nn.Module, state: dict, path) -> None:
    try:
        net.load_state_dict(state, strict=True)
    except (RuntimeError, KeyError, TypeError) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else exc.__class__.__name__
        raise ModelFileError(f"weights do not match the architecture in the metadata ({first})",
                             source=str(path)) from None
    net.eval()
