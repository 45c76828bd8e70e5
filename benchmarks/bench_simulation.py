"""Speed and accuracy of the hold simulator against general DDE integrators.

Problem: the paper's random road (Table 4 scenario, 200 sines on 1-8 Hz), 20 s, the
delayed loop at the paper's random-road optimum (g = -33108.8 N/m, tau = 0.992 s),
rest history.

* Reference: tdsuspension with the paper's linear hold at a step 100 times smaller
  than its default (1e-5 s); checked against jitcdde at rtol = atol = 1e-10 and against
  the cubic hold at 1e-4 s (100 times smaller than the 10 ms it is benchmarked at).
* jitcdde (compiled C, adaptive Bogacki-Shampine, atol = rtol = 1e-6, steps on the
  propagated start discontinuities) and ddeint (scipy odeint + linear interpolation of
  the stored past, output grid 2 ms).
* Error: the largest over the six states of max_t |X - X_ref| / max_t |X_ref| on a 10 ms
  grid (steps that divide 10 ms, so that every method is judged on the same samples).
* tdsuspension with both holds at several steps: the figure of merit is the time of the
  largest step whose error is no worse than the faster competitor's, against that
  competitor's time (integration only; jitcdde's C compilation is reported separately).
  Our time is a full ``simulate()`` call: building the simulator, sampling the road,
  the hold matrices (cached between calls with the same step, as an optimiser would
  see them), the run and the result object.
* Batch: 40 particles (random g, tau), 1 ms steps, 20 s, the four outputs of the
  paper's objective: particle-steps per second, for both holds, with and without
  keeping the state histories. Also the same step written in numpy (vectorised over the
  particles, Python loop over time), which shows why the inner loop is compiled.

Run: ``python -W ignore benchmarks/bench_simulation.py`` (needs ``pip install -e ".[bench]"``).
"""

from __future__ import annotations

import contextlib
import tempfile
import time

import numpy as np

from tdsuspension import VehicleModel
from tdsuspension.road import RandomRoad
from tdsuspension.scenarios import PAPER_RANDOM_OPTIMUM
from tdsuspension.simulation import Simulator, simulate

DURATION = 20.0
GRID = np.round(np.arange(0, DURATION + 1e-9, 0.01), 10)
G, TAU = PAPER_RANDOM_OPTIMUM
ROAD = RandomRoad.paper(seed=2021)
MODEL = VehicleModel().with_feedback(g=G, tau=TAU)
OBJECTIVE_OUTPUTS = ("passenger_acceleration", "body_acceleration", "suspension_deflection",
                     "tire_dynamic_load")


def best_of(fn, repeat=5):
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def ours(dt, hold="linear"):
    every = int(round(0.01 / dt))
    res = simulate(MODEL, ROAD, duration=DURATION, dt=dt, save_every=every, outputs=(), hold=hold)
    return res.states[0]


def error(x, ref):
    return float(np.max(np.max(np.abs(x - ref), axis=0) / np.max(np.abs(ref), axis=0)))


def jitcdde_solver(tol):
    import symengine
    from jitcdde import jitcdde, t, y

    ss = MODEL.state_space
    lines = ROAD.sinusoids()
    road = sum(float(a) * symengine.sin(float(w) * t + float(p))
               for w, a, p in zip(lines.omega, lines.amplitude, lines.phase))
    rhs = []
    for i in range(6):
        expr = sum(float(ss.A[i, j]) * y(j) for j in range(6) if ss.A[i, j] != 0)
        expr += sum(float(ss.A_delay[i, j]) * y(j, t - TAU) for j in range(6) if ss.A_delay[i, j] != 0)
        if ss.E[i] != 0:
            expr += float(ss.E[i]) * road
        rhs.append(expr)
    dde = jitcdde(rhs, verbose=False)
    t0 = time.perf_counter()
    # jitcdde builds its C module with setuptools in the working directory, which would
    # read this project's pyproject.toml (PEP 639 licence, too new for an old setuptools)
    with tempfile.TemporaryDirectory() as build_dir, contextlib.chdir(build_dir):
        dde.compile_C(simplify=False, do_cse=False, verbose=False)
    compile_time = time.perf_counter() - t0

    def run():
        dde.purge_past()
        dde.constant_past(np.zeros(6), time=0.0)
        dde.reset_integrator()
        dde.set_integration_parameters(atol=tol, rtol=tol, first_step=1e-4, max_step=0.05)
        dde.step_on_discontinuities()          # integrates exactly up to t = tau
        early = GRID[GRID <= dde.t]
        past = dde.get_state()                 # the stored past covers [0, tau] here
        first = np.atleast_2d(past.get_state(early))
        rest = np.array([dde.integrate(tt) for tt in GRID[GRID > dde.t]])
        return np.vstack([first, rest])

    return run, compile_time


