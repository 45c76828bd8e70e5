"""``tdsuspension simulate``: time simulation on a road, ride metrics (the paper's Figure 6)."""

from __future__ import annotations

import numpy as np

from ..controllers import CONTROLLERS
from ..paper import backstepping as _backstepping  # noqa: F401  (registers the controller 'backstepping')
from ..models.paper import ACTUATORS, SENSORS
from ..errors import ParameterError
from ._common import add_output_options, add_vehicle_options, emit, vehicle_from_args
from ._road import add_road_options, road_choice


#: How the run's arguments are called in messages and notes.
_OPTION_NAMES = {"duration": "--duration", "settle": "--settle", "start": "--start", "tau": "--tau"}


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "simulate", help="time simulation on a road with ride metrics (Figure 6)",
        description="Simulate a vehicle (the paper's seat-body-wheel model, or any --model) on a road "
                    "with the paper's linear "
                    "function equivalent excitation (first-order hold, exact matrix "
                    "exponential, delayed signal interpolated from the stored history; "
                    "--hold cubic for a fourth-order cubic Hermite hold). "
                    "Prints RMS and peak of passenger and body acceleration, suspension "
                    "deflection and tyre dynamic load over the window after --settle, the "
                    "ISO 2631-1 evaluation and the constraints of Eq. (16)-(18). The closed "
                    "loop is checked first (exact stability analysis for the delayed "
                    "feedback, eigenvalues for the others): an unstable loop is reported and "
                    "not simulated, exit code 1 (also if a run leaves the numerical safety "
                    "bound).")
    add_vehicle_options(p, model=True)
    ctl = p.add_argument_group("controller")
    ctl.add_argument("--controller", choices=tuple(CONTROLLERS), default=None,
                     help="passive suspension, the delayed feedback f = g x_u(t - tau), or a "
                          "comparison controller (backstepping, skyhook, skyhook-semiactive, lqr: "
                          "gains tuned for the vehicle on the paper's roads, see 'tdsuspension compare'); "
                          "default: the vehicle's declared loop -- with --model its delayed channels at "
                          "their declared gains and delays (or those of --g/--tau/--channel), delay if any "
                          "gain is not zero, else passive; without --model passive")
    ctl.add_argument("--force-limit", type=float, metavar="N",
                     help="actuator saturation |f| <= N, active controllers only (default none)")
    ctl.add_argument("--g", type=float, metavar="G",
                     help="feedback gain, N/m; give --g and --tau together (default for the "
                          "paper's harmonic and random roads: the paper's optimum; with --model the "
                          "model's declared value)")
    ctl.add_argument("--tau", type=float, metavar="T",
                     help="feedback delay, s; give --g and --tau together (default for the "
                          "paper's harmonic and random roads: the paper's optimum; with --model the "
                          "model's declared value)")
    ctl.add_argument("--sensor", choices=sorted(SENSORS), default=None,
                     help="delay only: measured signal (default wheel_displacement)")
    ctl.add_argument("--actuator", choices=sorted(ACTUATORS), default=None,
                     help="delay only: where the force acts (default body_wheel)")
    from ..models import PRESETS
    from ._model import add_channel_option

    ctl.add_argument("--model", default=None, metavar="NAME|FILE.toml",
                     help=f"any vehicle: a preset ({', '.join(PRESETS)}) or a model file (default: the "
                          "paper's model with its options); --g/--tau set its only delayed channel, "
                          "--channel each one, --set its named parameters; its outputs by name; "
                          "by default its declared loop runs (see --controller); "
                          "controllers passive, delay, skyhook, skyhook-semiactive and lqr (per actuator "
                          "of its delayed channels, the gains of 'compare --model'; --force-limit bounds "
                          "each actuator's whole force), backstepping on the paper's preset only")
    add_channel_option(ctl)
    add_road_options(p)
    run_group = p.add_argument_group("simulation")
    run_group.add_argument("--duration", type=float, metavar="S",
                           help="simulated time, s (default: harmonic 20, random 20, bump: 4 s past its end, "
                                "at least 5, and never before its end; file: its length, at most)")
    run_group.add_argument("--settle", type=float, metavar="S",
                           help="metrics window starts here, s, before --duration (default: harmonic 10, "
                                "random 2, bump/file 0); a note says when it starts inside the start-up "
                                "transient (five time constants of the loop's slowest root)")
    run_group.add_argument("--dt", type=float, metavar="S",
                           help="step, s (default 0.001); it must resolve the road: omega_max * dt "
                                "<= 1 for its fastest sine (bump, file: the band holding 99 %% of the "
                                "road velocity's variance); a note warns when it does not resolve the "
                                "delayed loop's slowly decaying roots (|s| dt > 1)")
    run_group.add_argument("--hold", choices=("linear", "cubic"), default="linear",
                           help="input hold on each step: linear (the paper's method, default; "
                                "error O(dt^2)) or cubic (Hermite from values and rates, error "
                                "O(dt^4): about ten times longer steps for the same accuracy)")
    run_group.add_argument("--z-max", type=float, default=None, metavar="M",
                           help="suspension working space of Eq. (16), m (default 0.1)")
    add_output_options(p)
    p.add_argument("--csv", metavar="FILE", help="write the time histories to a CSV file")
    p.set_defaults(run=run)


