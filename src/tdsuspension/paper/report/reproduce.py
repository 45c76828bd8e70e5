"""``tdsuspension reproduce``: the whole paper end to end, as a report directory.

The report is written to a temporary directory beside the target and moved into place only
when complete, so an interrupted run never leaves a half report that looks whole; an
existing directory is replaced only if it holds an earlier report (its results.json
carries :data:`MARKER`) and nothing else: every file in it must be one the earlier run
wrote (listed in its results.json). The target is checked when the run starts and again
when the report is moved into place, while a lock beside it (``.NAME.lock``, released by
the system if the process dies) keeps a second run from writing the same directory.

Stages
------
:data:`STAGES` lists the report's sections in report order; each :class:`Stage` may name
stages it needs (``after``), and they are computed in an order that respects those needs
(:func:`compute_order`): the stability section (3) marks and classifies the optima that
the optimisation (4) finds, so 4 is computed before 3. The run metadata (7) is written last.

results.json
------------
Every number of the report, under these keys (:data:`RESULT_KEYS`; a test checks the
file against this list):

``generator``
    ``"tdsuspension-reproduction"`` (:data:`MARKER`).
``model``
    ``parameters`` (Table 1 unless the run was given another vehicle, SI),
    ``nondimensional`` (Eq. 6-8 groups), ``nondimensional_at_paper_optima`` (with g1 and
    tau* of the paper's two optima), ``static_tire_load_N``, ``state_space`` (A, B, E of Eq. 5).
``frequency_response``
    ``passive_peaks`` (H1, H2: omega_rad_s, frequency_hz, magnitude), ``paper_peaks``,
    ``harmonic_optimum_peaks``.
``stability``
    ``optima`` (every optimum, the paper's and ours: g, tau, g1, sign list, real roots of
    F, Theorem 1 classification, stable at tau, rightmost root, crossings...),
    ``g1_zeta2_map`` (Figure 3), ``gain_delay_chart``, ``characteristic_at_unit_gain``.
``optimization``
    ``settings`` (method, particles, iterations, seed, PSO options, bounds, the
    time-domain evaluator's hold, step and windows, z_max, static load, weights) and
    ``roads``, one entry per scenario (``paper-harmonic``, ``paper-random``): ``time`` and
    ``spectral`` (each search: optimum, J, terms, history per iteration), ``points``
    (the paper's point and both optima on both objectives: J, feasibility, violated
    constraints, RMS ratios), ``our_optimum`` (g, tau, source, J on both objectives),
    ``paper_optimum``, ``paper_optimum_opposite_sign``, ``passive_rms``, ``survey``
    (spectral search per seed), ``scenario``; harmonic only: ``resonators`` (the
    delayed-resonator family with J, Theorem 1 and decay rate of each).
``comparison``
    per scenario (``paper-harmonic``, ``paper-random``): ``controllers`` (per controller
    key -- passive, backstepping, delay-paper, delay-ours, skyhook, skyhook-semiactive,
    lqr: rms and peak of the steady-state window, ``with_transient`` window, exact
    stationary RMS, actuator force, stability check, parameters), ``window``,
    ``improvement_vs_passive_percent``, ``improvement_vs_backstepping_percent``,
    ``with_transient`` improvements, ``paper_table`` (Table 3/4 as printed),
    ``versus_paper`` and ``peaks_versus_paper`` (ours, paper, difference per quantity),
    ``paper_peaks``, ``labels``, ``simulation`` (hold, dt, duration, settle); harmonic
    only: ``window_diagnostic`` (RMS over [0, T] and the T matching the paper).
``comfort``
    per scenario (``paper-harmonic``, ``paper-random``): ``window`` and ``controllers.<key>.passenger`` / ``.body`` (a_w with
    W_k, a_w with Eq. 23, VDV, crest factor, comfort reactions);
    ``weights_at_harmonic_frequency``.
``metadata``
    ``versions``, ``seed``, ``quick``, ``platform``, ``cpu_count``, ``command``,
    ``stage_seconds``, ``total_seconds``, ``compute_order``, ``parameters``,
    ``scenarios`` (every scenario used: road, duration, settle, dt, seed), ``settings``
    (run sizes), ``simulation``, ``files`` (every file of the report directory, relative
    paths: what a later run may replace).
"""

from __future__ import annotations

