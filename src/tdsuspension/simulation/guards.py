"""The guards of every run, defined once for every engine: the time grid, the memory of the
arrays, and the safety net's bound on the states."""

from __future__ import annotations

import math
from collections.abc import Iterable

from .._validation import check_real
from ..errors import ParameterError
from ..limits import MAX_SIMULATION_BYTES, MAX_SIMULATION_STEPS
from .inputs import check_step

__all__ = ["DIVERGENCE_FACTOR", "check_grid", "check_run_memory", "divergence_bound"]

#: The safety net's default bound on every state component, relative to the input: a
#: particle is stopped as diverged when ``|X_i|`` exceeds this factor times the largest
#: of the road's values and rates (at the nodes) and the history's states (m, m/s).
DIVERGENCE_FACTOR = 1.0e6

#: Floor of the input scale of the safety net (a zero road from rest stays exactly zero).
_SMALLEST_SCALE = 1e-12


def divergence_bound(divergence_limit: float | None, *scales: float) -> float:
    """The safety net's bound: `divergence_limit` if given, else :data:`DIVERGENCE_FACTOR`
    times the largest of `scales` (the input's size, m or m/s)."""
    if divergence_limit is not None:
        return divergence_limit
    return DIVERGENCE_FACTOR * max(*scales, _SMALLEST_SCALE)


def check_grid(roads: Iterable, dt, duration) -> tuple[float, float, int]:
    """``(dt, duration, n_steps)`` of a run, or a ParameterError naming the option.

    ``dt`` and ``duration`` must be positive, ``duration >= dt``, the step must resolve
    every road (:func:`check_step`) and the steps must not exceed
    :data:`~tdsuspension.limits.MAX_SIMULATION_STEPS`.
    """
    dt = float(check_real("dt", dt, positive=True))
    duration = float(check_real("duration", duration, positive=True))
    if duration < dt:
        raise ParameterError(f"duration = {duration!r} is not allowed: must be >= dt = {dt!r}")
    for road in roads:
        check_step(road, dt, duration=duration)
    steps = math.ceil(duration / dt - 1e-9)
    if steps > MAX_SIMULATION_STEPS:
        raise ParameterError(
            f"duration = {duration!r} s with dt = {dt!r} s is not allowed: {steps:.3g} steps, "
            f"more than the limit of {MAX_SIMULATION_STEPS:.3g} (shorten the run or lengthen "
            "the step; see tdsuspension.limits)")
    return dt, duration, steps


def check_run_memory(*, particles: int, n_save: int, values_per_sample: int, n_nodes: int,
                     values_per_node: int, signals: int, tau_max: float, duration: float, dt: float) -> int:
    """Refuse a simulation whose arrays would exceed :data:`~tdsuspension.limits.MAX_SIMULATION_BYTES`.

    The one memory guard of every engine (each gives its own count of values).

    Parameters
    ----------
    particles : int
        Particles of the batch.
    n_save : int
        Saved samples per particle.
    values_per_sample : int
        Values saved per particle and sample (states, outputs, the force).
    n_nodes : int
        Time nodes of the run (steps + 1).
    values_per_node : int
        Values shared by the particles per node (road samples and their rates).
    signals : int
        Delayed signals whose history each particle keeps (the channels).
    tau_max : float
        Longest delay, s.
    duration, dt : float
        Simulated time and step, s (for the message).

    Returns
    -------
    int
        The estimate, bytes.

    Raises
    ------
    ParameterError
        Naming the particles and samples (or the delay) and the estimate in GiB.
    """
    per_particle = n_save * values_per_sample
    shared = n_nodes * values_per_node + 6 * n_save           # road samples and steps, the outputs' scratch
    ring = 3 * 2 * max(signals, 1) * (int(tau_max / dt) + 2)  # the delayed signals' history (a power of 2)
    total = 8 * (particles * per_particle + shared + ring)
    if total > MAX_SIMULATION_BYTES:
        what = (f"tau = {tau_max!r} s with dt = {dt!r} s" if ring > particles * per_particle
                else f"{particles} particle(s) x {n_save} samples (duration = {duration!r} s, dt = {dt!r} s)")
        raise ParameterError(
            f"{what} is not allowed: the run would need {total / 2**30:.3g} GiB, more than the "
            f"limit of {MAX_SIMULATION_BYTES / 2**30:g} GiB (fewer particles or samples: "
            "save_every, keep_states=False, a longer step; see tdsuspension.limits)")
    return total
