"""Throughput of design studies: cases per second of the spectral and the time evaluator in
this process, on a local Dask cluster of 1 and 2 workers, and on a plain
``concurrent.futures.ProcessPoolExecutor`` over the same chunks (the other tool, measured
in the same run); the overhead of the cluster path against the in-process path for a large
spectral study; and a flop-count bound per case.

Run:  OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_studies.py [--large 100000]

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


def _pool_chunk(args):
    from tdsuspension.studies.execution import default_evaluate

    study, chunk = args
    return default_evaluate(study, chunk)


def _pool(study, executor) -> float:
    chunks = _all_chunks(study)
    start = time.perf_counter()
    rows = [r for part in executor.map(_pool_chunk, [(study, c) for c in chunks]) for r in part]
    assert len(rows) == sum(len(c) for c in chunks) * len(study.controllers)
    return time.perf_counter() - start


def _run(study, **kwargs):
    from tdsuspension.studies import execute

    start = time.perf_counter()
    result = execute(study, progress=False, **kwargs)
    return time.perf_counter() - start, result


def _row(label: str, cases: int, seconds: float, reference: float | None = None) -> None:
    ratio = "" if reference is None else f"{seconds / reference:>9.2f}"
    print(f"  {label:<38}{cases:>8}{seconds:>10.2f}{cases / seconds:>12.1f}{ratio}")


def _cluster(n: int):
    import logging

    from dask.distributed import LocalCluster

    start = time.perf_counter()
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1",
                           dashboard_address=None, silence_logs=logging.ERROR,
                           scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"})
    return cluster, time.perf_counter() - start


def _compare(study, warm, label: str, *, pool: bool = True, workers=(1, 2)) -> None:
    """Each path warmed first on `warm` (imports, numba compilation), then timed on `study`."""
    import pandas as pd

    print(f"\n{label}")
    print(f"  {'path (warm)':<38}{'cases':>8}{'s':>10}{'cases/s':>12}{'/ in-proc':>9}")
    _run(warm, workers=0)
    t0, base = _run(study, workers=0)
    _row("in-process", base.cases, t0)
    for n in workers:
        cluster, startup = _cluster(n)
        try:
            first, _ = _run(warm, scheduler=cluster.scheduler_address)
            t, result = _run(study, scheduler=cluster.scheduler_address)
        finally:
            cluster.close()
        pd.testing.assert_frame_equal(result.frame, base.frame)
        _row(f"Dask LocalCluster, {n} worker(s)", base.cases, t, t0)
        print(f"    (cluster start {startup:.1f} s; first study on fresh workers {first:.1f} s)")
    if pool:
        import multiprocessing

        context = multiprocessing.get_context("fork")
        start = time.perf_counter()
        with ProcessPoolExecutor(2, mp_context=context) as executor:
            list(executor.map(_pool_chunk, [(warm, c) for c in _all_chunks(warm)]))
            t = _pool(study, executor)
        _row("ProcessPoolExecutor (fork), 2 procs", base.cases, t, t0)


def _all_chunks(study):
    from tdsuspension.studies.cases import members
    from tdsuspension.studies.execution import _chunks, _members_per_chunk

    population = members(study)
    return _chunks(population, _members_per_chunk(study, len(population)))


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--spectral", type=int, default=200, help="members of the delayed spectral study")
    parser.add_argument("--time", type=int, default=40, help="members of the time study")
    parser.add_argument("--large", type=int, default=100_000, help="cases of the large passive spectral study")
    args = parser.parse_args()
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
    large = parse_study(SPECTRAL.format(samples=args.large, chunk="chunk = 1000", delay=""))
    _compare(large, parse_study(SPECTRAL.format(samples=4, chunk="", delay="")),
             f"large spectral study: {args.large} passive cases (eigenvalue stability, line response)",
             pool=False, workers=(2,))


if __name__ == "__main__":
    main()
