"""``tdsuspension stability`` and ``tdsuspension stability-map``: the paper's Section 3.

``stability`` analyses one loop (gain g, any delay): Theorem 1's classification, the sign
list and real roots of F, crossing frequencies with their critical delays, the stable
delay intervals, and the rightmost root at ``--tau`` from the independent spectral method.
With ``--model``/``--channel`` it analyses any vehicle with one or several delayed channels
(docs/stability.md), with two-sided delay and gain margins on ``--margins``; ``--chart X,Y`` draws the
spectral abscissa over two channel parameters.
``stability-map`` draws a parameter plane: ``g1-zeta2`` (the paper's Figure 3 / Table 2)
or ``g-tau`` (critical-delay curves, stable region, spectral abscissa).
"""

from __future__ import annotations

import math

import numpy as np

from .._validation import check_real
from ..errors import ParameterError
from ..limits import (DAMPING_RANGE, MAX_ABSCISSA_AXIS, MAX_CHART_AXIS, MAX_CHART_POINTS, MAX_DELAY, MAX_GAIN,
                      MAX_REGION_MAP_POINTS)
from ..models.paper import ACTUATORS, SENSORS
from ._common import (
    add_output_options,
    add_vehicle_options,
    emit,
    model_from_args,
    vehicle_from_args,
)
from ._model import add_channel_option, is_default_model, plant_from_args


#: Largest number of points per axis of a --chart (one eigenvalue problem per point).
MAX_CHANNEL_CHART_AXIS = 60

