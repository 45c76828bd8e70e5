"""``tdsuspension compare``: controllers side by side on a vehicle (the paper's Tables 3 and 4,
Figure 6, for its model; any model with ``--model``)."""

from __future__ import annotations

import math

from ..errors import ParameterError
from ..paper import backstepping as _backstepping  # noqa: F401  (registers the controller 'backstepping')
from ._common import add_output_options, emit
from ._model import add_channel_option
from ._road import add_road_options, road_choice

#: The paper's roads, by the name ``--road`` gives them when no other road option is given.
ROADS = {"harmonic": "paper-harmonic", "random": "paper-random"}

#: How the comparison's arguments are called in messages and notes.
_OPTION_NAMES = {"duration": "--duration", "settle": "--settle", "dt": "--dt", "tau": "--tau"}


def register(subparsers) -> None:
    from ..comparison import DEFAULT_CONTROLLERS, PLANT_CONTROLLERS
    from ..controllers import CONTROLLERS
    from ..models import DEFAULT_MODEL, PRESETS

    p = subparsers.add_parser(
        "compare", help="compare controllers on a vehicle on a road (the paper's Tables 3 and 4, Figure 6)",
        description="Simulate several controllers on a road -- the paper's harmonic road "
                    "(x_r = 0.05 sin(6.6 t) m) or random road, an ISO 8608 class at a speed, a bump or "
                    "a measured profile, with the road options of 'simulate' -- and print, in the layout of the "
                    "paper's Tables 3 and 4, the RMS of the ride quantities per controller (for the "
                    "paper's model: passenger and body acceleration, suspension deflection and tyre "
                    "dynamic load; for another --model: the outputs of its objective and its "
                    "actuator forces) and the improvement in percent against the passive suspension "
                    "and against backstepping, for the steady-state window (after --settle) and the "
                    "window with the start-up transient (the paper's Table 3 includes it). Every "
                    "closed loop is checked for stability first; an unstable one is reported, "
                    "not simulated (exit code 1). Controllers: "
                    + "; ".join(f"{k}: {v}" for k, v in CONTROLLERS.items())
                    + f". With --model, the plant simulator runs {', '.join(PLANT_CONTROLLERS)} on any "
                      "model (skyhook and lqr on the actuators of its delayed channels) and backstepping "
                      f"on {DEFAULT_MODEL} only.")
    add_road_options(p, road_help="harmonic (Table 3 with the default amplitude and omega), random (Table 4 "
                                  "with the default options; an ISO 8608 class with --road-class and --speed), "
                                  "bump or file (a measured profile)")
    p.add_argument("--controllers", default=None, metavar="LIST",
                   help=f"comma-separated controllers (default {','.join(DEFAULT_CONTROLLERS)}; with a "
                        f"--model other than the paper's: {','.join(default_controllers(paper=False, loop=True))}, "
                        "delay where the model's declared loop or --g/--tau/--channel gives its gains; "
                        f"available: {', '.join(CONTROLLERS)})")
    p.add_argument("--model", default=None, metavar="NAME|FILE.toml",
                   help=f"the vehicle: a preset ({', '.join(PRESETS)}) or a model file; compared on the "
                        f"plant simulator (default: the paper's model, {DEFAULT_MODEL}, on its own simulator); "
                        "--g/--tau set its only delayed channel, --channel each one, --set its parameters")
    p.add_argument("--set", metavar="NAME=VALUE", action="append", default=[], dest="assignments",
                   help="change a named parameter of the --model (repeatable; see 'tdsuspension models "
                        "--model NAME')")
    p.add_argument("--g", type=float, metavar="G",
                   help="delayed feedback gain, N/m; give --g and --tau together (default: the "
                        "paper's optimum on its harmonic and random roads; with --model the gain the model "
                        "declares)")
    p.add_argument("--tau", type=float, metavar="T",
                   help="delayed feedback delay, s; give --g and --tau together (default: the "
                        "paper's optimum on its harmonic and random roads; with --model the delay the model "
                        "declares)")
    add_channel_option(p)
    p.add_argument("--duration", type=float, metavar="S",
                   help="simulated time, s (default: harmonic 20, random 20, bump: 4 s past its end, at least "
                        "5; file: its length)")
    p.add_argument("--settle", type=float, metavar="S",
                   help="start of the steady-state window, s (default: harmonic 10, random 2, bump/file 0)")
    p.add_argument("--dt", type=float, metavar="S", help="step, s (default 0.001)")
    p.add_argument("--force-limit", type=float, metavar="N",
                   help="actuator saturation |f| <= N for every active controller (default none)")
    add_output_options(p)
    p.set_defaults(run=run)


