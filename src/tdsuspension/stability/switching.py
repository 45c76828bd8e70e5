"""Stability switches of ``D(s, tau) = P(s) + Q(s) e^{-s tau}`` (the paper's Section 3).

The analytic path, exact wherever a count is made: the real roots of
``F(w) = |P(i w)|^2 - |Q(i w)|^2`` (Eq. 11) are counted twice, by Yang's discriminant
sequence (:func:`discriminant_sequence`, the Maple ``DISCR`` of the paper's Appendix) and
by a Sturm sequence (:func:`sturm_real_root_count`); each positive root ``w_k`` gives the
critical delays ``tau_{k,j} = (theta_k + 2 pi j) / w_k`` with crossing direction
``sign F'(w_k)`` (Cooke & van den Driessche, Funkcial. Ekvac. 29, 1986), and the number
of right-half-plane roots ``N(tau)`` follows from the exact Routh-Hurwitz count at
``tau = 0``. The paper's Theorem 1 is the result. :mod:`.gain_engine` applies the same
theory to a whole swarm of (g, tau) at once.

The theory, step by step: ``docs/root-counting.md`` (the documentation's page "Exact root
counting").
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np

from .._validation import check_choice, check_instance, check_real
from ..errors import ParameterError
from ..limits import MAX_CRITICAL_DELAYS, MAX_DELAY
from . import _exact as ex
from .characteristic import CharacteristicQuasiPolynomial

__all__ = [
    "f_polynomial",
    "discriminant_sequence",
    "sign_list",
    "revised_sign_list",
    "sign_list_root_counts",
    "sturm_real_root_count",
    "Crossing",
    "DelaySwitchAnalysis",
    "analyze_quasi_polynomial",
    "CLASSIFICATIONS",
]

#: The outcomes of the paper's Theorem 1 (see :attr:`DelaySwitchAnalysis.classification`).
CLASSIFICATIONS = {
    "delay-independent stable": "stable at tau = 0 and F has no positive root: stable for every delay",
    "finitely many switches": "stable on a finite union of delay intervals, unstable beyond",
    "unstable for all delays": "no delay makes the loop asymptotically stable",
}


# ---------------------------------------------------------------------- F(omega)
def f_polynomial(quasi_polynomial: CharacteristicQuasiPolynomial) -> tuple:
    """``F(w) = |P(i w)|^2 - |Q(i w)|^2`` exactly (ascending powers of w; Eq. 11).

    Examples
    --------
    >>> from tdsuspension.stability import CharacteristicQuasiPolynomial
    >>> f_polynomial(CharacteristicQuasiPolynomial(p=(0, 1), q=(2,)))   # w^2 - 4
    (-4, 0, 1)
    """
    check_instance("quasi_polynomial", quasi_polynomial, CharacteristicQuasiPolynomial)
    return ex.sub(ex.abs_squared_on_axis(quasi_polynomial.p),
                  ex.abs_squared_on_axis(quasi_polynomial.q))


def _check_poly(poly, name="poly") -> tuple:
    try:
        p = ex.trim(ex.exact(c) for c in poly)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} is not allowed: coefficients must be finite real numbers") from None
    if ex.degree(p) < 1:
        raise ParameterError(f"{name} = {list(poly)!r} is not allowed: degree must be >= 1")
    return p


# ---------------------------------------------------------------------- sign lists
def _yang_matrix(p: tuple) -> list[list]:
    """Yang's discrimination matrix Discr(f), 2n x 2n (rows f, f' shifted)."""
    a = list(reversed(p))  # a0 (leading) ... an
    n = len(a) - 1
    da = [(n - i) * a[i] for i in range(n)]
    rows = []
    for k in range(n):
        r1 = [0] * (2 * n)
        r2 = [0] * (2 * n)
        for j, c in enumerate(a):
            if k + j < 2 * n:
                r1[k + j] = c
        for j, c in enumerate(da):
            if k + 1 + j < 2 * n:
                r2[k + 1 + j] = c
        rows += [r1, r2]
    return rows


def _bezout_matrix(p: tuple, q: tuple, n: int) -> list[list]:
    """Bezout matrix B with ``(p(x)q(y) - p(y)q(x))/(x - y) = sum B[i][j] x^i y^j``."""
    p = list(p) + [0] * (n + 1 - len(p))
    q = list(q) + [0] * (n + 1 - len(q))
    b = [[0] * n for _ in range(n)]
    for i in range(n + 1):
        for j in range(n + 1):
            c = p[i] * q[j]
            if c == 0 or i == j:
                continue
            # (x^i y^j - x^j y^i)/(x - y) for i > j = sum_k x^(j+k) y^(i-1-k)
            lo, hi, sign = (j, i, 1) if i > j else (i, j, -1)
            for k in range(hi - lo):
                b[lo + k][hi - 1 - k] += sign * c
    return b


def discriminant_sequence(poly, *, method: str = "yang") -> tuple:
    """Yang's discriminant sequence ``D_1, ..., D_n`` of a real polynomial (exact).

    Parameters
    ----------
    poly : sequence of numbers
        Coefficients in *ascending* powers (floats are read as the shortest decimal).
    method : {"yang", "bezout"}
        ``"yang"``: ``D_k`` is the leading ``2k x 2k`` principal minor of the
        discrimination matrix (the Sylvester-type matrix of f and f'; Yang, Hou & Zeng,
        Sci. China E 39, 1996). ``"bezout"``: the leading ``k x k`` principal minors of
        the Bezout matrix of f and f' in the basis ``x^{n-1}, ..., 1`` -- what the
        Maple program ``DISCR`` of the paper's Appendix computes. The two agree in sign
        (they differ by positive factors), which the tests check.

    Returns
    -------
    tuple of Fraction, length n

    Examples
    --------
    >>> discriminant_sequence((-1, 0, 1))        # x^2 - 1: D1 = 2 > 0, D2 = disc > 0
    (Fraction(2, 1), Fraction(4, 1))
    """
    check_choice("method", method, ("yang", "bezout"))
    p = _check_poly(poly)
    n = ex.degree(p)
    if method == "yang":
        minors = ex.leading_principal_minors(_yang_matrix(p))
        return tuple(minors[2 * k - 1] for k in range(1, n + 1))
    b = _bezout_matrix(p, ex.derivative(p), n)
    flipped = [[b[n - 1 - i][n - 1 - j] for j in range(n)] for i in range(n)]
    return tuple(ex.leading_principal_minors(flipped))


def sign_list(poly, *, method: str = "yang") -> tuple[int, ...]:
    """Signs of the discriminant sequence, ``[sign D_1, ..., sign D_n]`` (Table 2).

    Examples
    --------
    >>> sign_list((1, 0, 1))           # x^2 + 1: one pair of complex roots
    (1, -1)
    """
    return tuple((d > 0) - (d < 0) for d in discriminant_sequence(poly, method=method))


def _check_signs(signs) -> list[int]:
    if isinstance(signs, (str, bytes)) or not isinstance(signs, (list, tuple, np.ndarray)) \
            or np.ndim(signs) != 1 or not all(
                isinstance(x, (int, np.integer)) and not isinstance(x, bool) and x in (-1, 0, 1)
                for x in signs):
        raise ParameterError(f"signs = {signs!r} is not allowed: must be a list of signs -1, 0, 1",
                             parameter="signs", value=signs)
    return [int(x) for x in signs]


def revised_sign_list(signs) -> tuple[int, ...]:
    """Yang's revised sign list.

    Each run of zeros ``s_i, 0, ..., 0, s_j`` between non-zero signs is replaced by
    ``-s_i, -s_i, s_i, s_i, -s_i, -s_i, ...`` (the r-th zero becomes
    ``(-1)^floor((r+1)/2) s_i``); trailing zeros are kept.
    """
    signs = _check_signs(signs)
    last = max((i for i, s in enumerate(signs) if s != 0), default=-1)
    out = list(signs)
    i = 0
    while i <= last:
        if signs[i] == 0:
            start = i
            while signs[i] == 0:
                i += 1
            ref = signs[start - 1] if start > 0 else 1
            for r in range(1, i - start + 1):
                out[start + r - 1] = (-1) ** ((r + 1) // 2) * ref
        i += 1
    return tuple(out)


def sign_list_root_counts(signs) -> dict[str, int]:
    """Root counts from a (plain) sign list, by Yang's theorem.

    With the revised sign list having ``l`` non-zero entries and ``v`` sign changes, the
    polynomial has ``l`` distinct roots, ``v`` distinct pairs of complex-conjugate roots
    and ``l - 2 v`` distinct real roots.

    Returns
    -------
    dict with ``"distinct_real"``, ``"distinct"``, ``"complex_pairs"``
    """
    revised = [s for s in revised_sign_list(signs) if s != 0]
    v = sum(1 for a, b in zip(revised, revised[1:]) if a != b)
    return {"distinct_real": len(revised) - 2 * v, "distinct": len(revised), "complex_pairs": v}


def sturm_real_root_count(poly, *, low=None, high=None) -> int:
    """Number of distinct real roots in ``(low, high]`` by a Sturm sequence (exact).

    `low`/`high` default to -inf/+inf; ``low=0`` counts the positive roots.
    """
    p = _check_poly(poly)
    low = None if low is None else check_real("low", low)
    high = None if high is None else check_real("high", high)
    lo = "-inf" if low is None else ("0+" if low == 0 else ex.exact(low))
    hi = "+inf" if high is None else ex.exact(high)
    return ex.count_real_roots(p, lo, hi)


# ---------------------------------------------------------------------- exact pieces
@dataclass(frozen=True)
class _Reduced:
    """P, Q with their common factor split off, and counts at tau = 0 (all exact)."""

    p: tuple
    q: tuple
    g_poly: tuple            # G(z) with F~(w) = G(w^2), reduced pair
    fixed_rhp: int
    fixed_axis: int
    fixed_degree: int
    zero_delay_rhp: int
    zero_delay_axis: int


def _reduce(p: tuple, q: tuple) -> _Reduced:
    p_int = ex.to_integer(p)
    if not q:
        rhp, axis = ex.rhp_root_count(p_int)
        return _Reduced(p=(1,), q=(), g_poly=(1,), fixed_rhp=rhp, fixed_axis=axis,
                        fixed_degree=ex.degree(p), zero_delay_rhp=rhp, zero_delay_axis=axis)
    common = ex.gcd(p, q)
    if ex.degree(common) >= 1:
        pr = ex.divmod_exact(p, common)[0]
        qr = ex.divmod_exact(q, common)[0]
        fixed_rhp, fixed_axis = ex.rhp_root_count(common)
    else:
        pr, qr, fixed_rhp, fixed_axis = p, q, 0, 0
    rhp, axis = ex.rhp_root_count(ex.add(p, q))
    g_poly = ex.even_part_in_square(ex.sub(ex.abs_squared_on_axis(pr), ex.abs_squared_on_axis(qr)))
    return _Reduced(p=pr, q=qr, g_poly=ex.primitive(g_poly), fixed_rhp=fixed_rhp,
                    fixed_axis=fixed_axis, fixed_degree=max(ex.degree(common), 0),
                    zero_delay_rhp=rhp, zero_delay_axis=axis)


def _positive_roots_exact(g_poly: tuple, *, rel: float = 1e-20) -> list[tuple[float, int]]:
    """Positive roots of G (exactly isolated by sympy, refined), with multiplicities."""
    import sympy as sp

    if ex.degree(g_poly) < 1:
        return []
    z = sp.Symbol("z")
    poly = sp.Poly(sum(sp.Integer(int(c)) * z**k for k, c in enumerate(ex.to_integer(g_poly))), z)
    sqf = poly.sqf_part()
    out = []
    for (lo, hi), mult in poly.intervals():
        lo, hi = sp.Rational(lo), sp.Rational(hi)
        if hi <= 0:
            continue
        eps = max(hi, sp.Rational(1)) * sp.Rational(rel)
        if lo < 0 or (lo == 0 and sqf.eval(0) == 0):
            if sqf.eval(0) == 0:
                continue  # the root z = 0 (w = 0) is not a crossing
            s0, s1 = sqf.eval(0), sqf.eval(hi)
            if s1 != 0 and (s0 > 0) == (s1 > 0):
                continue  # the interval's root is negative
            a, b = (hi, hi) if s1 == 0 else _refine_from_zero(sqf, hi, eps)
        elif lo == hi:
            a, b = lo, hi
        else:
            a, b = sqf.refine_root(lo, hi, eps=eps)
        out.append((float((sp.Rational(a) + sp.Rational(b)) / 2), int(mult)))
    return sorted(out)


def _refine_from_zero(poly, hi, eps):
    import sympy as sp

    a, b = sp.Rational(0), sp.Rational(hi)
    sa = poly.eval(a)
    while b - a > eps:
        mid = (a + b) / 2
        sm = poly.eval(mid)
        if sm == 0:
            return mid, mid
        if (sm > 0) == (sa > 0):
            a, sa = mid, sm
        else:
            b = mid
    return a, b


def _directions(multiplicities: list[int]) -> list[int]:
    """Crossing directions from the roots' multiplicities (ascending roots).

    G > 0 beyond its largest positive root, so at the sign-changing (odd-multiplicity)
    roots, taken from the top, G' alternates +, -, +, ...; an even-multiplicity root is a
    touching point (direction 0).
    """
    dirs = [0] * len(multiplicities)
    sign = 1
    for i in range(len(multiplicities) - 1, -1, -1):
        if multiplicities[i] % 2:
            dirs[i] = sign
            sign = -sign
    return dirs


def _theta(p_desc: np.ndarray, q_desc: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """theta in [0, 2 pi) with e^{-i omega theta/omega} = -P(i omega)/Q(i omega)."""
    s = 1j * np.asarray(omega, dtype=float)
    ratio = -np.polyval(p_desc, s) / np.polyval(q_desc, s)
    return np.mod(-np.angle(ratio), 2.0 * np.pi)


# ---------------------------------------------------------------------- results
@dataclass(frozen=True)
class Crossing:
    """A pair of roots ``+-i omega`` crossing the imaginary axis as tau grows.

    Attributes
    ----------
    omega : float
        Crossing frequency, rad/s: a positive root of F.
    theta : float
        ``omega * tau_{k,0}`` in ``[0, 2 pi)``, rad.
    direction : int
        +1 (into the right half-plane), -1 (out of it) or 0 (touching: a root of F of
        even multiplicity).
    multiplicity : int
        Multiplicity of omega as a root of F.
    first_index : int
        The first j counted (1 if ``theta = 0`` belongs to a root already on the axis at
        tau = 0 that moves left).
    """

    omega: float
    theta: float
    direction: int
    multiplicity: int = 1
    first_index: int = 0

    def critical_delay(self, j: int) -> float:
        """``tau_{k,j} = (theta + 2 pi j) / omega``, s."""
        return (self.theta + 2.0 * math.pi * j) / self.omega

    def critical_delays(self, tau_max: float) -> np.ndarray:
        """All ``tau_{k,j} <= tau_max``, s (j >= first_index)."""
        # (a tiny tolerance keeps tau_max = tau_{k,j} itself despite rounding)
        j_max = int(math.floor((tau_max * self.omega - self.theta) / (2.0 * math.pi) + 1e-12))
        j = np.arange(self.first_index, max(j_max, self.first_index - 1) + 1)
        return (self.theta + 2.0 * math.pi * j) / self.omega

    def count_before(self, tau) -> np.ndarray:
        """``#{j >= first_index : tau_{k,j} < tau}`` (vectorised)."""
        tau = np.asarray(tau, dtype=float)
        n = np.ceil((tau * self.omega - self.theta) / (2.0 * math.pi))
        return np.maximum(n - self.first_index, 0)

    def to_dict(self, tau_max: float | None = None) -> dict[str, object]:
        out = {"omega_rad_s": self.omega, "frequency_hz": self.omega / (2 * math.pi),
               "theta_rad": self.theta, "direction": self.direction,
               "multiplicity": self.multiplicity}
        if tau_max is not None:
            out["critical_delays_s"] = self.critical_delays(tau_max).tolist()
        return out


