"""Backstepping: the paper's baseline controller, derived for the paper's seat-body-wheel model."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .._validation import check_real
from ..errors import ParameterError
from ..controllers.base import _Active, _zero_gains
from ..controllers.vehicle import _parameters
from ..controllers.registry import register_controller
from ..controllers.tuned import TUNED_PARAMETERS
from ..plant import as_plant
from .parameters import VehicleParameters

__all__ = ["Backstepping"]


@dataclass(frozen=True, kw_only=True)
class Backstepping(_Active):
    """Backstepping active suspension, the paper's baseline ("inverse control").

    The paper does not give its design; this one follows the errata sheet's outline and is
    derived here. The body equation (2) with the actuator reads

    ``m_s xddot_s = F_p - f``,
    ``F_p = k1 (x_p - x_s) + c1 (xdot_p - xdot_s) + k2 (x_u - x_s) + c2 (xdot_u - xdot_s)``

    (``F_p``: the passive seat and suspension forces on the body).

    Step 1 (states and virtual control). Regulate the body: ``z1 = x_s``. Treat the body
    velocity as the virtual control of ``z1dot = xdot_s`` and choose
    ``alpha(z1) = -k_a z1`` (``k_a > 0``, 1/s); the error of the virtual control is
    ``z2 = xdot_s - alpha = xdot_s + k_a z1``, so ``z1dot = -k_a z1 + z2``.

    Step 2 (the force). ``m_s z2dot = F_p - f + m_s k_a xdot_s``. Choose

    ``f = F_p - c_w (xdot_u - xdot_s) + m_s k_a xdot_s + k_p z1 + k_b z2``

    so that ``m_s z2dot = -k_p z1 - k_b z2 + c_w (xdot_u - xdot_s)``.

    Lyapunov argument. ``V = k_p z1^2 / 2 + m_s z2^2 / 2`` (J) gives

    ``Vdot = -k_p k_a z1^2 - k_b z2^2 + c_w z2 (xdot_u - xdot_s)``.

    With ``c_w = 0`` (the errata sheet's design; there ``k_p = 1`` N/m, the weight that
    makes V dimensionally consistent) ``Vdot <= 0`` with equality only at ``z = 0``: the
    body converges exponentially to rest whatever the road does. But then the body is
    decoupled, the seat is a passive oscillator on a fixed base and the wheel obeys
    ``m_u xddot_u + k3 x_u = k3 x_r + (decaying terms)``: with no tyre damping in
    Table 1 the wheel is an *undamped* oscillator at ``sqrt(k3 / m_u)`` (68.5 rad/s) --
    the closed loop is only marginally stable, and :meth:`stability` says so. The term
    ``c_w (xdot_u - xdot_s)`` (``wheel_damping``) leaves that much of the suspension
    damping uncancelled; for the body it is an input, and
    ``Vdot <= -k_p k_a z1^2 - (k_b/2) z2^2 + c_w^2 (xdot_u - xdot_s)^2 / (2 k_b)``,
    i.e. the body subsystem is input-to-state stable with respect to the suspension
    velocity, while the wheel gains the damping ``c_w``. Asymptotic stability of the
    whole loop is then checked on the eigenvalues (:meth:`stability`).

    Closed-loop body: ``m_s xddot_s + (m_s k_a + k_b + c_w) xdot_s + (k_p + k_b k_a) x_s
    = c_w xdot_u``.

    The law is a linear state feedback; its gain in the state order
    ``[xdot_p, xdot_s, xdot_u, x_p, x_s, x_u]`` is

    ``k = [c1, -(c1 + c2) + c_w + m_s k_a + k_b, c2 - c_w, k1, -(k1 + k2) + k_p + k_b k_a, k2]``.

    It uses the absolute body displacement and velocity (in practice from inertial
    sensing) and the seat and wheel states, without delay.

    Parameters
    ----------
    k_a : float
        Gain of the virtual control, 1/s (> 0).
    k_b : float
        Gain on z2, N s/m (> 0).
    k_p : float
        Weight of z1 in V (the errata sheet's value 1 N/m), N/m (> 0).
    wheel_damping : float
        ``c_w``, the suspension damping left uncancelled, N s/m (>= 0).
    force_limit : float
        Saturation, N (default none).

    Defaults are the gains tuned on the paper-random scenario (see the module docstring
    and :data:`TUNED_PARAMETERS`); :meth:`tuned` gives them per scenario.

    Examples
    --------
    >>> bs = Backstepping(k_a=2.0, k_b=3000.0, wheel_damping=0.0)
    >>> bs.stability().stable          # the undamped wheel: only marginally stable
    False
    """

    _name: ClassVar[str] = "backstepping"
    k_a: float = TUNED_PARAMETERS["backstepping"]["paper-random"]["k_a"]
    k_b: float = TUNED_PARAMETERS["backstepping"]["paper-random"]["k_b"]
    k_p: float = 1.0
    wheel_damping: float = TUNED_PARAMETERS["backstepping"]["paper-random"]["wheel_damping"]

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "k_a", float(check_real("k_a", self.k_a, positive=True)))
        object.__setattr__(self, "k_b", float(check_real("k_b", self.k_b, positive=True)))
        object.__setattr__(self, "k_p", float(check_real("k_p", self.k_p, positive=True)))
        object.__setattr__(self, "wheel_damping",
                           float(check_real("wheel_damping", self.wheel_damping, nonnegative=True)))

    @classmethod
    def tuned(cls, scenario: str = "paper-random", *, model=None, **options) -> "Backstepping":
        """The gains tuned on the Eq. (15) objective for a scenario and a vehicle (`model`,
        default Table 1: :data:`TUNED_PARAMETERS`; another vehicle is tuned afresh,
        :func:`tdsuspension.tuning.tuned_gains`)."""
        from ..tuning import tuned_gains

        return cls(**{**tuned_gains(cls(), scenario, model), **options})

    def state_gain(self, model=None) -> np.ndarray:
        p = _parameters(model)
        ka, kb, kp, cw = self.k_a, self.k_b, self.k_p, self.wheel_damping
        return np.array([p.c1, -(p.c1 + p.c2) + cw + p.m_s * ka + kb, p.c2 - cw,
                         p.k1, -(p.k1 + p.k2) + kp + kb * ka, p.k2])

    def plant_gains(self, plant) -> tuple[np.ndarray, np.ndarray]:
        """The law on the paper's preset (its channel's actuator); refused on any other
        model, for which it is not derived."""
        plant = as_plant(plant)
        parameters = _plant_parameters(plant)
        k_x, k_r = _zero_gains(plant)
        k_x[plant.actuator_names.index(plant.channels[0].actuator)] = self.state_gain(parameters)
        return k_x, k_r

    def body_coupling(self, model=None) -> dict[str, float]:
        """The closed-loop body ``m_s xddot_s + d xdot_s + s x_s = c_w xdot_u``.

        Returns the inertially referenced damping ``d = m_s k_a + k_b + c_w`` (N s/m) and
        stiffness ``s = k_p + k_b k_a`` (N/m), and ``c_w`` (N s/m), the only coupling left
        between body and wheel (the seat and suspension forces on the body are cancelled).
        """
        m_s = _parameters(model).m_s
        return {"inertial_damping": m_s * self.k_a + self.k_b + self.wheel_damping,
                "inertial_stiffness": self.k_p + self.k_b * self.k_a, "wheel_damping": self.wheel_damping}

    def design_notes(self, model=None, *, road=None) -> tuple[str, ...]:
        """What a reader of a comparison must know about this design (one sentence).

        The law is full-state feedback without delay on the absolute body motion, not a
        preview of the road; the body hangs on an inertial spring and damper and the wheel
        hop is left with little damping (the least damped mode is named with its frequency
        and damping ratio, and whether `road`'s lines reach it). See ``docs/controllers.md``.
        """
        from ..plant import Plant

        if isinstance(model, Plant):
            model = _plant_parameters(model)
        body = self.body_coupling(model)
        roots = np.asarray(self.stability(model).rightmost_roots, dtype=complex)
        roots = roots[roots.imag > 0]
        note = ("backstepping feeds back the full state without delay, including the absolute (inertial) "
                "body displacement and velocity, and not the road: it cancels the seat and suspension "
                f"forces on the body and holds the body with an inertial spring of {body['inertial_stiffness']:.0f} "
                f"N/m and damper of {body['inertial_damping']:.0f} N s/m, coupled to the wheel only through "
                f"c_w = {body['wheel_damping']:.3g} N s/m")
        if roots.size:
            hop = roots[np.argmin(-roots.real / np.abs(roots))]
            hop_hz = hop.imag / (2.0 * math.pi)
            note += (f"; its least damped mode, {hop.real:.3g}{hop.imag:+.4g}i 1/s ({hop_hz:.3g} Hz), has the "
                     f"damping ratio {-hop.real / abs(hop):.2g}")
            if getattr(road, "has_spectrum", False):
                top = float(np.max(road.sinusoids().omega)) / (2.0 * math.pi)
                note += (f", which this road (lines up to {top:.3g} Hz) "
                         + ("does not reach" if top < 0.8 * hop_hz else "excites"))
        return (note,)

    def errors(self, states) -> tuple[np.ndarray, np.ndarray]:
        """``(z1, z2) = (x_s, xdot_s + k_a x_s)`` for states of shape (..., 6)."""
        x = np.asarray(states, dtype=float)
        return x[..., 4], x[..., 1] + self.k_a * x[..., 4]

    def lyapunov(self, states, model=None) -> np.ndarray:
        """``V = k_p z1^2 / 2 + m_s z2^2 / 2``, J."""
        z1, z2 = self.errors(states)
        return 0.5 * self.k_p * z1**2 + 0.5 * _parameters(model).m_s * z2**2

    def lyapunov_rate(self, states) -> np.ndarray:
        """``Vdot = -k_p k_a z1^2 - k_b z2^2 + c_w z2 (xdot_u - xdot_s)`` (W) before saturation."""
        x = np.asarray(states, dtype=float)
        z1, z2 = self.errors(x)
        return (-self.k_p * self.k_a * z1**2 - self.k_b * z2**2
                + self.wheel_damping * z2 * (x[..., 2] - x[..., 1]))


def _plant_parameters(plant):
    """The VehicleParameters of a plant that is the paper's model by its structure; any
    other plant is refused."""
    from ..models.paper import paper_parameters

    plant = as_plant(plant)
    parameters = paper_parameters(plant)
    if parameters is None:
        raise ParameterError(f"controller 'backstepping' is not allowed on model {plant.name!r}: it is "
                             "derived for the paper's seat-quarter-car model only (its structure: passenger, "
                             "body and wheel with k1, k2, k3, c1, c2 and one channel)")
    return VehicleParameters(**parameters.to_dict())


def _registered(scenario: str, **active) -> Backstepping:
    return Backstepping.tuned(scenario, **active)


register_controller("backstepping", "backstepping active suspension (the paper's baseline, derived for its model "
                                    "only), gains tuned on Eq. (15)", _registered)
