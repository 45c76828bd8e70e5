"""The delayed-resonator condition: complete cancellation of the body motion at one frequency.

For a harmonic road ``x_r = a sin(w t)`` the body equation (the paper's Eq. 2) reads

``m_s xddot_s + c1 (xdot_s - xdot_p) + k1 (x_s - x_p) + c2 (xdot_s - xdot_u)
+ k2 (x_s - x_u) + f = 0``.

If the actuator force equals the suspension force on the body, ``f = (k2 + c2 d/dt) x_u``,
then ``x_s = x_p = 0`` solves the passenger and body equations, and the wheel alone
obeys ``m_u xddot_u + k3 x_u = k3 x_r``. With the delayed feedback of the measured signal
``y_m = d . q + v . qdot`` (only its wheel components ``d_u``, ``v_u`` matter while
``x_s = x_p = 0``) this is, at ``s = i w``,

``g e^{-i w tau} (d_u + i w v_u) = k2 + i c2 w``

(the notes' delayed-resonator condition; paper sensor ``y_m = x_u``: ``d_u = 1, v_u = 0``).
Writing ``(k2 + i c2 w) / (d_u + i w v_u) = R e^{i theta}``, the solutions are

``g = +R``, ``tau = (2 pi k - theta) / w`` and ``g = -R``, ``tau = (2 pi k + pi - theta) / w``,

``k`` integer -- a ladder of equivalent delays ``2 pi / w`` apart. In the steady state every
one of them gives the same response: body and passenger at rest, suspension deflection
``|x_u| = a k3 / |k3 - m_u w^2|`` and tyre load ``k3 |x_u - x_r|``. Whether the loop is
stable there is a separate question (:func:`tdsuspension.stability.stable_mask`); for
Table 1 and ``w = 6.6`` rad/s, ``R = 18815.15 N/m`` lies in the delay-independent region.

The condition is derived for the seat-quarter-car structure (passenger, body, wheel; the
actuator between body and wheel): a plant of that structure is recognised by
:func:`tdsuspension.models.paper.paper_parameters`, whatever its name.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validation import check_real, refuse
from ..errors import ParameterError
from ..models.paper import paper_feedback, paper_parameters
from ..plant import as_plant

__all__ = ["DelayedResonator", "delayed_resonator"]


@dataclass(frozen=True, eq=False)
class DelayedResonator:
    """Solutions of the delayed-resonator condition in a delay range.

    Attributes
    ----------
    omega : float
        Road frequency, rad/s.
    gain : float
        ``R``, the magnitude of the resonator gain (N/m for a displacement sensor).
    theta : float
        ``arg((k2 + i c2 w)/(d_u + i w v_u))``, rad.
    g, tau : ndarray, shape (n,)
        The solutions ``(g_j, tau_j)`` with ``tau_min <= tau_j <= tau_max``, by delay.
    branch : ndarray of int, shape (n,)
        ``k`` of each solution.
    wheel_amplitude_per_road : float
        Steady-state ``|x_u| / a = k3 / |k3 - m_u w^2|`` at every solution.
    """

    omega: float
    gain: float
    theta: float
    g: np.ndarray
    tau: np.ndarray
    branch: np.ndarray
    wheel_amplitude_per_road: float

    def to_dict(self) -> dict[str, object]:
        return {"omega": self.omega, "gain": self.gain, "theta": self.theta,
                "g": self.g.tolist(), "tau": self.tau.tolist(), "branch": self.branch.tolist(),
                "wheel_amplitude_per_road": self.wheel_amplitude_per_road}


def delayed_resonator(model, omega: float, *, tau_max: float,
                      tau_min: float = 0.0) -> DelayedResonator:
    """Every ``(g, tau)`` with ``tau_min <= tau <= tau_max`` that cancels the body motion.

    Parameters
    ----------
    model : Plant or an adapter carrying one (the paper's ``VehicleModel``)
        A vehicle of the seat-quarter-car structure with its delayed channel; the actuator
        must act between body and wheel.
    omega : float
        Frequency of the harmonic road, rad/s.
    tau_max, tau_min : float
        Delay range, s.

    Returns
    -------
    DelayedResonator

    Raises
    ------
    ParameterError
        For a plant of another structure, an actuator other than ``body_wheel``, a sensor
        that does not see the wheel, or an invalid range.

    Examples
    --------
    The paper's harmonic optimum is the first positive-gain solution:

    >>> from tdsuspension.models import load_model
    >>> r = delayed_resonator(load_model("seat-quarter-car"), 6.6, tau_max=1.0)
    >>> [(round(float(g), 4), round(float(t), 6)) for g, t in zip(r.g, r.tau)]
    [(-18815.1535, 0.392046), (18815.1535, 0.868044)]
    """
    try:
        plant = as_plant(model, argument="model")
    except ParameterError:
        raise refuse("model", model, "must be a Plant of the seat-quarter-car structure or an adapter "
                     "carrying one (the paper's VehicleModel)") from None
    p = paper_parameters(plant)
    if p is None:
        raise ParameterError(
            f"model {plant.name!r} is not allowed here: the delayed-resonator condition is derived for the "
            "seat-quarter-car structure (passenger, body, wheel; one channel of the paper's sensors and actuators)",
            parameter="model")
    omega = check_real("omega", omega, positive=True)
    tau_min = check_real("tau_min", tau_min, nonnegative=True)
    tau_max = check_real("tau_max", tau_max, low=tau_min)
    sensor_name, actuator = paper_feedback(plant)
    if actuator != "body_wheel":
        raise ParameterError(
            f"actuator = {actuator!r} is not allowed here: the delayed-resonator "
            "condition is derived for the body_wheel actuator"
        )
    row = np.asarray(plant.matrices.sensors[0], dtype=float)     # [v; d] on [qdot; q]
    wheel = plant.dof_names.index("wheel")
    sensor = complex(row[plant.n_dof + wheel], omega * row[wheel])
    if sensor == 0:
        raise ParameterError(
            f"sensor = {sensor_name!r} is not allowed here: it does not measure the "
            "wheel, so the body cannot be cancelled by this feedback"
        )
    target = complex(p.k2, p.c2 * omega) / sensor
    gain, theta = abs(target), math.atan2(target.imag, target.real)
    solutions = []
    for sign, shift in ((1.0, 0.0), (-1.0, math.pi)):
        # tau = (2 pi k + shift - theta) / omega  within [tau_min, tau_max]
        first = math.ceil((tau_min * omega - shift + theta) / (2.0 * math.pi))
        last = math.floor((tau_max * omega - shift + theta) / (2.0 * math.pi))
        for k in range(first, last + 1):
            solutions.append(((2.0 * math.pi * k + shift - theta) / omega, sign * gain, k))
    solutions.sort()
    tau = np.array([s[0] for s in solutions])
    return DelayedResonator(
        omega=omega, gain=gain, theta=theta, g=np.array([s[1] for s in solutions]), tau=tau,
        branch=np.array([s[2] for s in solutions], dtype=int),
        wheel_amplitude_per_road=p.k3 / abs(p.k3 - p.m_u * omega**2))
