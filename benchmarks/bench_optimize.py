"""Speed and quality of the (g, tau) optimisation: the paper's adaptive PSO and baselines.

Problems: the paper's harmonic road (x_r = 0.05 sin 6.6 t, window 10-20 s) and its
random road (Table 4 reconstruction, 200 sines on 1-8 Hz, window 2-20 s), the objective
of Eq. (15) with the constraints of Eq. (19), box g in [-2e5, 2e5] N/m, tau in [0, 2] s.

* Goals: the paper's full run (40 particles x 100 iterations = 4000 evaluations) in at
  most 10 s with the time-domain evaluator and at most 1 s with the spectral one
  (wall time of ``optimize_feedback``, evaluator preparation included, after one
  warm-up run that compiles the simulator and builds the stability tables).
* Where the time goes: 100 calls of each stage of the time-domain evaluator on a
  40-particle swarm.
* Quality on equal budgets (4000 evaluations each): the paper's adaptive PSO, standard
  PSO (constant w = 0.7298) and SciPy's differential evolution (vectorised, no polish),
  over several seeds: best J found, J at the paper's reported optimum on the same
  objective, and which optimum was reached (for the harmonic road: which delayed
  resonator tau + 2 pi k / omega).

Run: ``python benchmarks/bench_optimize.py [--time-seeds N] [--spectral-seeds N]``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from tdsuspension import VehicleModel, stable_mask
from tdsuspension.optimize import METHODS, delayed_resonator, make_evaluator, optimize_feedback
from tdsuspension.scenarios import get_scenario

SCENARIOS = {"harmonic": get_scenario("paper-harmonic"), "random": get_scenario("paper-random")}
GOALS = {"time": 10.0, "spectral": 1.0}
RESONATORS = delayed_resonator(VehicleModel(), 6.6, tau_max=2.0)


def label(road: str, g: float, tau: float) -> str:
    if road == "harmonic":
        k = int(np.argmin(np.abs(RESONATORS.tau - tau)))
        if abs(tau - RESONATORS.tau[k]) < 1e-3 and abs(g - RESONATORS.g[k]) < 1e-2 * RESONATORS.gain:
            return f"resonator tau={RESONATORS.tau[k]:.3f}"
        return "not a resonator"
    return "tau -> 0 (boundary)" if tau < 0.05 else f"interior tau={tau:.3f}"


def timing() -> None:
    print("== paper's full run: 40 particles x 100 iterations, adaptive PSO (seed 0) ==")
    print(f"{'road':<9}{'evaluator':<10}{'seconds':>9}{'goal':>7}{'goal/time':>11}"
          f"{'J':>13}{'g (N/m)':>14}{'tau (s)':>11}{'J at paper':>13}{'paper feasible':>16}")
    for road, sc in SCENARIOS.items():
        for ev in ("time", "spectral"):
            optimize_feedback(sc, evaluator=ev, seed=0, iterations=2)      # warm-up
            best = None
            for _ in range(1 if ev == "time" else 3):
                r = optimize_feedback(sc, evaluator=ev, seed=0, polish=False)
                best = r if best is None or r.seconds < best.seconds else best
            print(f"{road:<9}{ev:<10}{best.seconds:>9.3f}{GOALS[ev]:>7.1f}{GOALS[ev] / best.seconds:>11.1f}"
                  f"{best.objective:>13.8f}{best.g:>14.4f}{best.tau:>11.6f}"
                  f"{best.paper.objective[0]:>13.8f}{str(bool(best.paper.feasible[0])):>16}")
            p = optimize_feedback(sc, evaluator=ev, seed=0)
            print(f"{'':<9}{'+ polish':<10}{p.seconds:>9.3f}{'':>7}{'':>11}{p.objective:>13.8f}"
                  f"{p.g:>14.4f}{p.tau:>11.6f}   ({p.polish.evaluations} more evaluations; "
                  f"J {'<=' if p.objective <= p.paper.objective[0] * (1 + 1e-10) else '>'} paper's "
                  "to 1e-10 relative)")


def breakdown() -> None:
    print("\n== time-domain evaluator, 100 calls on a 40-particle swarm (harmonic road) ==")
    sc = SCENARIOS["harmonic"]
    ev = make_evaluator(sc, evaluator="time")
    rng = np.random.default_rng(0)
    swarms = [(rng.uniform(-1e5, 1e5, 40), rng.uniform(0.01, 2.0, 40)) for _ in range(100)]
    ev.evaluate(*swarms[0])
    params = VehicleModel().parameters
    stability = simulation = whole = 0.0
    for g, tau in swarms:
        t0 = time.perf_counter()
        stable_mask(params, g, tau)
        t1 = time.perf_counter()
        ev.simulator.run(g, tau)
        t2 = time.perf_counter()
        ev.evaluate(g, tau)
        t3 = time.perf_counter()
        stability += t1 - t0
        simulation += t2 - t1
        whole += t3 - t2
    steps = ev.simulator.n_steps * 40 * 100
    print(f"  {'whole evaluate()':<34}{whole:>8.3f} s")
    print(f"  {'  stability (stable_mask)':<34}{stability:>8.3f} s")
    print(f"  {'  simulation (Simulator.run)':<34}{simulation:>8.3f} s")
    print(f"  {'  metrics, constraints, assembly':<34}{whole - stability - simulation:>8.3f} s")
    print(f"  simulation rate: {steps / simulation:.3g} particle-steps/s")


def quality(evaluator: str, seeds: int) -> None:
    print(f"\n== equal budgets (4000 evaluations), {evaluator} evaluator, seeds 0..{seeds - 1} ==")
    print(f"{'road':<9}{'method':<14}{'J best':>13}{'J median':>13}{'J worst':>13}"
          f"{'<= paper':>10}{'worst (J-Jp)/Jp':>17}{'mean s':>8}  optima reached")
    for road, sc in SCENARIOS.items():
        j_paper = make_evaluator(sc, evaluator=evaluator).evaluate(*sc.paper_optimum)
        for method in METHODS:
            runs = [optimize_feedback(sc, evaluator=evaluator, method=method, seed=s, polish=False)
                    for s in range(seeds)]
            j = np.array([r.objective for r in runs])
            reached = {}
            for r in runs:
                key = label(road, r.g, r.tau)
                reached[key] = reached.get(key, 0) + 1
            ok = int(np.sum(j <= j_paper.objective[0]))
            excess = (j.max() - j_paper.objective[0]) / j_paper.objective[0]
            print(f"{road:<9}{method:<14}{j.min():>13.8f}{np.median(j):>13.8f}{j.max():>13.8f}"
                  f"{ok:>5}/{seeds:<4}{excess:>17.2e}{np.mean([r.seconds for r in runs]):>8.2f}  "
                  + ", ".join(f"{k}: {v}" for k, v in sorted(reached.items())))
        print(f"{'':<9}{'paper optimum':<14}{j_paper.objective[0]:>13.8f}  (g = {sc.paper_optimum[0]:.6g} N/m, "
              f"tau = {sc.paper_optimum[1]:.6g} s; feasible: {bool(j_paper.feasible[0])}"
              + ("" if j_paper.feasible[0] else f", violates {', '.join(j_paper.violated[0])}") + ")")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--time-seeds", type=int, default=3)
    parser.add_argument("--spectral-seeds", type=int, default=20)
    args = parser.parse_args()
    timing()
    breakdown()
    quality("spectral", args.spectral_seeds)
    quality("time", args.time_seeds)


if __name__ == "__main__":
    main()
