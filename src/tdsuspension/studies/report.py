"""What a study's table says: statistics per controller, probability of instability,
exceedance, Sobol' indices; :func:`write_report` adds the figures
(:mod:`tdsuspension.plotting.studies`) in ``DIR/report/``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ParameterError

__all__ = ["StudyReport", "summarise", "sobol_indices", "write_report", "REPORT_DIR"]

REPORT_DIR = "report"
#: Quantiles reported for every statistic.
QUANTILES = (0.05, 0.5, 0.95)


def _factors(frame) -> list[str]:
    from .spec import parse_study

    study = parse_study(frame.attrs.get("study", ""), label="the table's study")
    return [f.name for f in study.factors], study


def sobol_indices(frame, *, output: str, controller: str) -> dict[str, dict[str, float]] | None:
    """First- and total-order Sobol' indices of `output` for `controller`'s rows of a
    Saltelli study (``scipy.stats.sobol_indices`` on the A, B and AB blocks).

    Returns None when the study is not a Saltelli one or a needed case is not ``ok``.
    When the study has grid factors, the indices are of the output averaged over the grid.
    """
    from scipy.stats import sobol_indices as scipy_sobol

    if "block" not in frame:
        return None
    _, study = _factors(frame)
    rows = frame[frame["controller"] == controller]
    if rows.empty or (rows["status"] != "ok").any() or output not in rows:
        return None
    per_draw = rows.groupby("draw", sort=True).agg(block=("block", "first"), value=(output, "mean"))
    names = [f.name for f in study.distributed_factors]
    n = study.samples
    blocks = {b: g["value"].to_numpy() for b, g in per_draw.groupby("block", sort=False)}
    if any(len(blocks.get(k, ())) != n for k in ["A", "B", *(f"AB:{k}" for k in names)]):
        return None
    result = scipy_sobol(func={"f_A": blocks["A"][None, :], "f_B": blocks["B"][None, :],
                               "f_AB": np.stack([blocks[f"AB:{k}"][None, :] for k in names])}, n=n)
    first = np.atleast_1d(result.first_order).ravel()
    total = np.atleast_1d(result.total_order).ravel()
    return {k: {"first_order": float(first[i]), "total_order": float(total[i])} for i, k in enumerate(names)}


@dataclass(frozen=True)
class StudyReport:
    """Per controller: cases by status, probability of instability, quantiles of each
    objective output and of the objective; Sobol' indices (Saltelli studies)."""

    name: str
    cases: int
    controllers: dict[str, dict]
    sobol: dict[str, dict] = field(default_factory=dict)
    figures: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, object]:
        return {"name": self.name, "cases": self.cases, "controllers": self.controllers, "sobol": self.sobol,
                "figures": list(self.figures)}


def summarise(frame) -> StudyReport:
    """The statistics of a study table (see :class:`StudyReport`)."""
    _, study = _factors(frame)
    weights = [k for k in _objective_outputs(frame)]
    controllers = {}
    sobol = {}
    for label in dict.fromkeys(frame["controller"]):
        rows = frame[frame["controller"] == label]
        counts = {str(k): int(v) for k, v in rows["status"].value_counts().items()}
        decided = counts.get("ok", 0) + counts.get("unstable", 0)
        ok = rows[rows["status"] == "ok"]
        stats = {}
        for name in [*weights, "objective"]:
            values = ok[name].to_numpy(dtype=float) if name in ok else np.array([])
            values = values[np.isfinite(values)]
            stats[name] = ({"mean": float(values.mean()), **{f"q{int(q * 100):02d}": float(np.quantile(values, q))
                                                            for q in QUANTILES}, "max": float(values.max())}
                           if values.size else None)
        controllers[label] = {"cases": int(len(rows)), "statuses": counts,
                              "probability_unstable": counts.get("unstable", 0) / decided if decided else None,
                              "statistics": stats}
        if study.sampling == "saltelli":
            sobol[label] = {name: sobol_indices(frame, output=name, controller=label)
                            for name in [*weights, "objective"]}
    return StudyReport(name=study.name, cases=int(len(frame)), controllers=controllers, sobol=sobol)


def _objective_outputs(frame) -> list[str]:
    _, study = _factors(frame)
    return [k for k, _ in study.plant().objective.weights]


def write_report(directory, *, option: str = "DIR") -> StudyReport:
    """Summarise the study in `directory` and draw its figures in ``directory/report/``.

    Raises
    ------
    ParameterError
        If `directory` holds no study table.
    """
    from ..plotting.studies import study_figures
    from .storage import StudyDirectory, read_table

    path = Path(directory)
    if not (path / "results.parquet").is_file():
        raise ParameterError(f"{option} = {str(directory)!r} is not allowed: it holds no results.parquet "
                             "(run 'tdsuspension study run STUDY.toml --out DIR' first)")
    with StudyDirectory(path, option=option).open(create=False):
        frame = read_table(path)
        frame.attrs["factors"] = _factors(frame)[0]
        report = summarise(frame)
        out = path / REPORT_DIR
        out.mkdir(exist_ok=True)
        figures = study_figures(frame, out, report=report, objective_outputs=_objective_outputs(frame))
    import json

    from .._json import to_jsonable

    report = StudyReport(name=report.name, cases=report.cases, controllers=report.controllers, sobol=report.sobol,
                         figures=tuple(str(f) for f in figures))
    (out / "summary.json").write_text(json.dumps(to_jsonable(report.to_dict()), indent=2), encoding="utf-8")
    return report
