"""The controllers on the paper's ``VehicleModel``: the closed-loop VehicleModel of a
controller and its simulation on the paper's simulator with Table 1 as the default vehicle
(the controllers themselves work on any :class:`~tdsuspension.plant.Plant`)."""

from __future__ import annotations

from ..errors import ParameterError
from ..models.paper import SeatQuarterCarParameters
from .vehicle import DelayedFeedback, VehicleModel

__all__ = ["closed_loop_model", "simulator", "simulate"]


def _vehicle(model) -> VehicleModel:
    """The paper's VehicleModel from None (Table 1), its parameters or itself."""
    if model is None:
        return VehicleModel()
    if isinstance(model, SeatQuarterCarParameters):     # VehicleParameters is one
        return VehicleModel(parameters=model)
    if isinstance(model, VehicleModel):
        return model
    raise ParameterError(f"model = {model!r} is not allowed: must be a VehicleModel or VehicleParameters")


def closed_loop_model(controller, model=None) -> VehicleModel:
    """The paper's vehicle (`model`, default Table 1) with `controller`'s delayed channel
    (``g``, ``tau``, sensor, actuator)."""
    setting = controller._paper_setting()
    return VehicleModel(parameters=_vehicle(model).parameters, feedback=DelayedFeedback(**setting.to_dict()))


def simulator(controller, model=None, road=None, **options):
    """:meth:`tdsuspension.controllers.Controller.simulator` on the paper's vehicle
    (`model` a VehicleModel, VehicleParameters or None for Table 1)."""
    return controller.simulator(_vehicle(model), road, **options)


def simulate(controller, model=None, road=None, **options):
    """:meth:`tdsuspension.controllers.Controller.simulate` on the paper's vehicle
    (`model` a VehicleModel, VehicleParameters or None for Table 1)."""
    return controller.simulate(_vehicle(model), road, **options)