import json
import os
import platform
import shutil
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from ..._io import check_output_dir
from ..._json import dumps
from ...errors import ParameterError
from ._target import (MARKER, TargetLock, earlier_report, make_parents, move_into_place, reason,
                      remove_created, sibling, written_files)
from .comfort import stage_comfort
from .comparisons import stage_comparison
from .context import ReportContext
from .document import Section, Table, write_html, write_markdown
from .optimization import stage_optimization
from .stages import stage_frequency, stage_model, stage_stability

__all__ = ["reproduce", "ReproductionResult", "Stage", "STAGES", "MARKER", "RESULT_KEYS",
           "compute_order"]


@dataclass(frozen=True)
class Stage:
    """One section of the report.

    Attributes
    ----------
    key : str
        Its key in results.json and in the wall-time table.
    title : str
        Progress line.
    run : callable
        ``run(ctx) -> Section``.
    after : tuple of str
        Keys of the stages whose results it reads (computed first).
    """

    key: str
    title: str
    run: Callable[[ReportContext], Section]
    after: tuple[str, ...] = ()


#: Every stage, in report order (sections 1-6; the run metadata is section 7).
STAGES: tuple[Stage, ...] = (
    Stage("model", "model and parameters", stage_model),
    Stage("frequency_response", "frequency response", stage_frequency),
    Stage("stability", "stability analysis", stage_stability, after=("optimization",)),
    Stage("optimization", "optimisation of (g, tau)", stage_optimization),
    Stage("comparison", "controller comparisons", stage_comparison, after=("optimization",)),
    Stage("comfort", "ISO 2631-1 comfort", stage_comfort, after=("comparison",)),
)

#: Top-level keys of results.json and the keys each must hold (see the module docstring).
RESULT_KEYS: dict[str, tuple[str, ...]] = {
    "generator": (),
    "model": ("parameters", "nondimensional", "nondimensional_at_paper_optima", "static_tire_load_N",
              "state_space"),
    "frequency_response": ("passive_peaks", "paper_peaks", "harmonic_optimum_peaks"),
    "stability": ("optima", "g1_zeta2_map", "gain_delay_chart", "characteristic_at_unit_gain"),
    "optimization": ("settings", "roads"),
    "comparison": ("paper-harmonic", "paper-random"),
    "comfort": ("paper-harmonic", "paper-random", "weights_at_harmonic_frequency"),
    "metadata": ("versions", "seed", "quick", "platform", "cpu_count", "command", "stage_seconds",
                 "total_seconds", "compute_order", "parameters", "scenarios", "settings", "simulation",
                 "files"),
}



def compute_order(stages: Sequence[Stage]) -> list[Stage]:
    """The stages in an order where each comes after those it needs (report order otherwise).

    Raises
    ------
    ParameterError
        If a stage needs an unknown stage or the needs form a cycle.
    """
    by_key = {s.key: s for s in stages}
    for s in stages:
        for need in s.after:
            if need not in by_key:
                raise ParameterError(f"stage {s.key!r} needs {need!r}, which is not allowed: no such stage")
    done: list[Stage] = []
    placed: set[str] = set()
    while len(done) < len(stages):
        ready = [s for s in stages if s.key not in placed and all(n in placed for n in s.after)]
        if not ready:
            left = [s.key for s in stages if s.key not in placed]
            raise ParameterError(f"stages {left!r} are not allowed: their needs form a cycle")
        done.append(ready[0])
        placed.add(ready[0].key)
    return done


TITLE = ("Reproduction of “Time-Delay Vibration Reduction Control of 3-DOF Vehicle Model "
         "with Vehicle Seat”")


@dataclass(frozen=True)
class ReproductionResult:
    out_dir: Path
    seconds: float
    stage_seconds: dict[str, float]
    files: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, object]:
        return {"out_dir": str(self.out_dir), "seconds": self.seconds,
                "stage_seconds": dict(self.stage_seconds), "files": list(self.files)}


def _versions() -> dict[str, str]:
    import matplotlib
    import numpy
    import scipy
    import sympy

    from ... import __version__

    out = {"tdsuspension": __version__, "python": platform.python_version(),
           "numpy": numpy.__version__, "scipy": scipy.__version__, "sympy": sympy.__version__,
           "matplotlib": matplotlib.__version__}
    try:
        import numba

        out["numba"] = numba.__version__
    except ImportError:
        pass
    return out


