"""Entry point of the ``graspchain`` command.

Each command module in :data:`COMMAND_MODULES` has ``register(top, groups)`` that adds its
sub-commands: ``top`` is the top-level sub-parser set, ``groups`` maps ``"train"``, ``"eval"``
and ``"bench"`` to their sub-parser sets. Handlers are ``args.func(args) -> int | None`` and
import heavy modules lazily, so ``graspchain --help`` stays fast. A top-level command that one
module registers alone (:data:`OWN_COMMANDS`, e.g. ``infer``) builds the parser from that module
only: the process compiles and imports no other command module.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

from graspchain import __version__
from graspchain.errors import GraspchainError, InputError

COMMAND_MODULES = (
    "grasping.cli.objects",
    "grasping.cli.dataset",
    "grasping.cli.demo",
    "grasping.cli.report",
    "grasping.cli.infer",
    "grasping.cli.sheet",
    "grasping.cli.pour",
    "grasping.cli.stability",
    "grasping.cli.reactive",
    "grasping.cli.population",
    "grasping.cli.bench",
)


OWN_COMMANDS = {"objects": "grasping.cli.objects", "dataset": "grasping.cli.dataset", "demo": "grasping.cli.demo",
                "report": "grasping.cli.report", "infer": "grasping.cli.infer"}
"""Top-level commands registered by one module of :data:`COMMAND_MODULES` alone, and that module."""


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error message (exit code 2)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The ``graspchain`` parser; for a ``command`` of :data:`OWN_COMMANDS` only its module is
    registered (the other commands are not needed to parse its arguments)."""
    parser = _Parser(prog="graspchain", description="Vision-driven grasp learning in simulation.")
    parser.add_argument("--version", action="version", version=f"graspchain {__version__}")
    top = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    top.required = True
    groups = {}
    for name, help_text in (("train", "train a model"), ("eval", "evaluate a model or controller"),
                            ("bench", "run a benchmark")):
        group = top.add_parser(name, help=help_text)
        groups[name] = group.add_subparsers(dest="target", metavar="TARGET", parser_class=_Parser)
        groups[name].required = True
    for module in (OWN_COMMANDS[command],) if command in OWN_COMMANDS else COMMAND_MODULES:
        importlib.import_module(module).register(top, groups)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(argv[0] if argv else None)
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version, or a bad argument (one line on stderr, code 2)
        return int(exc.code or 0)
    try:
        code = args.func(args)
    except InputError as exc:
        print(f"graspchain: error: {exc}", file=sys.stderr)
        return 2
    except GraspchainError as exc:
        print(f"graspchain: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("graspchain: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # stdout closed early (``graspchain objects list | head``): no traceback
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # the exit flush must not fail again
        return 141  # 128 + SIGPIPE, as a shell reports a pipe's writer
    return int(code or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
