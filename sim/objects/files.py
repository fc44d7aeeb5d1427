"""Object spec files: a TOML file with the fields of a preset and a ``family`` key.

``family`` picks the spec class (:data:`FILE_FAMILIES`): the rigid families of
:mod:`sim.objects.registry` (``bottle``, ``box``, ``frustum``, ``sheet``, ``pocket-box``), the
reactive task's ``filled`` objects (:class:`~sim.objects.contents.FilledSpec`, its ``contents`` a
table) and the pour task's ``squeezable`` bottles
(:class:`~sim.objects.squeezable.SqueezableBottle`, its ``bottle`` and ``wall`` tables). The
other keys are the class's fields, in the same units (SI) and with the same checks as the
presets; fields left out take the class's defaults. :func:`to_toml` writes every field, so
``load_object`` of its text gives an equal spec (floats exactly), and the same file always gives
the same object. A filled object's ``container`` names a rigid preset or a rigid object file
(a relative path is taken from the filled object's file's folder), or is a nested ``[container]``
table with the fields of a box, frustum or bottle (no ``family`` key: the fields tell which).

Example (``graspchain objects show cup --toml``)::

    family = "frustum"
    name = "cup"
    lateral_friction = 0.6
    ...
"""

from __future__ import annotations

from pathlib import Path

from graspchain.config import dumps_toml, from_mapping, read_toml, to_mapping
from graspchain.errors import MISSING, FieldError, InputError
from sim.objects.bottle import BottleSpec
from sim.objects.contents import FilledSpec
from sim.objects.primitives import BoxSpec, FrustumSpec, PocketBoxSpec, SheetSpec
from sim.objects.registry import PRESETS
from sim.objects.squeezable import SqueezableBottle

FILE_FAMILIES: dict[str, type] = {
    "bottle": BottleSpec, "box": BoxSpec, "frustum": FrustumSpec, "sheet": SheetSpec,
    "pocket-box": PocketBoxSpec, "filled": FilledSpec, "squeezable": SqueezableBottle,
}
RIGID = ("bottle", "box", "frustum", "sheet", "pocket-box")


def is_object_file(name: str) -> bool:
    """Whether ``name`` refers to an object file (it ends in ``.toml`` or is an existing file)."""
    return str(name).endswith(".toml") or Path(name).is_file()


def family_of(spec) -> str:
    """The ``family`` key a spec's file carries."""
    for family, cls in FILE_FAMILIES.items():
        if type(spec) is cls:
            return family
    raise TypeError(f"no object file family for {type(spec).__name__}")  # programming error


def load_object(path: str | Path, families: tuple[str, ...] = tuple(FILE_FAMILIES)):
    """The spec in object file ``path``; its ``family`` must be one of ``families``.

    Raises :class:`~graspchain.errors.InputError` (a :class:`FieldError` for a bad field) naming
    the file: unknown, missing or mistyped fields, values out of range, another family."""
    source = str(path)
    data = dict(read_toml(path))
    family = data.pop("family", MISSING)
    if not isinstance(family, str) or family not in FILE_FAMILIES:
        raise FieldError("family", "one of " + ", ".join(FILE_FAMILIES), family, source=source)
    if family not in families:
        raise FieldError("family", "one of " + ", ".join(families) + " here", family, source=source)
    container = data.get("container")
    if family == "filled" and isinstance(container, str) and container not in PRESETS and is_object_file(container):
        data["container"] = str(Path(path).parent / container)  # as the file names it (absolute stays)
    spec = from_mapping(FILE_FAMILIES[family], data, source=source)
    if family == "filled":
        try:
            spec.shape  # the container: fail here, naming this file, not in a trial
        except InputError as exc:
            raise InputError(f"field 'container': {exc}", source=source) from None
    return spec


def to_toml(spec) -> str:
    """Object file text of ``spec`` (every field; ``None`` fields left out, they are the default)."""
    return dumps_toml(fields_of(spec))


def fields_of(spec) -> dict:
    """``{"family": ..., field: value, ...}`` of ``spec`` as plain data (nested specs as dicts)."""
    return {"family": family_of(spec), **to_mapping(spec)}

