"""Throughput of design studies: cases per second of the spectral and the time evaluator in
this process, on a local Dask cluster of 1 and 2 workers, and on a plain
``concurrent.futures.ProcessPoolExecutor`` of 2 fresh (spawned) processes over the same
chunks (the other tool, measured in the same run; spawned, not forked, so that its
processes start as cold as Dask's workers instead of inheriting the plant caches the
in-process run of the same study warmed); the overhead of the cluster path against the
in-process path for a large spectral study (the parent's CPU seconds beside the wall
time: what the client, scheduler and writing cost); a flop-count bound per case; the random-road stationary RMS of a batch of
delayed loops by the shared panel rule (``stationary_rms_batch``) against the adaptive
quadrature loop by loop (``stationary_rms(method="quadrature")``, scipy's ``quad_vec``);
the designs per second of the robust-design objective; the study's stability margins
against the general margins case by case; and the cases per second of a 2000-case
spectral study of the quarter and the half car.

Run:  OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_studies.py [--large 100000] [--panels 32]
      OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_studies.py --only large --large 20000
      OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_studies.py --only models [--models 1000]

Figures, not assertions (the tables are checked equal, which is a correctness check).
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

SPECTRAL = """
format = 1
name = "bench-spectral"
road = "harmonic"
evaluator = "spectral"
seed = 1
samples = {samples}
sampling = "sobol"
{chunk}
[factors]
m_p = {{ distribution = "uniform", low = 50.0, high = 120.0 }}
k2 = {{ distribution = "uniform", low = 12000.0, high = 20000.0 }}
c2 = {{ distribution = "uniform", low = 1000.0, high = 2000.0 }}

[[controller]]
name = "passive"
{delay}
"""

DELAY = '[[controller]]\nname = "delay"\ng = 18815.15\ntau = 0.868\n'

#: The large study: one vehicle (the quarter car) on harmonic roads of sampled frequencies, so
#: that every member shares the plant and a case costs its line response and its row: what is
#: measured is the execution path (chunks, tasks, Parquet parts), not the physics.
LARGE = """
format = 1
name = "bench-large"
model = "quarter-car"
road = "harmonic"
evaluator = "spectral"
seed = 1
samples = {samples}
sampling = "random"
[factors]
omega = {{ distribution = "uniform", low = 2.0, high = 60.0 }}

[[controller]]
name = "passive"
"""

TIME = """
format = 1
name = "bench-time"
road = "random"
evaluator = "time"
seed = 1
samples = {samples}
duration = 10.0
settle = 2.0
dt = 0.001
[factors]
m_p = {{ distribution = "uniform", low = 50.0, high = 120.0 }}

[[controller]]
name = "passive"
[[controller]]
name = "delay"
g = 3000.0
tau = 0.5
"""


#: 1000 members x (passive, delayed) = 2000 cases of a plant preset, random road, spectral.
MODEL_STUDY = """
format = 1
name = "bench-{model}"
model = "{model}"
road = "{road}"
evaluator = "spectral"
seed = 1
samples = {samples}
sampling = "sobol"
[factors]
body = {{ distribution = "uniform", low = {low}, high = {high} }}
c{c} = {{ distribution = "uniform", low = 1000.0, high = 2000.0 }}

