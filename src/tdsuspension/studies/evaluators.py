"""Evaluators: the rows of a chunk of population members, one batch per shared plant.

For each member the vehicle and road are built from its factor values (a value the model
refuses makes every row of the member ``invalid``, never clipped), every controller's
loop is checked for stability (``unstable`` rows are never evaluated), and the stable
loops are evaluated together: the controllers of one member share its plant, so their
gains and delays form one batch of the transfer function or of the simulator (a loop met
twice, such as the passive reference and a passive controller, once). What depends on a
plant alone (its stability data, the passive verdict, the margins' characteristics) is
kept once per plant, and on a harmonic road the members of one plant and speed form one
batch.

- ``spectral``: exact steady state. A harmonic road from the transfer function at its
  line; a random road (the paper's or ISO 8608) from its continuous spectrum by
  :func:`tdsuspension.stationary.stationary_rms` on a batch (one panel quadrature for the
  member's loops), or with ``spectrum = "lines"`` from the realisation's sinusoids
  (:func:`tdsuspension.frequency.line_statistics`, as ``evaluate --spectrum lines``).
- ``time``: the plant simulator on any model (:func:`simulate_batch`, the one adapter to
  :func:`tdsuspension.simulation.simulate`).
"""

from __future__ import annotations

import hashlib
import math
import os
import time
import weakref
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np

from .._validation import check_real
from ..errors import ParameterError, TdsuspensionError
from .cases import Member, check_members
from .spec import ROAD_FACTORS, Study, _time_settings, check_study

__all__ = ["evaluate_members", "evaluate_case", "columns", "channel_columns", "loop_stable", "simulate_batch",
           "case_objective", "member_plant", "margin_outputs", "margin_batch", "margin_columns",
           "paper_structure", "swarm_stable"]

#: Speed of the wheelbase delays where the study gives none, m/s.
DEFAULT_SPEED = 20.0
#: Relative change at which the band quadrature stops refining.
BAND_RTOL = 1e-9


def _base(study: Study):
    """The study's base plant, built once per study and model-file content: a model file
    rewritten in the same process gives the new plant."""
    return _base_of(study, _model_source(study))


#: Model files hashed so far: absolute path -> (stat signature, SHA-256).
_SOURCES: dict[str, tuple] = {}
#: A file modified less than this long ago (ns) is hashed again on every look-up: a rewrite
#: within the clock's granularity may leave its size and times unchanged.
_RECENT_NS = 2_000_000_000


def _model_source(study: Study):
    """(absolute path, SHA-256 of its bytes) of the study's model file; None for a preset.
    The file is hashed again when its size, times or inode change (or it changed just
    now); an unreadable file keys on its path alone (building the plant then says why)."""
    file = study.model_file
    if file is None:
        return None
    path = os.path.abspath(file)
    try:
        st = os.stat(path)
    except OSError:
        return (path, None)
    signature = (st.st_ino, st.st_size, st.st_mtime_ns, st.st_ctime_ns)
    known = _SOURCES.get(path)
    if known is None or known[0] != signature or time.time_ns() - st.st_mtime_ns < _RECENT_NS:
        try:
            digest = hashlib.sha256(Path(path).read_bytes()).hexdigest()
        except OSError:
            return (path, None)
        known = _SOURCES[path] = (signature, digest)
    return (path, known[1])


@lru_cache(maxsize=8)
def _base_of(study: Study, source):
    return study.plant()


def _passive(plant):
    """The plant with every channel's gain at zero."""
    if all(c.gain == 0 for c in plant.channels):
        return plant
    return plant.with_channels(gains=np.zeros(len(plant.channels)))


