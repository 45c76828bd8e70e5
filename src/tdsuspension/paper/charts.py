"""Parameter-plane stability charts.

- :func:`damping_gain_map`: the paper's Figure 3 -- the (g1, zeta2) plane split into
  regions by the sign list of F and its number of real roots (the paper's Table 2),
  with the delay-independent region (stable at tau = 0 and F without real roots) marked;
  and, by an independent exact method, the boundaries of its classes on fine rows
  (:class:`ClassBoundaries`).
- :func:`gain_delay_chart`: the (g, tau) plane of the paper's model with one of its
  feedback channels -- the generic chart of :mod:`tdsuspension.stability.charts` (any
  one-channel or equal-delay loop) on the seat-quarter-car plant.

The map is computed with the exact analysis of :mod:`tdsuspension.stability.switching`
(every count exact).
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from typing import ClassVar
from fractions import Fraction

import numpy as np

from .._validation import check_choice, check_instance, check_real
from ..errors import ParameterError
from ..limits import DAMPING_RANGE, MAX_CHART_AXIS, MAX_GAIN, MAX_REGION_MAP_POINTS
from ..models.paper import ACTUATORS, SENSORS
from .vehicle import DelayedFeedback, VehicleModel
from .parameters import VehicleParameters, c2_from_zeta2
from ..scenarios import PAPER_HARMONIC_OPTIMUM, PAPER_RANDOM_OPTIMUM
from ..stability import _exact as ex
from ..stability.characteristic import feedback_characteristic
from ..stability.charts import GainDelayChart, _check_grid, _check_points
from ..stability.switching import sign_list, sign_list_root_counts

__all__ = ["GainDelayChart", "DampingGainMap", "ClassBoundaries", "MAP_CLASSES", "map_class",
           "gain_delay_chart", "damping_gain_map", "class_boundaries", "PAPER_OPTIMA"]

#: The paper's reported optima (Section 4): label -> (g in N/m, tau in s), the numbers of
#: :mod:`tdsuspension.scenarios` (the simulator's defaults on the paper's roads). The random
#: optimum is printed as "g1 = -33,108.8"; it is g in N/m (see PAPER-NOTES / errata).
PAPER_OPTIMA = {
    "harmonic optimum": PAPER_HARMONIC_OPTIMUM,
    "random optimum": PAPER_RANDOM_OPTIMUM,
}


def gain_delay_chart(parameters: VehicleParameters = VehicleParameters(), *, g=None, tau=None,
                     sensor: str = "wheel_displacement", actuator: str = "body_wheel",
                     abscissa_resolution: tuple[int, int] | None = (48, 48),
                     abscissa_tau_max: float | None = None,
                     points=()) -> GainDelayChart:
    """The (g, tau) stability chart of the paper's model with one of its feedback channels.

    The generic chart of :func:`tdsuspension.stability.charts.gain_delay_chart` on the
    seat-quarter-car plant, labelled by the paper's sensor and actuator names.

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
    from ..stability.charts import gain_delay_chart as generic_chart

    check_instance("parameters", parameters, VehicleParameters)
    check_choice("sensor", sensor, SENSORS)
    check_choice("actuator", actuator, ACTUATORS)
    model = VehicleModel(parameters=parameters, feedback=DelayedFeedback(sensor=sensor, actuator=actuator))
    chart = generic_chart(model, g=g, tau=tau, abscissa_resolution=abscissa_resolution,
                          abscissa_tau_max=abscissa_tau_max, points=points)
    return dataclasses.replace(chart, sensor=sensor, actuator=actuator, model=None, channels=())


# ---------------------------------------------------------------------- (g1, zeta2)
#: Classes of the (g1, zeta2) plane, as Theorem 1 needs them (the colours of Figure 3).
MAP_CLASSES = (
    "delay-independent stable (F has no real root)",
    "stable at tau = 0, 4 real roots of F",
    "stable at tau = 0, 8 real roots of F",
    "stable at tau = 0, other",
    "unstable at tau = 0",
)


def map_class(real_roots: int, stable_at_zero_delay: bool) -> int:
    """Index into :data:`MAP_CLASSES` of a point with these properties."""
    real_roots = check_real("real_roots", real_roots, integer=True, nonnegative=True)
    if not isinstance(stable_at_zero_delay, (bool, np.bool_)):
        raise ParameterError(f"stable_at_zero_delay = {stable_at_zero_delay!r} is not allowed: must be "
                             "True or False", parameter="stable_at_zero_delay", value=stable_at_zero_delay)
    if not stable_at_zero_delay:
        return 4
    return {0: 0, 4: 1, 8: 2}.get(int(real_roots), 3)