def _controller_list(text: str | None) -> list[str]:
    from ..comparison import DEFAULT_CONTROLLERS
    from ..controllers import CONTROLLERS

    if text is None:
        return list(DEFAULT_CONTROLLERS)
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise ParameterError(f"--controllers = {text!r} is not allowed: give at least one name")
    for n in names:
        if n not in CONTROLLERS:
            raise ParameterError(f"--controllers entry {n!r} is not allowed: must be one of "
                                 f"{', '.join(CONTROLLERS)}")
    return list(dict.fromkeys(names))


def _paper_channel(args) -> tuple[float, float]:
    """(g, tau) of the paper's one channel from ``--channel suspension:g=VALUE,tau=VALUE``."""
    from ..models import DEFAULT_MODEL, load_model
    from ._model import apply_channels, parse_channel

    if args.g is not None or args.tau is not None:
        raise ParameterError("--g/--tau are not allowed with --channel: --g and --tau are the shorthand "
                             "for the model's only channel; give its gain and delay in --channel")
    if len(args.channels) > 1:
        raise ParameterError(f"--channel {args.channels[1]!r} is not allowed: the paper's model has one "
                             "delayed channel, 'suspension'", parameter="channel", value=args.channels[1])
    text = args.channels[0]
    _, values = parse_channel(text)
    if set(values) != {"gain", "delay"}:
        raise ParameterError(f"--channel {text!r} is not allowed: give both g and tau (or neither option, "
                             "for the paper's optimum)", parameter="channel", value=text)
    channel = apply_channels(load_model(DEFAULT_MODEL), [text]).channels[0]
    return channel.gain, channel.delay


def _check_gain_options(args, names) -> None:
    """--g/--tau only with the delayed feedback, together, and --force-limit only with an actuator."""
    if "delay" not in names:
        for opt in ("g", "tau"):
            if getattr(args, opt) is not None:
                raise ParameterError(f"--{opt} is not allowed without 'delay' in --controllers")
        if args.channels:
            raise ParameterError(f"--channel {args.channels[0]!r} is not allowed without 'delay' in --controllers",
                                 parameter="channel", value=args.channels[0])
    if (args.g is None) != (args.tau is None) and not args.channels:
        given, missing = ("g", "tau") if args.tau is None else ("tau", "g")
        raise ParameterError(f"--{given} without --{missing} is not allowed: give both (or neither, "
                             "for the paper's optimum)")
    if args.force_limit is not None and set(names) <= {"passive"}:
        raise ParameterError("--force-limit is not allowed with --controllers passive: it has no actuator")


def default_controllers(*, paper: bool, loop: bool) -> list[str]:
    """The controllers ``compare`` runs without ``--controllers``: on the paper's model (its
    own simulator, or a plant of its structure) :data:`~tdsuspension.comparison.DEFAULT_CONTROLLERS`;
    on another plant those of them that apply, the delayed feedback only where its gains are
    known (`loop`: the model's declared loop or the command line's)."""
    from ..comparison import DEFAULT_CONTROLLERS, PLANT_CONTROLLERS

    applicable = PLANT_CONTROLLERS + (("backstepping",) if paper else ())
    return [n for n in DEFAULT_CONTROLLERS if n in applicable and (n != "delay" or loop or paper)]