def member_plant(study: Study, member: Member, base=None):
    """The member's vehicle (passive): the base plant with its model factors applied (one
    plant per distinct set of values, so members that share it share its matrices and
    its stability data)."""
    base = _base(study) if base is None else base
    known = base.parameters()
    aliases = dict(base.aliases)
    changes = {}
    relative = {f.name for f in study.factors if f.relative}
    controller_labels = {c.label for c in study.controllers}
    for name, value in member.values:
        if name in ROAD_FACTORS or name.partition(".")[0] in controller_labels:
            continue
        target = aliases.get(name, name)
        changes[name] = known[target] * value if name in relative else value
    if not changes:
        return _passive(base)
    return _variant(base, tuple(sorted(changes.items())))


@lru_cache(maxsize=512)
def _variant(base, changes: tuple):
    return _passive(base.with_values(dict(changes), source="factors"))


def _road(study: Study, member: Member):
    """(road object, speed) of the member: its road (:meth:`Study.road_choice`) and the speed
    of its wheelbase delays (the road's own for a bump, else the study's, default 20 m/s)."""
    speed = member.value("speed", study.speed)
    if speed is not None and not float(speed) > 0:
        raise ParameterError(f"factors.speed = {speed!r} is not allowed: must be > 0 m/s")
    road = study.road_choice(values=member.values, seed=member.road_seed).road
    if speed is None:
        speed = getattr(road, "speed", None) if study.road == "bump" else None
    return road, float(DEFAULT_SPEED if speed is None else speed)


def _controller_settings(study: Study, member: Member, spec, plant):
    """(gains, delays) of every channel for controller `spec` of the member."""
    from .._validation import check_delay, check_gain

    gains = np.zeros(len(plant.channels))
    delays = np.array([c.delay for c in plant.channels])
    if spec.kind == "passive":
        return gains, delays
    relative = {f.name for f in study.factors if f.relative}
    values = dict(spec.parameters)
    for key in values:
        name = f"{spec.label}.{key}"
        given = member.value(name)
        if given is not None:
            values[key] = values[key] * given if name in relative else given
    if spec.channels:
        for name in spec.channels:
            j = plant.channel_names.index(name)
            gains[j] = check_gain(f"{spec.label}.g_{name}", values[f"g_{name}"])
            delays[j] = check_delay(f"{spec.label}.tau_{name}", values[f"tau_{name}"])
        return gains, delays
    channel = spec.channel or plant.channels[0].name
    j = plant.channel_names.index(channel)
    gains[j] = check_gain(f"{spec.label}.g", values["g"])
    delays[j] = check_delay(f"{spec.label}.tau", values["tau"])
    return gains, delays


def channel_columns(study: Study) -> list[str]:
    """``g_NAME``, ``tau_NAME`` columns of the channels the study's several-channel ``delay``
    controllers set, in the model's channel order (none when every controller sets one)."""
    named = {n for c in study.controllers for n in c.channels}
    return [f"{key}_{n}" for n in _base(study).channel_names if n in named for key in ("g", "tau")]


class _NothingStable(TdsuspensionError):
    """An ``optimised`` controller found no stable design in its box."""