#: Range options of each plane: (name, default, unit).
_PLANE_OPTIONS = {
    "g-tau": (("g-min", -4e5, "N/m"), ("g-max", 4e5, "N/m"), ("tau-min", 0.0, "s"), ("tau-max", 1.0, "s")),
    "g1-zeta2": (("g1-min", -30.0, ""), ("g1-max", 30.0, ""), ("zeta2-min", 0.05, ""), ("zeta2-max", 3.0, "")),
}


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "stability", help="delay-dependent stability of the delayed loop (Section 3, Theorem 1)",
        description="Exact stability-switch analysis of D(s, tau) = P(s) + Q(s) e^{-s tau}: "
                    "sign list and real roots of F(omega) = |P(i omega)|^2 - |Q(i omega)|^2 "
                    "(Yang's discriminant sequence and a Sturm sequence), crossing "
                    "frequencies, critical delays, stable delay intervals and Theorem 1's "
                    "classification; the rightmost characteristic root at --tau comes from "
                    "an independent spectral method. With --model and --channel, any vehicle with one "
                    "or several delayed channels: one common delay is analysed exactly, distinct "
                    "delays by collocation checked by the argument principle. --margins adds the delay "
                    "and gain margins; --chart X,Y draws a stability chart over two channel parameters.")
    add_vehicle_options(p, model=True)
    fb = p.add_argument_group("delayed feedback f = g * y(t - tau)")
    fb.add_argument("--g", type=float, default=None, metavar="G",
                    help="gain of the model's only delayed channel, N/m (N s/m for velocity sensors); default "
                         "0 for the paper's model, the model's own with --model")
    fb.add_argument("--tau", type=float, default=None, metavar="T",
                    help="delay of that channel, s (>= 0); default 0, or the model's own with --model")
    fb.add_argument("--sensor", default="wheel_displacement", choices=sorted(SENSORS),
                    help="measured signal of the paper's model (default wheel_displacement)")
    fb.add_argument("--actuator", default="body_wheel", choices=sorted(ACTUATORS),
                    help="where the force acts in the paper's model (default body_wheel)")
    from ..models import PRESETS

    fb.add_argument("--model", default=None, metavar="NAME|FILE.toml",
                    help=f"any vehicle: a preset ({', '.join(PRESETS)}) or a model file; its channels' "
                         "gains and delays are the defaults (default: the paper's model, with --params)")
    add_channel_option(fb)
    ch = p.add_argument_group("stability chart over two channel parameters (with --model or --channel)")
    ch.add_argument("--chart", metavar="X,Y",
                    help="draw the spectral abscissa over two of g_NAME, tau_NAME (NAME a channel of the "
                         "model, e.g. tau_front,tau_rear or g_front,g_rear), stability boundary traced; or "
                         "'g,tau': the exact (g, tau) chart with critical-delay curves of a one-channel or "
                         "equal-delay loop (--chart-x the gains, --chart-y the delays)")
    ch.add_argument("--chart-x", metavar="LO:HI", help="range of X (default: 0 to twice the model's delay, or "
                                                      "+-2 times its gain)")
    ch.add_argument("--chart-y", metavar="LO:HI", help="range of Y (default as for X)")
    ch.add_argument("--chart-resolution", type=int, nargs=2, default=None, metavar=("NX", "NY"),
                    help=f"grid points (default 21 21, at most {MAX_CHANNEL_CHART_AXIS} each)")
    ch.add_argument("--chart-grids", action="store_true", help="include the grids in the JSON")
    p.add_argument("--margins", action="store_true",
                   help="also compute the two-sided delay and gain margins (common and per channel; "
                        "docs/stability.md); without it the JSON has delay_margin and gain_margin null")
    p.add_argument("--tau-max", type=float, default=None, metavar="T",
                   help="list critical delays up to T s (default: up to the last possible "
                        "stability switch)")
    add_output_options(p)
    p.set_defaults(run=run_stability)

    m = subparsers.add_parser(
        "stability-map", help="stability charts: (g, tau) of any one-channel or equal-delay loop, (g1, zeta2) "
                              "regions of the paper's model (Figure 3)",
        description="Parameter-plane stability charts. g1-zeta2: the paper's Figure 3, regions "
                    "by the sign list of F and its number of real roots (Table 2), "
                    "delay-independent region marked. g-tau: unstable-root count, "
                    "critical-delay curves with their crossing directions and spectral abscissa, for "
                    "the paper's model or any --model with one delayed channel (or several sharing one "
                    "delay). The paper's two optima are marked on its model unless --no-paper-points.")
    m.add_argument("--plane", required=True, choices=("g1-zeta2", "g-tau"),
                   help="which parameter plane")
    add_vehicle_options(m, model=True)
    m.add_argument("--model", default=None, metavar="NAME|FILE.toml",
                   help="with --plane g-tau: any vehicle with one delayed channel (or several with one common "
                        "delay; g is then a factor on their gains); --plane g1-zeta2 is the paper's model only")
    add_channel_option(m)
    m.add_argument("--chart-channel", default=None, metavar="NAME",
                   help="with --model: the channel whose gain is the g axis (the others at gain 0; default the "
                        "active channel, or the first)")
    fb = m.add_argument_group("feedback channel")
    fb.add_argument("--sensor", default="wheel_displacement", choices=sorted(SENSORS))
    fb.add_argument("--actuator", default="body_wheel", choices=sorted(ACTUATORS))
    r = m.add_argument_group("ranges (g-tau plane only)")
    for name, default, unit in _PLANE_OPTIONS["g-tau"]:
        r.add_argument(f"--{name}", type=float, default=None, metavar=name.split("-")[0].upper(),
                       help=f"{unit} (default {default:g})")
    r.add_argument("--abscissa-resolution", type=int, nargs=2, default=None,
                   metavar=("NG", "NT"),
                   help=f"grid of the spectral abscissa (default 48 48, at most "
                        f"{MAX_ABSCISSA_AXIS} each; 0 0 to skip)")
    r2 = m.add_argument_group("ranges (g1-zeta2 plane only)")
    for name, default, unit in _PLANE_OPTIONS["g1-zeta2"]:
        r2.add_argument(f"--{name}", type=float, default=None, metavar="X", help=f"default {default:g}")
    m.add_argument("--resolution", type=int, nargs=2, default=None, metavar=("NX", "NY"),
                   help="grid points along the horizontal and vertical axes "
                        f"(default 400 400 for g-tau, 61 41 for g1-zeta2; at most {MAX_CHART_AXIS} "
                        f"per axis and {MAX_CHART_POINTS:g} (g-tau) or {MAX_REGION_MAP_POINTS:g} "
                        "(g1-zeta2) in all)")
    m.add_argument("--mark", action="append", default=[], metavar="LABEL=X,Y",
                   help="mark a point (g,tau or g1,zeta2), repeatable")
    m.add_argument("--no-paper-points", action="store_true",
                   help="do not mark the paper's harmonic and random optima")
    m.add_argument("--grid", action="store_true", help="include the grids in the JSON")
    add_output_options(m)
    m.set_defaults(run=run_map)


