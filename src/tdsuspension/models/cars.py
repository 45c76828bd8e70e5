"""Quarter, half and full cars, and a seat to put on any of them."""

from __future__ import annotations

import dataclasses

from .._validation import check_real
from ..errors import ParameterError
from ..plant import Actuator, Channel, Damper, Mass, Output, Plant, Point, RigidBody, Spring
from .paper import TABLE_1, SeatQuarterCarParameters, _table_1
from .references import CHEN_GUO_2005, IKENAGA_2000, WU_REN_CHEN_2021

__all__ = ["quarter_car", "half_car", "full_car", "with_seat", "HALF_CAR_SOURCE", "FULL_CAR_SOURCE",
           "TABLE_1", "SEAT_SOURCE"]

HALF_CAR_SOURCE = (f"{CHEN_GUO_2005.citation()} (half-car parameters: body 690 kg, pitch inertia 1222 kg m^2, "
                   "axles 1.3 m and 1.5 m from the centre of mass, wheels 40 and 45 kg, suspensions 18000 and "
                   "22000 N/m, 1000 N s/m, tyres 200000 N/m)")

FULL_CAR_SOURCE = (f"{IKENAGA_2000.citation()} (body 1460 kg, pitch and roll inertias 2460 and 460 kg m^2, "
                   "axles 1.011 m and 1.803 m from the centre of mass, wheels 40 and 35.5 kg, suspensions "
                   "19960 and 17500 N/m, 1290 and 1620 N s/m, tyres 175500 N/m); the half-track of 0.761 m is "
                   "assumed (see the provenance)")

#: The seat's values on a preset other than the paper's (provenance text).
SEAT_SOURCE = "source: Wu, Ren and Chen (2021), Table 1: the paper's seat, put on this vehicle"

#: Suspension working space used for the presets' travel limits, m.
TRAVEL_LIMIT = 0.1


def quarter_car(parameters: SeatQuarterCarParameters | None = None) -> Plant:
    """The paper's body-wheel pair without the seat (``m_s, m_u, k2, c2, k3`` of Table 1 of
    K. Wu, C. Ren and Y. Chen, 'Time-Delay Vibration Reduction Control of 3-DOF Vehicle Model
    with Vehicle Seat', Applied Sciences 11(20), 2021, article 9426): the classical two-mass
    quarter car, static tyre load ``(m_s + m_u) g``."""
    p = SeatQuarterCarParameters() if parameters is None else parameters
    if not isinstance(p, SeatQuarterCarParameters):
        raise ParameterError(f"parameters = {p!r} is not allowed: must be a VehicleParameters "
                             "(tdsuspension.paper) or a SeatQuarterCarParameters")
    return Plant(
        name="quarter-car",
        description="Two-mass quarter car: body on the suspension, wheel on the tyre.",
        source=f"m_s, m_u, k2, c2, k3 of Table 1 of {WU_REN_CHEN_2021.citation()} (the seat and passenger "
               "removed)",
        masses=(Mass(name="body", mass=p.m_s), Mass(name="wheel", mass=p.m_u)),
        springs=(Spring(name="k2", between=("body", "wheel"), stiffness=p.k2),
                 Spring(name="k3", between=("wheel", "road"), stiffness=p.k3)),
        dampers=(Damper(name="c2", between=("body", "wheel"), damping=p.c2),),
        actuators=(Actuator(name="suspension", on="wheel", reaction="body"),),
        channels=(Channel(name="suspension", actuator="suspension", sensor="wheel.displacement"),),
        outputs=(Output(name="body_acceleration", quantity="acceleration", of="body"),
                 Output(name="wheel_acceleration", quantity="acceleration", of="wheel"),
                 Output(name="suspension_deflection", quantity="deflection", of="k2"),
                 Output(name="tire_deflection", quantity="deflection", of="k3"),
                 Output(name="tire_dynamic_load", quantity="dynamic_load", of="wheel"),
                 Output(name="actuator_force", quantity="actuator_force", of="suspension")),
        objective={"body_acceleration": 0.6, "suspension_deflection": 0.2, "tire_dynamic_load": 0.2},
        travel_limits={"k2": TRAVEL_LIMIT},
        aliases={"m_s": "body", "m_u": "wheel"},
        provenance=_table_1({"body": "m_s", "wheel": "m_u", "k2": "k2", "c2": "c2", "k3": "k3"}, p),
    )