def _road_and_defaults(args):
    """(road, scenario name, default duration, default settle, paper optimum)."""
    choice = road_choice(args)
    return choice.road, choice.name, choice.duration, choice.settle, choice.paper_optimum


def _run_window(args):
    """(road, scenario, duration, settle, paper optimum, dt, window notes) from the road and
    window options; a run whose numbers would mean nothing is refused before anything is
    computed."""
    from ..scenarios import check_window
    from ..simulation import check_step

    road, scenario, duration, settle, optimum = _road_and_defaults(args)
    duration = duration if args.duration is None else args.duration
    settle = settle if args.settle is None else args.settle
    dt = 1e-3 if args.dt is None else args.dt
    notes = check_window(road, duration=duration, settle=settle, names=_OPTION_NAMES)
    check_step(road, dt, duration=duration, name="--dt")
    return road, scenario, duration, settle, optimum, dt, notes


def _write_csv(path: str, result) -> None:
    names = list(result.outputs)
    data = np.column_stack([result.time, result.road] + [result.outputs[n][0] for n in names])
    header = ",".join(["time", "road_displacement"] + names)
    try:
        np.savetxt(path, data, delimiter=",", header=header, comments="", fmt="%.10g")
    except OSError as exc:
        raise ParameterError(f"--csv = {path!r} is not allowed: cannot write the file ({exc.strerror})") from None


def _controller_options(args, optimum) -> tuple:
    """(g, tau) for the delayed feedback (None for the others), checked against --controller."""
    given = [name for name in ("g", "tau") if getattr(args, name) is not None]
    if args.controller == "passive" and args.force_limit is not None:
        raise ParameterError("--force-limit is not allowed with --controller passive: it has no actuator")
    if args.controller != "delay":
        for name in ("sensor", "actuator"):
            if getattr(args, name) is not None:
                raise ParameterError(f"--{name} is not allowed with --controller {args.controller}: "
                                     "it belongs to --controller delay")
        if given:
            hint = "use --controller delay" if args.controller == "passive" else "it belongs to --controller delay"
            raise ParameterError(f"--{given[0]} is not allowed with --controller {args.controller}: {hint}")
        return None, None
    if len(given) == 1:
        missing = "tau" if given == ["g"] else "g"
        raise ParameterError(
            f"--{given[0]} without --{missing} is not allowed with --controller delay: give both "
            "(or neither, for the paper's optimum on its harmonic and random roads)")
    if not given:
        channel = [f"--{k}" for k in ("sensor", "actuator") if getattr(args, k) is not None]
        if channel:
            raise ParameterError(
                f"{' and '.join(channel)} without --g and --tau is not allowed: the paper's optimum is "
                "for the wheel displacement fed back between body and wheel; give --g and --tau")
        if optimum is None:
            raise ParameterError(
                "--g and --tau are required with --controller delay on this road (neither is given); "
                "only the paper's harmonic and random roads have default values")
        return optimum
    return args.g, args.tau


def _unstable_output(args, head: dict, stability) -> int:
    """The closed loop is not asymptotically stable: report it, simulate nothing, exit 1."""
    from ..metrics import RIDE_QUANTITIES

    none = {q: None for q in RIDE_QUANTITIES}
    title = head.pop("title")
    out = {"stable": False, "simulated": False, "bounded": None, "rms": dict(none), "peak": dict(none),
           **head, "diverged_at": None}
    emit(args, out, title + f"\nthe closed loop is UNSTABLE ({stability.root_text(4)}, by "
                    f"{stability.method}); not simulated")
    return 1