def run_stability(args) -> int:
    if args.chart is None:
        for option in ("chart_x", "chart_y", "chart_resolution"):
            if getattr(args, option) is not None:
                raise ParameterError(f"--{option.replace('_', '-')} is not allowed without --chart")
        if args.chart_grids:
            raise ParameterError("--chart-grids is not allowed without --chart")
    if args.chart is not None:
        if args.margins:
            raise ParameterError("--margins is not allowed with --chart: the chart is drawn without the margins "
                                 "(run 'stability' without --chart for them)")
        if args.tau_max is not None:
            raise ParameterError("--tau-max is not allowed with --chart: it bounds the critical delays listed "
                                 "by the analysis, not the chart's axes (use --chart-x/--chart-y)")
        return _run_channel_chart(args)
    if args.model is not None or args.channels:
        return _run_plant_stability(args, _plant_from_stability_args(args))
    args.g = 0.0 if args.g is None else args.g
    args.tau = 0.0 if args.tau is None else args.tau
    model = model_from_args(args)
    # the paper's model: "model" keeps the vehicle's parameters and feedback, as before
    return _run_plant_stability(args, model.plant, model_record=model.to_dict())


def _plant_from_stability_args(args):
    return _model_plant(args, params_with="--model or --channel", sensor_with="--model or --channel")


def _model_plant(args, *, params_with: str, sensor_with: str, hint: str = ""):
    """The plant of ``--model`` (default the default model), refusing the paper's own
    options (``--params``, ``--sensor``, ``--actuator``) beside it; the messages say which
    options `params_with` / `sensor_with` they clash with, and `hint` what to do instead."""
    from ..models import DEFAULT_MODEL

    if args.params:
        raise ParameterError(f"--params is not allowed with {params_with}: a model file gives the whole "
                             "vehicle (see 'tdsuspension models --export NAME')")
    for option, default in (("sensor", "wheel_displacement"), ("actuator", "body_wheel")):
        if getattr(args, option) != default:
            raise ParameterError(f"--{option} {getattr(args, option)} is not allowed with {sensor_with}: "
                                 f"the model names each channel's sensor and actuator{hint}")
    if args.model is None:
        args.model = DEFAULT_MODEL
    return plant_from_args(args)


def _chart_range(text: str | None, option: str, name: str, plant) -> tuple[float, float]:
    kind, _, channel = name.partition("_")
    c = next(c for c in plant.channels if c.name == channel)
    if text is None:
        if kind == "tau":
            return 0.0, min(max(2.0 * c.delay, 0.1), MAX_DELAY)
        g = abs(c.gain) or 1e5
        return -2.0 * g, 2.0 * g
    lo_text, sep, hi_text = text.partition(":")
    try:
        lo, hi = float(lo_text), float(hi_text)
    except ValueError:
        lo = hi = math.nan
    if not sep or not (math.isfinite(lo) and math.isfinite(hi)) or not hi > lo:
        raise ParameterError(f"{option} = {text!r} is not allowed: must be LO:HI with finite numbers, HI > LO")
    if kind == "tau" and (lo < 0 or hi > MAX_DELAY):
        raise ParameterError(f"{option} = {text!r} is not allowed: delays must be within [0, {MAX_DELAY:g}] s")
    if kind == "g" and max(abs(lo), abs(hi)) > MAX_GAIN:
        raise ParameterError(f"{option} = {text!r} is not allowed: gains must be within +-{MAX_GAIN:g} "
                             "(see tdsuspension.limits)")
    return lo, hi


