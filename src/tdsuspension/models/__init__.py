"""The model library: vehicles as :class:`~tdsuspension.plant.Plant` presets.

Each preset names the source of its numbers (:data:`PRESET_REFERENCES`, the plant's
``source``) and, per value, whether it is taken from it, derived or assumed (the plant's
``provenance``). ``tdsuspension models`` lists them and ``tdsuspension models --export
NAME`` prints one as an editable model file.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from ..errors import ParameterError
from ..plant import Plant, read_model
from .cars import full_car, half_car, quarter_car, with_seat
from .references import CHEN_GUO_2005, IKENAGA_2000, WU_REN_CHEN_2021, Reference
from .paper import (
    PAPER_ACTUATORS,
    PAPER_SENSORS,
    PAPER_TRAVEL_LIMIT,
    SeatQuarterCarParameters,
    paper_channel,
    seat_quarter_car,
)

__all__ = [
    "PRESETS",
    "PRESET_REFERENCES",
    "Reference",
    "DEFAULT_MODEL",
    "preset",
    "load_model",
    "seat_quarter_car",
    "SeatQuarterCarParameters",
    "quarter_car",
    "half_car",
    "full_car",
    "with_seat",
    "paper_channel",
    "PAPER_SENSORS",
    "PAPER_ACTUATORS",
    "PAPER_TRAVEL_LIMIT",
]

#: The presets by name, each a function returning its Plant.
PRESETS: dict[str, Callable[[], Plant]] = {
    "seat-quarter-car": seat_quarter_car,
    "quarter-car": quarter_car,
    "half-car": half_car,
    "full-car": full_car,
    "half-car-seat": lambda: with_seat(half_car(), name="half-car-seat"),
    "full-car-seat": lambda: with_seat(full_car(), name="full-car-seat"),
}

#: The publications each preset's numbers come from.
PRESET_REFERENCES: dict[str, tuple[Reference, ...]] = {
    "seat-quarter-car": (WU_REN_CHEN_2021,),
    "quarter-car": (WU_REN_CHEN_2021,),
    "half-car": (CHEN_GUO_2005,),
    "full-car": (IKENAGA_2000,),
    "half-car-seat": (CHEN_GUO_2005, WU_REN_CHEN_2021),
    "full-car-seat": (IKENAGA_2000, WU_REN_CHEN_2021),
}

#: The model every command uses unless told otherwise: the paper's.
DEFAULT_MODEL = "seat-quarter-car"


def preset(name: str) -> Plant:
    """The preset called `name` (one of :data:`PRESETS`)."""
    if not isinstance(name, str) or name not in PRESETS:
        raise ParameterError(f"model = {name!r} is not allowed: must be one of {', '.join(PRESETS)} "
                             "or a model file (.toml)")
    return PRESETS[name]()


def load_model(spec: str | Path, *, option: str = "--model") -> Plant:
    """A preset by name, or a model file by path (a name ending in ``.toml``)."""
    if isinstance(spec, Plant):
        return spec
    if isinstance(spec, Path) or (isinstance(spec, str) and spec.lower().endswith(".toml")):
        return read_model(spec, option=option)
    if isinstance(spec, str) and spec in PRESETS:
        return PRESETS[spec]()
    raise ParameterError(f"{option} = {spec!r} is not allowed: must be one of {', '.join(PRESETS)} "
                         "or a model file ending in .toml")
