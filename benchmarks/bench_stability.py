"""Timing of the stability analysis, with ratios against alternatives measured in the same run.

Run:  OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_stability.py [--only screen]

Goals (issue 3): a 400 x 400 (g, tau) chart in at most 2 s; the spectral check at one point
in at most 10 ms. The batched screen of any plant's channel against one exact analysis per
particle (``--only screen`` runs that part alone). Figures, not assertions.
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
    return statistics.median(times), min(times)


def main() -> None:
    import sys

    if sys.argv[1:] == ["--only", "screen"]:
        _plant_screen(np.random.default_rng(1))
        return
    import sympy as sp

    from tdsuspension import VehicleModel, VehicleParameters
    from tdsuspension.stability import (
        feedback_characteristic,
        f_polynomial,
        gain_delay_chart,
        rightmost_roots,
        sign_list,
        stable_mask,
    )
    from tdsuspension.stability import _exact as ex
    from tdsuspension.stability.spectrum import spectral_abscissa_grid

    print(f"python {platform.python_version()}, numpy {np.__version__}, sympy {sp.__version__}, "
          f"{os.cpu_count()} CPU(s), {platform.processor() or platform.machine()}")
    rng = np.random.default_rng(1)

    # ------------------------------------------------------------------ 400 x 400 chart
    g = np.linspace(-4e5, 4e5, 400)
    tau = np.linspace(0.0, 1.0, 400)
    cold_params = VehicleParameters(c2=1499.0)  # nothing cached for this vehicle
    t0 = time.perf_counter()
    gain_delay_chart(cold_params, g=g, tau=tau, abscissa_resolution=None)
    cold = time.perf_counter() - t0
    warm, _ = _time(lambda: gain_delay_chart(VehicleParameters(c2=1499.0 + rng.uniform()),
                                             g=g, tau=tau, abscissa_resolution=None), repeat=3)
    # alternative 1: the spectral method at every grid point (extrapolated from a sample)
    sample = [(rng.choice(g), rng.choice(tau)) for _ in range(200)]
    t0 = time.perf_counter()
    for gi, ti in sample:
        rightmost_roots(VehicleModel().with_feedback(g=float(gi), tau=float(ti)), count=3)
    per_point = (time.perf_counter() - t0) / len(sample)
    naive = per_point * g.size * tau.size
    # alternative 2: exact root counting per gain with sympy instead of integer Sturm sequences
    fc = feedback_characteristic()
    w = sp.Symbol("w")
    few = g[::20]
    t0 = time.perf_counter()
    for gi in few:
        f = f_polynomial(fc.at_gain(float(gi)))
        sp.Poly(sum(sp.Rational(c) * w**k for k, c in enumerate(f)), w).count_roots(0, None)
    sympy_per_gain = (time.perf_counter() - t0) / few.size
    from tdsuspension.stability.switching import _engine

    eng = _engine(VehicleParameters(), "wheel_displacement", "body_wheel")
    t0 = time.perf_counter()
    for gi in g + 0.123:  # uncached gains
        eng.exact_counts(float(gi))
    ours_per_gain = (time.perf_counter() - t0) / g.size
    print("\n400 x 400 (g, tau) chart (exact counts, critical-delay curves; goal <= 2 s)")
    print(f"  gain_delay_chart, cold (new vehicle)      {cold:8.3f} s")
    print(f"  gain_delay_chart, median of 3 new vehicles {warm:8.3f} s")
    print(f"  spectral method at every point (est.)     {naive:8.1f} s   "
          f"({per_point * 1e3:.2f} ms/point)  ratio {naive / warm:7.0f}x")
    print(f"  exact count per gain: integer Sturm {ours_per_gain * 1e6:7.0f} us, sympy count_roots "
          f"{sympy_per_gain * 1e6:7.0f} us  ratio {sympy_per_gain / ours_per_gain:5.1f}x")

    t0 = time.perf_counter()
    spectral_abscissa_grid(VehicleModel(), np.linspace(-4e5, 4e5, 48), np.linspace(0, 1, 48))
    print(f"  spectral-abscissa colour map, 48 x 48     {time.perf_counter() - t0:8.3f} s")
    # the whole chart as the CLI and the report draw it: with the default colour map
    full, _ = _time(lambda: gain_delay_chart(VehicleParameters(c2=1499.0 + rng.uniform()), g=g, tau=tau),
                    repeat=3)
    print(f"  gain_delay_chart with the 48 x 48 spectral-abscissa layer (default), median of 3 "
          f"new vehicles {full:.3f} s (goal <= 2 s)")

    # ------------------------------------------------------------------ one spectral check
    print("\nspectral check at one point (rightmost roots, converged N, Newton; goal <= 10 ms)")
    print(f"  {'g (N/m)':>10} {'tau (s)':>8} {'reduced':>9} {'full':>9} {'ratio':>6} {'N':>4} "
          f"{'residual':>9}")
    worst = 0.0
    for gi, ti in [(18815.1535, 0.868044), (-33108.8, 0.992053), (-1.1e5, 0.3), (1.2e5, 0.05),
                   (-3e5, 1.0), (3e5, 0.5)]:
        model = VehicleModel().with_feedback(g=gi, tau=ti)
        red, _ = _time(lambda: rightmost_roots(model), repeat=21)
        full, _ = _time(lambda: rightmost_roots(model, reduced=False), repeat=5)
        r = rightmost_roots(model)
        worst = max(worst, red)
        print(f"  {gi:>10.6g} {ti:>8.4g} {red * 1e3:7.2f}ms {full * 1e3:7.2f}ms {full / red:5.1f}x "
              f"{r.discretisation:>4} {r.residuals[0]:9.1e}")
    print(f"  worst median: {worst * 1e3:.2f} ms")

    # ------------------------------------------------------------------ PSO feasibility
    params = VehicleParameters(c2=1501.0)
    swarm = [(rng.uniform(-4e5, 4e5, 40), rng.uniform(0, 1.2, 40)) for _ in range(100)]
    t0 = time.perf_counter()
    for gs, ts in swarm:
        stable_mask(params, gs, ts)
    total = time.perf_counter() - t0
    spectral_total = per_point * 4000
    print("\nPSO constraint: 100 calls of stable_mask on 40 new particles (4000 evaluations)")
    print(f"  stable_mask total {total:.3f} s ({total / 100 * 1e3:.2f} ms per call); spectral "
          f"per particle (est.) {spectral_total:.1f} s; ratio {spectral_total / total:.0f}x")

    # ------------------------------------------------------------------ any plant's screen
    _plant_screen(rng)

    # ------------------------------------------------------------------ sign lists
    f = f_polynomial(fc.at_gain(18815.1535))
    bez, _ = _time(lambda: sign_list(f, method="bezout"), repeat=7)
    yang, _ = _time(lambda: sign_list(f, method="yang"), repeat=3)
    print("\nsign list of the degree-12 F, exact")
    print(f"  Bezout 12 x 12 (Maple DISCR) {bez * 1e3:7.2f} ms; Yang 24 x 24 {yang * 1e3:7.2f} ms; "
          f"ratio {yang / bez:4.1f}x")
    rhp, _ = _time(lambda: ex.rhp_root_count(ex.add(fc.p, ex.scale(fc.q_per_gain, 1234))), repeat=50)
    print(f"  exact Routh-Hurwitz count of P + Q (degree 6): {rhp * 1e6:.0f} us")


def _plant_screen(rng) -> None:
    """Particles per second of the batched screen (one delayed channel of the half car)
    against one exact stability-switch analysis per particle, in the same run."""
    from tdsuspension.models import load_model
    from tdsuspension.stability import analyze_quasi_polynomial, screen_loops
    from tdsuspension.stability.characteristic import plant_characteristic
    from tdsuspension.stability.screen import ScreenCache

    plant = load_model("half-car")
    exact = plant_characteristic(plant, channel="front")
    print("\nhalf car, front channel: the batched screen against one analyze_quasi_polynomial per particle")
    print(f"  {'swarm':>14} {'screen':>12} {'particles/s':>12} {'per-particle exact':>19} {'particles/s':>12} "
          f"{'ratio':>7}")
    for label, particles, calls in (("40 x 100 PSO", 40, 100), ("one batch", 4000, 1)):
        swarms = []
        for _ in range(calls):
            gains = np.zeros((particles, 2))
            gains[:, 0] = rng.uniform(-1.5e5, 1.5e5, particles)
            delays = np.zeros((particles, 2))
            delays[:, 0] = rng.uniform(0.0, 0.5, particles)
            swarms.append((gains, delays))
        cache = ScreenCache()
        t0 = time.perf_counter()
        verdicts = [screen_loops(plant, g, t, cache=cache).stable for g, t in swarms]
        screen = time.perf_counter() - t0
        sample = [(g[i, 0], t[i, 0], v[i]) for (g, t), v in zip(swarms[:4], verdicts[:4]) for i in range(10)]
        t0 = time.perf_counter()
        agree = all(bool(analyze_quasi_polynomial(exact.at_gain(float(gi))).is_stable(ti)) == vi
                    for gi, ti, vi in sample)
        per = (time.perf_counter() - t0) / len(sample)
        n = particles * calls
        print(f"  {label:>14} {screen:10.3f} s {n / screen:12.0f} {per * 1e3:16.1f} ms {1 / per:12.1f} "
              f"{per * n / screen:6.0f}x" + ("" if agree else "   VERDICTS DIFFER"))
    _feedback_screen(plant, swarms, rng)


def _feedback_screen(plant, swarms, rng) -> None:
    """The same batch beside a skyhook per actuator (folded into the loop: one exact engine
    of the loop with the feedback, built once) against one exact analysis of the folded
    loop per particle."""
    from tdsuspension.controllers import Skyhook
    from tdsuspension.stability import analyze_quasi_polynomial, screen_loops
    from tdsuspension.stability.characteristic import plant_characteristic
    from tdsuspension.stability.screen import ScreenCache
    from tdsuspension.stability.state_feedback import fold_state_feedback

    k_x, _ = Skyhook(c_sky=2500.0).plant_gains(plant)
    (gains, delays), = swarms
    cache = ScreenCache()
    t0 = time.perf_counter()
    first = screen_loops(plant, gains, delays, state_gain=k_x, cache=cache).stable
    cold = time.perf_counter() - t0
    t0 = time.perf_counter()
    again = screen_loops(plant, gains, delays, state_gain=k_x, cache=cache).stable
    warm = time.perf_counter() - t0
    exact = plant_characteristic(fold_state_feedback(plant, k_x), channel="front")
    picks = rng.choice(gains.shape[0], 40, replace=False)
    t0 = time.perf_counter()
    agree = all(bool(analyze_quasi_polynomial(exact.at_gain(float(gains[i, 0]))).is_stable(delays[i, 0])) == first[i]
                for i in picks)
    per = (time.perf_counter() - t0) / picks.size
    n = gains.shape[0]
    print(f"  beside a skyhook (state gain folded in), {n} particles: first call {cold:.3f} s (the folded loop's "
          f"engine built), again {warm:.3f} s ({n / warm:.0f} particles/s); one exact analysis {per * 1e3:.1f} ms "
          f"per particle: {per * n / warm:.0f}x" + ("" if agree and (first == again).all() else "   VERDICTS DIFFER"))


if __name__ == "__main__":
    main()
