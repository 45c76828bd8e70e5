"""Time simulation of the delayed loop: the paper's "linear function equivalent excitation".

The closed loop is the delay-differential equation (see :mod:`tdsuspension.model`)

``Xdot(t) = A X(t) + B f(t) + E x_r(t)``,  ``f(t) = g * y_m(t - tau)``,  ``y_m = c . X``.

Method (Section 4.1 of the paper, made exact where the paper is vague)
----------------------------------------------------------------------
Time is divided into steps of length ``h``; on each step ``[t_k, t_k+1]`` every input
``u = [f, x_r]`` (actuator force and road) is replaced by a simple function of its end
data (the *hold*), and the linear system is then advanced *exactly* over the step with
the matrix exponential (``B_in = [B, E]``, ``Phi = e^{A h}``):

* ``hold="linear"`` (the default, and the paper's method): the linear function through
  the end values (the paper's ``g(x) = l_a x + l_b``, a first-order hold),
  ``X_k+1 = Phi X_k + Gamma0 u_k + Gamma1 u_k+1``. Its error is that of linear
  interpolation, global ``O(h^2)``, about ``(omega h)^2 / 12`` of a component at
  ``omega``: the paper's random road needs ``h = 1 ms`` for a relative error of 1e-4.
* ``hold="cubic"``: the cubic Hermite polynomial of the end values *and rates*,
  ``X_k+1 = Phi X_k + Gamma0 u_k + Gamma1 u_k+1 + Gamma0_dot udot_k + Gamma1_dot udot_k+1``;
  global error ``O(h^4)`` (fitted in the tests); the same accuracy with steps about ten
  times longer (10 ms on the paper's random road). The rates: the road's from the road
  object (exact for sums of sinusoids and the bump; central differences for measured
  profiles, whose kinks a hold cannot follow anyway), the force's ``fdot = g ydot_m(t -
  tau)`` from the stored history.

All Gammas come from one exponential of an augmented matrix (:func:`discretise`). This
is neither Euler nor a Runge-Kutta method: the only approximation is the held input.

The delayed signal ``y_m(t_k+1 - tau)`` (and, for the cubic hold, its rate) is
interpolated from the stored history on the step that contains ``t_k+1 - tau``, so
``tau`` need not be a multiple of ``h``: by cubic Hermite interpolation of ``y_m`` and
``ydot_m = c . Xdot`` for the linear hold, by quintic Hermite interpolation of ``y_m``,
``ydot_m`` and ``yddot_m = c . Xddot`` for the cubic hold (errors ``O(h^4)`` and
``O(h^6)``: the interpolation never limits the hold, checked in the tests). When
``tau < h`` that step is the current one: its right end ``X_k+1`` is unknown, but it is
linear in the new force (and its rate), ``X_k+1 = P_k + b f_k+1 (+ e fdot_k+1)``, so the
implicit step is solved exactly as a linear equation (scalar for the linear hold, 2 x 2
for the cubic one). ``tau = 0`` is the same formula with the delayed point at the new node.

The start discontinuity (as jitcdde does, on purpose)
-----------------------------------------------------
The history (``t < 0``) and the solution meet at ``t = 0`` with jumps in ``y_m`` and its
rates: a rest history and a road with ``x_r(0) != 0`` (random phases) make
``yddot_m`` jump. The delayed force carries the jumps to ``t = tau``, inside a step unless
``tau`` is a multiple of ``h``, where no hold can follow them (the cubic hold would drop
to ``O(h^3)``; on the paper's random road its error at 10 ms grows several times). Therefore a
delayed point at ``t <= 0`` is interpolated from the history's side (left limits at
``t = 0``), and the step over ``t = tau`` receives the exact contribution of the jumps
in ``y_m``, ``ydot_m``, ``yddot_m`` (:func:`_jump_correction`); what is left is the jump
of the third rate, ``O(h^4)`` locally.

Where the actuator force is formed
----------------------------------
At every node the force is ``f = limit(g * y_m(t - tau) + k . X(t))`` (:class:`ForceLaw`):
an optional instantaneous linear state feedback ``k`` (LQR, skyhook, backstepping are of
this form) and an optional limiter (saturation ``|f| <= force_limit``, or a semi-active
device that may only dissipate). Without a limiter ``k`` is folded into the system
matrix (``A + B k^T``), which keeps the step exact; with a limiter the instantaneous part
stays in the force, and the new node's force solves ``f = limit(alpha + beta f)``
(exact for saturation; for the cubic hold the 2 x 2 system of ``f`` and ``fdot``).

With a limiter the force is not smooth. The cubic hold then uses the rate of the branch
the force is on at each node: ``fdot = d/dt (g y_m(t - tau) + k . X)`` where the force
passes, ``fdot = 0`` where it is saturated or switched off (a constant). This is exact
(``O(h^4)``) on every step that does not switch branch; a step that does (a kink of a
saturating force, a jump of a dissipative-only one) has the local error of any fixed-step
hold, the same order for both holds (tested: the cubic hold is never less accurate than
the linear one). The start-discontinuity correction is applied when the force at the
node before ``t = tau`` passed the limiter (a saturated force carries no jump).
Controllers (issue 5) only have to build a :class:`ForceLaw`.

Batching and speed
------------------
One call simulates a whole swarm of ``(g, tau)`` pairs that share the vehicle, the road,
the step and the hold matrices (the matrices and the road's contribution are computed
once). The inner loops are compiled with numba and single-threaded (see
``benchmarks/bench_simulation.py``): the delayed signal lives in a ring buffer, the
outputs are formed in a streaming pass per particle, and nothing in a run calls a
multi-threaded BLAS (its thread hand-off costs milliseconds on a loaded 2-core machine).

Stability first, divergence only as a safety net
------------------------------------------------
A finite run cannot tell a stable loop from a slowly growing unstable one (a loop just
past a critical delay grows by a few percent per second and stays "bounded" for a long
time). So, before anything is simulated, the closed loop of every particle is checked by
the analysis where it applies (``check_stability=True``, the default;
:func:`tdsuspension.stability.loop_stability`): the exact crossing-delay test for the
delayed channel alone (the paper's loop, any ``g``, ``tau``), the eigenvalues for an
undelayed state feedback. A particle that is not asymptotically stable is *not
simulated*: ``simulated`` is False, its samples are zero and every metric is ``inf``.
A limiter (saturation, semi-active) or a delayed channel together with a state feedback
is not covered; there ``stability_checked`` is False and the controller layer
(:meth:`tdsuspension.controllers.Controller.stability`) decides.

The numerical guard stays as a safety net and is reported separately (``diverged``,
``diverged_at``, :attr:`SimulationResult.bounded`): a particle whose state leaves
``|X_i| <= divergence_limit`` (or stops being finite) is stopped; its samples after that
time are zero, never overflow or NaN. The bound is relative to the input,
``DIVERGENCE_FACTOR`` (1e6) times the largest of ``|x_r|``, ``|xdot_r|`` at the nodes and
of the history's states, so that it does not depend on the units or the size of the road
(a stable loop's response is a bounded multiple of its input).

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
from .limits import MAX_SIMULATION_BYTES, MAX_SIMULATION_STEPS
from .model import OUTPUTS, STATE_NAMES, VehicleModel, check_delay, check_gain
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
    "DIVERGENCE_FACTOR",
    "RESOLUTION",
    "check_step",
    "HOLDS",
]

#: The safety net's default bound on every state component, relative to the input: a
#: particle is stopped as diverged when ``|X_i|`` exceeds this factor times the largest
#: of ``|x_r|``, ``|xdot_r|`` (at the nodes) and the history's states (m, m/s).
DIVERGENCE_FACTOR = 1.0e6

_N = 6  # state dimension


# ---------------------------------------------------------------------------------------
# building blocks
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class ForceLaw:
    """How the actuator force is formed:
    ``f = limit(g * y_m(t - tau) + state_gain @ X(t) + road_gain * x_r(t))``.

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
        deflection) needs it; it passes through the limiter with the rest of the force and,
        being linear in ``x_r``, keeps the hold exact (the cubic hold uses ``road_gain * xdot_r``
        as its rate).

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

    @classmethod
    def equilibrium(cls, model: VehicleModel, road_displacement: float, *,
                    force_law: "ForceLaw | None" = None) -> "History":
        """At rest, in static equilibrium on a road at height `road_displacement` (m).

        At rest the velocities vanish and the force is constant, ``f = g y_m + k . X +
        k_r x_r`` with only the displacement parts of the sensor and of ``k``; the
        displacements solve ``(K - b (g d + k_d)^T) q = (k3 e_u + b k_r) x_r``. For the
        paper's loop this is ``x_u = x_r``, ``x_s = x_p = (1 - g/k2) x_r`` (the actuator
        holds the body against the suspension spring; passive: every mass at ``x_r``). A
        saturated force is held at its limit. Default history of a measured profile (see
        :class:`Simulator`).

        Raises
        ------
        ParameterError
            If the static problem is singular (no equilibrium).
        """
        if not isinstance(model, VehicleModel):
            raise ParameterError("model is not allowed: must be a VehicleModel")
        x_r = float(check_real("road_displacement", road_displacement))
        law = _NO_LAW if force_law is None else force_law
        d, _ = model.sensor_rows
        b = model.actuator_vector
        k_d = law.state_gain[3:]
        g = model.feedback.g
        stiffness = model.stiffness_matrix - np.outer(b, g * d + k_d)
        rhs = (model.road_vector + b * law.road_gain) * x_r
        try:
            q = np.linalg.solve(stiffness, rhs)
        except np.linalg.LinAlgError:
            raise ParameterError("the static equilibrium is not allowed here: the static stiffness "
                                 "with the feedback is singular (no equilibrium)") from None
        force = float((g * d + k_d) @ q + law.road_gain * x_r)
        if abs(force) > law.force_limit:
            force = math.copysign(law.force_limit, force)
            q = np.linalg.solve(model.stiffness_matrix, b * force + model.road_vector * x_r)
        return cls.constant(np.concatenate([np.zeros(3), q]))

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

    def second_derivative(self, t: np.ndarray) -> np.ndarray:
        """``Xddot`` at times ``t <= 0``, shape (n, 6), by central differences.

        Of `derivative` (step ``1e-6`` s) if it is given, else second differences of
        `function` (step ``1e-4`` s). The cubic hold interpolates the delayed signal from
        its value and first two rates (see :func:`simulate`).
        """
        t = np.asarray(t, dtype=float)
        if self.function is None:
            return np.zeros((t.size, _N))
        if self.derivative is not None:
            ddx = _numeric_derivative(self.derivative, t)
        else:
            step = 1e-4 * max(1.0, float(np.max(np.abs(t)))) if t.size else 1e-4
            f = self.function
            ddx = (np.asarray(f(t + step), float) - 2.0 * np.asarray(f(t), float)
                   + np.asarray(f(t - step), float)) / step**2
        ddx = np.asarray(ddx, dtype=float)
        if ddx.shape != (t.size, _N) or not np.all(np.isfinite(ddx)):
            raise ParameterError("history second derivative is not allowed: must be finite, "
                                 f"of shape ({t.size}, {_N})")
        return ddx

    def initial_state(self) -> np.ndarray:
        if self.initial is not None:
            return np.array(self.initial)
        return self.sample(np.array([0.0]))[0][0]

    def to_dict(self) -> dict[str, object]:
        return {"rest": self.is_rest,
                "initial": None if self.initial is None else self.initial.tolist()}