@dataclass(frozen=True)
class ClassBoundaries:
    """Exact boundaries of the classes of the (g1, zeta2) plane, row by row.

    Along a row (fixed zeta2) the class of a gain can change only where

    * the number of real roots of F changes: ``F = |P(iw)|^2 - g^2 |Q(iw)/g|^2 = 0`` has
      the real roots where the ratio ``R(w) = |P(iw)|^2 / |Q(iw)/g|^2`` takes the value
      g^2, so the count changes only at the values of R at its stationary points (and at
      its limits at w = 0 and w -> oo when these are finite);
    * the delay-free loop P + Q gains or loses a root on the imaginary axis: at s = 0
      (g = -P(0)/(Q(0)/g)), at s = i w where ``P(iw) conj(Q(iw)/g)`` is real
      (g = -P(iw)/(Q(iw)/g)), or at infinity (when deg Q = deg P).

    These breakpoints are found from exact polynomials (real roots isolated by Sturm
    bisection to 1e-12 relative); the class of each interval between breakpoints is
    then computed exactly (Sturm count of F, Routh-Hurwitz count of P + Q) at a rational
    gain inside it. The result is the map at any g1 resolution, with boundaries that are
    exact to the isolation tolerance -- an independent check of the grid of sign lists.

    Attributes
    ----------
    zeta2 : ndarray, shape (nz,)
        The rows.
    breakpoints : list of ndarray
        Per row, the increasing g1 values strictly inside the g1 range where the class
        may change.
    classes : list of ndarray of int
        Per row, the class (index into :data:`MAP_CLASSES`) of each of the
        ``len(breakpoints[i]) + 1`` intervals.
    g1_range : (float, float)
    """

    zeta2: np.ndarray
    breakpoints: list = field(repr=False)
    classes: list = field(repr=False)
    g1_range: tuple

    def classify(self, g1) -> np.ndarray:
        """Class of every (zeta2 row, g1) pair, shape ``(nz, len(g1))``."""
        g1 = np.asarray(g1, dtype=float)
        return np.array([c[np.searchsorted(b, g1, side="right")]
                         for b, c in zip(self.breakpoints, self.classes)], dtype=np.int64)

    def delay_independent_interval(self) -> np.ndarray:
        """Per row, the ``[g1_low, g1_high]`` of the delay-independent interval that
        contains g1 = 0, NaN where g1 = 0 is not delay-independent; shape (nz, 2)."""
        out = np.full((self.zeta2.size, 2), np.nan)
        for i, (b, c) in enumerate(zip(self.breakpoints, self.classes)):
            k = int(np.searchsorted(b, 0.0, side="right"))
            if c[k] == 0:
                out[i] = [b[k - 1] if k > 0 else self.g1_range[0],
                          b[k] if k < b.size else self.g1_range[1]]
        return out


def _positive_roots(poly) -> list[Fraction]:
    """Midpoints of the isolating intervals of the positive real roots of an exact polynomial."""
    if ex.degree(ex.trim(poly)) < 1:
        return []
    out = []
    for lo, hi in ex.isolate_real_roots(poly):
        mid = (lo + hi) / 2
        if mid > 0:
            out.append(mid)
    return out


def _row_polynomials(parameters: VehicleParameters, zeta2: float, sensor: str, actuator: str) -> tuple:
    """Integer P, Q/g, |P(iw)|^2 and |Q(iw)/g|^2 of the vehicle with ``c2`` set by `zeta2`."""
    params = dataclasses.replace(parameters, c2=c2_from_zeta2(parameters, float(zeta2)))
    fc = feedback_characteristic(params, sensor=sensor, actuator=actuator)
    den = math.lcm(*(Fraction(c).denominator for c in fc.p + fc.q_per_gain))
    p = tuple(int(Fraction(c) * den) for c in fc.p)
    q1 = tuple(int(Fraction(c) * den) for c in fc.q_per_gain)
    return p, q1, ex.abs_squared_on_axis(p), ex.abs_squared_on_axis(q1)


def _gain_scale(parameters: VehicleParameters, sensor: str) -> float:
    """g = g1 * scale: k1, or k1 sqrt(m_p / k1) for a velocity sensor."""
    velocity = not any(SENSORS[sensor][0])
    return parameters.k1 * (math.sqrt(parameters.m_p / parameters.k1) if velocity else 1.0)


