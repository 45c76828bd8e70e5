"""The loops the one-channel engine serves (one channel on six states and one contact) and
their state space, read from the plant's matrices."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .._validation import check_choice
from ..errors import ParameterError
from ..plant import Plant

__all__ = ["serves_one_channel", "OneChannelSpace"]

_N = 6  # the state dimension the hand-unrolled kernel serves ([q'; q], three degrees of freedom)
_DOF = 3


def serves_one_channel(plant: Plant) -> bool:
    """True if the one-channel engine runs `plant`: one channel on six states (three degrees
    of freedom) and one road contact."""
    return (isinstance(plant, Plant) and len(plant.state_names) == _N and len(plant.channels) == 1
            and len(plant.contacts) == 1)


@dataclass(frozen=True, eq=False)
class OneChannelSpace:
    """A one-channel loop's state space, from its plant's matrices.

    ``Xdot = A X + B f + E x_r``, ``Y = C X + D f + F x_r`` with ``f`` the channel's
    actuator force and ``y_m = sensor . X`` its measured signal; `velocity` is the
    actuator's generalised direction ``b`` (``M qddot + ... = b f``), `stiffness` and
    `road_vector` the static ``K`` and ``K_road`` (N/m).
    """

    A: np.ndarray
    B: np.ndarray
    E: np.ndarray
    C: np.ndarray
    D: np.ndarray
    F: np.ndarray
    sensor: np.ndarray
    velocity: np.ndarray
    stiffness: np.ndarray
    road_vector: np.ndarray
    gain: float
    delay: float
    output_names: tuple
    state_names: tuple
    channel_names: tuple

    @classmethod
    def from_plant(cls, plant: Plant) -> "OneChannelSpace":
        if not serves_one_channel(plant):
            raise ParameterError(f"model = {plant.name!r} is not allowed here: the one-channel engine serves one "
                                 f"channel on six states and one contact (it has {len(plant.channels)} channel(s), "
                                 f"{len(plant.state_names)} states, {len(plant.contacts)} contact(s))",
                                 parameter="model")
        m = plant.matrices
        channel = plant.channels[0]
        a = plant.actuator_names.index(channel.actuator)
        return cls(A=np.array(m.A), B=np.array(m.B_x[:, a]), E=np.array(m.E[:, 0]), C=np.array(m.C_y),
                   D=np.array(m.D_y[:, a]), F=np.array(m.F_y[:, 0]), sensor=np.array(m.sensors[0]),
                   velocity=np.array(m.B[:, a]), stiffness=np.array(m.K), road_vector=np.array(m.K_road[:, 0]),
                   gain=float(channel.gain), delay=float(channel.delay), output_names=plant.output_names,
                   state_names=plant.state_names, channel_names=plant.channel_names)

    @property
    def displacement_row(self) -> np.ndarray:
        """``d``: the measured signal's part on the displacements, ``y_m = d . q + v . qdot``."""
        return self.sensor[_DOF:]

    def output_index(self, name: str) -> int:
        check_choice("output", name, self.output_names)
        return self.output_names.index(name)

    @cached_property
    def key(self) -> tuple:
        """What identifies the matrices (the kernel data's cache)."""
        return tuple(np.ascontiguousarray(a).tobytes() for a in (self.A, self.B, self.E, self.C, self.D, self.F,
                                                                   self.sensor, self.velocity))
