"""Suspension controllers behind one interface: passive, the paper's delayed feedback,
skyhook (ideal and clipped semi-active), LQR, and a
general state feedback, on the paper's model and on any :class:`~tdsuspension.plant.Plant`.

Every controller is a frozen dataclass with keyword-only options that forms the actuator
force as ``f(t) = limit(g * y_m(t - tau) + k @ X(t) + k_r * x_r(t))`` (the simulator's
:class:`~tdsuspension.simulation.ForceLaw`), so that :meth:`Controller.simulate`, the
comparison (:mod:`tdsuspension.comparison`) and an optimiser all use the same objects.
:meth:`Controller.stability` checks the closed loop *before* anything is simulated, and an
unstable design raises :class:`~tdsuspension.errors.StabilityError`. The registry is
:data:`CONTROLLERS`, the factory :func:`controller_for`. Modules by role: ``base`` (the
interface), ``laws`` (the control laws), ``lqr`` and ``design`` (LQR and Riccati),
``loop`` (the closed loop's stability record), ``vehicle`` (the seat-quarter-car preset as
the controllers see it; the paper's VehicleModel is taken through its plant),
``tuned`` (the baselines tuned per road),
``registry`` (filled by plug-ins: :mod:`tdsuspension.paper` registers its backstepping,
derived for its model only, :class:`tdsuspension.paper.backstepping.Backstepping`, under
the name ``backstepping`` when it is imported; its old name here warns as deprecated).

The force law, the registry and how the baselines were made fair: ``docs/controllers.md``
(the documentation's page "Controllers and how the baselines were made fair").
"""

from .._deprecation import module_getattr
from .design import LQR_OUTPUTS, LQRDesign, lqr_design
from .base import RELATIVE_DISPLACEMENTS, Controller, _check_limit, closed_loop_transfer_function
from .laws import ChannelFeedback, DelayedFeedbackController, Passive, Skyhook, StateFeedback
from .loop import ClosedLoopStability, plant_loop_stability
from .lqr import LQR
from .registry import CONTROLLERS, controller_for, controller_names, register_controller
from .tuned import TUNED_PARAMETERS

__all__ = [
    "Controller",
    "Passive",
    "DelayedFeedbackController",
    "ChannelFeedback",
    "Skyhook",
    "LQR",
    "LQRDesign",
    "StateFeedback",
    "lqr_design",
    "ClosedLoopStability",
    "plant_loop_stability",
    "CONTROLLERS",
    "TUNED_PARAMETERS",
    "controller_for",
    "controller_names",
    "register_controller",
    "closed_loop_transfer_function",
    "RELATIVE_DISPLACEMENTS",
    "LQR_OUTPUTS",
]


__getattr__ = module_getattr(__name__, {
    "Backstepping": "tdsuspension.paper.backstepping:Backstepping",
    "PlantStateFeedback": "tdsuspension.controllers.laws:StateFeedback",
    "plant_lqr_design": "tdsuspension.controllers.design:lqr_design",
    "PlantLQRDesign": "tdsuspension.controllers.design:LQRDesign",
    "_vehicle": "tdsuspension.paper.controllers:_vehicle",
})



def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