def _metadata_section(ctx: ReportContext, metadata: dict, order: list[Stage], numbers: dict) -> Section:
    params = metadata["parameters"]
    scen_rows = []
    for name, sc in metadata["scenarios"].items():
        scen_rows.append([name, sc["description"], f"{sc['duration']:g}", f"{sc['settle']:g}",
                          f"{sc['dt'] * 1e3:g}", str(sc["seed"])])
    sim = metadata["simulation"]
    timing_rows = [[str(numbers[s.key]), s.title, f"{metadata['stage_seconds'][s.key]:.2f}"] for s in order]
    timing_rows.append(["", "total up to writing the files", f"{metadata['total_seconds']:.2f}"])
    settings = metadata["settings"]
    return Section("Run metadata").add(
        f"Command: `{metadata['command']}`. Seed {metadata['seed']} (road phases of the random road and "
        f"the optimiser; the spectral survey uses seeds {metadata['seed']} to "
        f"{metadata['seed'] + settings['spectral_seeds'] - 1}). Quick mode: "
        f"{'yes (reduced sizes, not the paper settings)' if metadata['quick'] else 'no (the paper settings)'}. "
        f"Platform: {metadata['platform']}, {metadata['cpu_count']} CPUs.",
        Table("Versions", ["package", "version"], [[k, v] for k, v in metadata["versions"].items()]),
        Table("Vehicle parameters used (Table 1)", ["parameter", "value (SI)"],
              [[f"`{k}`", f"{v:g}"] for k, v in params.items()]),
        Table("Scenarios used", ["scenario", "road", "duration (s)", "settle (s)", "dt (ms)", "seed"],
              scen_rows),
        Table("Run settings", ["setting", "value"],
              [["optimiser", f"adaptive PSO, {settings['particles']} particles, {settings['iterations']} iterations"],
               ["spectral survey", f"{settings['spectral_seeds']} seeds"],
               ["time simulation", f"{sim['hold']} input hold (the paper's method), step = the scenario's dt, "
                                   f"from a rest history; optimiser batches keep no states"],
               ["suspension working space z_max", f"{sim['z_max']:g} m"]]),
        Table("Wall time per stage, in the order computed", ["section", "stage", "seconds"], timing_rows),
    )


#: The file that marks a directory being written by a run (``.NAME.partial-XXXXXXXX``): a
#: run killed by SIGKILL leaves it behind, and the next run into the same target, holding
#: the target's lock (so that no other run is writing one), removes it.
PARTIAL_MARKER = ".tdsuspension-partial"


def remove_stale_partials(out: Path, say: Callable[[str], None]) -> list[str]:
    """Remove the ``.NAME.partial-*`` directories beside `out` that killed runs left behind.

    Called under the target's lock: a live run into `out` would hold it, so a partial
    directory is stale. Only a real directory (no link) of this user that holds
    :data:`PARTIAL_MARKER` with the report's marker is removed; any other entry with such
    a name is named in the progress and left alone.

    Returns
    -------
    list of str
        The names removed.
    """
    prefix = sibling(out, "partial-")
    removed = []
    try:
        entries = [e for e in os.scandir(out.parent) if e.name.startswith(prefix)]
    except OSError:
        return removed
    for entry in entries:
        marker = Path(entry.path) / PARTIAL_MARKER
        try:
            ours = (entry.is_dir(follow_symlinks=False)
                    and entry.stat(follow_symlinks=False).st_uid == os.getuid()
                    and marker.is_file() and not marker.is_symlink()
                    and marker.stat().st_size < 256
                    and marker.read_text(encoding="utf-8") == MARKER + "\n")
        except (OSError, UnicodeDecodeError):
            ours = False
        if not ours:
            say(f"note: {str(Path(entry.path))!r} is not removed: it has the name of a partial report but not "
                "its marker")
            continue
        shutil.rmtree(entry.path, ignore_errors=True)
        if not os.path.lexists(entry.path):
            removed.append(entry.name)
            say(f"removed {str(Path(entry.path))!r}, the partial report of a run that was killed")
        else:
            say(f"note: {str(Path(entry.path))!r}, the partial report of a run that was killed, cannot be removed")
    return removed


