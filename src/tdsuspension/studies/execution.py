"""Running a study: chunks of members on Dask (or in this process), each written when done.

The population is cut into chunks of whole members (every controller of a member in the
same chunk, so that its passive reference is computed once). On Dask each chunk is one
task; the scheduler moves the task of a lost worker to another, and a chunk that raises is
retried, then computed member by member and case by case, so that a failing case is
recorded (``status = "failed"`` with its error) and the others are kept. Finished chunks
are written to the study directory at once: an interrupted run keeps them and
``resume=True`` computes only the missing ones.
"""

from __future__ import annotations

import logging
import math
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from .._validation import check_real
from ..errors import ParameterError
from .cases import Member, members
from .evaluators import _base_row, columns, evaluate_case, evaluate_members
from .spec import Study, read_study
from .storage import StudyDirectory, frame_of, versions

__all__ = ["StudyRun", "execute", "run_study", "default_evaluate", "MAX_WORKERS"]

#: Largest number of local worker processes.
MAX_WORKERS = 1024
#: Chunks per study when the study file does not say (cases per chunk = members / this).
CHUNKS = 64
#: Most members in one chunk by default.
MAX_MEMBERS_PER_CHUNK = 256


def default_evaluate(study: Study, chunk: list[Member], *, controller: int | None = None) -> list[dict]:
    """The rows of `chunk` (all its cases, or only controller number `controller`)."""
    if controller is None:
        return evaluate_members(study, chunk)
    return [evaluate_case(study, m, controller) for m in chunk]


def _failed_row(study: Study, member: Member, controller: int, exc: BaseException) -> dict:
    spec = study.controllers[controller]
    row = _base_row(study, member, spec, member.index * len(study.controllers) + controller)
    row.update(status="failed", error=f"{type(exc).__name__}: {exc}")
    return row


@dataclass(frozen=True)
class StudyRun:
    """What a run did: cases, completed (any status but ``failed``), failed, wall time (s),
    cases computed now and found written, the table's path, workers, and the table."""

    cases: int
    completed: int
    failed: int
    seconds: float
    computed: int
    resumed: int
    results: str | None
    workers: str
    statuses: dict[str, int]
    frame: object = field(repr=False, compare=False, default=None)

    def to_dict(self) -> dict[str, object]:
        return {"cases": self.cases, "completed": self.completed, "failed": self.failed,
                "seconds": self.seconds, "computed": self.computed, "resumed": self.resumed,
                "results": self.results, "workers": self.workers, "statuses": dict(self.statuses)}


def _chunks(items: list[Member], size: int) -> list[list[Member]]:
    return [items[i:i + size] for i in range(0, len(items), size)]


def _members_per_chunk(study: Study, n_members: int) -> int:
    if study.chunk is not None:
        return max(1, study.chunk // len(study.controllers))
    return max(1, min(MAX_MEMBERS_PER_CHUNK, math.ceil(n_members / CHUNKS)))


# ---------------------------------------------------------------------- backends
class _InProcess:
    name = "in-process"

    def run(self, study, tasks, evaluate, on_done):
        for key, chunk in tasks:
            try:
                rows = evaluate(study, chunk)
            except Exception:          # noqa: BLE001 - isolate it, case by case below
                rows = self._by_case(study, chunk, evaluate)
            on_done(key, rows)

    def _by_case(self, study, chunk, evaluate):
        rows = []
        for member in chunk:
            for i in range(len(study.controllers)):
                try:
                    rows.extend(evaluate(study, [member], controller=i))
                except Exception as exc:   # noqa: BLE001 - recorded with its error
                    rows.append(_failed_row(study, member, i, exc))
        return rows

    def close(self):
        pass


def _case_task(study, member, controller, evaluate):
    return evaluate(study, [member], controller=controller)


class _Dask:
    def __init__(self, *, workers: int | None, scheduler: str | None) -> None:
        from dask.distributed import Client, LocalCluster

        self.cluster = None
        if scheduler is not None:
            try:
                self.client = Client(scheduler, timeout=10)
            except (OSError, TimeoutError, ValueError) as exc:
                raise ParameterError(f"--scheduler = {scheduler!r} is not allowed: cannot connect to a Dask "
                                     f"scheduler there ({exc})") from None
            self.name = f"scheduler {scheduler}"
        else:
            n = workers or os.cpu_count() or 1
            # the scheduler's HTTP server (health, metrics) on a free loopback port, no dashboard;
            # one core per worker process, numba's threads included
            self.cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1",
                                        scheduler_port=0, dashboard_address=None, silence_logs=logging.ERROR,
                                        scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"},
                                        env={"NUMBA_NUM_THREADS": "1"})
            self.client = Client(self.cluster)
            self.name = f"local cluster, {n} worker process{'es' if n != 1 else ''}"

    def run(self, study, tasks, evaluate, on_done):
        from dask.distributed import as_completed

        client = self.client
        remote_study = client.scatter(study, broadcast=True)
        futures = {}
        for key, chunk in tasks:
            future = client.submit(evaluate, remote_study, chunk, retries=1, pure=False, key=f"study-chunk-{key}-"
                                   f"{os.getpid()}-{time.monotonic_ns()}")
            futures[future] = (key, chunk)
        for future in as_completed(futures):
            key, chunk = futures.pop(future)
            if future.status == "finished":
                on_done(key, future.result())
                continue
            on_done(key, self._by_case(remote_study, study, chunk, evaluate))
            future.release()

    def _by_case(self, remote_study, study, chunk, evaluate):
        from dask.distributed import wait

        cases = {(m.index, i): self.client.submit(_case_task, remote_study, m, i, evaluate, pure=False)
                 for m in chunk for i in range(len(study.controllers))}
        wait(list(cases.values()))
        rows = []
        by_index = {m.index: m for m in chunk}
        for (index, i), future in cases.items():
            if future.status == "finished":
                rows.extend(future.result())
            else:
                rows.append(_failed_row(study, by_index[index], i, future.exception()))
        return rows

    def close(self):
        try:
            self.client.close()
        finally:
            if self.cluster is not None:
                self.cluster.close()