#: Input holds: how ``u = [f, x_r]`` is represented on each step (see the module docstring).
HOLDS = ("linear", "cubic")

#: The step must resolve the road: ``omega_max * dt <= RESOLUTION`` for its fastest
#: component (at least 2 pi steps per period; the linear hold's error there is about
#: ``(omega dt)^2 / 12``, 8 %, the cubic hold's 0.1 %). A coarser step would alias the
#: excitation and is refused.
RESOLUTION = 1.0

_REST = History()
_NO_LAW = ForceLaw()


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


# ---------------------------------------------------------------------------------------
# the compiled inner loops
# ---------------------------------------------------------------------------------------
_KERNELS: dict[str, Callable] = {}

# rows of the packed coefficient matrix handed to the kernel (shape (_N_ROWS, 6))
_ROW_G0, _ROW_G1, _ROW_D0, _ROW_D1 = 6, 7, 8, 9   # force columns of Gamma0/1, Gamma0/1_dot
_ROW_C, _ROW_CA, _ROW_K, _ROW_KA, _ROW_V, _ROW_FOLD, _ROW_CAA = 10, 11, 12, 13, 14, 15, 16
_N_ROWS = 17


def _particle_loop(rows, scalars, flags, road_term, road, road_rate, g, m, w, v, jump,
                   y_hist, ring, x_init, states, scratch, forces):
    """One particle over the whole run; returns the diverging node or -1.

    Written with scalars (unrolled 6-vectors) so that the state stays in registers: with
    small arrays the compiler must assume they alias the history buffers, which halves
    the speed. The new state is ``X_new = q + b f_new + e fdot_new`` (``b``, ``e``: force
    columns of Gamma1 and Gamma1_dot; ``e = 0`` for the linear hold). The measured signal
    ``y_m`` and its first two rates live in a ring buffer ``ring`` (3, L) (L a power of
    two, at least the longest lag + 2 nodes), so the history costs no memory traffic.
    ``w``/``v``: weights of ``(y, ydot, yddot)`` at both ends of the history step for the
    delayed value and its rate. ``y_hist`` (3, offset + 1): the history's ``(y, ydot,
    yddot)`` at the nodes -offset .. 0 (the last column: the left limits at t = 0).
    ``jump`` (3, 6): what the step from node m to m + 1 (it contains t = tau) adds per unit
    jump of ``y``, ``ydot``, ``yddot`` at t = 0 (see :func:`_jump_correction`); applied if
    the force at node m passed the limiter (a saturated force carries no jump). ``flags``:
    has_k, limited, dissipative, cubic, offset, save_every, keep_states, outputs wanted;
    ``scalars``: see :class:`_KernelData`.
    """
    has_k = flags[0] != 0
    limited = flags[1] != 0
    dissipative = flags[2] != 0
    cubic = flags[3] != 0
    offset = flags[4]
    save_every = flags[5]
    keep_states = flags[6] != 0
    for_outputs = flags[7] != 0             # the outputs pass needs the states in `scratch`
    cb, ce, kb, ke, f_lo, f_hi, limit, cab, cae = (scalars[0], scalars[1], scalars[2], scalars[3],
                                                   scalars[4], scalars[5], scalars[6], scalars[7],
                                                   scalars[8])
    road_gain = scalars[9]
    phi00, phi01, phi02, phi03, phi04, phi05 = rows[0, 0], rows[0, 1], rows[0, 2], rows[0, 3], rows[0, 4], rows[0, 5]
    phi10, phi11, phi12, phi13, phi14, phi15 = rows[1, 0], rows[1, 1], rows[1, 2], rows[1, 3], rows[1, 4], rows[1, 5]
    phi20, phi21, phi22, phi23, phi24, phi25 = rows[2, 0], rows[2, 1], rows[2, 2], rows[2, 3], rows[2, 4], rows[2, 5]
    phi30, phi31, phi32, phi33, phi34, phi35 = rows[3, 0], rows[3, 1], rows[3, 2], rows[3, 3], rows[3, 4], rows[3, 5]
    phi40, phi41, phi42, phi43, phi44, phi45 = rows[4, 0], rows[4, 1], rows[4, 2], rows[4, 3], rows[4, 4], rows[4, 5]
    phi50, phi51, phi52, phi53, phi54, phi55 = rows[5, 0], rows[5, 1], rows[5, 2], rows[5, 3], rows[5, 4], rows[5, 5]
    a0, a1, a2, a3, a4, a5 = rows[6, 0], rows[6, 1], rows[6, 2], rows[6, 3], rows[6, 4], rows[6, 5]
    b0, b1, b2, b3, b4, b5 = rows[7, 0], rows[7, 1], rows[7, 2], rows[7, 3], rows[7, 4], rows[7, 5]
    p0, p1, p2, p3, p4, p5 = rows[8, 0], rows[8, 1], rows[8, 2], rows[8, 3], rows[8, 4], rows[8, 5]
    e0, e1, e2, e3, e4, e5 = rows[9, 0], rows[9, 1], rows[9, 2], rows[9, 3], rows[9, 4], rows[9, 5]
    c0, c1, c2, c3, c4, c5 = rows[10, 0], rows[10, 1], rows[10, 2], rows[10, 3], rows[10, 4], rows[10, 5]
    d0, d1, d2, d3, d4, d5 = rows[11, 0], rows[11, 1], rows[11, 2], rows[11, 3], rows[11, 4], rows[11, 5]
    k0, k1, k2, k3, k4, k5 = rows[12, 0], rows[12, 1], rows[12, 2], rows[12, 3], rows[12, 4], rows[12, 5]
    ka0, ka1, ka2, ka3, ka4, ka5 = rows[13, 0], rows[13, 1], rows[13, 2], rows[13, 3], rows[13, 4], rows[13, 5]
    u0, u1, u2, u3, u4, u5 = rows[14, 0], rows[14, 1], rows[14, 2], rows[14, 3], rows[14, 4], rows[14, 5]
    fold0, fold1, fold2, fold3, fold4, fold5 = (rows[15, 0], rows[15, 1], rows[15, 2], rows[15, 3],
                                                rows[15, 4], rows[15, 5])
    h0, h1, h2, h3, h4, h5 = rows[16, 0], rows[16, 1], rows[16, 2], rows[16, 3], rows[16, 4], rows[16, 5]
    w0, w1, w2, w3, w4, w5 = w[0], w[1], w[2], w[3], w[4], w[5]
    v0, v1, v2, v3, v4, v5 = v[0], v[1], v[2], v[3], v[4], v[5]
    # derivatives of y, ydot, yddot, k.X, k.Xdot and the actuator's power rate with
    # respect to f_new (suffix _b) and fdot_new (suffix _e) on a step (n > 0)
    c_b = c0 * b0 + c1 * b1 + c2 * b2 + c3 * b3 + c4 * b4 + c5 * b5
    c_e = c0 * e0 + c1 * e1 + c2 * e2 + c3 * e3 + c4 * e4 + c5 * e5
    d_b = d0 * b0 + d1 * b1 + d2 * b2 + d3 * b3 + d4 * b4 + d5 * b5 + cb
    d_e = d0 * e0 + d1 * e1 + d2 * e2 + d3 * e3 + d4 * e4 + d5 * e5
    h_b = h0 * b0 + h1 * b1 + h2 * b2 + h3 * b3 + h4 * b4 + h5 * b5 + cab
    h_e = h0 * e0 + h1 * e1 + h2 * e2 + h3 * e3 + h4 * e4 + h5 * e5 + cb
    k_b = k0 * b0 + k1 * b1 + k2 * b2 + k3 * b3 + k4 * b4 + k5 * b5
    k_e = k0 * e0 + k1 * e1 + k2 * e2 + k3 * e3 + k4 * e4 + k5 * e5
    ka_b = ka0 * b0 + ka1 * b1 + ka2 * b2 + ka3 * b3 + ka4 * b4 + ka5 * b5 + kb
    ka_e = ka0 * e0 + ka1 * e1 + ka2 * e2 + ka3 * e3 + ka4 * e4 + ka5 * e5
    u_b = u0 * b0 + u1 * b1 + u2 * b2 + u3 * b3 + u4 * b4 + u5 * b5
    u_e = u0 * e0 + u1 * e1 + u2 * e2 + u3 * e3 + u4 * e4 + u5 * e5
    ring_y = ring[0]
    ring_yd = ring[1]
    ring_ydd = ring[2]
    mask = ring_y.shape[0] - 1
    for i in range(offset):                      # history nodes -offset .. -1
        j = (i - offset) & mask
        ring_y[j] = y_hist[0, i]
        ring_yd[j] = y_hist[1, i]
        ring_ydd[j] = y_hist[2, i]
    y_left, yd_left, ydd_left = y_hist[0, offset], y_hist[1, offset], y_hist[2, offset]
    jump_y, jump_yd, jump_ydd = 0.0, 0.0, 0.0
    x0, x1, x2, x3, x4, x5 = x_init[0], x_init[1], x_init[2], x_init[3], x_init[4], x_init[5]
    f = 0.0
    fd = 0.0
    n_steps = road_term.shape[0]
    save_count = 0
    explicit = m >= 1 and not has_k
    passed = True          # the last node's force passed the limiter (is g y_m(t - tau) + k.X)
    for n in range(n_steps + 1):
        if n == 0:   # X(0) is given: only the rates of y and k.X depend on f(0), fdot(0)
            q0, q1, q2, q3, q4, q5 = x0, x1, x2, x3, x4, x5
            cgy, cge, cag, cae_, chg, che = 0.0, 0.0, cb, 0.0, cab, cb
            kg, kge, kag, kae = 0.0, 0.0, kb, 0.0
            ug, uge = 0.0, 0.0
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
            if cubic:
                q0 += p0 * fd
                q1 += p1 * fd
                q2 += p2 * fd
                q3 += p3 * fd
                q4 += p4 * fd
                q5 += p5 * fd
            if n == m + 1 and passed:   # the step over t = tau: the force follows the break at t = 0
                q0 += jump_y * jump[0, 0] + jump_yd * jump[1, 0] + jump_ydd * jump[2, 0]
                q1 += jump_y * jump[0, 1] + jump_yd * jump[1, 1] + jump_ydd * jump[2, 1]
                q2 += jump_y * jump[0, 2] + jump_yd * jump[1, 2] + jump_ydd * jump[2, 2]
                q3 += jump_y * jump[0, 3] + jump_yd * jump[1, 3] + jump_ydd * jump[2, 3]
                q4 += jump_y * jump[0, 4] + jump_yd * jump[1, 4] + jump_ydd * jump[2, 4]
                q5 += jump_y * jump[0, 5] + jump_yd * jump[1, 5] + jump_ydd * jump[2, 5]
            cgy, cge, cag, cae_, chg, che = c_b, c_e, d_b, d_e, h_b, h_e
            kg, kge, kag, kae = k_b, k_e, ka_b, ka_e
            ug, uge = u_b, u_e
        cy = ((c0 * q0 + c1 * q1) + (c2 * q2 + c3 * q3)) + (c4 * q4 + c5 * q5)
        cay = (((d0 * q0 + d1 * q1) + (d2 * q2 + d3 * q3)) + ((d4 * q4 + d5 * q5) + ce * road[n]))
        if cubic:
            chy = ((((h0 * q0 + h1 * q1) + (h2 * q2 + h3 * q3)) + (h4 * q4 + h5 * q5))
                   + (cae * road[n] + ce * road_rate[n]))
        else:
            chy = 0.0
        # the delayed measurement (and its rate) at t_n - tau: Hermite interpolation on
        # the step [jj, jj + 1] of the stored history
        jj = n - m - 1
        ya = ring_y[jj & mask]
        yda = ring_yd[jj & mask]
        if cubic:
            ydda = ring_ydd[jj & mask]
        else:
            ydda = 0.0
        if m >= 1 or n == 0:
            if jj == -1:    # t_n - tau <= 0: the history side of a break at t = 0
                yb, ydb, yddb = y_left, yd_left, ydd_left
            else:
                yb = ring_y[(jj + 1) & mask]
                ydb = ring_yd[(jj + 1) & mask]
                yddb = ring_ydd[(jj + 1) & mask]
            if cubic:
                alpha = g * (((w0 * ya + w1 * yda) + w2 * ydda) + ((w3 * yb + w4 * ydb) + w5 * yddb))
                beta = g * (((v0 * ya + v1 * yda) + v2 * ydda) + ((v3 * yb + v4 * ydb) + v5 * yddb))
            else:
                alpha = g * ((w0 * ya + w1 * yda) + (w3 * yb + w4 * ydb))
                beta = 0.0
            af, ae, bf, be = 0.0, 0.0, 0.0, 0.0
        else:  # tau < dt: the step's right end is the new node, linear in f_new, fdot_new
            alpha = g * (((w0 * ya + w1 * yda) + w2 * ydda) + ((w3 * cy + w4 * cay) + w5 * chy))
            af = g * (w3 * cgy + w4 * cag + w5 * chg)
            ae = g * (w3 * cge + w4 * cae_ + w5 * che)
            beta = g * (((v0 * ya + v1 * yda) + v2 * ydda) + ((v3 * cy + v4 * cay) + v5 * chy))
            bf = g * (v3 * cgy + v4 * cag + v5 * chg)
            be = g * (v3 * cge + v4 * cae_ + v5 * che)
        # ---- force and rate: f = limit(alpha + af f + ae fdot), fdot = beta + bf f + be fdot
        if road_gain != 0.0:
            alpha += road_gain * road[n]
            beta += road_gain * road_rate[n]
        if explicit:
            f = alpha
            fd = beta
        else:
            if has_k:
                alpha += k0 * q0 + k1 * q1 + k2 * q2 + k3 * q3 + k4 * q4 + k5 * q5
                af += kg
                ae += kge
                beta += (ka0 * q0 + ka1 * q1 + ka2 * q2 + ka3 * q3 + ka4 * q4 + ka5 * q5
                         + ke * road[n])
                bf += kag
                be += kae
            if cubic:
                det = (1.0 - af) * (1.0 - be) - ae * bf
                if not det > 0.0:
                    return n
                f = (alpha * (1.0 - be) + ae * beta) / det
                fd = ((1.0 - af) * beta + bf * alpha) / det
            else:
                den = 1.0 - af
                if not den > 0.0:
                    return n
                f = alpha / den
        passed = True
        if limited:   # a saturated force is constant: its rate is zero
            if f > f_hi:
                f = f_hi
                fd = 0.0
                passed = False
            elif f < f_lo:
                f = f_lo
                fd = 0.0
                passed = False
        if dissipative:
            rate = u0 * q0 + u1 * q1 + u2 * q2 + u3 * q3 + u4 * q4 + u5 * q5 + ug * f + uge * fd
            if f * rate > 0.0:
                f = 0.0
                fd = 0.0
                passed = False
        if not cubic:
            fd = 0.0
        if n > 0:
            x0 = q0 + b0 * f + e0 * fd
            x1 = q1 + b1 * f + e1 * fd
            x2 = q2 + b2 * f + e2 * fd
            x3 = q3 + b3 * f + e3 * fd
            x4 = q4 + b4 * f + e4 * fd
            x5 = q5 + b5 * f + e5 * fd
        if not (abs(x0) <= limit and abs(x1) <= limit and abs(x2) <= limit
                and abs(x3) <= limit and abs(x4) <= limit and abs(x5) <= limit):
            return n
        j = n & mask
        ring_y[j] = cy + cgy * f + cge * fd
        ring_yd[j] = cay + cag * f + cae_ * fd
        if cubic:
            ring_ydd[j] = chy + chg * f + che * fd
        if n == 0:
            jump_y = ring_y[j] - y_left
            jump_yd = ring_yd[j] - yd_left
            jump_ydd = ring_ydd[j] - ydd_left if cubic else 0.0
        if save_count == 0:
            s = n // save_every
            if keep_states:
                states[s, 0] = x0
                states[s, 1] = x1
                states[s, 2] = x2
                states[s, 3] = x3
                states[s, 4] = x4
                states[s, 5] = x5
            if for_outputs:
                scratch[0, s] = x0
                scratch[1, s] = x1
                scratch[2, s] = x2
                scratch[3, s] = x3
                scratch[4, s] = x4
                scratch[5, s] = x5
            # total actuator force (with the state feedback folded into A)
            forces[s] = f + (fold0 * x0 + fold1 * x1 + fold2 * x2 + fold3 * x3 + fold4 * x4
                             + fold5 * x5)
        save_count += 1
        if save_count == save_every:
            save_count = 0
    return -1


