"""``tdsuspension frf``: frequency response of a vehicle and its peaks (the paper's Figure 2)."""

from __future__ import annotations

from ..errors import ParameterError
from ..frequency import PAPER_RESPONSES, default_omega, frequency_response
from ._common import add_feedback_options, add_output_options, add_vehicle_options, emit, model_from_args
from ._model import add_channel_option, is_default_model

#: The paper's ``|H1|`` and ``|H2|`` are the passenger's and the body's acceleration per road velocity.
PAPER_ALIASES = {"H1": "passenger", "H2": "body"}


def register(subparsers) -> None:
    from ..models import DEFAULT_MODEL, PRESETS

    p = subparsers.add_parser(
        "frf", help="frequency response of every mass of a vehicle and its peaks (Figure 2)",
        description="Acceleration of every mass (and body point) of a vehicle per unit road velocity, "
                    "and its peaks. For the paper's model these are |H1| (passenger) and |H2| (body) of "
                    "Figure 2 (its axis is rad/s). With --g the delayed feedback is included (factor "
                    "e^{-i omega tau}) and the passive curve is shown beside it. Models with left and "
                    "right tracks also get the response to each track alone.")
    group = p.add_argument_group("vehicle model")
    group.add_argument("--model", default=DEFAULT_MODEL, metavar="NAME|FILE.toml",
                       help=f"a preset ({', '.join(PRESETS)}) or a model file; default {DEFAULT_MODEL} "
                            "(the paper's; --params, --sensor and --actuator apply to it only)")
    add_channel_option(group)
    add_vehicle_options(p, model=True)
    add_feedback_options(p)
    p.set_defaults(g=None, tau=None)
    grid = p.add_argument_group("frequency grid")
    grid.add_argument("--omega-min", type=float, default=0.1, metavar="W",
                      help="lowest angular frequency, rad/s (default 0.1)")
    grid.add_argument("--omega-max", type=float, default=200.0, metavar="W",
                      help="highest angular frequency, rad/s (default 200)")
    grid.add_argument("--points", type=int, default=4000, metavar="N",
                      help="number of log-spaced frequencies (default 4000)")
    add_output_options(p)
    p.set_defaults(run=run)


def _response(plant, omega, *, track=None, aliases=None):
    """The accelerations of every mass and body point (and the given aliases of them)."""
    return frequency_response(plant, omega, outputs=(), track=track, aliases=aliases or {})


def _summary(fr) -> dict:
    """``to_dict`` with the peaks of every node, then of every alias."""
    return fr.to_dict(peaks=[*fr.accelerations, *fr.aliases])


def _peak_text(peaks) -> str:
    return ", ".join(f"{pk.magnitude:.4g} at {pk.omega_rad_s:.4g} rad/s ({pk.frequency_hz:.4g} Hz)"
                     for pk in peaks) or "none"


def _peak_lines(title: str, fr, descriptions: dict) -> list[str]:
    lines = [title]
    for name in fr.accelerations:
        label = descriptions.get(name, f"{name} acceleration per unit road velocity")
        lines.append(f"  {name} peaks ({label}): {_peak_text(fr.peaks(name))}")
    return lines


def _stability_line(tau: float, stable: bool) -> str:
    return (f"closed loop at tau = {tau:g} s: {'stable' if stable else 'UNSTABLE'} (see `tdsuspension "
            "stability`)\nnote: the curves are steady-state responses only where the delayed loop is "
            "stable (see `tdsuspension stability`).")


def _is_paper(args) -> bool:
    return is_default_model(args.model) and not args.channels


def _refuse_paper_options(args) -> None:
    given = [option for option, value, default in (("--params", args.params, None),
                                                   ("--sensor", args.sensor, "wheel_displacement"),
                                                   ("--actuator", args.actuator, "body_wheel"))
             if value != default]
    if given:
        raise ParameterError(f"{given[0]} is not allowed with --model = {args.model!r}: it sets the "
                             "paper's model only; name the sensor and actuator in a model file "
                             "and change values with --set NAME=VALUE")