#: Options of the paper's model that a --model run refuses, by destination: (option, default).
_PAPER_ONLY = {"params": ("--params", None), "sensor": ("--sensor", None), "actuator": ("--actuator", None),
               "z_max": ("--z-max", None)}


def _plant_controller(args, plant, scenario: str, road, optimum):
    """(controller, plant with its channels set) of a ``--model`` run: the delayed feedback on
    the model's channels (the paper's optimum on its preset and roads when no gain is given),
    or a state-feedback law with the gains ``compare --model`` uses."""
    import math

    from ..controllers import controller_for
    from ..models import DEFAULT_MODEL
    from ..models.paper import paper_parameters
    from ..tuning import tuned_controller
    from .compare import _paper_vehicle

    name = args.controller
    paper = paper_parameters(plant) is not None
    given = [f"--{k}" for k in ("g", "tau") if getattr(args, k) is not None] + (["--channel"] if args.channels else [])
    if name == "backstepping" and not paper:
        raise ParameterError(f"--controller backstepping is not allowed with --model {args.model}: it is derived "
                             f"for the paper's {DEFAULT_MODEL} model only")
    if name == "passive":
        for channel in plant.channel_names:
            plant = plant.with_channel(channel, gain=0.0)
        return controller_for("passive"), plant
    if name == "delay":
        declared = any(c.gain != 0.0 for c in plant.channels)
        if paper and not declared and optimum is not None:
            plant = plant.with_channel(plant.channel_names[0], gain=optimum[0], delay=optimum[1])
        elif not declared:
            raise ParameterError(
                f"--controller delay is not allowed with --model {args.model} without gains: the model declares "
                f"none for its delayed channels ({', '.join(plant.channel_names) or 'none'}); give --channel "
                "NAME:g=VALUE,tau=VALUE" + (" or --g and --tau" if len(plant.channels) == 1 else ""))
        return None, plant
    limit = math.inf if args.force_limit is None else args.force_limit
    try:
        controller = tuned_controller(name, scenario=scenario, model=_paper_vehicle(plant) if paper else None,
                                    plant=plant, road=road, force_limit=limit)
    except ParameterError as exc:
        raise _baseline_refusal(args, exc) from None
    return controller, controller.closed_loop_plant(plant)


def _baseline_refusal(args, exc: ParameterError) -> ParameterError:
    """A baseline that cannot be tuned for the vehicle, said of the options as typed."""
    _, sep, why = str(exc).partition("): ")
    if sep and " (plant): " in str(exc):
        given = " ".join([f"--model {args.model}"] + [f"--set {a}" for a in getattr(args, "assignments", None) or []])
        return ParameterError(f"--controller {args.controller} is not allowed with {given}: {why}",
                              parameter="controller", value=args.controller)
    given = [f"--params {args.params}"] if getattr(args, "params", None) else []
    given += [f"--set {a}" for a in getattr(args, "assignments", None) or []]
    if "baseline is not allowed for this vehicle" not in str(exc) or not sep or not given:
        return exc
    return ParameterError(f"--controller {args.controller} is not allowed with {' '.join(given)}: {why}",
                          parameter="controller", value=args.controller)


def _check_plant_controller_options(args) -> None:
    """The ``--model`` refusals that need no model: options of another controller."""
    name = args.controller
    given = [f"--{k}" for k in ("g", "tau") if getattr(args, k) is not None] + (["--channel"] if args.channels else [])
    if name == "passive" and given:
        raise ParameterError(f"{given[0]} is not allowed with --controller passive: use --controller delay")
    if name == "passive" and args.force_limit is not None:
        raise ParameterError("--force-limit is not allowed with --controller passive: it has no actuator")
    if name not in ("passive", "delay"):
        if given:
            raise ParameterError(f"{given[0]} is not allowed with --controller {name}: it belongs to --controller "
                                 "delay")


def _plant_history(args, plant, road):
    """At rest, or on a measured profile in static equilibrium on its first sample
    (:func:`tdsuspension.comparison.start_history`)."""
    from ..comparison import start_history

    return start_history(road)


