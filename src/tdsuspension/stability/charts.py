"""The (g, tau) stability chart of any one-channel or equal-delay loop.

:func:`gain_delay_chart`: over a grid of gains g and delays tau, the exact number of roots
with ``Re s > 0`` (one channel: the crossing-delay theory of :mod:`.switching`, vectorised
over the grid; one common delay: the exact crossing analysis of :mod:`.equal_delays` per
gain), the stable region, the critical-delay curves ``tau_{k,j}(g)`` with their crossing
directions, and the spectral abscissa from the independent spectral method (one channel)
on a coarser grid.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from .._validation import check_array, check_real
from ..errors import ParameterError
from ..limits import MAX_ABSCISSA_AXIS, MAX_CHART_AXIS, MAX_CHART_POINTS, MAX_CRITICAL_DELAYS, MAX_DELAY, MAX_GAIN
from ..plant import as_plant

__all__ = ["GainDelayChart", "gain_delay_chart", "chart_loop"]

#: Largest number of gains of an equal-delay chart (one exact common-delay analysis each).
MAX_EQUAL_DELAY_GAINS = 121


def _check_grid(name: str, values, *, nonnegative: bool = False, positive: bool = False,
                high: float | None = None, max_size: int = MAX_CHART_AXIS,
                min_size: int = 2) -> np.ndarray:
    arr = np.atleast_1d(check_array(name, values, ndim=None)).astype(float)
    if arr.ndim != 1 or arr.size < min_size:
        raise ParameterError(f"{name} is not allowed: must be a 1-D grid of at least {min_size} "
                             f"value{'s' if min_size > 1 else ''}")
    if arr.size > max_size:
        raise ParameterError(f"{name} has {arr.size} values, which is not allowed: at most {max_size} "
                             "(see tdsuspension.limits)")
    if np.any(np.diff(arr) <= 0):
        raise ParameterError(f"{name} is not allowed: must be strictly increasing")
    first, last = float(arr[0]), float(arr[-1])
    if nonnegative and first < 0:
        raise ParameterError(f"{name}[0] = {first!r} is not allowed: must be >= 0")
    if positive and first <= 0:
        raise ParameterError(f"{name}[0] = {first!r} is not allowed: must be > 0")
    if high is not None and max(abs(first), abs(last)) > high:
        bad = first if abs(first) > high else last
        raise ParameterError(f"{name} reaches {bad!r}, which is not allowed: |{name}| must be <= {high:g} "
                             "(see tdsuspension.limits)")
    return arr


def _check_points(points, axes: str) -> list:
    """`points` as a list of (label, x, y) triples, or a ParameterError naming it."""
    if isinstance(points, (str, bytes)) or not isinstance(points, (list, tuple)):
        raise ParameterError(f"points = {points!r} is not allowed: must be a list of "
                             f"(label, {axes}) triples", parameter="points", value=points)
    for item in points:
        if isinstance(item, (str, bytes)) or not isinstance(item, (list, tuple)) or len(item) != 3:
            raise ParameterError(f"points entry {item!r} is not allowed: must be a (label, {axes}) "
                                 "triple", parameter="points", value=points)
    return list(points)


def _runs(grid: np.ndarray, flags: np.ndarray) -> list[list[float]]:
    """Contiguous runs of True in `flags` as [first, last] grid values."""
    out, start = [], None
    for i, f in enumerate(flags):
        if f and start is None:
            start = i
        if not f and start is not None:
            out.append([float(grid[start]), float(grid[i - 1])])
            start = None
    if start is not None:
        out.append([float(grid[start]), float(grid[-1])])
    return out


@dataclass(frozen=True)
class GainDelayChart:
    """Stability of a loop in the (g, tau) plane.

    One active channel: g is its gain, tau its delay. Several active channels with one
    common delay: g is a factor on every active channel's gain (1 is the model's loop),
    tau the common delay.

    Attributes
    ----------
    g : ndarray, shape (ng,)
        Gains, N/m (N s/m for velocity sensors), or the factor on the gains.
    tau : ndarray, shape (nt,)
        Delays, s.
    unstable_roots : ndarray of int, shape (ng, nt)
        Exact number of characteristic roots with Re s > 0.
    stable : ndarray of bool, shape (ng, nt)
    stable_at_zero_delay, delay_independent : ndarray of bool, shape (ng,)
    delay_margin : ndarray, shape (ng,)
        First critical delay for gains stable at tau = 0 (inf: delay-independent; nan:
        unstable at tau = 0), s.
    curves : list of dict
        Critical-delay curves: ``{"g", "tau", "direction"}`` arrays, one per branch
        ``(k, j)`` over a range of gains with the same number of crossings; direction +1:
        a root pair enters the right half-plane as tau grows, -1: it leaves, 0: touches.
    abscissa_g, abscissa_tau, abscissa : ndarray or None
        Spectral abscissa (1/s) on a coarser grid, from the spectral method.
    points : list of dict
        Marked points ``{"label", "g", "tau", "stable", "unstable_roots"}``.
    sensor, actuator : str
        The channel's measured signal and actuator, as labels.
    gain_unit : str
        Unit of g: N/m, N s/m, or "" for a factor on several channels' gains.
    model, channels : str or None, tuple of str
        The plant's name and the active channel(s) (None: not reported, the paper's chart).
    seconds : float
        Wall time of the exact part, s.
    """

    g: np.ndarray
    tau: np.ndarray
    unstable_roots: np.ndarray = field(repr=False)
    stable: np.ndarray = field(repr=False)
    stable_at_zero_delay: np.ndarray = field(repr=False)
    delay_independent: np.ndarray = field(repr=False)
    delay_margin: np.ndarray = field(repr=False)
    curves: list = field(repr=False)
    abscissa_g: np.ndarray | None = field(repr=False)
    abscissa_tau: np.ndarray | None = field(repr=False)
    abscissa: np.ndarray | None = field(repr=False)
    points: list
    sensor: str = ""
    actuator: str = ""
    gain_unit: str = "N/m"
    model: str | None = None
    channels: tuple = ()
    seconds: float = 0.0

    @property
    def stable_fraction(self) -> float:
        return float(np.mean(self.stable))

    def to_dict(self, *, grids: bool = False) -> dict[str, object]:
        out = {
            "plane": "g-tau",
            "sensor": self.sensor,
            "actuator": self.actuator,
            "g_range": [float(self.g[0]), float(self.g[-1])],
            "tau_range_s": [float(self.tau[0]), float(self.tau[-1])],
            "resolution": [int(self.g.size), int(self.tau.size)],
            "stable_fraction": self.stable_fraction,
            "stable_at_zero_delay_g_ranges": _runs(self.g, self.stable_at_zero_delay),
            "delay_independent_g_ranges": _runs(self.g, self.delay_independent),
            "points": self.points,
            "seconds": self.seconds,
        }
        if self.model is not None:
            out.update({"model": self.model, "channels": list(self.channels), "gain_unit": self.gain_unit,
                        "critical_delay_curves": len(self.curves)})
        if grids:
            out["g"] = self.g.tolist()
            out["tau_s"] = self.tau.tolist()
            out["unstable_roots"] = self.unstable_roots.tolist()
            out["delay_margin_s"] = self.delay_margin.tolist()
            out["curves"] = [{"g": c["g"].tolist(), "tau_s": c["tau"].tolist(), "direction": c["direction"]}
                             for c in self.curves]
            if self.abscissa is not None:
                out["abscissa_g"] = self.abscissa_g.tolist()
                out["abscissa_tau_s"] = self.abscissa_tau.tolist()
                out["spectral_abscissa"] = self.abscissa.tolist()
        return out

    def plot(self, **kwargs):
        """Draw with :func:`tdsuspension.plotting.plot_gain_delay_chart`."""
        from ..plotting import plot_gain_delay_chart

        return plot_gain_delay_chart(self, **kwargs)


def _curves(g: np.ndarray, omega, theta, direction, first, tau_max: float) -> list[dict]:
    """Critical-delay curves from the crossing arrays (shape (ng, K), NaN-padded)."""
    with np.errstate(invalid="ignore"):
        per_branch = np.nan_to_num(np.floor((tau_max * omega - theta) / (2 * np.pi)) + 1, nan=0.0)
    count = float(np.sum(np.max(np.maximum(per_branch, 0.0), axis=0))) if omega.size else 0.0
    if count * g.size > MAX_CRITICAL_DELAYS:
        raise ParameterError(
            f"tau up to {tau_max!r} s is not allowed for gains up to {float(np.max(np.abs(g))):g}: "
            f"the chart would trace {count:.3g} critical-delay curves on {g.size} gains, more than "
            f"{MAX_CRITICAL_DELAYS:.3g} points (lower the largest delay or the resolution)")
    m = np.sum(np.isfinite(omega), axis=1)
    branches: dict[tuple, dict] = {}
    segment = np.cumsum(np.r_[0, np.diff(m) != 0])  # contiguous runs of equal m
    for k in range(omega.shape[1]):
        ok = np.isfinite(omega[:, k])
        if not ok.any():
            continue
        j_max = int(np.nanmax(np.floor((tau_max * omega[ok, k] - theta[ok, k]) / (2 * np.pi))))
        for j in range(0, max(j_max, -1) + 1):
            t = (theta[:, k] + 2 * np.pi * j) / omega[:, k]
            keep = ok & (j >= first[:, k]) & (t <= tau_max * 1.05)
            for seg in np.unique(segment[keep]):
                sel = keep & (segment == seg)
                if sel.sum() < 1:
                    continue
                branches[(int(seg), k, j)] = {
                    "g": g[sel], "tau": t[sel], "direction": int(np.median(direction[sel, k])),
                }
    return list(branches.values())


def chart_loop(plant, channel: str | None = None) -> tuple:
    """The active channels of the loop the (g, tau) chart is drawn for, and its kind.

    Returns ``(channels, kind)``: one channel (`channel` if given, the others then set to
    gain 0; else the only active one, else the plant's first) and ``"one channel"``, or the
    active channels with one common delay and ``"equal delays"``. Any other loop is refused
    with a ParameterError.
    """
    if not plant.channels:
        raise ParameterError(f"model {plant.name!r} is not allowed: it has no delayed feedback channel")
    if channel is not None:
        if channel not in plant.channel_names:
            raise ParameterError(f"channel = {channel!r} is not allowed for model {plant.name!r}: must be one of "
                                 f"{', '.join(plant.channel_names)}", parameter="channel", value=channel)
        return (plant.channels[plant.channel_names.index(channel)],), "one channel"
    active = tuple(c for c in plant.channels if c.gain != 0)
    if len(active) <= 1:
        return (active[0] if active else plant.channels[0],), "one channel"
    if len({c.delay for c in active}) == 1:
        return active, "equal delays"
    raise ParameterError(f"model {plant.name!r} with active channels {', '.join(c.name for c in active)} and "
                         "distinct delays is not allowed for the (g, tau) chart: it takes one channel or channels "
                         "with one common delay (use 'stability --chart X,Y' over two channel parameters)")


def gain_delay_chart(plant, *, channel: str | None = None, g=None, tau=None, abscissa_resolution: tuple[int, int] | None = (48, 48),
                     abscissa_tau_max: float | None = None, points=()) -> GainDelayChart:
    """The (g, tau) stability chart of a plant's loop.

    Parameters
    ----------
    plant : Plant or an adapter carrying one (the paper's ``VehicleModel``)
        One active delayed channel (its own gain and delay are not used), or several
        active channels with one common delay (g is then a factor on their gains).
    channel : str, optional
        Draw the chart of this channel alone (the others at gain 0); default the only
        active channel, the active channels with one common delay, or the first channel
        if every gain is 0.
    g : array_like, shape (ng,), optional
        Gains, N/m (N s/m for a velocity sensor), increasing (default 400 values in
        [-4e5, 4e5]; for equal delays 61 factors in [-2, 2]).
    tau : array_like, shape (nt,), optional
        Delays, s, increasing, >= 0 (default 400 values in [0, 1]).
    abscissa_resolution : (int, int) or None
        Grid of the spectral abscissa (one channel; subsampled from `g` and `tau`); None
        skips it.
    abscissa_tau_max : float, optional
        Compute the spectral abscissa only for delays up to this value, s (its cost grows
        with the delay; default: the whole `tau` range).
    points : sequence of (label, g, tau)
        Points to mark (e.g. an optimiser's result).

    Returns
    -------
    GainDelayChart

    Raises
    ------
    ParameterError
        For a loop with distinct delays, or grids outside the limits.

    Examples
    --------
    >>> import numpy as np
    >>> from tdsuspension.models import load_model
    >>> chart = gain_delay_chart(load_model("quarter-car"), g=np.linspace(-2e4, 2e4, 21),
    ...                          tau=np.linspace(0, 0.5, 11), abscissa_resolution=None)
    >>> chart.unstable_roots.shape
    (21, 11)
    """
    plant = as_plant(plant)
    channels, kind = chart_loop(plant, channel)
    points = _check_points(points, "g, tau")
    if abscissa_resolution is not None and (
            isinstance(abscissa_resolution, (str, bytes))
            or not isinstance(abscissa_resolution, (list, tuple, np.ndarray))
            or len(abscissa_resolution) != 2):
        raise ParameterError(f"abscissa_resolution = {abscissa_resolution!r} is not allowed: must be "
                             "None or a pair (n_g, n_tau)", parameter="abscissa_resolution",
                             value=abscissa_resolution)
    equal = kind == "equal delays"
    default_g = np.linspace(-2.0, 2.0, 61) if equal else np.linspace(-4e5, 4e5, 400)
    g = _check_grid("g", default_g if g is None else g, high=MAX_GAIN,
                    max_size=MAX_EQUAL_DELAY_GAINS if equal else MAX_CHART_AXIS)
    tau = _check_grid("tau", np.linspace(0.0, 1.0, 400) if tau is None else tau, nonnegative=True,
                      high=MAX_DELAY)
    if g.size * tau.size > MAX_CHART_POINTS:
        raise ParameterError(f"a chart of {g.size} x {tau.size} points is not allowed: at most "
                             f"{MAX_CHART_POINTS:g} in all (see tdsuspension.limits)")
    marked = [(str(label), check_real("point g", pg), check_real("point tau", pt, nonnegative=True))
              for label, pg, pt in points]
    start = time.perf_counter()
    grid = (_equal_delay_grid if equal else _one_channel_grid)(plant, channels, g, tau, marked)
    counts, stable, stable0, omega, theta, direction, first, point_counts = grid
    has_crossing = np.isfinite(omega).any(axis=1)
    delay_indep = stable0 & ~has_crossing
    with np.errstate(invalid="ignore"):
        first_delay = np.where(np.isfinite(omega), (theta + 2 * np.pi * first) / omega, np.inf)
    margin = np.where(stable0, first_delay.min(axis=1) if omega.shape[1] else np.inf, np.nan)
    curves = _curves(g, omega, theta, direction, first, float(tau[-1]))
    seconds = time.perf_counter() - start

    ag = at = ab = None
    if abscissa_resolution is not None and not equal:
        from .spectrum import spectral_abscissa_grid

        ng, nt = (check_real("abscissa_resolution", n, integer=True, low=2, high=MAX_ABSCISSA_AXIS)
                  for n in abscissa_resolution)
        ag = np.linspace(g[0], g[-1], ng)
        top = tau[-1] if abscissa_tau_max is None else min(
            tau[-1], check_real("abscissa_tau_max", abscissa_tau_max, low=float(tau[0])))
        at = np.linspace(tau[0], top, nt)
        ab = spectral_abscissa_grid(plant.with_channel(channels[0].name, gain=1.0), ag, at)
    marked = [{"label": label, "g": pg, "tau_s": pt, "stable": bool(ok), "unstable_roots": int(n)}
              for (label, pg, pt), (n, ok) in zip(marked, point_counts)]
    one = channels[0]
    return GainDelayChart(g=g, tau=tau, unstable_roots=counts, stable=stable,
                          stable_at_zero_delay=stable0, delay_independent=delay_indep,
                          delay_margin=margin, curves=curves, abscissa_g=ag, abscissa_tau=at,
                          abscissa=ab, points=marked,
                          sensor=", ".join(str(c.sensor) for c in channels),
                          actuator=", ".join(c.actuator for c in channels),
                          gain_unit="" if equal else one.gain_unit, model=plant.name,
                          channels=tuple(c.name for c in channels), seconds=seconds)


def _one_channel_grid(plant, channels, g, tau, marked):
    """Exact counts on the grid and the crossing arrays of one channel (vectorised)."""
    from .characteristic import plant_characteristic
    from .gain_engine import characteristic_engine, engine_counts

    channel = channels[0]
    loop = plant.with_channels(gains=[c.gain if c.name == channel.name else 0.0 for c in plant.channels])
    exact = plant_characteristic(loop, channel=channel.name)
    eng = characteristic_engine(exact.p, exact.q_per_gain)
    counts, marginal = engine_counts(eng, *np.broadcast_arrays(g[:, None], tau[None, :]))
    stable = (counts == 0) & ~marginal
    base, axis0, omega, theta, direction, first = eng.crossing_arrays(g)
    stable0 = (base == 0) & (axis0 == 0) & ~marginal[:, 0]
    point_counts = []
    for _, pg, pt in marked:
        n, marg = engine_counts(eng, np.array([pg]), np.array([pt]))
        point_counts.append((int(n[0]), bool(n[0] == 0 and not marg[0])))
    return counts, stable, stable0, omega, theta, direction, first, point_counts


def _equal_delay_grid(plant, channels, g, tau, marked):
    """Exact counts and crossings of channels with one common delay, one gain factor at a time."""
    from .equal_delays import analyze_equal_delays

    names = {c.name for c in channels}
    gains0 = [c.gain for c in plant.channels]

    def analysis(factor: float):
        return analyze_equal_delays(plant.with_channels(
            gains=[factor * g0 if c.name in names else 0.0 for c, g0 in zip(plant.channels, gains0)],
            delays=[channels[0].delay] * len(plant.channels)))

    analyses = [analysis(float(x)) for x in g]
    width = max([len(a.crossings) for a in analyses] + [1])
    omega = np.full((g.size, width), np.nan)
    theta = np.zeros(omega.shape)
    direction = np.zeros(omega.shape, dtype=np.int64)
    first = np.zeros(omega.shape, dtype=np.int64)
    counts = np.empty((g.size, tau.size), dtype=np.int64)
    stable = np.empty((g.size, tau.size), dtype=bool)
    stable0 = np.empty(g.size, dtype=bool)
    for i, a in enumerate(analyses):
        for k, c in enumerate(a.crossings):
            omega[i, k], theta[i, k], direction[i, k], first[i, k] = c.omega, c.theta, c.direction, c.first_index
        counts[i] = a.unstable_root_count(tau)
        stable[i] = a.is_stable(tau)
        stable0[i] = a.stable_at_zero_delay
    point_counts = []
    for _, pg, pt in marked:
        a = analysis(pg)
        point_counts.append((int(a.unstable_root_count(pt)), bool(a.is_stable(pt))))
    return counts, stable, stable0, omega, theta, direction, first, point_counts
