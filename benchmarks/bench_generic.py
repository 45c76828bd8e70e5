"""Particle-steps per second of the generic kernel beside the paper's 6-state kernel.

The paper's model (40 random (g, tau), paper random road, 20 s at 1 ms, the four
objective outputs, no state histories, no stability check: the kernels alone), each
kernel on 1 and 2 threads, interleaved so that both see the same load; the ratio
generic / paper backs ``Simulator(kernel="auto")``, which runs the generic kernel: it
should be at least 1.0 on every line (the generic kernel no slower on one thread or two).
Then the same on one thread for laws whose force depends on the new state (a limiter
around a state feedback, a dissipative-only device; a quarter of the delays shorter than
the step): the generic kernel's coupled force step beside the paper kernel's. Then
the half car (one and two channels) and the full car (four channels) through
:func:`simulate`; and a flop-count bound: flops per particle-step from n, K and the
hold, against the measured rate of a simple fused multiply-add loop on this machine.

Run: ``OPENBLAS_NUM_THREADS=1 python benchmarks/bench_generic.py``.
"""

from __future__ import annotations

import time

import numba
import numpy as np

from tdsuspension import VehicleModel
from tdsuspension.models import full_car, half_car
from tdsuspension.road import RandomRoad
from tdsuspension.simulation import ForceLaw, Simulator, simulate

#: laws whose force depends on the new state: the generic kernel's coupled force step
#: (per lane) beside the paper kernel's implicit step (skyhook-like feedback, f = c v_body)
FEATURE_LAWS = {
    "limiter + state feedback": ForceLaw(state_gain=[0.0, -1500.0, 300.0, 0.0, 2000.0, -2000.0], road_gain=500.0,
                                         force_limit=60.0),
    "dissipative-only": ForceLaw(state_gain=[0.0, -2500.0, 2500.0, 0.0, 0.0, 0.0], dissipative_only=True),
}

OUTPUTS = ("passenger_acceleration", "body_acceleration", "suspension_deflection", "tire_dynamic_load")


def best_of(fn, repeat=5):
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


@numba.njit(fastmath={"contract"})
def _fma_loop(a, b, c, reps):
    for _ in range(reps):
        for i in range(a.size):
            a[i] = a[i] * b[i] + c[i]
    return a[0]


def fma_peak():
    """Flops/s of a streaming FMA loop over an L1-resident array (2 flops per element)."""
    a, b, c = np.ones(512), np.full(512, 0.999), np.full(512, 1e-3)
    _fma_loop(a, b, c, 1)
    reps = 20000
    t = best_of(lambda: _fma_loop(a, b, c, reps), 3)
    return 2 * a.size * reps / t


def flops_per_step(n, k, outputs, cubic):
    """Multiply-adds per particle-step, counted from the kernel's loops (2 flops each)."""
    step = n * n + 2 * n * k * (2 if cubic else 1)       # Phi X, force columns
    delayed = k * (6 if cubic else 4) * (2 if cubic else 1)
    signals = k * (n * (3 if cubic else 2) + k * (3 if cubic else 1))
    out = outputs * (n + k)
    return 2 * (step + delayed + signals + out)


def kernel_rates(road, g, tau, *, hold, force_law):
    """Particle-steps per second of the paper and the generic kernel on the paper's model,
    interleaved so that both see the same load."""
    sims = {kernel: Simulator(model=VehicleModel(), road=road, duration=20.0, dt=1e-3, outputs=OUTPUTS,
                              hold=hold, force_law=force_law, keep_states=False, check_stability=False,
                              kernel=kernel)
            for kernel in ("paper", "generic")}
    times = {k: np.inf for k in sims}
    for sim in sims.values():
        sim.run(g, tau)
    for _ in range(5):
        for k, sim in sims.items():
            times[k] = min(times[k], best_of(lambda: sim.run(g, tau), 1))
    return {k: g.size * sims[k].n_steps / t for k, t in times.items()}


