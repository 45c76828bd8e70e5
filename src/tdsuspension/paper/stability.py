"""The paper's stability functions on its own terms: Table 1's parameters, its sensor and
actuator names (Section 3).

The generic layer works on any plant (:func:`tdsuspension.stability.analyze_stability`,
:func:`tdsuspension.stability.screen_loops`); these take a
:class:`~tdsuspension.parameters.VehicleParameters` and the paper's channel names, and run
the same engines on its plant, the ``seat-quarter-car`` preset:

- :func:`feedback_characteristic`: exact P and Q/g of a channel (cached);
- :func:`symbolic_characteristic`: P* and Q* in the paper's dimensionless groups;
- :func:`stable_mask`, :func:`unstable_root_count`: the optimiser's feasibility test for a
  swarm of (g, tau) (:mod:`tdsuspension.stability.gain_engine`);
- :func:`loop_stability`: which test decides a swarm of linear loops with an optional
  state feedback.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from functools import lru_cache

import numpy as np

from .._validation import check_array, check_choice, check_delay, check_gain, check_instance
from ..errors import ParameterError
from ..models.paper import PAPER_ACTUATORS, PAPER_SENSORS, paper_channel, seat_quarter_car
from ..parameters import VehicleParameters
from ..stability import _exact as ex
from ..stability.characteristic import CharacteristicQuasiPolynomial, plant_characteristic
from ..stability.closed_loop import LOOP_METHODS, LoopStability, eigenvalue_stability  # noqa: F401
from ..stability.gain_engine import _GainEngine, characteristic_engine, engine_counts

__all__ = ["FeedbackCharacteristic", "feedback_characteristic", "symbolic_characteristic", "stable_mask",
           "unstable_root_count", "loop_stability"]


@dataclass(frozen=True)
class FeedbackCharacteristic:
    """P and ``Q / g`` of a vehicle with a given feedback channel (any gain).

    ``D(s, tau) = P(s) + g Q1(s) e^{-s tau}`` with P monic; see the module docstring.

    Attributes
    ----------
    parameters : VehicleParameters
    sensor, actuator : str
    p : tuple of Fraction
        P, ascending powers of s.
    q_per_gain : tuple of Fraction
        ``Q1 = Q / g``, ascending powers of s (units of 1/g: m/N or s m/N).
    """

    parameters: VehicleParameters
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


def feedback_characteristic(parameters: VehicleParameters = VehicleParameters(), *,
                            sensor: str = "wheel_displacement",
                            actuator: str = "body_wheel") -> FeedbackCharacteristic:
    """Exact P and Q/g for a vehicle and feedback channel (cached).

    Parameters
    ----------
    parameters : VehicleParameters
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
    check_instance("parameters", parameters, VehicleParameters)
    check_choice("sensor", sensor, PAPER_SENSORS)
    check_choice("actuator", actuator, PAPER_ACTUATORS)
    return _feedback_characteristic(parameters, sensor, actuator)


@lru_cache(maxsize=256)
def _feedback_characteristic(parameters: VehicleParameters, sensor: str,
                             actuator: str) -> FeedbackCharacteristic:
    exact = plant_characteristic(seat_quarter_car(parameters, channel=paper_channel(sensor=sensor,
                                                                                  actuator=actuator)))
    return FeedbackCharacteristic(parameters=parameters, sensor=sensor, actuator=actuator,
                                  p=exact.p, q_per_gain=exact.q_per_gain)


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


def _engine(parameters: VehicleParameters, sensor: str, actuator: str) -> _GainEngine:
    if not isinstance(parameters, VehicleParameters):
        raise ParameterError("parameters is not allowed: must be a VehicleParameters")
    check_choice("sensor", sensor, PAPER_SENSORS)
    check_choice("actuator", actuator, PAPER_ACTUATORS)
    fc = feedback_characteristic(parameters, sensor=sensor, actuator=actuator)
    return characteristic_engine(fc.p, fc.q_per_gain)


def _counts(parameters, g, tau, sensor, actuator):
    """(RHP counts, marginal flags) for broadcast arrays g, tau."""
    check_instance("parameters", parameters, VehicleParameters)
    g = np.asarray(check_gain("g", np.asarray(check_array("g", g))))
    tau = np.asarray(check_delay("tau", np.asarray(check_array("tau", tau))))
    try:
        g, tau = np.broadcast_arrays(g, tau)
    except ValueError:
        raise ParameterError(f"g has shape {g.shape} and tau {tau.shape}, which is not allowed: they "
                             "must have the same shape (or broadcast, e.g. one of them a scalar)",
                             parameter="g", value=g) from None
    return engine_counts(_engine(parameters, sensor, actuator), g, tau)