def _outputs_pass(xs, forces, road, save_every, n_valid, out_c, out_d, out_f, outputs):
    """``Y = C X + D f + F x_r`` for the first `n_valid` samples of one particle.

    A separate pass over the samples just written (`xs`: the states component by
    component, shape (6, n), still in cache): with the output coefficients in registers
    and contiguous rows the loop runs in SIMD lanes, which forming the outputs inside the
    stepping loop (coefficients reloaded every step, since the arrays may alias) does not.
    """
    x0, x1, x2, x3, x4, x5 = xs[0], xs[1], xs[2], xs[3], xs[4], xs[5]
    for o in range(out_c.shape[0]):
        c0, c1, c2, c3, c4, c5 = out_c[o, 0], out_c[o, 1], out_c[o, 2], out_c[o, 3], out_c[o, 4], out_c[o, 5]
        d = out_d[o]
        e = out_f[o]
        row = outputs[o]
        for s in range(n_valid):
            row[s] = (((c0 * x0[s] + c1 * x1[s]) + (c2 * x2[s] + c3 * x3[s]))
                      + ((c4 * x4[s] + c5 * x5[s]) + (d * forces[s] + e * road[s * save_every])))


def _batch_loop(rows, scalars, flags, road_term, road, road_rate, gains, lags, w, v, jumps,
                y_hist, ring, x_init, states, scratch, forces, diverged, out_c, out_d, out_f,
                outputs):
    """All particles, one after the other; `scratch` (6, n) holds a particle's states for
    the outputs pass."""
    for p in range(gains.shape[0]):
        _one_particle(p, rows, scalars, flags, road_term, road, road_rate, gains, lags, w, v, jumps,
                      y_hist, ring, x_init, states, scratch, forces, diverged, out_c, out_d, out_f,
                      outputs)
    return 0


