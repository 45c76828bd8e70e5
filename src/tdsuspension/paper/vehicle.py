"""Equations of motion of the 3-DOF seat-body-wheel model with delayed feedback.

Generalised coordinates ``q = [x_p, x_s, x_u]`` (passenger/seat, body, wheel; m, upward)
and road displacement ``x_r`` (m). The paper's Eq. (1)-(3) read, in matrix form,

.. math::

    M \\ddot q + C \\dot q + K q = b\\, f(t) + k_3 e_u\\, x_r(t),

with ``M = diag(m_p, m_s, m_u)``,

``C = [[c1, -c1, 0], [-c1, c1 + c2, -c2], [0, -c2, c2]]``,
``K = [[k1, -k1, 0], [-k1, k1 + k2, -k2], [0, -k2, k2 + k3]]``,

``e_u = [0, 0, 1]`` and the actuator direction ``b``. The paper's actuator acts between
body and wheel: ``+f`` stands on the left-hand side of the body equation (2) and ``-f`` on
that of the wheel equation (3), so ``b = [0, -1, +1]`` (a positive force pushes the body
down and the wheel up).

The control force is the delayed feedback ``f(t) = g * y_m(t - tau)`` of a measured signal
``y_m = d . q + v . qdot`` (the paper: ``y_m = x_u``, ``d = e_u``, ``v = 0``).

State space (the paper's Eq. 5, re-derived; the printed matrices are garbled): with the
state in the paper's order ``X = [xdot_p, xdot_s, xdot_u, x_p, x_s, x_u]``,

``Xdot = A X + B f + E x_r``,  ``A = [[-M^-1 C, -M^-1 K], [I, 0]]``,
``B = [M^-1 b; 0]``,  ``E = [M^-1 k3 e_u; 0]``,

and the outputs ``Y = C_y X + D_y f + F_y x_r``. Substituting the feedback gives the
delay-differential equation ``Xdot(t) = A X(t) + A_tau X(t - tau) + E x_r(t)`` with
``A_tau = g B c^T`` and ``c = [v; d]`` the sensor row in state coordinates.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .._characteristic import characteristic_matrix as plant_characteristic_matrix
from .._validation import check_choice
from ..errors import ParameterError
from ..controllers.vehicle import ChannelSetting
from ..models.paper import ACTUATORS, OUTPUTS, SENSORS, STATE_NAMES, SeatQuarterCarParameters, paper_channel
from .parameters import VehicleParameters

__all__ = [
    "DelayedFeedback",
    "VehicleModel",
    "StateSpace",
    "SENSORS",
    "ACTUATORS",
    "OUTPUTS",
    "STATE_NAMES",
]


@dataclass(frozen=True, kw_only=True)
class DelayedFeedback(ChannelSetting):
    """Delayed linear feedback ``f(t) = g * y_m(t - tau)`` (the paper: ``y_m = x_u``).

    Parameters
    ----------
    g : float
        Feedback gain: N/m for a displacement sensor, N s/m for a velocity sensor.
        Default 0 (passive suspension); ``|g| <= 1e8`` (:mod:`tdsuspension.limits`).
    tau : float
        Delay, s; ``0 <= tau <= 100``.
    sensor : str
        The measured signal, one of :data:`SENSORS` (default ``"wheel_displacement"``).
    actuator : str
        Where the force acts, one of :data:`ACTUATORS` (default ``"body_wheel"``).

    Examples
    --------
    >>> DelayedFeedback(g=18815.1535, tau=0.868044).is_active
    True
    """

    @property
    def gain_unit(self) -> str:
        """Unit of g for this sensor."""
        d, _ = SENSORS[self.sensor]
        return "N/m" if any(d) else "N s/m"


@dataclass(frozen=True)
class StateSpace:
    """State-space matrices of the paper's Eq. (5), re-derived from Eq. (4).

    ``Xdot = A X + B f + E x_r`` and ``Y = C X + D f + F x_r`` with the state in the order
    of :data:`STATE_NAMES` and the outputs in the order of :data:`OUTPUTS`. ``sensor`` is
    the row ``c`` with ``y_m = c . X``; ``A_delay = g B c^T`` is the matrix multiplying
    ``X(t - tau)`` in the closed loop.
    """

    A: np.ndarray
    B: np.ndarray
    E: np.ndarray
    C: np.ndarray
    D: np.ndarray
    F: np.ndarray
    sensor: np.ndarray
    A_delay: np.ndarray
    tau: float
    state_names: tuple[str, ...] = STATE_NAMES
    output_names: tuple[str, ...] = OUTPUTS

    def output_index(self, name: str) -> int:
        check_choice("output", name, self.output_names)
        return self.output_names.index(name)

    def to_dict(self) -> dict[str, object]:
        return {
            "A": self.A.tolist(), "B": self.B.tolist(), "E": self.E.tolist(),
            "C": self.C.tolist(), "D": self.D.tolist(), "F": self.F.tolist(),
            "sensor": self.sensor.tolist(), "A_delay": self.A_delay.tolist(),
            "tau": self.tau, "state_names": list(self.state_names),
            "output_names": list(self.output_names),
        }


@dataclass(frozen=True)
class VehicleModel:
    """The 3-DOF seat-body-wheel model with a delayed feedback loop.

    Parameters
    ----------
    parameters : VehicleParameters
        Masses, stiffnesses and dampings (default: the paper's Table 1); the preset's
        record :class:`~tdsuspension.models.paper.SeatQuarterCarParameters` is taken as
        the VehicleParameters of the same values.
    feedback : DelayedFeedback
        The control loop (default: none, i.e. the passive suspension).

    Examples
    --------
    >>> model = VehicleModel()
    >>> float(model.stiffness_matrix[2, 2])
    206000.0
    >>> active = model.with_feedback(g=18815.1535, tau=0.868044)
    >>> active.feedback.tau
    0.868044
    """

    parameters: VehicleParameters = field(default_factory=VehicleParameters)
    feedback: DelayedFeedback = field(default_factory=DelayedFeedback)

    def __post_init__(self) -> None:
        if type(self.parameters) is SeatQuarterCarParameters:
            object.__setattr__(self, "parameters", VehicleParameters(**self.parameters.to_dict()))
        if not isinstance(self.parameters, VehicleParameters):
            raise ParameterError(f"parameters = {self.parameters!r} is not allowed: must be a VehicleParameters")
        if not isinstance(self.feedback, DelayedFeedback):
            raise ParameterError(f"feedback = {self.feedback!r} is not allowed: must be a DelayedFeedback")

    def with_feedback(self, **changes) -> "VehicleModel":
        """Copy with the feedback's fields changed, e.g. ``with_feedback(g=1e4, tau=0.1)``."""
        allowed = [f.name for f in dataclasses.fields(DelayedFeedback)]
        for name in changes:
            if name not in allowed:
                raise ParameterError(f"with_feedback({name}=...) is not allowed: the feedback's "
                                     f"fields are {', '.join(allowed)}", parameter=name)
        return dataclasses.replace(self, feedback=dataclasses.replace(self.feedback, **changes))

    def passive(self) -> "VehicleModel":
        """The same vehicle without control force."""
        return dataclasses.replace(self, feedback=DelayedFeedback())

    # ------------------------------------------------------------------ second-order form
    @cached_property
    def plant(self):
        """The same vehicle and channel as a :class:`~tdsuspension.plant.Plant` (the
        ``seat-quarter-car`` preset): the source of every matrix below."""
        fb = self.feedback
        return self.parameters.to_plant(channel=paper_channel(
            gain=fb.g, delay=fb.tau, sensor=fb.sensor, actuator=fb.actuator))

    @cached_property
    def _actuator_index(self) -> int:
        return self.plant.actuator_names.index(self.plant.channels[0].actuator)

    @cached_property
    def mass_matrix(self) -> np.ndarray:
        """M of Eq. (1)-(3), kg."""
        return np.array(self.plant.matrices.M)

    @cached_property
    def damping_matrix(self) -> np.ndarray:
        """C of Eq. (1)-(3), N s/m."""
        return np.array(self.plant.matrices.C)

    @cached_property
    def stiffness_matrix(self) -> np.ndarray:
        """K of Eq. (1)-(3), N/m."""
        return np.array(self.plant.matrices.K)

    @cached_property
    def road_vector(self) -> np.ndarray:
        """Generalised force per unit road displacement, ``k3 e_u`` (N/m)."""
        return np.array(self.plant.matrices.K_road[:, 0])

    @cached_property
    def actuator_vector(self) -> np.ndarray:
        """Generalised force per unit actuator force f, the vector b."""
        return np.array(self.plant.matrices.B[:, self._actuator_index])

    @cached_property
    def sensor_rows(self) -> tuple[np.ndarray, np.ndarray]:
        """(d, v): the measured signal is ``d . q + v . qdot``."""
        row = self.plant.matrices.sensors[0]
        return np.array(row[3:]), np.array(row[:3])

    def characteristic_matrix(self, s, delay_factor=None) -> np.ndarray:
        """``Z(s) = M s^2 + C s + K - g e^{-s tau} b (d + s v)^T``.

        Parameters
        ----------
        s : complex or array of complex, shape (n,)
            Laplace variable(s), 1/s.
        delay_factor : complex or array, optional
            The value standing for ``e^{-s tau}`` (default: computed from the feedback's
            delay). Passing it separately lets the stability analysis treat it as a
            variable.

        Returns
        -------
        ndarray, shape (..., 3, 3), complex
        """
        return plant_characteristic_matrix(self.plant, s, delay_factors=delay_factor)

    def second_order_acceleration(self, q, qdot, x_r, f) -> np.ndarray:
        """``qddot`` from Eq. (4) for given positions, velocities, road input and force."""
        rhs = (self.actuator_vector * f + self.road_vector * x_r
               - self.damping_matrix @ qdot - self.stiffness_matrix @ q)
        return np.linalg.solve(self.mass_matrix, rhs)

    # ------------------------------------------------------------------ state-space form
    @cached_property
    def state_space(self) -> StateSpace:
        """State-space matrices of Eq. (5) (see the module docstring), from the plant."""
        m = self.plant.matrices
        a = self._actuator_index
        n_out = len(OUTPUTS)
        return StateSpace(A=np.array(m.A), B=np.array(m.B_x[:, a]), E=np.array(m.E[:, 0]),
                          C=np.array(m.C_y[:n_out]), D=np.array(m.D_y[:n_out, a]),
                          F=np.array(m.F_y[:n_out, 0]), sensor=np.array(m.sensors[0]),
                          A_delay=np.array(self.plant.delayed_matrices()[0]), tau=self.feedback.tau)

    def to_dict(self) -> dict[str, object]:
        return {"parameters": self.parameters.to_dict(), "feedback": self.feedback.to_dict()}
