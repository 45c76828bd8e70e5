"""Simulation of any :class:`~tdsuspension.plant.Plant`: several delayed channels, one road
input per contact with its wheelbase delay, outputs by the plant's names."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from .._validation import check_array, check_choice, check_real, refuse
from ..errors import ParameterError
from ..road import Road
from ..stability.screen import SCREEN_METHODS, screen_loops
from .discretisation import HOLDS, _lags
from .generic import LinearLoop, run_loop
from .inputs import PlantForceLaw, PlantHistory, _numeric_derivative, check_step
from .kernels import _kernel
from .result import SimulationResult
from .guards import check_grid, check_run_memory, divergence_bound

__all__ = ["simulate_generic", "loop_verdicts", "SCREEN_METHODS"]

#: Samples per block of the rotation that samples a sum of sinusoids (as the paper's run).
_ROTATION_BLOCK = 256


def _track_roads(plant, road) -> dict[str, Road]:
    tracks = {c.track for c in plant.contacts}
    if isinstance(road, Road):
        return {t: road for t in tracks}
    if not isinstance(road, Mapping):
        raise ParameterError(f"road = {road!r} is not allowed: must be a Road or a mapping of track to Road")
    out = {}
    for t in tracks:
        if t not in road:
            raise ParameterError(f"road is not allowed: it has no profile for track {t!r} "
                                 f"(the tracks of {plant.name!r}: {', '.join(sorted(tracks))})")
        if not isinstance(road[t], Road):
            raise ParameterError(f"road[{t!r}] = {road[t]!r} is not allowed: must be a Road")
        out[t] = road[t]
    for t in road:
        if t not in tracks:
            raise ParameterError(f"road[{t!r}] is not allowed: {plant.name!r} has no contact on that track")
    return out


def loop_verdicts(plants, gains: np.ndarray, delays: np.ndarray) -> tuple[np.ndarray, tuple]:
    """Whether each particle's loop is asymptotically stable, and by which method
    (:func:`tdsuspension.stability.screen_loops`).

    Parameters
    ----------
    plants : sequence of Plant
        One plant for every particle, or one for all.
    gains, delays : ndarray, shape (p, K)

    Returns
    -------
    stable : ndarray of bool, shape (p,)
    methods : tuple of str, length p
        Keys of :data:`SCREEN_METHODS`.
    """
    screen = screen_loops(plants, gains, delays)
    return screen.stable, screen.method


def _road_samples(road: Road, delay: float, n: int, dt: float, *,
                  second: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """Displacement and its first (and, with `second`, second) rate at ``t_k = k dt - delay``,
    ``k = 0 .. n-1``.

    A sum of sinusoids is sampled by rotation (:func:`~.kernels._sinusoid_loop`; the delay is
    a phase shift ``-omega delay`` of every line, and the rates are the sum of amplitude
    ``a omega`` shifted by a quarter period); a road with a ``velocity`` exactly, its second
    rate by central differences; other roads by central differences of the displacement.
    """
    if road.has_spectrum:
        lines = road.sinusoids()
        sample = _kernel("sinusoids")
        phase = np.ascontiguousarray(lines.phase - lines.omega * delay)
        r, rd = np.empty(n), np.empty(n)
        sample(lines.omega, lines.amplitude, phase, dt, _ROTATION_BLOCK, r, rd)
        rdd = None
        if second:
            rdd, spare = np.empty(n), np.empty(n)
            sample(lines.omega, np.ascontiguousarray(lines.amplitude * lines.omega), phase + 0.5 * math.pi, dt,
                   _ROTATION_BLOCK, spare, rdd)
        return r, rd, rdd
    t = np.arange(n) * dt - delay
    r = np.asarray(road.displacement(t), dtype=float)
    velocity = getattr(road, "velocity", None)
    if callable(velocity):
        rd = np.asarray(velocity(t), dtype=float)
        rdd = _numeric_derivative(velocity, t) if second else None
    else:
        rd = _numeric_derivative(road.displacement, t)
        rdd = _numeric_derivative(lambda s: _numeric_derivative(road.displacement, s), t) if second else None
    for name, a in (("displacement", r), ("velocity", rd), ("acceleration", rdd)):
        if a is not None and (a.shape != (n,) or not np.all(np.isfinite(a))):
            raise ParameterError(f"road is not allowed: its {name} must be finite at every node")
    return r, rd, rdd


def _closed_matrices(plant, k_x, k_r):
    """``A``, ``E`` and the output rows with the instantaneous feedback ``f = K_x X + K_r r``
    folded in (``A + B_x K_x``, ``E + B_x K_r``, ``C_y + D_y K_x``, ``F_y + D_y K_r``)."""
    m = plant.matrices
    b_x, d_y = np.asarray(m.B_x), np.asarray(m.D_y)
    return (np.asarray(m.A) + b_x @ k_x, np.asarray(m.E) + b_x @ k_r, np.asarray(m.C_y) + d_y @ k_x,
            np.asarray(m.F_y) + d_y @ k_r)


def _loop_and_road(plant, roads, *, dt, hold, n_nodes, speed, output_index, terms):
    """The plant as a :class:`LinearLoop` and the road's parts of the run: the feedback
    outside any limiter folded into the matrices, the rest in its channel."""
    m = plant.matrices
    a, e_road, c_y, f_y = _closed_matrices(plant, terms.folded_state, terms.folded_road)
    delays = plant.contact_delays(speed)
    contacts = plant.contacts
    n_con = len(contacts)
    has_rate = bool(np.any(m.E_dot))
    u = np.empty((n_nodes, n_con))
    ud = np.empty_like(u)
    udd = np.empty_like(u) if has_rate else None
    for c, (contact, d) in enumerate(zip(contacts, delays)):
        r, rd, rdd = _road_samples(roads[contact.track], float(d), n_nodes, dt, second=has_rate and hold == "cubic")
        u[:, c], ud[:, c] = r, rd
        if has_rate:
            udd[:, c] = 0.0 if rdd is None else rdd     # only the cubic hold reads the second rate
    actuators = [plant.actuator_names.index(ch.actuator) for ch in plant.channels]
    b = m.B_x[:, actuators]
    e = np.hstack([e_road, m.E_dot]) if has_rate else e_road
    out_e = np.hstack([f_y, m.G_y]) if has_rate else f_y
    road_feedback = np.hstack([terms.channel_road, np.zeros_like(terms.channel_road)]) if has_rate \
        else terms.channel_road
    velocity = np.hstack([np.asarray(m.B)[:, actuators].T, np.zeros((len(actuators), plant.n_dof))])
    loop = LinearLoop(A=a, B=b, E=e, sensors=m.sensors, out_c=c_y[output_index],
                      out_d=m.D_y[output_index][:, actuators], out_e=out_e[output_index], dt=dt, hold=hold,
                      feedback=terms.channel_state, road_feedback=road_feedback, device_velocity=velocity)
    values = np.hstack([u, ud]) if has_rate else u
    rates = np.hstack([ud, udd]) if has_rate else ud
    road = (loop.road_term(values, rates), loop.signal_road_parts(values, rates, None),
            np.ascontiguousarray(values @ loop.out_e.T), loop.feedback_road_parts(values, rates))
    scale = float(max(np.max(np.abs(u)), np.max(np.abs(ud))))
    return loop, road, delays, scale


def _force_law(force_law, force_limits) -> PlantForceLaw:
    if force_law is None:
        return PlantForceLaw(force_limits={} if force_limits is None else force_limits)
    if not isinstance(force_law, PlantForceLaw):
        raise refuse("force_law", force_law, "must be a PlantForceLaw")
    if force_limits:
        raise refuse("force_limits", force_limits, "must not be given with force_law: put the limits in "
                     "PlantForceLaw(force_limits=...)")
    return force_law


def _feedback_verdicts(plants, terms, gains, delays) -> tuple[np.ndarray, tuple]:
    """The stability screen of loops with an instantaneous feedback ``f = K_x X`` beside the
    delayed channels (:func:`tdsuspension.stability.screen_loops` with its ``state_gain``)."""
    state_gain = terms[0].state_gain if len(plants) == 1 else [t.state_gain for t in terms]
    screen = screen_loops(plants, gains, delays, state_gain=state_gain)
    return screen.stable, screen.method


def _equilibrium(loop: LinearLoop, gains: np.ndarray, limits: np.ndarray, height: float,
                 n_contacts: int) -> np.ndarray:
    """The loop's state at rest on a level road at `height` (m): ``A_cl X + E u = 0`` with
    ``A_cl = A + sum_j b_j (g_j c_j + k_j)^T`` (and ``b_j kr_j . u`` on the right) over the
    channels that do not saturate, the others at their limit (an active set, grown until no
    free channel exceeds its limit). A dissipative-only device passes at exact rest (no
    velocity, no power), but rounding soon switches it off: it cannot hold a static force."""
    level = np.zeros(loop.E.shape[1])
    level[:n_contacts] = height
    u = loop.E @ level
    rows = gains[:, None] * loop.sensors + loop.feedback
    road_force = loop.road_feedback @ level
    fixed: dict[int, float] = {}
    for _ in range(gains.size + 1):
        a = loop.A.copy()
        rhs = -u
        for j in range(gains.size):
            if j in fixed:
                rhs = rhs - loop.B[:, j] * fixed[j]
            else:
                a += np.outer(loop.B[:, j], rows[j])
                rhs = rhs - loop.B[:, j] * road_force[j]
        if not np.linalg.cond(a) < 1e14:
            raise ParameterError(f"history = equilibrium(road_height={height!r}) is not allowed with gains "
                                 f"{gains.tolist()}: the loop's static stiffness is singular (no equilibrium)")
        x = np.linalg.solve(a, rhs)
        force = rows @ x + road_force
        over = {j: math.copysign(limits[j], force[j]) for j in range(gains.size)
                if j not in fixed and abs(force[j]) > limits[j]}
        if not over:
            return x
        fixed.update(over)
    raise ParameterError(f"history = equilibrium(road_height={height!r}) is not allowed with gains "
                         f"{gains.tolist()}: no static state satisfies the force limits")


def _history_nodes(history: PlantHistory, plant, loop: LinearLoop, gains, delays, limits):
    """``run_loop``'s history (K, 3, offset + 1) of the measured signals and ``X(0)`` for
    particles that share them, and the history's largest state (for the safety net)."""
    if history.is_rest:
        return None, None, 0.0
    lags, _ = _lags(delays, loop.dt)
    offset = int(lags.max()) + 1
    t = -loop.dt * np.arange(offset, -1, -1, dtype=float)
    n = loop.n_states
    cubic = loop.hold == "cubic"
    if history.kind == "equilibrium":
        x_eq = _equilibrium(loop, gains[0], limits, history.road_height, len(plant.contacts))
        x, xd, xdd = np.broadcast_to(x_eq, (t.size, n)), np.zeros((t.size, n)), np.zeros((t.size, n))
    else:
        x, xd, xdd = history.sample(plant.state_names, t, second=cubic)
    past = np.zeros((loop.n_channels, 3, t.size))
    past[:, 0] = loop.sensors @ x.T
    past[:, 1] = loop.sensors @ xd.T
    if cubic:
        past[:, 2] = loop.sensors @ xdd.T
    x0 = history.initial_state(plant.state_names, x[-1])
    scale = float(max(np.max(np.abs(x)), np.max(np.abs(xd)), np.max(np.abs(x0))))
    return past, x0, scale


