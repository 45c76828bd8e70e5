"""``tdsuspension compare``: controllers side by side (the paper's Tables 3 and 4, Figure 6)."""

from __future__ import annotations

import math

from ..errors import ParameterError
from ._common import add_output_options, emit
from ._model import add_channel_option

ROADS = {"harmonic": "paper-harmonic", "random": "paper-random"}

#: How the comparison's arguments are called in messages and notes.
_OPTION_NAMES = {"duration": "--duration", "settle": "--settle", "dt": "--dt", "tau": "--tau"}


def register(subparsers) -> None:
    from ..comparison import DEFAULT_CONTROLLERS
    from ..controllers import CONTROLLERS

    p = subparsers.add_parser(
        "compare", help="compare controllers on the paper's roads (Tables 3 and 4, Figure 6)",
        description="Simulate several controllers on the paper's harmonic road "
                    "(x_r = 0.05 sin(6.6 t) m) or random road and print, in the layout of the "
                    "paper's Tables 3 and 4, the RMS of passenger and body acceleration, "
                    "suspension deflection and tyre dynamic load per controller and the "
                    "improvement in percent against the passive suspension and against "
                    "backstepping, for the steady-state window (after --settle) and the window "
                    "with the start-up transient (the paper's Table 3 includes it). Every "
                    "closed loop is checked for stability first; an unstable one is reported, "
                    "not simulated (exit code 1). Controllers: "
                    + "; ".join(f"{k}: {v}" for k, v in CONTROLLERS.items()) + ".")
    p.add_argument("--road", required=True, choices=tuple(ROADS),
                   help="harmonic (Table 3) or random (Table 4)")
    p.add_argument("--controllers", default=",".join(DEFAULT_CONTROLLERS), metavar="LIST",
                   help=f"comma-separated controllers (default {','.join(DEFAULT_CONTROLLERS)}; "
                        f"available: {', '.join(CONTROLLERS)})")
    p.add_argument("--g", type=float, metavar="G",
                   help="delayed feedback gain, N/m; give --g and --tau together (default: the "
                        "paper's optimum for the road)")
    p.add_argument("--tau", type=float, metavar="T",
                   help="delayed feedback delay, s; give --g and --tau together (default: the "
                        "paper's optimum for the road)")
    add_channel_option(p)
    p.add_argument("--duration", type=float, metavar="S", help="simulated time, s (default 20)")
    p.add_argument("--settle", type=float, metavar="S",
                   help="start of the steady-state window, s (default: harmonic 10, random 2)")
    p.add_argument("--dt", type=float, metavar="S", help="step, s (default 0.001)")
    p.add_argument("--force-limit", type=float, metavar="N",
                   help="actuator saturation |f| <= N for every active controller (default none)")
    add_output_options(p)
    p.set_defaults(run=run)


def _controller_list(text: str) -> list[str]:
    from ..controllers import CONTROLLERS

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


def run(args) -> int:
    from ..comparison import compare_scenario

    names = _controller_list(args.controllers)
    if args.channels:
        args.g, args.tau = _paper_channel(args)
    if "delay" not in names:
        for opt in ("g", "tau"):
            if getattr(args, opt) is not None:
                raise ParameterError(f"--{opt} is not allowed without 'delay' in --controllers")
    if (args.g is None) != (args.tau is None):
        given, missing = ("g", "tau") if args.tau is None else ("tau", "g")
        raise ParameterError(f"--{given} without --{missing} is not allowed: give both (or neither, "
                             "for the paper's optimum)")
    if args.force_limit is not None and set(names) <= {"passive"}:
        raise ParameterError("--force-limit is not allowed with --controllers passive: it has no actuator")
    force_limit = math.inf if args.force_limit is None else args.force_limit
    comparison = compare_scenario(ROADS[args.road], controllers=names, g=args.g, tau=args.tau,
                                  duration=args.duration, settle=args.settle, dt=args.dt,
                                  force_limit=force_limit, option_names=_OPTION_NAMES)
    out = comparison.to_dict()
    # the keys simulate reports for one loop, per controller and for the whole comparison
    for name, r in comparison.runs.items():
        entry = out["controllers"][name]
        entry["simulated"] = r.result is not None and bool(r.result.simulated[0])
        entry["bounded"] = None if r.result is None else bool(r.result.bounded[0])
        entry.setdefault("diverged_at", None)
        entry["closed_loop_stability"] = entry["stability"]
    out["simulated"] = all(entry["simulated"] for entry in out["controllers"].values())
    lines = [f"road: {comparison.scenario} ({comparison.road.to_dict()['kind']}); simulated "
             f"{comparison.duration:g} s from rest with dt = {comparison.dt:g} s"]
    for name, r in comparison.runs.items():
        desc = r.controller.describe()
        status = "" if r.stable else "  -- UNSTABLE, not simulated: " + (
            r.stability.root_text(4) if r.stability.rightmost_roots.size else "")
        lines.append(f"  {name}: {desc or 'no parameters'}{status}")
        lines += [f"    note: {note}" for note in comparison.notes.get(name, ())]
    lines += [f"note: {note}" for note in comparison.window_notes]
    lines.append("")
    lines.append(comparison.table("steady_state"))
    lines.append("")
    lines.append(comparison.table("with_transient"))
    if args.plot:
        comparison.plot(args.plot)
        out["plot"] = args.plot
        lines.append(f"figure written to {args.plot}")
    emit(args, out, "\n".join(lines))
    return 0 if comparison.stable else 1