def _optimise_case(study: Study, member: Member, spec, plant, road, speed, screen: dict, *, number: int):
    """(gains, delays) of the case's own optimum: the paper's adaptive PSO on the case's
    objective (spectral J against the member's passive RMS, unstable designs excluded),
    seeded from the study's seed, the member and the controller (the same row whatever the
    chunking)."""
    from ..optimize.baselines import adaptive_pso

    box = dict(spec.parameters)
    j = plant.channel_names.index(spec.channel or plant.channels[0].name)
    weights = dict(plant.objective.weights)
    base_delays = np.array([c.delay for c in plant.channels])
    n = len(plant.channels)
    reference, _ = _spectral(study, plant, road, speed, np.zeros((1, n)), base_delays[None, :], list(weights),
                             np.ones(1, dtype=bool))
    reference = {k: float(v[0]) for k, v in reference.items()}

    def objective(x):
        gains = np.zeros((len(x), n))
        gains[:, j] = x[:, 0]
        delays = np.repeat(base_delays[None, :], len(x), axis=0)
        delays[:, j] = x[:, 1]
        stable = swarm_stable(plant, j, gains, delays, cache=screen)
        out = np.full(len(x), math.inf)
        if stable.any():
            rms, _ = _spectral(study, plant, road, speed, gains[stable], delays[stable], list(weights),
                               np.ones(int(stable.sum()), dtype=bool))
            out[stable] = case_objective(rms, reference, weights, plant=plant)
        return out

    seed = int(np.random.SeedSequence([study.seed, member.index, number]).generate_state(1)[0])
    bounds = np.array([[box["g_low"], box["g_high"]], [box["tau_low"], box["tau_high"]]])
    result = adaptive_pso(objective, bounds, particles=int(box["particles"]), iterations=int(box["iterations"]),
                          seed=seed)
    if not result.success:
        raise _NothingStable(f"controller {spec.label!r} found no stable (g, tau) in its box "
                             f"g in [{box['g_low']:g}, {box['g_high']:g}] N/m, tau in [{box['tau_low']:g}, "
                             f"{box['tau_high']:g}] s")
    gains = np.zeros(n)
    gains[j] = float(result.x[0])
    delays = base_delays.copy()
    delays[j] = float(result.x[1])
    return gains, delays


def _with_loop(plant, gains, delays):
    import dataclasses

    return dataclasses.replace(plant, channels=tuple(
        dataclasses.replace(c, gain=float(g), delay=float(t)) for c, g, t in zip(plant.channels, gains, delays)))


def loop_stable(plant, gains, delays, *, cache=None) -> bool:
    """Whether the loop of `plant` with these channel gains and delays is asymptotically
    stable (:func:`tdsuspension.stability.screen_loops`, any number of delayed channels).

    `cache` is a :class:`~tdsuspension.stability.screen.ScreenCache` or a dict kept by the
    caller for this plant."""
    from ..stability.screen import ScreenCache, screen_loops

    if isinstance(cache, dict):
        cache = cache.setdefault("screen", ScreenCache())
    return bool(screen_loops(plant, np.asarray(gains, dtype=float)[None, :], np.asarray(delays, dtype=float)[None, :],
                             cache=cache).stable[0])


def paper_structure(plant, channel: int):
    """(SeatQuarterCarParameters, sensor, actuator) when `plant` is the paper's model with its
    one channel as channel `channel` (recognised by structure,
    :func:`~tdsuspension.models.paper.paper_parameters`), else None."""
    from ..models.paper import paper_feedback, paper_parameters

    if len(plant.channels) != 1 or channel != 0:
        return None
    parameters = paper_parameters(plant)
    if parameters is None:
        return None
    return (parameters, *paper_feedback(plant))


def swarm_stable(plant, channel: int, gains: np.ndarray, delays: np.ndarray, *, cache: dict | None = None
                 ) -> np.ndarray:
    """Stability of a batch of loops of `plant` (gains and delays of shape (k, n_channels);
    `channel` names the tuned one) by :func:`tdsuspension.stability.screen_loops`; a row
    with a non-finite value or a negative delay is not stable. `cache` (a dict kept by the
    caller for this plant) holds what the screen reuses between calls."""
    from ..stability.screen import ScreenCache, screen_loops

    cache = {} if cache is None else cache
    return screen_loops(plant, gains, delays, cache=cache.setdefault("screen", ScreenCache())).stable


def margin_columns(margins) -> list[str]:
    """The table's columns of the margins `margins` (names of :data:`.spec.MARGINS`)."""
    out = [f"{m}_margin_{side}" for m in margins for side in ("lower", "upper")]
    return out + (["margins_complete"] if margins else [])


