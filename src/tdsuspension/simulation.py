"""Time simulation of the delayed loop: the paper's "linear function equivalent excitation".

The closed loop is the delay-differential equation (see :mod:`tdsuspension.model`)

``Xdot(t) = A X(t) + B f(t) + E x_r(t)``,  ``f(t) = g * y_m(t - tau)``,  ``y_m = c . X``.

Method (Section 4.1 of the paper, made exact where the paper is vague)
----------------------------------------------------------------------
Time is divided into steps of length ``h``; on each step ``[t_k, t_k+1]`` every input
(road ``x_r`` and actuator force ``f``) is replaced by the linear function through its
values at the two ends (the paper's ``g(x) = l_a x + l_b``). The linear system is then
advanced *exactly* over the step (first-order hold): with ``u = [f, x_r]`` and
``B_in = [B, E]``,

``X_k+1 = Phi X_k + Gamma0 u_k + Gamma1 u_k+1``,

where ``Phi = e^{A h}`` and ``Gamma0``, ``Gamma1`` come from one matrix exponential of
the augmented matrix ``[[A, B_in, 0], [0, 0, I], [0, 0, 0]] h`` (blocks ``F1``, ``F2`` of
its first block row give ``Gamma0 = F1 - F2/h``, ``Gamma1 = F2/h``). This is neither
Euler nor a Runge-Kutta method: the only approximation is the piecewise-linear input,
so the global error is ``O(h^2)`` (fitted in the tests).

The delayed signal ``y_m(t_k+1 - tau)`` is interpolated from the stored history of
``y_m`` and its derivative ``ydot_m = c . Xdot`` by cubic Hermite interpolation on the
step that contains ``t_k+1 - tau``, so ``tau`` need not be a multiple of ``h``. When
``tau < h`` that step is the current one: its right end ``X_k+1`` is unknown, but it is
linear in ``f_k+1`` (``X_k+1 = P_k + Gamma1_f f_k+1``), so the implicit step is solved
exactly as a scalar linear equation. ``tau = 0`` is the same formula with the delayed
point at the new node.

Where the actuator force is formed
----------------------------------
At every node the force is ``f = limit(g * y_m(t - tau) + k . X(t) + k_r x_r(t))``
(:class:`ForceLaw`): an optional instantaneous linear state feedback ``k`` (LQR, skyhook,
backstepping are of this form), an optional road feed-forward ``k_r`` and an optional
limiter (saturation ``|f| <= force_limit``, or a semi-active device that may only
dissipate). Without a limiter ``k`` is folded into the system
matrix (``A + B k^T``), which keeps the step exact; with a limiter the instantaneous part
stays in the force, and the new node's force solves the scalar equation
``f = limit(alpha + beta f)`` (exact for saturation). Controllers (issue 5) only have
to build a :class:`ForceLaw`.

Batching and divergence
-----------------------
One call simulates a whole swarm of ``(g, tau)`` pairs that share the vehicle, the road,
the step and the discretisation (the matrices and the road's contribution are computed
once). The inner loop is compiled with numba (see ``benchmarks/bench_simulation.py``:
without it the batch floor of 2e7 particle-steps/s is not reached). A particle whose
state leaves ``|X_i| <= divergence_limit`` (or stops being finite) is stopped and flagged
(``diverged``, ``diverged_at``); its samples after that time are zero, never overflow or
NaN. Divergence in a finite run is a symptom, not a proof: the analytic stability
analysis is :mod:`tdsuspension.stability`.

References
----------
The paper's Section 4.1 (Eq. 13-14) and Eq. (5) for the state space.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ._validation import check_array, check_choice, check_real
from .errors import ParameterError
from .model import OUTPUTS, STATE_NAMES, VehicleModel
from .road import Road

__all__ = [
    "ForceLaw",
    "History",
    "Discretisation",
    "Simulator",
    "SimulationResult",
    "simulate",
    "discretise",
    "steady_state_response",
    "DEFAULT_DIVERGENCE_LIMIT",
]

#: Default bound on every state component (m, m/s) beyond which a particle is diverged.
DEFAULT_DIVERGENCE_LIMIT = 1.0e3

_N = 6  # state dimension


# ---------------------------------------------------------------------------------------
# building blocks
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class ForceLaw:
    """How the actuator force is formed:
    ``f = limit(g * y_m(t - tau) + state_gain . X(t) + road_gain * x_r(t))``.

    Parameters
    ----------
    state_gain : array_like, shape (6,)
        Instantaneous linear state feedback ``k`` in the order of
        :data:`tdsuspension.model.STATE_NAMES` (N per m/s for velocities, N per m for
        displacements). Default: none.
    force_limit : float
        Saturation ``|f| <= force_limit``, N (> 0; default ``inf``, no limit).
    dissipative_only : bool
        Semi-active device: the force is set to zero whenever it would put power into the
        suspension (``f * (b . qdot) > 0`` with ``b`` the actuator direction), as in a
        clipped skyhook damper.
    road_gain : float
        Feed-forward of the road displacement under the wheel, N/m (default 0). A state
        feedback designed in road-relative coordinates (``x - x_r``, e.g. LQR on the tyre
        deflection) needs it; it passes through the limiter with the rest of the force
        and, being linear in ``x_r``, keeps the first-order hold exact.

    Examples
    --------
    >>> ForceLaw().is_linear
    True
    >>> ForceLaw(force_limit=2000.0).is_linear
    False
    """

    state_gain: np.ndarray = field(default_factory=lambda: np.zeros(_N))
    force_limit: float = math.inf
    dissipative_only: bool = False
    road_gain: float = 0.0

    def __post_init__(self) -> None:
        k = np.array(check_array("state_gain", self.state_gain, ndim=1), dtype=float)
        if k.shape != (_N,):
            raise ParameterError(
                f"state_gain has {k.size} entries, which is not allowed: must have {_N} "
                f"(one per state: {', '.join(STATE_NAMES)})"
            )
        k.setflags(write=False)
        object.__setattr__(self, "state_gain", k)
        limit = self.force_limit
        if not (isinstance(limit, (int, float)) and not isinstance(limit, bool) and limit == math.inf):
            limit = check_real("force_limit", limit, positive=True)
        object.__setattr__(self, "force_limit", float(limit))
        object.__setattr__(self, "dissipative_only", bool(self.dissipative_only))
        object.__setattr__(self, "road_gain", float(check_real("road_gain", self.road_gain)))

    @property
    def is_linear(self) -> bool:
        """True if the law has no limiter (then the state feedback is folded into A)."""
        return self.force_limit == math.inf and not self.dissipative_only

    def to_dict(self) -> dict[str, object]:
        return {"state_gain": self.state_gain.tolist(),
                "force_limit": None if self.force_limit == math.inf else self.force_limit,
                "dissipative_only": self.dissipative_only, "road_gain": self.road_gain}


def _numeric_derivative(function: Callable, t: np.ndarray) -> np.ndarray:
    step = 1e-6 * max(1.0, float(np.max(np.abs(t)))) if t.size else 1e-6
    return (np.asarray(function(t + step), float) - np.asarray(function(t - step), float)) / (2 * step)


@dataclass(frozen=True, eq=False)
class History:
    """The state ``X(t)`` for ``t <= 0`` (the delayed loop needs it up to ``-tau``).

    Parameters
    ----------
    function : callable, optional
        ``function(t) -> X`` for an array of times ``t <= 0`` (shape (n,)) returning an
        array of shape (n, 6) (state order of :data:`~tdsuspension.model.STATE_NAMES`).
        Default: rest (``X = 0``).
    derivative : callable, optional
        ``derivative(t) -> Xdot`` of the same shape; default: central differences of
        `function` (step ``1e-6`` s).
    initial : array_like, shape (6,), optional
        ``X(0)`` if it differs from ``function(0)`` (a jump at the start).

    Examples
    --------
    >>> History.constant([0, 0, 0, 0, 0, 0.01]).sample(np.array([-0.5, 0.0]))[0][:, 5].tolist()
    [0.01, 0.01]
    """

    function: Callable | None = None
    derivative: Callable | None = None
    initial: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.function is not None and not callable(self.function):
            raise ParameterError("history function is not allowed: must be callable")
        if self.derivative is not None and not callable(self.derivative):
            raise ParameterError("history derivative is not allowed: must be callable")
        if self.initial is not None:
            x0 = np.array(check_array("initial", self.initial, ndim=1), dtype=float)
            if x0.shape != (_N,):
                raise ParameterError(f"initial has {x0.size} entries, which is not allowed: must have {_N}")
            x0.setflags(write=False)
            object.__setattr__(self, "initial", x0)

    @classmethod
    def rest(cls) -> "History":
        """The vehicle at rest before t = 0 (the default)."""
        return cls()

    @classmethod
    def constant(cls, state) -> "History":
        """A constant state for ``t <= 0`` (e.g. a displaced wheel released at t = 0)."""
        x = np.array(check_array("state", state, ndim=1), dtype=float)
        if x.shape != (_N,):
            raise ParameterError(f"state has {x.size} entries, which is not allowed: must have {_N}")
        return cls(function=lambda t: np.broadcast_to(x, (np.size(t), _N)).copy(),
                   derivative=lambda t: np.zeros((np.size(t), _N)))

    @property
    def is_rest(self) -> bool:
        return self.function is None and self.initial is None

    def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(X, Xdot)`` at times ``t <= 0``, each of shape (n, 6)."""
        t = np.asarray(t, dtype=float)
        if self.function is None:
            return np.zeros((t.size, _N)), np.zeros((t.size, _N))
        x = np.asarray(self.function(t), dtype=float)
        dx = np.asarray(self.derivative(t) if self.derivative is not None
                        else _numeric_derivative(self.function, t), dtype=float)
        for name, a in (("history function", x), ("history derivative", dx)):
            if a.shape != (t.size, _N):
                raise ParameterError(
                    f"{name} returned shape {a.shape}, which is not allowed: must be ({t.size}, {_N})"
                )
            if not np.all(np.isfinite(a)):
                raise ParameterError(f"{name} returned a non-finite value, which is not allowed")
        return x, dx

    def initial_state(self) -> np.ndarray:
        if self.initial is not None:
            return np.array(self.initial)
        return self.sample(np.array([0.0]))[0][0]

    def to_dict(self) -> dict[str, object]:
        return {"rest": self.is_rest,
                "initial": None if self.initial is None else self.initial.tolist()}