def reproduce(out_dir: str | Path = "tdsuspension-results", *, quick: bool = False, seed: int = 2021,
              progress: Callable[[str], None] | None = None,
              stages: Sequence[Stage] | None = None, command: str | None = None,
              parameters=None, plant=None, option: str = "out_dir") -> ReproductionResult:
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
    stages : sequence of Stage, optional
        The sections to build, in report order (default :data:`STAGES`).
    command : str, optional
        The command line to record in the metadata (the CLI passes its own); default: this
        call written as Python.
    parameters : VehicleParameters, optional
        The vehicle (default the paper's Table 1). With another vehicle every number is
        computed for it; the paper's numbers beside ours stay those of Table 1, and the
        report says so at the top.
    plant : Plant, optional
        The vehicle as a plant instead of `parameters`: a plant of the paper's structure
        (:func:`~tdsuspension.models.paper.paper_parameters`: passenger, body and wheel with
        k1, k2, k3, c1, c2 and one channel), whatever its name; its values are the vehicle.
    option : str, optional
        How `out_dir` is named in error messages (the CLI passes ``"--out"``).

    Returns
    -------
    ReproductionResult

    Raises
    ------
    ParameterError
        If `out_dir` exists and is not an earlier report holding only its own files (checked
        when the run starts and again before the report is moved into place), another run
        is writing it, or the stages' needs cannot be met.
    Exception
        Whatever a stage raises (and KeyboardInterrupt); the partial report and the parent
        directories this run created are removed, and an earlier report in `out_dir` is
        left as it was.
    """
    from ..parameters import VehicleParameters

    if plant is not None:
        if parameters is not None:
            raise ParameterError("plant and parameters are not allowed together: give the vehicle once",
                                 parameter="plant", value=plant)
        parameters = _plant_parameters(plant)
    if parameters is None:
        parameters = VehicleParameters()
    elif not isinstance(parameters, VehicleParameters):
        raise ParameterError(f"parameters = {parameters!r} is not allowed: must be a VehicleParameters")
    stages = STAGES if stages is None else tuple(stages)
    order = compute_order(stages)
    numbers = {s.key: i for i, s in enumerate(stages, start=1)}
    shown = str(out_dir)

    def refuse(why: str) -> ParameterError:
        return ParameterError(f"{option} = {shown!r} is not allowed: {why}")

    out = Path(os.path.realpath(check_output_dir(option, out_dir)))
    earlier_report(out, refuse)
    say = progress or (lambda line: None)
    started = time.perf_counter()
    created = make_parents(out.parent, refuse)
    try:
        with TargetLock(out, refuse):
            earlier_report(out, refuse)     # it may have changed before the lock was taken
            remove_stale_partials(out, say)
            try:
                tmp = Path(tempfile.mkdtemp(prefix=sibling(out, "partial-"), dir=out.parent))
                (tmp / PARTIAL_MARKER).write_text(MARKER + "\n", encoding="utf-8")
            except OSError as exc:
                raise refuse(f"cannot create the directory ({reason(exc)})") from None
            try:
                files, timings = _build(tmp, out_dir, quick=quick, seed=seed, say=say, stages=stages,
                                        order=order, numbers=numbers, command=command,
                                        parameters=parameters, started=started)
                (tmp / PARTIAL_MARKER).unlink()
                move_into_place(tmp, out, refuse, say)
            except BaseException:
                shutil.rmtree(tmp, ignore_errors=True)
                raise
    except BaseException:
        remove_created(created)
        raise
    return ReproductionResult(out_dir=out, seconds=time.perf_counter() - started,
                              stage_seconds=timings, files=tuple(files))


def _plant_parameters(plant):
    """The VehicleParameters of `plant`, a plant (or an adapter carrying one) of the paper's
    structure; any other plant is refused."""
    from ...models.paper import paper_parameters
    from ...plant import as_plant
    from ..parameters import VehicleParameters

    plant = as_plant(plant, argument="plant")
    values = paper_parameters(plant)
    if values is None:
        raise ParameterError(f"plant = {plant.name!r} is not allowed: the reproduction is of the paper's "
                             "seat-quarter-car structure (passenger, body and wheel with k1, k2, k3, c1, c2 "
                             "and one delayed channel)", parameter="plant", value=plant.name)
    return VehicleParameters(**values.to_dict())


def _build(tmp: Path, out_dir, *, quick: bool, seed: int, say: Callable[[str], None],
           stages: Sequence[Stage], order: list[Stage], numbers: dict[str, int], command: str | None,
           parameters, started: float) -> tuple[list[str], dict[str, float]]:
    """Run the stages and write the whole report into `tmp`; return the files written and
    the wall time per stage, s."""
    from ...metrics import DEFAULT_Z_MAX
    from ..parameters import VehicleParameters

    umask = os.umask(0)
    os.umask(umask)
    tmp.chmod(0o777 & ~umask)  # mkdtemp makes it private; the report is an ordinary directory
    ctx = ReportContext(workdir=tmp, quick=quick, seed=seed, parameters=parameters)
    built: dict[str, Section] = {}
    timings: dict[str, float] = {}
    for i, stage in enumerate(order, start=1):
        say(f"[{i}/{len(order)}] {stage.title} ...")
        t0 = time.perf_counter()
        try:
            built[stage.key] = stage.run(ctx)
        except ParameterError as exc:
            if ctx.is_table1:
                raise
            # a value the stage derived for this vehicle, not one the user typed: say which vehicle
            table1 = VehicleParameters().to_dict()
            changed = ", ".join(f"{k} = {v:g}" for k, v in parameters.to_dict().items() if v != table1[k])
            raise ParameterError(f"the vehicle with {changed} is not allowed for the report: its stage "
                                 f"'{stage.title}' cannot be computed for it (a value it derives: {exc})",
                                 parameter="parameters", value=parameters) from None
        timings[stage.key] = time.perf_counter() - t0
        say(f"[{i}/{len(order)}] {stage.title}: {timings[stage.key]:.1f} s")
    sections = [built[s.key] for s in stages]
    for s in stages:
        built[s.key].title = f"{numbers[s.key]}. {built[s.key].title}"
    metadata = {
        "versions": _versions(), "seed": seed, "quick": quick,
        "platform": platform.platform(), "cpu_count": os.cpu_count(),
        "command": command if command is not None else (
            f"tdsuspension.paper.report.reproduce({str(out_dir)!r}, quick={quick}, seed={seed})"),
        "stage_seconds": timings, "total_seconds": None,
        "compute_order": [s.key for s in order],
        "parameters": parameters.to_dict(),
        "table1": ctx.is_table1,
        "scenarios": {k: v.to_dict() for k, v in ctx.shared.get("scenarios", {}).items()},
        "settings": ctx.settings.to_dict(),
        "simulation": {"hold": "linear", "history": "rest", "z_max": DEFAULT_Z_MAX,
                       "dt": {k: v.dt for k, v in ctx.shared.get("scenarios", {}).items()}},
    }
    intro = ("Every number below was computed by tdsuspension in this run; the paper's values "
             "stand beside ours, and where they differ the text says why. Nothing is tuned to "
             "match the paper.")
    if not ctx.is_table1:
        table1 = VehicleParameters().to_dict()
        changed = ", ".join(f"{k} = {v:g} (Table 1: {table1[k]:g})"
                            for k, v in parameters.to_dict().items() if v != table1[k])
        intro += (f" This run is for another vehicle than the paper's: {changed}. Every number "
                  "of ours is computed for it; the paper's numbers beside them are those of "
                  "Table 1 and are not expected to match. Backstepping and skyhook are re-tuned "
                  "for this vehicle on each road (tdsuspension.tuning.tune, the same objective and "
                  "constraints as for Table 1; the comparison's baseline_gains_tuned_for says "
                  "where no gains suit it and Table 1's are kept); the paper's optima are "
                  "evaluated on this vehicle as they are.")
    metadata["total_seconds"] = time.perf_counter() - started
    ctx.results["metadata"] = metadata
    meta = _metadata_section(ctx, metadata, order, numbers)
    meta.title = f"{len(stages) + 1}. {meta.title}"
    sections.append(meta)
    write_html(tmp / "report.html", TITLE, sections, intro=intro)
    write_markdown(tmp / "report.md", TITLE, sections, intro=intro)
    # the list lets a later run replace this report knowing which files are its own
    metadata["files"] = sorted({*written_files(tmp), "results.json"} - {PARTIAL_MARKER})
    (tmp / "results.json").write_text(dumps({"generator": MARKER, **ctx.results}) + "\n",
                                      encoding="utf-8")
    return metadata["files"], timings