# ---------------------------------------------------------------------- run
def _progress(total: int, initial: int):
    if not sys.stderr.isatty():
        return None
    try:
        from tqdm import tqdm
    except ImportError:
        return None
    return tqdm(total=total, initial=initial, unit="case", file=sys.stderr, dynamic_ncols=True)


def execute(study: Study | str | Path, *, out: str | Path | None = None, resume: bool = False,
            workers: int | None = None, scheduler: str | None = None, csv: bool = False,
            evaluate=None, progress: bool | None = None) -> StudyRun:
    """Run a study; write its directory when `out` is given.

    Parameters
    ----------
    study : Study or path
    out : path, optional
        The study directory (see :mod:`.storage`); None keeps the table in memory only.
    resume : bool
        Compute only the chunks `out` does not hold yet.
    workers : int, optional
        Local Dask worker processes (default: this machine's cores); 0 computes in this
        process.
    scheduler : str, optional
        Address of an existing Dask scheduler (``tcp://host:8786``).
    csv : bool
        Write ``results.csv`` beside the Parquet table.
    evaluate : callable, optional
        ``evaluate(study, members, *, controller=None) -> rows`` (default
        :func:`default_evaluate`); it must be importable by the workers.
    progress : bool, optional
        A progress bar on stderr (default: when stderr is a terminal).

    Returns
    -------
    StudyRun
    """
    from ._deps import require

    require()
    if not isinstance(study, Study):
        study = read_study(study)
    if workers is not None:
        workers = check_real("--workers", workers, integer=True, nonnegative=True, high=MAX_WORKERS)
    if scheduler is not None and workers:
        raise ParameterError(f"--workers = {workers} is not allowed with --scheduler: the cluster has its own")
    if resume and out is None:
        raise ParameterError("--resume is not allowed without --out: there is nothing to resume from")
    evaluate = default_evaluate if evaluate is None else evaluate
    started = time.perf_counter()
    population = members(study)
    n_cases = len(population) * len(study.controllers)
    directory = None if out is None else StudyDirectory(out).open(create=True)
    try:
        size = _members_per_chunk(study, len(population))
        done: set[int] = set()
        if directory is not None:
            manifest = directory.manifest()
            if manifest is not None:
                if not resume:
                    raise ParameterError(f"--out = {str(out)!r} is not allowed: it holds a study already; add "
                                         "--resume to finish it, or give another directory")
                if manifest.get("study") != study.text:
                    raise ParameterError(f"--resume is not allowed with --out = {str(out)!r}: it holds another "
                                         "study (its study file differs from this one)")
                size = int(manifest["members_per_chunk"])
                done = directory.done_chunks()
            else:
                directory.write_manifest({"format": 1, "study": study.text, "cases": n_cases,
                                          "members_per_chunk": size, "versions": versions()})
        chunks = _chunks(population, size)
        tasks = [(k, chunk) for k, chunk in enumerate(chunks) if k not in done]
        resumed = sum(len(chunks[k]) for k in done if k < len(chunks)) * len(study.controllers)
        names = columns(study)
        kept: dict[int, object] = {}
        bar = _progress(n_cases, resumed) if progress is None else (
            _progress(n_cases, resumed) if progress else None)

        def on_done(key, rows):
            frame = frame_of(rows, names)
            if directory is not None:
                directory.write_part(key, frame)
            else:
                kept[key] = frame
            if bar is not None:
                bar.update(len(frame))

        # nothing missing: no cluster is started
        backend = _InProcess() if (not tasks or (workers == 0 and scheduler is None)) else _Dask(
            workers=workers, scheduler=scheduler)
        try:
            backend.run(study, tasks, evaluate, on_done)
        finally:
            backend.close()
            if bar is not None:
                bar.close()
        if directory is not None:
            frame = directory.read_parts()
        else:
            import pandas as pd

            frame = pd.concat([kept[k] for k in sorted(kept)], ignore_index=True) if kept else frame_of([], names)
        cases = frame["case"].to_numpy() if len(frame) else []
        if len(frame) != n_cases or len(set(cases)) != n_cases:
            raise RuntimeError(f"the study table has {len(frame)} rows for {n_cases} cases")
        path = None
        if directory is not None:
            path = str(directory.write_table(frame, study_text=study.text, csv=csv))
        statuses = {str(k): int(v) for k, v in frame["status"].value_counts().items()}
        failed = statuses.get("failed", 0)
        return StudyRun(cases=n_cases, completed=n_cases - failed, failed=failed,
                        seconds=time.perf_counter() - started, computed=n_cases - resumed, resumed=resumed,
                        results=path, workers=backend.name, statuses=statuses, frame=frame)
    finally:
        if directory is not None:
            directory.close()
            directory.discard_if_empty()


def run_study(study: Study | str | Path, *, out: str | Path | None = None, resume: bool = False,
              workers: int | None = None, scheduler: str | None = None, csv: bool = False):
    """Run a study and return its table (one row per case) as a ``pandas.DataFrame``.

    See :func:`execute` for the parameters; ``workers=0`` computes in this process.

    """
    return execute(study, out=out, resume=resume, workers=workers, scheduler=scheduler, csv=csv).frame