@dataclass(frozen=True, eq=False)
class Discretisation:
    """First-order-hold matrices of ``Xdot = A X + B f + E x_r`` for a step ``dt``.

    ``X_k+1 = Phi X_k + Gamma0 [f_k, r_k] + Gamma1 [f_k+1, r_k+1]`` exactly when the
    inputs are linear on the step. Columns of ``Gamma0``/``Gamma1``: force, road.
    """

    dt: float
    A: np.ndarray
    Phi: np.ndarray
    Gamma0: np.ndarray
    Gamma1: np.ndarray


_DISCRETISATIONS: dict[bytes, Discretisation] = {}


def discretise(A: np.ndarray, B: np.ndarray, E: np.ndarray, dt: float) -> Discretisation:
    """First-order-hold discretisation by one matrix exponential (see the module docstring).

    Parameters
    ----------
    A : ndarray, shape (n, n)
    B, E : ndarray, shape (n,)
        Force and road input columns.
    dt : float
        Step, s.

    Returns
    -------
    Discretisation
    """
    from scipy.linalg import expm

    dt = check_real("dt", dt, positive=True)
    A, B, E = (np.ascontiguousarray(v, dtype=float) for v in (A, B, E))
    key = A.tobytes() + B.tobytes() + E.tobytes() + np.float64(dt).tobytes()
    if key in _DISCRETISATIONS:     # an optimiser rebuilds the same simulator many times
        return _DISCRETISATIONS[key]
    n = A.shape[0]
    b_in = np.column_stack([B, E])
    m = b_in.shape[1]
    big = np.zeros((n + 2 * m, n + 2 * m))
    big[:n, :n] = A
    big[:n, n:n + m] = b_in
    big[n:n + m, n + m:] = np.eye(m)
    e = expm(big * dt)
    phi = e[:n, :n]
    f1 = e[:n, n:n + m]
    f2 = e[:n, n + m:] / dt  # the second block integrates s * u'(s); u' = (u1 - u0)/dt
    result = Discretisation(dt=dt, A=A.copy(), Phi=phi, Gamma0=f1 - f2, Gamma1=f2)
    if len(_DISCRETISATIONS) > 256:
        _DISCRETISATIONS.clear()
    _DISCRETISATIONS[key] = result
    return result


