"""The paper's model as the controllers see it: the seat-quarter-car preset built
generically (:func:`tdsuspension.models.paper.seat_quarter_car`), recognised by its
structure (:func:`tdsuspension.models.paper.paper_parameters`), and the one delayed
channel of a controller, :class:`ChannelSetting`. The paper's ``VehicleModel`` is taken
through :func:`tdsuspension.plant.as_plant`; nothing here reads :mod:`tdsuspension.paper`."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .._validation import check_choice, check_delay, check_gain, check_real
from ..errors import ParameterError
from ..models.paper import (ACTUATORS, OUTPUTS, SENSORS, STATE_NAMES, SeatQuarterCarParameters, paper_channel,
                            paper_parameters, seat_quarter_car)
from ..plant import GRAVITY, Plant, as_plant

__all__ = ["ACTUATORS", "OUTPUTS", "SENSORS", "STATE_NAMES", "ChannelSetting", "check_delay", "check_gain"]


@dataclass(frozen=True, kw_only=True)
class ChannelSetting:
    """A controller's delayed channel on the paper's model, ``f = g y_m(t - tau)``.

    Parameters
    ----------
    g : float
        Gain, N/m (N s/m for a velocity sensor); 0: no delayed channel.
    tau : float
        Delay, s (>= 0).
    sensor, actuator : str
        Names of :data:`SENSORS` and :data:`ACTUATORS`.
    """

    g: float = 0.0
    tau: float = 0.0
    sensor: str = "wheel_displacement"
    actuator: str = "body_wheel"

    def __post_init__(self) -> None:
        # one loop has one gain and one delay: arrays belong to the swarm functions
        for name in ("g", "tau"):
            value = getattr(self, name)
            if isinstance(value, np.ndarray) and value.ndim == 0:
                value = value.item()
            object.__setattr__(self, name, check_real(name, value))
        object.__setattr__(self, "g", check_gain("g", self.g))
        object.__setattr__(self, "tau", check_delay("tau", self.tau))
        check_choice("sensor", self.sensor, SENSORS)
        check_choice("actuator", self.actuator, ACTUATORS)

    @property
    def is_active(self) -> bool:
        """True if the channel applies any force (g != 0)."""
        return self.g != 0.0

    def channel(self):
        """The preset's :class:`~tdsuspension.plant.Channel` with this gain and delay."""
        return paper_channel(gain=self.g, delay=self.tau, sensor=self.sensor, actuator=self.actuator)

    def to_dict(self) -> dict[str, object]:
        return dataclasses.asdict(self)


def _is_adapter(model) -> bool:
    """An object carrying the paper's plant (the paper's ``VehicleModel``), not a Plant."""
    return not isinstance(model, Plant) and isinstance(getattr(model, "plant", None), Plant)


def _parameters(model) -> SeatQuarterCarParameters:
    """The seat-quarter-car values of `model`: None (Table 1), a
    :class:`~tdsuspension.models.paper.SeatQuarterCarParameters` (the paper's
    VehicleParameters is one), or a plant of that structure or an adapter carrying one."""
    if model is None:
        return SeatQuarterCarParameters()
    if isinstance(model, SeatQuarterCarParameters):
        return SeatQuarterCarParameters(**{f.name: getattr(model, f.name)
                                           for f in dataclasses.fields(SeatQuarterCarParameters)})
    try:
        plant = as_plant(model, argument="model")
    except ParameterError:
        raise ParameterError(f"model = {model!r:.80} is not allowed: must be a VehicleModel, VehicleParameters or "
                             "a Plant of the seat-quarter-car structure", parameter="model") from None
    p = paper_parameters(plant)
    if p is None:
        raise ParameterError(f"model {plant.name!r} is not allowed here: it is not of the paper's seat-quarter-car "
                             "structure", parameter="model")
    return p


def _static_tire_load(parameters: SeatQuarterCarParameters) -> float:
    """Static tyre load ``(m_p + m_s + m_u) g`` of the paper's Eq. (18), N."""
    return (parameters.m_p + parameters.m_s + parameters.m_u) * GRAVITY


def _plant(model) -> Plant:
    """The plant of `model`: the seat-quarter-car preset for None or its values, else the
    plant itself or the one an adapter carries."""
    if model is None or isinstance(model, SeatQuarterCarParameters):
        return seat_quarter_car(None if model is None else _parameters(model))
    try:
        return as_plant(model, argument="model")
    except ParameterError:
        raise ParameterError(f"model = {model!r:.80} is not allowed: must be a VehicleModel, VehicleParameters or "
                             "a Plant", parameter="model") from None


def _paper_loop(model, setting: ChannelSetting) -> Plant:
    """The seat-quarter-car plant of `model` with the controller's delayed channel."""
    return seat_quarter_car(_parameters(model), channel=setting.channel())


def _actuator_column(loop: Plant) -> np.ndarray:
    """The generalised force per unit force of the loop's one delayed channel (the vector b)."""
    return np.array(loop.matrices.B[:, loop.actuator_names.index(loop.channels[0].actuator)])
