"""The half and full car against jitcdde at equal accuracy: one delayed channel, two,
then four, all with the wheelbase delay (the rear wheels see the front wheels' road later).

Problem: the half-car preset at 15 m/s on an ISO 8608 class C road (100 sines), 10 s,
rest history; channel ``front`` (g = 4000 N/m, tau = 0.12 s) alone, then with ``rear``
(g = -3000 N/m, tau = 0.0731 s); the rear contact's delay is 0.187 s. Then the full-car
preset (14 states) with its four corners' channels (gains 3000, -2000, 2500, 1500 N/m,
delays 0.1, 0.0457, 0.0833, 0.151 s) on the same road for both tracks.

* Reference: the method of steps of the tests (``tests/dde_reference.py``: scipy's DOP853
  at rtol = 1e-11, atol = 1e-14 between the propagated start discontinuities; jitcdde's
  third-order method cannot reach 1e-11 on the stiff tyre modes), checked against the
  cubic hold at dt = 1e-4 s.
* Error: the largest over the eight states of the RMS of ``X - X_ref`` over the RMS of
  ``X_ref`` on a 10 ms grid (every step divides 10 ms: every method is judged on the same
  samples).
* Each method at several settings (tdsuspension: the step of each hold; jitcdde: its
  tolerance); at a TARGET error each one's cheapest setting that reaches it is taken and
  the time ratio printed. Our time is a whole ``simulate`` call (road sampling,
  hold matrices, run, result; no stability screen: jitcdde does not screen either);
  jitcdde's is the integration (its C compilation is printed apart).
* Batch: 40 particles (gains within +-50 %, the case's delays) in one ``simulate``
  call against 40 jitcdde runs of the same module (the gains are its control parameters;
  its delays must be numbers for it to step on the start discontinuities), each at its
  setting for the looser target.
* jitcdde's ``step_on_discontinuities`` adds each distinct delay to the time it has
  reached (with delays 0.0731 and 0.12 s it stops at 0.0731 and 0.1931 s, not on 0.12 s),
  then forgets the past older than its largest delay; its ``max_delay`` is raised to the
  sum of the distinct delays so the grid samples before that time can still be read.

Run: ``OPENBLAS_NUM_THREADS=1 python -W ignore benchmarks/bench_plant_dde.py`` (needs
``pip install -e ".[bench]"``). It prints ratios, it asserts nothing.
"""

from __future__ import annotations

import contextlib
import tempfile
import time

import numpy as np

from tdsuspension.models import full_car, half_car
from tdsuspension.road import RandomRoad
from tdsuspension.simulation import simulate

DURATION = 10.0
SPEED = 15.0
GRID = np.round(np.arange(0, DURATION + 1e-9, 0.01), 10)
ROAD = RandomRoad.iso8608("C", SPEED, seed=1, n_intervals=100)
CASES = {"half car, one channel": (half_car, {"front": (4000.0, 0.12)}),
         "half car, two channels": (half_car, {"front": (4000.0, 0.12), "rear": (-3000.0, 0.0731)}),
         "full car, four channels": (full_car, {"front_left": (3000.0, 0.1), "front_right": (-2000.0, 0.0457),
                                                "rear_left": (2500.0, 0.0833), "rear_right": (1500.0, 0.151)})}
TARGETS = (1e-4, 1e-6)
STEPS = {"linear": (2e-3, 1e-3, 5e-4, 2.5e-4, 1e-4, 5e-5, 2.5e-5),
         "cubic": (5e-3, 2.5e-3, 2e-3, 1e-3, 5e-4, 2.5e-4)}
TOLERANCES = (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9)
PARTICLES = 40


def best_of(fn, repeat=3):
    best, out = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def error(x, ref):
    """Largest relative RMS error over the states."""
    return float(np.max(np.sqrt(np.mean((x - ref) ** 2, axis=0)) / np.sqrt(np.mean(ref ** 2, axis=0))))


def plant_of(make, settings):
    plant = make()
    for name, (gain, delay) in settings.items():
        plant = plant.with_channel(name, gain=gain, delay=delay)
    return plant


def ours(plant, dt, hold, gains=None, delays=None):
    every = int(round(0.01 / dt))
    res = simulate(plant, ROAD, duration=DURATION, dt=dt, speed=SPEED, hold=hold, gains=gains,
                   delays=delays, outputs=[], save_every=every, check_stability=False)
    return res.states


