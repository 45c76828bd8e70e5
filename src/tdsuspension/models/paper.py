"""The paper's model as a preset: the 3-DOF seat-body-wheel quarter car of Table 1.

The preset's own element values are a :class:`SeatQuarterCarParameters` record (Table 1 of
Wu, Ren and Chen 2021 by default); :class:`tdsuspension.paper.VehicleParameters` is that
record with the paper's derived quantities, and builds this preset from its values.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

from .._validation import check_choice, check_real
from ..errors import ParameterError
from ..limits import DAMPING_RANGE, MASS_RANGE, STIFFNESS_RANGE
from ..plant import Actuator, Channel, Damper, Mass, Output, Plant, Spring
from .references import WU_REN_CHEN_2021

__all__ = ["seat_quarter_car", "paper_channel", "paper_parameters", "paper_feedback", "PAPER_SENSORS",
           "PAPER_ACTUATORS", "PAPER_TRAVEL_LIMIT", "PAPER_PARAMETER_NAMES", "SeatQuarterCarParameters",
           "STATE_NAMES", "SENSORS", "ACTUATORS", "OUTPUTS", "TABLE_1"]

#: State variables of the preset, in the paper's order (Eq. 5).
STATE_NAMES = ("passenger_velocity", "body_velocity", "wheel_velocity",
               "passenger_displacement", "body_displacement", "wheel_displacement")

#: The command line's sensor names of the preset as rows: (displacement row d, velocity
#: row v) in generalised coordinates [x_p, x_s, x_u]; the measured signal is d.q + v.qdot.
SENSORS: dict[str, tuple[tuple[float, float, float], tuple[float, float, float]]] = {
    "wheel_displacement": ((0.0, 0.0, 1.0), (0.0, 0.0, 0.0)),
    "body_displacement": ((0.0, 1.0, 0.0), (0.0, 0.0, 0.0)),
    "suspension_deflection": ((0.0, 1.0, -1.0), (0.0, 0.0, 0.0)),
    "wheel_velocity": ((0.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
    "body_velocity": ((0.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
    "suspension_velocity": ((0.0, 0.0, 0.0), (0.0, 1.0, -1.0)),
}

#: Where the actuator acts: the generalised force on [x_p, x_s, x_u] per unit f. The
#: upper mass receives -f and the lower mass +f (the paper's sign convention).
ACTUATORS: dict[str, tuple[float, float, float]] = {
    "body_wheel": (0.0, -1.0, 1.0),
    "seat_body": (-1.0, 1.0, 0.0),
}

#: Outputs of the preset, in order (rows of C_y, D_y, F_y).
OUTPUTS = (
    "passenger_acceleration",  # m/s^2, the paper's y1
    "body_acceleration",       # m/s^2, y2
    "wheel_acceleration",      # m/s^2
    "suspension_deflection",   # x_s - x_u, m, y3
    "tire_deflection",         # x_u - x_r, m, y4
    "tire_dynamic_load",       # k3 (x_u - x_r), N
    "seat_deflection",         # x_p - x_s, m
    "actuator_force",          # f, N
)


_RANGES = {"mass": MASS_RANGE, "stiffness": STIFFNESS_RANGE, "damping": DAMPING_RANGE}


def _param(default: float, description: str, unit: str, kind: str):
    return field(default=default, metadata={"description": description, "unit": unit, "kind": kind})


@dataclass(frozen=True, kw_only=True)
class SeatQuarterCarParameters:
    """Masses, stiffnesses and dampings of the seat-quarter-car preset, validated.

    All values are SI. The defaults are the paper's Table 1.

    Parameters
    ----------
    m_p : float
        Passenger and seat mass, kg (paper: m_p = 70).
    m_s : float
        Body (sprung) mass, kg (345).
    m_u : float
        Wheel (unsprung) mass, kg (40.5).
    k1 : float
        Seat stiffness, N/m (8000).
    k2 : float
        Suspension stiffness, N/m (16000).
    k3 : float
        Tyre stiffness, N/m (190000).
    c1 : float
        Seat damping, N s/m (800).
    c2 : float
        Suspension damping, N s/m (1500).

    Raises
    ------
    ParameterError
        If a value is not a finite real number, a mass or stiffness is not positive, a
        damping is negative, or a value lies outside the generous physical ranges of
        :mod:`tdsuspension.limits` (masses 1e-3 to 1e7 kg, stiffnesses 1 to 1e10 N/m,
        dampings up to 1e8 N s/m).

    Examples
    --------
    >>> SeatQuarterCarParameters().k3
    190000.0
    """

    m_p: float = _param(70.0, "passenger and seat mass", "kg", "mass")
    m_s: float = _param(345.0, "body (sprung) mass", "kg", "mass")
    m_u: float = _param(40.5, "wheel (unsprung) mass", "kg", "mass")
    k1: float = _param(8000.0, "seat stiffness", "N/m", "stiffness")
    k2: float = _param(16000.0, "suspension stiffness", "N/m", "stiffness")
    k3: float = _param(190000.0, "tyre stiffness", "N/m", "stiffness")
    c1: float = _param(800.0, "seat damping", "N s/m", "damping")
    c2: float = _param(1500.0, "suspension damping", "N s/m", "damping")

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            kind = f.metadata["kind"]
            if kind == "damping":
                checked = check_real(f.name, value, nonnegative=True)
            else:
                checked = check_real(f.name, value, positive=True)
            low, high = _RANGES[kind]
            if not low <= checked <= high:
                raise ParameterError(
                    f"{f.name} = {checked!r} is not allowed: a {kind} must be within "
                    f"[{low:g}, {high:g}] {f.metadata['unit']} (see tdsuspension.limits)",
                    parameter=f.name, value=value)
            object.__setattr__(self, f.name, float(checked))

    @classmethod
    def names(cls) -> tuple[str, ...]:
        """The parameter names, in Table 1 order."""
        return tuple(f.name for f in dataclasses.fields(cls))

    def to_dict(self) -> dict[str, float]:
        """Plain dictionary (for JSON)."""
        return dataclasses.asdict(self)


#: Where Table 1's values are from (provenance text).
TABLE_1 = "source: Wu, Ren and Chen (2021), Table 1"

_DEFAULTS = SeatQuarterCarParameters()


def _table_1(names: dict[str, str], p: SeatQuarterCarParameters) -> dict[str, str]:
    """Provenance of Table 1's values under the preset's part names (`names`: part -> symbol);
    a value that differs from Table 1 is marked as given."""
    return {part: TABLE_1 + f" ({symbol})" if getattr(p, symbol) == getattr(_DEFAULTS, symbol)
            else f"given: parameters {symbol}={getattr(p, symbol)!r}" for part, symbol in names.items()}


#: Suspension working space z_max of Eq. (17), m (the paper does not state one).
PAPER_TRAVEL_LIMIT = 0.1

#: The command line's sensor names for the paper's model, as sensor expressions.
PAPER_SENSORS = {
    "wheel_displacement": "wheel.displacement",
    "body_displacement": "body.displacement",
    "suspension_deflection": "body.displacement - wheel.displacement",
    "wheel_velocity": "wheel.velocity",
    "body_velocity": "body.velocity",
    "suspension_velocity": "body.velocity - wheel.velocity",
}

#: The command line's actuator names for the paper's model, as the preset's actuators.
PAPER_ACTUATORS = {"body_wheel": "suspension", "seat_body": "seat"}

#: Table 1's symbols, as aliases of the preset's part names.
PAPER_PARAMETER_NAMES = {"m_p": "passenger", "m_s": "body", "m_u": "wheel"}


def paper_channel(*, gain: float = 0.0, delay: float = 0.0, sensor: str = "wheel_displacement",
                  actuator: str = "body_wheel") -> Channel:
    """The paper's delayed channel ``f = g x_u(t - tau)`` (or another of the command line's
    sensor and actuator names)."""
    check_choice("sensor", sensor, PAPER_SENSORS)
    check_choice("actuator", actuator, PAPER_ACTUATORS)
    return Channel(name="suspension", actuator=PAPER_ACTUATORS[actuator], sensor=PAPER_SENSORS[sensor],
                   gain=gain, delay=delay)


def seat_quarter_car(parameters: SeatQuarterCarParameters | None = None, *,
                     channel: Channel | None = None) -> Plant:
    """The paper's model (Table 1 of K. Wu, C. Ren and Y. Chen, 'Time-Delay Vibration
    Reduction Control of 3-DOF Vehicle Model with Vehicle Seat', Applied Sciences 11(20),
    2021, article 9426, by default): passenger on a seat on the body, body on the
    suspension, wheel on the tyre; the actuator between body and wheel (``+f`` on the
    wheel, ``-f`` on the body) and one on the seat.

    `parameters` is a :class:`SeatQuarterCarParameters` (a
    :class:`tdsuspension.paper.VehicleParameters` is one). The outputs are those of
    :data:`OUTPUTS`, in that order (the
    actuator force is that of `channel`'s actuator); the
    objective is Eq. (15)'s ``mu = (0.3, 0.3, 0.2, 0.2)``.
    """
    p = SeatQuarterCarParameters() if parameters is None else parameters
    channel = paper_channel() if channel is None else channel
    if not isinstance(p, SeatQuarterCarParameters):
        raise ParameterError(f"parameters = {p!r} is not allowed: must be a VehicleParameters "
                             "(tdsuspension.paper) or a SeatQuarterCarParameters")
    return Plant(
        name="seat-quarter-car",
        description="The paper's 3-DOF model: passenger and seat, body, wheel (Table 1).",
        source=f"Table 1 of {WU_REN_CHEN_2021.citation()}",
        masses=(Mass(name="passenger", mass=p.m_p), Mass(name="body", mass=p.m_s),
                Mass(name="wheel", mass=p.m_u)),
        springs=(Spring(name="k1", between=("passenger", "body"), stiffness=p.k1),
                 Spring(name="k2", between=("body", "wheel"), stiffness=p.k2),
                 Spring(name="k3", between=("wheel", "road"), stiffness=p.k3)),
        dampers=(Damper(name="c1", between=("passenger", "body"), damping=p.c1),
                 Damper(name="c2", between=("body", "wheel"), damping=p.c2)),
        actuators=(Actuator(name="suspension", on="wheel", reaction="body"),
                   Actuator(name="seat", on="body", reaction="passenger")),
        channels=(channel,),
        outputs=(Output(name="passenger_acceleration", quantity="acceleration", of="passenger"),
                 Output(name="body_acceleration", quantity="acceleration", of="body"),
                 Output(name="wheel_acceleration", quantity="acceleration", of="wheel"),
                 Output(name="suspension_deflection", quantity="deflection", of="k2"),
                 Output(name="tire_deflection", quantity="deflection", of="k3"),
                 Output(name="tire_dynamic_load", quantity="dynamic_load", of="wheel"),
                 Output(name="seat_deflection", quantity="deflection", of="k1"),
                 Output(name="actuator_force", quantity="actuator_force", of=channel.actuator)),
        objective={"passenger_acceleration": 0.3, "body_acceleration": 0.3, "suspension_deflection": 0.2,
                   "tire_dynamic_load": 0.2},
        travel_limits={"k2": PAPER_TRAVEL_LIMIT},
        aliases=PAPER_PARAMETER_NAMES,
        provenance=_table_1({"passenger": "m_p", "body": "m_s", "wheel": "m_u", "k1": "k1", "k2": "k2",
                             "k3": "k3", "c1": "c1", "c2": "c2"}, p),
    )


def paper_feedback(plant) -> tuple[str, str] | None:
    """The command line's ``(sensor, actuator)`` names of the delayed channel of the paper's
    model `plant` (:func:`paper_parameters`), else None."""
    if paper_parameters(plant) is None:
        return None
    channel = plant.channels[0]
    sensor = next(k for k, v in PAPER_SENSORS.items() if _same_sensor(v, channel.sensor))
    actuator = next(k for k, v in PAPER_ACTUATORS.items() if v == channel.actuator)
    return sensor, actuator


def _same_sensor(expression: str, sensor) -> bool:
    return Channel(name="x", actuator="x", sensor=expression).sensor == sensor


def paper_parameters(plant) -> SeatQuarterCarParameters | None:
    """Table 1's parameters of `plant` if it *is* the paper's model, else None.

    The test is structural, not by name: `plant` is the paper's model when the preset
    rebuilt from its values and its one delayed channel (a sensor and an actuator of
    :data:`PAPER_SENSORS` and :data:`PAPER_ACTUATORS`) is the same plant, whatever its
    name, description and source. A renamed file of another vehicle is never taken for
    it; an exported and renamed copy of the preset is.
    """
    if not isinstance(plant, Plant) or len(plant.channels) != 1:
        return None
    channel = plant.channels[0]
    if channel.actuator not in PAPER_ACTUATORS.values() or not any(
            _same_sensor(v, channel.sensor) for v in PAPER_SENSORS.values()):
        return None
    values = plant.parameters()
    names = {"m_p": "passenger", "m_s": "body", "m_u": "wheel", "k1": "k1", "k2": "k2", "k3": "k3",
             "c1": "c1", "c2": "c2"}
    if set(values) != set(names.values()):
        return None
    try:
        parameters = SeatQuarterCarParameters(**{k: values[v] for k, v in names.items()})
        rebuilt = seat_quarter_car(parameters, channel=channel)
    except ParameterError:
        return None
    same = dataclasses.replace(rebuilt, name=plant.name, description=plant.description, source=plant.source)
    return parameters if same == plant else None
