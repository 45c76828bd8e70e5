"""Design studies on a real local Dask cluster: 2 worker processes on 127.0.0.1."""

from __future__ import annotations

from functools import partial

import pandas as pd
import pytest

from studies_helpers import HARMONIC, killing_evaluate
from tdsuspension.studies import execute, parse_study, read_table, run_study


@pytest.fixture(scope="module")
def cluster():
    import logging

    from dask.distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None,
                      scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"},
                      silence_logs=logging.ERROR) as local:
        yield local


@pytest.fixture(scope="module")
def reference():
    return run_study(parse_study(HARMONIC), workers=0)


def test_cluster_gives_the_in_process_table(cluster, reference, tmp_path):
    assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
    run = execute(parse_study(HARMONIC), out=tmp_path / "out", scheduler=cluster.scheduler_address)
    assert run.workers == f"scheduler {cluster.scheduler_address}"
    pd.testing.assert_frame_equal(run.frame, reference)
    pd.testing.assert_frame_equal(read_table(tmp_path / "out"), reference)


def test_one_local_worker_gives_the_same_table():
    study = parse_study(HARMONIC.replace("samples = 8", "samples = 2"))
    run = execute(study, workers=1)
    assert run.workers == "local cluster, 1 worker process"
    pd.testing.assert_frame_equal(run.frame, run_study(study, workers=0))


def test_a_killed_worker_loses_nothing(cluster, reference, tmp_path):
    marker = tmp_path / "killed"
    evaluate = partial(killing_evaluate, marker=str(marker), member=6)
    run = execute(parse_study(HARMONIC), out=tmp_path / "out", scheduler=cluster.scheduler_address,
                  evaluate=evaluate)
    assert marker.exists()              # a worker did die on member 6
    table = read_table(tmp_path / "out")
    assert sorted(table["case"]) == list(range(run.cases))      # every case exactly once
    assert run.failed == 0
    pd.testing.assert_frame_equal(table, reference)