def _run_channel_chart(args) -> int:
    from ..stability.channel_chart import channel_chart, chart_parameters

    plant = _plant_from_stability_args(args)
    if args.chart.replace(" ", "") in ("g,tau", "g-tau"):
        return _run_gain_delay_chart(args, plant)
    names = [part.strip() for part in args.chart.split(",")]
    allowed = chart_parameters(plant)
    if len(names) != 2 or any(n not in allowed for n in names) or names[0] == names[1]:
        raise ParameterError(f"--chart = {args.chart!r} is not allowed: must be two different names X,Y out of "
                             f"{', '.join(allowed)}")
    nx, ny = args.chart_resolution or (21, 21)
    for value in (nx, ny):
        if not 2 <= value <= MAX_CHANNEL_CHART_AXIS:
            raise ParameterError(f"--chart-resolution {value} is not allowed: must be within "
                                 f"[2, {MAX_CHANNEL_CHART_AXIS}]")
    if args.chart_grids and not args.json:
        raise ParameterError("--chart-grids is not allowed without --json: the grids are part of the JSON output")
    (x0, x1), (y0, y1) = (_chart_range(args.chart_x, "--chart-x", names[0], plant),
                          _chart_range(args.chart_y, "--chart-y", names[1], plant))
    chart = channel_chart(plant, x=names[0], y=names[1], x_values=np.linspace(x0, x1, nx),
                          y_values=np.linspace(y0, y1, ny))
    out = chart.to_dict(grids=args.chart_grids)
    point = chart.point
    text = (f"{plant.name}: stability chart over {names[0]} in [{x0:g}, {x1:g}] and {names[1]} in "
            f"[{y0:g}, {y1:g}], {nx} x {ny} points, {chart.seconds:.2f} s\n"
            f"  stable fraction of the chart: {chart.stable_fraction:.3f}\n"
            f"  the model's values ({point['x']:g}, {point['y']:g}): "
            f"{'stable' if point['stable'] else 'unstable'}, spectral abscissa {point['spectral_abscissa']:.6g} 1/s")
    if args.plot:
        chart.plot(path=args.plot)
        out["plot"] = args.plot
        text += f"\nfigure written to {args.plot}"
    emit(args, out, text)
    return 0


def _run_gain_delay_chart(args, plant) -> int:
    """``stability --chart g,tau``: the (g, tau) chart of the model's one-channel or equal-delay loop."""
    from ..stability.charts import chart_loop, gain_delay_chart

    channels, kind = chart_loop(plant)
    equal = kind == "equal delays"
    one = channels[0]
    nx, ny = args.chart_resolution or ((11, 41) if equal else (81, 61))
    for value in (nx, ny):
        if not 2 <= value <= MAX_CHART_AXIS:
            raise ParameterError(f"--chart-resolution {value} is not allowed: must be within [2, {MAX_CHART_AXIS}]")
    if args.chart_grids and not args.json:
        raise ParameterError("--chart-grids is not allowed without --json: the grids are part of the JSON output")
    g_default = (-2.0, 2.0) if equal else (-2.0 * (abs(one.gain) or 1e5), 2.0 * (abs(one.gain) or 1e5))
    g0, g1 = _range_option(args.chart_x, "--chart-x", g_default, delay=False)
    t0, t1 = _range_option(args.chart_y, "--chart-y", (0.0, min(max(2.0 * one.delay, 1.0), MAX_DELAY)), delay=True)
    chart = gain_delay_chart(plant, g=np.linspace(g0, g1, nx), tau=np.linspace(t0, t1, ny),
                             abscissa_resolution=None if equal else (min(nx, 16), min(ny, 12)),
                             points=[("the model's loop", 1.0 if equal else one.gain, one.delay)])
    out = chart.to_dict(grids=args.chart_grids)
    text = _gain_delay_lines(chart, nx, ny, out)
    if args.plot:
        chart.plot(path=args.plot)
        out["plot"] = args.plot
        text += f"\nfigure written to {args.plot}"
    emit(args, out, text)
    return 0


