"""Inputs of a run: the force law, the history before t = 0, and the check that a step
resolves the road (see ``docs/simulation.md``)."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from .._validation import check_array, check_choice, check_real, refuse
from ..errors import ParameterError
from ..models.paper import STATE_NAMES
from ..plant import as_plant
from ..road import Road
from .one_channel import OneChannelSpace

__all__ = ["ForceLaw", "History", "PlantForceLaw", "PlantHistory", "RESOLUTION", "check_step"]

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


def _second_derivative(function: Callable, derivative: Callable | None, t: np.ndarray) -> np.ndarray:
    """Central differences of `derivative` (step ``1e-6`` s) if it is given, else second
    differences of `function` (step ``1e-4`` s)."""
    if derivative is not None:
        return np.asarray(_numeric_derivative(derivative, t), dtype=float)
    step = 1e-4 * max(1.0, float(np.max(np.abs(t)))) if t.size else 1e-4
    return np.asarray((np.asarray(function(t + step), float) - 2.0 * np.asarray(function(t), float)
                       + np.asarray(function(t - step), float)) / step**2, dtype=float)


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
    def equilibrium(cls, model, road_displacement: float, *,
                    force_law: "ForceLaw | None" = None) -> "History":
        """At rest, in static equilibrium on a road at height `road_displacement` (m).

        At rest the velocities vanish and the force is constant, ``f = g y_m + k . X +
        k_r x_r`` with only the displacement parts of the sensor and of ``k``; the
        displacements solve ``(K - b (g d + k_d)^T) q = (k3 e_u + b k_r) x_r``. For the
        paper's loop this is ``x_u = x_r``, ``x_s = x_p = (1 - g/k2) x_r`` (the actuator
        holds the body against the suspension spring; passive: every mass at ``x_r``). A
        saturated force is held at its limit. Default history of a measured profile (see
        :class:`Simulator`).

        `model` is a plant of one channel on six states and one contact, or an adapter
        carrying one (a ``VehicleModel``); the gain is its channel's.

        Raises
        ------
        ParameterError
            If the static problem is singular (no equilibrium).
        """
        space = OneChannelSpace.from_plant(as_plant(model, argument="model"))
        x_r = float(check_real("road_displacement", road_displacement))
        law = _NO_LAW if force_law is None else force_law
        d = space.displacement_row
        b = space.velocity
        k_d = law.state_gain[3:]
        g = space.gain
        stiffness = space.stiffness - np.outer(b, g * d + k_d)
        rhs = (space.road_vector + b * law.road_gain) * x_r
        try:
            q = np.linalg.solve(stiffness, rhs)
        except np.linalg.LinAlgError:
            raise ParameterError("the static equilibrium is not allowed here: the static stiffness "
                                 "with the feedback is singular (no equilibrium)") from None
        force = float((g * d + k_d) @ q + law.road_gain * x_r)
        if abs(force) > law.force_limit:
            force = math.copysign(law.force_limit, force)
            q = np.linalg.solve(space.stiffness, b * force + space.road_vector * x_r)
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
        ddx = _second_derivative(self.function, self.derivative, t)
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


def _named_values(label: str, values, names: tuple, what: str) -> dict[str, float]:
    """A mapping of names (from `names`) to finite floats, checked entry by entry."""
    if values is None:
        return {}
    if not isinstance(values, Mapping):
        raise refuse(label, values, f"must be a mapping of {what} name -> number")
    out = {}
    for key, value in values.items():
        if not isinstance(key, str) or (names and key not in names):
            raise refuse(f"{label}[{key!r}]", value, f"the {what}s are {', '.join(names)}" if names
                         else f"keys must be {what} names")
        out[key] = float(check_real(f"{label}[{key!r}]", value))
    return out


def _frozen_mapping(label: str, values, what: str) -> MappingProxyType:
    return MappingProxyType(_named_values(label, values, (), what))


#: How a plant's history is given (:class:`PlantHistory`).
HISTORY_KINDS = ("rest", "constant", "function", "equilibrium")


@dataclass(frozen=True, eq=False, kw_only=True)
class PlantHistory:
    """A plant's state ``X(t)`` for ``t <= 0``, by the plant's state names.

    Build it with :meth:`rest` (the default), :meth:`constant`, :meth:`from_function` or
    :meth:`equilibrium`; :func:`~tdsuspension.simulation.simulate` checks the names
    against the plant's ``state_names`` (velocities m/s or rad/s, displacements m or rad).

    Parameters
    ----------
    kind : {"rest", "constant", "function", "equilibrium"}
    state : mapping of str -> float, optional
        ``"constant"``: the state before t = 0 (states not named are zero).
    function, derivative : callable, optional
        ``"function"``: ``function(t) -> X`` for an array of times ``t <= 0`` (shape (n,)),
        an array of shape (n, n_states) in the order of ``Plant.state_names``;
        `derivative` the same for ``Xdot`` (default central differences, step 1e-6 s).
    initial : mapping of str -> float, optional
        ``X(0)`` where it differs from the history's value at ``t = 0`` (a jump at the
        start); states not named keep the history's value.
    road_height : float, optional
        ``"equilibrium"``: at rest in the loop's static equilibrium on a level road at this
        height, m (every particle its own, from its gains; a saturated channel at its limit).

    Examples
    --------
    >>> PlantHistory.constant({"front_wheel_displacement": 0.01}).kind
    'constant'
    """

    kind: str = "rest"
    state: Mapping | None = None
    function: Callable | None = None
    derivative: Callable | None = None
    initial: Mapping | None = None
    road_height: float | None = None

    def __post_init__(self) -> None:
        check_choice("history.kind", self.kind, HISTORY_KINDS)
        given = {"state": self.state is not None, "function": self.function is not None,
                 "road_height": self.road_height is not None}
        needs = {"rest": (), "constant": ("state",), "function": ("function",), "equilibrium": ("road_height",)}
        for name, present in given.items():
            if present != (name in needs[self.kind]):
                raise ParameterError(f"history.{name} is not allowed {'with' if present else 'missing for'} "
                                     f"kind = {self.kind!r}: {self.kind!r} takes "
                                     f"{', '.join(needs[self.kind]) or 'no state'}")
        if self.derivative is not None and self.kind != "function":
            raise ParameterError(f"history.derivative is not allowed with kind = {self.kind!r}: only with "
                                 "kind = 'function'")
        for name in ("function", "derivative"):
            value = getattr(self, name)
            if value is not None and not callable(value):
                raise refuse(f"history.{name}", value, "must be callable")
        if self.state is not None:
            object.__setattr__(self, "state", _frozen_mapping("history.state", self.state, "state"))
        if self.initial is not None:
            object.__setattr__(self, "initial", _frozen_mapping("history.initial", self.initial, "state"))
        if self.road_height is not None:
            object.__setattr__(self, "road_height", float(check_real("history.road_height", self.road_height)))

    @classmethod
    def rest(cls) -> "PlantHistory":
        """Every state zero before t = 0 (the default)."""
        return cls()

    @classmethod
    def constant(cls, state: Mapping, *, initial: Mapping | None = None) -> "PlantHistory":
        """A constant state before t = 0 (a displaced vehicle released at t = 0)."""
        return cls(kind="constant", state=state, initial=initial)

    @classmethod
    def from_function(cls, function: Callable, *, derivative: Callable | None = None,
                      initial: Mapping | None = None) -> "PlantHistory":
        """A given past ``X(t)``, ``t <= 0`` (see the class's parameters)."""
        return cls(kind="function", function=function, derivative=derivative, initial=initial)

    @classmethod
    def equilibrium(cls, road_height: float, *, initial: Mapping | None = None) -> "PlantHistory":
        """At rest in the loop's static equilibrium on a level road at `road_height`, m."""
        return cls(kind="equilibrium", road_height=road_height, initial=initial)

    @property
    def is_rest(self) -> bool:
        return self.kind == "rest" and not self.initial

    def check(self, state_names: tuple) -> None:
        """Refuse a state name the plant does not have (one line naming the entry)."""
        for label, values in (("history.state", self.state), ("history.initial", self.initial)):
            _named_values(label, values, state_names, "state")

    def vector(self, state_names: tuple, values: Mapping | None) -> np.ndarray:
        x = np.zeros(len(state_names))
        for name, value in (values or {}).items():
            x[state_names.index(name)] = value
        return x

    def sample(self, state_names: tuple, t: np.ndarray, *, second: bool) -> tuple:
        """``(X, Xdot, Xddot or None)`` at times ``t <= 0``, each (len(t), n_states), for
        every kind but ``"equilibrium"`` (whose state depends on the particle's gains)."""
        t = np.asarray(t, dtype=float)
        n = len(state_names)
        if self.kind in ("rest", "constant"):
            x = np.broadcast_to(self.vector(state_names, self.state), (t.size, n)).copy()
            return x, np.zeros((t.size, n)), np.zeros((t.size, n)) if second else None
        if self.kind != "function":
            raise ParameterError(f"history.kind = {self.kind!r} is not allowed here: it needs the particle's gains")
        x = np.asarray(self.function(t), dtype=float)
        dx = np.asarray(self.derivative(t) if self.derivative is not None
                        else _numeric_derivative(self.function, t), dtype=float)
        ddx = _second_derivative(self.function, self.derivative, t) if second else None
        for name, a in (("history.function", x), ("history.derivative", dx), ("history second derivative", ddx)):
            if a is None:
                continue
            if a.shape != (t.size, n):
                raise ParameterError(f"{name} returned shape {a.shape}, which is not allowed: must be "
                                     f"({t.size}, {n}), one column per state ({', '.join(state_names)})")
            if not np.all(np.isfinite(a)):
                raise ParameterError(f"{name} returned a non-finite value, which is not allowed")
        return x, dx, ddx

    def initial_state(self, state_names: tuple, left: np.ndarray) -> np.ndarray:
        """``X(0)``: the history's value at ``t = 0`` (`left`) with :attr:`initial`'s entries."""
        x0 = np.array(left, dtype=float)
        for name, value in (self.initial or {}).items():
            x0[state_names.index(name)] = value
        return x0

    def to_dict(self) -> dict[str, object]:
        return {"kind": self.kind, "state": None if self.state is None else dict(self.state),
                "initial": None if self.initial is None else dict(self.initial),
                "road_height_m": self.road_height}


@dataclass(frozen=True, eq=False)
class ForceTerms:
    """A :class:`PlantForceLaw` resolved on one plant (:meth:`PlantForceLaw.terms`).

    Attributes
    ----------
    folded_state, folded_road : ndarray, shapes (n_actuators, n_states), (n_actuators, n_contacts)
        The instantaneous feedback folded into the system matrices (actuators without a
        limited or dissipative-only channel).
    channel_state, channel_road : ndarray, shapes (K, n_states), (K, n_contacts)
        The feedback inside a channel's limiter or device (its actuator's, moved there).
    limits : ndarray, shape (K,)
        Each channel's force limit, N (``inf``: none).
    dissipative : ndarray of bool, shape (K,)
        The channels whose device may only dissipate.
    state_gain : ndarray, shape (n_actuators, n_states)
        The whole instantaneous state feedback ``K_x``, folded or not (the linear loop the
        stability screen decides).
    """

    folded_state: np.ndarray
    folded_road: np.ndarray
    channel_state: np.ndarray
    channel_road: np.ndarray
    limits: np.ndarray
    dissipative: np.ndarray
    state_gain: np.ndarray


@dataclass(frozen=True, eq=False, kw_only=True)
class PlantForceLaw:
    """How a plant's actuator forces are formed, by the plant's names:
    ``f_a(t) = sum_(j on a) device_j(limit_j(g_j y_j(t - tau_j) + [K_a X + K_r,a r])) + [K_a X + K_r,a r]``,
    the actuator's instantaneous feedback (in brackets) inside the limiter and device of
    the channel on it if that channel has one, outside otherwise.

    Parameters
    ----------
    force_limits : mapping of channel name -> float, optional
        Saturation of a channel's force, ``|g_j y_j(t - tau_j) (+ K_a X + K_r,a r)| <= limit``,
        N (> 0).
    state_feedback : mapping of actuator name -> (mapping of state name -> float), optional
        Instantaneous linear state feedback ``K_a,i`` (N per m/s, N/m, N per rad/s, N/rad).
        Outside a limiter it is folded into the system matrix, so the step stays exact.
    road_feedback : mapping of actuator name -> (mapping of contact node -> float), optional
        Feed-forward of the road under each contact, N/m (a law designed in road-relative
        coordinates needs it).
    dissipative_only : collection of channel names, optional
        Semi-active devices: the channel's force is zero at every node where it would put
        power into the vehicle (``f * v > 0``, ``v`` the actuator's relative velocity, its
        ``on`` end's minus its reaction's), as a clipped skyhook damper.

    A limit or a dissipative-only device on a channel whose actuator has an instantaneous
    feedback bounds the whole force (delayed part and feedback); the actuator must then
    carry that channel alone.

    Examples
    --------
    >>> PlantForceLaw(force_limits={"front": 2000.0}).is_linear
    False
    >>> PlantForceLaw(dissipative_only=["front"]).to_dict()["dissipative_only"]
    ['front']
    """

    force_limits: Mapping = field(default_factory=dict)
    state_feedback: Mapping = field(default_factory=dict)
    road_feedback: Mapping = field(default_factory=dict)
    dissipative_only: tuple = ()

    def __post_init__(self) -> None:
        limits = _named_values("force_limits", self.force_limits, (), "channel")
        for name, value in limits.items():
            if not value > 0:
                raise refuse(f"force_limits[{name!r}]", value, "must be > 0 (N)")
        object.__setattr__(self, "force_limits", MappingProxyType(limits))
        for label, what in (("state_feedback", "state"), ("road_feedback", "contact")):
            rows = getattr(self, label)
            if not isinstance(rows, Mapping):
                raise refuse(label, rows, f"must be a mapping of actuator name -> (mapping of {what} name -> gain)")
            checked = {}
            for actuator, row in rows.items():
                if not isinstance(actuator, str):
                    raise refuse(f"{label}[{actuator!r}]", row, "keys must be actuator names")
                checked[actuator] = _frozen_mapping(f"{label}[{actuator!r}]", row, what)
            object.__setattr__(self, label, MappingProxyType(checked))
        names = self.dissipative_only
        if isinstance(names, str) or not all(isinstance(n, str) for n in _iterable(names)):
            raise refuse("dissipative_only", names, "must be a collection of channel names")
        object.__setattr__(self, "dissipative_only", tuple(dict.fromkeys(names)))

    @classmethod
    def from_gains(cls, plant, *, state_gain=None, road_gain=None,
                   force_limits: Mapping | None = None, dissipative_only=()) -> "PlantForceLaw":
        """From the matrices ``K_x`` (n_actuators, n_states) and ``K_r`` (n_actuators,
        n_contacts) of :meth:`Controller.plant_gains <tdsuspension.controllers.Controller.plant_gains>`."""
        rows = {}
        for label, gain, names in (("state_gain", state_gain, plant.state_names),
                                   ("road_gain", road_gain, tuple(c.node for c in plant.contacts))):
            if gain is None:
                rows[label] = {}
                continue
            k = check_array(label, gain, ndim=2)
            if k.shape != (len(plant.actuator_names), len(names)):
                raise ParameterError(f"{label} of shape {k.shape} is not allowed: must be "
                                     f"({len(plant.actuator_names)}, {len(names)}), one row per actuator")
            rows[label] = {a: {n: float(v) for n, v in zip(names, k[i]) if v != 0.0}
                           for i, a in enumerate(plant.actuator_names) if np.any(k[i])}
        return cls(force_limits=dict(force_limits or {}), state_feedback=rows["state_gain"],
                   road_feedback=rows["road_gain"], dissipative_only=tuple(dissipative_only))

    @property
    def is_linear(self) -> bool:
        """True without a limiter or a dissipative-only device."""
        return not self.force_limits and not self.dissipative_only

    @property
    def has_feedback(self) -> bool:
        """True with an instantaneous state or road feedback."""
        return bool(self.state_feedback or self.road_feedback)

    def gains(self, plant) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(K_x, K_r, limits)`` of `plant`: shapes (n_actuators, n_states),
        (n_actuators, n_contacts), (n_channels,) (``inf``: no limit).

        Raises
        ------
        ParameterError
            For a name the plant does not have.
        """
        actuators = plant.actuator_names
        contacts = tuple(c.node for c in plant.contacts)
        _named_values("force_limits", self.force_limits, plant.channel_names, "channel")
        k_x = np.zeros((len(actuators), len(plant.state_names)))
        k_r = np.zeros((len(actuators), len(contacts)))
        for label, rows, names, k in (("state_feedback", self.state_feedback, plant.state_names, k_x),
                                      ("road_feedback", self.road_feedback, contacts, k_r)):
            for actuator, row in rows.items():
                if actuator not in actuators:
                    raise refuse(f"{label}[{actuator!r}]", dict(row),
                                 f"the actuators of {plant.name!r} are {', '.join(actuators)}")
                _named_values(f"{label}[{actuator!r}]", row, names, "state" if k is k_x else "contact")
                for name, value in row.items():
                    k[actuators.index(actuator), names.index(name)] = value
        limits = np.full(len(plant.channel_names), math.inf)
        for name, value in self.force_limits.items():
            limits[plant.channel_names.index(name)] = value
        return k_x, k_r, limits

    def terms(self, plant) -> ForceTerms:
        """The law on `plant`: which feedback is folded into the matrices and which stays
        inside a channel's limiter or device.

        Raises
        ------
        ParameterError
            For a name the plant does not have, or a limited or dissipative-only channel
            whose actuator has an instantaneous feedback and carries another channel too
            (the limit would not say which force it bounds).
        """
        k_x, k_r, limits = self.gains(plant)
        for name in self.dissipative_only:
            if name not in plant.channel_names:
                raise refuse("dissipative_only", list(self.dissipative_only),
                             f"{name!r} is not a channel of {plant.name!r} (its channels: "
                             f"{', '.join(plant.channel_names)})")
        dissipative = np.array([c.name in self.dissipative_only for c in plant.channels], dtype=bool)
        channel_x = np.zeros((len(plant.channels), k_x.shape[1]))
        channel_r = np.zeros((len(plant.channels), k_r.shape[1]))
        folded_x, folded_r = k_x.copy(), k_r.copy()
        actuators = [c.actuator for c in plant.channels]
        for j, ch in enumerate(plant.channels):
            a = plant.actuator_names.index(ch.actuator)
            if not (np.isfinite(limits[j]) or dissipative[j]) or not (np.any(k_x[a]) or np.any(k_r[a])):
                continue
            if actuators.count(ch.actuator) > 1:
                option = (f"force_limits[{ch.name!r}] = {float(limits[j])!r}" if np.isfinite(limits[j])
                          else f"dissipative_only = {list(self.dissipative_only)!r}")
                others = ", ".join(c.name for c in plant.channels if c.actuator == ch.actuator and c is not ch)
                raise ParameterError(
                    f"{option} is not allowed together with the instantaneous feedback on actuator {ch.actuator!r}, "
                    f"which also carries channel(s) {others}: the limiter bounds one channel's force and its "
                    "actuator's feedback, so that actuator must carry that channel alone")
            channel_x[j], channel_r[j] = k_x[a], k_r[a]
            folded_x[a], folded_r[a] = 0.0, 0.0
        return ForceTerms(folded_state=folded_x, folded_road=folded_r, channel_state=channel_x,
                          channel_road=channel_r, limits=limits, dissipative=dissipative, state_gain=k_x)

    def to_dict(self) -> dict[str, object]:
        return {"force_limits": dict(self.force_limits),
                "state_feedback": {a: dict(r) for a, r in self.state_feedback.items()},
                "road_feedback": {a: dict(r) for a, r in self.road_feedback.items()},
                "dissipative_only": list(self.dissipative_only)}


def _iterable(value) -> tuple:
    try:
        return tuple(value)
    except TypeError:
        return (None,)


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