def loop_source(args, plant) -> str:
    """Where the delayed loop of a ``--model`` run comes from: ``"command line"`` (--g, --tau,
    --channel), ``"model file"`` or ``"model preset"`` (the gains the model declares),
    ``"paper optimum"`` (the paper's model on its roads) or ``"passive"`` (none)."""
    from ..models.paper import paper_parameters

    if args.g is not None or args.tau is not None or args.channels:
        return "command line"
    if any(c.gain != 0.0 for c in plant.channels):
        return "model file" if str(args.model).lower().endswith(".toml") else "model preset"
    return "paper optimum" if paper_parameters(plant) is not None else "passive"


def _no_default_delay(args, omitted: dict, names: list) -> list:
    """`names` without the delayed feedback, on a road without the paper's optimum and no gains
    given: a default list leaves it out (with the reason in `omitted`), a typed one is refused."""
    if "delay" not in names:
        return names
    why = (f"the delayed feedback has default gains on the paper's harmonic and random roads only, and "
           f"--road {args.road} with these options is not one of them: give --g and --tau")
    if args.controllers is None:
        omitted["delay"] = f"left out: {why}"
        return [n for n in names if n != "delay"]
    raise ParameterError(f"--controllers entry 'delay' is not allowed without gains here: {why}"
                         + (" (or --channel)" if args.model is not None else ""),
                         parameter="controllers", value=args.controllers)


def _plant_controllers(args, plant, names, choice, omitted: dict) -> dict:
    """The controllers of a ``--model`` comparison by name, each one applicable to `plant`; a
    default baseline that cannot be tuned for the vehicle of ``--set`` goes to `omitted` with
    the reason."""
    from ..comparison import PLANT_CONTROLLERS
    from ..controllers import ChannelFeedback, controller_for
    from ..models.paper import paper_feedback, paper_parameters
    from ..tuning import tuned_controller

    paper = paper_parameters(plant) is not None
    source = loop_source(args, plant)
    applicable = PLANT_CONTROLLERS + (("backstepping",) if paper else ())
    if args.controllers is None:
        names = default_controllers(paper=paper, loop=source not in ("passive", "paper optimum"))
    for n in names:
        if n not in applicable:
            why = ("it is derived for the paper's model only" if n == "backstepping"
                   else "the plant simulator runs linear loops, and its law is not linear")
            raise ParameterError(f"--controllers entry {n!r} is not allowed with --model {args.model}: {why}; "
                                 f"use {', '.join(applicable)}", parameter="controllers", value=args.controllers)
    if source == "paper optimum" and choice.paper_optimum is None:
        names = _no_default_delay(args, omitted, names)
    model = _paper_vehicle(plant) if paper else None
    force_limit = math.inf if args.force_limit is None else args.force_limit
    active = {} if force_limit == math.inf else {"force_limit": force_limit}
    out = {}
    for n in names:
        if n == "delay":
            continue
        try:
            out[n] = tuned_controller(n, scenario=choice.name, model=model, plant=plant, road=choice.road,
                                      force_limit=force_limit)
        except ParameterError as exc:
            _, sep, why = str(exc).partition("): ")
            if sep and " (plant): " in str(exc):       # no gain keeps the constraints on this plant
                given = " ".join([f"--model {args.model}"] + [f"--set {a}" for a in args.assignments or []])
                if args.controllers is None:
                    omitted[n] = f"left out: with {given} {why}"
                    continue
                raise ParameterError(f"--controllers entry {n!r} is not allowed with {given}: {why}",
                                     parameter="controllers", value=args.controllers) from None
            if not sep or not args.assignments:
                raise
            typed = " ".join(f"--set {a}" for a in args.assignments)
            if args.controllers is None:
                omitted[n] = f"left out: with {typed} {why}"
                continue
            raise ParameterError(f"--controllers entry {n!r} is not allowed with {typed}: {why}",
                                 parameter="controllers", value=args.controllers) from None
    names = [n for n in names if n not in omitted]
    if "delay" in names:
        channel = dict(zip(("sensor", "actuator"), paper_feedback(plant))) if paper else {}
        if source == "paper optimum":
            delay = controller_for("delay", scenario=choice.name, force_limit=force_limit, **channel)
        else:
            loop = [c for c in plant.channels if c.gain != 0.0]
            if not loop and source == "command line":
                given = [f"--channel {t}" for t in args.channels] + [
                    f"{o} {v:g}" for o, v in (("--g", args.g), ("--tau", args.tau)) if v is not None]
                raise ParameterError(
                    f"{' '.join(given)} is not allowed with --controllers entry 'delay': every delayed channel's "
                    "gain is then 0 (the passive vehicle, which the comparison runs anyway); give a non-zero g",
                    parameter="channel", value=args.channels)
            if not loop:
                raise ParameterError(
                    f"--controllers entry 'delay' with --model {args.model} needs the gains of its delayed "
                    f"channels ({', '.join(plant.channel_names) or 'none'}), and the model declares none: give "
                    f"--channel NAME:g=VALUE,tau=VALUE" + (" or --g and --tau" if len(plant.channels) == 1 else ""),
                    parameter="controllers", value=args.controllers)
            if len(plant.channels) == 1:
                delay = controller_for("delay", scenario=choice.name, g=loop[0].gain, tau=loop[0].delay,
                                       force_limit=force_limit, **channel)
            else:
                delay = ChannelFeedback(channels=tuple((c.name, c.gain, c.delay) for c in loop), **active)
        out = {n: (delay if n == "delay" else out[n]) for n in names}
    return out


