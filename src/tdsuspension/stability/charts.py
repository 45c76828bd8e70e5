"""Parameter-plane stability charts.

- :func:`damping_gain_map`: the paper's Figure 3 -- the (g1, zeta2) plane split into
  regions by the sign list of F and its number of real roots (the paper's Table 2),
  with the delay-independent region (stable at tau = 0 and F without real roots) marked.
- :func:`gain_delay_chart`: the (g, tau) plane -- number of unstable roots, the stable
  region, the critical-delay curves ``tau_{k,j}(g)`` and the spectral abscissa.

Both are computed with the exact analysis of :mod:`.switching` (every count exact); the
chart's spectral abscissa comes from the independent spectral method of
:mod:`.spectrum`, on a coarser grid.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np

from .._validation import check_array, check_choice, check_real
from ..errors import ParameterError
from ..limits import (DAMPING_RANGE, MAX_ABSCISSA_AXIS, MAX_CHART_AXIS, MAX_CHART_POINTS,
                      MAX_CRITICAL_DELAYS, MAX_DELAY, MAX_GAIN, MAX_REGION_MAP_POINTS)
from ..model import ACTUATORS, SENSORS, DelayedFeedback, VehicleModel
from ..parameters import VehicleParameters, c2_from_zeta2
from . import _exact as ex
from .characteristic import feedback_characteristic
from .switching import _counts, _engine, sign_list, sign_list_root_counts

__all__ = ["GainDelayChart", "DampingGainMap", "gain_delay_chart", "damping_gain_map", "PAPER_OPTIMA"]

#: The paper's reported optima (Section 4): label -> (g in N/m, tau in s). The random
#: optimum is printed as "g1 = -33,108.8"; it is g in N/m (see PAPER-NOTES / errata).
PAPER_OPTIMA = {
    "harmonic optimum": (18815.1534673518, 0.868044394480619),
    "random optimum": (-33108.79988701554, 0.992053286298810),
}


def _check_grid(name: str, values, *, nonnegative: bool = False, positive: bool = False,
                high: float | None = None, max_size: int = MAX_CHART_AXIS) -> np.ndarray:
    arr = np.atleast_1d(check_array(name, values, ndim=None)).astype(float)
    if arr.ndim != 1 or arr.size < 2:
        raise ParameterError(f"{name} is not allowed: must be a 1-D grid of at least 2 values")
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


# ---------------------------------------------------------------------- (g, tau)
@dataclass(frozen=True)
class GainDelayChart:
    """Stability in the (g, tau) plane.

    Attributes
    ----------
    g : ndarray, shape (ng,)
        Gains, N/m (N s/m for velocity sensors).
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
        ``(k, j)`` over a range of gains with the same number of crossings.
    abscissa_g, abscissa_tau, abscissa : ndarray or None
        Spectral abscissa (1/s) on a coarser grid, from the spectral method.
    points : list of dict
        Marked points ``{"label", "g", "tau", "stable", "unstable_roots"}``.
    parameters : VehicleParameters
    sensor, actuator : str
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
    parameters: VehicleParameters = field(repr=False)
    sensor: str = "wheel_displacement"
    actuator: str = "body_wheel"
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
        if grids:
            out["g"] = self.g.tolist()
            out["tau_s"] = self.tau.tolist()
            out["unstable_roots"] = self.unstable_roots.tolist()
            out["delay_margin_s"] = self.delay_margin.tolist()
            if self.abscissa is not None:
                out["abscissa_g"] = self.abscissa_g.tolist()
                out["abscissa_tau_s"] = self.abscissa_tau.tolist()
                out["spectral_abscissa"] = self.abscissa.tolist()
        return out

    def plot(self, **kwargs):
        """Draw with :func:`tdsuspension.plotting.plot_gain_delay_chart`."""
        from ..plotting import plot_gain_delay_chart

        return plot_gain_delay_chart(self, **kwargs)


def _curves(g: np.ndarray, eng, tau_max: float) -> list[dict]:
    base, axis0, omega, theta, direction, first = eng.crossing_arrays(g)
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