def main():
    peak = fma_peak()
    print(f"FMA loop peak on this machine (1 thread): {peak:.3g} flop/s")
    rng = np.random.default_rng(1)
    g = rng.uniform(-35000.0, 35000.0, 40)
    tau = rng.uniform(0.01, 1.2, 40)
    road = RandomRoad.paper(seed=2021)
    threads = numba.config.NUMBA_NUM_THREADS
    print("paper's model, 40 particles x 20000 steps, kernels alone:")
    for hold in ("linear", "cubic"):
        bound = peak / flops_per_step(6, 1, len(OUTPUTS) + 1, hold == "cubic")
        for n_threads in sorted({1, threads}):
            numba.set_num_threads(n_threads)
            rate = kernel_rates(road, g, tau, hold=hold, force_law=ForceLaw())
            print(f"  {hold:6s} hold, {n_threads} thread(s): particle-steps/s paper kernel {rate['paper']:.3g}, "
                  f"generic kernel {rate['generic']:.3g}; RATIO generic/paper = "
                  f"{rate['generic'] / rate['paper']:.2f} (at least 1: the generic kernel, which kernel='auto' runs, "
                  "is no slower); "
                  f"flop-count bound (1 thread) {bound:.3g}, paper kernel at {rate['paper'] / bound:.1%} of it, "
                  f"generic at {rate['generic'] / bound:.1%}")
    numba.set_num_threads(1)
    tau_short = np.concatenate([tau[:30], np.random.default_rng(3).uniform(0.0, 1e-3, 10)])   # a quarter below dt
    print("paper's model, laws whose force depends on the new state (1 thread, a quarter of the delays "
          "shorter than the step):")
    for label, law in FEATURE_LAWS.items():
        for hold in ("linear", "cubic"):
            rate = kernel_rates(road, g, tau_short, hold=hold, force_law=law)
            print(f"  {label}, {hold:6s} hold: particle-steps/s paper kernel {rate['paper']:.3g}, generic kernel "
                  f"{rate['generic']:.3g}; RATIO generic/paper = {rate['generic'] / rate['paper']:.2f}")
    numba.set_num_threads(threads)
    iso = RandomRoad.iso8608("C", 20.0, seed=1, n_intervals=100)
    cases = [("half car, 1 channel", half_car(), {"front": (4000.0, 0.1)}),
             ("half car, 2 channels", half_car(), {"front": (4000.0, 0.1), "rear": (-3000.0, 0.07)}),
             ("full car, 4 channels", full_car(), {c: (2000.0, 0.05 + 0.01 * i) for i, c in
                                                   enumerate(("front_left", "front_right", "rear_left",
                                                              "rear_right"))})]
    print("plants, 40 particles x 10000 steps of 1 ms, all outputs, no states, no stability screen:")
    for label, plant, settings in cases:
        for name, (gain, delay) in settings.items():
            plant = plant.with_channel(name, gain=gain, delay=delay)
        k = len(plant.channels)
        gains = np.array([[c.gain for c in plant.channels]] * 40) * rng.uniform(0.5, 1.5, (40, k))
        delays = np.array([[max(c.delay, 0.01) for c in plant.channels]] * 40) * rng.uniform(0.5, 1.5, (40, k))
        for hold in ("linear", "cubic"):
            run = lambda: simulate(plant, iso, duration=10.0, dt=1e-3, gains=gains, delays=delays,  # noqa: E731
                                   hold=hold, keep_states=False, check_stability=False)
            run()
            t = best_of(run, 3)
            n = 2 * plant.n_dof
            bound = peak / flops_per_step(n, k, len(plant.outputs), hold == "cubic")
            print(f"  {label} (n = {n}), {hold:6s} hold: {40 * 10000 / t:.3g} particle-steps/s "
                  f"(whole simulate call; flop bound, 1 thread: {bound:.3g})")


if __name__ == "__main__":
    main()