def _plant_comfort(plant, result, settle: float):
    """(ISO 2631-1 metrics at the plant's seat or driver point, or None; a note when the
    point is not a seat: the model has none, and the body's vertical acceleration stands for
    the floor)."""
    from ..metrics import comfort_output, iso2631, seat_output

    try:
        signal = comfort_output(plant)
    except ParameterError:
        return None, f"no ISO 2631-1 comfort: model {plant.name!r} has no vertical acceleration output"
    note = None if seat_output(plant) is not None else (
        f"ISO 2631-1 at {signal}: model {plant.name!r} has no seat or driver node, so its most-weighted "
        "vertical acceleration stands for the seat")
    return iso2631(result, signal=signal, settle=settle), note


def _plant_run(args) -> int:
    """``simulate --model``: any plant through :func:`simulate`, outputs by name."""
    from ..comparison import output_units
    from ..controllers import plant_loop_stability
    from ..models import DEFAULT_MODEL
    from ..scenarios import transient_note
    from ..simulation import simulate
    from ._model import plant_from_args

    for dest, (option, default) in _PAPER_ONLY.items():
        if getattr(args, dest, None) != default:
            raise ParameterError(f"{option} is not allowed with --model or --channel: it belongs to the paper's "
                                 "model (a model file gives the whole vehicle, its channels and outputs)")
    typed = args.g is not None or args.tau is not None or bool(args.channels)
    if args.controller is None and typed:
        args.controller = "delay"
    _check_plant_controller_options(args)
    road, scenario, duration, settle, optimum, dt, notes = _run_window(args)
    if args.model is None:
        args.model = DEFAULT_MODEL
    vehicle = plant_from_args(args)
    declared = any(c.gain != 0.0 for c in vehicle.channels)
    if args.controller is None:
        args.controller = "delay" if declared else "passive"
        _check_plant_controller_options(args)
    source = (("passive" if args.controller == "passive" else "none") if args.controller != "delay"
              else "command line" if typed
              else ("model file" if args.model.lower().endswith(".toml") else "model preset") if declared
              else "paper optimum")
    controller, plant = _plant_controller(args, vehicle, scenario, road, optimum)
    # the closed loop's verdict and rightmost roots, for the notes on the window and the step
    stability = (plant_loop_stability(plant, controller="delay") if controller is None
                 else controller.plant_stability(plant))
    limits = None if args.force_limit is None else {c.name: args.force_limit for c in plant.channels}
    law = None
    if controller is not None and args.controller != "passive":
        law = controller.plant_force_law(plant)
    history = _plant_history(args, plant, road)
    result = simulate(plant, road, duration=duration, dt=dt, hold=args.hold, keep_states=False,
                      force_limits=None if law is not None else limits, force_law=law, history=history)
    head = {"model": plant.name, "controller": args.controller,
            "channels": [{"name": c.name, "g": c.gain, "tau": c.delay, "gain_unit": c.gain_unit}
                         for c in plant.channels],
            "loop": {"source": source, "channels": [
                {"name": c.name, "g": c.gain, "tau": c.delay, "sensor": str(c.sensor), "actuator": c.actuator,
                 "gain_unit": c.gain_unit} for c in plant.channels if c.gain != 0.0 and args.controller == "delay"]},
            "force_limit": args.force_limit, "scenario": scenario, "road": road.to_dict(),
            "stability_method": result.stability_method[0], "closed_loop_stability": stability.to_dict(),
            "duration": duration, "dt": dt, "hold": args.hold}
    if controller is not None and args.controller != "passive":
        head["controller_parameters"] = controller.plant_parameters(plant)
    title = f"model: {plant.name}; road: {scenario}; controller: {args.controller}"
    if controller is not None and controller.describe(plant):
        title += f" ({controller.describe(plant)})"
    text = [title]
    text += [f"  channel {c.name}: g = {c.gain:g} {c.gain_unit}, tau = {c.delay:g} s" for c in plant.channels
             if c.gain != 0.0 or args.controller == "delay"]
    if not result.simulated[0]:
        out = {"stable": False, "simulated": False, "bounded": None, "rms": None, "peak": None, **head,
               "diverged_at": None}
        emit(args, out, "\n".join(text) + f"\nthe closed loop is UNSTABLE ({stability.root_text(4)}, by the "
             f"{result.stability_method[0]} analysis); not simulated")
        return 1
    delay = max((c.delay for c in plant.channels if c.gain != 0.0), default=0.0)
    transient = transient_note(road, duration=duration, settle=settle, decay_rate=-stability.spectral_abscissa,
                               delay=delay, names=_OPTION_NAMES)
    notes += [transient] if transient else []
    resolution = stability.resolution_note(dt, args.hold)
    if resolution:
        notes.insert(0, resolution)
    window = result.time >= settle - 1e-12
    bounded = bool(result.bounded[0])
    rms = {n: float(np.sqrt(np.mean(y[0, window] ** 2))) for n, y in result.outputs.items()}
    peak = {n: float(np.max(np.abs(y[0, window]))) for n, y in result.outputs.items()}
    comfort, point_note = _plant_comfort(plant, result, settle)
    out = {"stable": True, "simulated": True, "bounded": bounded, "rms": rms, "peak": peak, **head,
           "diverged_at": None if bounded else float(result.diverged_at[0]), "notes": notes,
           "iso2631": None if comfort is None else {**comfort.to_dict(0), "seat": point_note is None}}
    if resolution:
        out["note"] = resolution
    curves = [(args.controller, result)]
    passive_rms = None
    if args.controller != "passive":
        open_loop = plant.with_channels(gains=np.zeros(len(plant.channels)))
        passive = simulate(open_loop, road, duration=duration, dt=dt, hold=args.hold, keep_states=False,
                           history=_plant_history(args, open_loop, road))
        passive_rms = {n: float(np.sqrt(np.mean(y[0, window] ** 2))) for n, y in passive.outputs.items()}
        passive_comfort, _ = _plant_comfort(open_loop, passive, settle)
        out["passive"] = {"rms": passive_rms,
                          "peak": {n: float(np.max(np.abs(y[0, window]))) for n, y in passive.outputs.items()},
                          "iso2631": None if passive_comfort is None else passive_comfort.to_dict(0)}
        curves.insert(0, ("passive", passive))
    text.append(f"simulated {duration:g} s with dt = {dt:g} s ({args.hold} hold); metrics over "
                f"[{settle:g}, {duration:g}] s")
    text += ["note: " + n for n in notes]
    if not bounded:
        text.append(f"the closed loop DIVERGED at t = {result.diverged_at[0]:.4g} s (numerical safety net)")
    else:
        text.append(f"  {'output':<28}{'RMS':>12}{'peak':>12}" + ("   passive RMS" if passive_rms else ""))
        text += [f"  {n:<28}{rms[n]:>12.5g}{peak[n]:>12.5g}" + (f"{passive_rms[n]:>14.5g}" if passive_rms else "")
                 for n in rms]
        if comfort is not None:
            text.append(comfort.summary())
        if point_note:
            text.append(f"note: {point_note}")
    if args.csv:
        names = list(result.outputs)
        data = np.column_stack([result.time] + [result.outputs[n][0] for n in names])
        try:
            np.savetxt(args.csv, data, delimiter=",", header=",".join(["time"] + names), comments="", fmt="%.10g")
        except OSError as exc:
            raise ParameterError(f"--csv = {args.csv!r} is not allowed: cannot write the file ({exc.strerror})") from None
        out["csv"] = args.csv
        text.append(f"time histories written to {args.csv}")
    if args.plot:
        from ..plotting import plot_time_histories

        shown = tuple(plant.objective.to_dict()) + tuple(o.name for o in plant.outputs
                                                         if o.quantity == "actuator_force")
        plot_time_histories(curves, quantities=shown, units=output_units(plant), titles={}, path=args.plot,
                            title=title, panel_height=1.9)
        out["plot"] = args.plot
        text.append(f"figure written to {args.plot}")
    emit(args, out, "\n".join(text))
    return 0 if bounded else 1


