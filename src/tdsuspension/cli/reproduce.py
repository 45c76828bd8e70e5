"""``tdsuspension reproduce``: the paper's figures and tables as an HTML report; with
``--model`` another vehicle, every section that applies to it."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

from .._validation import check_real
from ..errors import ParameterError
from ._common import add_vehicle_options, emit, vehicle_from_args

#: The one model the paper's report is about.
PAPER_MODEL = "seat-quarter-car"

#: The paper's roads the comparison section runs on, with the quick and the full duration (s).
_ROADS = {"paper-harmonic": (12.0, 20.0), "paper-random": (6.0, 20.0)}

#: Files a model report writes (an existing directory holding anything else is not replaced).
_MODEL_FILES = ("results.json", "report.md")


def register(subparsers) -> None:
    from ..models import PRESETS

    p = subparsers.add_parser(
        "reproduce", help="reproduce the paper's figures and tables as an HTML report",
        description="Run the whole paper end to end and write DIR/report.html (self-contained), "
                    "DIR/report.md, DIR/results.json and DIR/figures/*.png. With --model another "
                    "vehicle: every section that applies to it (model, modes, frequency response, "
                    "stability of its declared loop, the controller comparison on the paper's roads "
                    "with ISO 2631-1 comfort), written to DIR/report.md and DIR/results.json, with one "
                    "line for each section of the paper's report that does not apply and why.")
    p.add_argument("--out", default="tdsuspension-results", metavar="DIR",
                   help="report directory (default ./tdsuspension-results)")
    p.add_argument("--quick", action="store_true", help="reduced run (seconds), for checks")
    p.add_argument("--seed", type=int, default=2021, help="seed of all random choices (default 2021)")
    p.add_argument("--json", action="store_true", help="print a JSON summary on stdout")
    p.add_argument("--model", default=PAPER_MODEL, metavar="NAME|FILE.toml",
                   help=f"the vehicle: {PAPER_MODEL} (default, the paper's: its full report) or another "
                        f"preset ({', '.join(PRESETS)}) or model file: the sections that apply to it")
    add_vehicle_options(p)
    p.set_defaults(run=run)


def run(args) -> int:
    from ..paper.report import reproduce
    from ._model import is_default_model

    seed = check_real("--seed", args.seed, integer=True, nonnegative=True)
    parameters = None
    if not is_default_model(args.model):
        from ..models import load_model
        from ..models.paper import paper_parameters

        if args.params:
            raise ParameterError(f"--params is not allowed with --model {args.model}: it sets the paper's model; "
                                 "change the model's values with --set NAME=VALUE")
        # a vehicle of the paper's structure (a model file of it) gets the paper's whole report
        parameters = paper_parameters(load_model(args.model).with_values(args.assignments))
        if parameters is None:
            return _run_model(args, seed)
    import shlex

    parameters = vehicle_from_args(args) if parameters is None else parameters
    vehicle = ((["--params", shlex.quote(args.params)] if args.params else [])
               + [x for a in args.assignments for x in ("--set", shlex.quote(a))])
    command = " ".join(["tdsuspension", "reproduce", "--out", shlex.quote(str(args.out)), "--seed", str(seed)]
                       + (["--quick"] if args.quick else []) + vehicle)
    try:
        result = reproduce(args.out, quick=args.quick, seed=seed, command=command, parameters=parameters,
                           option="--out",
                           progress=lambda line: print(f"tdsuspension reproduce: {line}", file=sys.stderr))
    except ParameterError as exc:
        _, sep, why = str(exc).partition(" is not allowed for the report")
        if exc.parameter != "parameters" or not sep or not vehicle:
            raise
        # the vehicle as the user gave it, not as the report describes it
        raise ParameterError(f"{' '.join(vehicle)} is not allowed for the report{why}", parameter="parameters",
                             value=args.assignments) from None
    emit(args, result, f"report written to {result.out_dir / 'report.html'} "
                       f"({result.seconds:.1f} s)")
    return 0


# ---------------------------------------------------------------------------------------
# --model: the sections that apply to another vehicle
# ---------------------------------------------------------------------------------------
def _run_model(args, seed: int) -> int:
    from ..models import load_model

    plant = load_model(args.model).with_values(args.assignments)
    out_dir = _out_dir(args.out)
    results: dict[str, object] = {"model": plant.name, "seed": seed, "quick": bool(args.quick)}
    sections, skipped = [], {}
    for title, key, build in _SECTIONS:
        print(f"tdsuspension reproduce: {title} ...", file=sys.stderr)
        try:
            value, text = build(plant, quick=args.quick, seed=seed)
        except ParameterError as exc:
            skipped[key] = f"{title}: not run ({exc})"
            continue
        results[key] = value
        sections.append((title, text))
    skipped.update(_not_applicable(plant, args.model))
    results["not_applicable"] = skipped
    lines = [f"# {plant.name}: the sections of the paper's report that apply", ""]
    for title, text in sections:
        lines += [f"## {title}", "", *text, ""]
    lines += ["## Not applicable", ""] + [f"- {why}" for why in skipped.values()]
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        (out_dir / "results.json").write_text(_dumps(results))
        (out_dir / "report.md").write_text("\n".join(lines) + "\n")
    except OSError as exc:
        raise ParameterError(f"--out = {args.out!r} is not allowed: cannot write the report ({exc.strerror})",
                             parameter="out", value=args.out) from None
    summary = {"out_dir": str(out_dir), "model": plant.name, "sections": [t for t, _ in sections],
               "not_applicable": skipped}
    text = [f"model {plant.name}: {len(sections)} sections written to {out_dir / 'report.md'}"]
    text += [f"  not applicable: {why}" for why in skipped.values()]
    emit(args, summary, "\n".join(text))
    return 0


def _dumps(value) -> str:
    from .._json import dumps

    return dumps(value)


def _out_dir(text: str) -> Path:
    """The report directory: new, empty, or an earlier model report (its files only)."""
    path = Path(text)
    if path.exists():
        if not path.is_dir():
            raise ParameterError(f"--out = {text!r} is not allowed: it is a file, not a directory",
                                 parameter="out", value=text)
        others = sorted(p.name for p in path.iterdir() if p.name not in _MODEL_FILES)
        if others:
            raise ParameterError(f"--out = {text!r} is not allowed: it holds files that are not a model report "
                                 f"({', '.join(others[:3])}); give a new or empty directory", parameter="out",
                                 value=text)
    return path


def _section_model(plant, *, quick, seed):
    d = plant.to_dict()
    value = {"states": len(plant.state_names) if hasattr(plant, "state_names") else None,
             "channels": [{"name": c.name, "sensor": str(c.sensor), "actuator": c.actuator, "g": c.gain,
                           "tau": c.delay} for c in plant.channels],
             "outputs": [o.name for o in plant.outputs], "description": d}
    text = [f"Delayed channels: {', '.join(plant.channel_names) or 'none'}; outputs: "
            f"{', '.join(o.name for o in plant.outputs)}."]
    return value, text


def _section_modes(plant, *, quick, seed):
    from ..plant import modes

    analysis = modes(plant)
    text = [f"- {m.frequency_hz:.4g} Hz, damping ratio {m.damping_ratio:.4g} ({m.dominant})"
            for m in analysis.damped if m.eigenvalue.imag != 0]
    return analysis.to_dict(), text


def _section_frequency(plant, *, quick, seed):
    from ..frequency import default_omega, frequency_response

    passive = plant.with_channels(gains=[0.0] * len(plant.channels)) if plant.channels else plant
    fr = frequency_response(passive, default_omega(0.5, 200.0, 400 if quick else 2000))
    text = [f"- {name}: " + (", ".join(f"{p.magnitude:.4g} at {p.frequency_hz:.4g} Hz" for p in fr.peaks(name))
                             or "no peak") for name in fr.accelerations]
    return {"passive_peaks": fr.to_dict(peaks=tuple(fr.accelerations))["peaks"]}, ["Passive acceleration per unit road velocity, peaks:", *text]


def _section_stability(plant, *, quick, seed):
    from ..stability import screen_loops

    active = [c for c in plant.channels if c.gain != 0.0]
    if not active:
        from ..plant import modes

        analysis = modes(plant)
        return ({"loop": "passive", "stable": bool(analysis.stable)},
                [f"The model declares no loop gain: the passive vehicle is "
                 f"{'stable' if analysis.stable else 'UNSTABLE'} (eigenvalues)."])
    verdict = screen_loops(plant, [[c.gain for c in plant.channels]], [[c.delay for c in plant.channels]]).verdict(0)
    loop = "; ".join(f"{c.name}: g = {c.gain:g} {c.gain_unit}, tau = {c.delay:g} s" for c in active)
    return ({"loop": loop, "stable": verdict.stable, "method": verdict.method},
            [f"Declared loop ({loop}): {'stable' if verdict.stable else 'UNSTABLE'} by {verdict.method}."])


def _section_comparison(plant, *, quick, seed):
    from ..comparison import PLANT_CONTROLLERS, compare
    from ..controllers import ChannelFeedback
    from ..scenarios import get_scenario
    from ..tuning import tuned_controller

    value, text = {}, []
    for name, (short, full) in _ROADS.items():
        sc = get_scenario(name, seed=seed)
        controllers, left_out = {}, {}
        for n in PLANT_CONTROLLERS:
            if n == "delay":
                loop = [c for c in plant.channels if c.gain != 0.0]
                if loop:
                    controllers[n] = ChannelFeedback(channels=tuple((c.name, c.gain, c.delay) for c in loop))
                else:
                    left_out[n] = "the model declares no loop gain"
                continue
            try:
                controllers[n] = tuned_controller(n, scenario=sc.name, plant=plant, road=sc.road)
            except ParameterError as exc:
                left_out[n] = str(exc)
        comparison = compare(plant, controllers=controllers, road=sc.road, duration=short if quick else full,
                             settle=min(sc.settle, (short if quick else full) / 2), dt=sc.dt, scenario=sc.name)
        value[name] = {**comparison.to_dict(), "iso2631": comparison.comfort_dict(), "left_out": left_out}
        text += [f"### {name}", "", "```", comparison.table("steady_state"), "", comparison.comfort_table(), "```"]
        text += [f"- {n} left out: {why}" for n, why in left_out.items()] + [""]
    return value, text


#: (title, results key, builder) of every section a --model report runs.
_SECTIONS = (("Model", "model_description", _section_model), ("Modes", "modes", _section_modes),
             ("Frequency response", "frequency", _section_frequency),
             ("Stability of the declared loop", "stability", _section_stability),
             ("Controller comparison and ISO 2631-1 comfort on the paper's roads", "comparison",
              _section_comparison))


def _not_applicable(plant, typed: str) -> dict[str, str]:
    """One line per section of the paper's report that does not apply to `plant` (``--model
    typed``), and why."""
    from ..models.paper import paper_parameters

    paper = paper_parameters(plant) is not None
    out = {}
    if not paper:
        out["table1"] = ("Table 1, the equations and the errata: they describe the paper's seat-quarter-car "
                         f"structure, and {plant.name} is not of it")
        out["backstepping"] = ("backstepping: derived for the paper's seat-quarter-car structure only; the "
                               "comparison runs the controllers that apply on any plant")
    out["paper_tables"] = ("the paper's printed Tables 3 and 4, Figure 6 beside ours: they are the paper's "
                           "numbers for its own vehicle")
    if len(plant.channels) != 1:
        out["optimisation"] = (f"the (g, tau) optimisation of Section 4 and Figure 3: they are of one delayed "
                               f"channel, and {plant.name} has {len(plant.channels)} "
                               f"('tdsuspension optimize --model {typed} --tune ...' tunes several)")
    else:
        out["optimisation"] = ("the (g, tau) optimisation of Section 4 and Figure 3's chart: not run by this "
                               f"report (minutes); 'tdsuspension optimize --model {typed}' and "
                               f"'tdsuspension stability --model {typed} --chart g_{plant.channel_names[0]},"
                               f"tau_{plant.channel_names[0]}' run them")
    return out
