"""``tdsuspension optimize`` and ``tdsuspension evaluate``: the paper's Section 4.

``optimize`` searches ``(g, tau)`` with the paper's adaptive PSO (or a baseline) on the
objective of Eq. (15) under the constraints of Eq. (19); ``evaluate`` gives that
objective, its terms and the constraints at one point.
"""

from __future__ import annotations

import sys

from .._validation import check_real
from ..errors import ParameterError
from ..optimize.baselines import METHODS
from ..optimize.measurement import DEFAULT_SPECTRUM, SPECTRA
from ..optimize.measurement import MEASUREMENTS as EVALUATORS
from ..optimize.space import DEFAULT_G_BOUNDS, DEFAULT_TAU_BOUNDS
from ..road import ISO8608_CLASSES
from ._common import add_output_options, add_vehicle_options, emit, vehicle_from_args
from .optimize_population import _design_space, _Progress, run_population

#: --road choices and the scenarios they stand for.
ROADS = {"harmonic": "paper-harmonic", "random": "paper-random"}


def _add_problem_options(p, *, population: bool = False) -> None:
    from ..models import DEFAULT_MODEL, PRESETS

    # population: the optimize parser (evaluate shares the rest)
    use = ("optimised with its declared objective on its one delayed channel, or on the channel "
           "variables --tune names" if population else
           "evaluated with its declared objective at --g/--tau (its one delayed channel) or --channel")
    p.add_argument_group("vehicle model").add_argument(
        "--model", default=DEFAULT_MODEL, metavar="NAME|FILE.toml",
        help=f"a preset ({', '.join(PRESETS)}) or a model file, {use}; default {DEFAULT_MODEL} (the "
             "paper's; --params and --z-max apply to it only, --set NAME=VALUE to any)")
    add_vehicle_options(p, model=True)
    prob = p.add_argument_group("problem")
    prob.add_argument("--road", required=not population, default=None, choices=tuple(ROADS),
                      help="harmonic: the paper's 0.05 sin(6.6 t) m (Table 3); random: the "
                           "paper's random road (Table 4, reconstructed), or an ISO 8608 road with --road-class")
    prob.add_argument("--road-seed", type=int, default=None, metavar="S",
                      help="random: seed of the road's phases (default 2021, the scenario's)")
    prob.add_argument("--road-class", default=None, choices=("paper",) + tuple(ISO8608_CLASSES),
                      help="random: ISO 8608 class (0.5-30 Hz, 300 lines; duration 20 s, settle 2 s, step "
                           "0.5 ms), or 'paper' for the paper's Table 4 road (default paper)")
    prob.add_argument("--speed", type=float, default=None, metavar="V",
                      help="with an ISO --road-class: vehicle speed, m/s, of the road's temporal spectrum and "
                           "of the wheelbase delays (default 20)")
    prob.add_argument("--evaluator", choices=tuple(EVALUATORS), default=None,
                      help="time: batched time simulation, window after the settle time "
                           "(the paper's method; the default for the paper's model); spectral: "
                           "exact steady state from the transfer function, on a random road from its "
                           "continuous spectrum or its sinusoids (--spectrum) (the default for other models)")
    prob.add_argument("--spectrum", choices=SPECTRA, default=None,
                      help="the spectral evaluator's road spectrum on a random road: continuous, the road's "
                           "PSD integrated (the exact stationary answer for the road's spectrum), or lines, the "
                           "sum of the realisation's sinusoids (exact for the very road the time evaluator "
                           f"simulates); default {DEFAULT_SPECTRUM}, as in a study file"
                           + (" (with --population: the study file's spectrum)" if population else "")
                           + " (docs/objective.md)")
    prob.add_argument("--z-max", type=float, default=None, metavar="M",
                      help="suspension working space of Eq. (16), m (default 0.1)")
    prob.add_argument("--force-limit", type=float, default=None, metavar="N",
                      help="actuator saturation |f| <= N, newtons (time evaluator only: the "
                           "saturated loop is nonlinear); default none")


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "optimize", help="optimise the feedback gain and delay (Section 4, Figure 5)",
        description="Adaptive-inertia-weight particle swarm (the paper's Eq. 20-21: 40 "
                    "particles, 100 iterations, l1 = l2 = 1.49445, w in [0.6, 0.9]) on the "
                    "fitness of Eq. (15) under the constraints of Eq. (19): RMS passenger "
                    "and body acceleration below the passive ones, suspension travel <= "
                    "z_max, tyre load <= static load, tau > 0, and closed-loop stability "
                    "(exact test; unstable particles are never simulated). Prints the best "
                    "(g, tau), its objective and terms, and the objective at the paper's "
                    "reported optimum. A progress bar goes to stderr when it is a terminal. "
                    "Exit code 1 if no feasible (stable) point was found.")
    _add_problem_options(p, population=True)
    rob = p.add_argument_group("robust design over a population")
    rob.add_argument("--population", metavar="STUDY.toml", default=None,
                     help="a study file (docs/studies.md): optimise the (g, tau) of its delayed "
                          "controller over its sampled vehicles, roads and speeds with the spectral "
                          "evaluator, every member stable; replaces --road and the vehicle options; "
                          "with --tune (default for a model with several channels: every g and tau) the "
                          "tuned channel variables, every member stable and within the model's constraints")
    rob.add_argument("--robust", default=None, metavar="CRITERION",
                     help="with --population: minimise the mean, quantile:Q (e.g. quantile:0.9) or "
                          "worst of the members' objective (default worst)")
    rob.add_argument("--max-violation", type=float, default=None, metavar="P",
                     help="with --population: the largest share of members allowed to be unstable (or outside "
                          "a constraint), 0 <= P < 1 (default 0: every member feasible); the criterion runs over "
                          "the feasible ones")
    rob.add_argument("--violation-probability", type=float, default=None, metavar="P",
                     help="with --population, or --tune / a model with several channels: the travel limits "
                          "and no lift-off hold where the probability that they are exceeded in the road's "
                          "window (duration - settle: the study's, or the scenario's 18 s) is at most P, "
                          "0 < P < 1 (e.g. 1e-3): the stationary Gaussian response's Rice crossing rate on a "
                          "random road (instead of the sum of the line amplitudes), the exact peak on the "
                          "harmonic road; the probabilities are reported (spectral evaluator)")
    s = p.add_argument_group("search")
    s.add_argument("--method", choices=tuple(METHODS), default="adaptive-pso",
                   help="adaptive-pso: the paper's (default); pso: constant inertia 0.7298; "
                        "de: scipy differential evolution (same budget)")
    s.add_argument("--particles", type=int, default=40, metavar="N", help="swarm size (default 40)")
    s.add_argument("--no-polish", dest="polish", action="store_false",
                   help="skip the local Nelder-Mead refinement after the search (the paper's "
                        "algorithm alone)")
    s.add_argument("--iterations", type=int, default=100, metavar="N",
                   help="iterations (default 100)")
    s.add_argument("--seed", type=int, default=0, metavar="S",
                   help="seed of the optimiser (default 0); the same seed gives the same result")
    s.add_argument("--g-bounds", type=float, nargs=2, default=list(DEFAULT_G_BOUNDS),
                   metavar=("LO", "HI"),
                   help=f"gain range, N/m (default {DEFAULT_G_BOUNDS[0]:g} {DEFAULT_G_BOUNDS[1]:g})")
    s.add_argument("--tau-bounds", type=float, nargs=2, default=list(DEFAULT_TAU_BOUNDS),
                   metavar=("LO", "HI"),
                   help=f"delay range, s (default {DEFAULT_TAU_BOUNDS[0]:g} {DEFAULT_TAU_BOUNDS[1]:g})")
    _add_channel_design_options(p, s)
    add_output_options(p)
    p.set_defaults(run=run_optimize)

    e = subparsers.add_parser(
        "evaluate", help="objective of Eq. (15) and constraints of Eq. (19) at one (g, tau)",
        description="Evaluate the paper's fitness (Eq. 15), its four weighted terms and every "
                    "constraint of Eq. (19) at one feedback gain and delay (with --model: the "
                    "model's declared objective and constraints at its channels' gains and delays), "
                    "with the time-domain or the exact spectral evaluator. The closed loop is checked "
                    "first (exact analysis): an unstable point is reported, not evaluated, "
                    "exit code 1.")
    _add_problem_options(e)
    pt = e.add_argument_group("point")
    pt.add_argument("--g", type=float, default=None, metavar="G",
                    help="feedback gain, N/m (required for a model with one delayed channel)")
    pt.add_argument("--tau", type=float, default=None, metavar="T",
                    help="feedback delay, s (required for a model with one delayed channel)")
    _add_channel_point_options(e, pt)
    add_output_options(e, plot=False)
    e.set_defaults(run=run_evaluate)