def _corner_provenance(corners, values: dict[str, str], lengths: dict[str, str]) -> dict[str, str]:
    """Provenance of the corner parts: `values` by corner name for the wheel, spring, damper
    and tyre, `lengths` for ``x`` and ``y`` of each corner (the wheel sits under its corner)."""
    out = {}
    for name, *_ in corners:
        for part in (f"{name}_wheel", f"k_{name}", f"c_{name}", f"kt_{name}"):
            out[part] = values[name]
        for axis in ("x", "y"):
            out[f"{name}_corner.{axis}"] = lengths[f"{name}.{axis}"]
            out[f"{name}_wheel.{axis}"] = f"derived: under its corner ({name}_corner.{axis})"
    return out


_ORIGIN = {"body.x": "derived: the vehicle frame's origin is the body's centre of mass",
           "body.y": "derived: the vehicle frame's origin is the body's centre of mass"}


def _axle_parts(corners):
    """Points, wheels, springs, dampers, tyres, actuators, channels and outputs of the
    corners ``(name, x, y, wheel mass, k, c, k_tyre)``."""
    points, masses, springs, dampers, actuators, channels, outputs = [], [], [], [], [], [], []
    for name, x, y, m_wheel, k, c, k_tyre in corners:
        points.append(Point(name=f"{name}_corner", body="body", x=x, y=y))
        masses.append(Mass(name=f"{name}_wheel", mass=m_wheel, x=x, y=y))
        springs += [Spring(name=f"k_{name}", between=(f"{name}_corner", f"{name}_wheel"), stiffness=k),
                    Spring(name=f"kt_{name}", between=(f"{name}_wheel", "road"), stiffness=k_tyre)]
        dampers.append(Damper(name=f"c_{name}", between=(f"{name}_corner", f"{name}_wheel"), damping=c))
        actuators.append(Actuator(name=name, on=f"{name}_wheel", reaction=f"{name}_corner"))
        channels.append(Channel(name=name, actuator=name, sensor=f"{name}_wheel.displacement"))
        outputs += [Output(name=f"{name}_corner_acceleration", quantity="acceleration", of=f"{name}_corner"),
                    Output(name=f"{name}_suspension_deflection", quantity="deflection", of=f"k_{name}"),
                    Output(name=f"{name}_tire_dynamic_load", quantity="dynamic_load", of=f"{name}_wheel")]
    return points, masses, springs, dampers, actuators, channels, outputs


