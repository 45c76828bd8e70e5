"""The parts of a linear vehicle: masses, rigid bodies, points, springs, dampers,
actuators, sensors, outputs and delayed channels.

Axes follow ISO 8855: x forward, y left, z up. A rigid body has heave ``z`` and, when it
has the inertia for them, pitch ``theta`` (about +y) and roll ``phi`` (about +x), both at
its centre of mass; a point at ``(x_P, y_P)`` relative to the centre of mass moves by
``z - x_P theta + y_P phi`` (a positive pitch lowers the front). See ``docs/plant.md``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from .._validation import check_real
from ..errors import ParameterError
from ..limits import DAMPING_RANGE, MASS_RANGE, MAX_DELAY, MAX_GAIN, STIFFNESS_RANGE

__all__ = [
    "ROAD",
    "Mass",
    "RigidBody",
    "Point",
    "Spring",
    "Damper",
    "Actuator",
    "SensorTerm",
    "Sensor",
    "Output",
    "Channel",
    "OUTPUT_QUANTITIES",
    "MAX_POSITION",
    "INERTIA_RANGE",
]

#: The name that stands for the road surface at one end of a spring or damper.
ROAD = "road"

#: Largest ``|x|`` or ``|y|`` of a mass, body or point, m.
MAX_POSITION = 100.0

#: Moments of inertia of a rigid body, kg m^2 (inclusive).
INERTIA_RANGE = MASS_RANGE

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_\-]*$")


def check_name(kind: str, name: object) -> str:
    """A part's name: letters, digits, ``_`` and ``-``, starting with a letter or ``_``."""
    if not isinstance(name, str) or not _NAME.match(name):
        raise ParameterError(
            f"{kind} name = {name!r} is not allowed: must be letters, digits, '_' or '-', "
            "starting with a letter")
    if name == ROAD:
        raise ParameterError(f"{kind} name = {name!r} is not allowed: 'road' stands for the road surface")
    return name


def _in_range(label: str, value: object, bounds: tuple[float, float], unit: str, *,
              positive: bool) -> float:
    number = check_real(label, value, positive=positive, nonnegative=not positive)
    low, high = bounds
    if not low <= number <= high:
        raise ParameterError(f"{label} = {number!r} is not allowed: must be within "
                             f"[{low:g}, {high:g}] {unit} (see tdsuspension.limits)")
    return float(number)


def _position(label: str, value: object) -> float:
    number = float(check_real(label, value))
    if abs(number) > MAX_POSITION:
        raise ParameterError(f"{label} = {number!r} is not allowed: |{label.rsplit('.', 1)[-1]}| "
                             f"must be <= {MAX_POSITION:g} m")
    return number


@dataclass(frozen=True, kw_only=True)
class Mass:
    """A point mass moving vertically (one degree of freedom, its heave z).

    Parameters
    ----------
    name : str
    mass : float
        kg, within :data:`tdsuspension.limits.MASS_RANGE`.
    x, y : float
        Position in the vehicle frame, m (forward, left): where its road contact is, and
        where a point of a body above it would be.
    """

    name: str
    mass: float
    x: float = 0.0
    y: float = 0.0

    def __post_init__(self) -> None:
        check_name("mass", self.name)
        object.__setattr__(self, "mass", _in_range(f"{self.name}.mass", self.mass, MASS_RANGE, "kg",
                                                   positive=True))
        object.__setattr__(self, "x", _position(f"{self.name}.x", self.x))
        object.__setattr__(self, "y", _position(f"{self.name}.y", self.y))

    @property
    def dof_names(self) -> tuple[str, ...]:
        return (self.name,)


@dataclass(frozen=True, kw_only=True)
class RigidBody:
    """A rigid body: heave, and pitch and roll when their inertias are given.

    Parameters
    ----------
    name : str
    mass : float
        kg.
    pitch_inertia, roll_inertia : float, optional
        Moments of inertia about the y and x axes through the centre of mass, kg m^2; a
        body without one does not rotate about that axis.
    x, y : float
        Position of the centre of mass in the vehicle frame, m.
    """

    name: str
    mass: float
    pitch_inertia: float | None = None
    roll_inertia: float | None = None
    x: float = 0.0
    y: float = 0.0

    def __post_init__(self) -> None:
        check_name("body", self.name)
        object.__setattr__(self, "mass", _in_range(f"{self.name}.mass", self.mass, MASS_RANGE, "kg",
                                                   positive=True))
        for attr in ("pitch_inertia", "roll_inertia"):
            value = getattr(self, attr)
            if value is not None:
                object.__setattr__(self, attr, _in_range(f"{self.name}.{attr}", value, INERTIA_RANGE,
                                                         "kg m^2", positive=True))
        object.__setattr__(self, "x", _position(f"{self.name}.x", self.x))
        object.__setattr__(self, "y", _position(f"{self.name}.y", self.y))

    @property
    def dof_names(self) -> tuple[str, ...]:
        names = [self.name]
        if self.pitch_inertia is not None:
            names.append(f"{self.name}_pitch")
        if self.roll_inertia is not None:
            names.append(f"{self.name}_roll")
        return tuple(names)