def _scenario(args):
    from ..scenarios import get_scenario

    if args.road is None:
        raise ParameterError("--road is required (harmonic or random), or --population STUDY.toml for a robust "
                             "design")
    if args.road_seed is not None and args.road != "random":
        raise ParameterError(f"--road-seed is not allowed with --road {args.road}: it belongs to --road random")
    # checked here: the scenario calls it `seed`, which is --seed (the optimiser's) in this command
    seed = None if args.road_seed is None else check_real("--road-seed", args.road_seed, integer=True,
                                                          nonnegative=True)
    if args.road_class not in (None, "paper"):
        from ..limits import MAX_SPEED
        from ..scenarios import iso8608_scenario

        if args.road != "random":
            raise ParameterError(f"--road-class is not allowed with --road {args.road}: it belongs to --road random")
        speed = 20.0 if args.speed is None else check_real("--speed", args.speed, positive=True, high=MAX_SPEED)
        return iso8608_scenario(args.road_class, float(speed), seed=2021 if seed is None else seed)
    if args.speed is not None:
        raise ParameterError(f"--speed = {args.speed!r} is not allowed without an ISO 8608 --road-class A-H: the "
                             "paper's roads are given in time")
    return get_scenario(ROADS[args.road], seed=seed)


def _speed_options(args, plant) -> dict:
    """``{"speed": V}`` of the wheelbase delays on an ISO road for a model whose contacts sit
    at several positions (the road's own speed), else nothing."""
    if args.speed is None or args.road_class in (None, "paper") or len({c.x for c in plant.contacts}) < 2:
        return {}
    return {"speed": float(args.speed)}