def _margin_values(found: dict, margins) -> dict[str, float]:
    out, complete = {}, True
    for name in margins:
        margin = found[name]
        low_default = 0.0 if name == "delay" else -math.inf
        out[f"{name}_margin_lower"] = low_default if margin.lower is None else float(margin.lower)
        out[f"{name}_margin_upper"] = math.inf if margin.upper is None else float(margin.upper)
        complete = complete and margin.complete
    out["margins_complete"] = complete
    return out


def margin_outputs(plant, gains, delays, *, margins) -> dict[str, float]:
    """Two-sided delay and gain margins of a stable case with an active channel
    (:mod:`tdsuspension.stability.margins`): the factor on every active delay (gain) that
    keeps the loop stable, ``[lower, upper]`` around 1; an unbounded side is ``inf``
    (``-inf`` for a gain factor's lower side). ``margins_complete`` is False where a search
    stopped at the delay or gain limit (the bound is then the last factor checked). A
    passive case has no loop to have a margin: NaN. (:func:`margin_batch` does one plant's
    cases at once.)"""
    return margin_batch(plant, np.atleast_2d(gains), np.atleast_2d(delays), margins=margins)[0]


def margin_batch(plant, gains: np.ndarray, delays: np.ndarray, *, margins, characteristics: dict | None = None
                 ) -> list[dict[str, float]]:
    """:func:`margin_outputs` of a batch of stable loops of one plant, shape (k, channels).

    Loops with one active channel take the exact one-channel margins
    (:func:`tdsuspension.stability.channel_margins.one_channel_margins`: the crossing delays
    of one exact analysis per gain, and one frequency sweep of the channel's characteristic
    per delay, shared by the batch); loops with several active channels the general
    margins of :mod:`tdsuspension.stability.margins`. `characteristics` (channel index ->
    exact characteristic, kept by the caller for this plant) saves recomputing them.
    """
    if not margins:
        return [{} for _ in range(len(gains))]
    from ..stability.channel_margins import one_channel_margins

    characteristics = {} if characteristics is None else characteristics
    out: list[dict[str, float] | None] = [None] * len(gains)
    single: dict[int, list[int]] = {}
    for i, g in enumerate(gains):
        active = np.flatnonzero(g)
        if not active.size:
            out[i] = {**{k: math.nan for k in margin_columns(margins)}, "margins_complete": True}
        elif active.size == 1:
            single.setdefault(int(active[0]), []).append(i)
        else:
            from ..stability.margins import delay_margin, gain_margin

            loop = _with_loop(plant, g, delays[i])
            out[i] = _margin_values({name: delay_margin(loop) if name == "delay" else gain_margin(loop)
                                     for name in margins}, margins)
    for j, rows in single.items():
        if j not in characteristics:
            from ..stability.characteristic import plant_characteristic

            characteristics[j] = plant_characteristic(_passive(plant), channel=plant.channels[j].name)
        found = one_channel_margins(characteristics[j], gains[rows, j], delays[rows, j], margins=margins)
        for i, f in zip(rows, found):
            out[i] = _margin_values(f, margins)
    return out


# ---------------------------------------------------------------------- spectral
def _spectral(study, plant, road, speed, gains, delays, outputs, stable):
    """(rms, peak) of each output for a batch of stable loops; NaN for a loop whose band
    quadrature did not settle (a sharp resonance near the stability boundary)."""
    from ..frequency import transfer_function
    from ..stationary import RoadSpectrum, stationary_rms

    if study.road == "harmonic":
        h = transfer_function(plant, [road.omega], outputs=outputs, gains=gains, delays=delays, speed=speed)
        amplitude = {k: road.amplitude * np.abs(v[..., 0]) for k, v in h.items()}
        return {k: v / math.sqrt(2.0) for k, v in amplitude.items()}, amplitude
    if study.spectrum == "lines":
        from ..frequency import line_statistics

        lines = road.sinusoids()
        h = transfer_function(plant, lines.omega, outputs=outputs, gains=gains, delays=delays, speed=speed)
        return line_statistics(h, lines.amplitude, lines.phase, lines.omega)
    batch = stationary_rms(plant, RoadSpectrum.of_road(road), gains=gains, delays=delays, outputs=outputs,
                           speed=speed, rtol=BAND_RTOL, stable=stable)
    rms = {k: np.where(batch.settled, v, math.nan) for k, v in batch.rms.items()}
    # a Gaussian stationary response has no bounded peak
    return rms, {k: np.full(len(gains), math.nan) for k in outputs}