def ddeint_run():
    from ddeint import ddeint

    ss = MODEL.state_space
    lines = ROAD.sinusoids()

    def rhs(Y, tt):
        r = float(np.sin(lines.omega * tt + lines.phase) @ lines.amplitude)
        return ss.A @ Y(tt) + ss.A_delay @ Y(tt - TAU) + ss.E * r

    tt = np.round(np.arange(0, DURATION + 1e-9, 0.002), 10)
    sol = ddeint(rhs, lambda s: np.zeros(6), tt)
    return sol[::5]


def numpy_batch(sim, g, tau):
    """The same linear-hold step in numpy: vectorised over particles, loop over time."""
    from tdsuspension.simulation import _interpolation_weights, _lags

    d = sim.discretisation
    ss = sim.model.state_space
    dt = sim.dt
    c, ca = ss.sensor, ss.A.T @ ss.sensor
    lags, frac = _lags(tau, dt)
    w = _interpolation_weights(frac, dt, "linear")[0]
    off = int(lags.max()) + 1
    n = sim.n_steps
    p = g.size
    y = np.zeros((p, off + n + 1))
    yd = np.zeros((p, off + n + 1))
    x = np.zeros((p, 6))
    f = np.zeros(p)
    rows = np.arange(p)
    term = sim._road_term
    for k in range(1, n + 1):
        q = x @ d.Phi.T + np.outer(f, d.Gamma0[:, 0]) + term[k - 1]
        j = off + k - lags - 1                 # tau >= dt assumed here (explicit branch)
        yv = (w[:, 0] * y[rows, j] + w[:, 1] * yd[rows, j] + w[:, 3] * y[rows, j + 1]
              + w[:, 4] * yd[rows, j + 1])
        f = g * yv
        x = q + np.outer(f, d.Gamma1[:, 0])
        y[:, off + k] = x @ c
        yd[:, off + k] = x @ ca
    return x