# ---------------------------------------------------------------------------------------
# the compiled inner loop
# ---------------------------------------------------------------------------------------
_KERNEL = None


def _particle_loop(phi, g0, g1, road_term, road, c, ca, cb, ce, kgain, bv, has_k, f_lo, f_hi,
                   limited, dissipative, g, m, w0, w1, w2, w3, y, yd, x_init, offset, limit,
                   save_every, states, forces, fold, out_c, out_d, out_f, outputs, road_gain=0.0):
    """One particle over the whole run; returns the diverging node or -1.

    Written with scalars (unrolled 6-vectors) so that the state stays in registers: with
    small arrays the compiler must assume they alias the history buffers, which halves
    the speed. ``a``/``b`` are the force columns of Gamma0/Gamma1, ``q`` the new state
    for a zero new force, ``X_new = q + b f_new``.
    """
    phi00, phi01, phi02, phi03, phi04, phi05 = (phi[0, 0], phi[0, 1], phi[0, 2], phi[0, 3], phi[0, 4], phi[0, 5])
    phi10, phi11, phi12, phi13, phi14, phi15 = (phi[1, 0], phi[1, 1], phi[1, 2], phi[1, 3], phi[1, 4], phi[1, 5])
    phi20, phi21, phi22, phi23, phi24, phi25 = (phi[2, 0], phi[2, 1], phi[2, 2], phi[2, 3], phi[2, 4], phi[2, 5])
    phi30, phi31, phi32, phi33, phi34, phi35 = (phi[3, 0], phi[3, 1], phi[3, 2], phi[3, 3], phi[3, 4], phi[3, 5])
    phi40, phi41, phi42, phi43, phi44, phi45 = (phi[4, 0], phi[4, 1], phi[4, 2], phi[4, 3], phi[4, 4], phi[4, 5])
    phi50, phi51, phi52, phi53, phi54, phi55 = (phi[5, 0], phi[5, 1], phi[5, 2], phi[5, 3], phi[5, 4], phi[5, 5])
    a0, a1, a2, a3, a4, a5 = g0[0], g0[1], g0[2], g0[3], g0[4], g0[5]
    b0, b1, b2, b3, b4, b5 = g1[0], g1[1], g1[2], g1[3], g1[4], g1[5]
    c0, c1, c2, c3, c4, c5 = c[0], c[1], c[2], c[3], c[4], c[5]
    d0, d1, d2, d3, d4, d5 = ca[0], ca[1], ca[2], ca[3], ca[4], ca[5]
    k0, k1, k2, k3, k4, k5 = kgain[0], kgain[1], kgain[2], kgain[3], kgain[4], kgain[5]
    v0, v1, v2, v3, v4, v5 = bv[0], bv[1], bv[2], bv[3], bv[4], bv[5]
    # derivatives of y, ydot, k.X and the actuator's power rate with respect to f_new
    c_b = c0 * b0 + c1 * b1 + c2 * b2 + c3 * b3 + c4 * b4 + c5 * b5
    d_b = d0 * b0 + d1 * b1 + d2 * b2 + d3 * b3 + d4 * b4 + d5 * b5 + cb
    k_b = k0 * b0 + k1 * b1 + k2 * b2 + k3 * b3 + k4 * b4 + k5 * b5
    v_b = v0 * b0 + v1 * b1 + v2 * b2 + v3 * b3 + v4 * b4 + v5 * b5
    x0, x1, x2, x3, x4, x5 = x_init[0], x_init[1], x_init[2], x_init[3], x_init[4], x_init[5]
    f = 0.0
    n_steps = road_term.shape[0]
    save_count = 0
    for n in range(n_steps + 1):
        if n == 0:
            q0, q1, q2, q3, q4, q5 = x0, x1, x2, x3, x4, x5
            cgy = 0.0
            cag = cb
            kg = 0.0
            bg = 0.0
        else:
            q0 = (((phi00 * x0 + phi01 * x1) + (phi02 * x2 + phi03 * x3))
                  + ((phi04 * x4 + phi05 * x5) + (a0 * f + road_term[n - 1, 0])))
            q1 = (((phi10 * x0 + phi11 * x1) + (phi12 * x2 + phi13 * x3))
                  + ((phi14 * x4 + phi15 * x5) + (a1 * f + road_term[n - 1, 1])))
            q2 = (((phi20 * x0 + phi21 * x1) + (phi22 * x2 + phi23 * x3))
                  + ((phi24 * x4 + phi25 * x5) + (a2 * f + road_term[n - 1, 2])))
            q3 = (((phi30 * x0 + phi31 * x1) + (phi32 * x2 + phi33 * x3))
                  + ((phi34 * x4 + phi35 * x5) + (a3 * f + road_term[n - 1, 3])))
            q4 = (((phi40 * x0 + phi41 * x1) + (phi42 * x2 + phi43 * x3))
                  + ((phi44 * x4 + phi45 * x5) + (a4 * f + road_term[n - 1, 4])))
            q5 = (((phi50 * x0 + phi51 * x1) + (phi52 * x2 + phi53 * x3))
                  + ((phi54 * x4 + phi55 * x5) + (a5 * f + road_term[n - 1, 5])))
            cgy = c_b
            cag = d_b
            kg = k_b
            bg = v_b
        cy = ((c0 * q0 + c1 * q1) + (c2 * q2 + c3 * q3)) + (c4 * q4 + c5 * q5)
        cay = (((d0 * q0 + d1 * q1) + (d2 * q2 + d3 * q3)) + ((d4 * q4 + d5 * q5) + ce * road[n]))
        # the delayed measurement at t_n - tau: cubic Hermite on the step [jj, jj + 1]
        jj = offset + n - m - 1
        if m >= 1:
            yv = w0 * y[jj] + w1 * yd[jj] + w2 * y[jj + 1] + w3 * yd[jj + 1]
            by = 0.0
        else:  # tau < dt: the step's right end is the new node, linear in f_new
            yv = w0 * y[jj] + w1 * yd[jj] + w2 * cy + w3 * cay
            by = w2 * cgy + w3 * cag
        # ---- the actuator force: f_new = limit(alpha + beta * f_new) ----
        alpha = g * yv + road_gain * road[n]
        beta = g * by
        if has_k:
            alpha += k0 * q0 + k1 * q1 + k2 * q2 + k3 * q3 + k4 * q4 + k5 * q5
            beta += kg
        den = 1.0 - beta
        if not den > 0.0:
            return n
        f = alpha / den
        if limited:
            if f > f_hi:
                f = f_hi
            elif f < f_lo:
                f = f_lo
        if dissipative:
            rate = v0 * q0 + v1 * q1 + v2 * q2 + v3 * q3 + v4 * q4 + v5 * q5 + bg * f
            if f * rate > 0.0:
                f = 0.0
        if n > 0:
            x0 = q0 + b0 * f
            x1 = q1 + b1 * f
            x2 = q2 + b2 * f
            x3 = q3 + b3 * f
            x4 = q4 + b4 * f
            x5 = q5 + b5 * f
        if not (abs(x0) <= limit and abs(x1) <= limit and abs(x2) <= limit
                and abs(x3) <= limit and abs(x4) <= limit and abs(x5) <= limit):
            return n
        y[offset + n] = cy + cgy * f
        yd[offset + n] = cay + cag * f
        if save_count == 0:
            s = n // save_every
            states[s, 0] = x0
            states[s, 1] = x1
            states[s, 2] = x2
            states[s, 3] = x3
            states[s, 4] = x4
            states[s, 5] = x5
            # total actuator force (with the state feedback folded into A) and outputs
            ft = f + (fold[0] * x0 + fold[1] * x1 + fold[2] * x2 + fold[3] * x3
                      + fold[4] * x4 + fold[5] * x5)
            forces[s] = ft
            for o in range(out_c.shape[0]):
                outputs[o, s] = (out_c[o, 0] * x0 + out_c[o, 1] * x1 + out_c[o, 2] * x2
                                 + out_c[o, 3] * x3 + out_c[o, 4] * x4 + out_c[o, 5] * x5
                                 + out_d[o] * ft + out_f[o] * road[n])
        save_count += 1
        if save_count == save_every:
            save_count = 0
    return -1


