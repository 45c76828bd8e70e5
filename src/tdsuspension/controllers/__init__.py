"""Suspension controllers behind one interface: passive, the paper's delayed feedback,
backstepping (the paper's baseline), skyhook (ideal and clipped semi-active), LQR, and a
general state feedback.

Every controller is a frozen dataclass whose options are keyword-only. It says how the
actuator force between body and wheel is formed (the paper's actuator: ``+f`` on the
left-hand side of the body equation (2), ``-f`` on that of the wheel equation (3), i.e.
``b = [0, -1, +1]``; a positive force pushes the body down and the wheel up):

``f(t) = limit( g * y_m(t - tau) + k . X(t) + k_r * x_r(t) )``

with the delayed channel ``(g, tau, sensor)`` of :class:`~tdsuspension.model.DelayedFeedback`,
an instantaneous state feedback ``k`` in the state order of
:data:`~tdsuspension.model.STATE_NAMES` ``X = [xdot_p, xdot_s, xdot_u, x_p, x_s, x_u]``
(N per m/s, N per m), a road feed-forward ``k_r`` (N/m; only the road-relative LQR uses
it) and a limiter: saturation ``|f| <= force_limit`` (every active controller has one,
default none) or a semi-active device that may only dissipate. That is exactly the
simulator's :class:`~tdsuspension.simulation.ForceLaw`, so :meth:`Controller.simulate`,
the comparison (:mod:`tdsuspension.comparison`) and an optimiser all use the same
objects:

- :meth:`Controller.stability` checks the closed loop *before* anything is simulated:
  eigenvalues of ``A + B k^T`` for undelayed loops, the exact stability-switch analysis
  of :mod:`tdsuspension.stability` (Cooke-van den Driessche, the paper's Section 3) for the
  delayed one, passivity for the semi-active device. :meth:`Controller.simulate` and
  :meth:`Controller.simulator` raise :class:`~tdsuspension.errors.StabilityError` for an
  unstable design instead of simulating it into overflow.
- :meth:`Controller.force` evaluates the control law at a given state (what the
  simulator applies at a node), :meth:`Controller.transfer_function` the closed-loop
  frequency response of a linear controller.

Controllers (registry :data:`CONTROLLERS`, factory :func:`controller_for`)
--------------------------------------------------------------------------
``passive``             :class:`Passive` -- no actuator force.
``delay``               :class:`DelayedFeedbackController` -- the paper's
                        ``f = g x_u(t - tau)``.
``backstepping``        :class:`Backstepping` -- the paper's baseline, derived below.
``skyhook``             :class:`Skyhook` -- ideal skyhook damper ``f = c_sky xdot_s``.
``skyhook-semiactive``  :class:`Skyhook` with ``semi_active=True`` -- Karnopp's clipped
                        form.
``lqr``                 :class:`LQR` -- full-state LQR (scipy's Riccati solver) on the
                        paper's four objective terms and the force.
``state-feedback``      :class:`StateFeedback` -- any gain vector.

Defaults: how the baselines were made fair
------------------------------------------
The paper tunes its delayed feedback per road on the objective of Eq. (15). The
baselines get the same treatment: the free gains of backstepping and skyhook were
tuned per scenario on the *same* Eq. (15) objective (steady state, computed exactly in
the frequency domain; :func:`tdsuspension.tuning.tune`), subject to the constraints of
Eq. (19) and one stated robustness requirement, a closed-loop decay rate of at least
:data:`~tdsuspension.tuning.DEFAULT_STABILITY_MARGIN` = 0.5 1/s (every mode decays at
least like ``e^{-t/2}``; both of the paper's optima satisfy it, with 1.75 and 0.70 1/s).
The values are stored in :data:`TUNED_PARAMETERS` (reproduced by a test);
``Backstepping.tuned(scenario)`` returns them, the plain constructor gives the
``paper-random`` set (the broadband road). The LQR weights are the Eq. (15) weights
divided by the squared passive RMS values on the road (the quadratic analogue of
Eq. 15), the force weight ``1/F^2`` with the static tyre load ``F`` of Eq. (18)
(:meth:`LQR.from_objective`). The semi-active skyhook is nonlinear: its ``c_sky`` was
tuned on the same objective evaluated by time simulation over the scenario's
steady-state window (``tune(..., evaluator="time")``).

Information: the delayed feedback uses one signal (``x_u``) through a delay; the
baselines use the full state without delay and an ideal actuator -- they are
upper-bound designs, not equal-information ones.
"""

from .backstepping import Backstepping
from .design import LQR_OUTPUTS, LQRDesign, PlantLQRDesign, plant_lqr_design
from .laws import (LQR, RELATIVE_DISPLACEMENTS, ClosedLoopStability, Controller, DelayedFeedbackController,
                   PlantStateFeedback, Passive, Skyhook, StateFeedback, _check_limit, _vehicle, closed_loop_transfer_function)
from .registry import CONTROLLERS, controller_for, controller_names
from .tuned import TUNED_PARAMETERS

__all__ = [
    "Controller",
    "Passive",
    "DelayedFeedbackController",
    "Backstepping",
    "Skyhook",
    "LQR",
    "LQRDesign",
    "StateFeedback",
    "PlantStateFeedback",
    "PlantLQRDesign",
    "plant_lqr_design",
    "ClosedLoopStability",
    "CONTROLLERS",
    "TUNED_PARAMETERS",
    "controller_for",
    "controller_names",
    "closed_loop_transfer_function",
    "RELATIVE_DISPLACEMENTS",
    "LQR_OUTPUTS",
]