def _paper_vehicle(plant):
    """The paper's model with the parameters of `plant`, a plant of its structure (the vehicle
    its LQR weights and tuned gains are made for)."""
    from ..paper.vehicle import VehicleModel
    from ..models.paper import paper_parameters

    parameters = paper_parameters(plant)
    if parameters is None:
        raise ParameterError(f"model {plant.name!r} is not allowed here: it is not the paper's seat-quarter-car "
                             "structure")
    return VehicleModel(parameters=parameters)


def _run_model(args, names, choice):
    """``compare --model``: the plant simulator on any vehicle."""
    from ..comparison import compare
    from ..models import DEFAULT_MODEL
    from ._model import plant_from_args

    if args.plot:
        raise ParameterError("--plot is not allowed with --model or --set (the figure shows the paper's model's "
                             "time histories); use --json")
    if args.model is None:
        args.model = DEFAULT_MODEL
    plant = plant_from_args(args)
    omitted: dict[str, str] = {}
    controllers = _plant_controllers(args, plant, names, choice, omitted)
    comparison = compare(plant, controllers=controllers, road=choice.road,
                         duration=choice.duration if args.duration is None else args.duration,
                         settle=choice.settle if args.settle is None else args.settle,
                         dt=1e-3 if args.dt is None else args.dt, scenario=choice.name,
                         option_names=_OPTION_NAMES)
    delay = comparison.runs.get("delay")
    loop = {"source": loop_source(args, plant) if delay is not None else "passive",
            "channels": [] if delay is None else [dict(c) for c in delay.channels]}
    return comparison, {"loop": loop, "omitted": omitted}