def _batch_loop(phi, g0, g1, road_term, road, c, ca, cb, ce, kgain, bv, has_k, f_lo, f_hi,
                limited, dissipative, gains, lags, weights, y, yd, x0, offset, limit,
                save_every, states, forces, diverged, fold, out_c, out_d, out_f, outputs,
                road_gain=0.0):
    for p in range(gains.shape[0]):
        diverged[p] = _particle(phi, g0, g1, road_term, road, c, ca, cb, ce, kgain, bv, has_k,
                                f_lo, f_hi, limited, dissipative, gains[p], lags[p],
                                weights[p, 0], weights[p, 1], weights[p, 2], weights[p, 3],
                                y[p], yd[p], x0[p], offset, limit, save_every, states[p],
                                forces[p], fold, out_c, out_d, out_f, outputs[p], road_gain)
    return 0


_particle = _particle_loop


def _kernel():
    """Compile (once, cached on disk) and return the batched first-order-hold loop.

    Single-threaded on purpose: on a 2-core machine numba's thread pool competes with
    the BLAS threads of the surrounding numpy code and costs milliseconds per call, more
    than a whole 40-particle run (see ``benchmarks/bench_simulation.py``).
    """
    global _KERNEL, _particle
    if _KERNEL is not None:
        return _KERNEL
    import numba

    _particle = numba.njit(cache=True)(_particle_loop)
    _KERNEL = numba.njit(cache=True)(_batch_loop)
    return _KERNEL