def unstable_root_count(parameters: VehicleParameters, g, tau, *,
                        sensor: str = "wheel_displacement",
                        actuator: str = "body_wheel") -> np.ndarray:
    """Number of characteristic roots with Re s > 0 for arrays of gains and delays.

    Parameters
    ----------
    parameters : VehicleParameters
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


def stable_mask(parameters: VehicleParameters, g, tau, *, sensor: str = "wheel_displacement",
                actuator: str = "body_wheel") -> np.ndarray:
    """Asymptotic stability of the delayed loop for a whole swarm of (g, tau).

    The feasibility test of the optimiser: exact in the sense of the crossing-delay
    theory (root counts in exact rational arithmetic, floating point only to locate the
    crossing frequencies already counted), vectorised over the swarm, with per-gain
    results cached.

    Parameters
    ----------
    parameters : VehicleParameters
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
    >>> from tdsuspension import VehicleParameters
    >>> stable_mask(VehicleParameters(), [18815.15, -3e5, -3e5], [0.868, 0.001, 0.5]).tolist()
    [True, True, False]
    """
    n, marginal = _counts(parameters, g, tau, sensor, actuator)
    return (n == 0) & ~marginal


def loop_stability(parameters: VehicleParameters, g, tau, *, sensor: str = "wheel_displacement",
                   actuator: str = "body_wheel", state_gain=None) -> LoopStability:
    """Asymptotic stability of ``f = g y_m(t - tau) + k @ X`` for a swarm of ``(g, tau)``.

    Parameters
    ----------
    parameters : VehicleParameters
    g, tau : float or array_like, shape (p,)
        Gains and delays (s, >= 0), broadcast against each other.
    sensor, actuator : str
        The delayed channel of the paper's model (the names of
        :data:`tdsuspension.models.paper.PAPER_SENSORS` and ``PAPER_ACTUATORS``).
    state_gain : array_like, shape (6,), optional
        ``k`` in the order of :data:`~tdsuspension.model.STATE_NAMES` (default none).

    Returns
    -------
    LoopStability

    Raises
    ------
    ParameterError
        For non-finite values, negative delays or shapes that do not broadcast.

    Examples
    --------
    >>> p = VehicleParameters()
    >>> s = loop_stability(p, [18815.15, 1.5e5, 1.5e5], [0.868, 0.04, 0.046])
    >>> s.stable.tolist(), s.unstable_roots.tolist()
    ([True, True, False], [0, 0, 2])
    """
    check_instance("parameters", parameters, VehicleParameters)
    check_choice("sensor", sensor, PAPER_SENSORS)
    check_choice("actuator", actuator, PAPER_ACTUATORS)
    g = np.atleast_1d(check_array("g", g)).astype(float).ravel()
    tau = np.atleast_1d(check_array("tau", tau)).astype(float).ravel()
    try:
        g, tau = (np.array(v) for v in np.broadcast_arrays(g, tau))
    except ValueError:
        raise ParameterError(f"g has {g.size} and tau {tau.size} values, which is not allowed: "
                             "they must have the same length (or one of them length 1)") from None
    if np.any(tau < 0):
        raise ParameterError(f"tau = {float(tau[tau < 0][0])!r} is not allowed: must be >= 0")
    k = np.zeros(6) if state_gain is None else np.asarray(check_array("state_gain", state_gain, ndim=1), float)
    if k.shape != (6,):
        raise ParameterError(f"state_gain has {k.size} entries, which is not allowed: must have 6")
    p = g.size
    if not np.any(k):
        n, marginal = _counts(parameters, g, tau, sensor, actuator)
        return LoopStability(g=g, tau=tau, checked=np.ones(p, dtype=bool), stable=(n == 0) & ~marginal,
                             unstable_roots=n.astype(np.int64), method=("exact",) * p)
    checked = (g == 0) | (tau == 0)
    stable = np.zeros(p, dtype=bool)
    roots = np.full(p, -1, dtype=np.int64)
    if checked.any():
        plant = seat_quarter_car(parameters, channel=paper_channel(sensor=sensor, actuator=actuator))
        m = plant.matrices
        b = np.array(m.B_x[:, plant.actuator_names.index(plant.channels[0].actuator)])
        base = np.array(m.A) + np.outer(b, k)
        channel = np.outer(b, np.array(m.sensors[0]))
        unique, inverse = np.unique(g[checked], return_inverse=True)
        tests = [eigenvalue_stability(base + gain * channel) for gain in unique]
        stable[checked] = np.array([t.stable for t in tests])[inverse]
        roots[checked] = np.array([t.unstable_roots for t in tests])[inverse]
    method = tuple("eigenvalues" if c else "none" for c in checked)
    return LoopStability(g=g, tau=tau, checked=checked, stable=stable, unstable_roots=roots, method=method)