def run(args) -> int:
    from ..paper.comparison import compare_scenario
    from ..scenarios import Scenario

    names = _controller_list(args.controllers)
    choice = road_choice(args)
    if args.model is not None or args.assignments:
        _check_gain_options(args, names)
        comparison, extra = _run_model(args, names, choice)
        return _report(args, comparison, extra=extra)
    if args.channels:
        args.g, args.tau = _paper_channel(args)
    _check_gain_options(args, names)
    omitted: dict[str, str] = {}
    if args.g is None and choice.paper_optimum is None:
        names = _no_default_delay(args, omitted, names)
    force_limit = math.inf if args.force_limit is None else args.force_limit
    # the road as the options give it (a --seed draws the paper's random road anew)
    scenario = Scenario(name=choice.name, description=f"--road {args.road}", road=choice.road,
                        duration=choice.duration, settle=choice.settle, dt=1e-3, paper_optimum=choice.paper_optimum)
    comparison = compare_scenario(scenario, controllers=names, g=args.g, tau=args.tau,
                                  duration=args.duration, settle=args.settle, dt=args.dt,
                                  force_limit=force_limit, option_names=_OPTION_NAMES)
    delay = comparison.runs.get("delay")
    loop = {"source": "passive", "channels": []} if delay is None else {
        "source": "command line" if args.g is not None else "paper optimum",
        "channels": [{"name": "suspension", "g": delay.controller.g, "tau": delay.controller.tau,
                      "sensor": delay.controller.sensor, "actuator": delay.controller.actuator,
                      "gain_unit": "N s/m" if "velocity" in delay.controller.sensor else "N/m"}]}
    return _report(args, comparison, extra={"loop": loop, **({"omitted": omitted} if omitted else {})})


def _report(args, comparison, *, extra: dict | None = None) -> int:
    from ..paper.report.comparisons import with_paper_table
    from ..plant import Plant

    out = with_paper_table(comparison).to_dict()
    out.update(extra or {})
    # the keys simulate reports for one loop, per controller and for the whole comparison
    for name, r in comparison.runs.items():
        entry = out["controllers"][name]
        entry["simulated"] = r.simulated
        entry["bounded"] = r.bounded
        entry.setdefault("diverged_at", None)
        entry["closed_loop_stability"] = entry["stability"]
    out["simulated"] = all(entry["simulated"] for entry in out["controllers"].values())
    model = "" if "model" not in out else f"model: {out['model']}; "
    lines = [f"{model}road: {comparison.scenario} ({comparison.road.to_dict()['kind']}); simulated "
             f"{comparison.duration:g} s from rest with dt = {comparison.dt:g} s"]
    # the parameters acting on the plant simulated (an LQR's weights are its objective's)
    plant = comparison.model if isinstance(comparison.model, Plant) else None
    for name, r in comparison.runs.items():
        desc = "; ".join(f"channel {c['name']}: g = {c['g']:g} {c['gain_unit']}, tau = {c['tau']:g} s "
                         f"({c['sensor']} -> actuator {c['actuator']})" for c in r.channels) or r.controller.describe(plant)
        status = "" if r.stable else "  -- UNSTABLE, not simulated: " + (
            r.stability.root_text(4) if r.stability.rightmost_roots.size else "")
        lines.append(f"  {name}: {desc or 'no parameters'}{status}")
        lines += [f"    note: {note}" for note in comparison.notes.get(name, ())]
    lines += [f"note: {note}" for note in comparison.window_notes]
    lines += [f"note: {name} {why}" for name, why in out.get("omitted", {}).items()]
    lines.append("")
    lines.append(comparison.table("steady_state"))
    lines.append("")
    lines.append(comparison.table("with_transient"))
    comfort = comparison.comfort_dict()
    out["iso2631"] = comfort
    if comfort is not None:
        lines.append("")
        lines.append(comparison.comfort_table())
        if not comfort["seat"]:
            lines.append(f"note: the model has no seat or driver node: {comparison.comfort_signal}, its most-weighted "
                         "vertical acceleration, stands for the seat")
    if args.plot:
        comparison.plot(args.plot)
        out["plot"] = args.plot
        lines.append(f"figure written to {args.plot}")
    emit(args, out, "\n".join(lines))
    return 0 if comparison.stable else 1