def _hermite_weights(frac: np.ndarray, dt: float) -> np.ndarray:
    """Weights of (y_j, yd_j, y_j+1, yd_j+1) at local coordinate ``s = 1 - frac``."""
    s = 1.0 - frac
    h00 = 2 * s**3 - 3 * s**2 + 1
    h10 = s**3 - 2 * s**2 + s
    h01 = -2 * s**3 + 3 * s**2
    h11 = s**3 - s**2
    return np.column_stack([h00, h10 * dt, h01, h11 * dt])


def _lags(tau: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """``tau/dt = m + frac`` with integer m >= 0 and 0 <= frac < 1 (snapped near integers)."""
    ratio = tau / dt
    nearest = np.round(ratio)
    snap = np.abs(ratio - nearest) <= 1e-9 * np.maximum(1.0, ratio)
    ratio = np.where(snap, nearest, ratio)
    m = np.floor(ratio)
    return m.astype(np.int64), ratio - m


# ---------------------------------------------------------------------------------------
# results
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Time histories of a batch of simulations sharing one time grid.

    Attributes
    ----------
    time : ndarray, shape (n,)
        Sample times, s.
    g, tau : ndarray, shape (p,)
        Feedback gain (N/m for the paper's sensor) and delay (s) of each particle.
    states : ndarray, shape (p, n, 6)
        State in the order of :data:`~tdsuspension.model.STATE_NAMES`.
    actuator_force : ndarray, shape (p, n)
        Total actuator force f, N.
    road : ndarray, shape (n,)
        Road displacement x_r, m.
    outputs : dict of str -> ndarray, shape (p, n)
        The requested outputs of :data:`~tdsuspension.model.OUTPUTS`.
    diverged : ndarray of bool, shape (p,)
        True where the run was stopped because the state left the divergence limit.
    diverged_at : ndarray, shape (p,)
        Time of divergence, s (``inf`` where the run completed).
    valid_samples : ndarray of int, shape (p,)
        Number of leading samples that were computed (the rest are zero).
    dt : float
        Integration step, s.
    """

    time: np.ndarray
    g: np.ndarray
    tau: np.ndarray
    states: np.ndarray
    actuator_force: np.ndarray
    road: np.ndarray
    outputs: dict[str, np.ndarray]
    diverged: np.ndarray
    diverged_at: np.ndarray
    valid_samples: np.ndarray
    dt: float
    save_every: int = 1
    model: VehicleModel | None = None
    road_input: Road | None = None
    force_law: ForceLaw | None = None

    @property
    def stable(self) -> np.ndarray:
        """True where the run stayed bounded (the complement of :attr:`diverged`)."""
        return ~self.diverged

    @property
    def n_particles(self) -> int:
        return int(self.g.size)

    @property
    def duration(self) -> float:
        return float(self.time[-1])

    def __getitem__(self, name: str) -> np.ndarray:
        check_choice("output", name, self.outputs)
        return self.outputs[name]

    def output(self, name: str, particle: int = 0) -> np.ndarray:
        """One output of one particle, shape (n,)."""
        return self[name][particle]

    def window(self, settle: float = 0.0, until: float | None = None) -> np.ndarray:
        """Boolean mask of the samples with ``settle <= t <= until``."""
        settle = check_real("settle", settle, nonnegative=True)
        end = self.duration if until is None else check_real("until", until)
        if settle > self.duration:
            raise ParameterError(
                f"settle = {settle!r} is not allowed: must be <= the duration {self.duration!r} s"
            )
        tol = 1e-9 * self.dt
        return (self.time >= settle - tol) & (self.time <= end + tol)

    def to_dict(self, *, series: bool = False) -> dict[str, object]:
        out: dict[str, object] = {
            "n_particles": self.n_particles,
            "dt": self.dt,
            "duration": self.duration,
            "samples": int(self.time.size),
            "g": self.g.tolist(),
            "tau": self.tau.tolist(),
            "stable": self.stable.tolist(),
            "diverged_at": [None if not d else float(t) for d, t in zip(self.diverged, self.diverged_at)],
        }
        if self.model is not None:
            out["model"] = self.model.to_dict()
        if self.road_input is not None:
            out["road"] = self.road_input.to_dict()
        if series:
            out["time"] = self.time.tolist()
            out["road_displacement"] = self.road.tolist()
            out["outputs"] = {k: v.tolist() for k, v in self.outputs.items()}
        return out


# ---------------------------------------------------------------------------------------
# the simulator
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class Simulator:
    """A prepared simulation: vehicle, road, grid and force law; :meth:`run` takes the swarm.

    Everything that does not depend on ``(g, tau)`` (the first-order-hold matrices, the
    road samples and their contribution to every step) is computed once, so that an
    optimiser can call :meth:`run` once per iteration with all its particles.

    Parameters
    ----------
    model : VehicleModel
        Vehicle, sensor and actuator (its feedback's ``g``/``tau`` are the defaults of
        :meth:`run`).
    road : Road
        Road input.
    duration : float
        Simulated time, s (rounded up to a whole number of steps).
    dt : float
        Step, s (default 1e-3).
    history : History, optional
        State for ``t <= 0`` (default rest).
    force_law : ForceLaw, optional
        Instantaneous state feedback and limiter (default: the pure delayed feedback).
    save_every : int
        Keep every `save_every`-th node (default 1: all).
    divergence_limit : float
        Bound on every state component, m or m/s (default 1e3).
    outputs : sequence of str
        Outputs to compute from the states (default all of
        :data:`~tdsuspension.model.OUTPUTS`).
    """

    model: VehicleModel
    road: Road
    duration: float
    dt: float = 1e-3
    history: History = field(default_factory=History)
    force_law: ForceLaw = field(default_factory=ForceLaw)
    save_every: int = 1
    divergence_limit: float = DEFAULT_DIVERGENCE_LIMIT
    outputs: tuple[str, ...] = OUTPUTS

    def __post_init__(self) -> None:
        if not isinstance(self.model, VehicleModel):
            raise ParameterError("model is not allowed: must be a VehicleModel")
        if not isinstance(self.road, Road):
            raise ParameterError(f"road = {self.road!r} is not allowed: must be a Road")
        if not isinstance(self.history, History):
            raise ParameterError("history is not allowed: must be a History")
        if not isinstance(self.force_law, ForceLaw):
            raise ParameterError("force_law is not allowed: must be a ForceLaw")
        dt = check_real("dt", self.dt, positive=True)
        duration = check_real("duration", self.duration, positive=True)
        if duration < dt:
            raise ParameterError(f"duration = {duration!r} is not allowed: must be >= dt = {dt!r}")
        object.__setattr__(self, "dt", float(dt))
        object.__setattr__(self, "duration", float(duration))
        object.__setattr__(self, "save_every", check_real("save_every", self.save_every, integer=True, low=1))
        object.__setattr__(self, "divergence_limit",
                           float(check_real("divergence_limit", self.divergence_limit, positive=True)))
        outputs = (self.outputs,) if isinstance(self.outputs, str) else tuple(self.outputs)
        for name in outputs:
            check_choice("output", name, OUTPUTS)
        object.__setattr__(self, "outputs", outputs)

    # ----------------------------------------------------------------- shared, computed once
    @cached_property
    def n_steps(self) -> int:
        return int(math.ceil(self.duration / self.dt - 1e-9))

    @cached_property
    def node_time(self) -> np.ndarray:
        return np.arange(self.n_steps + 1) * self.dt

    @cached_property
    def _system(self):
        ss = self.model.state_space
        k = self.force_law.state_gain
        folded = self.force_law.is_linear
        a = ss.A + np.outer(ss.B, k) if folded else ss.A
        return ss, a, folded

    @cached_property
    def discretisation(self) -> Discretisation:
        ss, a, _ = self._system
        return discretise(a, ss.B, ss.E, self.dt)

    @cached_property
    def road_samples(self) -> np.ndarray:
        if self.road.has_spectrum:   # a sum of sinusoids: sampled without a sine per node
            r = self.road.sinusoids().sample_uniform(self.n_steps + 1, self.dt)
        else:
            r = np.asarray(self.road.displacement(self.node_time), dtype=float)
        if r.shape != self.node_time.shape or not np.all(np.isfinite(r)):
            raise ParameterError("road is not allowed: its displacement must be finite at every node")
        return r

    @cached_property
    def _road_term(self) -> np.ndarray:
        d = self.discretisation
        r = self.road_samples
        term = np.outer(r[:-1], d.Gamma0[:, 1]) + np.outer(r[1:], d.Gamma1[:, 1])
        return np.ascontiguousarray(term)

    # ----------------------------------------------------------------- the swarm
    def run(self, g=None, tau=None) -> SimulationResult:
        """Simulate every particle ``(g[i], tau[i])``.

        Parameters
        ----------
        g : float or array_like, shape (p,), optional
            Feedback gains (default: the model's), broadcast against `tau`.
        tau : float or array_like, shape (p,), optional
            Delays, s, >= 0 (default: the model's).

        Returns
        -------
        SimulationResult
            Arrays have a leading particle axis even for a single pair.

        Raises
        ------
        ParameterError
            For non-finite gains, negative delays or shapes that do not broadcast.
        """
        fb = self.model.feedback
        g = np.atleast_1d(check_array("g", fb.g if g is None else g, ndim=None)).astype(float)
        tau = np.atleast_1d(check_array("tau", fb.tau if tau is None else tau, ndim=None)).astype(float)
        if g.ndim != 1 or tau.ndim != 1:
            raise ParameterError("g and tau are not allowed as multi-dimensional arrays: must be 1-D")
        if np.any(tau < 0):
            raise ParameterError(f"tau = {float(tau[tau < 0][0])!r} is not allowed: must be >= 0")
        try:
            g, tau = np.broadcast_arrays(g, tau)
        except ValueError:
            raise ParameterError(
                f"g has {g.size} and tau {tau.size} values, which is not allowed: "
                "they must have the same length (or one of them length 1)"
            ) from None
        g = np.ascontiguousarray(g, dtype=float)
        tau = np.ascontiguousarray(tau, dtype=float)
        n_particles = g.size
        dt = self.dt
        ss, a_kernel, folded = self._system
        d = self.discretisation
        law = self.force_law

        lags, frac = _lags(tau, dt)
        weights = np.ascontiguousarray(_hermite_weights(frac, dt))
        offset = int(lags.max()) + 1 if n_particles else 1
        c = ss.sensor
        ca = a_kernel.T @ c
        cb = float(c @ ss.B)
        ce = float(c @ ss.E)

        # history nodes -offset .. 0
        t_hist = -dt * np.arange(offset, -1, -1, dtype=float)
        x_hist, xd_hist = self.history.sample(t_hist)
        x0 = self.history.initial_state()
        total = offset + self.n_steps + 1
        y = np.zeros((n_particles, total))
        yd = np.zeros((n_particles, total))
        y[:, :offset] = x_hist[:-1] @ c
        yd[:, :offset] = xd_hist[:-1] @ c

        n_save = self.n_steps // self.save_every + 1
        states = np.zeros((n_particles, n_save, _N))
        forces = np.zeros((n_particles, n_save))
        diverged = np.full(n_particles, -1, dtype=np.int64)
        kgain = np.zeros(_N) if folded else np.array(law.state_gain)
        bv = np.concatenate([self.model.actuator_vector, np.zeros(3)])
        limit = law.force_limit
        fold = np.array(law.state_gain) if folded else np.zeros(_N)
        rows = [ss.output_index(name) for name in self.outputs]
        out_c = np.ascontiguousarray(ss.C[rows].reshape(len(rows), _N))
        out_d = np.ascontiguousarray(ss.D[rows])
        out_f = np.ascontiguousarray(ss.F[rows])
        out = np.zeros((n_particles, len(rows), n_save))
        if n_particles:
            _kernel()(d.Phi, np.ascontiguousarray(d.Gamma0[:, 0]), np.ascontiguousarray(d.Gamma1[:, 0]),
                      self._road_term, self.road_samples, c, np.ascontiguousarray(ca), cb, ce,
                      kgain, bv, bool(np.any(kgain != 0)), -limit, limit, limit != math.inf,
                      law.dissipative_only, g, lags, weights, y, yd,
                      np.ascontiguousarray(np.broadcast_to(x0, (n_particles, _N))), offset,
                      self.divergence_limit, self.save_every, states, forces, diverged,
                      fold, out_c, out_d, out_f, out, law.road_gain)

        is_div = diverged >= 0
        node_of_sample = np.arange(n_save) * self.save_every
        valid = np.where(is_div, np.searchsorted(node_of_sample, np.where(is_div, diverged, 0)), n_save)
        time = node_of_sample * dt
        road = self.road_samples[node_of_sample]
        # outputs were formed in the loop, Y = C X + D f + F x_r (samples after a divergence
        # stay exactly zero)
        outputs = {name: out[:, k, :] for k, name in enumerate(self.outputs)}
        return SimulationResult(
            time=time, g=g, tau=tau, states=states, actuator_force=forces, road=road,
            outputs=outputs, diverged=is_div,
            diverged_at=np.where(is_div, diverged * dt, np.inf), valid_samples=valid.astype(np.int64),
            dt=dt, save_every=self.save_every, model=self.model, road_input=self.road,
            force_law=law,
        )


def simulate(model: VehicleModel, road: Road, *, duration: float, dt: float = 1e-3, g=None,
             tau=None, history: History | None = None, force_law: ForceLaw | None = None,
             save_every: int = 1, divergence_limit: float = DEFAULT_DIVERGENCE_LIMIT,
             outputs: Sequence[str] = OUTPUTS) -> SimulationResult:
    """Simulate the delayed loop for one or many ``(g, tau)`` pairs (first-order hold).

    Parameters
    ----------
    model : VehicleModel
        Vehicle, sensor and actuator; its feedback's ``g``/``tau`` are the defaults.
    road : Road
        Road input ``x_r(t)``.
    duration : float
        Simulated time, s.
    dt : float
        Step, s (default 1e-3).
    g, tau : float or array_like, shape (p,), optional
        Gains and delays of the swarm (broadcast against each other).
    history : History, optional
        State before t = 0 (default rest).
    force_law : ForceLaw, optional
        Instantaneous state feedback and limiter (default none).
    save_every : int
        Keep every `save_every`-th node.
    divergence_limit : float
        Bound on each state component, m or m/s.
    outputs : sequence of str
        Outputs to compute.

    Returns
    -------
    SimulationResult

    Examples
    --------
    >>> from tdsuspension import VehicleModel
    >>> from tdsuspension.road import HarmonicRoad
    >>> res = simulate(VehicleModel(), HarmonicRoad(), duration=2.0, g=[0.0, 3000.0], tau=0.5)
    >>> res.states.shape, res.stable.tolist()
    ((2, 2001, 6), [True, True])
    """
    sim = Simulator(model=model, road=road, duration=duration, dt=dt,
                    history=History() if history is None else history,
                    force_law=ForceLaw() if force_law is None else force_law,
                    save_every=save_every, divergence_limit=divergence_limit, outputs=tuple(outputs))
    return sim.run(g, tau)


def steady_state_response(model: VehicleModel, road: Road, t, *,
                          outputs: Sequence[str] = OUTPUTS) -> dict[str, np.ndarray]:
    """Exact steady-state outputs for a road that is a sum of sinusoids.

    ``y(t) = sum_i a_i |H(w_i)| sin(w_i t + phi_i + arg H(w_i))`` with ``H`` the transfer
    function of :func:`tdsuspension.frequency.transfer_function` (delay factor
    ``e^{-i w tau}``). Meaningful only for a stable closed loop.

    Parameters
    ----------
    model : VehicleModel
    road : Road
        A road with ``has_spectrum`` (harmonic, multisine, random).
    t : array_like, shape (n,)
        Times, s.
    outputs : sequence of str

    Returns
    -------
    dict of str -> ndarray, shape (n,)
    """
    from .frequency import transfer_function

    lines = road.sinusoids()
    t = np.asarray(t, dtype=float)
    h = transfer_function(model, lines.omega, outputs)
    arg = np.multiply.outer(t, lines.omega) + lines.phase
    result = {}
    for name in outputs:
        hz = h[name] * lines.amplitude
        # a |H| sin(wt + phi + arg H) = Im(a H e^{i(wt+phi)})
        result[name] = np.sin(arg) @ hz.real + np.cos(arg) @ hz.imag
    return result