def _spectrum_options(args) -> dict:
    """``{"spectrum": ...}`` for the spectral evaluator (default :data:`DEFAULT_SPECTRUM`),
    nothing for the time evaluator (which refuses ``--spectrum``)."""
    if args.evaluator != "spectral":
        if args.spectrum is not None:
            # name the evaluator as the user chose it: typed, or the paper model's default
            chosen = (f"--evaluator {args.evaluator}" if not getattr(args, "evaluator_by_default", False)
                      else f"the {args.evaluator} evaluator, the paper's model's default")
            raise ParameterError(f"--spectrum {args.spectrum} is not allowed with {chosen}: it "
                                 "chooses the spectral evaluator's road spectrum; the time evaluator simulates "
                                 "the road's lines (use --evaluator spectral)")
        return {}
    return {"spectrum": DEFAULT_SPECTRUM if args.spectrum is None else args.spectrum}


def _is_paper(args) -> bool:
    from ._model import is_default_model

    return is_default_model(args.model)


def _plant_defaults(args) -> None:
    """The spectral evaluator by default, and no option of the paper's model, for a model file."""
    if args.evaluator is None:
        args.evaluator = "spectral"
    for option, value in (("--params", args.params), ("--z-max", args.z_max), ("--force-limit", args.force_limit)):
        if value is not None:
            raise ParameterError(f"{option} is not allowed with --model = {args.model!r}: it belongs to the "
                                 "paper's model; a model file declares its travel limits, and --set "
                                 "NAME=VALUE changes its parameters")


def _plant_problem(args) -> tuple:
    """(scenario, plant, no options) for a model other than the paper's."""
    from ..models import load_model

    _plant_defaults(args)
    plant = load_model(args.model).with_values(args.assignments)
    if len(plant.channels) != 1:
        raise ParameterError(f"--model = {args.model!r} is not allowed here: it has {len(plant.channels)} delayed "
                             f"channels ({', '.join(plant.channel_names) or 'none'}) and the optimiser takes "
                             "one; write a model file with one [[feedback]]")
    return _scenario(args), plant, {**_spectrum_options(args), **_speed_options(args, plant)}