# ---------------------------------------------------------------------- time
def simulate_batch(plant, road, gains, delays, *, duration: float, dt: float, settle: float, outputs,
                   speed: float) -> tuple[dict, dict, np.ndarray]:
    """RMS and peak of each output after `settle` for a batch of loops of one plant (the one
    place a study calls the simulator).

    :func:`tdsuspension.simulation.simulate` chooses the engine by the loop's structure (one
    channel on six states and one contact, as the paper's model: the one-channel engine, with
    the implicit step for a delay shorter than `dt`). On a measured profile every loop starts
    at rest in its static equilibrium on the profile's height at t = 0.

    Parameters
    ----------
    plant : Plant
    road : Road
        The profile of every track.
    gains, delays : ndarray, shape (k, n_channels)
    duration, dt, settle : float
        s.
    outputs : sequence of str
    speed : float
        m/s (wheelbase delays).

    Returns
    -------
    (rms, peak, simulated) : dicts of str -> ndarray (k,), and ndarray of bool (k,)
        ``simulated`` is False for a loop that left the numerical safety bound; its values
        are NaN.
    """
    names = list(outputs)
    k = len(gains)
    rms = {n: np.full(k, math.nan) for n in names}
    peak = {n: np.full(k, math.nan) for n in names}
    simulated = np.zeros(k, dtype=bool)
    from ..road import ProfileRoad
    from ..simulation import PlantHistory, simulate

    history = PlantHistory.equilibrium(float(road.displacement(0.0))) if isinstance(road, ProfileRoad) else None
    # the study screened every loop before (unstable cases are never simulated)
    result = simulate(plant, road, duration=duration, dt=dt, gains=gains, delays=delays, speed=speed,
                      outputs=names, keep_states=False, check_stability=False, history=history)
    done = np.asarray(result.bounded)
    window = result.time >= settle
    for n in names:
        rms[n][:] = np.sqrt(np.mean(result.outputs[n][:, window] ** 2, axis=-1))
        peak[n][:] = np.max(np.abs(result.outputs[n][:, window]), axis=-1)
    simulated[:] = done
    for n in names:
        rms[n][~simulated] = math.nan
        peak[n][~simulated] = math.nan
    return rms, peak, simulated


# ---------------------------------------------------------------------- rows
def _base_row(study: Study, member: Member, spec, case: int) -> dict:
    row = {"case": case, "member": member.index, "draw": member.draw, "controller": spec.label,
           "kind": spec.kind}
    if study.sampling == "saltelli":
        row["block"] = member.block
    row.update(dict(member.values))
    row.update({"g": math.nan, "tau": math.nan, **dict.fromkeys(channel_columns(study), math.nan),
                "road_seed": member.road_seed, "stable": False, "status": "ok", "error": ""})
    return row


def evaluate_members(study: Study, members: list[Member], *, first_case: dict[int, int] | None = None) -> list[dict]:
    """The rows of every case of `members` (every controller of each), in case order.

    Members that share a plant share what depends on it alone (its stability data, the
    passive verdict, the margins' characteristics); on a harmonic road their loops form one
    batch of the transfer function.

    Parameters
    ----------
    study : Study
    members : list of Member
    first_case : dict, optional
        Case number of each member's first controller (default ``index * controllers``).
    """
    check_study("study", study)
    members = check_members("members", members)
    base = _base(study)
    prepared = []
    for member in members:
        start = member.index * len(study.controllers) if first_case is None else first_case[member.index]
        prepared.append(_prepare_member(study, base, member, start))
    _evaluate_prepared(study, base, [p for p in prepared if p.valid])
    return [row for p in prepared for row in p.rows]