def _parallel_batch_loop(rows, scalars, flags, road_term, road, road_rate, gains, lags, w, v, jumps,
                         y_hist, ring, x_init, states, scratch, forces, diverged, out_c, out_d, out_f,
                         outputs):
    """:func:`_batch_loop` with the particles shared among threads (numba ``prange``); each
    particle gets its own ring buffer and scratch, so the results are bit-identical to
    the serial loop whatever the number of threads."""
    for p in _prange(gains.shape[0]):
        _one_particle(p, rows, scalars, flags, road_term, road, road_rate, gains, lags, w, v, jumps,
                      y_hist, np.empty_like(ring), x_init, states, np.empty_like(scratch), forces,
                      diverged, out_c, out_d, out_f, outputs)
    return 0


def _one_particle_step(p, rows, scalars, flags, road_term, road, road_rate, gains, lags, w, v, jumps,
                       y_hist, ring, x_init, states, scratch, forces, diverged, out_c, out_d, out_f,
                       outputs):
    """Particle `p` of a batch: its run, its divergence node and its outputs."""
    save_every = flags[5]
    n_save = forces.shape[1]
    node = _particle(rows, scalars, flags, road_term, road, road_rate, gains[p], lags[p],
                     w[p], v[p], jumps[p], y_hist, ring, x_init, states[p], scratch, forces[p])
    diverged[p] = node
    n_valid = n_save if node < 0 else (node + save_every - 1) // save_every
    if out_c.shape[0]:
        _outputs(scratch, forces[p], road, save_every, n_valid, out_c, out_d, out_f, outputs[p])


#: Batches of at least this many particles share them among numba's threads
#: (:func:`_parallel_batch_loop`; bit-identical results). Set the environment variable
#: ``NUMBA_NUM_THREADS=1`` to keep every run on one core.
PARALLEL_PARTICLES = 4

#: ``range`` when interpreted; :func:`_kernel` sets it to ``numba.prange`` before compiling
#: :func:`_parallel_batch_loop`.
_prange = range


def _road_term_loop(r, rd, g0, g1, d0, d1, cubic, out):
    """The road's contribution to every step, ``Gamma0 r_k + Gamma1 r_k+1 (+ rate terms)``."""
    for k in range(out.shape[0]):
        ra = r[k]
        rb = r[k + 1]
        for i in range(out.shape[1]):
            out[k, i] = g0[i] * ra + g1[i] * rb
        if cubic:
            ra = rd[k]
            rb = rd[k + 1]
            for i in range(out.shape[1]):
                out[k, i] += d0[i] * ra + d1[i] * rb


def _sinusoid_loop(omega, amplitude, phase, dt, block, values, rates):
    """``x(k dt)`` and ``xdot(k dt)`` of a sum of sinusoids by complex rotation.

    Each line's phasor ``a_i e^{i (w_i t + phi_i)}`` is computed directly at the start of
    every block of `block` samples and rotated by ``e^{i w_i dt}`` within it (rounding
    grows with the block length only; 256 keeps it below 1e-13 of the amplitude sum).
    Four samples per pass over the lines keep the phasors in registers.
    """
    m = omega.shape[0]
    n = values.shape[0]
    re = np.empty(m)
    im = np.empty(m)
    rot_re = np.empty(m)
    rot_im = np.empty(m)
    for i in range(m):
        rot_re[i] = math.cos(omega[i] * dt)
        rot_im[i] = math.sin(omega[i] * dt)
    for start in range(0, n, block):
        t = start * dt
        for i in range(m):
            arg = omega[i] * t + phase[i]
            re[i] = amplitude[i] * math.cos(arg)
            im[i] = amplitude[i] * math.sin(arg)
        stop = min(start + block, n)
        k = start
        while k < stop:
            s0 = s1 = s2 = s3 = 0.0
            r0 = r1 = r2 = r3 = 0.0
            for i in range(m):
                a = re[i]
                b = im[i]
                c = rot_re[i]
                d = rot_im[i]
                w = omega[i]
                s0 += b
                r0 += w * a
                a, b = a * c - b * d, a * d + b * c
                s1 += b
                r1 += w * a
                a, b = a * c - b * d, a * d + b * c
                s2 += b
                r2 += w * a
                a, b = a * c - b * d, a * d + b * c
                s3 += b
                r3 += w * a
                a, b = a * c - b * d, a * d + b * c
                re[i] = a
                im[i] = b
            values[k] = s0
            rates[k] = r0
            if k + 1 < stop:
                values[k + 1] = s1
                rates[k + 1] = r1
            if k + 2 < stop:
                values[k + 2] = s2
                rates[k + 2] = r2
            if k + 3 < stop:
                values[k + 3] = s3
                rates[k + 3] = r3
            k += 4


def _expm_loop(m, out):
    """``e^M`` of one small matrix: Taylor series to order 12 after scaling to |M/2^s|_1 <= 1/4.

    The relative truncation error is below ``0.25^13 / 13! < 1e-17``. Used instead of
    :func:`scipy.linalg.expm` inside :meth:`Simulator.run`: that calls a multi-threaded
    BLAS, whose thread hand-off costs milliseconds on a loaded 2-core machine even for a
    9 x 9 matrix (checked against it in the tests).
    """
    n = m.shape[0]
    norm = 0.0
    for j in range(n):
        col = 0.0
        for i in range(n):
            col += abs(m[i, j])
        norm = max(norm, col)
    squarings = 0
    while norm > 0.25:
        norm *= 0.5
        squarings += 1
    x = m / 2.0**squarings
    e = np.eye(n) + x / 12.0
    for k in range(11, 0, -1):     # Horner: I + x/1 (I + x/2 (I + ... (I + x/12)))
        e = np.eye(n) + (x @ e) / k
    for _ in range(squarings):
        e = e @ e
    out[:, :] = e


_particle = _particle_loop
_outputs = _outputs_pass
_expm = _expm_loop
_one_particle = _one_particle_step