def _keeping_past(base):
    """jitcdde with ``max_delay`` at least ``keep`` s (its own value is the largest delay)."""

    class KeepingPast(base):
        keep = 0.0

        @property
        def max_delay(self):
            return max(self.keep, base.max_delay.fget(self))

        @max_delay.setter
        def max_delay(self, value):
            base.max_delay.fset(self, value)

    return KeepingPast


class Jitcdde:
    """The plant's DDE compiled once by jitcdde, its channels' gains as control parameters
    (the delays are numbers: jitcdde steps on the propagated start discontinuities only for
    numeric delays), the road per contact as a symbolic sum of sines."""

    def __init__(self, plant):
        import symengine
        from jitcdde import jitcdde, t, y

        m = plant.matrices
        a, e = np.asarray(m.A), np.asarray(m.E)
        n = a.shape[0]
        lines = ROAD.sinusoids()
        contact_delays = plant.contact_delays(SPEED)
        roads = [sum(float(amp) * symengine.sin(float(w) * (t - float(d)) + float(p))
                     for w, amp, p in zip(lines.omega, lines.amplitude, lines.phase)) for d in contact_delays]
        self.gains = [symengine.Symbol(f"g_{j}") for j in range(len(plant.channels))]
        b_x, sensors = np.asarray(m.B_x), np.asarray(m.sensors)
        rhs = []
        for i in range(n):
            expr = sum(float(a[i, j]) * y(j) for j in range(n) if a[i, j] != 0)
            for c in range(len(roads)):
                if e[i, c] != 0:
                    expr += float(e[i, c]) * roads[c]
            for j, ch in enumerate(plant.channels):
                b = b_x[i, plant.actuator_names.index(ch.actuator)]
                if b != 0:
                    expr += float(b) * self.gains[j] * sum(float(sensors[j, k]) * y(k, t - float(ch.delay))
                                                           for k in range(n) if sensors[j, k] != 0)
            rhs.append(expr)
        self.n = n
        # step_on_discontinuities ends at the sum of the distinct delays and then forgets
        # the past older than max_delay, which it first recomputes from the delays (so a
        # max_delay given to the constructor is lost): a floor keeps what the early samples need
        delays = sorted({float(ch.delay) for ch in plant.channels if ch.delay > 0})
        self.dde = _keeping_past(jitcdde)(rhs, verbose=False, control_pars=self.gains)
        self.dde.keep = sum(delays)
        t0 = time.perf_counter()
        # jitcdde builds its C module with setuptools in the working directory, which would
        # read this project's pyproject.toml
        with tempfile.TemporaryDirectory() as build_dir, contextlib.chdir(build_dir):
            self.dde.compile_C(simplify=False, do_cse=False, verbose=False)
        self.compile_time = time.perf_counter() - t0

    def run(self, gains, tol):
        dde = self.dde
        dde.purge_past()
        dde.constant_past(np.zeros(self.n), time=0.0)
        dde.reset_integrator()
        dde.set_parameters(*gains)          # after the reset, which rebuilds the integrator
        dde.set_integration_parameters(atol=tol, rtol=tol, first_step=1e-4, max_step=0.05, min_step=1e-13)
        dde.step_on_discontinuities()          # integrates exactly up to the first delay
        early = GRID[GRID <= dde.t]
        first = np.atleast_2d(dde.get_state().get_state(early))
        rest = np.array([dde.integrate(tt) for tt in GRID[GRID > dde.t]])
        return np.vstack([first, rest])