def evaluate_case(study: Study, member: Member, controller: int) -> dict:
    """The row of one case: `member` with the study's controller number `controller`."""
    check_study("study", study)
    if not isinstance(member, Member):
        raise ParameterError(f"member = {member!r:.60} is not allowed: must be a Member (cases.members)",
                             parameter="member", value=member)
    controller = check_real("controller", controller, integer=True, low=0, high=len(study.controllers) - 1)
    start = member.index * len(study.controllers)
    base = _base(study)
    prepared = _prepare_member(study, base, member, start, only=controller)
    if prepared.valid:
        _evaluate_prepared(study, base, [prepared])
    return prepared.rows[0]


def case_objective(rms: dict, reference: dict, weights: dict, *, plant=None):
    """The Eq. (15)-like J of a case: ``sum_i mu_i sigma_i / sigma_i,passive`` over the
    model's objective outputs, against the same member's passive RMS
    (:meth:`RideObjective.value <tdsuspension.metrics.RideObjective.value>`, ``inf`` where
    a sigma is not finite); with `plant`, the outputs its road does not excite (a passive RMS
    that is roundoff beside that of another output of its quantity) leave J."""
    from ..metrics import RideObjective

    quantities = () if plant is None else tuple((o.name, o.quantity) for o in plant.outputs)
    return RideObjective(weights=tuple(weights.items()), quantities=quantities).value(rms, reference)[0]


class _PlantData:
    """What the evaluator reuses for one member plant: the stability screen's data, the
    passive loop's verdict and the margins' exact characteristics."""

    def __init__(self) -> None:
        from ..stability.screen import ScreenCache

        self.screen = {"screen": ScreenCache(plants=2)}
        self.passive: bool | None = None
        self.characteristics: dict = {}


_PLANT_DATA: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def _plant_data(plant) -> _PlantData:
    data = _PLANT_DATA.get(plant)
    if data is None:
        data = _PLANT_DATA[plant] = _PlantData()
    return data


@dataclass
class _Prepared:
    """A member ready to evaluate: its rows, plant, road and speed, and its distinct loops
    (``gains``, ``delays``, shape (L, channels); loop 0 is the passive reference), the
    rows to fill (`valid`) with the loop of each (`loop_of`)."""

    rows: list
    plant: object = None
    road: object = None
    speed: float = math.nan
    gains: np.ndarray | None = None
    delays: np.ndarray | None = None
    passive_stable: bool = False
    valid: list = field(default_factory=list)
    loop_of: list = field(default_factory=list)