def _problem(args) -> tuple:
    """(scenario, model, evaluator options): z_max, and the force limit (time evaluator only)."""
    from ..metrics import DEFAULT_Z_MAX
    from ..paper.vehicle import VehicleModel

    if not _is_paper(args):
        return _plant_problem(args)
    if args.evaluator is None:
        args.evaluator = "time"
        args.evaluator_by_default = True
    options = {"z_max": DEFAULT_Z_MAX if args.z_max is None else args.z_max}
    if args.force_limit is not None:
        if args.evaluator != "time":
            raise ParameterError(f"--force-limit is not allowed with --evaluator {args.evaluator}: a "
                                 "saturated loop is nonlinear; use --evaluator time")
        options["force_limit"] = args.force_limit
    options.update(_spectrum_options(args))
    return _scenario(args), VehicleModel(parameters=vehicle_from_args(args)), options


def _terms_lines(ev: dict) -> list[str]:
    lines = [f"  {'quantity':<24}{'RMS':>12}{'passive RMS':>14}{'ratio':>9}{'mu*ratio':>10}"]
    for name, term in ev["terms"].items():
        rms, ratio, passive = ev["rms"][name], ev["ratios"][name], ev["passive_rms"][name]
        # None: not evaluated (an unstable loop), or a passive reference that has no value
        passive_text = f"{'-':>14}" if passive is None else f"{passive:>14.5g}"
        if rms is None or ratio is None or term is None:
            rms_text = f"{'-':>12}" if rms is None else f"{rms:>12.5g}"
            lines.append(f"  {name:<24}{rms_text}{passive_text}{'-':>9}{'-':>10}")
        else:
            lines.append(f"  {name:<24}{rms:>12.5g}{passive_text}{ratio:>9.4f}{term:>10.5f}")
    return lines


def _evaluator_text(ev: dict) -> str:
    """``time`` or ``spectral, SPECTRUM spectrum``."""
    spectrum = ev.get("spectrum")
    return ev["evaluator"] + ("" if spectrum is None else f", {spectrum} spectrum")


def _point_line(label: str, ev: dict) -> str:
    j = ev["objective"]
    if not ev["constraints"]["stable"]:
        state = "the closed loop is UNSTABLE: not evaluated"
    else:
        state = "feasible" if ev["feasible"] else "INFEASIBLE: " + ", ".join(ev["violated"])
    j_text = "undefined" if j is None else f"{j:.8g}"
    return f"{label}: g = {ev['g']:.10g} N/m, tau = {ev['tau']:.10g} s, J = {j_text} ({state})"


def _finish_search(args, out: dict, lines: list[str], *, scenario, result) -> int:
    """The evaluation count, the convergence figure (``--plot``) and the report of a search;
    the exit code (1 where no feasible point was found)."""
    lines.append(f"{out['evaluations']} evaluations in {result.seconds:.2f} s")
    if args.plot:
        from ..plotting import plot_convergence

        plot_convergence([(scenario.name, result)], path=args.plot)
        out["plot"] = args.plot
        lines.append(f"figure written to {args.plot}")
    emit(args, out, "\n".join(lines))
    return 0 if result.feasible else 1