def _paper(args, omega):
    """The paper's model: its parameters, sensor and actuator options as before."""
    if args.g is None:
        args.g = 0.0
    if args.tau is None:
        args.tau = 0.0
    model = model_from_args(args)
    descriptions = {"passenger": f"|H1|, {PAPER_RESPONSES['H1'][1]}",
                    "body": f"|H2|, {PAPER_RESPONSES['H2'][1]}"}
    active = model.feedback.is_active
    fr = _response(model.plant, omega, aliases=PAPER_ALIASES)
    result = {"model": model.to_dict(), **{k: v for k, v in _summary(fr).items() if k not in ("model", "track")}}
    curves = [("passive" if not active else
               f"g = {model.feedback.g:g} {model.feedback.gain_unit}, tau = {model.feedback.tau:g} s", fr)]
    lines = _peak_lines("controlled:" if active else "passive:", fr, descriptions)
    if active:
        from ..stability import stable_mask

        passive = _response(model.passive().plant, omega, aliases=PAPER_ALIASES)
        curves.insert(0, ("passive", passive))
        result["passive_peaks"] = _summary(passive)["peaks"]
        lines += _peak_lines("passive:", passive, descriptions)
        fb = model.feedback
        result["stable"] = bool(stable_mask(model.parameters, fb.g, fb.tau, sensor=fb.sensor,
                                            actuator=fb.actuator))
        lines.append(_stability_line(fb.tau, result["stable"]))
    return result, curves, lines, ("H1", "H2")


def _vehicle(args, omega):
    """Any other model: a preset or a model file, --set by name, --g/--tau on its one channel."""
    import dataclasses

    from ._model import plant_from_args

    _refuse_paper_options(args)
    plant = plant_from_args(args)
    active = [c for c in plant.channels if c.gain != 0]
    fr = _response(plant, omega)
    result = {"model": plant.to_dict(), **{k: v for k, v in _summary(fr).items() if k != "model"}}
    label = ("passive" if not active else
             ", ".join(f"{c.name}: g = {c.gain:g}, tau = {c.delay:g} s" for c in active))
    curves = [(label, fr)]
    lines = _peak_lines(f"{plant.name}, {'controlled' if active else 'passive'}:", fr, {})
    tracks = sorted({c.track for c in plant.contacts} - {"centre"})
    if len(tracks) > 1:
        result["peaks_by_track"] = {}
        for track in tracks:
            alone = _response(plant, omega, track=track)
            result["peaks_by_track"][track] = _summary(alone)["peaks"]
            lines += _peak_lines(f"{track} track alone:", alone, {})
    if active:
        from ..stability import screen_loops

        passive_plant = dataclasses.replace(plant, channels=tuple(
            dataclasses.replace(c, gain=0.0) for c in plant.channels))
        passive = _response(passive_plant, omega)
        curves.insert(0, ("passive", passive))
        result["passive_peaks"] = _summary(passive)["peaks"]
        lines += _peak_lines("passive:", passive, {})
        verdict = screen_loops(plant, [[c.gain for c in plant.channels]], [[c.delay for c in plant.channels]]
                               ).verdict(0)
        result["stable"] = verdict.stable
        if len(active) == 1:
            lines.append(_stability_line(active[0].delay, result["stable"]))
        else:
            result["stability_method"] = verdict.method
            if verdict.note:
                result["stability_note"] = verdict.note
            lines.append(f"closed loop with {len(active)} delayed channels: "
                         f"{'stable' if verdict.stable else 'UNSTABLE'} ({verdict.method}; see `tdsuspension "
                         "stability`)" + (f"; {verdict.note}" if verdict.note else "")
                         + "\nnote: the curves are steady-state responses only where the delayed loop is "
                         "stable.")
    return result, curves, lines, tuple(fr.accelerations)


def run(args) -> int:
    omega = default_omega(args.omega_min, args.omega_max, args.points)
    result, curves, lines, names = (_paper if _is_paper(args) else _vehicle)(args, omega)
    if args.plot:
        from ..plotting import plot_frequency_response

        plot_frequency_response(curves, path=args.plot, names=names)
        result["plot"] = args.plot
        lines.append(f"figure written to {args.plot}")
    emit(args, result, "\n".join(lines))
    return 0