def gain_delay_chart(parameters: VehicleParameters = VehicleParameters(), *, g=None, tau=None,
                     sensor: str = "wheel_displacement", actuator: str = "body_wheel",
                     abscissa_resolution: tuple[int, int] | None = (48, 48),
                     abscissa_tau_max: float | None = None,
                     points=()) -> GainDelayChart:
    """The (g, tau) stability chart.

    Parameters
    ----------
    parameters : VehicleParameters
    g : array_like, shape (ng,), optional
        Gains, N/m, increasing (default 400 values in [-4e5, 4e5]).
    tau : array_like, shape (nt,), optional
        Delays, s, increasing, >= 0 (default 400 values in [0, 1]).
    sensor, actuator : str
        The feedback channel.
    abscissa_resolution : (int, int) or None
        Grid of the spectral abscissa (subsampled from `g` and `tau`); None skips it.
    abscissa_tau_max : float, optional
        Compute the spectral abscissa only for delays up to this value, s (its cost grows
        with the delay; default: the whole `tau` range).
    points : sequence of (label, g, tau)
        Points to mark (e.g. an optimiser's result).

    Returns
    -------
    GainDelayChart

    Examples
    --------
    >>> import numpy as np
    >>> chart = gain_delay_chart(g=np.linspace(-2e5, 2e5, 41), tau=np.linspace(0, 0.5, 26),
    ...                          abscissa_resolution=None)
    >>> chart.unstable_roots.shape
    (41, 26)
    """
    g = _check_grid("g", np.linspace(-4e5, 4e5, 400) if g is None else g, high=MAX_GAIN)
    tau = _check_grid("tau", np.linspace(0.0, 1.0, 400) if tau is None else tau, nonnegative=True,
                      high=MAX_DELAY)
    if g.size * tau.size > MAX_CHART_POINTS:
        raise ParameterError(f"a chart of {g.size} x {tau.size} points is not allowed: at most "
                             f"{MAX_CHART_POINTS:g} in all (see tdsuspension.limits)")
    check_choice("sensor", sensor, SENSORS)
    check_choice("actuator", actuator, ACTUATORS)
    start = time.perf_counter()
    eng = _engine(parameters, sensor, actuator)
    counts, marginal = _counts(parameters, g[:, None], tau[None, :], sensor, actuator)
    stable = (counts == 0) & ~marginal
    base, axis0, omega, theta, direction, first = eng.crossing_arrays(g)
    stable0 = (base == 0) & (axis0 == 0) & ~marginal[:, 0]
    has_crossing = np.isfinite(omega).any(axis=1)
    delay_indep = stable0 & ~has_crossing
    with np.errstate(invalid="ignore"):
        first_delay = np.where(np.isfinite(omega), (theta + 2 * np.pi * first) / omega, np.inf)
    margin = np.where(stable0, first_delay.min(axis=1), np.nan)
    curves = _curves(g, eng, float(tau[-1]))
    seconds = time.perf_counter() - start

    ag = at = ab = None
    if abscissa_resolution is not None:
        from .spectrum import spectral_abscissa_grid

        ng, nt = (check_real("abscissa_resolution", n, integer=True, low=2, high=MAX_ABSCISSA_AXIS)
                  for n in abscissa_resolution)
        ag = np.linspace(g[0], g[-1], ng)
        top = tau[-1] if abscissa_tau_max is None else min(
            tau[-1], check_real("abscissa_tau_max", abscissa_tau_max, low=float(tau[0])))
        at = np.linspace(tau[0], top, nt)
        model = VehicleModel(parameters=parameters,
                             feedback=DelayedFeedback(sensor=sensor, actuator=actuator))
        ab = spectral_abscissa_grid(model, ag, at)

    marked = []
    for item in points:
        label, pg, pt = item
        pg = check_real("point g", pg)
        pt = check_real("point tau", pt, nonnegative=True)
        n, marg = _counts(parameters, [pg], [pt], sensor, actuator)
        marked.append({"label": str(label), "g": pg, "tau_s": pt,
                       "stable": bool(n[0] == 0 and not marg[0]), "unstable_roots": int(n[0])})
    return GainDelayChart(g=g, tau=tau, unstable_roots=counts, stable=stable,
                          stable_at_zero_delay=stable0, delay_independent=delay_indep,
                          delay_margin=margin, curves=curves, abscissa_g=ag, abscissa_tau=at,
                          abscissa=ab, points=marked, parameters=parameters, sensor=sensor,
                          actuator=actuator, seconds=seconds)


