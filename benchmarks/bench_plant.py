"""Timing of the plant-level analyses, with ratios against python-control and against a
flop-count estimate, measured in the same run.

Run:  .venv/bin/python benchmarks/bench_plant.py

Figures, not assertions: the closed-loop frequency response of every preset on 2000
frequencies against ``control.frequency_response`` of the exported (delay-free) system,
the closed-loop transfer function of a batch of 256 delayed designs on 200 road lines
against a plain ``np.linalg.solve`` of the same closed loops (one stacked solve, and one
solve per line; no outputs formed, no low-frequency precision), the exact characteristic of
one channel, and the stationary RMS by the Lyapunov equation and by quadrature.
"""

from __future__ import annotations

import os
import platform
import statistics
import time

import numpy as np


def _time(fn, repeat=5):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def _batch(presets, designs: int = 256, lines: int = 200) -> None:
    """Transfer-function batch rate: ours (every output, full precision) against the plain
    closed-loop solve ``Z Q = r`` of every design and line (``Z`` formed outside the timing)."""
    from tdsuspension.frequency import plant_transfer_function

    rng = np.random.default_rng(1)
    omega = np.geomspace(0.5, 300.0, lines)
    print(f"\nclosed loop of {designs} delayed designs x {lines} lines, all outputs (designs x lines per s)")
    print(f"{'model':<18}{'n':>3}{'J':>3}{'ours s':>9}{'stacked s':>11}{'per line s':>12}{'ours/s':>11}"
          f"{'ratio':>7}")
    for name in ("seat-quarter-car", "half-car", "full-car"):
        plant = presets[name]()
        n, j = plant.n_dof, len(plant.channels)
        gains = rng.uniform(500.0, 3000.0, (designs, j))
        delays = rng.uniform(0.01, 0.05, (designs, j))
        ours = _time(lambda: plant_transfer_function(plant, omega, gains=gains, delays=delays), repeat=3)
        m = plant.matrices
        s = 1j * omega[:, None, None]
        gamma = gains[:, None, :] * np.exp(-1j * omega[None, :, None] * delays[:, None, :])   # (P, w, J)
        where = [plant.actuator_names.index(c.actuator) for c in plant.channels]
        sigma = m.sensors[:, n:][None] + s * m.sensors[:, :n][None]                           # (w, J, n)
        z = (m.M * s**2 + m.C * s + m.K)[None] - np.einsum("ij,pwj,wjk->pwik", m.B[:, where], gamma, sigma)
        rhs = np.broadcast_to(((m.K_road + s * m.C_road) @ np.ones(len(plant.contacts)))[None, ..., None],
                              (designs, lines, n, 1))
        stacked = _time(lambda: np.linalg.solve(z, rhs), repeat=3)
        per_line = _time(lambda: [np.linalg.solve(z[:, i], rhs[:, i]) for i in range(lines)], repeat=3)
        rate = designs * lines / ours
        print(f"{name:<18}{n:>3}{j:>3}{ours:>9.3f}{stacked:>11.3f}{per_line:>12.3f}{rate:>11.3g}"
              f"{stacked / ours:>7.2f}")


def main() -> None:
    import control

    from tdsuspension.frequency import plant_transfer_function
    from tdsuspension.interop import to_statespace
    from tdsuspension.models import PRESETS
    from tdsuspension.stability.characteristic import plant_characteristic
    from tdsuspension.stationary import RoadSpectrum, stationary_rms

    print(f"python {platform.python_version()}, numpy {np.__version__}, control {control.__version__}, "
          f"{os.cpu_count()} CPUs")
    omega = np.geomspace(0.1, 1000.0, 2000)
    print("\nclosed-loop frequency response, 2000 frequencies, all outputs (passive; ours includes the")
    print("wheelbase delays and forms every output, control's is the delay-free system's full matrix)")
    print(f"{'model':<18}{'n':>3}{'ours ms':>10}{'control ms':>12}{'ratio':>8}{'flop-bound ms':>15}")
    for name, make in PRESETS.items():
        plant = make()
        n = plant.n_dof
        ours = _time(lambda: plant_transfer_function(plant, omega))
        system = to_statespace(plant).system
        theirs = _time(lambda: control.frequency_response(system, omega), repeat=3)
        # complex LU + solve of n x n per frequency (~8/3 n^3 real flops x 4) at ~1 Gflop/s
        bound = len(omega) * 4 * (8 / 3) * n**3 / 1e9 * 1e3
        print(f"{name:<18}{n:>3}{ours * 1e3:>10.2f}{theirs * 1e3:>12.2f}{theirs / ours:>8.1f}{bound:>15.3f}")
    _batch(PRESETS)
    print("\nexact P and Q of one channel (determinants at 2n+1 points, interpolated)")
    for name in ("seat-quarter-car", "half-car", "full-car-seat"):
        plant = PRESETS[name]()
        ch = plant.channel_names[0]
        t = _time(lambda: plant_characteristic(plant, channel=ch), repeat=3)
        print(f"  {name:<18} n = {plant.n_dof}: {t * 1e3:.1f} ms")
    print("\nstationary RMS of every output, ISO 8608 class C at 20 m/s")
    spectrum = RoadSpectrum.iso8608("C", 20.0)
    for name in ("quarter-car", "seat-quarter-car"):
        plant = PRESETS[name]()
        lyap = _time(lambda: stationary_rms(plant, spectrum, method="lyapunov"))
        quad = _time(lambda: stationary_rms(plant, spectrum, method="quadrature"), repeat=1)
        print(f"  {name:<18} Lyapunov {lyap * 1e3:.2f} ms, quadrature {quad * 1e3:.0f} ms "
              f"(ratio {quad / lyap:.0f})")
    plant = PRESETS["half-car"]()
    quad = _time(lambda: stationary_rms(plant, spectrum, speed=20.0), repeat=1)
    print(f"  half-car (wheelbase delay, quadrature only): {quad * 1e3:.0f} ms")


if __name__ == "__main__":
    main()