def _kernel(name: str = "batch") -> Callable:
    """Compile (once, cached on disk) and return one of the compiled loops.

    ``"batch"``: the batched stepping loop, single-threaded on purpose (on a 2-core
    machine numba's thread pool competes with the BLAS threads of the surrounding numpy
    code and costs milliseconds per call, more than a whole 40-particle run);
    ``"road_term"``: the road's contribution per step; ``"expm"``: the exponential of
    one small matrix (:func:`_expm_loop`); ``"sinusoids"``: uniform samples
    of a sum of sinusoids (no BLAS: the thread hand-off of a multi-threaded BLAS costs
    more than the whole product on a loaded 2-core machine).
    """
    global _particle, _outputs, _expm, _one_particle
    if name in _KERNELS:
        return _KERNELS[name]
    import numba

    if name == "batch":
        # contract: fused multiply-adds (no reassociation: the sums keep their order)
        _particle = numba.njit(cache=True, fastmath={"contract"})(_particle_loop)
        _outputs = numba.njit(cache=True, fastmath={"contract"})(_outputs_pass)
        _one_particle = numba.njit(cache=True)(_one_particle_step)
        _KERNELS[name] = numba.njit(cache=True)(_batch_loop)
    elif name == "parallel_batch":
        global _prange
        _kernel("batch")
        _prange = numba.prange
        _KERNELS[name] = numba.njit(cache=True, parallel=True)(_parallel_batch_loop)
    elif name == "road_term":
        _KERNELS[name] = numba.njit(cache=True)(_road_term_loop)
    elif name == "expm":
        _KERNELS[name] = numba.njit(cache=True)(_expm_loop)
    elif name == "prepare":
        _expm = _kernel("expm")
        _KERNELS[name] = numba.njit(cache=True)(_prepare_loop)
    else:
        # reassociating the sum over the lines lets it run in SIMD lanes
        _KERNELS[name] = numba.njit(cache=True, fastmath={"reassoc", "contract"})(_sinusoid_loop)
    return _KERNELS[name]


# Hermite bases as polynomials in the local coordinate s (columns: s^0 .. s^5), rows in the
# order y_a, ydot_a, yddot_a, y_b, ydot_b, yddot_b (before scaling by powers of h).
_HERMITE_BASES = {
    "linear": np.array([[1, 0, -3, 2, 0, 0], [0, 1, -2, 1, 0, 0], [0, 0, 0, 0, 0, 0],
                        [0, 0, 3, -2, 0, 0], [0, 0, -1, 1, 0, 0], [0, 0, 0, 0, 0, 0]], dtype=float),
    "cubic": np.array([[1, 0, 0, -10, 15, -6], [0, 1, 0, -6, 8, -3], [0, 0, 0.5, -1.5, 1.5, -0.5],
                       [0, 0, 0, 10, -15, 6], [0, 0, 0, -4, 7, -3], [0, 0, 0, 0.5, -1, 0.5]]),
}


def _prepare_loop(tau, gains, dt, basis, a, b, g1, g1d, correct, lags, w, v, jumps):
    """Per particle: lag, interpolation weights and the jump correction (see the wrappers).

    ``tau/dt = m + frac`` (snapped to an integer within 1e-9); the delayed point lies at
    ``s = 1 - frac`` of its history step. ``w``/``v``: weights of ``(y, ydot, yddot)`` at
    both ends of that step for the value and its time derivative (Horner in ``s``).
    ``jumps``: ``g`` times :func:`_jump_correction` when `correct`, else zero. Every
    particle is computed on its own, so a batch gives bit for bit the numbers of single runs.
    """
    n = a.shape[0]
    big = np.zeros((n + 3, n + 3))
    big[:n, :n] = a
    for i in range(n):
        big[i, n] = b[i]
    big[n, n + 1] = 1.0
    big[n + 1, n + 2] = 1.0
    e = np.empty((n + 3, n + 3))
    for p in range(tau.shape[0]):
        ratio = tau[p] / dt
        nearest = math.floor(ratio + 0.5)
        if abs(ratio - nearest) <= 1e-9 * max(1.0, ratio):
            ratio = nearest
        m = math.floor(ratio)
        frac = ratio - m
        lags[p] = int(m)
        s = 1.0 - frac
        for j in range(6):
            value = 0.0
            rate = 0.0
            for k in range(5, -1, -1):
                value = value * s + basis[j, k]
                if k > 0:
                    rate = rate * s + k * basis[j, k]
            scale = dt ** (j % 3)     # the data y, ydot, yddot carry h^0, h^1, h^2
            w[p, j] = value * scale
            v[p, j] = rate * (scale / dt)
        if correct and gains[p] != 0.0:
            hp = (1.0 - frac) * dt
            _expm(big * hp, e)
            g = gains[p]
            for i in range(n):
                jumps[p, 0, i] = g * (e[i, n] - g1[i])
                jumps[p, 1, i] = g * (e[i, n + 1] - g1[i] * hp - g1d[i])
                jumps[p, 2, i] = g * (e[i, n + 2] - g1[i] * hp**2 / 2 - g1d[i] * hp)
        else:
            for k in range(3):
                for i in range(n):
                    jumps[p, k, i] = 0.0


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
    states : ndarray, shape (p, n, 6), or None
        State in the order of :data:`~tdsuspension.model.STATE_NAMES` (None if the run
        was made with ``keep_states=False``).
    actuator_force : ndarray, shape (p, n)
        Total actuator force f, N.
    road : ndarray, shape (n,)
        Road displacement x_r, m.
    outputs : dict of str -> ndarray, shape (p, n)
        The requested outputs of :data:`~tdsuspension.model.OUTPUTS`.
    diverged : ndarray of bool, shape (p,)
        True where the run was stopped by the numerical safety net (the state left
        ``divergence_limit``); False for particles that were not simulated.
    diverged_at : ndarray, shape (p,)
        Time of divergence, s (``inf`` where the run completed or was not simulated).
    valid_samples : ndarray of int, shape (p,)
        Number of leading samples that were computed (the rest are zero).
    dt : float
        Integration step, s.
    hold : str
        Input hold of the run (``"linear"`` or ``"cubic"``).
    simulated : ndarray of bool, shape (p,)
        False where the stability analysis refused the particle (never simulated).
    stability_checked : ndarray of bool, shape (p,)
        True where the analysis applied (see the module docstring).
    asymptotically_stable : ndarray of bool, shape (p,)
        The analysis's verdict (False where it did not apply).
    unstable_roots : ndarray of int, shape (p,)
        Characteristic roots in the right half-plane by the analysis (-1: not checked).
    divergence_limit : float
        The safety net's bound on every state component, m or m/s.
    """

    time: np.ndarray
    g: np.ndarray
    tau: np.ndarray
    states: np.ndarray | None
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
    hold: str = "linear"
    simulated: np.ndarray | None = None
    stability_checked: np.ndarray | None = None
    asymptotically_stable: np.ndarray | None = None
    unstable_roots: np.ndarray | None = None
    divergence_limit: float = math.inf

    def __post_init__(self) -> None:
        p = self.g.size
        defaults = {"simulated": np.ones(p, dtype=bool), "stability_checked": np.zeros(p, dtype=bool),
                    "asymptotically_stable": np.zeros(p, dtype=bool),
                    "unstable_roots": np.full(p, -1, dtype=np.int64)}
        for name, value in defaults.items():
            if getattr(self, name) is None:
                object.__setattr__(self, name, value)

    @property
    def bounded(self) -> np.ndarray:
        """True where the particle was simulated and stayed within the safety net's bound."""
        return self.simulated & ~self.diverged

    @property
    def stable(self) -> np.ndarray:
        """True where nothing says the loop is unstable.

        Where the analysis applied (:attr:`stability_checked`) this is its exact verdict
        (and the run stayed bounded, which a stable loop always does); where it did not
        (a limiter, or a delayed channel with a state feedback) it is only the numerical
        :attr:`bounded`.
        """
        verdict = np.where(self.stability_checked, self.asymptotically_stable, True)
        return verdict & self.bounded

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

    def window(self, *, settle: float = 0.0, until: float | None = None) -> np.ndarray:
        """Boolean mask of the samples with ``settle <= t <= until`` (s; default the whole run)."""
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
            "hold": self.hold,
            "duration": self.duration,
            "samples": int(self.time.size),
            "g": self.g.tolist(),
            "tau": self.tau.tolist(),
            "stable": self.stable.tolist(),
            "stability_checked": self.stability_checked.tolist(),
            "unstable_roots": [None if n < 0 else int(n) for n in self.unstable_roots],
            "simulated": self.simulated.tolist(),
            "bounded": self.bounded.tolist(),
            "diverged_at": [None if not d else float(t) for d, t in zip(self.diverged, self.diverged_at)],
            "divergence_limit": self.divergence_limit,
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