def _prepare_member(study: Study, base, member: Member, start: int, *, only: int | None = None) -> _Prepared:
    """The member's rows with every controller resolved, screened and its margins found."""
    specs = study.controllers
    rows = [_base_row(study, member, spec, start + i) for i, spec in enumerate(specs)]
    numbers = list(range(len(specs)))
    if only is not None:
        numbers, rows = numbers[only:only + 1], rows[only:only + 1]
    try:
        plant = member_plant(study, member, base)
        road, speed = _road(study, member)
    except ParameterError as exc:
        for row in rows:
            row.update(status="invalid", error=str(exc))
        return _Prepared(rows=rows)
    data = _plant_data(plant)
    delays0 = np.array([c.delay for c in plant.channels])
    loops = {(np.zeros(len(plant.channels)).tobytes(), delays0.tobytes()): 0}
    settings, batch_delays = [np.zeros(len(plant.channels))], [delays0]
    prepared = _Prepared(rows=rows, plant=plant, road=road, speed=speed)
    valid, valid_settings = [], []
    for row, number in zip(rows, numbers):
        spec = specs[number]
        try:
            if spec.kind == "optimised":
                gains, delays = _optimise_case(study, member, spec, plant, road, speed, data.screen, number=number)
            else:
                gains, delays = _controller_settings(study, member, spec, plant)
        except ParameterError as exc:
            row.update(status="invalid", error=str(exc))
            continue
        except _NothingStable as exc:
            row.update(status="unstable", error=str(exc))
            continue
        if spec.channels:
            for name in spec.channels:
                j = plant.channel_names.index(name)
                row[f"g_{name}"], row[f"tau_{name}"] = float(gains[j]), float(delays[j])
        else:
            active = np.flatnonzero(gains)
            if active.size:
                row["g"], row["tau"] = float(gains[active[0]]), float(delays[active[0]])
        try:
            stable = _stable(plant, data, gains, delays)
        except ParameterError as exc:
            row.update(status="failed", error=str(exc))
            continue
        row["stable"] = stable
        if not stable:
            row["status"] = "unstable"
            continue
        # a loop met before (the passive reference, or two controllers alike) is evaluated once
        key = (gains.tobytes(), delays.tobytes())
        if key not in loops:
            loops[key] = len(settings)
            settings.append(gains)
            batch_delays.append(delays)
        valid.append(row)
        valid_settings.append((gains, delays))
        prepared.loop_of.append(loops[key])
    if study.margins and valid:
        try:
            found = margin_batch(plant, np.array([g for g, _ in valid_settings]),
                                 np.array([t for _, t in valid_settings]), margins=study.margins,
                                 characteristics=data.characteristics)
        except TdsuspensionError as exc:
            for row in valid:
                row.update(status="failed", error=f"margins: {exc}")
            prepared.loop_of = []
            return prepared
        for row, values in zip(valid, found):
            row.update(values)
    prepared.valid = valid
    prepared.gains, prepared.delays = np.array(settings), np.array(batch_delays)
    if valid:
        prepared.passive_stable = _stable(plant, data, settings[0], batch_delays[0])
    return prepared


def _stable(plant, data: _PlantData, gains, delays) -> bool:
    """:func:`loop_stable`, the passive loop (every gain zero) decided once per plant."""
    if np.any(gains):
        return loop_stable(plant, gains, delays, cache=data.screen)
    if data.passive is None:
        data.passive = loop_stable(plant, gains, delays, cache=data.screen)
    return data.passive


def _evaluate_prepared(study: Study, base, prepared: list[_Prepared]) -> None:
    """Fill the rows of prepared members: on a harmonic road the members of one plant and
    speed in one batch (:func:`_harmonic_batch`), else member by member."""
    outputs = list(base.output_names)
    if study.evaluator == "spectral" and study.road == "harmonic":
        groups: dict = {}
        for p in prepared:
            groups.setdefault((id(p.plant), p.speed), []).append(p)
        for group in groups.values():
            try:
                found = _harmonic_batch(group, outputs)
            except TdsuspensionError:
                found = None           # evaluated member by member below: the error stays the member's
            for i, p in enumerate(group):
                _fill(study, base, p, outputs, *(found[i] if found is not None else _measure(study, p, outputs)))
        return
    for p in prepared:
        _fill(study, base, p, outputs, *_measure(study, p, outputs))


def _measure(study: Study, p: _Prepared, outputs):
    """(rms, peak, done, error) of the member's loops."""
    try:
        if study.evaluator == "spectral":
            stable = np.ones(len(p.gains), dtype=bool)
            stable[0] = p.passive_stable
            rms, peak = _spectral(study, p.plant, p.road, p.speed, p.gains, p.delays, outputs, stable)
            done = np.all([np.isfinite(v) | np.isinf(v) for v in rms.values()], axis=0)
        else:
            duration, dt, settle = _time_settings(study)
            rms, peak, done = simulate_batch(p.plant, p.road, p.gains, p.delays, duration=duration, dt=dt,
                                             settle=settle, outputs=outputs, speed=p.speed)
    except TdsuspensionError as exc:
        return None, None, None, str(exc)
    return rms, peak, done, None


