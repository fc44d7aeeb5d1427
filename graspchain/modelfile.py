"""Pickle-free model files: arrays in ``.npz`` (or a torch ``state_dict``) plus a JSON sidecar.

``NAME.npz`` (or ``NAME.pt``) holds the numbers; ``NAME.json`` holds ``format``, ``kind``,
``format_version``, ``sha256`` of the array file, the graspchain version and free-form
metadata (config, seed, data hash, scores). Loading checks all of them (and that no array holds
NaN) and raises :class:`~graspchain.errors.ModelFileError` naming the file on any mismatch or
an unreadable file.
"""

from __future__ import annotations

import hashlib
import io
import os
from pathlib import Path
from typing import Any, Mapping

import numpy as np

import graspchain
from graspchain.errors import InputError, ModelFileError
from graspchain.io import atomic_write_bytes, atomic_write_json, read_json

FORMAT = "graspchain-model"


def sha256_bytes(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def sha256_file(path: str | Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _sidecar(path: Path) -> Path:
    return path.with_suffix(".json")


def _write_sidecar(path: Path, data: bytes, kind: str, version: int, meta: Mapping[str, Any]) -> None:
    atomic_write_json(
        _sidecar(path),
        {
            "format": FORMAT,
            "kind": kind,
            "format_version": version,
            "file": path.name,
            "sha256": sha256_bytes(data),
            "graspchain_version": graspchain.__version__,
            "meta": dict(meta),
        },
    )


def save_arrays(path: str | Path, arrays: Mapping[str, np.ndarray], *, kind: str, version: int,
                meta: Mapping[str, Any] | None = None) -> Path:
    """Save ``arrays`` to ``path`` (``.npz``) and the sidecar JSON next to it."""
    path = Path(path).with_suffix(".npz")
    buf = io.BytesIO()
    np.savez(buf, **{k: np.asarray(v) for k, v in arrays.items()})
    data = buf.getvalue()
    atomic_write_bytes(path, data)
    _write_sidecar(path, data, kind, version, meta or {})
    return path


def _check(path: Path, kind: str, version: int) -> tuple[dict, bytes]:
    side = _sidecar(path)
    for file, what in ((path, "model file"), (side, f"metadata file {side.name} next to the model")):
        try:
            if not os.path.isfile(file):
                raise ModelFileError(f"{what} not found", source=str(path))
            if not os.access(file, os.R_OK):
                raise ModelFileError(f"{what} is not readable (permission denied)", source=str(path))
        except OSError as exc:
            raise ModelFileError(f"cannot read {what} ({exc.strerror})", source=str(path)) from None
    try:
        meta = read_json(side, "model metadata")
    except InputError as exc:
        raise ModelFileError(exc.detail, source=exc.source) from None
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise ModelFileError(f"not a graspchain model metadata file (expected \"format\": \"{FORMAT}\")",
                             source=str(side))
    if meta.get("kind") != kind:
        raise ModelFileError(f"model kind is {meta.get('kind')!r}, expected {kind!r}", source=str(side))
    if meta.get("format_version") != version:
        raise ModelFileError(
            f"format_version is {meta.get('format_version')!r}, this graspchain reads version {version}",
            source=str(side))
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise ModelFileError(f"cannot read model file ({exc.strerror})", source=str(path)) from None
    if sha256_bytes(data) != meta.get("sha256"):
        raise ModelFileError("file content does not match the sha256 in its metadata (corrupt or edited)",
                             source=str(path))
    return meta, data


def load_arrays(path: str | Path, *, kind: str, version: int) -> tuple[dict[str, np.ndarray], dict]:
    """Load and check an ``.npz`` model; returns ``(arrays, sidecar)``; never unpickles."""
    path = Path(path).with_suffix(".npz")
    meta, data = _check(path, kind, version)
    try:
        with np.load(io.BytesIO(data), allow_pickle=False) as npz:
            arrays = {k: npz[k] for k in npz.files}
    except Exception as exc:
        raise ModelFileError(f"cannot read arrays ({exc.__class__.__name__})", source=str(path)) from None
    for key, arr in arrays.items():
        if arr.dtype.kind in "fc" and np.isnan(arr).any():
            raise ModelFileError(f"array '{key}' holds NaN (expected numbers)", source=str(path))
    return arrays, meta


def save_state_dict(path: str | Path, state_dict: Mapping[str, Any], *, kind: str, version: int,
                    meta: Mapping[str, Any] | None = None) -> Path:
    """Save a torch ``state_dict`` to ``path`` (``.pt``) plus the sidecar JSON."""
    import torch

    path = Path(path).with_suffix(".pt")
    buf = io.BytesIO()
    torch.save(dict(state_dict), buf)
    data = buf.getvalue()
    atomic_write_bytes(path, data)
    _write_sidecar(path, data, kind, version, meta or {})
    return path


def load_state_dict(path: str | Path, *, kind: str, version: int) -> tuple[dict, dict]:
    """Load and check a ``state_dict`` with ``weights_only=True``; returns ``(state_dict, sidecar)``."""
    import torch

    path = Path(path).with_suffix(".pt")
    meta, data = _check(path, kind, version)
    try:
        state = torch.load(io.BytesIO(data), map_location="cpu", weights_only=True)
    except Exception as exc:
        raise ModelFileError(f"cannot read weights ({exc.__class__.__name__})", source=str(path)) from None
    return state, meta
