"""Design studies on a real local Dask cluster: 2 worker processes on 127.0.0.1."""

from __future__ import annotations

from functools import partial

import numpy as np
import pandas as pd
import pytest

from studies_helpers import CONTROLLERS, HARMONIC, killing_evaluate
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


#: Members alternate between three plants (a grid of dampers inside each draw of the road
#: frequency): the default chunking packs each plant's members together.
SHARED = """
format = 1
name = "shared-plants"
road = "harmonic"
evaluator = "spectral"
seed = 5
samples = 12
sampling = "random"

[factors]
omega = { distribution = "uniform", low = 4.0, high = 9.0 }
c2 = { values = [1000.0, 1500.0, 2000.0] }

""" + CONTROLLERS


def test_default_chunks_keep_a_plant_together_and_the_cluster_gives_the_same_table(cluster, tmp_path):
    from tdsuspension.studies.cases import members
    from tdsuspension.studies.evaluators import evaluate_members
    from tdsuspension.studies.execution import _members_per_chunk, chunk_plan

    study = parse_study(SHARED)
    population = members(study)
    size = _members_per_chunk(study, len(population))
    chunks = chunk_plan(study, population, size)
    assert sorted(m.index for c in chunks for m in c) == list(range(len(population)))
    assert all(len(c) <= size for c in chunks) and len(chunks) > 1
    # consecutive members belong to three plants; each chunk holds one plant's members
    assert len({m.value("c2") for m in population[:3]}) == 3
    assert all(len({m.value("c2") for m in c}) == 1 for c in chunks)
    assert len(chunk_plan(study, population, size, rule="contiguous")[0]) == size
    inside = run_study(study, workers=0)
    run = execute(study, out=tmp_path / "out", scheduler=cluster.scheduler_address)
    pd.testing.assert_frame_equal(run.frame, inside)
    # batching a plant's members changes nothing beyond rounding: each member alone
    alone = pd.DataFrame([row for m in population for row in evaluate_members(study, [m])])
    for name in ("passenger_acceleration", "tire_dynamic_load", "objective"):
        assert np.allclose(inside[name], alone[name], rtol=1e-12, atol=0, equal_nan=True)
    assert (inside["status"] == alone["status"]).all() and (inside["status"] == "ok").any()