@dataclass(frozen=True, eq=False)
class _KernelData:
    """The packed matrices of one (model, force law, step, hold): see :func:`_particle_loop`."""

    rows: np.ndarray          # (_N_ROWS, 6)
    scalars: np.ndarray       # c.B, c.E, k.B, k.E, -limit, +limit, divergence limit (set per run), (A^T c).B, (A^T c).E, road gain
    flags: tuple              # has_k, limited, dissipative, cubic
    out_c: np.ndarray
    out_d: np.ndarray
    out_f: np.ndarray
    a: np.ndarray             # the kernel's system matrix (state feedback folded in if linear)
    b: np.ndarray | None      # force column for the jump correction (None: no correction)
    gamma1: np.ndarray        # force columns of Gamma1, Gamma1_dot
    gamma1_dot: np.ndarray
    road_columns: tuple       # road columns of Gamma0, Gamma1, Gamma0_dot, Gamma1_dot

    @classmethod
    def build(cls, sim: "Simulator") -> "_KernelData":
        ss, a_kernel, folded = sim._system
        d = sim.discretisation
        law = sim.force_law
        k = np.zeros(_N) if folded else np.array(law.state_gain)
        ca = a_kernel.T @ ss.sensor
        rows = np.zeros((_N_ROWS, _N))
        rows[:_N] = d.Phi
        rows[_ROW_G0], rows[_ROW_G1] = d.Gamma0[:, 0], d.Gamma1[:, 0]
        rows[_ROW_D0], rows[_ROW_D1] = d.Gamma0_dot[:, 0], d.Gamma1_dot[:, 0]
        rows[_ROW_C] = ss.sensor
        rows[_ROW_CA] = ca                        # ydot = c (A X + B f + E r)
        rows[_ROW_K] = k
        rows[_ROW_KA] = a_kernel.T @ k
        rows[_ROW_V] = np.concatenate([sim.model.actuator_vector, np.zeros(3)])
        rows[_ROW_FOLD] = law.state_gain if folded else 0.0
        rows[_ROW_CAA] = a_kernel.T @ ca          # yddot = c A (A X + B f + E r) + c B fdot + c E rdot
        limit = law.force_limit
        scalars = np.array([ss.sensor @ ss.B, ss.sensor @ ss.E, k @ ss.B, k @ ss.E, -limit, limit,
                            math.inf, ca @ ss.B, ca @ ss.E, law.road_gain])
        out_rows = [ss.output_index(name) for name in sim.outputs]
        column = [np.ascontiguousarray(m[:, j]) for j in (0, 1)
                  for m in (d.Gamma0, d.Gamma1, d.Gamma0_dot, d.Gamma1_dot)]
        return cls(
            rows=rows, scalars=scalars,
            flags=(bool(np.any(k != 0)), limit != math.inf, law.dissipative_only, sim.hold == "cubic"),
            out_c=np.ascontiguousarray(ss.C[out_rows].reshape(len(out_rows), _N)),
            out_d=np.ascontiguousarray(ss.D[out_rows]), out_f=np.ascontiguousarray(ss.F[out_rows]),
            a=np.ascontiguousarray(d.A),
            b=np.ascontiguousarray(ss.B),
            gamma1=column[1], gamma1_dot=column[3], road_columns=tuple(column[4:]))


_KERNEL_DATA: dict[tuple, _KernelData] = {}


def _prepare_from(data: _KernelData, tau: np.ndarray, gains: np.ndarray, dt: float, hold: str):
    p = tau.shape[0]
    lags = np.empty(p, dtype=np.int64)
    w = np.empty((p, 6))
    v = np.empty((p, 6))
    jumps = np.empty((p, 3, _N))
    correct = data.b is not None
    _kernel("prepare")(tau, gains, float(dt), _HERMITE_BASES[hold], data.a,
                       data.b if correct else data.gamma1, data.gamma1, data.gamma1_dot, correct,
                       lags, w, v, jumps)
    return lags, w, v, jumps


# ---------------------------------------------------------------------------------------
# the simulator
# ---------------------------------------------------------------------------------------
def _largest_step(omega: float) -> float:
    """``RESOLUTION / omega`` rounded down to three significant digits (a step that passes)."""
    exact = RESOLUTION / omega
    unit = 10.0 ** (math.floor(math.log10(exact)) - 2)
    return math.floor(exact / unit) * unit


def check_step(road: Road, dt: float, *, duration: float | None = None, name: str = "dt") -> float:
    """Refuse a step that does not resolve the road: ``omega_max * dt <= RESOLUTION``.

    ``omega_max`` is :meth:`Road.bandwidth <tdsuspension.road.Road.bandwidth>`: the
    fastest sine of a sum of sinusoids, the band holding 99 % of the road velocity's
    variance for a bump or a measured profile (over ``0 <= t <= duration``), so that a
    profile is judged by its content, not by its sample spacing.

    Parameters
    ----------
    road : Road
    dt : float
        Step, s.
    duration : float, optional
        Simulated time, s (limits the part of a measured profile that is judged).
    name : str
        How the step is called in the message (``"--dt"`` on the command line).

    Returns
    -------
    float
        ``omega_max``, rad/s.

    Raises
    ------
    ParameterError
        Naming `name`, the road's band and the largest step that would do.
    """
    omega = float(road.bandwidth(duration=duration))
    if omega * dt > RESOLUTION:
        what = (f"its fastest component ({omega:.6g} rad/s, {omega / (2 * math.pi):.6g} Hz)"
                if road.has_spectrum else
                f"the band holding 99 % of its velocity's variance (up to {omega:.6g} rad/s, "
                f"{omega / (2 * math.pi):.6g} Hz)")
        raise ParameterError(
            f"{name} = {dt!r} s is not allowed for this road: {what} needs omega * dt <= "
            f"{RESOLUTION:g} (at least 2 pi steps per period), i.e. {name} <= {_largest_step(omega):.3g} s")
    return omega