class _DelayAxisCounts:
    """Root counts and stability along the delay axis, from the crossings and the stable
    intervals (shared by the one-delay and the common-delay analyses)."""

    def unstable_root_count(self, tau) -> np.ndarray:
        """Number of roots with Re s > 0 at delays `tau` (s; not at a critical delay)."""
        tau = np.asarray(tau, dtype=float)
        n = np.full(tau.shape, self._base_count, dtype=np.int64)
        for c in self.crossings:
            if c.direction:
                n = n + 2 * c.direction * c.count_before(tau).astype(np.int64)
        return np.where(tau == 0, self.unstable_roots_at_zero_delay, n)

    def is_stable(self, tau) -> np.ndarray:
        """True where the loop is asymptotically stable at delay `tau` (vectorised)."""
        tau = np.asarray(tau, dtype=float)
        out = np.zeros(tau.shape, dtype=bool)
        for lo, hi in self.stable_delay_intervals:
            inside = tau >= lo if (lo == 0 and self.stable_at_zero_delay) else tau > lo
            out |= inside & (tau < (np.inf if hi is None else hi))
        return out


@dataclass(frozen=True)
class DelaySwitchAnalysis(_DelayAxisCounts):
    """Delay-dependent stability of ``P(s) + Q(s) e^{-s tau}`` (the paper's Section 3): the
    exact part of :class:`~tdsuspension.stability.StabilityAnalysis` for one delayed channel.

    Attributes
    ----------
    quasi_polynomial : CharacteristicQuasiPolynomial
    f_polynomial : tuple
        F(w), exact, ascending powers (Eq. 11).
    sign_list, revised_sign_list : tuple of int
        Signs of Yang's discriminant sequence of F and the revised list (Table 2).
    real_roots_of_F : int
        Distinct real roots of F from the sign list (``l - 2 v``; Table 2's last column).
    real_roots_of_F_sturm : int
        The same number from a Sturm sequence (an independent exact count).
    positive_roots_of_F : int
        Distinct positive roots of F (the crossing frequencies).
    stable_at_zero_delay : bool
    unstable_roots_at_zero_delay : int
        Roots of ``P + Q`` with Re s > 0 (exact, with multiplicity).
    crossings : tuple of Crossing
        Ascending in omega.
    stable_delay_intervals : tuple of (float, float or None)
        Delays (s) with every root in the open left half-plane; None = unbounded. (The
        JSON and the summary cut them at the delay limit, ``stable_beyond_delay_limit``
        saying whether the loop is stable somewhere beyond it.)
    switch_delays : tuple of float
        Delays (s) at which the loop changes between stable and unstable.
    switch_horizon : float
        Beyond this delay (s) the loop is unstable for certain (0 if no crossing).
    fixed_unstable_roots, fixed_axis_roots : int
        Roots common to P and Q (the same for every delay) in the RHP / on the axis.
    classification : str
        One of :data:`CLASSIFICATIONS` (Theorem 1).
    tau_max : float
        Critical delays are listed up to this delay, s (at most
        :data:`~tdsuspension.limits.MAX_DELAY`).
    tau : float or None
        Delay of the spectral check, s.
    spectrum : SpectrumResult or None
        Rightmost roots at `tau` from the independent spectral method.
    """

    quasi_polynomial: CharacteristicQuasiPolynomial = field(repr=False)
    f_polynomial: tuple = field(repr=False)
    sign_list: tuple
    revised_sign_list: tuple
    real_roots_of_F: int
    real_roots_of_F_sturm: int
    positive_roots_of_F: int
    stable_at_zero_delay: bool
    unstable_roots_at_zero_delay: int
    crossings: tuple
    stable_delay_intervals: tuple
    switch_delays: tuple
    switch_horizon: float
    fixed_unstable_roots: int
    fixed_axis_roots: int
    classification: str
    tau_max: float
    tau: float | None = None
    spectrum: object = field(default=None, repr=False)
    _base_count: int = field(default=0, repr=False)

    @property
    def delay_independent(self) -> bool:
        """Stable for every delay tau >= 0 (Theorem 1, first case)."""
        return self.classification == "delay-independent stable"

    @property
    def rightmost_root(self) -> complex | None:
        return None if self.spectrum is None else self.spectrum.rightmost

    @property
    def gain_above_one(self) -> list[tuple[float, float]]:
        """Frequency bands (rad/s) where ``|Q(i w)| > |P(i w)|`` (F < 0), slightly widened.

        F > 0 beyond its largest positive root and changes sign at every crossing of
        nonzero direction, so a destabilising crossing ends such a band. The roots that
        crossed into the right half-plane stay close to the axis there for long delays
        (the `bands` of :func:`~tdsuspension.stability.rightmost_roots`).
        """
        bands, below = [], 0.0
        for c in self.crossings:
            if c.direction > 0:
                bands.append((below, c.omega * 1.01))
            if c.direction:
                below = c.omega * 0.99
        return bands

    @property
    def static_sign(self) -> int:
        """Sign of ``D(0) = P(0) + Q(0)`` relative to D's sign for large real s (exact).

        ``D(s, tau)`` is real for real s and has the sign of P's leading coefficient as
        ``s -> +inf``; so it has an even number of real positive roots iff this is +1,
        and (complex roots coming in pairs) the number of roots with Re s > 0 is odd
        iff it is -1, for every delay. 0 if s = 0 is a root.
        """
        qp = self.quasi_polynomial
        d0 = ex.add(qp.p, qp.q)
        value = d0[0] if d0 else 0
        lead = ex.trim(qp.p)[-1]
        return int((value > 0) - (value < 0)) * (1 if lead > 0 else -1)

    def parity_consistent(self, tau) -> bool | None:
        """Whether the exact count at `tau` (s) has the parity :attr:`static_sign` requires
        (an independent consistency check; None if s = 0 is a root)."""
        if self.static_sign == 0:
            return None
        return bool((int(self.unstable_root_count(tau)) % 2 == 1) == (self.static_sign < 0))

    @property
    def spectral_agrees(self) -> bool | None:
        """The spectral method found exactly the exact number of unstable roots at
        :attr:`tau`, and (if it is unstable) its rightmost root is unstable (None without
        a spectral check)."""
        if self.spectrum is None:
            return None
        exact = int(self.unstable_root_count(self.tau))
        return self.spectrum.unstable_count == exact and (exact == 0) == (self.spectrum.abscissa < 0)

    @property
    def spectral_note(self) -> str:
        """What to make of the spectral check where it does not confirm the exact count."""
        if self.spectrum is None:
            return ""
        spec, exact = self.spectrum, int(self.unstable_root_count(self.tau))
        notes = []
        if not self.spectral_agrees:
            if spec.unstable_count < exact:
                notes.append(
                    f"the spectral method found {spec.unstable_count} of the {exact} roots with "
                    "Re s > 0 of the exact count" + (
                        " (none of them: its rightmost root is not the loop's rightmost root)"
                        if spec.unstable_count == 0 else
                        "; its rightmost root is the rightmost of those it found"))
            else:
                notes.append(f"the spectral method found {spec.unstable_count} roots with Re s > 0, "
                             f"the exact count is {exact}")
        if not spec.converged:
            notes.append("the spectral check did not converge (this delay needs a finer "
                         "discretisation than the largest tried)")
        if self.parity_consistent(self.tau) is False:
            notes.append("the exact count contradicts the sign of D(0) (parity check failed)")
        if notes:
            notes.append("the exact analysis decides the verdict")
        return "; ".join(notes)

    def to_dict(self) -> dict[str, object]:
        out: dict[str, object] = {
            "stable_at_zero_delay": self.stable_at_zero_delay,
            "delay_independent": self.delay_independent,
            "classification": self.classification,
            "real_roots_of_F": self.real_roots_of_F,
            "real_roots_of_F_sturm": self.real_roots_of_F_sturm,
            "positive_roots_of_F": self.positive_roots_of_F,
            "sign_list": list(self.sign_list),
            "revised_sign_list": list(self.revised_sign_list),
            "crossings": [c.to_dict(self.tau_max) for c in self.crossings],
            "stable_delay_intervals_s": [[lo, hi] for lo, hi in self._intervals_within_limit()],
            "stable_beyond_delay_limit": self._stable_beyond_limit(),
            "delay_limit_s": MAX_DELAY,
            "stability_switches_s": [t for t in self.switch_delays if t <= MAX_DELAY],
            # cut at the delay limit like the intervals: nothing is listed beyond it
            "switch_horizon_s": min(self.switch_horizon, MAX_DELAY),
            "switch_horizon_beyond_delay_limit": self.switch_horizon > MAX_DELAY,
            "tau_max_s": self.tau_max,
            "static_determinant_sign": self.static_sign,
            "unstable_roots_at_zero_delay": self.unstable_roots_at_zero_delay,
            "fixed_unstable_roots": self.fixed_unstable_roots,
            "fixed_axis_roots": self.fixed_axis_roots,
            "F_coefficients_ascending": [float(c) for c in self.f_polynomial],
            "quasi_polynomial": self.quasi_polynomial.to_dict(),
        }
        if self.spectrum is not None:
            spec = self.spectrum
            out.update({
                "tau_s": self.tau,
                "stable_at_tau": bool(self.is_stable(self.tau)),
                "unstable_roots_at_tau": int(self.unstable_root_count(self.tau)),
                "rightmost_root": complex(spec.rightmost),
                "rightmost_root_residual": float(spec.residuals[0]),
                "spectral_unstable_roots_at_tau": spec.unstable_count,
                "spectral_discretisation": spec.discretisation,
                "spectral_converged": spec.converged,
                "spectral_agrees": self.spectral_agrees,
                "spectral_note": self.spectral_note,
                "parity_consistent": self.parity_consistent(self.tau),
            })
        else:
            out["parity_consistent"] = self.parity_consistent(0.0)
        return out

    def summary(self) -> str:
        """Human-readable report (what ``tdsuspension stability`` prints)."""
        lines = [f"classification (Theorem 1): {self.classification}",
                 f"  stable at zero delay: {'yes' if self.stable_at_zero_delay else 'no'} "
                 f"({self.unstable_roots_at_zero_delay} root(s) with Re s > 0)",
                 f"  F(omega) sign list: [{', '.join(str(s) for s in self.sign_list)}]",
                 f"  real roots of F: {self.real_roots_of_F} (sign list) / "
                 f"{self.real_roots_of_F_sturm} (Sturm); positive: {self.positive_roots_of_F}"]
        if self.fixed_unstable_roots or self.fixed_axis_roots:
            lines.append(f"  roots common to P and Q (every delay): {self.fixed_unstable_roots} "
                         f"unstable, {self.fixed_axis_roots} on the imaginary axis")
        for c in self.crossings:
            delays = c.critical_delays(self.tau_max)
            shown = ", ".join(f"{t:.6g}" for t in delays[:6]) + (" ..." if delays.size > 6 else "")
            word = {1: "destabilising", -1: "stabilising", 0: "touching"}[c.direction]
            shown = f"{shown} s" if shown else f"none up to {self.tau_max:g} s"
            lines.append(f"  crossing omega = {c.omega:.8g} rad/s ({word}): tau = {shown}")
        beyond = self._stable_beyond_limit()
        intervals = ", ".join(
            f"[{lo:.6g}, {'inf' if hi is None else f'{hi:.6g}'})"
            + (f" (continues beyond the {MAX_DELAY:g} s delay limit)" if beyond and hi == MAX_DELAY else "")
            for lo, hi in self._intervals_within_limit()
        ) or (f"none up to the {MAX_DELAY:g} s delay limit" if self.stable_delay_intervals else "none")
        lines.append(f"  stable delay intervals: {intervals}")
        if self.spectrum is not None:
            r = self.spectrum.rightmost
            exact = int(self.unstable_root_count(self.tau))
            verdict = "stable" if bool(self.is_stable(self.tau)) else (
                f"unstable ({exact} root(s) with Re s > 0)" if exact else "not asymptotically stable")
            which = "rightmost root" if self.spectral_agrees else "rightmost root found by the spectral method"
            lines.append(f"  at tau = {self.tau:g} s the loop is {verdict}; {which} "
                         f"{r.real:.8g} {'+' if r.imag >= 0 else '-'} {abs(r.imag):.8g}i "
                         f"(residual {self.spectrum.residuals[0]:.1e}, "
                         f"N = {self.spectrum.discretisation})")
            if self.spectral_note:
                lines.append(f"  warning: {self.spectral_note}")
        return "\n".join(lines)

    def _intervals_within_limit(self) -> tuple:
        """The stable delay intervals cut at the delay limit (:data:`~tdsuspension.limits.MAX_DELAY`):
        delays beyond it are not accepted, so what happens there is not reported."""
        out = []
        for lo, hi in self.stable_delay_intervals:
            if lo > MAX_DELAY or (lo == MAX_DELAY and lo > 0):
                continue
            out.append((lo, MAX_DELAY if hi is not None and hi > MAX_DELAY else hi))
        return tuple(out)

    def _stable_beyond_limit(self) -> bool:
        """True if the loop is stable somewhere beyond the delay limit."""
        return any(hi is None or hi > MAX_DELAY for _, hi in self.stable_delay_intervals)