#: Largest number of (loop, frequency) pairs of a harmonic batch per pair the members need,
#: above which the batch is split by frequency.
_HARMONIC_SPREAD = 4


def _harmonic_batch(group: list[_Prepared], outputs) -> list[tuple]:
    """(rms, peak, done, None) of each member of one plant and speed on its harmonic road:
    the transfer function of the members' distinct loops at their distinct frequencies in
    one call (or one call per frequency when that grid would be much larger than the
    pairs the members need)."""
    from ..frequency import transfer_function

    plant, speed = group[0].plant, group[0].speed
    loops: dict = {}
    for p in group:
        for g, t in zip(p.gains, p.delays):
            loops.setdefault((g.tobytes(), t.tobytes()), (g, t))
    keys = list(loops)
    index = {k: i for i, k in enumerate(keys)}
    gains = np.array([loops[k][0] for k in keys])
    delays = np.array([loops[k][1] for k in keys])
    omegas = sorted({float(p.road.omega) for p in group})
    pairs = sum(len(p.gains) for p in group)
    if len(keys) * len(omegas) <= _HARMONIC_SPREAD * pairs:
        h = transfer_function(plant, omegas, outputs=outputs, gains=gains, delays=delays, speed=speed)
        at = {w: (h, i) for i, w in enumerate(omegas)}
    else:
        at = {}
        for w in omegas:
            rows = sorted({index[(g.tobytes(), t.tobytes())] for p in group if float(p.road.omega) == w
                           for g, t in zip(p.gains, p.delays)})
            h = transfer_function(plant, [w], outputs=outputs, gains=gains[rows], delays=delays[rows],
                                  speed=speed)
            at[w] = ({k: np.zeros((len(keys), 1), dtype=complex) for k in outputs}, 0)
            for k in outputs:
                at[w][0][k][rows] = h[k]
    found = []
    for p in group:
        h, column = at[float(p.road.omega)]
        rows = [index[(g.tobytes(), t.tobytes())] for g, t in zip(p.gains, p.delays)]
        amplitude = {k: p.road.amplitude * np.abs(h[k][rows, column]) for k in outputs}
        rms = {k: v / math.sqrt(2.0) for k, v in amplitude.items()}
        found.append((rms, amplitude, np.all([np.isfinite(v) | np.isinf(v) for v in rms.values()], axis=0), None))
    return found


def _fill(study: Study, base, p: _Prepared, outputs, rms, peak, done, error) -> None:
    """Write the measured values (or the error) into the member's valid rows."""
    if error is not None:
        for row in [r for r in p.rows if r["status"] == "ok"]:
            row.update(status="failed", error=error)
        return
    weights = dict(base.objective.weights)
    reference = {k: float(rms[k][0]) for k in weights}
    for row, i in zip(p.valid, p.loop_of):
        if not done[i]:
            row.update(status="failed", error=(
                "the band quadrature did not settle to the tolerance (a sharp resonance near the stability "
                "boundary)" if study.evaluator == "spectral" else
                "the simulation did not complete (it left the numerical safety bound)"))
            continue
        for k in outputs:
            row[k] = float(rms[k][i])
            row[f"peak_{k}"] = float(peak[k][i])
        row["objective"] = (float(case_objective({k: rms[k][i] for k in weights}, reference, weights, plant=p.plant))
                            if done[0] else math.nan)


def columns(study: Study) -> list[str]:
    """The table's columns, in order."""
    outputs = list(_base(study).output_names)
    head = ["case", "member", "draw", "controller", "kind"] + (["block"] if study.sampling == "saltelli" else [])
    factors = [f.name for f in study.factors]
    return (head + factors + ["g", "tau", *channel_columns(study), "road_seed", "stable", "status", "error"] + outputs
            + [f"peak_{k}" for k in outputs] + ["objective"] + margin_columns(study.margins))