[[controller]]
name = "passive"
[[controller]]
name = "delay"
{channel}g = {g}
tau = {tau}
"""

MODELS = {
    "quarter-car": {"low": 300.0, "high": 400.0, "c": "2", "channel": "", "g": 2000.0, "tau": 0.05},
    "half-car": {"low": 600.0, "high": 900.0, "c": "_front", "channel": 'channel = "front"\n', "g": 3000.0,
                 "tau": 0.02},
}


def _models(samples: int, road: str) -> None:
    """Cases per second of a 2000-case spectral study of the quarter and the half car, in
    this process (one delayed channel: every delayed case screened exactly)."""
    from tdsuspension.studies import parse_study

    print(f"\nspectral study of a plant preset, {road} road, passive + delayed, in-process")
    print(f"  {'model':<14}{'cases':>8}{'s':>10}{'cases/s':>12}{'CPU s':>10}{'cases/CPU s':>13}")
    for model, values in MODELS.items():
        text = MODEL_STUDY.format(model=model, road=road, samples=samples, **values)
        _run(parse_study(MODEL_STUDY.format(model=model, road=road, samples=4, **values)), workers=0)   # warm
        cpu = time.process_time()
        seconds, _, result = _run(parse_study(text), workers=0)
        cpu = time.process_time() - cpu
        ok = int((result.frame["status"] == "ok").sum())
        print(f"  {model:<14}{result.cases:>8}{seconds:>10.2f}{result.cases / seconds:>12.1f}{cpu:>10.2f}"
              f"{result.cases / cpu:>13.1f}   ({ok} ok)")


def _pool_chunk(args):
    from tdsuspension.studies.evaluators import columns
    from tdsuspension.studies.execution import default_evaluate
    from tdsuspension.studies.storage import frame_of

    study, chunk = args
    return frame_of(default_evaluate(study, chunk), columns(study))


def _pool(study, executor):
    import pandas as pd

    start, cpu = time.perf_counter(), time.process_time()
    chunks = _all_chunks(study)            # the population and its chunks, as `execute` builds them
    frame = pd.concat(list(executor.map(_pool_chunk, [(study, c) for c in chunks])), ignore_index=True)
    frame = frame.sort_values("case", kind="stable").reset_index(drop=True)
    return time.perf_counter() - start, time.process_time() - cpu, frame


def _run(study, **kwargs):
    from tdsuspension.studies import execute

    start, cpu = time.perf_counter(), time.process_time()
    result = execute(study, progress=False, **kwargs)
    return time.perf_counter() - start, time.process_time() - cpu, result


def _row(label: str, cases: int, seconds: float, cpu: float, reference: float | None = None) -> None:
    ratio = "" if reference is None else f"{seconds / reference:>10.2f}"
    print(f"  {label:<38}{cases:>8}{seconds:>10.2f}{cases / seconds:>12.1f}{cpu:>12.2f}{ratio}")


def _cluster(n: int):
    from tdsuspension.studies.execution import local_cluster

    start = time.perf_counter()
    cluster = local_cluster(n)             # as `study run` starts it
    return cluster, time.perf_counter() - start


def _compare(study, warm, label: str, *, pool: bool = True, workers=(1, 2)) -> None:
    """Each path warmed first on `warm` (imports, numba compilation), then timed on `study`."""
    import multiprocessing

    import pandas as pd
    from dask.distributed import Client

    from tdsuspension.studies.cases import members
    from tdsuspension.studies.execution import _members_per_chunk

    population = members(study)
    size = _members_per_chunk(study, len(population))
    print(f"\n{label}")
    print(f"  ({len(population)} members, {size} per chunk, {len(_all_chunks(study))} chunks)")
    print(f"  {'path (warm)':<38}{'cases':>8}{'s':>10}{'cases/s':>12}{'parent CPU':>12}{'/ in-proc':>10}")
    _run(warm, workers=0)
    t0, cpu0, base = _run(study, workers=0)
    _row("in-process", base.cases, t0, cpu0)
    for n in workers:
        cluster, startup = _cluster(n)
        try:
            first, _, _ = _run(warm, scheduler=cluster.scheduler_address)
            with Client(cluster) as client:
                before = client.run(time.process_time)
                t, cpu, result = _run(study, scheduler=cluster.scheduler_address)
                after = client.run(time.process_time)
        finally:
            cluster.close()
        pd.testing.assert_frame_equal(result.frame, base.frame)
        _row(f"Dask LocalCluster, {n} worker(s)", base.cases, t, cpu, t0)
        workers_cpu = sum(after[w] - before[w] for w in after)
        print(f"    (cluster start {startup:.1f} s; first study on fresh workers {first:.1f} s; workers' CPU "
              f"{workers_cpu:.2f} s, with the parent's {workers_cpu + cpu:.2f} s against {cpu0:.2f} s in-process)")
    if pool:
        # spawned: a forked process would inherit the plant caches the in-process run warmed
        context = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(2, mp_context=context, initializer=_pool_init) as executor:
            _pool(warm, executor)
            t, cpu, frame = _pool(study, executor)
        pd.testing.assert_frame_equal(frame, base.frame)
        _row("ProcessPoolExecutor (spawn), 2 procs", base.cases, t, cpu, t0)


def _pool_init() -> None:
    os.environ["NUMBA_NUM_THREADS"] = "1"        # one core per process, as the Dask workers


def _all_chunks(study):
    from tdsuspension.studies.cases import members
    from tdsuspension.studies.execution import _members_per_chunk, chunk_plan

    population = members(study)
    return chunk_plan(study, population, _members_per_chunk(study, len(population)))


def _large(cases: int) -> None:
    from tdsuspension.studies import parse_study

    _compare(parse_study(LARGE.format(samples=cases)), parse_study(LARGE.format(samples=4)),
             f"large spectral study: {cases} passive cases of one quarter car on harmonic roads of sampled "
             "frequencies (eigenvalue stability, line response; the default chunking)")


def _panels(k: int) -> None:
    from tdsuspension.models import seat_quarter_car
    from tdsuspension.road import RandomRoad
    from tdsuspension.stationary import RoadSpectrum, stationary_rms, stationary_rms_batch

    plant = seat_quarter_car()
    spectrum = RoadSpectrum.of_road(RandomRoad.paper())
    rng = np.random.default_rng(3)
    gains = rng.uniform(5000.0, 30000.0, (k, 1))
    delays = rng.uniform(0.5, 1.0, (k, 1))
    stable = np.ones(k, dtype=bool)
    stationary_rms_batch(plant, spectrum, gains=gains[:2], delays=delays[:2], stable=stable[:2])   # warm
    started = time.perf_counter()
    batch = stationary_rms_batch(plant, spectrum, gains=gains, delays=delays, stable=stable)
    panels = time.perf_counter() - started
    loops = min(k, 4)
    started = time.perf_counter()
    worst = 0.0
    for i in range(loops):
        loop = plant.with_channel("suspension", gain=float(gains[i, 0]), delay=float(delays[i, 0]))
        exact = stationary_rms(loop, spectrum, method="quadrature").rms
        worst = max(worst, max(abs(batch.rms[n][i] / exact[n] - 1) for n in exact if np.isfinite(exact[n])
                               and exact[n] > 0))
    quad = (time.perf_counter() - started) / loops
    n = 3
    flops = batch.nodes * k * (8 / 3 * n ** 3 * 4)
    print(f"\nrandom-road stationary RMS, paper's band, {k} delayed loops of the paper's model (stability given)")
    print(f"  panel rule, one batch:           {panels:8.3f} s  ({panels / k * 1e3:.1f} ms per loop, "
          f"{batch.nodes} nodes, change {batch.change:.1e})")
    print(f"  adaptive quad_vec, per loop:     {quad:8.3f} s  (mean of {loops}; ratio {quad / (panels / k):.0f}x)")
    print(f"  largest relative difference:     {worst:.1e}")
    print(f"  flop bound (one complex {n}x{n} solve per node and loop): {flops / 1e6:.1f} Mflop; "
          f"{flops / panels / 1e9:.3f} Gflop/s achieved")


def _robust() -> None:
    from tdsuspension.studies import parse_study
    from tdsuspension.studies.robust import PopulationObjective

    text = ('format = 1\nroad = "harmonic"\n[factors]\nm_p = { values = [50.0, 70.0, 90.0, 120.0] }\n'
            'c2 = { values = [500.0, 1000.0, 1500.0] }\n[[controller]]\nname = "delay"\ng = 1.0\ntau = 0.5\n')
    objective = PopulationObjective(parse_study(text))
    rng = np.random.default_rng(4)
    swarm = np.column_stack([rng.uniform(-2e5, 2e5, 40), rng.uniform(0.0, 2.0, 40)])
    objective(swarm)                # warm: the exact stability tables of each member
    swarm = np.column_stack([rng.uniform(-2e5, 2e5, 40), rng.uniform(0.0, 2.0, 40)])
    started = time.perf_counter()
    objective(swarm)
    seconds = time.perf_counter() - started
    print(f"\nrobust objective, harmonic road, {len(objective.members)} members (grid values), swarm of 40")
    print(f"  {seconds:.3f} s per swarm: {40 / seconds:.0f} designs/s on the whole population, "
          f"{40 * len(objective.members) / seconds:.0f} member-designs/s")


def _margins() -> None:
    """Margins of a member's delayed cases: the study's one-channel path (one exact analysis
    per gain, one sweep of -P/Q1 per delay for the batch) against the general margins
    (matrix frequency sweeps) case by case, the same cases in the same run."""
    import dataclasses

    from tdsuspension.models import load_model
    from tdsuspension.stability.characteristic import plant_characteristic
    from tdsuspension.stability.channel_margins import one_channel_margins
    from tdsuspension.stability.margins import stability_margins

    print("\nstability margins (delay and gain), stable delayed cases of one plant")
    print(f"  {'model':<18}{'cases':>6}{'study path s/case':>20}{'general s/case':>17}{'ratio':>8}{'max |diff|':>12}")
    for name, gains, delays in (("seat-quarter-car", [18815.15, 9000.0, -30000.0, 18815.15],
                                 [0.868, 0.868, 0.3, 0.95]),
                                ("half-car", [3000.0, 30000.0, -150000.0, 3000.0], [0.05, 0.03, 0.074, 0.06])):
        plant = load_model(name)
        ch = plant.channels[0]
        characteristic = plant_characteristic(plant, channel=ch.name)
        one_channel_margins(characteristic, gains[:1], delays[:1])          # warm
        started = time.perf_counter()
        fast = one_channel_margins(plant_characteristic(plant, channel=ch.name), gains, delays)
        study = (time.perf_counter() - started) / len(gains)
        started = time.perf_counter()
        worst = 0.0
        for (g, tau), f in zip(zip(gains, delays), fast):
            loop = dataclasses.replace(plant, channels=(dataclasses.replace(ch, gain=g, delay=tau),)
                                       + plant.channels[1:])
            ref = stability_margins(loop)
            for m in ("delay", "gain"):
                for side in ("lower", "upper"):
                    a, b = getattr(f[m], side), getattr(getattr(ref, m), side)
                    if a is not None and b is not None:
                        worst = max(worst, abs(a - b) / max(abs(b), 1e-300))
        general = (time.perf_counter() - started) / len(gains)
        print(f"  {name:<18}{len(gains):>6}{study:>20.3f}{general:>17.3f}{general / study:>8.1f}{worst:>12.1e}")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--spectral", type=int, default=200, help="members of the delayed spectral study")
    parser.add_argument("--time", type=int, default=40, help="members of the time study")
    parser.add_argument("--large", type=int, default=100_000, help="cases of the large passive spectral study")
    parser.add_argument("--panels", type=int, default=32, help="delayed loops of the stationary-RMS batch")
    parser.add_argument("--models", type=int, default=1000, help="members of each plant preset's study")
    parser.add_argument("--road", choices=("harmonic", "random"), default="random",
                        help="the road of the plant presets' studies")
    parser.add_argument("--only", choices=("all", "large", "panels", "robust", "margins", "models"), default="all",
                        help="run one part (large: the cluster overhead on --large cases; panels, robust, margins, "
                             "models) or all of it")
    args = parser.parse_args()
    if args.only != "all":
        {"large": lambda: _large(args.large), "panels": lambda: _panels(args.panels), "robust": _robust,
         "margins": _margins, "models": lambda: _models(args.models, args.road)}[args.only]()
        return
    import dask
    import distributed

    from tdsuspension.studies import parse_study

    print(f"python {platform.python_version()}, numpy {np.__version__}, dask {dask.__version__}, "
          f"distributed {distributed.__version__}, {os.cpu_count()} CPUs, "
          f"load average {os.getloadavg()[0]:.1f}")
    n = 3 * 2        # the flop bound: one complex n x n solve per case, n = 3
    print(f"flop bound per spectral harmonic case: ~{4 * 8 / 3 * n ** 3:.0f} flops (~1 us); the rest is Python")
    warm_spectral = parse_study(SPECTRAL.format(samples=4, chunk="", delay=DELAY))
    _compare(parse_study(SPECTRAL.format(samples=args.spectral, chunk="", delay=DELAY)), warm_spectral,
             "spectral evaluator, harmonic road, passive + delayed (exact stability of every delayed case)")
    _compare(parse_study(TIME.format(samples=args.time)), parse_study(TIME.format(samples=2)),
             "time evaluator, paper's random road, 10 s at dt = 1 ms, passive + delayed")
    _large(args.large)
    _panels(args.panels)
    _robust()
    _margins()
    _models(args.models, args.road)


if __name__ == "__main__":
    main()