def _critical_delay_count(crossings, tau_max: float) -> float:
    """How many critical delays ``tau_{k,j} <= tau_max`` there are (without listing them)."""
    return float(sum(max(0.0, math.floor((tau_max * c.omega - c.theta) / (2.0 * math.pi)) + 1 - c.first_index)
                     for c in crossings))


def _intervals_from_events(base: int, crossings, horizon: float, permanently_marginal: bool):
    """Walk the critical delays up to the horizon; intervals where N(tau) = 0."""
    if permanently_marginal:
        return (), ()
    events: list[tuple[float, int]] = []
    for c in crossings:
        for t in c.critical_delays(horizon * (1 + 1e-12)):
            events.append((float(t), 2 * c.direction))
    events.sort()
    intervals, switches = [], []
    n = base
    # base = N(0+); roots on the axis at tau = 0 that move right enter as events at 0
    start = 0.0 if base == 0 else None
    i = 0
    while i < len(events):
        t = events[i][0]
        jump = 0
        while i < len(events) and events[i][0] <= t * (1 + 1e-13):
            jump += events[i][1]
            i += 1
        new = n + jump
        if n == 0 and start is not None and t > start:
            intervals.append((start, t))  # also a touching delay splits an interval
        if new == 0:
            start = t if (n == 0 or t > 0) else start
        else:
            start = None
        if (n == 0) != (new == 0) and t > 0:
            switches.append(t)
        n = new
    if n == 0 and start is not None:
        intervals.append((start, None))
    return tuple(intervals), tuple(switches)


