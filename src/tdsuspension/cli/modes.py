"""``tdsuspension modes``: natural frequencies, damping ratios and mode shapes."""

from __future__ import annotations

from ._common import emit
from ._model import add_model_options, plant_from_args


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "modes", help="natural frequencies, damping ratios and mode shapes of a vehicle",
        description="Undamped natural frequencies and mode shapes (K v = omega^2 M v) and the damped "
                    "modes (eigenvalues) of the passive vehicle, or with --closed-loop of the loop with "
                    "every channel's delay set to zero. Exit code 1 when that loop is unstable.")
    add_model_options(p)
    p.add_argument("--closed-loop", action="store_true",
                   help="damped modes of the delay-free closed loop (the channels' gains, no delay)")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.set_defaults(run=run)


def run(args) -> int:
    from ..plant import modes

    plant = plant_from_args(args)
    analysis = modes(plant, closed_loop=args.closed_loop)
    result = {"model": plant.name, **analysis.to_dict()}
    lines = [f"{plant.name}: undamped natural frequencies"]
    for m in analysis.undamped:
        shape = ", ".join(f"{k} {v:+.3f}" for k, v in m.shape.items())
        lines.append(f"  {m.frequency_hz:9.4f} Hz ({m.omega_rad_s:9.3f} rad/s)  {m.dominant:<18} [{shape}]")
    lines.append("damped modes" + (" of the delay-free closed loop" if args.closed_loop else ""))
    for m in analysis.damped:
        if m.eigenvalue.imag == 0:   # a real root: a first-order mode, no frequency
            lines.append(f"  real root {m.eigenvalue.real:12.5g} 1/s{'':14}{m.dominant}")
        else:
            lines.append(f"  {m.frequency_hz:9.4f} Hz  damping ratio {m.damping_ratio:7.4f}  {m.dominant}")
    if not analysis.stable:
        lam = analysis.rightmost
        what = "the delay-free closed loop" if args.closed_loop else "the vehicle"
        word = "UNSTABLE" if lam.real > 0 else "NOT asymptotically stable (a root on the axis up to rounding)"
        lines.append(f"{what} is {word}: rightmost eigenvalue {lam.real:.5g}{lam.imag:+.5g}i 1/s")
    emit(args, result, "\n".join(lines))
    return 0 if analysis.stable else 1