def _range_option(text: str | None, option: str, default: tuple, *, delay: bool) -> tuple[float, float]:
    if text is None:
        return default
    lo_text, sep, hi_text = text.partition(":")
    try:
        lo, hi = float(lo_text), float(hi_text)
    except ValueError:
        lo = hi = math.nan
    if not sep or not (math.isfinite(lo) and math.isfinite(hi)) or not hi > lo:
        raise ParameterError(f"{option} = {text!r} is not allowed: must be LO:HI with finite numbers, HI > LO")
    if delay and (lo < 0 or hi > MAX_DELAY):
        raise ParameterError(f"{option} = {text!r} is not allowed: delays must be within [0, {MAX_DELAY:g}] s")
    if not delay and max(abs(lo), abs(hi)) > MAX_GAIN:
        raise ParameterError(f"{option} = {text!r} is not allowed: gains must be within +-{MAX_GAIN:g} "
                             "(see tdsuspension.limits)")
    return lo, hi


def _run_plant_stability(args, plant, *, model_record=None) -> int:
    from ..stability import analyze_stability

    result = analyze_stability(plant, tau_max=args.tau_max, margins=args.margins)
    out, text = result.to_dict(), result.summary()
    if model_record is not None:
        out["model"] = model_record
    if result.method != "one delay":
        from ..stability.torus import torus_test

        torus = torus_test(plant)
        out["delay_independence"] = torus.to_dict()
        word = {True: "yes, no delays put a root on the imaginary axis",
                False: "no, some delays put a root on the imaginary axis", None: f"undecided ({torus.reason})"}
        text += f"\n  delay independence (exact torus test): {word[torus.independent]}"
    if args.plot:
        if result.method == "spectral":
            raise ParameterError(f"--plot = {args.plot!r} is not allowed without --chart for model {plant.name!r}: "
                                 f"its {plant.n_dof} degrees of freedom are above the exact one-delay analysis "
                                 "whose crossings the figure draws (use --chart X,Y)")
        if result.method != "one delay":
            raise ParameterError(f"--plot = {args.plot!r} is not allowed without --chart for a loop with several "
                                 "active delayed channels (the delay axis of the figure is one channel's)")
        from ..plotting import plot_stability_analysis
        from ..stability import rightmost_roots
        from ..stability.spectrum import one_channel_delay_system

        exact = result.exact
        system = one_channel_delay_system(plant)
        channel = result.deciding_channel
        top = min(max(exact.tau_max, exact.switch_horizon, channel.delay, 0.1) * 1.2, MAX_DELAY)
        taus = np.linspace(0.0, top, 121)
        abscissa = [rightmost_roots(system, tau=t, count=2, bands=exact.gain_above_one).abscissa for t in taus]
        plot_stability_analysis(exact, path=args.plot, tau=taus, abscissa=abscissa)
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
        if sep and not label.strip():
            raise ParameterError(f"--mark {item!r} is not allowed: the label before '=' is empty "
                                 "(LABEL=X,Y, or X,Y for an unlabelled point)")
        marks.append((label if sep else rest, x, y))
    return marks


