"""The ``--model`` option: a preset or a model file, with ``--set``, the one channel's
``--g``/``--tau`` and each channel's ``--channel NAME:g=VALUE,tau=VALUE``."""

from __future__ import annotations

import argparse
import math

from ..errors import ParameterError

__all__ = ["add_model_options", "plant_from_args", "add_channel_option", "parse_channel",
           "apply_channels", "is_default_model"]

#: What ``--channel`` accepts, for its help and its refusals.
CHANNEL_FORM = "NAME:g=VALUE,tau=VALUE"


def add_channel_option(group) -> None:
    """``--channel NAME:g=VALUE,tau=VALUE`` (repeatable), destination ``channels``."""
    group.add_argument("--channel", action="append", default=[], dest="channels", metavar=CHANNEL_FORM,
                       help="gain (N/m, N s/m for a velocity sensor) and/or delay (s) of the model's "
                            "delayed channel NAME; repeatable, one per channel (see 'tdsuspension models "
                            "--model NAME' for the names); the others keep the model's values")


def add_model_options(parser: argparse.ArgumentParser, *, feedback: bool = True) -> None:
    from ..models import DEFAULT_MODEL, PRESETS

    group = parser.add_argument_group("vehicle model")
    group.add_argument("--model", default=DEFAULT_MODEL, metavar="NAME|FILE.toml",
                       help=f"a preset ({', '.join(PRESETS)}) or a model file; default {DEFAULT_MODEL} "
                            "(the paper's)")
    group.add_argument("--set", metavar="NAME=VALUE", action="append", default=[], dest="assignments",
                       help="change a named parameter of the model (repeatable; see 'tdsuspension models "
                            "--model NAME')")
    if feedback:
        group.add_argument("--g", type=float, default=None, metavar="G",
                           help="gain of the model's delayed channel, N/m (N s/m for a velocity sensor); "
                                "default the model's")
        group.add_argument("--tau", type=float, default=None, metavar="T",
                           help="delay of the model's delayed channel, s; default the model's")
        add_channel_option(group)


def parse_channel(text: str) -> tuple[str, dict[str, float]]:
    """``"front:g=1e4,tau=0.01"`` -> ``("front", {"gain": 1e4, "delay": 0.01})``.

    Raises
    ------
    ParameterError
        Naming ``--channel`` and echoing `text`, for anything but ``NAME:KEY=VALUE[,...]``
        with keys ``g`` and ``tau`` (each at most once) and finite numbers.
    """
    def refuse(why: str) -> ParameterError:
        return ParameterError(f"--channel {text!r} is not allowed: {why} (the form is {CHANNEL_FORM}, "
                              "g and/or tau)", parameter="channel", value=text)

    if not isinstance(text, str):
        raise refuse("must be a string")
    name, sep, rest = text.partition(":")
    name = name.strip()
    if not sep or not name:
        raise refuse("it must start with the channel's name and ':'")
    if not rest.strip():
        raise refuse("nothing follows the ':'")
    values: dict[str, float] = {}
    for item in rest.split(","):
        key, eq, value = (part.strip() for part in item.partition("="))
        if not eq or key not in ("g", "tau"):
            raise refuse(f"{item.strip()!r} is not g=VALUE or tau=VALUE")
        field = "gain" if key == "g" else "delay"
        if field in values:
            raise refuse(f"{key} is given twice")
        try:
            number = float(value)
        except ValueError:
            raise refuse(f"the value of {key}, {value!r}, is not a number") from None
        if not math.isfinite(number):
            raise refuse(f"the value of {key}, {value}, is not finite")
        values[field] = number
    return name, values


def apply_channels(plant, specs) -> object:
    """`plant` with each ``--channel`` text applied (a refusal names ``--channel``)."""
    seen: set[str] = set()
    for text in specs:
        name, values = parse_channel(text)
        if name not in plant.channel_names:
            raise ParameterError(
                f"--channel {text!r} is not allowed: model {plant.name!r} has no channel {name!r} (its "
                f"channels: {', '.join(plant.channel_names) or 'none'})", parameter="channel", value=text)
        if name in seen:
            raise ParameterError(f"--channel {text!r} is not allowed: channel {name!r} is already set by "
                                 "another --channel", parameter="channel", value=text)
        seen.add(name)
        try:
            plant = plant.with_channel(name, **values)
        except ParameterError as exc:
            restated = exc.restated(f"--channel {text!r}", parameter="channel", value=text)
            if restated is None:
                raise
            raise restated from None
    return plant


def is_default_model(spec) -> bool:
    """`spec`, a ``--model`` value, is left out (None) or a preset that is the default model (the
    paper's), compared as plants. A model file is never it (a file, even of the paper's
    structure, takes the command's generic path), nor a spec that does not load (its command
    refuses it)."""
    from ..models import DEFAULT_MODEL, PRESETS, load_model

    if spec is None:
        return True
    if not isinstance(spec, str) or spec not in PRESETS:
        return False
    return load_model(spec) == load_model(DEFAULT_MODEL)


def plant_from_args(args: argparse.Namespace):
    """The plant the options describe."""
    from ..models import load_model

    plant = load_model(args.model).with_values(args.assignments)
    g, tau = getattr(args, "g", None), getattr(args, "tau", None)
    channels = getattr(args, "channels", None) or []
    if g is not None or tau is not None:
        if channels:
            raise ParameterError("--g/--tau are not allowed with --channel: --g and --tau are the shorthand "
                                 "for a model's only channel; give its gain and delay in --channel")
        if len(plant.channels) != 1:
            raise ParameterError(
                f"--g/--tau are not allowed with --model = {args.model!r}: it has "
                f"{len(plant.channels)} delayed channels ({', '.join(plant.channel_names) or 'none'}); "
                f"set each with --channel {CHANNEL_FORM}")
        # one option at a time, so that a refusal names the option (--g, --tau) it came from
        for option, field, value in (("g", "gain", g), ("tau", "delay", tau)):
            if value is None:
                continue
            try:
                plant = plant.with_channel(plant.channel_names[0], **{field: value})
            except ParameterError as exc:
                restated = exc.restated(f"{option} = {value!r}", parameter=option, value=value)
                if restated is None:
                    raise
                raise restated from None
    return apply_channels(plant, channels)