def run_optimize(args) -> int:
    from .._json import to_jsonable

    if args.population is not None:
        return run_population(args)
    if _channel_design(args):
        return _run_optimize_channels(args)
    from ..optimize.engine import run_feedback

    _refuse_population_options(args, ("--robust", "--max-violation", "--violation-probability"))
    scenario, model, options = _problem(args)
    show = not args.json and sys.stderr.isatty()
    progress = _Progress(args.iterations if args.iterations and args.iterations > 0 else 1, enabled=show)
    try:
        result = run_feedback(
            scenario, evaluator=args.evaluator, method=args.method, particles=args.particles,
            iterations=args.iterations, seed=args.seed, g_bounds=args.g_bounds,
            tau_bounds=args.tau_bounds, model=model, callback=progress,
            polish=args.polish, **options)
    finally:
        progress.close()
    out = to_jsonable(result.to_dict())
    out["force_limit"] = args.force_limit
    ev = out["evaluation"]
    out["stable"] = bool(ev["constraints"]["stable"])
    out["simulated"] = out["stable"] and result.evaluator == "time"
    lines = [f"road: {scenario.name}; evaluator: {_evaluator_text(ev)} ({ev['window']['kind']} window); "
             f"method: {result.method}, {result.search.particles} particles x "
             f"{result.search.iterations} iterations, seed {result.search.seed}",
             f"search box: g in [{args.g_bounds[0]:g}, {args.g_bounds[1]:g}] N/m, "
             f"tau in [{args.tau_bounds[0]:g}, {args.tau_bounds[1]:g}] s"
             + (f"; z_max = {options['z_max']:g} m" if "z_max" in options else f"; model {args.model}")
             + (f"; actuator force limit {args.force_limit:g} N" if args.force_limit is not None else ""),
             f"window: {ev['window_definition']}",
             _point_line("best", ev)]
    lines += _terms_lines(ev)
    if out["paper"] is not None:
        lines.append(_point_line("paper's optimum", out["paper"]))
    tau_low = float(args.tau_bounds[0])
    if result.feasible and result.tau - tau_low < 1e-3:
        note = ("the optimum lies on the lower delay bound (tau within 1 ms of it): on this road "
                "the delay does not help, and the best design is a plain undelayed feedback; "
                "raise the bound (e.g. --tau-bounds 0.01 2) for the best delayed design")
        out["note"] = note
        lines.append("note: " + note)
    if not result.feasible:
        lines.append("no feasible point was found (exit code 1): "
                     + (result.search.message or "every particle violated a constraint of Eq. (19)"))
    if result.polish is not None:
        lines.append(f"the search alone: g = {result.search.x[0]:.10g} N/m, tau = {result.search.x[1]:.10g} s, "
                     f"J = {result.search.cost:.8g}; local polish: {result.polish.evaluations} more "
                     f"evaluations from {len(result.polish.starts)} basin(s)"
                     + ("" if result.polish.improved else " (no improvement)"))
    return _finish_search(args, out, lines, scenario=scenario, result=result)


def _refuse_population_options(args, options) -> None:
    """Refuse the robust-design options among `options` given without --population."""
    values = {"--robust": args.robust, "--max-violation": args.max_violation,
              "--violation-probability": args.violation_probability}
    given = [(o, values[o]) for o in options if values[o] is not None]
    if given:
        option, value = given[0]
        raise ParameterError(f"{option} = {value!r} is not allowed without --population STUDY.toml: it "
                             "belongs to the robust design over a study's population")


def _comfort_lines(out: dict) -> list[str]:
    """ISO 2631-1 at the seat or driver point: the Annex C bands of a_w (W_k) and of the
    passive a_w are added to ``out["iso2631"]``; one line of text (the VDV needs time
    histories: 'simulate' gives it)."""
    import math

    from ..metrics import comfort_reaction

    iso = out.get("iso2631")
    if not iso or iso.get("a_w") is None or not math.isfinite(float(iso["a_w"])):
        return []
    iso["comfort"] = comfort_reaction(float(iso["a_w"]))
    passive = iso.get("passive_a_w")
    if passive is not None and math.isfinite(float(passive)):
        iso["passive_comfort"] = comfort_reaction(float(passive))
    return [f"ISO 2631-1 at {iso['output']}: a_w = {float(iso['a_w']):.4g} m/s^2 (Wk)"
            + ("" if passive is None else f", passive {float(passive):.4g} m/s^2") + f"; {', '.join(iso['comfort'])}"]