def main():
    print(f"problem: paper random road ({len(ROAD.sinusoids())} sines, 1-8 Hz), {DURATION:g} s, "
          f"g = {G:.6g} N/m, tau = {TAU:.6g} s, rest history")
    ours(1e-3)  # compile / load the numba cache
    t_ref, ref = best_of(lambda: ours(1e-5), repeat=1)
    print(f"reference: tdsuspension, linear hold, dt = 1e-5 s ({t_ref:.2f} s)")
    _, ref_cubic = best_of(lambda: ours(1e-4, "cubic"), repeat=1)
    print(f"  check: the cubic hold at dt = 1e-4 s differs from it by {error(ref_cubic, ref):.2e}")

    run_tight, _ = jitcdde_solver(1e-10)
    t_tight, x_tight = best_of(run_tight, repeat=1)
    print(f"  check: jitcdde at rtol = atol = 1e-10 differs from it by "
          f"{error(x_tight, ref):.2e} ({t_tight:.2f} s)")

    run_j, compile_j = jitcdde_solver(1e-6)
    t_j, x_j = best_of(run_j, repeat=5)
    e_j = error(x_j, ref)
    print(f"jitcdde rtol = atol = 1e-6: {t_j * 1e3:9.2f} ms, error {e_j:.2e}  (C compilation {compile_j:.1f} s)")
    t_d, x_d = best_of(ddeint_run, repeat=1)
    e_d = error(x_d, ref)
    print(f"ddeint (2 ms grid):        {t_d * 1e3:9.2f} ms, error {e_d:.2e}")

    faster_name, t_fast, e_fast = ("jitcdde", t_j, e_j) if t_j <= t_d else ("ddeint", t_d, e_d)
    chosen = {}
    steps = {"linear": (1e-2, 5e-3, 2.5e-3, 2e-3, 1e-3, 5e-4, 2.5e-4, 1e-4),
             "cubic": (1e-2, 5e-3, 2.5e-3, 2e-3, 1e-3)}
    for hold in ("linear", "cubic"):
        ours(1e-2, hold)
        print(f"tdsuspension, {hold} hold (full simulate() call):")
        for dt in steps[hold]:
            t_o, x_o = best_of(lambda: ours(dt, hold), repeat=21)
            e_o = error(x_o, ref)
            mark = ""
            if hold not in chosen and e_o <= e_fast:
                chosen[hold] = (dt, t_o, e_o)
                mark = f"  <- largest step at least as accurate as {faster_name}"
            print(f"  dt = {dt:7.1e} s: {t_o * 1e3:8.3f} ms, error {e_o:.2e}{mark}")
    for hold in ("linear", "cubic"):
        if hold not in chosen:
            print(f"{hold} hold: no step reached {faster_name}'s accuracy")
            continue
        dt, t_o, e_o = chosen[hold]
        print(f"SPEED-UP, {hold} hold (dt = {dt:g} s, error {e_o:.1e} <= {e_fast:.1e}) vs {faster_name} "
              f"(the faster competitor): {t_fast / t_o:.0f}x  (floor 100x); "
              f"vs jitcdde {t_j / t_o:.0f}x, vs ddeint {t_d / t_o:.0f}x")
    if "cubic" in chosen:
        from tdsuspension import simulation

        dt = chosen["cubic"][0]

        def cold():
            simulation._DISCRETISATIONS.clear()
            simulation._KERNEL_DATA.clear()
            return ours(dt, "cubic")

        t_cold, _ = best_of(cold, repeat=21)
        print(f"  cubic hold, cold (hold matrices recomputed in every call): {t_cold * 1e3:.3f} ms = "
              f"{t_fast / t_cold:.0f}x")
        sim = Simulator(model=MODEL, road=ROAD, duration=DURATION, dt=dt, outputs=(), hold="cubic")
        sim.run()
        t_run, _ = best_of(sim.run, repeat=21)
        print(f"  cubic hold, Simulator prepared once (road sampled, as in an optimiser), run(): "
              f"{t_run * 1e3:.3f} ms = {t_fast / t_run:.0f}x")

    rng = np.random.default_rng(1)
    g = rng.uniform(-35000.0, 35000.0, 40)
    tau = rng.uniform(0.01, 1.2, 40)
    import numba

    threads = numba.config.NUMBA_NUM_THREADS
    print(f"batch: 40 particles x 20000 steps of 1 ms, the four outputs of the objective "
          f"(particles shared among numba's threads; {threads} available):")
    for n_threads in sorted({1, threads}):
        numba.set_num_threads(n_threads)
        for hold in ("linear", "cubic"):
            for keep in (True, False):
                sim = Simulator(model=MODEL, road=ROAD, duration=DURATION, dt=1e-3,
                                outputs=OBJECTIVE_OUTPUTS, hold=hold, keep_states=keep)
                sim.run(g, tau)
                steps_total = 40 * sim.n_steps
                t_b, res = best_of(lambda: sim.run(g, tau), repeat=10)
                print(f"  {n_threads} thread{'s' if n_threads > 1 else ' '}, {hold:6s} hold, "
                      f"keep_states={keep!s:5s}: {t_b * 1e3:6.1f} ms = "
                      f"{steps_total / t_b:.3g} particle-steps/s (floor 2e7); "
                      f"{int(res.stable.sum())}/40 stable by the exact check, "
                      f"{int(res.bounded.sum())} bounded")
    numba.set_num_threads(threads)
    sim = Simulator(model=MODEL, road=ROAD, duration=DURATION, dt=1e-3, outputs=OBJECTIVE_OUTPUTS)
    t_b, _ = best_of(lambda: sim.run(g, tau), repeat=5)
    t_n, _ = best_of(lambda: numpy_batch(sim, g, tau), repeat=1)
    print(f"  the same linear-hold step in numpy (no numba): {t_n:.2f} s = "
          f"{40 * sim.n_steps / t_n:.3g} particle-steps/s ({t_n / t_b:.0f}x slower than the compiled "
          f"batch on {threads} threads)")


if __name__ == "__main__":
    main()
