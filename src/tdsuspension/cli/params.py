"""``tdsuspension params``: the vehicle parameters and the paper's dimensionless groups."""

from __future__ import annotations

from ._common import add_output_options, add_vehicle_options, emit, vehicle_from_args


def register(subparsers) -> None:
    p = subparsers.add_parser("params", help="show vehicle parameters and dimensionless groups",
                              description="Show the vehicle parameters (Table 1 unless changed), "
                                          "the dimensionless groups of Eq. (6)-(8) (g1 and tau* for "
                                          "--g and --tau) and the static "
                                          "tyre load of Eq. (18).")
    add_vehicle_options(p)
    fb = p.add_argument_group("delayed feedback (for g1 and tau*)")
    fb.add_argument("--g", type=float, default=0.0, metavar="G", help="feedback gain, N/m (default 0)")
    fb.add_argument("--tau", type=float, default=0.0, metavar="T", help="feedback delay, s (default 0)")
    add_output_options(p, plot=False)
    p.set_defaults(run=run)


def run(args) -> int:
    params = vehicle_from_args(args)
    groups = params.nondimensional(g=args.g, tau=args.tau)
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
    emit(args, result, "\n".join(lines))
    return 0