def run_evaluate(args) -> int:
    from ..optimize.engine import evaluate_point
    from ..plant import Plant

    if _channel_design(args):
        return _run_evaluate_channels(args)
    scenario, model, options = _problem(args)
    source = "command line"
    if args.g is None and args.tau is None and isinstance(model, Plant) and model.channels[0].gain != 0.0:
        # the model's declared loop, as simulate, compare and stability take it
        args.g, args.tau = model.channels[0].gain, model.channels[0].delay
        source = "model file" if str(args.model).lower().endswith(".toml") else "model preset"
    if args.g is None or args.tau is None:
        raise ParameterError("--g and --tau are required for a model with one delayed channel (the gain, N/m, "
                             "and the delay, s, of the point) when the model declares no gain")
    evaluation = evaluate_point(scenario, args.g, args.tau, evaluator=args.evaluator,
                                   model=model, **options)
    out = evaluation.to_dict(0)
    channel = {"name": "suspension", "g": float(args.g), "tau": float(args.tau)}
    if isinstance(model, Plant):
        c = model.channels[0]
        channel.update(name=c.name, sensor=str(c.sensor), actuator=c.actuator, gain_unit=c.gain_unit)
    out["loop"] = {"source": source, "channels": [channel]}
    out["scenario"] = scenario.name
    out["force_limit"] = args.force_limit
    out["stable"] = bool(evaluation.constraints["stable"][0])
    # as simulate: an unstable loop is never simulated; the spectral evaluator simulates nothing
    out["simulated"] = out["stable"] and evaluation.evaluator == "time"
    from .._json import to_jsonable

    margins = None
    if not _is_paper(args):
        from ..stability import stability_margins

        plant = model.with_channel(model.channel_names[0], gain=float(args.g), delay=float(args.tau))
        margins = stability_margins(plant, stable=out["stable"])
        out.update(margins.to_dict())
    comfort = _comfort_lines(out)
    text = to_jsonable(out)
    lines = [f"road: {scenario.name}; evaluator: {_evaluator_text(text)} ({text['window']['kind']} window)",
             f"window: {text['window_definition']}",
             _point_line("point", text)]
    lines += _terms_lines(text) + comfort
    c = text
    if not _is_paper(args):
        lines += [f"  {name}: peak {c['peaks'][output]:.4g} (limit {limit:.4g})"
                  if c["peaks"].get(output) is not None else f"  {name}: not evaluated"
                  for name, limit in c["limits"].items()
                  for output in [next(o for o in c["peaks"] if name.startswith(o))]]
    elif c["max_suspension_deflection"] is not None:
        lines.append(f"constraints: max |x_s - x_u| = {c['max_suspension_deflection']:.4g} m "
                     f"(z_max {c['z_max']:g}); max tyre load {c['max_tire_dynamic_load']:.4g} N "
                     f"(static {c['static_load']:.1f} N)")
    if margins is not None:
        lines.append(margins.summary())
    emit(args, out, "\n".join(lines))
    return 0 if out["stable"] else 1


# ---------------------------------------------------------------------------------------
# several delayed channels: --tune, --bounds, --channel
# ---------------------------------------------------------------------------------------
def _add_channel_design_options(parser, group) -> None:
    from ._model import add_channel_option

    group.add_argument("--tune", default=None, metavar="VAR[,VAR...]",
                       help="the channel variables to tune, e.g. g_front,tau_front,g_rear (g_NAME, tau_NAME of "
                            "the model's channels); the others keep the model's or --channel's values; default "
                            "every channel's g and tau for a model with several channels")
    group.add_argument("--bounds", action="append", default=[], metavar="VAR=LO:HI",
                       help="range of one tuned variable (repeatable); default --g-bounds for a gain, "
                            "--tau-bounds for a delay")
    add_channel_option(parser.add_argument_group("channels (models with several delayed channels)"))


def _add_channel_point_options(parser, group) -> None:
    from ._model import add_channel_option

    add_channel_option(group)


def _channel_design(args) -> bool:
    """Whether the command works on several channels: a model other than the paper's with
    several channels, or --tune/--bounds/--channel."""
    if getattr(args, "tune", None) is not None or getattr(args, "bounds", None) or args.channels:
        if _is_paper(args):
            raise ParameterError(f"{'--tune' if getattr(args, 'tune', None) is not None else '--bounds' if getattr(args, 'bounds', None) else '--channel'} "
                                 f"is not allowed with --model = {args.model!r}: the paper's model has one "
                                 "channel, set by --g-bounds/--tau-bounds (optimize) or --g/--tau (evaluate)")
        return True
    if _is_paper(args):
        return False
    from ..models import load_model

    return len(load_model(args.model).channels) > 1