@dataclass(frozen=True, eq=False)
class Simulator:
    """A prepared simulation: vehicle, road, grid, hold and force law; :meth:`run` takes the swarm.

    Everything that does not depend on ``(g, tau)`` (the hold matrices, the road samples
    and their contribution to every step) is computed once, so that an optimiser can call
    :meth:`run` once per iteration with all its particles.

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
        Step, s (default 1e-3). It must resolve the road, ``omega_max * dt <= 1``
        (:data:`RESOLUTION`, :func:`check_step`; for a bump or a measured profile
        ``omega_max`` is the band of 99 % of its velocity's variance).
    history : History, optional
        State for ``t <= 0``. Default: rest -- except on a measured profile
        (:class:`~tdsuspension.road.ProfileRoad`), whose height is measured from an
        arbitrary datum: there the vehicle starts at rest in static equilibrium on the
        profile's height at t = 0, ``x_r(0)`` (its first sample unless it has samples
        before t = 0; :meth:`History.equilibrium`), not with a step from 0 to ``x_r(0)``.
        Pass :meth:`History.rest` for the step.
    force_law : ForceLaw, optional
        Instantaneous state feedback and limiter (default: the pure delayed feedback).
    save_every : int
        Keep every `save_every`-th node (default 1: all).
    divergence_limit : float, optional
        The safety net's bound on every state component, m or m/s; default
        :data:`DIVERGENCE_FACTOR` times the largest of ``|x_r|``, ``|xdot_r|`` and the
        history's states (see the module docstring).
    outputs : sequence of str
        Outputs to compute from the states (default all of
        :data:`~tdsuspension.model.OUTPUTS`).
    hold : {"linear", "cubic"}
        Input hold on each step (see the module docstring): ``"linear"`` (default) is the
        paper's linear function equivalent excitation, global error ``O(dt^2)``;
        ``"cubic"`` holds the inputs as cubic Hermite polynomials of their values and
        rates, global error ``O(dt^4)``, and reaches the same accuracy with steps about
        ten times longer.
    keep_states : bool
        Store the state histories in :attr:`SimulationResult.states` (default True).
        False leaves ``states`` as ``None``: an optimiser that only needs the outputs
        saves the memory traffic of six values per sample and particle.
    check_stability : bool
        Check every particle's closed loop before simulating it (default True; see the
        module docstring): a loop the analysis finds unstable is not simulated. False
        skips the check (a caller that has screened the swarm with the same test).
    """

    model: VehicleModel
    road: Road
    duration: float
    dt: float = 1e-3
    history: History | None = None
    force_law: ForceLaw = field(default_factory=ForceLaw)
    save_every: int = 1
    divergence_limit: float | None = None
    outputs: tuple[str, ...] = OUTPUTS
    hold: str = "linear"
    keep_states: bool = True
    check_stability: bool = True

    def __post_init__(self) -> None:
        if not isinstance(self.model, VehicleModel):
            raise ParameterError("model is not allowed: must be a VehicleModel")
        if not isinstance(self.road, Road):
            raise ParameterError(f"road = {self.road!r} is not allowed: must be a Road")
        if not isinstance(self.force_law, ForceLaw):
            raise ParameterError("force_law is not allowed: must be a ForceLaw")
        object.__setattr__(self, "_start_offset", 0.0)
        if self.history is None:
            from .road import ProfileRoad

            start = float(self.road.displacement(0.0)) if isinstance(self.road, ProfileRoad) else 0.0
            if start == 0.0:
                object.__setattr__(self, "history", _REST)
            elif self.force_law.is_linear:
                # every particle from its own equilibrium, by linearity: the run sees the
                # profile minus x_r(0) from rest, and each particle's static state on
                # x_r(0) is added afterwards (see _static_states)
                object.__setattr__(self, "_start_offset", start)
                object.__setattr__(self, "history", _REST)
            else:
                # a limiter is not linear: the equilibrium of the model's own (g, tau)
                object.__setattr__(self, "history", History.equilibrium(self.model, start,
                                                                        force_law=self.force_law))
        if not isinstance(self.history, History):
            raise ParameterError("history is not allowed: must be a History")
        check_choice("hold", self.hold, HOLDS)
        dt = check_real("dt", self.dt, positive=True)
        duration = check_real("duration", self.duration, positive=True)
        if duration < dt:
            raise ParameterError(f"duration = {duration!r} is not allowed: must be >= dt = {dt!r}")
        check_step(self.road, dt, duration=duration)
        steps = math.ceil(duration / dt - 1e-9)
        if steps > MAX_SIMULATION_STEPS:
            raise ParameterError(
                f"duration = {duration!r} s with dt = {dt!r} s is not allowed: {steps:.3g} steps, "
                f"more than the limit of {MAX_SIMULATION_STEPS:.3g} (shorten the run or lengthen "
                "the step; see tdsuspension.limits)")
        object.__setattr__(self, "dt", float(dt))
        object.__setattr__(self, "duration", float(duration))
        object.__setattr__(self, "save_every", check_real("save_every", self.save_every, integer=True, low=1))
        if self.divergence_limit is not None:
            object.__setattr__(self, "divergence_limit",
                               float(check_real("divergence_limit", self.divergence_limit, positive=True)))
        outputs = (self.outputs,) if isinstance(self.outputs, str) else tuple(self.outputs)
        for name in outputs:
            check_choice("output", name, OUTPUTS)
        object.__setattr__(self, "outputs", outputs)
        object.__setattr__(self, "keep_states", bool(self.keep_states))
        object.__setattr__(self, "check_stability", bool(self.check_stability))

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
        return discretise(a, ss.B, ss.E, self.dt, hold=self.hold)

    @cached_property
    def _road_nodes(self) -> tuple[np.ndarray, np.ndarray | None]:
        """Road displacement and (cubic hold only) rate at the nodes.

        Sums of sinusoids: both exact, sampled by rotation (no sine per node); roads with
        a ``velocity`` method (the bump): exact; others (measured profiles): central
        differences of the displacement.
        """
        n = self.n_steps + 1
        rate = None
        if self.road.has_spectrum:
            lines = self.road.sinusoids()
            r = np.empty(n)
            rate = np.empty(n)
            _kernel("sinusoids")(lines.omega, lines.amplitude, lines.phase, self.dt, 256, r, rate)
        else:
            r = np.asarray(self.road.displacement(self.node_time), dtype=float)
            if self.hold == "cubic":
                velocity = getattr(self.road, "velocity", None)
                rate = np.asarray(velocity(self.node_time) if callable(velocity)
                                  else _numeric_derivative(self.road.displacement, self.node_time),
                                  dtype=float)
        for name, a in (("displacement", r), ("velocity", rate)):
            if a is not None and (a.shape != (n,) or not np.all(np.isfinite(a))):
                raise ParameterError(f"road is not allowed: its {name} must be finite at every node")
        if self._start_offset:
            r = r - self._start_offset         # the run's input: the road relative to x_r(0)
        return r, rate

    @property
    def road_samples(self) -> np.ndarray:
        """Road displacement ``x_r`` at the nodes, m, shape (n_steps + 1,)."""
        return self._road_nodes[0] + self._start_offset

    def _static_states(self, g: np.ndarray):
        """Each particle's static equilibrium on the road height ``x_r(0)`` (linear laws).

        Returns ``(X, f, Y)``: states (p, 6), total actuator forces (p,) and outputs
        (p, n_outputs) at rest, from :meth:`History.equilibrium`'s static equations
        ``(K - b (g d + k_d)^T) q = (k3 e_u + b k_r) x_r`` solved for every gain at once.
        """
        model, law, z0 = self.model, self.force_law, self._start_offset
        d, _ = model.sensor_rows
        b = model.actuator_vector
        k_d = law.state_gain[3:]
        rows = g[:, None] * d[None, :] + k_d[None, :]                       # (p, 3)
        stiffness = model.stiffness_matrix[None] - b[None, :, None] * rows[:, None, :]
        rhs = np.broadcast_to((model.road_vector + b * law.road_gain) * z0, (g.size, 3))
        try:
            q = np.linalg.solve(stiffness, rhs[..., None])[..., 0]
        except np.linalg.LinAlgError:
            raise ParameterError("a particle's static equilibrium on the profile's first sample is "
                                 "not allowed: its static stiffness is singular") from None
        x = np.concatenate([np.zeros((g.size, 3)), q], axis=1)
        f = np.einsum("pi,pi->p", rows, q) + law.road_gain * z0
        ss = model.state_space
        idx = [ss.output_index(name) for name in self.outputs]
        y = x @ ss.C[idx].T + f[:, None] * ss.D[idx][None, :] + ss.F[idx][None, :] * z0
        return x, f, y

    @cached_property
    def _road_term(self) -> np.ndarray:
        data = self._kernel_data
        r, rate = self._road_nodes
        cubic = self.hold == "cubic"
        term = np.empty((self.n_steps, _N))
        _kernel("road_term")(r, rate if cubic else r, *data.road_columns, cubic, term)
        return term

    @cached_property
    def _kernel_data(self) -> "_KernelData":
        """What the kernel needs besides the road and the particles (cached like the
        discretisation: a function of the model, the force law, the step and the hold)."""
        law = self.force_law
        fb = self.model.feedback
        key = (self.model.parameters, fb.sensor, fb.actuator, law.state_gain.tobytes(),
               law.force_limit, law.dissipative_only, law.road_gain, self.dt, self.hold, self.outputs)
        data = _KERNEL_DATA.get(key)
        if data is None:
            data = _KernelData.build(self)
            if len(_KERNEL_DATA) > 256:
                _KERNEL_DATA.clear()
            _KERNEL_DATA[key] = data
        return data

    # ----------------------------------------------------------------- the swarm
    @cached_property
    def _road_scale(self) -> float:
        """Largest ``|x_r|`` and ``|xdot_r|`` at the nodes (m, m/s): the input's size."""
        r, rate = self._road_nodes
        if rate is None:
            rate = np.diff(r) / self.dt if r.size > 1 else np.zeros(1)
        return float(max(np.max(np.abs(r)), np.max(np.abs(rate)) if rate.size else 0.0))

    def _check_memory(self, particles: int, tau_max: float) -> None:
        """Refuse a run whose arrays would exceed :data:`~tdsuspension.limits.MAX_SIMULATION_BYTES`."""
        nodes = self.n_steps + 1
        n_save = self.n_steps // self.save_every + 1
        per_particle = n_save * (6 * self.keep_states + len(self.outputs) + 1)
        shared = nodes * 10 + 6 * n_save              # road samples and steps, the outputs' scratch
        ring = 3 * 2 * (int(tau_max / self.dt) + 2)   # the delayed signal's history (a power of 2)
        total = 8 * (particles * per_particle + shared + ring)
        if total > MAX_SIMULATION_BYTES:
            what = (f"tau = {tau_max!r} s with dt = {self.dt!r} s" if ring > particles * per_particle
                    else f"{particles} particle(s) x {n_save} samples (duration = {self.duration!r} s, "
                         f"dt = {self.dt!r} s)")
            raise ParameterError(
                f"{what} is not allowed: the run would need {total / 2**30:.3g} GiB, more than the "
                f"limit of {MAX_SIMULATION_BYTES / 2**30:g} GiB (fewer particles or samples: "
                "save_every, keep_states=False, a longer step; see tdsuspension.limits)")

    def stability(self, g, tau):
        """The closed-loop stability of the particles, as the run checks it.

        Returns
        -------
        LoopStability or None
            :func:`tdsuspension.stability.loop_stability` for a linear force law (no
            limiter); None where the analysis does not apply (a limiter) or
            ``check_stability`` is False.
        """
        if not self.check_stability or not self.force_law.is_linear:
            return None
        from .stability import loop_stability

        fb = self.model.feedback
        return loop_stability(self.model.parameters, g, tau, sensor=fb.sensor, actuator=fb.actuator,
                              state_gain=self.force_law.state_gain)

    def run(self, g=None, tau=None) -> SimulationResult:
        """Simulate every particle ``(g[i], tau[i])`` whose closed loop is not found unstable.

        Parameters
        ----------
        g : float or array_like, shape (p,), optional
            Feedback gains (default: the model's), broadcast against `tau`.
        tau : float or array_like, shape (p,), optional
            Delays, s, >= 0 (default: the model's).

        Returns
        -------
        SimulationResult
            Arrays have a leading particle axis even for a single pair. Particles the
            stability analysis refuses are not simulated (``simulated`` False, samples
            zero; see the module docstring).

        Raises
        ------
        ParameterError
            For non-finite gains, negative delays or shapes that do not broadcast.
        """
        fb = self.model.feedback
        g = np.atleast_1d(check_gain("g", np.atleast_1d(fb.g if g is None else g))).astype(float)
        tau = np.atleast_1d(check_delay("tau", np.atleast_1d(fb.tau if tau is None else tau))).astype(float)
        if g.ndim != 1 or tau.ndim != 1:
            raise ParameterError("g and tau are not allowed as multi-dimensional arrays: must be 1-D")
        if g.size != tau.size:
            if g.size != 1 and tau.size != 1:
                raise ParameterError(
                    f"g has {g.size} and tau {tau.size} values, which is not allowed: "
                    "they must have the same length (or one of them length 1)"
                )
            g, tau = np.broadcast_arrays(g, tau)
        g = np.ascontiguousarray(g, dtype=float)
        tau = np.ascontiguousarray(tau, dtype=float)
        n_particles = g.size
        check = self.stability(g, tau)
        run = np.ones(n_particles, dtype=bool) if check is None else ~check.refused
        chosen = np.flatnonzero(run)
        everyone = chosen.size == n_particles
        g_run = g if everyone else np.ascontiguousarray(g[chosen])
        tau_run = tau if everyone else np.ascontiguousarray(tau[chosen])
        dt = self.dt
        ss = self.model.state_space
        data = self._kernel_data
        self._check_memory(n_particles, float(tau_run.max()) if chosen.size else 0.0)
        lags, weights, rates, jumps = _prepare_from(data, tau_run, g_run, dt, self.hold)
        offset = int(lags.max()) + 1 if chosen.size else 1

        # history nodes -offset .. 0 (the last: left limits at t = 0); only the measured
        # signal and its rates are kept
        y_hist = np.zeros((3, offset + 1))
        scale = self._road_scale
        if self.history.is_rest:
            x0 = np.zeros(_N)
        else:
            t_hist = -dt * np.arange(offset, -1, -1, dtype=float)
            x_hist, xd_hist = self.history.sample(t_hist)
            y_hist[0] = x_hist @ ss.sensor
            y_hist[1] = xd_hist @ ss.sensor
            if self.hold == "cubic":
                y_hist[2] = self.history.second_derivative(t_hist) @ ss.sensor
            x0 = self.history.initial_state()
            scale = max(scale, float(np.max(np.abs(x_hist))), float(np.max(np.abs(xd_hist))),
                        float(np.max(np.abs(x0))))
        limit = (self.divergence_limit if self.divergence_limit is not None
                 else DIVERGENCE_FACTOR * max(scale, _SMALLEST_SCALE))
        scalars = data.scalars.copy()
        scalars[6] = limit
        ring = np.zeros((3, 1 << int(offset + 1).bit_length()))   # length 2^k >= offset + 2

        n_save = self.n_steps // self.save_every + 1
        n_run = chosen.size
        states = np.zeros((n_run, n_save if self.keep_states else 0, _N))
        forces = np.zeros((n_run, n_save))
        diverged = np.full(n_run, -1, dtype=np.int64)
        n_out = data.out_c.shape[0]
        out = np.zeros((n_run, n_out, n_save))
        scratch = np.empty((_N, n_save if n_out else 0))
        int_flags = np.array([*data.flags, offset, self.save_every, self.keep_states, n_out > 0],
                             dtype=np.int64)
        r, rate = self._road_nodes
        if n_run:
            kernel = _kernel("parallel_batch" if n_run >= PARALLEL_PARTICLES else "batch")
            kernel(data.rows, scalars, int_flags, self._road_term, r, r if rate is None else rate,
                      g_run, lags, weights, rates, jumps, y_hist, ring, x0, states, scratch, forces,
                      diverged, data.out_c, data.out_d, data.out_f, out)
        if not everyone:     # the refused particles stay at zero, never simulated
            full = lambda a, fill=0: np.full((n_particles,) + a.shape[1:], fill, dtype=a.dtype)  # noqa: E731
            states_all, forces_all, out_all = full(states), full(forces), full(out)
            diverged_all = full(diverged, -1)
            states_all[chosen], forces_all[chosen], out_all[chosen] = states, forces, out
            diverged_all[chosen] = diverged
            states, forces, out, diverged = states_all, forces_all, out_all, diverged_all

        is_div = diverged >= 0
        node_of_sample = np.arange(n_save) * self.save_every
        valid = np.where(is_div, np.searchsorted(node_of_sample, np.where(is_div, diverged, 0)), n_save)
        valid = np.where(run, valid, 0)
        if self._start_offset:      # add each particle's static state on x_r(0) (linearity)
            x_eq, f_eq, y_eq = self._static_states(g)
            computed = np.arange(n_save)[None, :] < valid[:, None]           # (p, n_save)
            if self.keep_states:
                states += computed[..., None] * x_eq[:, None, :]
            forces += computed * f_eq[:, None]
            out += computed[:, None, :] * y_eq[:, :, None]
        time = node_of_sample * dt
        road = self.road_samples[node_of_sample]
        # outputs were formed in the loop, Y = C X + D f + F x_r (samples after a divergence
        # stay exactly zero)
        outputs = {name: out[:, k, :] for k, name in enumerate(self.outputs)}
        return SimulationResult(
            time=time, g=g, tau=tau, states=states if self.keep_states else None,
            actuator_force=forces, road=road, outputs=outputs, diverged=is_div,
            diverged_at=np.where(is_div, diverged * dt, np.inf), valid_samples=valid.astype(np.int64),
            dt=dt, save_every=self.save_every, model=self.model, road_input=self.road,
            force_law=self.force_law, hold=self.hold, simulated=run,
            stability_checked=np.zeros(n_particles, dtype=bool) if check is None else check.checked,
            asymptotically_stable=np.zeros(n_particles, dtype=bool) if check is None else check.stable,
            unstable_roots=np.full(n_particles, -1, dtype=np.int64) if check is None else check.unstable_roots,
            divergence_limit=float(limit),
        )


