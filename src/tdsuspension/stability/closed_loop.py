"""Which stability test decides a linear closed loop, for a whole swarm at once.

The actuator force of a *linear* loop (no limiter) is

``f(t) = g * y_m(t - tau) + k . X(t) (+ k_r x_r(t))``

(the simulator's :class:`~tdsuspension.simulation.ForceLaw` without saturation; the road
feed-forward ``k_r`` does not change stability). Its characteristic roots decide
asymptotic stability, and two exact tests cover the loops this package builds:

* ``k = 0`` (the paper's delayed feedback alone, any ``g``, any ``tau >= 0``, including
  the passive ``g = 0``): the crossing-delay analysis of :mod:`.switching`
  (:func:`~tdsuspension.stability.stable_mask`: root counts in exact rational
  arithmetic; Section 3 of the paper);
* ``k != 0`` without delay (``g = 0`` or ``tau = 0``: LQR, skyhook, backstepping): the
  eigenvalues of ``A + B k^T + g B c^T`` (:func:`eigenvalue_stability`).

A delayed channel *together with* an instantaneous state feedback (``k != 0``, ``g != 0``,
``tau > 0``) has a characteristic equation of another form; it is reported as not
checked, never guessed. :func:`loop_stability` applies the right test per particle; the
simulator (:class:`~tdsuspension.simulation.Simulator`) and the controllers
(:meth:`tdsuspension.controllers.Controller.stability`) both use it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._eigenvalues import EIGENVALUE_TOLERANCE, balanced_eigenvalues
from .._validation import check_array, check_choice, check_instance
from ..errors import ParameterError
from ..models.paper import PAPER_ACTUATORS, PAPER_SENSORS, paper_channel, seat_quarter_car
from ..models.paper import SeatQuarterCarParameters

__all__ = ["LoopStability", "EigenvalueStability", "loop_stability", "eigenvalue_stability",
           "EIGENVALUE_TOLERANCE", "LOOP_METHODS"]

#: The tests, by name (the ``method`` of :class:`LoopStability`).
LOOP_METHODS = {
    "exact": "delay stability switches (exact crossing-delay analysis, tdsuspension.stability)",
    "eigenvalues": "eigenvalues of A + B k^T + g B c^T (no delay in the loop)",
    "none": "not checked: a delayed channel with an instantaneous state feedback is not "
            "covered by the analysis",
}


@dataclass(frozen=True, eq=False)
class EigenvalueStability:
    """Eigenvalue test of an undelayed linear loop.

    Attributes
    ----------
    stable : bool
        Every eigenvalue has ``Re < -tol`` with ``tol = EIGENVALUE_TOLERANCE * eps *
        max(1, ||a_b||_1)`` (:data:`EIGENVALUE_TOLERANCE`), ``a_b`` the balanced matrix
        (:func:`scipy.linalg.matrix_balance`, a diagonal similarity, so the eigenvalues are
        the same): a root on the imaginary axis is not asymptotically stable. Balancing
        matters for stiff vehicles, whose raw ``||a||`` can exceed the slowest decay rate
        by 15 orders of magnitude.
    abscissa : float
        Largest real part, 1/s.
    unstable_roots : int
        Eigenvalues with ``Re >= -tol`` (right half-plane or on the axis).
    eigenvalues : ndarray of complex
    """

    stable: bool
    abscissa: float
    unstable_roots: int
    eigenvalues: np.ndarray


def eigenvalue_stability(a) -> EigenvalueStability:
    """Asymptotic stability of ``Xdot = a X`` from the eigenvalues of `a` (square matrix)."""
    a = check_array("a", a, ndim=2)
    if a.shape[0] != a.shape[1]:
        raise ParameterError(f"a has shape {a.shape}, which is not allowed: must be square")
    lam, threshold = balanced_eigenvalues(a)
    bad = int(np.count_nonzero(lam.real >= threshold))
    return EigenvalueStability(stable=bad == 0, abscissa=float(np.max(lam.real)),
                               unstable_roots=bad, eigenvalues=lam)


@dataclass(frozen=True, eq=False)
class LoopStability:
    """The stability of a swarm of linear loops, and how it was decided.

    Attributes
    ----------
    g, tau : ndarray, shape (p,)
        Gains of the delayed channel (N/m, N s/m for velocity sensors) and delays (s).
    checked : ndarray of bool, shape (p,)
        True where a test applies (see the module docstring).
    stable : ndarray of bool, shape (p,)
        Asymptotically stable (every root in ``Re s < 0``); False where not checked.
    unstable_roots : ndarray of int, shape (p,)
        Roots with ``Re s > 0`` (exact count; for the eigenvalue test those with
        ``Re s >= 0`` within its tolerance); -1 where not checked.
    method : tuple of str
        Per particle, a key of :data:`LOOP_METHODS`.
    """

    g: np.ndarray
    tau: np.ndarray
    checked: np.ndarray
    stable: np.ndarray
    unstable_roots: np.ndarray
    method: tuple

    @property
    def refused(self) -> np.ndarray:
        """True where the loop was checked and is not asymptotically stable."""
        return self.checked & ~self.stable

    def to_dict(self) -> dict[str, object]:
        return {"g": self.g.tolist(), "tau": self.tau.tolist(), "checked": self.checked.tolist(),
                "stable": self.stable.tolist(), "unstable_roots": self.unstable_roots.tolist(),
                "method": list(self.method)}


def loop_stability(parameters: SeatQuarterCarParameters, g, tau, *, sensor: str = "wheel_displacement",
                   actuator: str = "body_wheel", state_gain=None) -> LoopStability:
    """Asymptotic stability of ``f = g y_m(t - tau) + k @ X`` for a swarm of ``(g, tau)``.

    Parameters
    ----------
    parameters : SeatQuarterCarParameters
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
    >>> p = SeatQuarterCarParameters()
    >>> s = loop_stability(p, [18815.15, 1.5e5, 1.5e5], [0.868, 0.04, 0.046])
    >>> s.stable.tolist(), s.unstable_roots.tolist()
    ([True, True, False], [0, 0, 2])
    """
    from .gain_engine import _counts

    check_instance("parameters", parameters, SeatQuarterCarParameters)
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
