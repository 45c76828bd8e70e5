"""``tdsuspension reproduce``: the whole paper end to end, as a report directory.

The report is written to a temporary directory beside the target and moved into place only
when complete, so an interrupted run never leaves a half report that looks whole.
"""

from __future__ import annotations

import json
import os
import platform
import shutil
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from .._json import dumps
from ..errors import ParameterError
from .context import ReportContext
from .document import Section, Table, write_html, write_markdown
from .stages import stage_frequency, stage_model, stage_stability

__all__ = ["reproduce", "ReproductionResult", "STAGES", "MARKER"]

#: (key, title, function) of every stage, in report order.
STAGES: list[tuple[str, str, Callable[[ReportContext], Section]]] = [
    ("model", "model and parameters", stage_model),
    ("frequency_response", "frequency response", stage_frequency),
    ("stability", "stability analysis", stage_stability),
]

#: Written to results.json so that a later run recognises a directory it may replace.
MARKER = "tdsuspension-reproduction"

TITLE = ("Reproduction of “Time-Delay Vibration Reduction Control of 3-DOF Vehicle Model "
         "with Vehicle Seat”")


@dataclass(frozen=True)
class ReproductionResult:
    out_dir: Path
    seconds: float
    stage_seconds: dict[str, float]

    def to_dict(self) -> dict[str, object]:
        return {"out_dir": str(self.out_dir), "seconds": self.seconds,
                "stage_seconds": dict(self.stage_seconds),
                "files": ["report.html", "report.md", "results.json", "figures/"]}


def _check_target(out: Path) -> None:
    if not out.exists():
        return
    marker = out / "results.json"
    try:
        ok = out.is_dir() and json.loads(marker.read_text()).get("generator") == MARKER
    except (OSError, ValueError):
        ok = False
    if not ok:
        raise ParameterError(
            f"--out = {str(out)!r} is not allowed: it exists and is not a tdsuspension report; "
            "choose a new directory"
        )


def _versions() -> dict[str, str]:
    import matplotlib
    import numpy
    import scipy
    import sympy

    from .. import __version__

    out = {"tdsuspension": __version__, "python": platform.python_version(),
           "numpy": numpy.__version__, "scipy": scipy.__version__, "sympy": sympy.__version__,
           "matplotlib": matplotlib.__version__}
    try:
        import numba

        out["numba"] = numba.__version__
    except ImportError:
        pass
    return out


def reproduce(out_dir: str | Path = "tdsuspension-results", *, quick: bool = False, seed: int = 2021,
              progress: Callable[[str], None] | None = None) -> ReproductionResult:
    """Run every stage and write report.html, report.md, results.json and figures/.

    Parameters
    ----------
    out_dir : str or Path
        Target directory. An existing one is replaced only if it holds an earlier
        tdsuspension report; otherwise this is an error.
    quick : bool
        Reduced settings for a fast check (used by the test suite).
    seed : int
        Seed of all random choices.
    progress : callable, optional
        Receives one line per stage (the CLI prints them on stderr).

    Raises
    ------
    ParameterError
        If `out_dir` exists and is not an earlier report.
    """
    out = Path(out_dir).resolve()
    _check_target(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    say = progress or (lambda line: None)
    started = time.perf_counter()
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.partial-", dir=out.parent))
    umask = os.umask(0)
    os.umask(umask)
    tmp.chmod(0o777 & ~umask)  # mkdtemp makes it private; the report is an ordinary directory
    try:
        ctx = ReportContext(workdir=tmp, quick=quick, seed=seed)
        sections: list[Section] = []
        timings: dict[str, float] = {}
        for i, (key, title, stage) in enumerate(STAGES, start=1):
            say(f"[{i}/{len(STAGES)}] {title} ...")
            t0 = time.perf_counter()
            sections.append(stage(ctx))
            timings[key] = time.perf_counter() - t0
            say(f"[{i}/{len(STAGES)}] {title}: {timings[key]:.1f} s")
        total = time.perf_counter() - started
        metadata = {
            "versions": _versions(), "seed": seed, "quick": quick,
            "platform": platform.platform(), "cpu_count": os.cpu_count(),
            "command": " ".join(["tdsuspension", "reproduce"] + sys.argv[2:]) if sys.argv else "",
            "stage_seconds": timings, "total_seconds": total,
        }
        ctx.results["metadata"] = metadata
        sections.append(Section("Run metadata").add(
            Table("Versions", ["package", "version"], [[k, v] for k, v in metadata["versions"].items()]),
            Table("Wall time per stage", ["stage", "seconds"],
                  [[k, f"{v:.2f}"] for k, v in timings.items()] + [["total", f"{total:.2f}"]]),
            f"Seed: {seed}. Quick mode: {'yes' if quick else 'no'}. Platform: {metadata['platform']}.",
        ))
        intro = ("Every number below was computed by tdsuspension in this run; the paper's values "
                 "stand beside ours, and where they differ the text says why.")
        write_html(tmp / "report.html", TITLE, sections, intro=intro)
        write_markdown(tmp / "report.md", TITLE, sections, intro=intro)
        (tmp / "results.json").write_text(dumps({"generator": MARKER, **ctx.results}) + "\n",
                                          encoding="utf-8")
        if out.exists():
            old = out.with_name(f".{out.name}.old-{os.getpid()}")
            out.rename(old)
            tmp.rename(out)
            shutil.rmtree(old, ignore_errors=True)
        else:
            tmp.rename(out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return ReproductionResult(out_dir=out, seconds=time.perf_counter() - started,
                              stage_seconds=timings)
