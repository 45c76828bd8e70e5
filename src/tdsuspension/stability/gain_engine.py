"""The exact one-delay stability test for whole swarms of gains and delays.

``P(s) + g Q1(s) e^{-s tau}`` of one delayed channel, for arrays of (g, tau) at once: root
counts in exact rational arithmetic per gain (cached, and above 200 gains looked up in
exact breakpoint tables), floating point only to locate the crossing frequencies already
counted, then the critical-delay theory of :mod:`.switching` applied to every delay
(:func:`engine_counts`). The engine of the stability screen, of the (g, tau) charts and of
the optimiser's feasibility test (:func:`stable_mask` for the paper's model).
"""

from __future__ import annotations

import math
from collections import OrderedDict
from fractions import Fraction

import numpy as np

from .._validation import check_array, check_choice, check_delay, check_gain, check_instance
from ..errors import ParameterError
from ..models.paper import PAPER_ACTUATORS, PAPER_SENSORS
from ..models.paper import SeatQuarterCarParameters
from . import _exact as ex
from .characteristic import feedback_characteristic
from .switching import _directions, _positive_roots_exact

__all__ = ["characteristic_engine", "engine_counts", "unstable_root_count", "stable_mask"]


class _Breakpoints:
    """An exact integer-valued function of x that is constant between the real roots of R.

    The real roots of the integer polynomial R are isolated exactly (Sturm bisection) and
    refined to relative width 1e-12; the function is evaluated exactly once at a rational point of
    every gap. :meth:`lookup` answers for float x by comparison with the (slightly
    widened) isolating intervals; values inside an interval are left to the caller.
    """

    def __init__(self, r_poly: tuple, count_at, *, positive_only: bool):
        intervals = ex.isolate_real_roots(r_poly, rel=1e-12)
        if positive_only:
            intervals = [(max(lo, Fraction(0)), hi) for lo, hi in intervals if hi > 0]
        samples = []
        left = Fraction(0) if positive_only else None
        for lo, hi in intervals:
            if left is None:
                samples.append(lo - 1 - abs(lo))
            elif lo > left:
                samples.append((left + lo) / 2)
            else:
                samples.append(None)  # no gap (an interval touching 0)
            left = hi
        samples.append((left if left is not None else Fraction(0)) * 2 + 1)
        self.counts = np.array([-1 if s is None else count_at(s) for s in samples], dtype=np.int64)
        widen = 1e-9
        self.lo = np.array([float(a) - widen * abs(float(a)) for a, _ in intervals])
        self.hi = np.array([float(b) + widen * abs(float(b)) for _, b in intervals])

    def lookup(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(counts, ok); ok is False where x is inside a widened isolating interval."""
        region = np.searchsorted(self.hi, x, side="left")     # intervals entirely left of x
        inside = np.zeros(x.shape, dtype=bool)
        if self.lo.size:
            nxt = np.minimum(region, self.lo.size - 1)
            inside = (region < self.lo.size) & (x >= self.lo[nxt])
        counts = self.counts[region]
        return counts, ~inside & (counts >= 0)


#: The breakpoint tables' symbolic discriminant takes 0.4 s at degree 8 in z = w^2 (a
#: half car), minutes at degree 14 (a full car): above this degree every gain is counted
#: exactly on its own (Sturm), which stays exact.
_TABLE_MAX_DEGREE = 8


class _GainEngine:
    """Exact per-gain counts and floating crossing data of ``P(s) + g Q1(s) e^{-s tau}``.

    Built from the exact coefficients (ascending powers of s) of one channel of any
    vehicle: the paper's (:func:`_engine`) or a plant's (:func:`characteristic_engine`).
    """

    def __init__(self, p: tuple, q_per_gain: tuple):
        den = math.lcm(*(Fraction(c).denominator for c in tuple(p) + tuple(q_per_gain)))
        self.p = tuple(int(Fraction(c) * den) for c in p)
        self.q1 = tuple(int(Fraction(c) * den) for c in q_per_gain)
        common = ex.gcd(self.p, self.q1) if self.q1 else self.p
        if ex.degree(common) >= 1:
            pr, qr = ex.divmod_exact(self.p, common)[0], ex.divmod_exact(self.q1, common)[0]
            d2 = math.lcm(*(Fraction(c).denominator for c in pr + qr))
            pr = tuple(int(Fraction(c) * d2) for c in pr)
            qr = tuple(int(Fraction(c) * d2) for c in qr)
            self.fixed_rhp, self.fixed_axis = ex.rhp_root_count(common)
        else:
            pr, qr, self.fixed_rhp, self.fixed_axis = self.p, self.q1, 0, 0
        self.pr, self.qr = pr, qr
        self.a_poly = ex.even_part_in_square(ex.abs_squared_on_axis(pr))
        self.b_poly = ex.even_part_in_square(ex.abs_squared_on_axis(qr))
        self.rhp_passive = ex.rhp_root_count(self.p)
        # floating data for locating roots: z = z_ref * zeta
        a0, an = abs(self.a_poly[0]), abs(self.a_poly[-1])
        deg = len(self.a_poly) - 1
        self.z_ref = float(Fraction(a0, an)) ** (1.0 / deg) if a0 and deg > 0 else 1.0
        zr = Fraction(self.z_ref)
        af = [float(c * zr**k) for k, c in enumerate(self.a_poly)]
        bf = ([float(c * zr**k) for k, c in enumerate(self.b_poly)]
              + [0.0] * (len(self.a_poly) - len(self.b_poly)))
        norm = max(abs(x) for x in af)
        self.a_float = np.array(af) / norm
        self.b_float = np.array(bf) / norm
        self.p_desc = np.array([float(c) for c in reversed(pr)])
        self.q_desc = np.array([float(c) for c in reversed(qr)] or [0.0])
        self._cache: OrderedDict = OrderedDict()
        self._tables = None          # built after enough evaluations (see batch_counts)
        self._evaluations = 0

    def exact_counts(self, g: float) -> tuple[int, int, int, int]:
        """(RHP roots at tau=0, axis roots at tau=0, distinct positive roots of G, squarefree)."""
        hit = self._cache.get(g)
        if hit is not None:
            return hit
        if g == 0.0:
            rhp, axis = self.rhp_passive
            out = (rhp, axis, 0, 1)
        else:
            r = Fraction(ex.exact(g))
            a, b = r.numerator, r.denominator
            rhp, axis = ex.rhp_root_count(ex.add(ex.scale(self.p, b), ex.scale(self.q1, a)))
            gpoly = ex.sub(ex.scale(self.a_poly, b * b), ex.scale(self.b_poly, a * a))
            seq = ex.sturm_sequence(gpoly)
            m = ex.count_positive_roots(gpoly, seq=seq)
            out = (rhp, axis, m, int(ex.degree(seq[-1]) < 1))
        self._cache[g] = out
        if len(self._cache) > 200_000:
            self._cache.popitem(last=False)
        return out

    def _build_tables(self) -> None:
        """Exact breakpoints in gamma = g^2 (positive roots of G) and in g (count of P + gQ).

        The number of positive roots of ``G(z; gamma) = A(z) - gamma B(z)`` changes only
        where G has a multiple root (its discriminant in z vanishes) or a root at z = 0;
        the right-half-plane count of ``P + g Q1`` changes only where it has a root on the
        imaginary axis (the resultant in w of its real and imaginary parts on the axis
        vanishes). Between those exactly isolated values the counts are constant.
        """
        import sympy as sp

        self._tables = False
        if not self.q1 or ex.degree(self.b_poly) < 0 or ex.degree(self.a_poly) > _TABLE_MAX_DEGREE:
            return
        z, gam, w, g = sp.symbols("z gamma w g")
        a = sum(sp.Integer(c) * z**k for k, c in enumerate(self.a_poly))
        b = sum(sp.Integer(c) * z**k for k, c in enumerate(self.b_poly))
        disc = sp.Poly(sp.discriminant(sp.Poly(a - gam * b, z)), gam)
        zero = sp.Poly(self.a_poly[0] - gam * (self.b_poly[0] if self.b_poly else 0), gam)
        r_gamma = disc * zero if zero.degree() >= 1 else disc
        pr, pi = ex.on_axis(self.p)
        qr, qi = ex.on_axis(self.q1)
        poly = lambda c: sum(sp.Integer(x) * w**k for k, x in enumerate(c))  # noqa: E731
        r_gain = sp.Poly(sp.resultant(poly(pr) + g * poly(qr), poly(pi) + g * poly(qi), w), g)
        if r_gamma.is_zero or r_gain.is_zero or r_gamma.degree() < 0:
            return

        def to_tuple(pl):
            return tuple(int(c) for c in reversed(pl.all_coeffs()))

        def positive_roots_at(x: Fraction) -> int:
            gpoly = ex.sub(ex.scale(self.a_poly, x.denominator), ex.scale(self.b_poly, x.numerator))
            return ex.count_positive_roots(gpoly)

        def rhp_at(x: Fraction) -> int:
            rhp, axis = ex.rhp_root_count(ex.add(ex.scale(self.p, x.denominator),
                                                 ex.scale(self.q1, x.numerator)))
            return rhp if axis == 0 else -1

        self._gamma_table = _Breakpoints(to_tuple(r_gamma), positive_roots_at, positive_only=True)
        self._gain_table = _Breakpoints(to_tuple(r_gain), rhp_at, positive_only=False)
        self._tables = True

    def batch_counts(self, g: np.ndarray) -> np.ndarray:
        """``exact_counts`` for many gains: breakpoint tables, exact evaluation near them."""
        g = np.asarray(g, dtype=float)
        self._evaluations += g.size
        if self._tables is None and self._evaluations > 200:
            self._build_tables()
        out = np.zeros((g.size, 4), dtype=np.int64)
        todo = np.ones(g.size, dtype=bool)
        if self._tables:
            m, ok_m = self._gamma_table.lookup(g * g)
            base, ok_b = self._gain_table.lookup(g)
            ok = ok_m & ok_b & (g != 0)
            out[ok] = np.stack([base[ok], np.zeros(ok.sum(), np.int64), m[ok],
                                np.ones(ok.sum(), np.int64)], axis=1)
            todo = ~ok
        for i in np.flatnonzero(todo):
            out[i] = self.exact_counts(float(g[i]))
        return out

    def crossing_arrays(self, g: np.ndarray):
        """Per unique gain: base count, axis count, and (omega, theta, dir, first) (ng, K)."""
        counts = self.batch_counts(g).reshape(-1, 4)
        base, axis0, m, sqf = counts.T
        k_max = int(m.max()) if m.size else 0
        omega = np.full((g.size, max(k_max, 1)), np.nan)
        direction = np.zeros(omega.shape, dtype=np.int64)
        if k_max == 0:
            return base, axis0, omega, np.zeros(omega.shape), direction, direction.copy()
        simple = np.flatnonzero((m > 0) & (sqf == 1))
        if simple.size:
            gam = (g[simple] ** 2)[:, None]
            coeffs = self.a_float[None, :] - gam * self.b_float[None, :]
            deg = coeffs.shape[1] - 1
            comp = np.zeros((simple.size, deg, deg))
            comp[:, 0, :] = -coeffs[:, -2::-1] / coeffs[:, -1:]
            comp[:, np.arange(1, deg), np.arange(deg - 1)] = 1.0
            zeta = np.linalg.eigvals(comp)
            # the m_i roots nearest the positive real axis (m_i is exact)
            score = np.where(zeta.real > 0, np.abs(zeta.imag) / np.abs(zeta), np.inf)
            order = np.argsort(score, axis=1)[:, :k_max]
            mi = m[simple][:, None]
            col = np.arange(k_max)[None, :]
            picked = np.where(col < mi, np.take_along_axis(zeta, order, axis=1).real, np.nan)
            picked = self._polish(coeffs, np.sort(picked, axis=1))
            omega[simple, :k_max] = np.sqrt(picked * self.z_ref)
            direction[simple, :k_max] = np.where(col < mi, (-1) ** ((mi - 1 - col) % 2), 0)
        for idx in np.flatnonzero((m > 0) & (sqf == 0)):
            # an exact multiple root of G: isolate exactly (a set of gains of measure zero)
            r = Fraction(ex.exact(float(g[idx])))
            gpoly = ex.sub(ex.scale(self.a_poly, r.denominator ** 2),
                           ex.scale(self.b_poly, r.numerator ** 2))
            roots = _positive_roots_exact(gpoly)
            for k, ((z, _), d) in enumerate(zip(roots, _directions([mm for _, mm in roots]))):
                omega[idx, k] = math.sqrt(z)
                direction[idx, k] = d
        valid = np.isfinite(omega)
        gains = np.where(g == 0, 1.0, g)[:, None]
        with np.errstate(all="ignore"):
            s = 1j * np.where(valid, omega, 1.0)
            ratio = -np.polyval(self.p_desc, s) / (gains * np.polyval(self.q_desc, s))
            theta = np.where(valid, np.mod(-np.angle(ratio), 2 * np.pi), 0.0)
        near0 = valid & (axis0[:, None] > 0) & (np.minimum(theta, 2 * np.pi - theta) < 1e-9)
        theta = np.where(near0, 0.0, theta)
        first = np.where(near0 & (direction <= 0), 1, 0)
        return base, axis0, omega, theta, direction, first

    @staticmethod
    def _polish(coeffs: np.ndarray, z: np.ndarray) -> np.ndarray:
        """Guarded real Newton steps on G (scaled), row-wise; NaN entries are left alone.

        `coeffs` has shape (n, d + 1) (ascending), `z` shape (n, k).
        """
        def horner(c, x):
            val = np.zeros_like(x)
            der = np.zeros_like(x)
            for j in range(c.shape[1] - 1, -1, -1):
                der = der * x + val
                val = val * x + c[:, j:j + 1]
            return val, der

        z = z.copy()
        with np.errstate(all="ignore"):
            for _ in range(3):
                val, der = horner(coeffs, z)
                trial = z - np.where(der != 0, val / der, 0.0)
                better = np.abs(horner(coeffs, trial)[0]) < np.abs(val)
                z = np.where(better & np.isfinite(trial) & (trial > 0), trial, z)
        return z


_ENGINES: OrderedDict = OrderedDict()


def characteristic_engine(p: tuple, q_per_gain: tuple) -> _GainEngine:
    """The (cached) swarm engine of ``P(s) + g Q1(s) e^{-s tau}``, exact coefficients in
    ascending powers of s; one engine for every vehicle with these polynomials."""
    key = (tuple(p), tuple(q_per_gain))
    eng = _ENGINES.get(key)
    if eng is None:
        eng = _ENGINES[key] = _GainEngine(*key)
        if len(_ENGINES) > 64:
            _ENGINES.popitem(last=False)
    else:
        _ENGINES.move_to_end(key)
    return eng


def _engine(parameters: SeatQuarterCarParameters, sensor: str, actuator: str) -> _GainEngine:
    if not isinstance(parameters, SeatQuarterCarParameters):
        raise ParameterError("parameters is not allowed: must be a SeatQuarterCarParameters (or tdsuspension.paper.VehicleParameters)")
    check_choice("sensor", sensor, PAPER_SENSORS)
    check_choice("actuator", actuator, PAPER_ACTUATORS)
    fc = feedback_characteristic(parameters, sensor=sensor, actuator=actuator)
    return characteristic_engine(fc.p, fc.q_per_gain)


def _counts(parameters, g, tau, sensor, actuator):
    """(RHP counts, marginal flags) for broadcast arrays g, tau."""
    check_instance("parameters", parameters, SeatQuarterCarParameters)
    g = np.asarray(check_gain("g", np.asarray(check_array("g", g))))
    tau = np.asarray(check_delay("tau", np.asarray(check_array("tau", tau))))
    try:
        g, tau = np.broadcast_arrays(g, tau)
    except ValueError:
        raise ParameterError(f"g has shape {g.shape} and tau {tau.shape}, which is not allowed: they "
                             "must have the same shape (or broadcast, e.g. one of them a scalar)",
                             parameter="g", value=g) from None
    return engine_counts(_engine(parameters, sensor, actuator), g, tau)


def engine_counts(eng: _GainEngine, g: np.ndarray, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(roots with Re s > 0, not asymptotically stable although none is) for finite gains
    `g` and delays `tau` >= 0 (s) of one shape, by the crossing-delay theory."""
    unique, inverse = np.unique(g.ravel(), return_inverse=True)
    base, axis0, omega, theta, direction, first = eng.crossing_arrays(unique)
    t = tau.ravel()
    idx = inverse.ravel()
    n = base[idx].copy()
    for k in range(omega.shape[1]):
        om = omega[idx, k]
        ok = np.isfinite(om) & (direction[idx, k] != 0)
        with np.errstate(invalid="ignore"):
            cnt = np.ceil((t * np.where(ok, om, 0.0) - theta[idx, k]) / (2 * np.pi)) - first[idx, k]
        n += np.where(ok, 2 * direction[idx, k] * np.maximum(cnt, 0).astype(np.int64), 0)
    n = np.where(t == 0, base[idx], n)
    # not asymptotically stable although no root is in the RHP: roots on the axis at
    # tau = 0, or roots common to P and Q on the axis (every delay)
    marginal = (t == 0) & (axis0[idx] > 0)
    # P(0) + g Q1(0) = 0: a root at s = 0 for every delay
    zero_root = np.zeros(unique.shape, dtype=bool)
    if eng.q1 and eng.q1[0]:
        p0, q0 = float(eng.p[0]), float(eng.q1[0])
        zero_root = np.abs(p0 + unique * q0) <= 1e-9 * abs(p0)  # candidates, checked exactly
        exact_zero = np.array([Fraction(eng.p[0]) + Fraction(ex.exact(float(x))) * eng.q1[0] == 0
                               for x in unique[zero_root]], dtype=bool)
        zero_root[zero_root] = exact_zero
    marginal |= zero_root[idx]
    if eng.fixed_axis:
        marginal |= unique[idx] != 0
    if eng.rhp_passive[1]:
        marginal |= unique[idx] == 0
    return n.reshape(g.shape), marginal.reshape(g.shape)


def unstable_root_count(parameters: SeatQuarterCarParameters, g, tau, *,
                        sensor: str = "wheel_displacement",
                        actuator: str = "body_wheel") -> np.ndarray:
    """Number of characteristic roots with Re s > 0 for arrays of gains and delays.

    Parameters
    ----------
    parameters : SeatQuarterCarParameters
    g : array_like
        Gains (N/m, or N s/m for velocity sensors).
    tau : array_like
        Delays, s (>= 0); broadcast against `g`.
    sensor, actuator : str
        The feedback channel.

    Returns
    -------
    ndarray of int, the broadcast shape of `g` and `tau`
        Exact counts by the crossing-delay theory (module docstring, item 4), with
        multiplicity; at exactly a critical delay the roots on the axis are not counted.

    Raises
    ------
    ParameterError
        For non-finite values or negative delays.
    """
    return _counts(parameters, g, tau, sensor, actuator)[0]


def stable_mask(parameters: SeatQuarterCarParameters, g, tau, *, sensor: str = "wheel_displacement",
                actuator: str = "body_wheel") -> np.ndarray:
    """Asymptotic stability of the delayed loop for a whole swarm of (g, tau).

    The feasibility test of the optimiser: exact in the sense of the crossing-delay
    theory (root counts in exact rational arithmetic, floating point only to locate the
    crossing frequencies already counted), vectorised over the swarm, with per-gain
    results cached.

    Parameters
    ----------
    parameters : SeatQuarterCarParameters
    g : array_like
        Gains (N/m, or N s/m for velocity sensors).
    tau : array_like
        Delays, s (>= 0); broadcast against `g`.
    sensor, actuator : str
        The feedback channel.

    Returns
    -------
    ndarray of bool
        True where every characteristic root has Re s < 0.

    Raises
    ------
    ParameterError
        For non-finite values, negative delays or an unknown channel.

    Examples
    --------
    >>> from tdsuspension.models.paper import SeatQuarterCarParameters
    >>> stable_mask(SeatQuarterCarParameters(), [18815.15, -3e5, -3e5], [0.868, 0.001, 0.5]).tolist()
    [True, True, False]
    """
    n, marginal = _counts(parameters, g, tau, sensor, actuator)
    return (n == 0) & ~marginal