@dataclass(frozen=True, kw_only=True)
class Point:
    """A point fixed on a rigid body (an attachment of a spring, damper, actuator or seat).

    Parameters
    ----------
    name : str
    body : str
        The rigid body it belongs to.
    x, y : float
        Position in the vehicle frame, m (not relative to the centre of mass).
    """

    name: str
    body: str
    x: float = 0.0
    y: float = 0.0

    def __post_init__(self) -> None:
        check_name("point", self.name)
        if not isinstance(self.body, str):
            raise ParameterError(f"{self.name}.body = {self.body!r} is not allowed: must be a body's name")
        object.__setattr__(self, "x", _position(f"{self.name}.x", self.x))
        object.__setattr__(self, "y", _position(f"{self.name}.y", self.y))


def _check_between(kind: str, name: str, between) -> tuple[str, str]:
    if (not isinstance(between, (tuple, list)) or len(between) != 2
            or not all(isinstance(b, str) for b in between)):
        raise ParameterError(f"{name}.between = {between!r} is not allowed: must be two names "
                             "(masses, points or 'road')")
    a, b = between
    if a == b:
        raise ParameterError(f"{name}.between = {list(between)!r} is not allowed: "
                             f"a {kind} needs two different ends")
    if a == ROAD:  # the road is always the second end: deflection = top - road
        a, b = b, a
    return a, b


@dataclass(frozen=True, kw_only=True)
class Spring:
    """A linear spring between two nodes (masses, points) or a node and the road.

    Its deflection is ``z_a - z_b`` (``z_a - r`` at the road) and its force on ``a`` is
    ``-stiffness * deflection``.
    """

    name: str
    between: tuple[str, str]
    stiffness: float

    def __post_init__(self) -> None:
        check_name("spring", self.name)
        object.__setattr__(self, "between", _check_between("spring", self.name, self.between))
        object.__setattr__(self, "stiffness", _in_range(f"{self.name}.stiffness", self.stiffness,
                                                        STIFFNESS_RANGE, "N/m", positive=True))

    @property
    def value(self) -> float:
        return self.stiffness

    @property
    def to_road(self) -> bool:
        return self.between[1] == ROAD


@dataclass(frozen=True, kw_only=True)
class Damper:
    """A linear viscous damper between two nodes or a node and the road, N s/m."""

    name: str
    between: tuple[str, str]
    damping: float

    def __post_init__(self) -> None:
        check_name("damper", self.name)
        object.__setattr__(self, "between", _check_between("damper", self.name, self.between))
        object.__setattr__(self, "damping", _in_range(f"{self.name}.damping", self.damping,
                                                      DAMPING_RANGE, "N s/m", positive=False))

    @property
    def value(self) -> float:
        return self.damping

    @property
    def to_road(self) -> bool:
        return self.between[1] == ROAD


@dataclass(frozen=True, kw_only=True)
class Actuator:
    """A force pair: ``+f`` upward on `on` and ``-f`` on `reaction`.

    `reaction` ``None`` means the force reacts against an inertial frame (a "skyhook"
    actuator, for analyses only).
    """

    name: str
    on: str
    reaction: str | None = None

    def __post_init__(self) -> None:
        check_name("actuator", self.name)
        if not isinstance(self.on, str) or self.on == ROAD:
            raise ParameterError(f"{self.name}.on = {self.on!r} is not allowed: must be a mass or point")
        if self.reaction is not None and not isinstance(self.reaction, str):
            raise ParameterError(f"{self.name}.reaction = {self.reaction!r} is not allowed: "
                                 "must be a mass, point or 'road'")
        if self.reaction == self.on:
            raise ParameterError(f"{self.name}.reaction = {self.reaction!r} is not allowed: "
                                 "the force pair needs two different ends")


@dataclass(frozen=True)
class SensorTerm:
    """One term ``coefficient * NODE.signal`` of a sensor (signal: displacement or velocity)."""

    coefficient: float
    node: str
    signal: str


_TERM = re.compile(r"\s*([+-])?\s*(?:(\d+(?:\.\d*)?(?:[eE][+-]?\d+)?|\.\d+(?:[eE][+-]?\d+)?)\s*\*\s*)?"
                   r"([A-Za-z_][A-Za-z0-9_\-]*)\.(displacement|velocity)\s*")


