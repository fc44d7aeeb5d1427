"""Entry point of the ``graspchain`` command.

Each command module in :data:`COMMAND_MODULES` has ``register(top, groups)`` that adds its
sub-commands: ``top`` is the top-level sub-parser set, ``groups`` maps ``"train"``, ``"eval"``
and ``"bench"`` to their sub-parser sets. Handlers are ``args.func(args) -> int | None`` and
import heavy modules lazily, so ``graspchain --help`` stays fast.
"""

from __future__ import annotations

import argparse
import importlib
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
    "grasping.cli.bench",
)


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error message (exit code 2)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def build_parser() -> argparse.ArgumentParser:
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
    for module in COMMAND_MODULES:
        importlib.import_module(module).register(top, groups)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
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
    return int(code or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