def _channel_problem(args):
    """(scenario, plant) of a several-channel design: --set and --channel applied."""
    from ._model import plant_from_args

    _plant_defaults(args)
    if getattr(args, "g", None) is not None or getattr(args, "tau", None) is not None:
        from ..models import load_model

        names = load_model(args.model).channel_names
        if len(names) > 1:
            raise ParameterError(f"--model = {args.model!r} is not allowed here: it has {len(names)} delayed "
                                 f"channels ({', '.join(names)}) and --g/--tau set a model's only one; set each "
                                 "with --channel NAME:g=VALUE,tau=VALUE")
        raise ParameterError("--g/--tau are not allowed with --channel: --g and --tau are the shorthand for a "
                             "model's only channel; give its gain and delay in --channel")
    return _scenario(args), plant_from_args(args)


def _channels_line(ev: dict) -> str:
    return ", ".join(f"{name}: g = {c['g']:.10g}, tau = {c['tau']:.10g} s" for name, c in ev["channels"].items())


def _channel_state(ev: dict) -> str:
    if not ev["constraints"]["tau_positive"]:
        return "INFEASIBLE: a tuned delay is not > 0"
    if not ev["constraints"]["stable"]:
        note = (ev["stability"] or {}).get("note") or ""
        return "the closed loop is UNSTABLE: not evaluated" + (f" ({note})" if note else "")
    return "feasible" if ev["feasible"] else "INFEASIBLE: " + ", ".join(ev["violated"])


def _run_optimize_channels(args) -> int:
    from .._json import to_jsonable
    from ..optimize.engine import optimize
    from ..optimize.space import tunable_variables

    scenario, plant = _channel_problem(args)
    _refuse_population_options(args, ("--robust", "--max-violation"))
    peak = _peak_rule(args, scenario)
    if args.tune is None:
        tune = list(tunable_variables(plant))
    else:
        tune = [part.strip() for part in args.tune.split(",")]
    show = not args.json and sys.stderr.isatty()
    progress = _Progress(args.iterations if args.iterations and args.iterations > 0 else 1, enabled=show)
    try:
        space = _design_space(plant, tune, args)
        result = optimize(plant, road=scenario, tune=space, evaluator=args.evaluator, method=args.method,
                                   particles=args.particles, iterations=args.iterations, seed=args.seed,
                                   callback=progress, polish=args.polish, **({} if peak is None else {"peak": peak}),
                                   **_spectrum_options(args), **_speed_options(args, plant))
    finally:
        progress.close()
    out = to_jsonable(result.to_dict())
    ev = out["evaluation"]
    out["stable"] = bool(ev["constraints"]["stable"])
    out["simulated"] = out["stable"] and result.evaluator == "time"
    probabilities = _violation_lines(args, out, result, scenario, peak)
    box = ", ".join(f"{n} in [{lo:g}, {hi:g}]" for n, (lo, hi) in out["bounds"].items())
    j = ev["objective"]
    lines = [f"road: {scenario.name}; model {plant.name}; evaluator: {_evaluator_text(ev)} "
             f"({ev['window']['kind']} window); method: {result.search.method}, {result.search.particles} "
             f"particles x {result.search.iterations} iterations, seed {result.search.seed}",
             f"window: {ev['window_definition']}",
             f"tuned: {box}",
             f"best: {_channels_line(ev)}; J = {'undefined' if j is None else f'{j:.8g}'} ({_channel_state(ev)})"]
    lines += _terms_lines(ev)
    lines += probabilities
    if ev["stability"] is not None:
        lines.append(f"stability: {ev['stability']['method']}")
    if not result.feasible:
        lines.append("no feasible point was found (exit code 1): "
                     + (result.search.message or "every particle violated a constraint"))
    return _finish_search(args, out, lines, scenario=scenario, result=result)