@dataclass(frozen=True)
class Sensor:
    """A measured signal: a sum of node displacements and velocities.

    Written as ``"wheel.displacement"``, ``"body.velocity - wheel.velocity"`` or
    ``"0.5 * front.displacement + 0.5 * rear.displacement"``.
    """

    terms: tuple[SensorTerm, ...]

    @classmethod
    def parse(cls, text: object, *, label: str = "sensor") -> "Sensor":
        if not isinstance(text, str) or not text.strip():
            raise ParameterError(f"{label} = {text!r} is not allowed: must be terms NODE.displacement "
                                 "or NODE.velocity joined by + or -")
        terms = []
        position = 0
        while position < len(text):
            match = _TERM.match(text, position)
            if match is None or match.end() == position or (terms and match.group(1) is None):
                raise ParameterError(
                    f"{label} = {text!r} is not allowed: cannot read it from character {position + 1} "
                    "on (terms NODE.displacement or NODE.velocity joined by + or -, "
                    "optionally NUMBER * before a term)")
            sign = -1.0 if match.group(1) == "-" else 1.0
            coefficient = sign * (float(match.group(2)) if match.group(2) else 1.0)
            terms.append(SensorTerm(coefficient, match.group(3), match.group(4)))
            position = match.end()
        if any(t.node == ROAD for t in terms):
            raise ParameterError(f"{label} = {text!r} is not allowed: the road is not measured")
        return cls(tuple(terms))

    @property
    def measures_displacement(self) -> bool:
        return any(t.signal == "displacement" and t.coefficient != 0 for t in self.terms)

    def __str__(self) -> str:
        parts = []
        for i, t in enumerate(self.terms):
            sign = "-" if t.coefficient < 0 else "+"
            magnitude = abs(t.coefficient)
            body = f"{t.node}.{t.signal}" if magnitude == 1 else f"{magnitude!r} * {t.node}.{t.signal}"
            parts.append((("-" if sign == "-" else "") if i == 0 else f" {sign} ") + body)
        return "".join(parts)


#: Output quantities: of a node (mass, body or point), of an element (spring or damper),
#: of a road contact (its node) or of an actuator.
OUTPUT_QUANTITIES = {
    "acceleration": "node",      # m/s^2 (rad/s^2 for a pitch or roll degree of freedom)
    "velocity": "node",          # m/s
    "displacement": "node",      # m
    "deflection": "element",     # z_a - z_b (z_a - r), m
    "force": "element",          # spring: k * deflection; damper: c * deflection rate, N
    "dynamic_load": "contact",   # the tyre force at a road contact less its static part, N
    "actuator_force": "actuator",  # f, N
}


@dataclass(frozen=True, kw_only=True)
class Output:
    """A named output: `quantity` of the part `of` (see :data:`OUTPUT_QUANTITIES`)."""

    name: str
    quantity: str
    of: str

    def __post_init__(self) -> None:
        check_name("output", self.name)
        if self.quantity not in OUTPUT_QUANTITIES:
            raise ParameterError(f"{self.name}.quantity = {self.quantity!r} is not allowed: must be one "
                                 f"of {', '.join(OUTPUT_QUANTITIES)}")
        if not isinstance(self.of, str):
            raise ParameterError(f"{self.name}.of = {self.of!r} is not allowed: must be a name")


@dataclass(frozen=True, kw_only=True)
class Channel:
    """A delayed feedback channel ``f_j(t) = gain * y_j(t - delay)``.

    Parameters
    ----------
    name : str
    actuator : str
        The actuator whose force it sets.
    sensor : Sensor or str
        The measured signal (parsed from a string).
    gain : float
        N/m for a displacement sensor, N s/m for a velocity sensor; ``|gain| <= 1e8``.
    delay : float
        s; ``0 <= delay <= 100``.
    """

    name: str
    actuator: str
    sensor: Sensor
    gain: float = 0.0
    delay: float = 0.0

    def __post_init__(self) -> None:
        check_name("feedback", self.name)
        if not isinstance(self.sensor, Sensor):
            object.__setattr__(self, "sensor", Sensor.parse(self.sensor, label=f"{self.name}.sensor"))
        gain = float(check_real(f"{self.name}.gain", self.gain))
        if abs(gain) > MAX_GAIN:
            raise ParameterError(f"{self.name}.gain = {gain!r} is not allowed: |gain| must be <= {MAX_GAIN:g} "
                                 "(see tdsuspension.limits)")
        delay = float(check_real(f"{self.name}.delay", self.delay, nonnegative=True))
        if delay > MAX_DELAY:
            raise ParameterError(f"{self.name}.delay = {delay!r} is not allowed: must be <= {MAX_DELAY:g} s "
                                 "(see tdsuspension.limits)")
        object.__setattr__(self, "gain", gain)
        object.__setattr__(self, "delay", delay)

    @property
    def gain_unit(self) -> str:
        return "N/m" if self.sensor.measures_displacement else "N s/m"

