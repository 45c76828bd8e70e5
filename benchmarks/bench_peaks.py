"""Cost of the probabilistic peak constraints: the spectral moments (lambda_0 and lambda_2)
of a batch of delayed loops by the shared panel rule against the RMS alone by the same rule
(``stationary_rms_batch``) and against the adaptive quadrature loop by loop (scipy's
``quad_vec`` through ``stationary_rms(method="quadrature")``, the other tool, same run);
a flop-count bound of the panels; and the designs per second of the one-channel robust
objective on a random-road population with and without ``violation_probability``.

Run:  OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_peaks.py [--loops 32] [--swarm 40]

Figures, not assertions.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

POPULATION = """
format = 1
name = "bench-peaks"
road = "random"
evaluator = "spectral"
seed = 1
samples = 4
sampling = "random"
[factors]
m_p = { distribution = "uniform", low = 50.0, high = 120.0 }
[[controller]]
name = "delay"
g = -33108.8
tau = 0.992
"""


def best_of(function, repeat: int = 3) -> float:
    times = []
    for _ in range(repeat):
        started = time.perf_counter()
        function()
        times.append(time.perf_counter() - started)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--loops", type=int, default=32)
    parser.add_argument("--swarm", type=int, default=40)
    args = parser.parse_args()

    from tdsuspension.models import seat_quarter_car
    from tdsuspension.road import RandomRoad
    from tdsuspension.stationary import (RoadSpectrum, spectral_moments_batch, stationary_rms,
                                         stationary_rms_batch)
    from tdsuspension.studies import parse_study
    from tdsuspension.studies.robust import PopulationObjective

    plant = seat_quarter_car()
    spectrum = RoadSpectrum.of_road(RandomRoad.paper())
    rng = np.random.default_rng(1)
    # stable delayed loops around the paper's random-road optimum
    gains = np.column_stack([rng.uniform(-40000.0, -25000.0, args.loops)])
    delays = np.column_stack([rng.uniform(0.9, 1.1, args.loops)])
    outputs = ["suspension_deflection", "tire_dynamic_load"]
    verdicts = np.ones(args.loops, dtype=bool)
    spectral_moments_batch(plant, spectrum, gains=gains[:2], delays=delays[:2], outputs=outputs)   # warm
    rms = best_of(lambda: stationary_rms_batch(plant, spectrum, gains=gains, delays=delays, outputs=outputs,
                                               stable=verdicts))
    moments = best_of(lambda: spectral_moments_batch(plant, spectrum, gains=gains, delays=delays,
                                                     outputs=outputs, stable=verdicts))
    batch = spectral_moments_batch(plant, spectrum, gains=gains, delays=delays, outputs=outputs, stable=verdicts)
    loop = plant.with_channel("suspension", gain=float(gains[0, 0]), delay=float(delays[0, 0]))
    quad = best_of(lambda: stationary_rms(loop, spectrum, outputs=outputs, method="quadrature"), repeat=1)
    # flop bound: per node and loop, the closed-loop solve of the 3-DOF model (~ 3^3 complex
    # multiply-adds, ~ 8 flops each) dominates; nodes of the last refinement, with the one before
    flops = 2 * batch.nodes * args.loops * 8 * 27
    print(f"{args.loops} delayed loops of the paper's model on its random-road band, {len(outputs)} outputs:")
    print(f"  RMS alone (stationary_rms_batch):        {rms * 1e3:8.2f} ms  ({rms / args.loops * 1e3:.3f} ms per loop)")
    print(f"  lambda_0 and lambda_2 (moments batch):   {moments * 1e3:8.2f} ms  ({moments / rms:.2f}x the RMS alone; "
          f"{batch.nodes} nodes, change {batch.change:.2g})")
    print(f"  adaptive quadrature, RMS of one loop:    {quad * 1e3:8.2f} ms  (moments batch {quad * args.loops / moments:.0f}x "
          "faster per loop)")
    print(f"  flop bound of the moments batch: {flops / 1e6:.1f} Mflop, {flops / moments / 1e9:.3f} Gflop/s achieved")

    study = parse_study(POPULATION)
    swarm = np.column_stack([rng.uniform(-40000.0, -25000.0, args.swarm), rng.uniform(0.9, 1.1, args.swarm)])
    for label, probability in (("stability alone", None), ("violation_probability 1e-3", 1e-3)):
        objective = PopulationObjective(study, violation_probability=probability)
        objective(swarm[:2])
        seconds = best_of(lambda: objective(swarm))
        print(f"robust objective, {len(objective.members)} members x {args.swarm} designs, {label}: "
              f"{seconds:.3f} s ({args.swarm * len(objective.members) / seconds:.0f} member designs per s)")


if __name__ == "__main__":
    main()
