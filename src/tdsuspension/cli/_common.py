"""Options and helpers shared by the CLI commands."""

from __future__ import annotations

import argparse
import ast
import functools
import math
import re
import sys

from .._json import dumps
from ..errors import ParameterError
from ..models.paper import ACTUATORS, SENSORS
from ..paper.vehicle import DelayedFeedback, VehicleModel
from ..paper.parameters import VehicleParameters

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
    "API_NAMES",
    "option_message",
]


class UsageError(ParameterError):
    """A malformed command line (unknown option, missing value...)."""


#: What a value that starts with a negative number looks like on the command line (a
#: number, a range ``-3e5:3e5``, a list ``-1,2``): a value, never an option, for every
#: option and command. argparse's own matcher (Python 3.11) takes only plain numbers
#: without exponent, so ``--g -3.3e4`` or ``--chart-x -3e5:3e5`` would be read as options.
NEGATIVE_NUMBER = re.compile(r"^-(?:\d|\.\d|inf|nan)", re.IGNORECASE)

#: argparse's answer to an option whose value it took for an option.
_MISSING_VALUE = re.compile(r"^argument (-[^/: ]+)[^:]*: expected one argument$")


class CliParser(argparse.ArgumentParser):
    """ArgumentParser whose errors are exceptions (turned into one stderr line by main).

    Negative numbers in scientific notation (``-3.3e4``) are values, not options; the
    subparsers of ``add_subparsers`` are of this class too, so every command has it.

    The parser remembers the text of every value as it was typed, and the ``run``
    function a command sets with ``set_defaults(run=...)`` is wrapped so that a
    :class:`ParameterError` raised by the API in its own terms (``omega_min = inf``)
    reaches the user in theirs (``--omega-min = 1e999``): see :func:`option_message`.
    """

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = NEGATIVE_NUMBER
        self.typed: dict[str, list[str]] = {}

    def error(self, message: str):  # noqa: D401 - argparse API
        missing = _MISSING_VALUE.match(message)
        if missing:
            message += f" (give it a value; one that starts with '-' is written {missing.group(1)}=VALUE)"
        raise UsageError(f"{message} (see '{self.prog} --help')")

    def _get_values(self, action, arg_strings):
        # the text as typed, before conversion: "1e999" must not come back as "inf"
        if action.option_strings and action.nargs != 0:
            self.typed[action.dest] = list(arg_strings)
        return super()._get_values(action, arg_strings)

    def parse_known_args(self, args=None, namespace=None):
        self.typed = {}
        return super().parse_known_args(args, namespace)

    def set_defaults(self, **kwargs) -> None:
        run = kwargs.get("run")
        if run is not None:
            kwargs["run"] = _speaking_options(run, self)
        super().set_defaults(**kwargs)

    def parse_args(self, args=None, namespace=None):
        # argparse reports leftovers from the top-level parser; point to the command's help
        namespace, extras = self.parse_known_args(args, namespace)
        if extras:
            command = getattr(namespace, "command", None)
            prog = f"{self.prog} {command}" if command else self.prog
            raise UsageError(f"unrecognized arguments: {' '.join(extras)} (see '{prog} --help')")
        return namespace


#: API argument names that differ from the destination of the option they come from:
#: name -> (destination, index of the value for options with several values, or None).
API_NAMES: dict[str, tuple[str, int | None]] = {
    "n_points": ("points", None),
    "n_intervals": ("intervals", None),
    "f_min": ("band", 0),
    "f_max": ("band", 1),
    "out_dir": ("out", None),
}

#: ``NAME = VALUE`` in a message: VALUE is a number-like token or a bracketed list.
_ASSIGNMENT = r"(?<![\w-])({names}) = (\[[^\]]*\]|[^\s,;:()\[\]]+)"


def _speaking_options(run, parser: CliParser):
    @functools.wraps(run)
    def wrapped(args):
        try:
            return run(args)
        except ParameterError as exc:
            message = option_message(exc, parser, args)
            if message == str(exc):
                raise
            raise type(exc)(message, parameter=exc.parameter, value=exc.value) from None
    return wrapped