#: Floor of the input scale of the safety net (a zero road from rest stays exactly zero).
_SMALLEST_SCALE = 1e-12




def simulate(model: VehicleModel, road: Road, *, duration: float, dt: float = 1e-3, g=None,
             tau=None, history: History | None = None, force_law: ForceLaw | None = None,
             save_every: int = 1, divergence_limit: float | None = None,
             outputs: Sequence[str] = OUTPUTS, hold: str = "linear",
             keep_states: bool = True, check_stability: bool = True) -> SimulationResult:
    """Simulate the delayed loop for one or many ``(g, tau)`` pairs.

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
        State before t = 0 (default rest; on a measured profile the static equilibrium on
        its first sample, see :class:`Simulator`).
    force_law : ForceLaw, optional
        Instantaneous state feedback and limiter (default none).
    save_every : int
        Keep every `save_every`-th node.
    divergence_limit : float, optional
        The safety net's bound on each state component, m or m/s (default: relative to
        the input, see the module docstring).
    outputs : sequence of str
        Outputs to compute.
    hold : {"linear", "cubic"}
        Input hold: the paper's linear one (default, error ``O(dt^2)``) or the cubic
        Hermite one (error ``O(dt^4)``); see the module docstring.
    keep_states : bool
        Store the state histories (default True; False leaves ``states`` as ``None``).
    check_stability : bool
        Check each particle's closed loop first and simulate only those the analysis does
        not find unstable (default True; see the module docstring).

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
    >>> late = simulate(VehicleModel(), HarmonicRoad(), duration=2.0, g=1.5e5, tau=0.046)
    >>> late.stable.tolist(), late.simulated.tolist(), late.unstable_roots.tolist()
    ([False], [False], [2])
    >>> fast = simulate(VehicleModel(), HarmonicRoad(), duration=2.0, dt=0.01, hold="cubic",
    ...                 g=3000.0, tau=0.5)
    >>> bool(abs(fast.states[0, -1] - res.states[1, ::10][-1]).max() < 1e-5)
    True
    """
    sim = Simulator(model=model, road=road, duration=duration, dt=dt,
                    history=history,
                    force_law=_NO_LAW if force_law is None else force_law,
                    save_every=save_every, divergence_limit=divergence_limit, outputs=tuple(outputs),
                    hold=hold, keep_states=keep_states, check_stability=check_stability)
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
    h = transfer_function(model, lines.omega, outputs=outputs)
    arg = np.multiply.outer(t, lines.omega) + lines.phase
    result = {}
    for name in outputs:
        hz = h[name] * lines.amplitude
        # a |H| sin(wt + phi + arg H) = Im(a H e^{i(wt+phi)})
        result[name] = np.sin(arg) @ hz.real + np.cos(arg) @ hz.imag
    return result
