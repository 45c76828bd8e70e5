"""Options and helpers shared by the CLI commands."""

from __future__ import annotations

import argparse
import re
import sys

from .._json import dumps
from ..errors import ParameterError
from ..model import ACTUATORS, SENSORS, DelayedFeedback, VehicleModel
from ..parameters import VehicleParameters

__all__ = [
    "CliParser",
    "UsageError",
    "fail",
    "add_vehicle_options",
    "add_feedback_options",
    "add_output_options",
    "vehicle_from_args",
    "feedback_from_args",
    "model_from_args",
    "emit",
]


class UsageError(ParameterError):
    """A malformed command line (unknown option, missing value...)."""


#: What a negative number looks like on the command line: argparse's own matcher (Python
#: 3.11) misses exponents, so ``--g -3.3e4`` would be read as an unknown option.
NEGATIVE_NUMBER = re.compile(r"^-(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?$|^-(?:inf|infinity|nan)$",
                             re.IGNORECASE)


class CliParser(argparse.ArgumentParser):
    """ArgumentParser whose errors are exceptions (turned into one stderr line by main).

    Negative numbers in scientific notation (``-3.3e4``) are values, not options; the
    subparsers of ``add_subparsers`` are of this class too, so every command has it.
    """

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = NEGATIVE_NUMBER

    def error(self, message: str):  # noqa: D401 - argparse API
        raise UsageError(f"{message} (see '{self.prog} --help')")

    def parse_args(self, args=None, namespace=None):
        # argparse reports leftovers from the top-level parser; point to the command's help
        namespace, extras = self.parse_known_args(args, namespace)
        if extras:
            command = getattr(namespace, "command", None)
            prog = f"{self.prog} {command}" if command else self.prog
            raise UsageError(f"unrecognized arguments: {' '.join(extras)} (see '{prog} --help')")
        return namespace


def fail(message: str, code: int = 2) -> int:
    """Print one line on stderr and return `code`."""
    line = " ".join(str(message).split())
    print(f"tdsuspension: error: {line}", file=sys.stderr)
    return code


def add_vehicle_options(parser: argparse.ArgumentParser) -> None:
    group = parser.add_argument_group("vehicle")
    group.add_argument("--params", metavar="FILE.toml",
                       help="vehicle parameters from a TOML file (default: the paper's Table 1)")
    group.add_argument("--set", metavar="NAME=VALUE", action="append", default=[],
                       dest="assignments",
                       help=f"override one parameter, repeatable; names: "
                            f"{', '.join(VehicleParameters.names())}")


def add_feedback_options(parser: argparse.ArgumentParser, *, g_default: float = 0.0,
                         tau_default: float = 0.0) -> None:
    group = parser.add_argument_group("delayed feedback f = g * y(t - tau)")
    group.add_argument("--g", type=float, default=g_default, metavar="G",
                       help=f"feedback gain, N/m (N s/m for velocity sensors); default {g_default:g}")
    group.add_argument("--tau", type=float, default=tau_default, metavar="T",
                       help=f"feedback delay, s (>= 0); default {tau_default:g}")
    group.add_argument("--sensor", default="wheel_displacement", choices=sorted(SENSORS),
                       help="measured signal (default wheel_displacement)")
    group.add_argument("--actuator", default="body_wheel", choices=sorted(ACTUATORS),
                       help="where the force acts (default body_wheel)")


def add_output_options(parser: argparse.ArgumentParser, *, plot: bool = True) -> None:
    group = parser.add_argument_group("output")
    group.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    if plot:
        group.add_argument("--plot", metavar="FILE", help="write a figure (PNG, PDF, SVG)")


def vehicle_from_args(args: argparse.Namespace) -> VehicleParameters:
    params = (VehicleParameters.from_toml(args.params) if getattr(args, "params", None)
              else VehicleParameters())
    return params.with_overrides(getattr(args, "assignments", []) or [], source="--set")


def feedback_from_args(args: argparse.Namespace) -> DelayedFeedback:
    return DelayedFeedback(g=args.g, tau=args.tau, sensor=args.sensor, actuator=args.actuator)


def model_from_args(args: argparse.Namespace) -> VehicleModel:
    return VehicleModel(parameters=vehicle_from_args(args), feedback=feedback_from_args(args))


def emit(args: argparse.Namespace, result, text: str) -> None:
    """Print `result` as JSON with ``--json``, otherwise the human-readable `text`."""
    if getattr(args, "json", False):
        print(dumps(result))
    else:
        print(text)