# ---------------------------------------------------------------------- (g1, zeta2)
@dataclass(frozen=True)
class DampingGainMap:
    """The paper's Figure 3: regions of the (g1, zeta2) plane (Table 2).

    Attributes
    ----------
    g1 : ndarray, shape (ng,)
        Dimensionless gain ``g / k1``.
    zeta2 : ndarray, shape (nz,)
        Dimensionless suspension damping ``c2 / sqrt(m_p k2)``.
    region : ndarray of int, shape (nz, ng)
        Index into `regions` for each grid point.
    regions : list of dict
        ``{"id", "sign_list", "real_roots_of_F", "stable_at_zero_delay",
        "delay_independent", "points", "area_fraction", "g1_range", "zeta2_range"}``,
        ordered by first appearance.
    real_roots : ndarray of int, shape (nz, ng)
        Distinct real roots of F (``l - 2 v`` of the sign list).
    stable_at_zero_delay : ndarray of bool, shape (nz, ng)
    delay_independent : ndarray of bool, shape (nz, ng)
    points : list of dict
        Marked points ``{"label", "g1", "zeta2", "region", "delay_independent"}``.
    parameters : VehicleParameters
    sensor, actuator : str
    seconds : float
    """

    g1: np.ndarray
    zeta2: np.ndarray
    region: np.ndarray = field(repr=False)
    regions: list = field(repr=False)
    real_roots: np.ndarray = field(repr=False)
    stable_at_zero_delay: np.ndarray = field(repr=False)
    delay_independent: np.ndarray = field(repr=False)
    points: list
    parameters: VehicleParameters = field(repr=False)
    sensor: str = "wheel_displacement"
    actuator: str = "body_wheel"
    seconds: float = 0.0

    @property
    def delay_independent_fraction(self) -> float:
        return float(np.mean(self.delay_independent))

    def to_dict(self, *, grids: bool = False) -> dict[str, object]:
        out = {
            "plane": "g1-zeta2",
            "sensor": self.sensor,
            "actuator": self.actuator,
            "g1_range": [float(self.g1[0]), float(self.g1[-1])],
            "zeta2_range": [float(self.zeta2[0]), float(self.zeta2[-1])],
            "resolution": [int(self.g1.size), int(self.zeta2.size)],
            "delay_independent_fraction": self.delay_independent_fraction,
            "regions": self.regions,
            "points": self.points,
            "seconds": self.seconds,
        }
        if grids:
            out["g1"] = self.g1.tolist()
            out["zeta2"] = self.zeta2.tolist()
            out["region"] = self.region.tolist()
        return out

    def plot(self, **kwargs):
        """Draw with :func:`tdsuspension.plotting.plot_damping_gain_map`."""
        from ..plotting import plot_damping_gain_map

        return plot_damping_gain_map(self, **kwargs)


def _point_signature(a_poly, b_poly, p, q1, gain) -> tuple:
    """(sign list of F, distinct real roots, stable at tau = 0) at one gain (exact)."""
    r = Fraction(ex.exact(gain))
    num, den = r.numerator, r.denominator
    f = ex.sub(ex.scale(a_poly, den * den), ex.scale(b_poly, num * num))
    signs = sign_list(f, method="bezout")
    real = sign_list_root_counts(signs)["distinct_real"]
    rhp, axis = ex.rhp_root_count(ex.add(ex.scale(p, den), ex.scale(q1, num)))
    return signs, real, rhp == 0 and axis == 0