def half_car() -> Plant:
    """Heave and pitch of the body, a front and a rear wheel, an actuator at each axle.

    Numbers from H. Chen and K.-H. Guo, 'Constrained H-infinity control of active
    suspensions: an LMI approach', IEEE Transactions on Control Systems Technology 13(3),
    2005, pp. 412-421 (:data:`HALF_CAR_SOURCE`; per value in ``provenance``).
    """
    a, b = 1.3, 1.5
    cited = "Chen and Guo (2005)"
    corners = [("front", a, 0.0, 40.0, 18000.0, 1000.0, 200000.0),
               ("rear", -b, 0.0, 45.0, 22000.0, 1000.0, 200000.0)]
    points, masses, springs, dampers, actuators, channels, outputs = _axle_parts(corners)
    body_outputs = [Output(name="body_acceleration", quantity="acceleration", of="body"),
                    Output(name="body_pitch_acceleration", quantity="acceleration", of="body_pitch")]
    return Plant(
        name="half-car",
        description="Half car: body heave and pitch, front and rear wheels, an actuator at each axle.",
        source=HALF_CAR_SOURCE,
        bodies=(RigidBody(name="body", mass=690.0, pitch_inertia=1222.0),),
        points=tuple(points), masses=tuple(masses), springs=tuple(springs), dampers=tuple(dampers),
        actuators=tuple(actuators), channels=tuple(channels),
        outputs=tuple(body_outputs + outputs
                      + [Output(name=f"{x.name}_force", quantity="actuator_force", of=x.name) for x in actuators]),
        objective={"body_acceleration": 0.3, "body_pitch_acceleration": 0.3,
                   "front_suspension_deflection": 0.1, "rear_suspension_deflection": 0.1,
                   "front_tire_dynamic_load": 0.1, "rear_tire_dynamic_load": 0.1},
        travel_limits={"k_front": TRAVEL_LIMIT, "k_rear": TRAVEL_LIMIT},
        provenance={
            "body": f"source: {cited} (sprung mass)", "body.pitch_inertia": f"source: {cited} (pitch inertia)",
            **_ORIGIN,
            **_corner_provenance(corners, {"front": f"source: {cited} (front axle)",
                                           "rear": f"source: {cited} (rear axle)"},
                                 {"front.x": f"source: {cited} (front axle 1.3 m ahead of the centre of mass)",
                                  "rear.x": f"source: {cited} (rear axle 1.5 m behind the centre of mass)",
                                  "front.y": "derived: a half car has no track (its centre line)",
                                  "rear.y": "derived: a half car has no track (its centre line)"})},
    )


def full_car() -> Plant:
    """Heave, pitch and roll of the body, four wheels, an actuator at each corner.

    Numbers from S. Ikenaga, F. L. Lewis, J. Campos and L. Davis, 'Active suspension control
    of ground vehicle based on a full-vehicle model', Proceedings of the 2000 American
    Control Conference, pp. 4019-4024 (:data:`FULL_CAR_SOURCE`), except the half-track of
    0.761 m, front and rear, which is assumed (per value in ``provenance``).
    """
    a, b, t = 1.011, 1.803, 0.761
    cited = "Ikenaga et al. (2000)"
    axles = {"front": "front axle 1.011 m ahead of", "rear": "rear axle 1.803 m behind"}
    track = ("assumed: half-track 0.761 m, front and rear (not confirmed in Ikenaga et al. (2000); the value "
             "this package has carried with their numbers, of unknown origin)")
    corners = [("front_left", a, t, 40.0, 19960.0, 1290.0, 175500.0),
               ("front_right", a, -t, 40.0, 19960.0, 1290.0, 175500.0),
               ("rear_left", -b, t, 35.5, 17500.0, 1620.0, 175500.0),
               ("rear_right", -b, -t, 35.5, 17500.0, 1620.0, 175500.0)]
    points, masses, springs, dampers, actuators, channels, outputs = _axle_parts(corners)
    body_outputs = [Output(name="body_acceleration", quantity="acceleration", of="body"),
                    Output(name="body_pitch_acceleration", quantity="acceleration", of="body_pitch"),
                    Output(name="body_roll_acceleration", quantity="acceleration", of="body_roll")]
    names = [c[0] for c in corners]
    return Plant(
        name="full-car",
        description="Full car: body heave, pitch and roll, four wheels, an actuator at each corner.",
        source=FULL_CAR_SOURCE,
        bodies=(RigidBody(name="body", mass=1460.0, pitch_inertia=2460.0, roll_inertia=460.0),),
        points=tuple(points), masses=tuple(masses), springs=tuple(springs), dampers=tuple(dampers),
        actuators=tuple(actuators), channels=tuple(channels),
        outputs=tuple(body_outputs + outputs
                      + [Output(name=f"{x.name}_force", quantity="actuator_force", of=x.name) for x in actuators]),
        objective={"body_acceleration": 0.2, "body_pitch_acceleration": 0.2, "body_roll_acceleration": 0.2,
                   **{f"{n}_suspension_deflection": 0.05 for n in names},
                   **{f"{n}_tire_dynamic_load": 0.05 for n in names}},
        travel_limits={f"k_{n}": TRAVEL_LIMIT for n in names},
        provenance={
            "body": f"source: {cited} (sprung mass)", "body.pitch_inertia": f"source: {cited} (pitch inertia)",
            "body.roll_inertia": f"source: {cited} (roll inertia)", **_ORIGIN,
            **_corner_provenance(
                corners, {n: f"source: {cited} ({n.partition('_')[0]} axle)" for n in names},
                {**{f"{n}.x": f"source: {cited} ({axles[n.partition('_')[0]]} the centre of mass)" for n in names},
                 **{f"{n}.y": track for n in names}})},
    )


