"""One stability screen for batches of delayed loops of any plant.

Each particle (a row of channel gains and delays, on its own plant or on a shared one) is
decided by the cheapest exact method its loop allows: eigenvalues of the delay-free loop
(batched), the vectorised exact one-delay test of :func:`.switching.engine_counts` (the
paper's swarm engine on the channel's own ``P + g Q1 e^{-s tau}``), the exact common-delay
analysis, or the spectral method cross-checked by the argument principle (distinct
delays). What is reused between calls lives in a :class:`ScreenCache`. The methods and
their guarantees: ``docs/stability.md``.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError

__all__ = ["SCREEN_METHODS", "LoopVerdict", "LoopScreen", "ScreenCache", "screen_loops"]

#: The method that decides a particle's verdict, by its active (nonzero-gain) channels.
SCREEN_METHODS = {
    "delay-free": "eigenvalues of the delay-free loop (no active channel, or every active delay zero)",
    "one delay": "exact stability-switch analysis of P(s) + g Q1(s) e^{-s tau} (one active delayed channel)",
    "equal delays": "exact crossing analysis with one common delay (resultant in z = e^{-s tau})",
    "several delays": "spectral collocation with Newton refinement, checked by the argument principle",
    "spectral": "spectral collocation with Newton refinement, checked by the argument principle (a plant above "
                "the exact characteristic's degree limit, MAX_EXACT_DEGREE, whatever its channels)",
    "invalid": "a gain or delay that is not finite, or a negative delay: not analysed",
}


@dataclass(frozen=True)
class LoopVerdict:
    """The verdict on one loop.

    Attributes
    ----------
    stable : bool
        Asymptotically stable (every characteristic root with Re s < 0).
    method : str
        A key of :data:`SCREEN_METHODS`.
    agree : bool or None
        Distinct delays: whether the spectral and the argument-principle counts agree (a
        loop on which they disagree is not stable); None where an exact method decides
        alone.
    note : str
        Why the methods disagree, or why the row was not analysed.
    """

    stable: bool
    method: str
    agree: bool | None = None
    note: str = ""

    def to_dict(self) -> dict[str, object]:
        return {"stable": self.stable, "method": self.method, "methods_agree": self.agree, "note": self.note}


@dataclass(frozen=True, eq=False)
class LoopScreen:
    """Verdicts on a batch of P loops.

    Attributes
    ----------
    stable : ndarray of bool, shape (P,)
    method : tuple of str, length P
        Keys of :data:`SCREEN_METHODS`.
    agree : ndarray of int8, shape (P,)
        1 or 0 where the spectral and argument-principle methods were compared (distinct
        delays) and agree or not; -1 where an exact method decided alone.
    notes : tuple of str, length P
    """

    stable: np.ndarray
    method: tuple
    agree: np.ndarray
    notes: tuple

    def __len__(self) -> int:
        return int(self.stable.size)

    @property
    def valid(self) -> np.ndarray:
        """bool, shape (P,): the row was analysed (finite gains and delays, delays >= 0)."""
        return np.array([m != "invalid" for m in self.method], dtype=bool)

    def verdict(self, i: int) -> LoopVerdict:
        """The :class:`LoopVerdict` of particle `i`."""
        a = int(self.agree[i])
        return LoopVerdict(stable=bool(self.stable[i]), method=self.method[i], agree=None if a < 0 else bool(a),
                           note=self.notes[i])

    def to_dict(self) -> dict[str, object]:
        return {"stable": self.stable.tolist(), "method": list(self.method),
                "methods_agree": [None if a < 0 else bool(a) for a in self.agree.tolist()],
                "notes": list(self.notes)}


class _PlantEntry:
    """What the screen reuses for one plant: its delay-free matrices, the engine of each
    channel, the common-delay analyses by gains and the several-delay verdicts by row."""

    def __init__(self, plant):
        m = plant.matrices
        self.plant = plant
        self.source = plant
        self.a = np.asarray(m.A, dtype=float)
        columns = [plant.actuator_names.index(c.actuator) for c in plant.channels]
        self.b = np.asarray(m.B_x, dtype=float)[:, columns]          # (2n, K)
        self.c = np.asarray(m.sensors, dtype=float).reshape(len(columns), self.a.shape[0])   # (K, 2n)
        self.engines: dict = {}
        self.equal: OrderedDict = OrderedDict()
        self.rows: OrderedDict = OrderedDict()

    def engine(self, j: int):
        """The exact one-delay engine of channel `j` (None if the channel's Q is zero)."""
        if j not in self.engines:
            from .characteristic import plant_characteristic
            from .gain_engine import characteristic_engine

            passive = self.plant.with_channels(gains=np.zeros(len(self.plant.channels)))
            exact = plant_characteristic(passive, channel=self.plant.channels[j].name)
            self.engines[j] = (characteristic_engine(exact.p, exact.q_per_gain)
                               if any(exact.q_per_gain) else None)
        return self.engines[j]


def _remember(table: OrderedDict, key, value, limit: int):
    table[key] = value
    if len(table) > limit:
        table.popitem(last=False)
    return value


class ScreenCache:
    """What :func:`screen_loops` keeps between calls, per plant (kept alive while cached).

    Parameters
    ----------
    plants : int
        Plants remembered (least recently used dropped first).
    rows : int
        Analyses of several channels remembered per plant.
    """

    def __init__(self, *, plants: int = 64, rows: int = 100_000):
        self._plants: OrderedDict = OrderedDict()
        self.max_plants = int(plants)
        self.max_rows = int(rows)

    def entry(self, plant, state_gain: np.ndarray | None = None) -> _PlantEntry:
        """The entry of `plant`, with `state_gain` folded into its loop (None or zero: none)."""
        if state_gain is not None and not np.any(state_gain):
            state_gain = None
        key = (id(plant), None if state_gain is None else state_gain.tobytes())
        hit = self._plants.get(key)
        if hit is not None and hit.source is plant:
            self._plants.move_to_end(key)
            return hit
        if state_gain is None:
            entry = _PlantEntry(plant)
        else:
            from .state_feedback import fold_state_feedback

            entry = _PlantEntry(fold_state_feedback(plant, state_gain))
        entry.source = plant
        return _remember(self._plants, key, entry, self.max_plants)


_SHARED = ScreenCache()


def _check_batch(plants, gains, delays):
    from ..plant import Plant

    given = plants
    try:
        plants = (plants,) if isinstance(plants, Plant) else tuple(plants)
    except TypeError:
        plants = ()
    if not plants or not all(isinstance(p, Plant) for p in plants):
        raise ParameterError(f"plants = {given!r} is not allowed: must be a Plant or a sequence of Plants",
                             parameter="plants", value=given)
    k = len(plants[0].channels)
    if any(len(p.channels) != k for p in plants):
        raise ParameterError("plants are not allowed: every plant needs the same number of delayed channels")
    g = np.asarray(gains, dtype=float)
    tau = np.asarray(delays, dtype=float)
    g = g.reshape(1, -1) if g.ndim < 2 else g
    tau = tau.reshape(1, -1) if tau.ndim < 2 else tau
    if g.ndim != 2 or g.shape != tau.shape or g.shape[1] != k:
        raise ParameterError(f"gains of shape {g.shape} and delays of shape {tau.shape} are not allowed: both "
                             f"must be (P, {k}), one column per channel")
    if len(plants) not in (1, g.shape[0]):
        raise ParameterError(f"{len(plants)} plants are not allowed for {g.shape[0]} particles: give one plant, "
                             "or one per particle")
    return plants, g, tau


def _check_state_gains(plants, state_gain, p: int):
    """(distinct gains, index of each row's gain) from `state_gain`: None (index -1), one
    array for every particle, or one per particle."""
    if state_gain is None:
        return [], np.full(p, -1)
    shapes = {(len(x.actuators), 2 * x.n_dof) for x in plants}
    want = " or ".join(f"(actuators, states) = {s}" for s in sorted(shapes))
    if isinstance(state_gain, np.ndarray) or not isinstance(state_gain, (list, tuple)) \
            or not all(isinstance(x, np.ndarray) for x in state_gain):
        try:
            k = np.asarray(state_gain, dtype=float)
        except (TypeError, ValueError):
            k = None
        if k is None or k.ndim not in (2, 3):
            raise ParameterError(f"state_gain = {state_gain!r} is not allowed: must be one array {want} for "
                                 "every particle, or one per particle", parameter="state_gain", value=state_gain)
        rows = [k] * p if k.ndim == 2 else list(k)
    else:
        rows = [np.asarray(x, dtype=float) for x in state_gain]
    if len(rows) != p:
        raise ParameterError(f"state_gain with {len(rows)} gains is not allowed for {p} particles: give one, or "
                             "one per particle", parameter="state_gain", value=state_gain)
    distinct: dict = {}
    index = np.empty(p, dtype=int)
    for i, k in enumerate(rows):
        plant = plants[0 if len(plants) == 1 else i]
        shape = (len(plant.actuators), 2 * plant.n_dof)
        if k.shape != shape:
            raise ParameterError(f"state_gain of shape {k.shape} is not allowed for particle {i} on model "
                                 f"{plant.name!r}: must be (actuators, states) = {shape}", parameter="state_gain",
                                 value=state_gain)
        key = (k.shape, k.tobytes())
        index[i] = distinct.setdefault(key, len(distinct))
    gains = [None] * len(distinct)
    for (shape, raw), j in distinct.items():
        gains[j] = np.frombuffer(raw, dtype=float).reshape(shape)
    return gains, index


def _delay_free_stable(closed: np.ndarray) -> np.ndarray:
    """The test of :func:`.closed_loop.eigenvalue_stability` on a stack of matrices: every
    eigenvalue left of ``-tol eps |A_balanced|_1`` (a root on the axis up to rounding is
    not asymptotically stable).

    The eigenvalues of the whole stack come from one call; the balanced norm, which costs a
    call per matrix, is formed only for the matrices whose rightmost eigenvalue lies within
    a thousand times the tolerance of the axis (for the others the sign decides)."""
    from .closed_loop import EIGENVALUE_TOLERANCE, eigenvalue_stability

    rightmost = np.linalg.eigvals(closed).real.max(axis=1)
    margin = 1e3 * EIGENVALUE_TOLERANCE * np.finfo(float).eps * np.maximum(np.abs(closed).sum(axis=1).max(axis=1), 1.0)
    stable = rightmost < 0
    for i in np.flatnonzero(np.abs(rightmost) <= margin):
        stable[i] = eigenvalue_stability(closed[i]).stable
    return stable


def screen_loops(plants, gains, delays, *, state_gain=None, cache: ScreenCache | None = None) -> LoopScreen:
    """Whether each particle's delayed loop is asymptotically stable, and by which method.

    Parameters
    ----------
    plants : Plant or sequence of Plant
        One plant for every particle, or one per particle (plants of different vehicles
        share nothing, but are screened in one call).
    gains, delays : array_like, shape (P, K)
        Each particle's channel gains (N/m, N s/m for a velocity sensor) and delays (s),
        in the order of the plant's channels; the plants' own gains and delays are unused.
    state_gain : array_like, optional
        An instantaneous state feedback ``f = K_x X`` on the actuators beside the delayed
        channels: one ``K_x`` of shape ``(n_actuators, 2 n_dof)`` for every particle, or one
        per particle (shape ``(P, n_actuators, 2 n_dof)``, or a sequence of P arrays for
        plants of different sizes); N s/m on velocities and N/m on displacements, state
        ``X = [q'; q]``. It is folded exactly into the loop
        (:func:`~.state_feedback.fold_state_feedback`), so every method below covers it.
    cache : ScreenCache, optional
        Kept by a caller that screens the same plants again (an optimiser's swarm);
        default one shared by the callers that give none.

    Returns
    -------
    LoopScreen
        A row with a non-finite value (gain, delay or state gain) or a negative delay is
        ``invalid`` (not stable), never an error.

    Raises
    ------
    ParameterError
        If the plants are not Plants or the shapes do not match.

    Examples
    --------
    >>> from tdsuspension.models import load_model
    >>> screen = screen_loops(load_model("quarter-car"), [[0.0], [5000.0], [-1e6]], [[0.1], [0.05], [0.2]])
    >>> screen.stable.tolist(), screen.method
    ([True, True, False], ('delay-free', 'one delay', 'one delay'))

    A skyhook damper of 2000 N s/m on the body (``f = 2000 zdot_body``, pushing the body
    down with ``-f``) beside the delayed channel:

    >>> import numpy as np
    >>> k = np.zeros((1, 4)); k[0, 0] = 2000.0
    >>> screen_loops(load_model("quarter-car"), [[5000.0]], [[0.05]], state_gain=k).method
    ('one delay',)
    """
    plants, g, tau = _check_batch(plants, gains, delays)
    cache = _SHARED if cache is None else cache
    p = g.shape[0]
    feedbacks, feedback_of = _check_state_gains(plants, state_gain, p)
    finite_feedback = np.array([bool(np.all(np.isfinite(k))) for k in feedbacks] + [True])[feedback_of]
    valid = np.all(np.isfinite(g), axis=1) & np.all(np.isfinite(tau), axis=1) & np.all(tau >= 0, axis=1)
    valid &= finite_feedback
    active = (g != 0) & valid[:, None]
    delayed = active & (tau > 0)
    n_delayed = delayed.sum(axis=1)
    free = valid & (n_delayed == 0)
    from .characteristic import exact_characteristic_allowed

    small = np.array([exact_characteristic_allowed(plants[0 if len(plants) == 1 else i]) for i in range(p)]
                     if len(plants) > 1 else np.full(p, exact_characteristic_allowed(plants[0])), dtype=bool)
    one = valid & (n_delayed == 1) & (active.sum(axis=1) == 1) & small
    several = valid & ~free & ~one
    stable = np.zeros(p, dtype=bool)
    method = np.full(p, "invalid", dtype=object)
    agree = np.full(p, -1, dtype=np.int8)
    notes = np.full(p, "", dtype=object)
    notes[~valid] = "a gain or delay is not finite, or a delay is negative"
    notes[~finite_feedback] = "a state gain is not finite"
    rows_of = _rows_by_plant(plants, p, feedback_of)
    entries = {}
    for key, rows in rows_of.items():
        first = rows[0]
        k = feedbacks[feedback_of[first]] if feedback_of[first] >= 0 else None
        entries[key] = cache.entry(plants[0 if len(plants) == 1 else first],
                                   k if k is None or np.all(np.isfinite(k)) else None)
    which = [None] * p
    for key, rows in rows_of.items():
        for i in rows.tolist():
            which[i] = key

    # delay-free loops: one batched eigenvalue call per state dimension
    by_size: dict = {}
    for key, rows in rows_of.items():
        sel = rows[free[rows]]
        if sel.size:
            e = entries[key]
            closed = e.a[None] + np.einsum("ik,pk,kj->pij", e.b, g[sel], e.c)
            by_size.setdefault(e.a.shape[0], []).append((sel, closed))
    for parts in by_size.values():
        sel = np.concatenate([s for s, _ in parts])
        stable[sel] = _delay_free_stable(np.concatenate([c for _, c in parts]))
        method[sel] = "delay-free"

    # one active delayed channel: the vectorised exact test, per (plant, feedback, channel)
    from .gain_engine import engine_counts

    channel = np.argmax(delayed, axis=1) if g.shape[1] else np.zeros(p, dtype=int)
    for key, rows in rows_of.items():
        for j in np.unique(channel[rows[one[rows]]]):
            sel = rows[one[rows] & (channel[rows] == j)]
            eng = entries[key].engine(int(j))
            method[sel] = "one delay"
            if eng is None:      # the channel's force never reaches its sensor: the loop without it
                stable[sel] = _delay_free_stable(entries[key].a[None])[0]
                continue
            n, marginal = engine_counts(eng, g[sel, j], tau[sel, j])
            stable[sel] = (n == 0) & ~marginal

    # several active channels: the exact common-delay analysis, else spectral + argument
    for i in np.flatnonzero(several):
        v = _several(entries[which[i]], g[i], tau[i], active[i], cache.max_rows)
        stable[i], method[i], agree[i], notes[i] = v.stable, v.method, -1 if v.agree is None else int(v.agree), \
            v.note
    return LoopScreen(stable=stable, method=tuple(method.tolist()), agree=agree, notes=tuple(notes.tolist()))


def _rows_by_plant(plants, p: int, feedback_of: np.ndarray) -> dict:
    """The rows of each (plant, state gain) pair."""
    if len(plants) == 1:
        return {(id(plants[0]), int(f)): np.flatnonzero(feedback_of == f) for f in np.unique(feedback_of)}
    groups: dict = {}
    for i in range(p):
        plant = plants[0 if len(plants) == 1 else i]
        groups.setdefault((id(plant), int(feedback_of[i])), []).append(i)
    return {key: np.asarray(rows) for key, rows in groups.items()}


def _several(entry: _PlantEntry, g: np.ndarray, tau: np.ndarray, active: np.ndarray, limit: int) -> LoopVerdict:
    """The verdict on one row with several active channels (cached by the row)."""
    key = (g.tobytes(), tau.tobytes())
    hit = entry.rows.get(key)
    if hit is not None:
        return hit
    from .characteristic import exact_characteristic_allowed

    plant = entry.plant.with_channels(gains=g, delays=tau)
    common = set(tau[active].tolist())
    if not exact_characteristic_allowed(plant):
        from .analysis import analyze_stability

        result = analyze_stability(plant)
        verdict = LoopVerdict(stable=bool(result.stable), method="spectral", agree=bool(result.agree), note=result.note)
        return _remember(entry.rows, key, verdict, limit)
    if len(common) == 1:
        analysis = entry.equal.get(g.tobytes())
        if analysis is None:
            from .equal_delays import analyze_equal_delays

            analysis = _remember(entry.equal, g.tobytes(), analyze_equal_delays(plant), limit)
        if not analysis.degenerate:
            verdict = LoopVerdict(stable=bool(analysis.is_stable(common.pop())), method="equal delays")
            return _remember(entry.rows, key, verdict, limit)
    from .analysis import analyze_stability

    result = analyze_stability(plant)
    method = "equal delays" if len(common) == 1 else "several delays"
    verdict = LoopVerdict(stable=bool(result.stable), method=method, agree=bool(result.agree), note=result.note)
    return _remember(entry.rows, key, verdict, limit)