def _plane_ranges(args) -> dict[str, float]:
    """The range options of the chosen plane (defaults filled in, each checked on its own
    first); an option of the other plane is an error."""
    other = "g1-zeta2" if args.plane == "g-tau" else "g-tau"
    others = [name for name, _, _ in _PLANE_OPTIONS[other]]
    if other == "g-tau":
        others.append("abscissa-resolution")
    for name in others:
        if getattr(args, name.replace("-", "_")) is not None:
            raise ParameterError(f"--{name} is not allowed with --plane {args.plane}: it belongs to "
                                 f"--plane {other}")
    values = {}
    for name, default, _ in _PLANE_OPTIONS[args.plane]:
        given = getattr(args, name.replace("-", "_"))
        values[name] = check_real(f"--{name}", default if given is None else given)
    for axis in ("g", "tau") if args.plane == "g-tau" else ("g1", "zeta2"):
        lo, hi = values[f"{axis}-min"], values[f"{axis}-max"]
        if not hi > lo:
            raise ParameterError(f"--{axis}-max = {hi!r} is not allowed: must be > --{axis}-min = {lo!r}")
    if args.plane == "g-tau":
        for name in ("g-min", "g-max"):
            if abs(values[name]) > MAX_GAIN:
                raise ParameterError(f"--{name} = {values[name]!r} is not allowed: |g| must be <= "
                                     f"{MAX_GAIN:g} N/m (see tdsuspension.limits)")
        if values["tau-min"] < 0:
            raise ParameterError(f"--tau-min = {values['tau-min']!r} is not allowed: must be >= 0")
        if values["tau-max"] > MAX_DELAY:
            raise ParameterError(f"--tau-max = {values['tau-max']!r} is not allowed: must be <= "
                                 f"{MAX_DELAY:g} s (see tdsuspension.limits)")
    else:
        if values["zeta2-min"] <= 0:
            raise ParameterError(f"--zeta2-min = {values['zeta2-min']!r} is not allowed: must be > 0")
    return values


def _resolution(args, default: tuple[int, int], max_points: int) -> tuple[int, int]:
    nx, ny = args.resolution or default
    for value in (nx, ny):
        if not 2 <= value <= MAX_CHART_AXIS:
            raise ParameterError(f"--resolution {value} is not allowed: must be within [2, {MAX_CHART_AXIS}]")
    if nx * ny > max_points:
        raise ParameterError(f"--resolution {nx} {ny} is not allowed: {nx * ny} points, at most "
                             f"{max_points:g} (see tdsuspension.limits)")
    return nx, ny


