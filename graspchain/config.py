"""Frozen-dataclass configs loaded from TOML/JSON mappings with one-line, field-naming errors.

A config class is a ``@dataclass(frozen=True)`` whose ``__post_init__`` validates values with
:func:`require`. :func:`from_mapping` converts a parsed TOML/JSON mapping into such a class,
checking types field by field (nested dataclasses, tuples, lists of dataclasses, ``Literal``,
``Optional``) and rejecting unknown keys and non-finite numbers (``inf``, ``nan``, and values
beyond ``±1e300``: no physical field reaches them), and re-raises every problem as a
:class:`~graspchain.errors.FieldError` naming the file and the dotted field path.
"""

from __future__ import annotations

import dataclasses
import sys
import types
import typing
from pathlib import Path
from typing import Any, Literal, Mapping, TypeVar, Union

from graspchain.errors import MISSING, FieldError, InputError

T = TypeVar("T")


def require(condition: bool, field: str, expected: str, got: object) -> None:
    """Raise :class:`FieldError` unless ``condition`` holds (use in ``__post_init__``)."""
    if not condition:
        raise FieldError(field, expected, got)


def _describe(tp: Any) -> str:
    origin = typing.get_origin(tp)
    if tp is bool:
        return "true or false"
    if tp is int:
        return "an integer"
    if tp is float:
        return "a number"
    if tp is str:
        return "a string"
    if dataclasses.is_dataclass(tp):
        return "a table"
    if origin is Literal:
        return "one of " + ", ".join(repr(a) for a in typing.get_args(tp))
    if origin in (Union, types.UnionType):
        return " or ".join(_describe(a) for a in typing.get_args(tp) if a is not type(None))
    if origin in (tuple, list):
        args = typing.get_args(tp)
        if origin is tuple and args and args[-1] is not Ellipsis:
            return f"a list of {len(args)} values ({', '.join(_describe(a) for a in args)})"
        return f"a list of {_describe(args[0])} values" if args else "a list"
    return getattr(tp, "__name__", str(tp))


def _convert(tp: Any, value: Any, path: str) -> Any:
    origin = typing.get_origin(tp)
    if tp is Any:
        return value
    if origin in (Union, types.UnionType):
        args = typing.get_args(tp)
        if value is None and type(None) in args:
            return None
        errors = []
        for arg in args:
            if arg is type(None):
                continue
            try:
                return _convert(arg, value, path)
            except FieldError as exc:
                errors.append(exc)
        raise FieldError(path, _describe(tp), value)
    if origin is Literal:
        if value not in typing.get_args(tp) or isinstance(value, bool) != any(
            isinstance(a, bool) for a in typing.get_args(tp) if a == value
        ):
            raise FieldError(path, _describe(tp), value)
        return value
    if dataclasses.is_dataclass(tp):
        if not isinstance(value, Mapping):
            raise FieldError(path, "a table", value)
        return _build(tp, value, path + ".")
    if origin in (tuple, list):
        if not isinstance(value, (list, tuple)):
            raise FieldError(path, _describe(tp), value)
        args = typing.get_args(tp)
        if origin is tuple and args and args[-1] is not Ellipsis:
            if len(value) != len(args):
                raise FieldError(path, _describe(tp), value)
            return tuple(_convert(a, v, f"{path}[{i}]") for i, (a, v) in enumerate(zip(args, value)))
        item = args[0] if args else Any
        return tuple(_convert(item, v, f"{path}[{i}]") for i, v in enumerate(value))
    if tp is bool:
        if not isinstance(value, bool):
            raise FieldError(path, "true or false", value)
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise FieldError(path, "an integer", value)
        return value
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not abs(value) < 1e300:
            raise FieldError(path, "a finite number", value)
        return float(value)
    if tp is str:
        if not isinstance(value, str):
            raise FieldError(path, "a string", value)
        return value
    raise TypeError(f"unsupported config type {tp!r} at {path}")  # programming error


def _build(cls: type[T], data: Mapping, prefix: str) -> T:
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    unknown = sorted(set(data) - set(fields))
    if unknown:
        raise FieldError(prefix + unknown[0], "one of the known fields " + ", ".join(sorted(fields)), "an unknown field")
    kwargs = {}
    for name, field in fields.items():
        path = prefix + name
        if name not in data:
            if field.default is dataclasses.MISSING and field.default_factory is dataclasses.MISSING:
                raise FieldError(path, _describe(hints[name]), MISSING)
            continue
        kwargs[name] = _convert(hints[name], data[name], path)
    try:
        return cls(**kwargs)
    except FieldError as exc:
        if exc.field.startswith(prefix):
            raise
        raise FieldError(prefix + exc.field, exc.expected, exc.got) from None


def from_mapping(cls: type[T], data: Mapping, *, source: str | None = None) -> T:
    """Build config class ``cls`` from a mapping; raise :class:`FieldError` naming ``source``."""
    try:
        if not isinstance(data, Mapping):
            raise FieldError("(top level)", "a table", data)
        return _build(cls, data, "")
    except FieldError as exc:
        if source:
            raise FieldError(exc.field, exc.expected, exc.got, source=source) from None
        raise


def read_toml(path: str | Path) -> dict:
    """Parse a TOML file; raise :class:`InputError` naming the file on any problem."""
    if sys.version_info >= (3, 11):  # imported here: commands that read no TOML (infer) skip it
        import tomllib
    else:  # pragma: no cover
        import tomli as tomllib

    path = Path(path)
    if not path.is_file():
        raise InputError("file not found (expected a TOML job spec)", source=str(path))
    try:
        with path.open("rb") as fh:
            return tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"not valid TOML ({exc})", source=str(path)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read file ({exc.__class__.__name__})", source=str(path)) from None


def load_toml(cls: type[T], path: str | Path) -> T:
    """Read a TOML file into config class ``cls``."""
    return from_mapping(cls, read_toml(path), source=str(path))


def to_mapping(obj: Any) -> Any:
    """A config as plain JSON-able data (tuples become lists)."""
    if dataclasses.is_dataclass(obj):
        return {f.name: to_mapping(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, (list, tuple)):
        return [to_mapping(v) for v in obj]
    if isinstance(obj, dict):
        return {k: to_mapping(v) for k, v in obj.items()}
    return obj


def _toml_value(value: Any, path: str) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not abs(value) < 1e300:
            raise ValueError(f"{path}: a non-finite number has no TOML config form")  # programming error
        return repr(value)  # the shortest text that parses back to the same float
    if isinstance(value, str):
        import json

        return json.dumps(value, ensure_ascii=False).replace("\x7f", "\\u007f")  # a TOML basic string
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v, f"{path}[{i}]") for i, v in enumerate(value)) + "]"
    raise TypeError(f"{path}: no TOML form for {type(value).__name__}")  # programming error


def dumps_toml(data: Mapping, _table: str = "") -> str:
    """TOML text of a mapping of booleans, integers, finite floats, strings, lists and nested
    mappings (as tables; ``None`` values are left out) that :func:`read_toml` parses back to
    equal values: floats exactly, keys in the mapping's order."""
    lines, tables = [], []
    for key, value in data.items():
        if value is None:
            continue
        if isinstance(value, Mapping):
            tables.append((key, value))
        else:
            lines.append(f"{key} = {_toml_value(value, _table + key)}")
    text = "\n".join(lines) + ("\n" if lines else "")
    for key, value in tables:
        name = f"{_table}{key}"
        text += f"\n[{name}]\n" + dumps_toml(value, name + ".")
    return text
