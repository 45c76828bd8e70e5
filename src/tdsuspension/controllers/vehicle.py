"""The paper's ``VehicleModel`` path of the controllers: the one place they read
:mod:`tdsuspension.paper.vehicle` and :mod:`tdsuspension.paper.parameters` (``Controller.stability(model)``,
``simulate(model, ...)`` and the 6-entry gains on the paper's 3-DOF model). Everything on a
:class:`~tdsuspension.plant.Plant` goes through :func:`tdsuspension.plant.as_plant` instead."""

from __future__ import annotations

from ..errors import ParameterError
from .._validation import check_delay, check_gain
from ..models.paper import ACTUATORS, OUTPUTS, SENSORS, STATE_NAMES, SeatQuarterCarParameters
from ..paper.parameters import VehicleParameters
from ..paper.vehicle import DelayedFeedback, VehicleModel

__all__ = ["ACTUATORS", "OUTPUTS", "SENSORS", "STATE_NAMES", "DelayedFeedback", "VehicleModel", "VehicleParameters",
           "check_delay", "check_gain"]


def _vehicle(model) -> VehicleModel:
    """The paper's VehicleModel from None (Table 1), its parameters or itself."""
    if model is None:
        return VehicleModel()
    if isinstance(model, SeatQuarterCarParameters):     # VehicleParameters is one
        return VehicleModel(parameters=model)
    if isinstance(model, VehicleModel):
        return model
    raise ParameterError(f"model = {model!r} is not allowed: must be a VehicleModel or VehicleParameters")
