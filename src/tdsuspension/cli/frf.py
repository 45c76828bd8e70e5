"""``tdsuspension frf``: frequency response and its peaks (the paper's Figure 2)."""

from __future__ import annotations

from ..frequency import PAPER_RESPONSES, default_omega, frequency_response
from ._common import add_feedback_options, add_output_options, add_vehicle_options, emit, model_from_args


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "frf", help="frequency response |H1|, |H2| and their peaks (Figure 2)",
        description="Frequency response of passenger and body acceleration per unit road "
                    "velocity (the paper's |H1| and |H2|, Figure 2; its axis is rad/s). With "
                    "--g the delayed feedback is included (factor e^{-i omega tau}) and the "
                    "passive curve is shown beside it.")
    add_vehicle_options(p)
    add_feedback_options(p)
    grid = p.add_argument_group("frequency grid")
    grid.add_argument("--omega-min", type=float, default=0.1, metavar="W",
                      help="lowest angular frequency, rad/s (default 0.1)")
    grid.add_argument("--omega-max", type=float, default=200.0, metavar="W",
                      help="highest angular frequency, rad/s (default 200)")
    grid.add_argument("--points", type=int, default=4000, metavar="N",
                      help="number of log-spaced frequencies (default 4000)")
    add_output_options(p)
    p.set_defaults(run=run)


def _peak_lines(title: str, fr) -> list[str]:
    lines = [title]
    for name, (_, description) in PAPER_RESPONSES.items():
        peaks = fr.peaks(name)
        text = ", ".join(f"{pk.magnitude:.4g} at {pk.omega_rad_s:.4g} rad/s ({pk.frequency_hz:.4g} Hz)"
                         for pk in peaks) or "none"
        lines.append(f"  |{name}| peaks ({description}): {text}")
    return lines


def run(args) -> int:
    omega = default_omega(args.omega_min, args.omega_max, args.points)
    model = model_from_args(args)
    fr = frequency_response(model, omega)
    curves = [("passive" if not model.feedback.is_active else
               f"g = {model.feedback.g:g} {model.feedback.gain_unit}, tau = {model.feedback.tau:g} s", fr)]
    result = fr.to_dict()
    lines = _peak_lines("controlled:" if model.feedback.is_active else "passive:", fr)
    if model.feedback.is_active:
        passive = frequency_response(model.passive(), omega)
        curves.insert(0, ("passive", passive))
        result["passive_peaks"] = passive.to_dict()["peaks"]
        lines += _peak_lines("passive:", passive)
        from ..stability import stable_mask

        fb = model.feedback
        stable = bool(stable_mask(model.parameters, fb.g, fb.tau, sensor=fb.sensor,
                                  actuator=fb.actuator))
        result["stable"] = stable
        lines.append(f"closed loop at tau = {fb.tau:g} s: {'stable' if stable else 'UNSTABLE'}"
                     " (see `tdsuspension stability`)")
        lines.append("note: the curves are steady-state responses only where the delayed loop "
                     "is stable (see `tdsuspension stability`).")
    if args.plot:
        from ..plotting import plot_frequency_response

        plot_frequency_response(curves, path=args.plot)
        result["plot"] = args.plot
        lines.append(f"figure written to {args.plot}")
    emit(args, result, "\n".join(lines))
    return 0