def analyze_quasi_polynomial(quasi_polynomial: CharacteristicQuasiPolynomial, *,
                             tau_max: float | None = None) -> DelaySwitchAnalysis:
    """Exact stability-switch analysis of a quasi-polynomial (no spectral check).

    Parameters
    ----------
    quasi_polynomial : CharacteristicQuasiPolynomial
    tau_max : float, optional
        List critical delays up to this delay, s (default: the switch horizon, at most
        the delay limit :data:`~tdsuspension.limits.MAX_DELAY`).

    Returns
    -------
    DelaySwitchAnalysis

    Examples
    --------
    ``x' = -a x(t - tau)`` is stable exactly for ``tau < pi / (2 a)``:

    >>> from tdsuspension.stability import CharacteristicQuasiPolynomial
    >>> r = analyze_quasi_polynomial(CharacteristicQuasiPolynomial(p=(0, 1), q=(1,)))
    >>> r.classification, round(r.stable_delay_intervals[0][1], 6)
    ('finitely many switches', 1.570796)
    """
    if not isinstance(quasi_polynomial, CharacteristicQuasiPolynomial):
        raise ParameterError("quasi_polynomial is not allowed: must be a CharacteristicQuasiPolynomial")
    if tau_max is not None:
        tau_max = check_real("tau_max", tau_max, positive=True, high=MAX_DELAY)
    qp = quasi_polynomial
    f = f_polynomial(qp)
    # The Bezout minors (n x n) have the signs of Yang's (2n x 2n) and cost far less when
    # the coefficients are long fractions, as they are for a tiny exact gain.
    signs = sign_list(f, method="bezout")
    counts = sign_list_root_counts(signs)
    sturm_count = ex.count_real_roots(f)
    red = _reduce(qp.p, qp.q)
    roots = _positive_roots_exact(red.g_poly) if red.q else []
    dirs = _directions([m for _, m in roots])
    p_desc = np.array([float(c) for c in reversed(red.p)])
    q_desc = np.array([float(c) for c in reversed(red.q)] or [0.0])
    crossings = []
    for (z, mult), direction in zip(roots, dirs):
        omega = math.sqrt(z)
        theta = float(_theta(p_desc, q_desc, omega))
        first = 0
        if red.zero_delay_axis and min(theta, 2 * math.pi - theta) < 1e-9:
            theta = 0.0  # this root sits on the axis at tau = 0
            first = 1 if direction <= 0 else 0
        crossings.append(Crossing(omega=omega, theta=theta, direction=direction,
                                  multiplicity=mult, first_index=first))
    stable0 = red.zero_delay_rhp == 0 and red.zero_delay_axis == 0
    # D(0, tau) = P(0) + Q(0) for every tau: a root at s = 0 stays there
    zero_root = not ex.add(qp.p, qp.q) or ex.add(qp.p, qp.q)[0] == 0
    permanently_marginal = red.fixed_axis > 0 or zero_root
    base = red.zero_delay_rhp  # N(0+): axis roots at 0 that move right enter via theta = 0
    rate = sum(c.direction * c.omega for c in crossings)
    minus = sum(1 for c in crossings if c.direction < 0)
    if crossings:
        # N(tau) >= base + (1/pi) sum_k dir_k (tau w_k - theta_k) - 2 (#stabilising)
        firsts = max(c.critical_delay(c.first_index) for c in crossings)
        bound = ((math.pi * (2 * minus - base) + sum(c.direction * c.theta for c in crossings))
                 / rate) if rate > 0 else 0.0
        horizon = max(bound, firsts)
    else:
        horizon = 0.0
    walked = _critical_delay_count(crossings, horizon)
    if walked > MAX_CRITICAL_DELAYS:
        raise ParameterError(
            f"this loop has {walked:.3g} critical delays up to its last possible stability switch "
            f"(tau = {horizon:.4g} s), which is not allowed: the analysis walks at most "
            f"{MAX_CRITICAL_DELAYS:.3g} (a gain or stiffness far beyond a road vehicle's; see "
            "tdsuspension.limits)")
    if tau_max is not None and _critical_delay_count(crossings, tau_max) > MAX_CRITICAL_DELAYS:
        raise ParameterError(
            f"tau_max = {tau_max!r} is not allowed: it would list "
            f"{_critical_delay_count(crossings, tau_max):.3g} critical delays, at most "
            f"{MAX_CRITICAL_DELAYS:.3g} (lower tau_max)")
    intervals, switches = _intervals_from_events(base, crossings, horizon, permanently_marginal)
    if stable0 and not permanently_marginal and not crossings:
        classification = "delay-independent stable"
    elif intervals:
        classification = "finitely many switches"
    else:
        classification = "unstable for all delays"
    if tau_max is None:
        # delays beyond the limit are not accepted anywhere, so none are listed
        tau_max = min(horizon, MAX_DELAY)
    return DelaySwitchAnalysis(
        quasi_polynomial=qp, f_polynomial=f, sign_list=signs,
        revised_sign_list=revised_sign_list(signs), real_roots_of_F=counts["distinct_real"],
        real_roots_of_F_sturm=sturm_count,
        positive_roots_of_F=ex.count_positive_roots(ex.primitive(f)),
        stable_at_zero_delay=stable0 and not permanently_marginal,
        unstable_roots_at_zero_delay=red.zero_delay_rhp,
        crossings=tuple(crossings), stable_delay_intervals=intervals, switch_delays=switches,
        switch_horizon=horizon, fixed_unstable_roots=red.fixed_rhp,
        fixed_axis_roots=red.fixed_axis, classification=classification, tau_max=tau_max,
        _base_count=base,
    )


from .._deprecation import module_getattr  # noqa: E402

__getattr__ = module_getattr(__name__, {
    "StabilityAnalysis": "tdsuspension.stability.switching:DelaySwitchAnalysis",
    "analyze_stability": "tdsuspension.stability.analysis:analyze_stability",
})
