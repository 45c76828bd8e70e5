"""``tdsuspension stability`` and ``tdsuspension stability-map``: the paper's Section 3.

``stability`` analyses one loop (gain g, any delay): Theorem 1's classification, the sign
list and real roots of F, crossing frequencies with their critical delays, the stable
delay intervals, and the rightmost root at ``--tau`` from the independent spectral method.
``stability-map`` draws a parameter plane: ``g1-zeta2`` (the paper's Figure 3 / Table 2)
or ``g-tau`` (critical-delay curves, stable region, spectral abscissa).
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from ._common import (
    add_feedback_options,
    add_output_options,
    add_vehicle_options,
    emit,
    model_from_args,
    vehicle_from_args,
)


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "stability", help="delay-dependent stability of the delayed loop (Section 3, Theorem 1)",
        description="Exact stability-switch analysis of D(s, tau) = P(s) + Q(s) e^{-s tau}: "
                    "sign list and real roots of F(omega) = |P(i omega)|^2 - |Q(i omega)|^2 "
                    "(Yang's discriminant sequence and a Sturm sequence), crossing "
                    "frequencies, critical delays, stable delay intervals and Theorem 1's "
                    "classification; the rightmost characteristic root at --tau comes from "
                    "an independent spectral method.")
    add_vehicle_options(p)
    add_feedback_options(p)
    p.add_argument("--tau-max", type=float, default=None, metavar="T",
                   help="list critical delays up to T s (default: up to the last possible "
                        "stability switch)")
    add_output_options(p)
    p.set_defaults(run=run_stability)

    m = subparsers.add_parser(
        "stability-map", help="stability charts: (g1, zeta2) regions (Figure 3) or (g, tau)",
        description="Parameter-plane stability charts. g1-zeta2: the paper's Figure 3, regions "
                    "by the sign list of F and its number of real roots (Table 2), "
                    "delay-independent region marked. g-tau: unstable-root count, "
                    "critical-delay curves and spectral abscissa. The paper's two optima "
                    "are marked unless --no-paper-points.")
    m.add_argument("--plane", required=True, choices=("g1-zeta2", "g-tau"),
                   help="which parameter plane")
    add_vehicle_options(m)
    fb = m.add_argument_group("feedback channel")
    from ..model import ACTUATORS, SENSORS

    fb.add_argument("--sensor", default="wheel_displacement", choices=sorted(SENSORS))
    fb.add_argument("--actuator", default="body_wheel", choices=sorted(ACTUATORS))
    r = m.add_argument_group("ranges (g-tau plane)")
    r.add_argument("--g-min", type=float, default=-4e5, metavar="G", help="N/m (default -4e5)")
    r.add_argument("--g-max", type=float, default=4e5, metavar="G", help="N/m (default 4e5)")
    r.add_argument("--tau-min", type=float, default=0.0, metavar="T", help="s (default 0)")
    r.add_argument("--tau-max", type=float, default=1.0, metavar="T", help="s (default 1)")
    r.add_argument("--abscissa-resolution", type=int, nargs=2, default=(48, 48),
                   metavar=("NG", "NT"),
                   help="grid of the spectral abscissa (default 48 48; 0 0 to skip)")
    r2 = m.add_argument_group("ranges (g1-zeta2 plane)")
    r2.add_argument("--g1-min", type=float, default=-30.0, metavar="X", help="default -30")
    r2.add_argument("--g1-max", type=float, default=30.0, metavar="X", help="default 30")
    r2.add_argument("--zeta2-min", type=float, default=0.05, metavar="X", help="default 0.05")
    r2.add_argument("--zeta2-max", type=float, default=3.0, metavar="X", help="default 3")
    m.add_argument("--resolution", type=int, nargs=2, default=None, metavar=("NX", "NY"),
                   help="grid points along the horizontal and vertical axes "
                        "(default 400 400 for g-tau, 61 41 for g1-zeta2)")
    m.add_argument("--mark", action="append", default=[], metavar="LABEL=X,Y",
                   help="mark a point (g,tau or g1,zeta2), repeatable")
    m.add_argument("--no-paper-points", action="store_true",
                   help="do not mark the paper's harmonic and random optima")
    m.add_argument("--grid", action="store_true", help="include the grids in the JSON")
    add_output_options(m)
    m.set_defaults(run=run_map)


def run_stability(args) -> int:
    from ..stability import analyze_stability

    model = model_from_args(args)
    result = analyze_stability(model, tau_max=args.tau_max)
    out = result.to_dict()
    text = result.summary()
    if args.plot:
        from ..plotting import plot_stability_analysis
        from ..stability import rightmost_roots

        top = max(result.tau_max, result.switch_horizon, model.feedback.tau, 0.1) * 1.2
        taus = np.linspace(0.0, top, 121)
        abscissa = [rightmost_roots(model, tau=t, count=2).abscissa for t in taus]
        plot_stability_analysis(result, path=args.plot, tau=taus, abscissa=abscissa)
        out["plot"] = args.plot
        text += f"\nfigure written to {args.plot}"
    emit(args, out, text)
    return 0


def _parse_marks(items) -> list[tuple[str, float, float]]:
    marks = []
    for item in items:
        label, sep, rest = item.rpartition("=")
        parts = rest.split(",")
        try:
            x, y = (float(v) for v in parts)
        except ValueError:
            raise ParameterError(
                f"--mark {item!r} is not allowed: must be LABEL=X,Y with two numbers") from None
        marks.append((label if sep else rest, x, y))
    return marks


def run_map(args) -> int:
    from ..stability.charts import PAPER_OPTIMA, damping_gain_map, gain_delay_chart

    params = vehicle_from_args(args)
    marks = _parse_marks(args.mark)
    if args.plane == "g-tau":
        ng, nt = args.resolution or (400, 400)
        for name, value in (("--resolution", ng), ("--resolution", nt)):
            if value < 2:
                raise ParameterError(f"{name} {value} is not allowed: must be >= 2")
        if not args.g_max > args.g_min:
            raise ParameterError(f"--g-max = {args.g_max!r} is not allowed: must be > --g-min = {args.g_min!r}")
        if not args.tau_max > args.tau_min:
            raise ParameterError(
                f"--tau-max = {args.tau_max!r} is not allowed: must be > --tau-min = {args.tau_min!r}")
        points = [] if args.no_paper_points else [(k, g, t) for k, (g, t) in PAPER_OPTIMA.items()]
        points += marks
        res = tuple(args.abscissa_resolution)
        chart = gain_delay_chart(params, g=np.linspace(args.g_min, args.g_max, ng),
                                 tau=np.linspace(args.tau_min, args.tau_max, nt),
                                 sensor=args.sensor, actuator=args.actuator,
                                 abscissa_resolution=None if res == (0, 0) else res,
                                 points=points)
        out = chart.to_dict(grids=args.grid)
        lines = [f"(g, tau) chart, {ng} x {nt} points, exact part in {chart.seconds:.3f} s",
                 f"  stable fraction of the chart: {chart.stable_fraction:.3f}",
                 "  stable at zero delay for g in: " + _ranges(out["stable_at_zero_delay_g_ranges"]),
                 "  delay-independent stable for g in: " + _ranges(out["delay_independent_g_ranges"])]
        for p in chart.points:
            lines.append(f"  {p['label']}: g = {p['g']:g}, tau = {p['tau_s']:g} s -> "
                         f"{'stable' if p['stable'] else 'unstable'} ({p['unstable_roots']} unstable roots)")
        plotter = chart
    else:
        nx, ny = args.resolution or (61, 41)
        for value in (nx, ny):
            if value < 2:
                raise ParameterError(f"--resolution {value} is not allowed: must be >= 2")
        if not args.g1_max > args.g1_min:
            raise ParameterError(f"--g1-max = {args.g1_max!r} is not allowed: must be > --g1-min")
        if not args.zeta2_max > args.zeta2_min:
            raise ParameterError(f"--zeta2-max = {args.zeta2_max!r} is not allowed: must be > --zeta2-min")
        zeta2_vehicle = params.nondimensional().zeta2
        points = [] if args.no_paper_points else [
            (k, g / params.k1, zeta2_vehicle) for k, (g, _) in PAPER_OPTIMA.items()]
        points += marks
        result = damping_gain_map(params, g1=np.linspace(args.g1_min, args.g1_max, nx),
                                  zeta2=np.linspace(args.zeta2_min, args.zeta2_max, ny),
                                  sensor=args.sensor, actuator=args.actuator, points=points)
        out = result.to_dict(grids=args.grid)
        lines = [f"(g1, zeta2) map, {nx} x {ny} points, {result.seconds:.2f} s; "
                 f"delay-independent fraction {result.delay_independent_fraction:.3f}"]
        for reg in result.regions:
            lines.append(f"  region {reg['id']:>2}: sign list {reg['sign_list']}, "
                         f"{reg['real_roots_of_F']} real roots of F, "
                         f"{'delay-independent stable' if reg['delay_independent'] else 'stable at tau=0' if reg['stable_at_zero_delay'] else 'unstable at tau=0'}"
                         f" ({reg['area_fraction'] * 100:.1f} % of the map)")
        for p in result.points:
            lines.append(f"  {p['label']}: g1 = {p['g1']:.5g}, zeta2 = {p['zeta2']:.4g} -> region "
                         f"{p['region']}, {'delay-independent stable' if p['delay_independent'] else 'not delay-independent'}")
        plotter = result
    if args.plot:
        plotter.plot(path=args.plot)
        out["plot"] = args.plot
        lines.append(f"figure written to {args.plot}")
    emit(args, out, "\n".join(lines))
    return 0


def _ranges(ranges) -> str:
    return ", ".join(f"[{lo:.6g}, {hi:.6g}]" for lo, hi in ranges) or "none"