def class_boundaries(parameters: VehicleParameters = VehicleParameters(), *, zeta2,
                     g1_range=(-30.0, 30.0), sensor: str = "wheel_displacement",
                     actuator: str = "body_wheel") -> ClassBoundaries:
    """Exact class boundaries of the (g1, zeta2) plane on the given zeta2 rows.

    Parameters
    ----------
    parameters : VehicleParameters
        The vehicle; its c2 is replaced by ``zeta2 sqrt(m_p k2)`` on each row.
    zeta2 : array_like, shape (nz,)
        The rows, increasing, > 0.
    g1_range : (float, float)
        The gain range, ``g1_low < g1_high``.
    sensor, actuator : str
        The feedback channel.

    Returns
    -------
    ClassBoundaries

    Examples
    --------
    >>> b = class_boundaries(zeta2=[VehicleParameters().nondimensional().zeta2])
    >>> [round(float(x), 4) for x in b.delay_independent_interval()[0]]
    [-12.7882, 12.7882]
    """
    check_instance("parameters", parameters, VehicleParameters)
    high = MAX_GAIN / parameters.k1
    rows = _check_grid("zeta2", zeta2, positive=True, max_size=MAX_CHART_AXIS, min_size=1,
                       high=DAMPING_RANGE[1] / math.sqrt(parameters.m_p * parameters.k2))
    if isinstance(g1_range, (str, bytes)) or not isinstance(g1_range, (list, tuple, np.ndarray)) \
            or len(g1_range) != 2:
        raise ParameterError(f"g1_range = {g1_range!r} is not allowed: must be a pair (low, high)",
                             parameter="g1_range", value=g1_range)
    lo, hi = (check_real("g1_range[0]", g1_range[0]), check_real("g1_range[1]", g1_range[1]))
    if not lo < hi or max(abs(lo), abs(hi)) > high:
        raise ParameterError(f"g1_range = ({lo!r}, {hi!r}) is not allowed: must be increasing "
                             f"within [-{high:g}, {high:g}]")
    check_choice("sensor", sensor, SENSORS)
    check_choice("actuator", actuator, ACTUATORS)
    return _boundaries_on(parameters, rows, (lo, hi), sensor, actuator)


def _boundaries_on(parameters, rows, g1_range, sensor, actuator) -> ClassBoundaries:
    scale = _gain_scale(parameters, sensor)
    found = [_row_boundaries(*_row_polynomials(parameters, z2, sensor, actuator), scale, g1_range)
             for z2 in rows]
    return ClassBoundaries(zeta2=np.asarray(rows, dtype=float), breakpoints=[b for b, _ in found],
                           classes=[c for _, c in found], g1_range=g1_range)