def simulate_generic(plant, road, *, duration: float, dt: float = 1e-3, gains=None, delays=None,
                     speed: float | None = None, hold: str = "linear", outputs: Sequence[str] | None = None,
                     force_limits: Mapping[str, float] | None = None, force_law: PlantForceLaw | None = None,
                     history: PlantHistory | None = None, save_every: int = 1,
                     keep_states: bool = True, divergence_limit: float | None = None,
                     check_stability: bool = True) -> SimulationResult:
    """The generic engine of :func:`~tdsuspension.simulation.simulate`: a plant's delayed loop for a
    batch of channel settings.

    Parameters
    ----------
    plant : Plant or sequence of Plant
        The vehicle and its channels ``f_j = g_j y_j(t - tau_j)``. A sequence of plants
        of the same structure (same channels and outputs) runs one particle per plant.
    road : Road or mapping of track -> Road
        One profile for every track, or one per track (``"left"``, ``"right"``,
        ``"centre"``); each contact sees its track's profile delayed by
        ``Plant.contact_delays(speed)``.
    duration : float
        Simulated time, s.
    dt : float
        Step, s (it must resolve the road, see :func:`check_step`).
    gains, delays : array_like, shape (p, K) or (K,), optional
        Each particle's channel gains and delays (s), in the order of ``plant.channels``;
        default the plant's own. Any delay >= 0 (one shorter than `dt` makes the step
        implicit, solved exactly).
    speed : float, optional
        Vehicle speed for the wheelbase delays, m/s (default the road's speed if it has
        one, else :data:`tdsuspension.frequency.DEFAULT_SPEED`).
    hold : {"linear", "cubic"}
    outputs : sequence of str, optional
        Output names of the plant (default all).
    force_limits : mapping of channel name -> float, optional
        Saturation ``|f_j| <= limit``, N (short for ``PlantForceLaw(force_limits=...)``).
    force_law : PlantForceLaw, optional
        Force limits and dissipative-only devices per channel and an instantaneous state
        and road feedback per actuator, by the plant's names (default: the delayed
        channels alone).
    history : PlantHistory, optional
        The state before t = 0 (default rest; see ``docs/simulation.md``).
    save_every : int
    keep_states : bool
    divergence_limit : float, optional
        Bound on every state component (default 1e6 times the road's largest value and rate).
    check_stability : bool
        Decide every particle's loop first (:func:`loop_verdicts`) and simulate only the
        asymptotically stable ones (default True); the others keep zero samples and
        ``simulated`` False. False skips it (a caller that screened the designs).

    Returns
    -------
    SimulationResult

    Raises
    ------
    ParameterError
        For a road without a profile for a track, an unknown output, plants of different
        structure, a name of `force_law` or `history` the plant does not have, a limited or
        dissipative-only channel sharing an actuator with feedback with another channel, an
        equilibrium history without equilibrium.
    """
    from ..frequency import DEFAULT_SPEED
    from ..plant import Plant

    if isinstance(plant, (str, bytes)) or not (isinstance(plant, Plant) or hasattr(plant, "__iter__")):
        raise ParameterError(f"plant = {plant!r:.60} is not allowed: must be a Plant or a sequence of Plants",
                             parameter="plant", value=plant)
    plants = (plant,) if isinstance(plant, Plant) else tuple(plant)
    if not plants or not all(isinstance(p, Plant) for p in plants):
        raise ParameterError(f"plant = {plant!r} is not allowed: must be a Plant or a sequence of Plants")
    first = plants[0]
    for p in plants[1:]:
        if p.channel_names != first.channel_names or p.output_names != first.output_names \
                or p.state_names != first.state_names:
            raise ParameterError(f"plant {p.name!r} is not allowed in this batch: its channels, outputs or "
                                 f"states differ from those of {first.name!r}")
    check_choice("hold", hold, HOLDS)
    roads = _track_roads(first, road)
    dt, duration, n_steps = check_grid(roads.values(), dt, duration)
    save_every = int(check_real("save_every", save_every, integer=True, low=1))
    if speed is None:
        speeds = {getattr(r, "speed", None) for r in roads.values()} - {None}
        speed = speeds.pop() if len(speeds) == 1 else DEFAULT_SPEED
    names = first.output_names if outputs is None else ((outputs,) if isinstance(outputs, str) else tuple(outputs))
    for name in names:
        check_choice("output", name, first.output_names)
    index = [first.output_names.index(name) for name in names]
    k = len(first.channels)
    default_g = np.array([[c.gain for c in p.channels] for p in plants])
    default_tau = np.array([[c.delay for c in p.channels] for p in plants])
    g = default_g if gains is None else np.atleast_2d(check_array("gains", gains))
    tau = default_tau if delays is None else np.atleast_2d(check_array("delays", delays))
    if g.ndim != 2 or tau.ndim != 2 or g.shape[1] != k or tau.shape[1] != k or (
            g.shape[0] != tau.shape[0] and 1 not in (g.shape[0], tau.shape[0])):
        raise ParameterError(f"gains of shape {g.shape} and delays of shape {tau.shape} are not allowed: "
                             f"must be (p, {k}), one column per channel ({', '.join(first.channel_names)})")
    g, tau = (np.ascontiguousarray(a) for a in np.broadcast_arrays(g, tau))
    if g.ndim != 2 or g.shape[1] != k:
        raise ParameterError(f"gains and delays of shape {g.shape} are not allowed: must be (p, {k}), one "
                             f"column per channel ({', '.join(first.channel_names)})")
    if not (np.all(np.isfinite(g)) and np.all(np.isfinite(tau)) and np.all(tau >= 0)):
        raise ParameterError("gains and delays are not allowed: must be finite, delays >= 0")
    if len(plants) > 1 and g.shape[0] != len(plants):
        raise ParameterError(f"{g.shape[0]} particles are not allowed with {len(plants)} plants: one each")
    law = _force_law(force_law, force_limits)
    history = PlantHistory() if history is None else history
    if not isinstance(history, PlantHistory):
        raise refuse("history", history, "must be a PlantHistory")
    history.check(first.state_names)
    terms = [law.terms(case) for case in plants]
    node_time = np.arange(n_steps + 1) * dt
    n_save = n_steps // save_every + 1
    p_total = g.shape[0]
    if p_total == 0:
        raise ParameterError("gains and delays with 0 particles are not allowed: give at least one row",
                             parameter="gains", value=g.shape)
    check_run_memory(particles=p_total, n_save=n_save,
                     values_per_sample=len(names) + (2 * first.n_dof if keep_states else 0),
                     n_nodes=n_steps + 1, values_per_node=4 * len(first.contacts) + 2, signals=k,
                     tau_max=float(tau.max()) if tau.size else 0.0, duration=duration, dt=dt)
    if check_stability and law.has_feedback:
        stable, methods = _feedback_verdicts(plants, terms, g, tau)
    elif check_stability:
        stable, methods = loop_verdicts(plants, g, tau)
    else:
        stable, methods = np.ones(p_total, dtype=bool), ()
    out = np.zeros((p_total, len(names), n_save))
    states = np.zeros((p_total, n_save, 2 * first.n_dof)) if keep_states else None
    diverged = np.full(p_total, -1, dtype=np.int64)
    if len(plants) == 1:
        runs = [(0, np.flatnonzero(stable))]
    else:
        runs = [(i, np.array([i])) for i in range(p_total) if stable[i]]   # an unstable loop is never run
    if history.kind == "equilibrium":     # every distinct gain setting its own equilibrium
        runs = [(c, rows[same == u]) for c, rows in runs if rows.size
                for same in [np.unique(g[rows], axis=0, return_inverse=True)[1].ravel()]
                for u in range(int(same.max()) + 1)]
    contact_delays = first.contact_delays(speed)
    limit = divergence_limit
    for c, rows in runs:
        if rows.size == 0:
            continue
        case = plants[c]
        limits = terms[c].limits
        loop, parts, contact_delays, scale = _loop_and_road(case, roads, dt=dt, hold=hold, n_nodes=node_time.size,
                                                            speed=speed, output_index=index, terms=terms[c])
        past, x0, history_scale = _history_nodes(history, case, loop, g[rows], tau[rows], limits)
        limit = divergence_bound(divergence_limit, scale, history_scale)
        res = run_loop(loop, gains=g[rows].T, delays=tau[rows].T, road_term=parts[0], signal_road=parts[1],
                       out_road=parts[2], limit=limit, force_limits=limits, dissipative=terms[c].dissipative,
                       feedback_road=parts[3], history=past, x_init=x0, save_every=save_every,
                       keep_states=keep_states)
        if rows.size == p_total:    # the whole batch in one run: its arrays are the result's
            out, diverged, states = res.outputs, res.diverged, res.states
            continue
        out[rows] = res.outputs
        diverged[rows] = res.diverged
        if keep_states:
            states[rows] = res.states
    n_particles = g.shape[0]
    return SimulationResult(
        time=node_time[::save_every][:n_save], gains=g.copy(), delays=tau.copy(), channels=first.channel_names,
        outputs={name: out[:, i, :] for i, name in enumerate(names)}, states=states,
        state_names=first.state_names, diverged_at=np.where(diverged >= 0, diverged * dt, np.inf),
        contact_delays=np.asarray(contact_delays), dt=dt, hold=hold, save_every=save_every,
        simulated=stable.copy() if check_stability else None,
        stability_checked=np.full(n_particles, bool(check_stability)),
        asymptotically_stable=stable.copy() if check_stability else None,
        stability_method=methods, divergence_limit=math.inf if limit is None else float(limit),
        road_input=road if isinstance(road, Road) else None, force_law=law)
