"""Helpers shared by the command modules: JSON output, progress bars, dataclass-built options, log locks."""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import json
import math
import sys
import typing
from pathlib import Path
from typing import Any, Iterator

from graspchain.config import from_mapping
from graspchain.io import ensure_writable_dir, exclusive_lock


def emit_json(obj: Any) -> None:
    """Print one JSON object on one line of stdout (the ``--json`` contract)."""
    sys.stdout.write(json.dumps(obj, sort_keys=True, allow_nan=False) + "\n")
    sys.stdout.flush()


def add_json_flag(parser: argparse.ArgumentParser, help: str = "print one JSON object with the figures on stdout") -> None:
    """``--json``: the command prints exactly one JSON object on stdout (:func:`emit_json`)."""
    parser.add_argument("--json", action="store_true", help=help)


SEED_MAX = 2**32 - 1
"""Largest seed a command takes (numpy's generators take any non-negative integer; seeds are
offset by trial and position indices, so they stay well inside 64 bits)."""


def int_in(low: int, high: int, what: str = "an integer"):
    """An argparse ``type`` for an integer in ``[low, high]``: a bad value is argparse's one-line
    error naming the flag, the range and the value (exit code 2)."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {what} in [{low}, {high}], got {text!r}") from None
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"expected {what} in [{low}, {high}], got {value}")
        return value

    parse.__name__ = what  # argparse names the type in its own messages
    return parse


def float_in(low: float, high: float, what: str = "a number", low_open: bool = False):
    """An argparse ``type`` for a finite float in ``[low, high]`` (``(low, high]`` with
    ``low_open``); ``nan``, ``inf`` and values outside are one-line errors (exit code 2)."""
    bracket = "(" if low_open else "["

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        inside = math.isfinite(value) and (low < value if low_open else low <= value) and value <= high
        if not inside:
            raise argparse.ArgumentTypeError(f"expected {what} in {bracket}{low:g}, {high:g}], got {text!r}")
        return value

    parse.__name__ = what
    return parse


def object_name(names, what: str = "an object"):
    """An argparse ``type`` for an object: one of ``names`` or an existing object file (``.toml``,
    :mod:`sim.objects.files`; its fields are checked where it is loaded). Anything else is
    argparse's one-line error listing the names (exit code 2)."""
    def parse(text: str) -> str:
        if text in names or (text.endswith(".toml") and Path(text).is_file()):
            return text
        raise argparse.ArgumentTypeError(f"expected {what}: one of {', '.join(names)} or an object file "
                                         f"(.toml), got {text!r}")

    parse.__name__ = what
    return parse


POPULATION_TASKS = ("pour", "reactive", "stability", "sheet")
"""The tasks with a population (``sim.objects.populations.TASK_MODULES``; not imported, so ``--help`` stays light)."""


def add_population_options(parser: argparse.ArgumentParser, splits=("train", "val", "test")) -> None:
    """``--task``, ``--split``, ``--n`` and ``--start``: the first N members of a population split."""
    parser.add_argument("--task", required=True, choices=POPULATION_TASKS, help="the task whose population to draw")
    parser.add_argument("--split", required=True, choices=splits, help="the population split")
    parser.add_argument("--n", required=True, type=int_in(1, 10_000, "a number of objects"), help="number of objects")
    parser.add_argument("--start", type=int_in(0, 10**9, "an index"), default=0,
                        help="first population index considered (default 0)")


def add_progress_flag(parser: argparse.ArgumentParser) -> None:
    """``--no-progress``: the command draws no progress bar (:func:`progress_bar`) on stderr."""
    parser.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")


PROGRESS_DELAY_S = 0.5
"""A bar is first drawn at a step after this long: a command that stops on bad input at once
leaves its one error line alone on stderr."""


def progress_bar(args: argparse.Namespace, total: int | None, desc: str, unit: str = "it", initial: int = 0):
    """A tqdm bar over ``total`` steps on stderr (stdout keeps the ``--json`` object alone),
    drawn from the first step after :data:`PROGRESS_DELAY_S` on (so call ``set_postfix_str``
    with ``refresh=False`` before that); a no-op bar under ``--no-progress``
    (:func:`add_progress_flag`) or with ``TQDM_DISABLE=1`` in the environment. Close it (or use
    it as a context manager) when done; closing clears it."""
    from tqdm import tqdm

    off = {"disable": True} if args.no_progress else {}  # unset otherwise: tqdm reads TQDM_DISABLE then
    return tqdm(total=total, initial=initial, desc=desc, unit=unit, file=sys.stderr, leave=False,
                dynamic_ncols=True, delay=PROGRESS_DELAY_S, **off)


def add_backend_options(parser: argparse.ArgumentParser, tasks: str = "trials") -> None:
    """``--workers``, ``--backend local|ray`` and ``--address`` (see :mod:`grasping.backends`)."""
    parser.add_argument("--workers", type=int_in(1, 1024, "a worker count"), default=1,
                        help=f"worker processes for the {tasks} (default 1)")
    parser.add_argument("--backend", choices=("local", "ray"), default="local",
                        help=f"run the {tasks} on local processes (default) or on Ray")
    parser.add_argument("--address", default=None, help="Ray cluster address (default: a local ray.init())")


def add_config_options(parser: argparse.ArgumentParser, cls: type, prefix: str = "") -> None:
    """Add ``--field-name`` options for the scalar fields of config dataclass ``cls``.

    Defaults stay ``None`` so that :func:`config_from_args` can tell given from omitted.
    """
    hints = typing.get_type_hints(cls)
    for field in dataclasses.fields(cls):
        tp = hints[field.name]
        if tp not in (int, float, str, bool):
            continue
        flag = "--" + prefix + field.name.replace("_", "-")
        default = field.default if field.default is not dataclasses.MISSING else None
        doc = f"(default {default})" if default is not None else ""
        if tp is bool:
            parser.add_argument(flag, dest=prefix + field.name, default=None,
                                action=argparse.BooleanOptionalAction, help=doc)
        else:
            parser.add_argument(flag, dest=prefix + field.name, type=tp, default=None, help=doc)


def config_from_args(cls: type, args: argparse.Namespace, prefix: str = "", base: dict | None = None):
    """Build config ``cls`` from ``base`` overridden by the options given on the command line."""
    data = dict(base or {})
    for field in dataclasses.fields(cls):
        value = getattr(args, prefix + field.name, None)
        if value is not None:
            data[field.name] = value
    return from_mapping(cls, data, source="command line")


@contextlib.contextmanager
def log_lock(log: str | Path) -> Iterator[None]:
    """Hold the exclusive lock of a resumable trial log (``LOG.lock`` next to it) for the block,
    so that two runs never append to (or ``--resume``) one log at once."""
    log = Path(log)
    ensure_writable_dir(log.parent)
    with exclusive_lock(log.with_name(log.name + ".lock"), log, "log (--log)"):
        yield
