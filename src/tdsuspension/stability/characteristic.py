"""The characteristic quasi-polynomial ``D(s, tau) = P(s) + Q(s) e^{-s tau}``, exactly.

``Z(s) = M s^2 + C s + K - g e^{-s tau} b (d + s v)^T`` has a delayed part of rank one, so
by the matrix-determinant lemma ``P(s) = det Z0(s) / det M`` (monic, the paper's Eq. 10)
and ``Q(s) = -g (d + s v)^T adj(Z0(s)) b / det M`` with ``Z0 = M s^2 + C s + K``; the
paper's printed coefficients (Eq. 9-10) are garbled. Everything is computed in exact
rational arithmetic (a float is read as the shortest decimal that rounds to it), for the
paper's model and for any plant (:func:`plant_characteristic`);
:func:`symbolic_characteristic` derives the same polynomials from the dimensionless
Eq. (6)-(8). Neutral quasi-polynomials (``deg Q >= deg P``) are refused with a
:class:`~tdsuspension.errors.ParameterError`.

The derivation, the normalised variables and the paper's Appendix: ``docs/root-counting.md``
(the documentation's page "Exact root counting").
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from functools import lru_cache

import numpy as np

from .._validation import check_choice, check_instance
from ..errors import ParameterError
from ..models.paper import PAPER_ACTUATORS, PAPER_SENSORS, paper_channel, seat_quarter_car
from ..models.paper import SeatQuarterCarParameters
from ..plant import as_plant
from . import _exact as ex

__all__ = [
    "CharacteristicQuasiPolynomial",
    "FeedbackCharacteristic",
    "feedback_characteristic",
    "characteristic_quasi_polynomial",
    "symbolic_characteristic",
    "PlantCharacteristic",
    "plant_characteristic",
    "plant_quasi_polynomial",
]


def _as_poly(coefficients, name: str) -> tuple:
    if isinstance(coefficients, (str, bytes)) or not isinstance(coefficients, (list, tuple, np.ndarray)) \
            or np.ndim(coefficients) != 1:
        raise ParameterError(f"{name} = {coefficients!r} is not allowed: must be a sequence of real "
                             "coefficients, ascending powers", parameter=name, value=coefficients)
    out = []
    for c in coefficients:
        if isinstance(c, bool):
            raise ParameterError(f"{name} coefficient {c!r} is not allowed: must be a real number",
                                 parameter=name, value=coefficients)
        try:
            out.append(ex.exact(c))
        except (TypeError, ValueError):
            raise ParameterError(
                f"{name} coefficient {c!r} is not allowed: must be a finite real number",
                parameter=name, value=coefficients) from None
    return ex.trim(out)


def _format_poly(p: tuple, var: str) -> str:
    terms = []
    for k in range(len(p) - 1, -1, -1):
        c = p[k]
        if c == 0:
            continue
        power = "" if k == 0 else (var if k == 1 else f"{var}^{k}")
        coef = f"{float(c):.10g}"
        terms.append(coef if not power else (power if c == 1 else f"{coef} {power}"))
    return " + ".join(terms).replace("+ -", "- ") or "0"


@dataclass(frozen=True)
class CharacteristicQuasiPolynomial:
    """``D(s, tau) = P(s) + Q(s) e^{-s tau}`` with exact rational coefficients.

    Parameters
    ----------
    p, q : sequence of int, Fraction or float
        Coefficients in *ascending* powers of s (``p[k]`` multiplies ``s^k``); floats are
        read as the shortest decimal that rounds to them. They are stored as given (the
        model's are scaled so that P is monic).
    variable : str
        Name of the Laplace variable for display (``"s"``, in 1/s).

    Raises
    ------
    ParameterError
        If P is zero or of degree 0 or the equation is of neutral type (``deg Q >=
        deg P``).

    Examples
    --------
    The scalar delay equation ``x' = -2 x(t - tau)`` has ``D = s + 2 e^{-s tau}``:

    >>> d = CharacteristicQuasiPolynomial(p=(0, 1), q=(2,))
    >>> d.degree_p, d.degree_q
    (1, 0)
    """

    p: tuple
    q: tuple
    variable: str = "s"

    def __post_init__(self) -> None:
        p, q = _as_poly(self.p, "p"), _as_poly(self.q, "q")
        object.__setattr__(self, "p", p)
        object.__setattr__(self, "q", q)
        if ex.degree(p) < 1:
            raise ParameterError(
                f"P = {list(p)!r} is not allowed: the undelayed part must have degree >= 1")
        if ex.degree(q) >= ex.degree(p):
            raise ParameterError(
                f"deg Q = {ex.degree(q)} >= deg P = {ex.degree(p)} is not allowed: the "
                "delayed term then contains the highest derivative (a neutral-type "
                "equation), for which the stability-switch theory (Theorem 1) and the "
                "spectral method do not hold; the delayed feedback must be of retarded "
                "type (deg Q < deg P)")

    # ------------------------------------------------------------------ structure
    @property
    def degree_p(self) -> int:
        return ex.degree(self.p)

    @property
    def degree_q(self) -> int:
        """Degree of Q (-1 if Q = 0, i.e. no feedback)."""
        return ex.degree(self.q)

    def at_zero_delay(self) -> tuple:
        """Coefficients of the polynomial ``P + Q`` (the loop with tau = 0)."""
        return ex.add(self.p, self.q)

    # ------------------------------------------------------------------ evaluation
    @property
    def p_float(self) -> np.ndarray:
        """P's coefficients as floats, *descending* (for :func:`numpy.polyval`)."""
        return np.array([float(c) for c in reversed(self.p)])

    @property
    def q_float(self) -> np.ndarray:
        """Q's coefficients as floats, descending (``[0.]`` for Q = 0)."""
        return np.array([float(c) for c in reversed(self.q)] or [0.0])

    def P(self, s):
        """P(s) (floating point, vectorised)."""
        return np.polyval(self.p_float, np.asarray(s, dtype=complex))

    def Q(self, s):
        """Q(s) (floating point, vectorised)."""
        return np.polyval(self.q_float, np.asarray(s, dtype=complex))

    def __call__(self, s, tau: float):
        """``D(s, tau)`` (floating point, vectorised)."""
        s = np.asarray(s, dtype=complex)
        return self.P(s) + self.Q(s) * np.exp(-s * tau)

    def derivative(self, s, tau: float):
        """``dD/ds`` (floating point, vectorised)."""
        s = np.asarray(s, dtype=complex)
        dp = np.polyder(self.p_float) if self.p_float.size > 1 else np.zeros(1)
        dq = np.polyder(self.q_float) if self.q_float.size > 1 else np.zeros(1)
        e = np.exp(-s * tau)
        return np.polyval(dp, s) + (np.polyval(dq, s) - tau * self.Q(s)) * e

    # ------------------------------------------------------------------ forms
    def to_sympy(self, symbol=None):
        """``(P, Q)`` as exact :class:`sympy.Poly` objects in `symbol` (default ``s``)."""
        import sympy as sp

        s = symbol if symbol is not None else sp.Symbol(self.variable)
        to_expr = lambda p: sum(sp.Rational(c.numerator, c.denominator) * s**k  # noqa: E731
                                for k, c in enumerate(Fraction(x) for x in p))
        return sp.Poly(to_expr(self.p), s), sp.Poly(to_expr(self.q) if self.q else 0, s)

    def normalized(self, time_scale):
        """P* and Q* in the normalised variable ``s* = s T`` (exact sympy Polys).

        Parameters
        ----------
        time_scale : sympy number or float
            T in s; pass an exact sympy number (e.g. ``sympy.sqrt(sympy.Rational(7,
            800))``) to keep the result exact. For a model use
            :meth:`FeedbackCharacteristic.time_scale`.

        Returns
        -------
        (sympy.Poly, sympy.Poly)
            ``P*(s*) = T^n P(s*/T) / lc`` and ``Q*(s*) = T^n Q(s*/T) / lc`` with n = deg P
            and lc chosen so that P* is monic; ``D*(s*, tau*) = P* + Q* e^{-s* tau*}``.
        """
        import sympy as sp

        t = sp.nsimplify(time_scale) if isinstance(time_scale, float) else sp.sympify(time_scale)
        x = sp.Symbol("s_star")
        p, q = self.to_sympy()
        n = self.degree_p
        lead = sp.Rational(Fraction(self.p[-1]).numerator, Fraction(self.p[-1]).denominator)
        pn = sp.Poly(sp.expand(p.as_expr().subs(p.gens[0], x / t) * t**n / lead), x)
        qn = sp.Poly(sp.expand(q.as_expr().subs(q.gens[0], x / t) * t**n / lead), x) if self.q else sp.Poly(0, x)
        return pn, qn

    def describe(self) -> str:
        """The quasi-polynomial as text (coefficients rounded for display)."""
        v = self.variable
        return f"P({v}) = {_format_poly(self.p, v)};  Q({v}) = {_format_poly(self.q, v)}"

    def to_dict(self) -> dict[str, object]:
        return {
            "variable": self.variable,
            "P_ascending": [float(c) for c in self.p],
            "Q_ascending": [float(c) for c in self.q],
            "P_exact": [str(c) for c in self.p],
            "Q_exact": [str(c) for c in self.q],
            "degree_P": self.degree_p,
            "degree_Q": self.degree_q,
        }


# ---------------------------------------------------------------------- the model
@dataclass(frozen=True)
class FeedbackCharacteristic:
    """P and ``Q / g`` of a vehicle with a given feedback channel (any gain).

    ``D(s, tau) = P(s) + g Q1(s) e^{-s tau}`` with P monic; see the module docstring.

    Attributes
    ----------
    parameters : SeatQuarterCarParameters
    sensor, actuator : str
    p : tuple of Fraction
        P, ascending powers of s.
    q_per_gain : tuple of Fraction
        ``Q1 = Q / g``, ascending powers of s (units of 1/g: m/N or s m/N).
    """

    parameters: SeatQuarterCarParameters
    sensor: str
    actuator: str
    p: tuple
    q_per_gain: tuple

    def at_gain(self, g) -> CharacteristicQuasiPolynomial:
        """The quasi-polynomial for gain `g` (N/m, or N s/m for velocity sensors)."""
        return CharacteristicQuasiPolynomial(p=self.p, q=ex.scale(self.q_per_gain, ex.exact(g)))

    def time_scale(self):
        """``T = sqrt(m_p / k1)`` as an exact sympy number, s."""
        import sympy as sp

        ratio = Fraction(ex.exact(self.parameters.m_p)) / Fraction(ex.exact(self.parameters.k1))
        return sp.sqrt(sp.Rational(ratio.numerator, ratio.denominator))

    def normalized_gain(self, g):
        """The paper's ``g1``: ``g / k1`` (displacement) or ``g / (k1 T)`` (velocity sensor)."""
        k1 = self.parameters.k1
        if "velocity" not in PAPER_SENSORS[self.sensor]:
            return g / k1
        return g / (k1 * float(self.time_scale()))


def feedback_characteristic(parameters: SeatQuarterCarParameters = SeatQuarterCarParameters(), *,
                            sensor: str = "wheel_displacement",
                            actuator: str = "body_wheel") -> FeedbackCharacteristic:
    """Exact P and Q/g for a vehicle and feedback channel (cached).

    Parameters
    ----------
    parameters : SeatQuarterCarParameters
    sensor : str
        One of :data:`tdsuspension.models.paper.PAPER_SENSORS`.
    actuator : str
        One of :data:`tdsuspension.models.paper.PAPER_ACTUATORS`.

    Returns
    -------
    FeedbackCharacteristic

    Examples
    --------
    >>> fc = feedback_characteristic()
    >>> len(fc.p) - 1, len(fc.q_per_gain) - 1          # deg P, deg Q
    (6, 4)
    >>> fc.q_per_gain[:2]                              # double root of Q at s = 0
    (0, 0)
    """
    check_instance("parameters", parameters, SeatQuarterCarParameters)
    check_choice("sensor", sensor, PAPER_SENSORS)
    check_choice("actuator", actuator, PAPER_ACTUATORS)
    return _feedback_characteristic(parameters, sensor, actuator)


@lru_cache(maxsize=256)
def _feedback_characteristic(parameters: SeatQuarterCarParameters, sensor: str,
                             actuator: str) -> FeedbackCharacteristic:
    exact = plant_characteristic(seat_quarter_car(parameters, channel=paper_channel(sensor=sensor,
                                                                                  actuator=actuator)))
    return FeedbackCharacteristic(parameters=parameters, sensor=sensor, actuator=actuator,
                                  p=exact.p, q_per_gain=exact.q_per_gain)


def characteristic_quasi_polynomial(model) -> CharacteristicQuasiPolynomial:
    """``D(s, tau) = P(s) + Q(s) e^{-s tau}`` of a loop with one active channel (P monic, exact; Eq. 9).

    Parameters
    ----------
    model : Plant or an adapter carrying one (the paper's ``VehicleModel``)
        Vehicle and feedback channel; the channel's gain enters Q, its delay is not used.

    Returns
    -------
    CharacteristicQuasiPolynomial

    Examples
    --------
    >>> from tdsuspension.paper import VehicleModel
    >>> d = characteristic_quasi_polynomial(VehicleModel().with_feedback(g=1000.0))
    >>> d.degree_p, d.degree_q
    (6, 4)
    """
    return plant_quasi_polynomial(as_plant(model, argument="model"))


def symbolic_characteristic(*, sensor: str = "wheel_displacement", actuator: str = "body_wheel"):
    """P* and Q* in the paper's dimensionless groups, derived from Eq. (6)-(8).

    The dimensionless equations (time ``t* = t / T``, ``T = sqrt(m_p/k1)``) are, in matrix
    form, ``M* x'' + C* x' + K* x = -g1 b (d + v' d/dt*) x(t* - tau*)`` with
    ``M* = diag(1, 1/gamma1, 1/gamma2)``,
    ``K* = [[1, -1, 0], [-1, 1 + kappa1, -kappa1], [0, -kappa1, kappa1 + kappa2]]`` and
    ``C*`` built like K* from ``zeta1`` (seat) and ``zeta2 sqrt(kappa1)`` (suspension;
    the printed Eq. (7)-(8) drop the ``sqrt(kappa1)``). Multiplying the rows by
    ``1, gamma1, gamma2`` gives the paper's Eq. (6)-(8).

    Parameters
    ----------
    sensor, actuator : str
        The feedback channel. For velocity sensors ``g1 = g / (k1 T)``.

    Returns
    -------
    (sympy.Poly, sympy.Poly, dict)
        ``P*``, ``Q*`` in the symbol ``s_star`` with coefficients in the symbols, and the
        symbols by name (``zeta1, zeta2, gamma1, gamma2, kappa1, kappa2, g1``).
    """
    import sympy as sp

    check_choice("sensor", sensor, PAPER_SENSORS)
    check_choice("actuator", actuator, PAPER_ACTUATORS)
    names = ("zeta1", "zeta2", "gamma1", "gamma2", "kappa1", "kappa2", "g1")
    z1, z2, ga1, ga2, ka1, ka2, g1 = sym = sp.symbols(names, positive=True)
    g1 = sp.Symbol("g1", real=True)
    symbols = dict(zip(names, sym[:-1] + (g1,)))
    s, e = sp.symbols("s_star E")
    zs = z2 * sp.sqrt(ka1)
    m = sp.diag(1, 1 / ga1, 1 / ga2)
    c = sp.Matrix([[z1, -z1, 0], [-z1, z1 + zs, -zs], [0, -zs, zs]])
    k = sp.Matrix([[1, -1, 0], [-1, 1 + ka1, -ka1], [0, -ka1, ka1 + ka2]])
    plant = seat_quarter_car(channel=paper_channel(sensor=sensor, actuator=actuator))
    row = plant.matrices.sensors[0]                  # [velocities; displacements] of [x_p, x_s, x_u]
    d_row, v_row = tuple(float(x) for x in row[3:]), tuple(float(x) for x in row[:3])
    b = sp.Matrix([sp.nsimplify(float(x)) for x in plant.matrices.B[:, plant.actuator_names.index(
        plant.channels[0].actuator)]])
    sensor_row = sp.Matrix([[sp.nsimplify(d_row[i]) + s * sp.nsimplify(v_row[i]) for i in range(3)]])
    z = m * s**2 + c * s + k - g1 * e * b * sensor_row
    det = sp.expand(z.det(method="berkowitz") * ga1 * ga2)
    p = sp.Poly(det.subs(e, 0), s)
    q = sp.Poly(sp.expand(det.coeff(e, 1)), s)
    return p, q, symbols


# ---------------------------------------------------------------------- any plant
def _exact_det(matrix) -> Fraction:
    """Determinant of a square matrix of rationals by exact Gaussian elimination."""
    a = [[Fraction(x) for x in row] for row in matrix]
    n = len(a)
    det = Fraction(1)
    for col in range(n):
        pivot = next((r for r in range(col, n) if a[r][col] != 0), None)
        if pivot is None:
            return Fraction(0)
        if pivot != col:
            a[col], a[pivot] = a[pivot], a[col]
            det = -det
        det *= a[col][col]
        inv = 1 / a[col][col]
        for r in range(col + 1, n):
            factor = a[r][col] * inv
            if factor:
                row_c, row_r = a[col], a[r]
                for c in range(col, n):
                    row_r[c] -= factor * row_c[c]
    return det


def _integer_det(matrix) -> int:
    """Determinant of a square integer matrix by Bareiss' fraction-free elimination."""
    a = [list(row) for row in matrix]
    n = len(a)
    sign, previous = 1, 1
    for k in range(n - 1):
        if a[k][k] == 0:
            swap = next((r for r in range(k + 1, n) if a[r][k] != 0), None)
            if swap is None:
                return 0
            a[k], a[swap] = a[swap], a[k]
            sign = -sign
        pivot, row_k = a[k][k], a[k]
        for i in range(k + 1, n):
            row_i = a[i]
            lead = row_i[k]
            for j in range(k + 1, n):
                row_i[j] = (row_i[j] * pivot - lead * row_k[j]) // previous
        previous = pivot
    return sign * a[n - 1][n - 1] if n else 1


def _integer_interpolate(ys) -> tuple:
    """The integer-coefficient polynomial (ascending) with values `ys` at x = 0, 1, ..., N,
    exactly (Newton's forward differences, scaled by N! to stay in integers)."""
    n = len(ys) - 1
    differences, row = [], list(ys)
    for _ in range(n + 1):
        differences.append(row[0])
        row = [b - a for a, b in zip(row, row[1:])]
    total = math.factorial(n)
    poly = [0] * (n + 1)
    basis = [1]                                   # x (x - 1) ... (x - j + 1)
    for j, delta in enumerate(differences):
        weight = delta * (total // math.factorial(j))
        for k, c in enumerate(basis):
            poly[k] += weight * c
        basis = [0] + basis
        for k in range(len(basis) - 1):
            basis[k] -= j * basis[k + 1]
    out = []
    for c in poly:
        value, rest = divmod(c, total)
        if rest:
            raise ArithmeticError("the interpolated polynomial has non-integer coefficients")
        out.append(value)
    return ex.trim(out)


def _interpolate(xs, ys) -> tuple:
    """The polynomial (ascending coefficients) through the points, exactly (Newton form)."""
    n = len(xs)
    coef = [Fraction(y) for y in ys]
    for j in range(1, n):
        for i in range(n - 1, j - 1, -1):
            coef[i] = (coef[i] - coef[i - 1]) / (xs[i] - xs[i - j])
    poly = (coef[-1],)
    for i in range(n - 2, -1, -1):
        poly = ex.add(ex.mul(poly, (-Fraction(xs[i]), Fraction(1))), (coef[i],))
    return ex.trim(poly)


#: Largest degree ``2 n`` of ``det Z(s)`` (n degrees of freedom) whose exact characteristic
#: is formed. Beyond it the exact determinants and Sturm sequences grow past minutes and the
#: coefficients past the floating range (a 50-mass chain's ``P(0)`` is about 1e340), so such
#: loops are decided in floating point: the spectral method and the argument principle.
MAX_EXACT_DEGREE = 24


def exact_characteristic_allowed(plant) -> bool:
    """Whether the plant is small enough for its exact characteristic (``2 n <= MAX_EXACT_DEGREE``)."""
    return 2 * int(plant.n_dof) <= MAX_EXACT_DEGREE


def check_exact_size(plant) -> None:
    """Refuse, before any work, an exact characteristic of degree above :data:`MAX_EXACT_DEGREE`."""
    if not exact_characteristic_allowed(plant):
        raise ParameterError(
            f"model {plant.name!r} with {plant.n_dof} degrees of freedom is not allowed for the exact "
            f"characteristic: its degree 2n = {2 * plant.n_dof} is above {MAX_EXACT_DEGREE} "
            "(tdsuspension.stability.characteristic.MAX_EXACT_DEGREE); such loops are decided by the spectral "
            "method and the argument principle (analyze_stability, screen_loops)")


@dataclass(frozen=True)
class PlantCharacteristic:
    """P and ``Q / g`` of a plant's delayed channel (any gain), exact.

    ``D(s, tau) = P(s) + g Q1(s) e^{-s tau}`` with ``P = det(M s^2 + C s + K) / det M``
    (monic) and ``Q1 = -(d + s v)^T adj(M s^2 + C s + K) b / det M`` for the channel's
    actuator column b and sensor rows d (displacements) and v (velocities).
    """

    channel: str
    p: tuple
    q_per_gain: tuple

    def at_gain(self, g) -> CharacteristicQuasiPolynomial:
        """The quasi-polynomial for gain `g` (N/m, or N s/m for velocity sensors)."""
        return CharacteristicQuasiPolynomial(p=self.p, q=ex.scale(self.q_per_gain, ex.exact(g)))


def _active_channel(plant, channel: str | None):
    from ..plant import Plant

    if not isinstance(plant, Plant):
        raise ParameterError(f"plant = {plant!r} is not allowed: must be a Plant")
    if not plant.channels:
        raise ParameterError(f"model {plant.name!r} is not allowed: it has no delayed feedback channel")
    if channel is None:
        active = [c for c in plant.channels if c.gain != 0]
        if len(plant.channels) == 1:
            return plant.channels[0]
        if len(active) > 1:
            raise ParameterError(
                f"model {plant.name!r} with {len(active)} active delayed channels "
                f"({', '.join(c.name for c in active)}) is not allowed here: the exact analysis "
                "takes one channel; set the other gains to 0")
        if not active:
            raise ParameterError(f"channel is not allowed to be left out for model {plant.name!r}: "
                                 f"name one of {', '.join(plant.channel_names)}")
        return active[0]
    check_choice("channel", channel, plant.channel_names)
    chosen = next(c for c in plant.channels if c.name == channel)
    others = [c.name for c in plant.channels if c.name != channel and c.gain != 0]
    if others:
        raise ParameterError(f"channel = {channel!r} is not allowed alone: the channels "
                             f"{', '.join(others)} have nonzero gains (the exact analysis takes one)")
    return chosen


def plant_characteristic(plant, *, channel: str | None = None) -> PlantCharacteristic:
    """Exact P and Q/g of one delayed channel of any plant.

    The determinants are evaluated exactly at ``2n + 1`` integer points and interpolated
    (both have degree at most 2n); ``(d + s v)^T adj(Z0) b = det Z0 - det(Z0 - b (d + s
    v)^T)`` by the matrix-determinant lemma.

    Parameters
    ----------
    plant : Plant
    channel : str, optional
        The channel's name (default the plant's only channel, or its only one with a
        nonzero gain); the other channels must have zero gain.

    Returns
    -------
    PlantCharacteristic

    Raises
    ------
    ParameterError
        For a plant above :data:`MAX_EXACT_DEGREE` (refused before any work).
    """
    chosen = _active_channel(plant, channel)
    check_exact_size(plant)
    m = plant.exact_matrices(outputs=False)
    n = plant.n_dof
    b = [row[plant.actuator_names.index(chosen.actuator)] for row in m.B]
    sensor = m.sensors[plant.channel_names.index(chosen.name)]
    d, v = sensor[n:], sensor[:n]
    # one integer scale for every entry of Z(x) and Z(x) - b (d + x v)^T: fraction-free
    # determinants of integers, det Z = det(L Z) / L^n
    entries = [x for mat in (m.M, m.C, m.K) for row in mat for x in row]
    entries += [bi * dj for bi in b for dj in (*d, *v)]
    scale = math.lcm(*(Fraction(x).denominator for x in entries))
    integer = lambda mat: [[int(Fraction(x) * scale) for x in row] for row in mat]  # noqa: E731
    mi, ci, ki = integer(m.M), integer(m.C), integer(m.K)
    bd = integer([[bi * dj for dj in d] for bi in b])
    bv = integer([[bi * vj for vj in v] for bi in b])
    det_z, det_zb = [], []
    for x in range(2 * n + 1):
        z = [[mi[i][j] * x * x + ci[i][j] * x + ki[i][j] for j in range(n)] for i in range(n)]
        det_z.append(_integer_det(z))
        zb = [[z[i][j] - bd[i][j] - x * bv[i][j] for j in range(n)] for i in range(n)]
        det_zb.append(_integer_det(zb))
    # det(L Z(x)) has integer coefficients; P = det Z / det M
    denominator = scale ** n * _exact_det(m.M)
    p = tuple(Fraction(c) / denominator for c in _integer_interpolate(det_z))
    # D = det(Z0 - g e b c^T)/det M = P + g e (det(Z0 - b c^T) - det Z0)/det M
    q = tuple(Fraction(c) / denominator for c in ex.sub(_integer_interpolate(det_zb), _integer_interpolate(det_z)))
    norm = lambda poly: tuple(  # noqa: E731 - ints where exact, for readable output
        int(x) if Fraction(x).denominator == 1 else Fraction(x) for x in poly)
    return PlantCharacteristic(channel=chosen.name, p=norm(p), q_per_gain=norm(q))


def plant_quasi_polynomial(plant, *, channel: str | None = None) -> CharacteristicQuasiPolynomial:
    """``P(s) + Q(s) e^{-s tau}`` of a plant's delayed channel at its gain (exact)."""
    chosen = _active_channel(plant, channel)
    return plant_characteristic(plant, channel=chosen.name).at_gain(chosen.gain)