def _peak_rule(args, scenario):
    """The travel and lift-off rule of ``--violation-probability P``: on a random road the
    level exceeded with probability P in the scenario's window (Rice), None otherwise (the
    line bound; on the harmonic road the exact peak, exceeded with probability 0 or 1)."""
    from ..optimize.measurement import ExceedanceBound
    from ..studies.robust import check_violation_probability

    probability = check_violation_probability(args.violation_probability, option="--violation-probability")
    if probability is None:
        return None
    if args.evaluator != "spectral":
        raise ParameterError(f"--violation-probability = {args.violation_probability!r} is not allowed with "
                             f"--evaluator {args.evaluator}: the time evaluator measures the peaks of its own run; "
                             "the probability rule belongs to the spectral evaluator (--evaluator spectral)")
    if getattr(scenario.road, "kind", None) != "random":
        return None
    return ExceedanceBound(probability, scenario.duration - scenario.settle)


def _violation_lines(args, out: dict, result, scenario, peak) -> list[str]:
    """``violation_probability`` and, on a random road, each travel or lift-off limit's
    probability of being exceeded at the best design (into `out`); the text's lines."""
    if args.violation_probability is None:
        return []
    out["violation_probability"] = float(args.violation_probability)
    if peak is None:
        out["probabilities"] = None
        return [f"travel and lift-off: the exact peak of the {scenario.road.kind} road (exceeded with probability "
                f"0 or 1, allowed {args.violation_probability:g})"]
    import numpy as np

    from ..metrics import RideObjective
    from ..optimize.measurement import SpectralMeasurement

    plant = result.space.plant
    constraints = [c for c in RideObjective.for_plant(plant).constraints if c.kind == "peak"]
    gains, delays = result.space.channel_values(np.asarray(result.x, dtype=float)[None, :])
    found = None
    if out["stable"] and constraints:
        found = SpectralMeasurement(road=scenario.road, peak=peak, **_spectrum_options(args),
                                    **_speed_options(args, plant)).exceedance(
            plant, gains, delays, limits={c.output: c.limit for c in constraints})
    out["probabilities"] = None if found is None else {c.name: float(found[c.output][0]) for c in constraints}
    if found is None:
        return []
    text = ", ".join(f"{name} {p:.3g}" for name, p in out["probabilities"].items())
    return [f"P(limit exceeded within {peak.duration:g} s) at the best design: {text} "
            f"(allowed {peak.probability:g})"]


def _run_evaluate_channels(args) -> int:
    import numpy as np

    from .._json import to_jsonable
    from ..optimize.evaluation import build_evaluator
    from ..optimize.space import DesignSpace
    from ..stability import stability_margins

    scenario, plant = _channel_problem(args)
    ev = build_evaluator(plant, scenario, tune=DesignSpace.fixed(plant), evaluator=args.evaluator,
                         **_spectrum_options(args), **_speed_options(args, plant))
    evaluation = ev.evaluate(np.empty((1, 0)))
    out = evaluation.to_dict(0)
    del out["tuned"]
    out["scenario"] = scenario.name
    out["stable"] = bool(evaluation.constraints["stable"][0])
    out["simulated"] = out["stable"] and evaluation.evaluator == "time"
    margins = stability_margins(plant, stable=out["stable"])
    out.update(margins.to_dict())
    comfort = _comfort_lines(out)
    text = to_jsonable(out)
    j = text["objective"]
    lines = [f"road: {scenario.name}; model {plant.name}; evaluator: {_evaluator_text(text)} "
             f"({text['window']['kind']} window)",
             f"window: {text['window_definition']}",
             f"point: {_channels_line(text)}; J = {'undefined' if j is None else f'{j:.8g}'} "
             f"({_channel_state(text)})"]
    lines += _terms_lines(text) + comfort
    lines += [f"  {name}: peak {text['peaks'][output]:.4g} (limit {limit:.4g})"
              if text["peaks"].get(output) is not None else f"  {name}: not evaluated"
              for name, limit in text["limits"].items()
              for output in [next(o for o in text["peaks"] if name.startswith(o))]]
    if text["stability"] is not None:
        lines.append(f"stability: {text['stability']['method']}")
    lines.append(margins.summary())
    emit(args, out, "\n".join(lines))
    return 0 if out["stable"] else 1

