"""``tdsuspension params``: the vehicle parameters and the paper's dimensionless groups."""

from __future__ import annotations

from ..errors import ParameterError
from ._common import add_output_options, add_vehicle_options, emit, vehicle_from_args


def register(subparsers) -> None:
    from ..models import PRESETS

    p = subparsers.add_parser("params", help="show vehicle parameters and dimensionless groups",
                              description="Show the vehicle parameters (Table 1 unless changed), "
                                          "the dimensionless groups of Eq. (6)-(8) (g1 and tau* for "
                                          "--g and --tau) and the static "
                                          "tyre load of Eq. (18). With --model another vehicle's named "
                                          "parameters and static contact loads (the groups of Eq. (6)-(8) "
                                          "where it has the paper's structure).")
    add_vehicle_options(p, model=True)
    p.add_argument("--model", default=None, metavar="NAME|FILE.toml",
                   help=f"a preset ({', '.join(PRESETS)}) or a model file (default: the paper's model with "
                        "--params)")
    fb = p.add_argument_group("delayed feedback (for g1 and tau*)")
    fb.add_argument("--g", type=float, default=0.0, metavar="G", help="feedback gain, N/m (default 0)")
    fb.add_argument("--tau", type=float, default=0.0, metavar="T", help="feedback delay, s (default 0)")
    add_output_options(p, plot=False)
    p.set_defaults(run=run)


def _paper_lines(params, g: float, tau: float) -> tuple[dict, list[str]]:
    groups = params.nondimensional(g=g, tau=tau)
    result = {
        "parameters": params.to_dict(),
        "units": {k: v["unit"] for k, v in params.describe().items()},
        "nondimensional": groups.to_dict(),
        "static_tire_load_N": params.static_tire_load,
    }
    lines = ["vehicle parameters:"]
    for name, info in params.describe().items():
        lines.append(f"  {name:<4} = {getattr(params, name):>12g} {info['unit']:<6} {info['description']}")
    lines.append("dimensionless groups (Eq. 6-8):")
    for name, value in groups.to_dict().items():
        lines.append(f"  {name:<10} = {value:.6g}")
    lines.append(f"static tyre load (Eq. 18) = {params.static_tire_load:.1f} N")
    return result, lines


def _model_run(args) -> int:
    from ..models import load_model
    from ..models.paper import paper_parameters

    if args.params:
        raise ParameterError(f"--params is not allowed with --model {args.model}: it sets the paper's model; "
                             "change the model's values with --set NAME=VALUE")
    plant = load_model(args.model).with_values(args.assignments)
    structure = paper_parameters(plant)
    if structure is None and (args.g != 0.0 or args.tau != 0.0):
        given = "--g" if args.g != 0.0 else "--tau"
        raise ParameterError(f"{given} is not allowed with --model {args.model}: g1 and tau* are the groups of "
                             "the paper's seat-quarter-car structure, and this model is not of it")
    loads = plant.to_dict()["static"]["contact_load_N"]
    result = {"model": plant.name, "parameters": plant.parameters(), "positions": plant.positions(),
              "static_contact_load_N": loads}
    lines = [f"{plant.name} parameters:"] + [f"  {k} = {v:g}" for k, v in plant.parameters().items()]
    if plant.positions():
        lines.append("positions (m):")
        lines += [f"  {k} = {v:g}" for k, v in plant.positions().items()]
    lines.append("static contact loads: " + ", ".join(f"{k} {v:.1f} N" for k, v in loads.items()))
    if structure is not None:
        paper, paper_lines = _paper_lines(structure, args.g, args.tau)
        result["paper_structure"] = paper
        lines += ["the paper's structure:"] + ["  " + line for line in paper_lines]
    else:
        lines.append("dimensionless groups of Eq. (6)-(8): not shown, they are of the paper's seat-quarter-car "
                     "structure, and this model is not of it")
    emit(args, result, "\n".join(lines))
    return 0


def run(args) -> int:
    if args.model is not None:
        return _model_run(args)
    result, lines = _paper_lines(vehicle_from_args(args), args.g, args.tau)
    emit(args, result, "\n".join(lines))
    return 0
