"""Command-line interface: a thin layer over the public API.

Each command lives in its own module of this package and exposes ``register(subparsers)``,
which adds its parser and sets ``run`` (a function ``args -> exit code``). Errors the user
can cause (:class:`~tdsuspension.errors.TdsuspensionError`, bad options) become one line on
stderr and exit code 2, never a traceback.
"""

from __future__ import annotations

import importlib
import sys

from .. import __version__
from ..errors import TdsuspensionError
from ._common import CliParser, UsageError, fail

__all__ = ["main", "build_parser", "COMMANDS"]

#: Command modules, in the order `--help` lists them.
COMMANDS = ("params", "frf", "stability", "simulate", "compare", "optimize", "reproduce")


def build_parser() -> CliParser:
    parser = CliParser(
        prog="tdsuspension",
        description="Time-delay active suspension design for the 3-DOF seat-body-wheel model.",
    )
    parser.add_argument("--version", action="version", version=f"tdsuspension {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        importlib.import_module(f"{__name__}.{name}").register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the CLI; return the exit code (0 success, 1 check failed, 2 bad input)."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        if getattr(args, "run", None) is None:
            parser.print_help(sys.stderr)
            return 2
        return int(args.run(args) or 0)
    except (TdsuspensionError, UsageError) as exc:
        return fail(str(exc))
    except KeyboardInterrupt:
        print("tdsuspension: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0