def with_seat(plant: Plant, *, x: float = 0.0, y: float = 0.0, body: str = "body", mass: float = 70.0,
              stiffness: float = 8000.0, damping: float = 800.0, seat: str = "passenger",
              name: str | None = None, weight: float = 0.3) -> Plant:
    """`plant` with a seat and passenger (``mass`` kg on ``stiffness`` N/m and ``damping``
    N s/m) mounted on rigid body `body` at ``(x, y)`` m; its acceleration becomes an
    output, weighted `weight` in the objective (the others scaled to keep the sum).

    The default seat is the paper's (Table 1 of Wu, Ren and Chen 2021: 70 kg, 8000 N/m,
    800 N s/m); the default position, the centre of mass, is assumed. The plant's
    ``provenance`` says so, and marks other values as given.
    """
    if not isinstance(plant, Plant):
        raise ParameterError(f"plant = {plant!r} is not allowed: must be a Plant")
    if not isinstance(body, str) or body not in {b.name for b in plant.bodies}:
        raise ParameterError(f"body = {body!r} is not allowed: must be one of the model's rigid bodies "
                             f"({', '.join(b.name for b in plant.bodies) or 'none'})")
    weight = float(check_real("weight", weight, low=0.0, high=1.0))
    mount = f"{seat}_mount"
    weights = dict(plant.objective.weights)
    total = sum(weights.values())
    scaled = {k: v * (1.0 - weight) / total for k, v in weights.items()}
    return dataclasses.replace(
        plant,
        name=name or f"{plant.name}-seat",
        description=plant.description + f" With a seat and passenger at x = {x:g} m, y = {y:g} m.",
        source=plant.source + ("; the seat: Table 1 of " + WU_REN_CHEN_2021.citation()
                               if (float(mass), float(stiffness), float(damping)) == (70.0, 8000.0, 800.0)
                               else "; the seat: given"),
        masses=plant.masses + (Mass(name=seat, mass=mass, x=x, y=y),),
        points=plant.points + (Point(name=mount, body=body, x=x, y=y),),
        springs=plant.springs + (Spring(name=f"k_{seat}", between=(seat, mount), stiffness=stiffness),),
        dampers=plant.dampers + (Damper(name=f"c_{seat}", between=(seat, mount), damping=damping),),
        outputs=(Output(name=f"{seat}_acceleration", quantity="acceleration", of=seat),
                 Output(name=f"{seat}_seat_deflection", quantity="deflection", of=f"k_{seat}"))
        + plant.outputs,
        objective={f"{seat}_acceleration": weight, **scaled},
        provenance={**dict(plant.provenance), **_seat_provenance(seat, mount, x, y, mass, stiffness, damping)},
    )


def _seat_provenance(seat, mount, x, y, mass, stiffness, damping) -> dict[str, str]:
    out = {}
    for part, value, default, symbol in ((seat, mass, 70.0, "m_p"), (f"k_{seat}", stiffness, 8000.0, "k1"),
                                         (f"c_{seat}", damping, 800.0, "c1")):
        out[part] = (f"{SEAT_SOURCE} ({symbol})" if float(value) == default
                     else f"given: with_seat {symbol}={float(value)!r}")
    for axis, value in (("x", x), ("y", y)):
        text = (f"assumed: the seat at {axis} = 0 m, over the centre of mass" if float(value) == 0.0
                else f"given: with_seat {axis}={float(value)!r}")
        out[f"{seat}.{axis}"] = out[f"{mount}.{axis}"] = text
    return out