def _same(text: str, parsed) -> bool:
    """Whether `text` (a value as a message prints it) is the parsed option value."""
    try:
        value = ast.literal_eval(text) if text.startswith("[") else float(text)
    except (ValueError, SyntaxError, OverflowError):
        return False
    if isinstance(parsed, (list, tuple)):
        return (isinstance(value, (list, tuple)) and len(value) == len(parsed)
                and all(_same(repr(v), p) for v, p in zip(value, parsed)))
    if isinstance(value, list) or isinstance(parsed, bool) or not isinstance(parsed, (int, float)):
        return False
    return value == parsed or (math.isnan(value) and math.isnan(parsed))


def _echo(strings: list[str]) -> str:
    """Typed values as they were typed (quoted where a plain token would mislead)."""
    return " ".join(t if re.fullmatch(r"[\w.+-]+", t) else repr(t) for t in strings)


def option_message(exc: ParameterError, parser: CliParser, args) -> str:
    """The message of `exc` with every API argument named as the option it came from.

    ``NAME = VALUE`` becomes ``--option = TYPED`` when VALUE is the option's value (typed
    or default), with the value as the user typed it; a name whose value is not the
    option's (an argument the command computed) is left alone. A message that starts
    with the argument's name (``g_bounds contains inf``, or the ``parameter`` the error
    carries) is renamed too.
    """
    options: dict[str, tuple[argparse.Action, int | None]] = {}
    for action in parser._actions:
        if action.option_strings and action.nargs != 0 and action.dest != "help":
            options[action.dest] = (action, None)
            options[action.option_strings[0]] = (action, None)
    for name, (dest, index) in API_NAMES.items():
        if dest in options and name not in options:
            options[name] = (options[dest][0], index)

    def display(name: str) -> tuple[str, list[str] | None, object]:
        action, index = options[name]
        typed = parser.typed.get(action.dest)
        parsed = getattr(args, action.dest, None)
        label = action.option_strings[0]
        if index is not None:
            metavar = action.metavar if isinstance(action.metavar, tuple) else None
            label += f" {metavar[index]}" if metavar else f" (value {index + 1})"
            typed = None if typed is None else typed[index:index + 1]
            parsed = None if parsed is None else parsed[index]
        return label, typed, parsed

    def assignment(match: re.Match) -> str:
        label, typed, parsed = display(match.group(1))
        value = match.group(2)
        if parsed is not None and not _same(value, parsed):
            return match.group(0)          # another quantity than the option's
        if typed is None:
            return f"{label} = {value}"
        if isinstance(getattr(args, options[match.group(1)][0].dest, None), list) \
                and options[match.group(1)][1] is None:
            return f"{label} {_echo(typed)}"
        return f"{label} = {_echo(typed)}"

    message = str(exc)
    names = sorted(options, key=len, reverse=True)
    pattern = _ASSIGNMENT.format(names="|".join(re.escape(n) for n in names))
    message = re.sub(pattern, assignment, message)
    # a message about the argument as a whole ("g_bounds contains inf", "omega is not allowed"),
    # which does not show the value itself (one that does keeps its own: no value twice)
    leading = re.match(r"(\S+) (?=(?:is|are|contains|has|must) )", message)
    if leading and leading.group(1) in options and (
            leading.group(1) == exc.parameter or message.startswith(("contains ", "has "), leading.end())):
        label, typed, _ = display(leading.group(1))
        given = "" if typed is None else f" {_echo(typed)}"
        message = f"{label}{given}{message[leading.end(1):]}"
    return message


def fail(message: str, code: int = 2) -> int:
    """Print one line on stderr and return `code`."""
    line = " ".join(str(message).split())
    print(f"tdsuspension: error: {line}", file=sys.stderr)
    return code


def add_vehicle_options(parser: argparse.ArgumentParser, *, model: bool = False) -> None:
    """--params and --set; `model`: the command also takes --model, whose parameter names --set takes."""
    group = parser.add_argument_group("vehicle")
    group.add_argument("--params", metavar="FILE.toml",
                       help="vehicle parameters from a TOML file (default: the paper's Table 1)")
    names = ", ".join(VehicleParameters.names())
    group.add_argument("--set", metavar="NAME=VALUE", action="append", default=[],
                       dest="assignments",
                       help=f"override one parameter, repeatable; names: {names}"
                            + (" for the paper's model; with --model the model's parameter names "
                               "('tdsuspension models --model NAME')" if model else ""))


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
