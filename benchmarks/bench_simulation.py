"""Speed and accuracy of the first-order-hold simulator against general DDE integrators.

Problem: the paper's random road (Table 4 scenario, 200 sines on 1-8 Hz), 20 s, the
delayed loop at the paper's random-road optimum (g = -33108.8 N/m, tau = 0.992 s),
rest history.

* Reference: tdsuspension itself with a step 100 times smaller than its default
  (1e-5 s); checked against jitcdde at rtol = atol = 1e-10.
* jitcdde (compiled C, adaptive Bogacki-Shampine, atol = rtol = 1e-6, steps on the
  propagated start discontinuities) and ddeint (scipy odeint + linear interpolation of
  the stored past, output grid 2 ms).
* Error: the largest over the six states of max_t |X - X_ref| / max_t |X_ref| on a 10 ms
  grid.
* tdsuspension at several steps; the figure of merit is the time of the largest step
  whose error is no worse than the faster competitor's, against that competitor's time
  (integration only; jitcdde's C compilation is reported separately).
* Batch: 40 particles (random g, tau), 1 ms steps, 20 s: particle-steps per second.
  Also the same step written in numpy (vectorised over the particles, Python loop over
  time), which shows why the inner loop is compiled with numba.

Run: ``python benchmarks/bench_simulation.py`` (needs ``pip install -e ".[bench]"``).
"""

from __future__ import annotations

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


def best_of(fn, repeat=5):
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def ours(dt):
    every = int(round(0.01 / dt))
    res = simulate(MODEL, ROAD, duration=DURATION, dt=dt, save_every=every, outputs=())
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
    """The same first-order-hold step in numpy: vectorised over particles, loop over time."""
    from tdsuspension.simulation import _hermite_weights, _lags

    d = sim.discretisation
    ss = sim.model.state_space
    dt = sim.dt
    c, ca = ss.sensor, ss.A.T @ ss.sensor
    lags, frac = _lags(tau, dt)
    w = _hermite_weights(frac, dt)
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
        yv = (w[:, 0] * y[rows, j] + w[:, 1] * yd[rows, j] + w[:, 2] * y[rows, j + 1]
              + w[:, 3] * yd[rows, j + 1])
        f = g * yv
        x = q + np.outer(f, d.Gamma1[:, 0])
        y[:, off + k] = x @ c
        yd[:, off + k] = x @ ca
    return x


def main():
    print(f"problem: paper random road ({len(ROAD.sinusoids())} sines, 1-8 Hz), {DURATION:g} s, "
          f"g = {G:.6g} N/m, tau = {TAU:.6g} s")
    ours(1e-3)  # compile / load the numba cache
    t_ref, ref = best_of(lambda: ours(1e-5), repeat=1)
    print(f"reference: tdsuspension dt = 1e-5 s ({t_ref:.2f} s)")

    run_tight, _ = jitcdde_solver(1e-10)
    t_tight, x_tight = best_of(run_tight, repeat=1)
    print(f"  check: jitcdde at rtol = atol = 1e-10 differs from the reference by "
          f"{error(x_tight, ref):.2e} ({t_tight:.2f} s)")

    run_j, compile_j = jitcdde_solver(1e-6)
    t_j, x_j = best_of(run_j, repeat=3)
    e_j = error(x_j, ref)
    print(f"jitcdde rtol = atol = 1e-6: {t_j * 1e3:9.2f} ms, error {e_j:.2e}  (C compilation {compile_j:.1f} s)")
    t_d, x_d = best_of(ddeint_run, repeat=1)
    e_d = error(x_d, ref)
    print(f"ddeint (2 ms grid):        {t_d * 1e3:9.2f} ms, error {e_d:.2e}")

    faster_name, t_fast, e_fast = ("jitcdde", t_j, e_j) if t_j <= t_d else ("ddeint", t_d, e_d)
    print("tdsuspension (first-order hold, full simulate() call incl. road sampling):")
    chosen = None
    for dt in (5e-3, 2.5e-3, 2e-3, 1e-3, 5e-4, 2.5e-4, 1e-4):
        t_o, x_o = best_of(lambda: ours(dt), repeat=7)
        e_o = error(x_o, ref)
        mark = ""
        if chosen is None and e_o <= e_fast:
            chosen = (dt, t_o, e_o)
            mark = f"  <- largest step at least as accurate as {faster_name}"
        print(f"  dt = {dt:7.1e} s: {t_o * 1e3:8.2f} ms, error {e_o:.2e}{mark}")
    if chosen is None:
        print(f"no step reached {faster_name}'s accuracy")
    else:
        dt, t_o, e_o = chosen
        print(f"SPEED-UP at equal or better accuracy vs {faster_name} (the faster competitor): "
              f"{t_fast / t_o:.0f}x  (floor 100x)")
        print(f"  vs jitcdde {t_j / t_o:.0f}x, vs ddeint {t_d / t_o:.0f}x")

    rng = np.random.default_rng(1)
    g = rng.uniform(-35000.0, 35000.0, 40)
    tau = rng.uniform(0.01, 1.2, 40)
    sim = Simulator(model=MODEL, road=ROAD, duration=DURATION, dt=1e-3,
                    outputs=("passenger_acceleration", "body_acceleration",
                             "suspension_deflection", "tire_dynamic_load"))
    sim.run(g, tau)
    steps = 40 * sim.n_steps
    t_b, res = best_of(lambda: sim.run(g, tau), repeat=10)
    print(f"batch: 40 particles x {sim.n_steps} steps of 1 ms (with the four outputs): "
          f"{t_b * 1e3:.1f} ms = {steps / t_b:.3g} particle-steps/s (floor 2e7); "
          f"{int(res.stable.sum())}/40 stayed bounded")
    t_n, _ = best_of(lambda: numpy_batch(sim, g, tau), repeat=1)
    print(f"  the same step in numpy (no numba): {t_n:.2f} s = {steps / t_n:.3g} particle-steps/s "
          f"({t_n / t_b:.0f}x slower)")


if __name__ == "__main__":
    main()
