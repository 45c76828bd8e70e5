"""Inputs of a run: the force law, the history before t = 0, and the check that a step
resolves the road (see ``docs/simulation.md``)."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .._validation import check_array, check_real
from ..errors import ParameterError
from ..model import STATE_NAMES, VehicleModel
from ..road import Road

__all__ = ["ForceLaw", "History", "RESOLUTION", "check_step"]

_N = 6  # state dimension of the paper's model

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


#: The step must resolve the road: ``omega_max * dt <= RESOLUTION`` for its fastest
#: component (at least 2 pi steps per period; the linear hold's error there is about
#: ``(omega dt)^2 / 12``, 8 %, the cubic hold's 0.1 %). A coarser step would alias the
#: excitation and is refused.
RESOLUTION = 1.0

_REST = History()
_NO_LAW = ForceLaw()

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