def run_map(args) -> int:
    from ..paper.charts import PAPER_OPTIMA, damping_gain_map, gain_delay_chart

    plant = _map_plant(args)
    if args.grid and not args.json:
        raise ParameterError("--grid is not allowed without --json: the grids are part of the JSON output")
    ranges = _plane_ranges(args)
    params = vehicle_from_args(args) if plant is None else None
    marks = _parse_marks(args.mark)
    if args.plane == "g-tau":
        equal = plant is not None and _equal_delay_loop(plant, args.chart_channel)
        if equal:
            # g is a factor on the channels' gains: its own default range and resolution
            for name, default in (("g-min", -2.0), ("g-max", 2.0)):
                if getattr(args, name.replace("-", "_")) is None:
                    ranges[name] = default
        ng, nt = _resolution(args, (21, 200) if equal else (400, 400), MAX_CHART_POINTS)
        points = [] if args.no_paper_points or plant is not None else [
            (k, g, t) for k, (g, t) in PAPER_OPTIMA.items()]
        points += marks
        res = tuple(args.abscissa_resolution or (48, 48))
        if res != (0, 0):
            for value in res:
                if not 2 <= value <= MAX_ABSCISSA_AXIS:
                    raise ParameterError(f"--abscissa-resolution {value} is not allowed: must be within "
                                         f"[2, {MAX_ABSCISSA_AXIS}] (or 0 0 to skip)")
        grids = dict(g=np.linspace(ranges["g-min"], ranges["g-max"], ng),
                     tau=np.linspace(ranges["tau-min"], ranges["tau-max"], nt),
                     abscissa_resolution=None if res == (0, 0) else res, points=points)
        if plant is None:
            chart = gain_delay_chart(params, sensor=args.sensor, actuator=args.actuator, **grids)
        else:
            from ..stability.charts import gain_delay_chart as plant_chart

            chart = plant_chart(plant, channel=args.chart_channel, **grids)
        out = chart.to_dict(grids=args.grid)
        lines = [_gain_delay_lines(chart, ng, nt, out)]
        plotter = chart
    else:
        nx, ny = _resolution(args, (61, 41), MAX_REGION_MAP_POINTS)
        bounds = {"g1": MAX_GAIN / params.k1, "zeta2": DAMPING_RANGE[1] / math.sqrt(params.m_p * params.k2)}
        for name in ("g1-min", "g1-max", "zeta2-max"):
            limit = bounds[name.split("-")[0]]
            if abs(ranges[name]) > limit:
                raise ParameterError(
                    f"--{name} = {ranges[name]!r} is not allowed: must be within +-{limit:.6g} for this "
                    "vehicle (|g| <= 1e8 N/m, c2 <= 1e8 N s/m; see tdsuspension.limits)")
        zeta2_vehicle = params.nondimensional().zeta2
        points = [] if args.no_paper_points else [
            (k, g / params.k1, zeta2_vehicle) for k, (g, _) in PAPER_OPTIMA.items()]
        points += marks
        result = damping_gain_map(params, g1=np.linspace(ranges["g1-min"], ranges["g1-max"], nx),
                                  zeta2=np.linspace(ranges["zeta2-min"], ranges["zeta2-max"], ny),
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


def _map_plant(args):
    """The plant of ``stability-map --model`` (None: the paper's model from --params)."""
    from ..models import DEFAULT_MODEL

    uses_model = args.model is not None or args.channels or args.chart_channel is not None
    if not uses_model:
        return None
    if args.plane == "g1-zeta2":
        if not is_default_model(args.model) or args.channels or args.chart_channel:
            raise ParameterError(f"--model = {args.model!r} is not allowed with --plane g1-zeta2: its axes are the "
                                 f"paper's model's parameters ({DEFAULT_MODEL}); use --plane g-tau, or 'tdsuspension "
                                 f"stability --model {args.model} --chart X,Y'", parameter="model", value=args.model)
        return None
    plant = _model_plant(args, params_with="--model, --set or --channel", sensor_with="--model",
                         hint=" (choose the channel with --chart-channel)")
    if args.chart_channel is not None and args.chart_channel not in plant.channel_names:
        raise ParameterError(f"--chart-channel = {args.chart_channel!r} is not allowed for model {plant.name!r}: "
                             f"must be one of {', '.join(plant.channel_names)}", parameter="chart-channel",
                             value=args.chart_channel)
    return plant


def _equal_delay_loop(plant, channel) -> bool:
    from ..stability.charts import chart_loop

    return chart_loop(plant, channel)[1] == "equal delays"


def _gain_delay_lines(chart, ng: int, nt: int, out: dict) -> str:
    who = f"{chart.model}, channel{'s' if len(chart.channels) > 1 else ''} {', '.join(chart.channels)}: " \
        if chart.model else ""
    unit = chart.gain_unit or "times the model's gains"
    lines = [f"{who}(g, tau) chart, {ng} x {nt} points, exact part in {chart.seconds:.3f} s"]
    if chart.model:
        lines.append(f"  g in {unit}; {len(chart.curves)} critical-delay curve(s)")
    lines += [f"  stable fraction of the chart: {chart.stable_fraction:.3f}",
             "  stable at zero delay for g in: " + _ranges(out["stable_at_zero_delay_g_ranges"]),
             "  delay-independent stable for g in: " + _ranges(out["delay_independent_g_ranges"])]
    for p in chart.points:
        lines.append(f"  {p['label']}: g = {p['g']:g}, tau = {p['tau_s']:g} s -> "
                     f"{'stable' if p['stable'] else 'unstable'} ({p['unstable_roots']} unstable roots)")
    return "\n".join(lines)


def _ranges(ranges) -> str:
    return ", ".join(f"[{lo:.6g}, {hi:.6g}]" for lo, hi in ranges) or "none"