def reference(plant):
    """The method-of-steps solution on GRID, shape (len(GRID), n)."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
    from dde_reference import method_of_steps

    m = plant.matrices
    lines = ROAD.sinusoids()
    contact_delays = plant.contact_delays(SPEED)

    def road(tt):
        return np.sin(np.multiply.outer(tt - contact_delays, lines.omega) + lines.phase) @ lines.amplitude

    state = method_of_steps(np.asarray(m.A), plant.delayed_matrices(), np.asarray(m.E),
                            [c.delay for c in plant.channels], road, DURATION, rtol=1e-11, atol=1e-14)
    return np.array([state(tt) for tt in GRID])


def cheapest(rows, target):
    """The fastest (time, setting, error) whose error is at most `target`, or None."""
    fit = [r for r in rows if r[2] <= target]
    return min(fit) if fit else None


def main():
    print(f"{SPEED:g} m/s, ISO 8608 class C ({len(ROAD.sinusoids())} sines), {DURATION:g} s, "
          f"rest history; rear contact delay {half_car().contact_delays(SPEED)[1]:.4g} s (half car), "
          f"{full_car().contact_delays(SPEED)[2]:.4g} s (full car)")
    for label, (make, settings) in CASES.items():
        plant = plant_of(make, settings)
        g0 = np.array([c.gain for c in plant.channels])
        tau0 = np.array([c.delay for c in plant.channels])
        print(f"\n== {label}: " + ", ".join(f"{n} g = {g:g}, tau = {d:g} s" for n, (g, d) in settings.items()))
        jit = Jitcdde(plant)
        print(f"jitcdde C compilation: {jit.compile_time:.1f} s")
        t_ref, ref = best_of(lambda: reference(plant), repeat=1)
        check = ours(plant, 1e-4, "cubic")[0]
        print(f"reference: method of steps, DOP853 rtol = 1e-11 ({t_ref:.2f} s); the cubic hold at dt = 1e-4 s "
              f"differs from it by {error(check, ref):.2e}")
        rows = {"jitcdde": []}
        for tol in TOLERANCES:
            try:
                t_j, x_j = best_of(lambda: jit.run(g0, tol), repeat=2)
            except Exception as exc:        # jitcdde gives up below its smallest step
                print(f"  jitcdde tol = {tol:7.1e}: failed ({type(exc).__name__})")
                continue
            rows["jitcdde"].append((t_j, tol, error(x_j, ref)))
            print(f"  jitcdde tol = {tol:7.1e}: {t_j * 1e3:9.2f} ms, error {rows['jitcdde'][-1][2]:.2e}")
        for hold, steps in STEPS.items():
            ours(plant, steps[0], hold)
            rows[hold] = []
            for dt in steps:
                t_o, x_o = best_of(lambda: ours(plant, dt, hold)[0], repeat=5)
                rows[hold].append((t_o, dt, error(x_o, ref)))
                print(f"  {hold:6s} hold dt = {dt:7.1e} s: {t_o * 1e3:9.2f} ms, error {rows[hold][-1][2]:.2e}")
        for target in TARGETS:
            j = cheapest(rows["jitcdde"], target)
            for hold in STEPS:
                o = cheapest(rows[hold], target)
                if j is None or o is None:
                    print(f"  target {target:.0e}: {'jitcdde' if j is None else hold + ' hold'} does not reach it "
                          "in the settings tried")
                    continue
                print(f"  RATIO at relative RMS error <= {target:.0e}: jitcdde (tol {j[1]:.0e}, {j[0] * 1e3:.1f} ms) / "
                      f"{hold} hold (dt {o[1]:.1e} s, {o[0] * 1e3:.2f} ms) = {j[0] / o[0]:.1f}x")

        # the batch: 40 particles in one call against 40 runs, at the looser target
        target = TARGETS[0]
        j, o = cheapest(rows["jitcdde"], target), cheapest(rows["cubic"], target)
        if j is None or o is None:
            continue
        rng = np.random.default_rng(5)
        gains = g0 * rng.uniform(0.5, 1.5, (PARTICLES, g0.size))
        delays = np.tile(tau0, (PARTICLES, 1))
        t_b, batch = best_of(lambda: ours(plant, o[1], "cubic", gains, delays), repeat=3)
        t0 = time.perf_counter()
        runs = [jit.run(gains[i], j[1]) for i in range(PARTICLES)]
        t_40 = time.perf_counter() - t0
        worst = max(error(batch[i], runs[i]) for i in range(PARTICLES))
        print(f"  BATCH of {PARTICLES}: one simulate call (cubic hold, dt {o[1]:.1e} s) {t_b * 1e3:.1f} ms, "
              f"{PARTICLES} jitcdde runs (tol {j[1]:.0e}) {t_40:.2f} s: RATIO {t_40 / t_b:.0f}x "
              f"(largest difference between the two, relative RMS: {worst:.1e})")


if __name__ == "__main__":
    main()