def run(args) -> int:
    import math

    if args.model is not None or args.channels:
        return _plant_run(args)
    if args.controller is None:
        args.controller = "passive"     # the paper's model declares no loop

    from ..controllers import controller_for
    from ..comparison import _design_notes
    from ..metrics import DEFAULT_Z_MAX, ride_metrics, ride_report
    from ..tuning import tuned_controller
    from ..paper.vehicle import VehicleModel
    from ..scenarios import transient_note

    road, scenario, duration, settle, optimum, dt, notes = _run_window(args)
    z_max = DEFAULT_Z_MAX if args.z_max is None else args.z_max
    g, tau = _controller_options(args, optimum)
    model = VehicleModel(parameters=vehicle_from_args(args))
    channel = {k: getattr(args, k) for k in ("sensor", "actuator") if getattr(args, k) is not None}
    try:
        controller = tuned_controller(args.controller, scenario=scenario, model=model, road=road, g=g, tau=tau,
                                    force_limit=math.inf if args.force_limit is None else args.force_limit,
                                    **channel)
    except ParameterError as exc:
        raise _baseline_refusal(args, exc) from None
    delayed = args.controller == "delay"
    label = (f"delay g = {g:g} N/m, tau = {tau:g} s" if delayed else controller.name)
    # the closed loop is checked before anything is simulated (exact analysis for the
    # delayed loop, eigenvalues for the undelayed ones, passivity for the semi-active one)
    stability = controller.stability(model)
    source = (("passive" if args.controller == "passive" else "none") if not delayed
              else "command line" if args.g is not None else "paper optimum")
    loop = {"source": source, "channels": [] if not delayed else [
        {"name": "suspension", "g": g, "tau": tau, "sensor": controller.sensor, "actuator": controller.actuator,
         "gain_unit": "N s/m" if "velocity" in controller.sensor else "N/m"}]}
    head = {"loop": loop, "controller": {"name": controller.name, "g": 0.0 if g is None else g,
                           "tau": 0.0 if tau is None else tau, "force_limit": args.force_limit,
                           **{k: v for k, v in controller.to_dict(model).items() if k != "name"}},
            "closed_loop_stability": stability.to_dict(), "scenario": scenario, "road": road.to_dict(),
            "title": f"road: {scenario}; controller: {controller.name}"
                     + (f" ({controller.describe()})" if controller.describe() else "")}
    if not stability.stable:
        return _unstable_output(args, head, stability)
    transient = transient_note(road, duration=duration, settle=settle, decay_rate=-stability.spectral_abscissa,
                               delay=tau if delayed else 0.0, names=_OPTION_NAMES)
    notes += [transient] if transient else []
    notes += list(_design_notes(controller, model, road))
    title = head.pop("title")
    result = controller.simulate(model, road, duration=duration, dt=dt, hold=args.hold)
    stable = bool(result.stable[0])
    report = ride_report(result, settle=settle, z_max=z_max)
    out = report.to_dict(0)
    out.update({**head, "simulated": bool(result.simulated[0]), "bounded": bool(result.bounded[0]),
                "duration": result.duration, "dt": dt, "hold": args.hold,
                "diverged_at": None if not result.diverged[0] else float(result.diverged_at[0])})
    curves = [(label, result)]
    if args.controller != "passive":
        passive = controller_for("passive").simulate(model, road, duration=duration, dt=dt, hold=args.hold)
        out["passive"] = ride_metrics(passive, settle=settle).to_dict(0)
        curves.insert(0, ("passive", passive))
    lines = [title, f"simulated {result.duration:g} s with dt = {dt:g} s ({args.hold} hold); metrics over "
                    f"[{settle:g}, {result.duration:g}] s"]
    note = stability.resolution_note(dt, args.hold)
    if note:
        out["note"] = note
        notes.insert(0, note)
    out["notes"] = notes
    lines += ["note: " + n for n in notes]
    if not stable:
        lines.append(f"the closed loop DIVERGED at t = {result.diverged_at[0]:.4g} s (numerical "
                     f"safety net: a state passed {result.divergence_limit:.3g})")
    else:
        lines.append(f"  {'quantity':<24}{'RMS':>12}{'peak':>12}" + ("   passive RMS" if "passive" in out else ""))
        for name in out["rms"]:
            extra = f"{out['passive']['rms'][name]:>14.5g}" if "passive" in out else ""
            lines.append(f"  {name:<24}{out['rms'][name]:>12.5g}{out['peak'][name]:>12.5g}{extra}")
        lines.append(report.comfort.summary())
        c = out["constraints"]
        lines.append(f"constraints: max |x_s - x_u| = {c['max_suspension_deflection']:.4g} m "
                     f"(z_max {c['z_max']:g}: {'ok' if c['suspension_travel_ok'] else 'VIOLATED'}); "
                     f"max tyre load {c['max_tire_dynamic_load']:.4g} N (static {c['static_load']:.1f} N: "
                     f"{'ok' if c['tire_load_ok'] else 'VIOLATED'})")
    if args.csv:
        _write_csv(args.csv, result)
        out["csv"] = args.csv
        lines.append(f"time histories written to {args.csv}")
    if args.plot:
        from ..plotting import plot_time_histories

        plot_time_histories(curves, path=args.plot)
        out["plot"] = args.plot
        lines.append(f"figure written to {args.plot}")
    emit(args, out, "\n".join(lines))
    return 0 if stable else 1