def damping_gain_map(parameters: VehicleParameters = VehicleParameters(), *, g1=None,
                     zeta2=None, sensor: str = "wheel_displacement",
                     actuator: str = "body_wheel", points=()) -> DampingGainMap:
    """The (g1, zeta2) map of the paper's Figure 3 / Table 2, exactly.

    At every grid point the suspension damping is ``c2 = zeta2 sqrt(m_p k2)`` and the gain
    ``g = g1 k1`` (``g1 k1 T`` for a velocity sensor); the sign list of F (Yang's
    discriminant sequence, by the Bezout form of Maple's ``DISCR``) and its number of
    real roots are computed in exact arithmetic, and the zero-delay stability by the exact
    Routh-Hurwitz count. F depends on g only through g^2, so each row is computed for
    ``|g1|`` once.

    Parameters
    ----------
    parameters : VehicleParameters
        The vehicle; its c2 is replaced along the zeta2 axis.
    g1 : array_like, shape (ng,), optional
        Dimensionless gains, increasing (default 61 values in [-30, 30]).
    zeta2 : array_like, shape (nz,), optional
        Dimensionless suspension dampings, increasing, > 0 (default 41 values in
        [0.05, 3]).
    sensor, actuator : str
        The feedback channel.
    points : sequence of (label, g1, zeta2)
        Points to mark.

    Returns
    -------
    DampingGainMap

    Notes
    -----
    The paper's Table 2 prints the same sign list for its regions I and II; the regions
    here are whatever the exact sign lists are, labelled in order of appearance.
    """
    g1 = _check_grid("g1", np.linspace(-30.0, 30.0, 61) if g1 is None else g1,
                     high=MAX_GAIN / parameters.k1)
    zeta2 = _check_grid("zeta2", np.linspace(0.05, 3.0, 41) if zeta2 is None else zeta2,
                        positive=True, high=DAMPING_RANGE[1] / math.sqrt(parameters.m_p * parameters.k2))
    if g1.size * zeta2.size > MAX_REGION_MAP_POINTS:
        raise ParameterError(f"a map of {g1.size} x {zeta2.size} points is not allowed: at most "
                             f"{MAX_REGION_MAP_POINTS:g} in all (each point is an exact sign list; "
                             "see tdsuspension.limits)")
    check_choice("sensor", sensor, SENSORS)
    check_choice("actuator", actuator, ACTUATORS)
    start = time.perf_counter()
    velocity = not any(SENSORS[sensor][0])
    time_scale = math.sqrt(parameters.m_p / parameters.k1)
    scale = parameters.k1 * (time_scale if velocity else 1.0)
    signatures: dict[tuple, int] = {}
    region = np.zeros((zeta2.size, g1.size), dtype=np.int64)
    real = np.zeros_like(region)
    stable0 = np.zeros(region.shape, dtype=bool)
    first_seen: list[tuple] = []

    def rows_for(z2):
        params = dataclasses.replace(parameters, c2=c2_from_zeta2(parameters, float(z2)))
        fc = feedback_characteristic(params, sensor=sensor, actuator=actuator)
        den = math.lcm(*(Fraction(c).denominator for c in fc.p + fc.q_per_gain))
        p = tuple(int(Fraction(c) * den) for c in fc.p)
        q1 = tuple(int(Fraction(c) * den) for c in fc.q_per_gain)
        return p, q1, ex.abs_squared_on_axis(p), ex.abs_squared_on_axis(q1)

    for i, z2 in enumerate(zeta2):
        p, q1, a_poly, b_poly = rows_for(z2)
        f_cache: dict[float, tuple] = {}
        for j, x in enumerate(g1):
            gain = float(x) * scale
            key = abs(gain)
            if key not in f_cache:
                r = Fraction(ex.exact(key))
                f = ex.sub(ex.scale(a_poly, r.denominator ** 2), ex.scale(b_poly, r.numerator ** 2))
                signs = sign_list(f, method="bezout")
                f_cache[key] = (signs, sign_list_root_counts(signs)["distinct_real"])
            signs, nreal = f_cache[key]
            r = Fraction(ex.exact(gain))
            rhp, axis = ex.rhp_root_count(ex.add(ex.scale(p, r.denominator), ex.scale(q1, r.numerator)))
            st = rhp == 0 and axis == 0
            sig = (signs, nreal, st)
            if sig not in signatures:
                signatures[sig] = len(signatures)
                first_seen.append(sig)
            region[i, j] = signatures[sig]
            real[i, j] = nreal
            stable0[i, j] = st
    delay_indep = stable0 & (real == 0)
    regions = []
    total = region.size
    for idx, (signs, nreal, st) in enumerate(first_seen):
        mask = region == idx
        zi, gj = np.nonzero(mask)
        regions.append({
            "id": idx + 1,
            "sign_list": list(signs),
            "real_roots_of_F": int(nreal),
            "stable_at_zero_delay": bool(st),
            "delay_independent": bool(st and nreal == 0),
            "points": int(mask.sum()),
            "area_fraction": float(mask.sum() / total),
            "g1_range": [float(g1[gj.min()]), float(g1[gj.max()])],
            "zeta2_range": [float(zeta2[zi.min()]), float(zeta2[zi.max()])],
        })
    marked = []
    for label, pg1, pz2 in points:
        pg1 = check_real("point g1", pg1)
        pz2 = check_real("point zeta2", pz2, positive=True)
        p, q1, a_poly, b_poly = rows_for(pz2)
        signs, nreal, st = _point_signature(a_poly, b_poly, p, q1, pg1 * scale)
        sig = (signs, nreal, st)
        marked.append({"label": str(label), "g1": pg1, "zeta2": pz2,
                       "region": signatures[sig] + 1 if sig in signatures else None,
                       "sign_list": list(signs), "real_roots_of_F": int(nreal),
                       "stable_at_zero_delay": bool(st),
                       "delay_independent": bool(st and nreal == 0)})
    return DampingGainMap(g1=g1, zeta2=zeta2, region=region, regions=regions, real_roots=real,
                          stable_at_zero_delay=stable0, delay_independent=delay_indep,
                          points=marked, parameters=parameters, sensor=sensor,
                          actuator=actuator, seconds=time.perf_counter() - start)