def _row_boundaries(p, q1, a_poly, b_poly, scale: float, g1_range: tuple) -> tuple[np.ndarray, np.ndarray]:
    """Breakpoints and interval classes of one row of the (g1, zeta2) map (see ClassBoundaries)."""
    a2 = ex.even_part_in_square(a_poly)     # |P(iw)|^2 = a2(w^2)
    b2 = ex.even_part_in_square(b_poly)     # |Q1(iw)|^2 = b2(w^2)
    levels = []                             # values of g^2 where the real-root count may change
    stationary = ex.sub(ex.mul(ex.derivative(a2), b2), ex.mul(a2, ex.derivative(b2)))
    for x in _positive_roots(stationary):
        bx = ex.evaluate(b2, x)
        if bx > 0:
            levels.append(float(Fraction(ex.evaluate(a2, x)) / bx))
    if b2 and b2[0] != 0:
        levels.append(float(Fraction(a2[0]) / b2[0]))
    if ex.degree(a2) == ex.degree(b2):
        levels.append(float(Fraction(a2[-1]) / b2[-1]))
    gains = [s * math.sqrt(v) for v in levels if v >= 0 for s in (-1.0, 1.0)]
    # the delay-free loop P + g Q1: a root crosses the imaginary axis
    rp, ip = ex.on_axis(p)
    rq, iq = ex.on_axis(q1)
    cross = ex.sub(ex.mul(ip, rq), ex.mul(rp, iq))     # Im(P conj Q1), odd in w
    if ex.trim(cross):
        odd = ex.trim(list(cross[1::2]))                # cross(w) = w * odd(w^2)
        pf = np.array([float(c) for c in p[::-1]])
        qf = np.array([float(c) for c in q1[::-1]])
        for x in _positive_roots(odd):
            s = 1j * math.sqrt(float(x))
            qs = np.polyval(qf, s)
            if abs(qs) > 0:
                gains.append(float(np.real(-np.polyval(pf, s) / qs)))
    if q1 and q1[0] != 0:
        gains.append(float(-Fraction(p[0]) / q1[0]))
    if ex.degree(q1) == ex.degree(p):
        gains.append(float(-Fraction(p[-1]) / q1[-1]))
    lo, hi = g1_range
    breaks = np.unique([g / scale for g in gains if lo < g / scale < hi])
    edges = np.concatenate([[lo], breaks, [hi]])
    classes = []
    for a, b in zip(edges[:-1], edges[1:]):
        gain = Fraction(ex.exact(0.5 * (a + b) * scale))
        num, den = gain.numerator, gain.denominator
        f = ex.sub(ex.scale(a_poly, den * den), ex.scale(b_poly, num * num))
        rhp, axis = ex.rhp_root_count(ex.add(ex.scale(p, den), ex.scale(q1, num)))
        classes.append(map_class(ex.count_real_roots(f), rhp == 0 and axis == 0))
    return breaks, np.array(classes, dtype=np.int64)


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
    boundaries : ClassBoundaries or None
        The exact class boundaries on finer zeta2 rows (what the figure draws).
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
    boundaries: ClassBoundaries | None = field(default=None, repr=False)

    #: The names of the classes of :attr:`grid_class` (read by the plot, which does not
    #: import this module).
    class_names: ClassVar[tuple[str, ...]] = MAP_CLASSES

    @property
    def delay_independent_fraction(self) -> float:
        return float(np.mean(self.delay_independent))

    @property
    def grid_class(self) -> np.ndarray:
        """Class (index into :data:`MAP_CLASSES`) of every grid point, from its sign list."""
        codes = np.array([map_class(r["real_roots_of_F"], r["stable_at_zero_delay"])
                          for r in self.regions] or [0], dtype=np.int64)
        return codes[self.region]

    def cross_check(self) -> dict[str, int]:
        """The grid's classes (from sign lists) against the exact class boundaries.

        The boundaries are computed afresh on the grid's own zeta2 rows (an independent
        method: stationary values of |P|^2 / |Q/g|^2 and imaginary-axis crossings, not
        discriminant sequences) and evaluated at the grid's g1 values.

        Returns
        -------
        dict
            ``{"points", "agree"}``.
        """
        b = _boundaries_on(self.parameters, self.zeta2, (float(self.g1[0]), float(self.g1[-1])),
                           self.sensor, self.actuator)
        return {"points": int(self.region.size),
                "agree": int(np.sum(b.classify(self.g1) == self.grid_class))}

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
            if self.boundaries is not None:
                b = self.boundaries
                out["class_boundaries"] = {
                    "classes": list(MAP_CLASSES),
                    "zeta2": b.zeta2.tolist(),
                    "breakpoints_g1": [x.tolist() for x in b.breakpoints],
                    "interval_classes": [c.tolist() for c in b.classes],
                    "delay_independent_g1": [[None if np.isnan(v) else float(v) for v in row]
                                             for row in b.delay_independent_interval()],
                }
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
                     actuator: str = "body_wheel", points=(),
                     boundary_rows: int = 201) -> DampingGainMap:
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
    boundary_rows : int
        Number of evenly spaced zeta2 rows (over the zeta2 range) on which the exact class
        boundaries are computed (:class:`ClassBoundaries`, about 5 ms a row); 0 for none.

    Returns
    -------
    DampingGainMap

    Notes
    -----
    The paper's Table 2 prints the same sign list for its regions I and II; the regions
    here are whatever the exact sign lists are, labelled in order of appearance.
    """
    check_instance("parameters", parameters, VehicleParameters)
    points = _check_points(points, "g1, zeta2")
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
    if (isinstance(boundary_rows, bool) or not isinstance(boundary_rows, (int, np.integer))
            or boundary_rows == 1 or not 0 <= boundary_rows <= MAX_CHART_AXIS):
        raise ParameterError(f"boundary_rows = {boundary_rows!r} is not allowed: must be 0 or an "
                             f"integer in [2, {MAX_CHART_AXIS}]")
    start = time.perf_counter()
    scale = _gain_scale(parameters, sensor)
    signatures: dict[tuple, int] = {}
    region = np.zeros((zeta2.size, g1.size), dtype=np.int64)
    real = np.zeros_like(region)
    stable0 = np.zeros(region.shape, dtype=bool)
    first_seen: list[tuple] = []

    def rows_for(z2):
        return _row_polynomials(parameters, z2, sensor, actuator)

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
    boundaries = None
    if boundary_rows:
        boundaries = _boundaries_on(parameters, np.linspace(zeta2[0], zeta2[-1], int(boundary_rows)),
                                    (float(g1[0]), float(g1[-1])), sensor, actuator)
    return DampingGainMap(g1=g1, zeta2=zeta2, region=region, regions=regions, real_roots=real,
                          stable_at_zero_delay=stable0, delay_independent=delay_indep,
                          points=marked, parameters=parameters, sensor=sensor,
                          actuator=actuator, seconds=time.perf_counter() - start,
                          boundaries=boundaries)
