"""Where the shipped files live: the trained models and the dataset job specs.

In the repository they are the folders ``trained/`` and ``datasets/``; the built wheel carries
them as package data of ``graspchain`` (``graspchain/trained/**``, ``graspchain/datasets/*.toml``:
pyproject maps the repository folders into the package). :data:`TRAINED_DIR` and
:data:`DATASETS_DIR` are the packaged folders, found with :mod:`importlib.resources`, where they
exist (an installed wheel) and the repository's folders next to the package otherwise (a
checkout on ``PYTHONPATH`` or an editable install). pip installs a wheel unpacked, so both are
plain directories that numpy and torch read from.

Every default model path is built from :data:`TRAINED_DIR`; commands take a flag to use another
file.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

_PACKAGE = Path(str(resources.files("graspchain")))


def _shipped(name: str) -> Path:
    packaged = _PACKAGE / name
    return packaged if packaged.is_dir() else _PACKAGE.parent / name


TRAINED_DIR = _shipped("trained")
DATASETS_DIR = _shipped("datasets")


def dataset_spec(spec: str) -> str:
    """The job spec file ``spec`` names: ``spec`` itself when it is a path that exists or has a
    folder or suffix, else the shipped spec of that name (``tabletop-small`` →
    ``DATASETS_DIR/tabletop-small.toml``) when there is one, else ``spec`` (its reader then
    reports the missing file)."""
    path = Path(spec)
    shipped = DATASETS_DIR / f"{spec}.toml"
    if path.exists() or path.name != spec or path.suffix or not shipped.is_file():
        return spec
    return str(shipped)
