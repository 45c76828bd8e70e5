"""Exact discretisation of a linear system with held inputs, and the per-particle
interpolation weights of the delayed signal (see ``docs/simulation.md``)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validation import check_choice, check_real
from .kernels import _kernel

__all__ = ["HOLDS", "Discretisation", "discretise"]

_N = 6  # state dimension of the paper's model

#: Input holds: how ``u = [f, x_r]`` is represented on each step (see the module docstring).
HOLDS = ("linear", "cubic")

@dataclass(frozen=True, eq=False)
class Discretisation:
    """Exact step of ``Xdot = A X + B f + E x_r`` for inputs held on the step.

    ``X_k+1 = Phi X_k + Gamma0 u_k + Gamma1 u_k+1 + Gamma0_dot udot_k + Gamma1_dot udot_k+1``
    exactly when the inputs ``u = [f, x_r]`` are linear (``hold="linear"``; then
    ``Gamma0_dot = Gamma1_dot = 0``) or the cubic Hermite polynomial of their values and
    rates at both ends (``hold="cubic"``) on the step. Columns: force, road.
    """

    dt: float
    A: np.ndarray
    Phi: np.ndarray
    Gamma0: np.ndarray
    Gamma1: np.ndarray
    Gamma0_dot: np.ndarray | None = None
    Gamma1_dot: np.ndarray | None = None
    hold: str = "linear"

    def __post_init__(self) -> None:
        for name in ("Gamma0_dot", "Gamma1_dot"):
            if getattr(self, name) is None:
                object.__setattr__(self, name, np.zeros_like(self.Gamma0))


_DISCRETISATIONS: dict[bytes, Discretisation] = {}


def discretise(A: np.ndarray, B: np.ndarray, E: np.ndarray, dt: float, *,
               hold: str = "linear") -> Discretisation:
    """Hold matrices of the step by one matrix exponential (see the module docstring).

    With ``M = [[A, B_in, 0, .., 0], [0, 0, I, .., 0], .., [0, .., 0, I], [0, .., 0]]`` (one
    block row per power of ``s`` in the held input), the first block row of ``e^{M dt}`` is
    ``[Phi, F_1, .., F_p+1]`` with ``F_j+1 = int_0^dt e^{A (dt - s)} B_in s^j / j! ds``.
    A held input ``u(s) = sum_j u^(j) s^j / j!`` then contributes ``sum_j F_j+1 u^(j)``,
    and the Gammas are these sums written in the end values (and rates) of ``u``:

    * linear (p = 1): ``Gamma0 = F1 - F2/h``, ``Gamma1 = F2/h``;
    * cubic Hermite (p = 3): ``Gamma0 = F1 - 6 F3/h^2 + 12 F4/h^3``,
      ``Gamma1 = 6 F3/h^2 - 12 F4/h^3``, ``Gamma0_dot = F2 - 4 F3/h + 6 F4/h^2``,
      ``Gamma1_dot = -2 F3/h + 6 F4/h^2`` (from the Taylor coefficients of the Hermite
      basis ``1 - 3 s^2 + 2 s^3``, ``s - 2 s^2 + s^3``, ``3 s^2 - 2 s^3``, ``s^3 - s^2`` in
      ``s = t/h``).

    Parameters
    ----------
    A : ndarray, shape (n, n)
    B, E : ndarray, shape (n,)
        Force and road input columns.
    dt : float
        Step h, s.
    hold : {"linear", "cubic"}
        Input hold (default the paper's linear one).

    Returns
    -------
    Discretisation
    """
    from scipy.linalg import expm

    dt = check_real("dt", dt, positive=True)
    check_choice("hold", hold, HOLDS)
    A, B, E = (np.ascontiguousarray(v, dtype=float) for v in (A, B, E))
    key = A.tobytes() + B.tobytes() + E.tobytes() + np.float64(dt).tobytes() + hold.encode()
    if key in _DISCRETISATIONS:     # an optimiser rebuilds the same simulator many times
        return _DISCRETISATIONS[key]
    n = A.shape[0]
    b_in = np.column_stack([B, E])
    m = b_in.shape[1]
    powers = 1 if hold == "linear" else 3
    size = n + (powers + 1) * m
    big = np.zeros((size, size))
    big[:n, :n] = A
    big[:n, n:n + m] = b_in
    for j in range(powers):
        start = n + j * m
        big[start:start + m, start + m:start + 2 * m] = np.eye(m)
    e = expm(big * dt)
    phi = e[:n, :n]
    F = [e[:n, n + j * m:n + (j + 1) * m] for j in range(powers + 1)]   # F[j] = F_j+1
    h = dt
    if hold == "linear":
        result = Discretisation(dt=dt, A=A.copy(), Phi=phi, Gamma0=F[0] - F[1] / h, Gamma1=F[1] / h)
    else:
        result = Discretisation(
            dt=dt, A=A.copy(), Phi=phi,
            Gamma0=F[0] - 6.0 * F[2] / h**2 + 12.0 * F[3] / h**3,
            Gamma1=6.0 * F[2] / h**2 - 12.0 * F[3] / h**3,
            Gamma0_dot=F[1] - 4.0 * F[2] / h + 6.0 * F[3] / h**2,
            Gamma1_dot=-2.0 * F[2] / h + 6.0 * F[3] / h**2,
            hold=hold)
    if len(_DISCRETISATIONS) > 256:
        _DISCRETISATIONS.clear()
    _DISCRETISATIONS[key] = result
    return result


# Hermite bases as polynomials in the local coordinate s (columns: s^0 .. s^5), rows in the
# order y_a, ydot_a, yddot_a, y_b, ydot_b, yddot_b (before scaling by powers of h).
_HERMITE_BASES = {
    "linear": np.array([[1, 0, -3, 2, 0, 0], [0, 1, -2, 1, 0, 0], [0, 0, 0, 0, 0, 0],
                        [0, 0, 3, -2, 0, 0], [0, 0, -1, 1, 0, 0], [0, 0, 0, 0, 0, 0]], dtype=float),
    "cubic": np.array([[1, 0, 0, -10, 15, -6], [0, 1, 0, -6, 8, -3], [0, 0, 0.5, -1.5, 1.5, -0.5],
                       [0, 0, 0, 10, -15, 6], [0, 0, 0, -4, 7, -3], [0, 0, 0, 0.5, -1, 0.5]]),
}


def _prepare(tau: np.ndarray, gains: np.ndarray, dt: float, hold: str,
             d: Discretisation | None = None, b: np.ndarray | None = None):
    """Run :func:`_prepare_loop`: ``(lags, w, v, jumps)``; jump corrections only with `d`, `b`."""
    correct = d is not None and b is not None
    p = tau.shape[0]
    lags = np.empty(p, dtype=np.int64)
    w = np.empty((p, 6))
    v = np.empty((p, 6))
    jumps = np.empty((p, 3, _N if d is None else d.A.shape[0]))
    if not correct:
        a, b, g1, g1d = np.zeros((_N, _N)), np.zeros(_N), np.zeros(_N), np.zeros(_N)
    else:
        a = d.A
        g1, g1d = np.ascontiguousarray(d.Gamma1[:, 0]), np.ascontiguousarray(d.Gamma1_dot[:, 0])
    _kernel("prepare")(np.ascontiguousarray(tau, dtype=float), np.ascontiguousarray(gains, dtype=float),
                       float(dt), _HERMITE_BASES[hold], a, np.ascontiguousarray(b, dtype=float),
                       g1, g1d, correct, lags, w, v, jumps)
    return lags, w, v, jumps


def _interpolation_weights(frac: np.ndarray, dt: float, hold: str) -> tuple[np.ndarray, np.ndarray]:
    """Weights of ``(y, ydot, yddot)`` at both ends of a history step, shape (p, 6) each.

    The delayed point lies at local coordinate ``s = 1 - frac`` of the step. The first
    array gives the value, the second its time derivative. Linear hold: cubic Hermite in
    ``(y, ydot)`` (error ``O(h^4)``, the ``yddot`` weights are zero); cubic hold: quintic
    Hermite in ``(y, ydot, yddot)`` (error ``O(h^6)``, its rate ``O(h^5)``), so that the
    interpolation never limits the hold's ``O(h^4)``.
    """
    frac = np.atleast_1d(np.asarray(frac, dtype=float))
    _, w, v, _ = _prepare(frac * dt, np.zeros(frac.size), dt, hold)
    return w, v


def _jump_correction(d: Discretisation, b: np.ndarray, frac: np.ndarray) -> np.ndarray:
    """What the step containing ``t = tau`` misses per unit jump of ``y_m`` at ``t = 0``.

    The history and the solution meet at ``t = 0`` with jumps ``(D0, D1, D2)`` in
    ``y_m``, ``ydot_m``, ``yddot_m`` (a rest history and a road with ``x_r(0) != 0`` give
    ``D2 != 0``); the delayed force ``g y_m(t - tau)`` carries them to ``t = tau``, inside
    the step ``[t_m, t_m + h]`` at ``s_tau = frac h``, where no hold can follow them. With
    ``h' = h - s_tau`` the exact contribution of the jump polynomial
    ``j(u) = D0 + D1 u + D2 u^2/2`` (``u = s - s_tau > 0``) is
    ``sum_k D_k F_k+1(h')`` (``F_k+1(h') = int_0^h' e^{A (h' - u)} B u^k/k! du``, from the
    exponential of the augmented matrix ``[[A, B, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1], 0]``),
    while the hold represents it through the end values ``Gamma1 j(h') + Gamma1_dot j'(h')``.
    The difference, per unit ``D_k``, is returned; with it the step is exact up to the
    jump of the third derivative, ``O(h^4)`` locally.

    Returns
    -------
    ndarray, shape (p, 3, n)
        Rows: per unit jump of ``y_m``, ``ydot_m``, ``yddot_m`` (the run multiplies by ``g``).
    """
    frac = np.atleast_1d(np.asarray(frac, dtype=float))
    return _prepare(frac * d.dt, np.ones(frac.size), d.dt, d.hold, d, b)[3]


def _lags(tau: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """``tau/dt = m + frac`` with integer m >= 0 and 0 <= frac < 1 (snapped near integers)."""
    ratio = tau / dt
    nearest = np.round(ratio)
    snap = np.abs(ratio - nearest) <= 1e-9 * np.maximum(1.0, ratio)
    ratio = np.where(snap, nearest, ratio)
    m = np.floor(ratio)
    return m.astype(np.int64), ratio - m


