"""python-control interoperability: a plant as ``control.StateSpace`` (its delay-free part,
with the delays as data beside it) and a closed-loop frequency response as
``control.FrequencyResponseData``.

python-control is an optional extra: ``pip install tdsuspension[control]``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ParameterError
from .frequency import DEFAULT_SPEED, transfer_function
from .plant import as_plant

__all__ = ["ControlExport", "DelayedChannelData", "to_statespace", "frequency_response_data", "from_statespace"]


def _control():
    try:
        import control
    except ImportError:
        raise ParameterError("python-control is not installed, which this is not allowed without: "
                             "pip install 'tdsuspension[control]'") from None
    return control


@dataclass(frozen=True)
class DelayedChannelData:
    """A delayed channel of the exported system: ``u[actuator] = gain * y[sensor](t - delay)``."""

    name: str
    actuator_input: str
    sensor_output: str
    gain: float
    delay: float

    def to_dict(self) -> dict[str, object]:
        return {"name": self.name, "actuator_input": self.actuator_input, "sensor_output": self.sensor_output,
                "gain": self.gain, "delay": self.delay}


@dataclass(frozen=True)
class ControlExport:
    """The delay-free plant as a ``control.StateSpace`` and the delays beside it.

    Attributes
    ----------
    system : control.StateSpace
        Inputs ``road:NODE`` (road displacement under each contact, m), ``road_rate:NODE``
        (its rate, m/s; only where a damper reaches the road) and ``force:ACTUATOR`` (N);
        outputs the plant's outputs and ``sensor:CHANNEL`` (each channel's measured
        signal); states the plant's.
    channels : tuple of DelayedChannelData
        The delayed feedback to close around `system`.
    contact_delays : dict of str -> float
        Delay of each contact's road behind the front contact, s, at `speed`.
    speed : float
        m/s.
    """

    system: object
    channels: tuple[DelayedChannelData, ...]
    contact_delays: dict[str, float]
    speed: float

    def to_dict(self) -> dict[str, object]:
        return {"inputs": list(self.system.input_labels), "outputs": list(self.system.output_labels),
                "states": list(self.system.state_labels), "channels": [c.to_dict() for c in self.channels],
                "contact_delays_s": dict(self.contact_delays), "speed_m_s": self.speed}


def to_statespace(plant, *, speed: float | None = None) -> ControlExport:
    """Export `plant` (its delay-free part) to python-control.

    Parameters
    ----------
    plant : Plant
        Or an adapter carrying one (the paper's ``VehicleModel``).
    speed : float, optional
        m/s, for the contact delays beside the system (default
        :data:`tdsuspension.frequency.DEFAULT_SPEED`).

    Returns
    -------
    ControlExport
    """
    plant = as_plant(plant)
    control = _control()
    m = plant.matrices
    contacts = [c.node for c in plant.contacts]
    with_rate = bool(np.any(m.E_dot))
    b = [m.E] + ([m.E_dot] if with_rate else []) + [m.B_x]
    d = [m.F_y] + ([m.G_y] if with_rate else []) + [m.D_y]
    inputs = ([f"road:{c}" for c in contacts] + ([f"road_rate:{c}" for c in contacts] if with_rate else [])
              + [f"force:{a}" for a in plant.actuator_names])
    sensor_rows = np.array(m.sensors).reshape(len(plant.channels), -1)
    c_all = np.vstack([m.C_y, sensor_rows])
    d_all = np.vstack([np.hstack(d), np.zeros((len(plant.channels), len(inputs)))])
    outputs = list(plant.output_names) + [f"sensor:{c}" for c in plant.channel_names]
    system = control.ss(np.array(m.A), np.hstack(b), c_all, d_all, inputs=inputs, outputs=outputs,
                        states=list(plant.state_names), name=plant.name)
    channels = tuple(DelayedChannelData(name=c.name, actuator_input=f"force:{c.actuator}",
                                        sensor_output=f"sensor:{c.name}", gain=c.gain, delay=c.delay)
                     for c in plant.channels)
    speed = DEFAULT_SPEED if speed is None else speed
    delays = plant.contact_delays(speed)
    return ControlExport(system=system, channels=channels, contact_delays=dict(zip(contacts, map(float, delays))),
                         speed=float(speed))


def frequency_response_data(plant, omega, *, outputs=None, speed: float | None = None):
    """The closed-loop response from the road (every track the same profile, wheelbase
    delays included) to the outputs, delays exact, as ``control.FrequencyResponseData``
    (outputs x 1 input x frequencies; per unit road displacement): the response of
    :func:`tdsuspension.frequency.transfer_function` for any plant (or adapter carrying one)."""
    plant = as_plant(plant)
    control = _control()
    # validated as given (a string or a bool is refused) before it is converted
    h = transfer_function(plant, omega, outputs=outputs, speed=speed)
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    names = list(h)
    data = np.stack([h[k] for k in names])[:, None, :]
    return control.FrequencyResponseData(data, omega, inputs=["road"], outputs=names, name=plant.name)


def from_statespace(system, **_ignored):
    """A ``control.StateSpace`` cannot become a plant, and this says why.

    A plant is a set of masses, springs, dampers and actuators with names; ``A``, ``B``,
    ``C``, ``D`` alone do not determine them (``M^-1 K`` and ``M^-1 C`` leave ``M``, and so
    the element values, undetermined; the state may not even be mechanical). Write the
    vehicle as a model file instead (``docs/model-files.md``).

    Raises
    ------
    ParameterError
        Always, with that reason.
    """
    raise ParameterError(
        f"system = {type(system).__name__} is not allowed as a plant: a state-space model does not "
        "determine the masses, springs and dampers (A gives M^-1 K and M^-1 C, not M); write the "
        "vehicle as a model file (see docs/model-files.md)")
