"""Test plants: the half car with unit dynamic index and the quarter cars it splits into."""

from __future__ import annotations

import dataclasses

from tdsuspension.plant import Damper, Mass, Plant, Spring


def axle_distances(hc: Plant) -> tuple[float, float]:
    """(a, b): the front and rear axles' distances from the centre of mass, m."""
    points = {p.name: p.x for p in hc.points}
    return points["front_corner"], -points["rear_corner"]


def with_unit_dynamic_index(hc: Plant) -> Plant:
    """The half car with pitch inertia m a b (dynamic index k_y^2 / (a b) = 1)."""
    body = hc.bodies[0]
    a, b = axle_distances(hc)
    return dataclasses.replace(hc, bodies=(dataclasses.replace(body, pitch_inertia=body.mass * a * b),))


def axle_quarter_car(hc: Plant, axle: str) -> Plant:
    """The quarter car of one axle: the body's share m b / L (front) or m a / L (rear)."""
    a, b = axle_distances(hc)
    share = (b if axle == "front" else a) / (a + b)
    v = hc.parameters()
    return Plant(name=axle,
                 masses=(Mass(name="body", mass=hc.bodies[0].mass * share),
                         Mass(name="wheel", mass=v[f"{axle}_wheel"])),
                 springs=(Spring(name="k", between=("body", "wheel"), stiffness=v[f"k_{axle}"]),
                          Spring(name="kt", between=("wheel", "road"), stiffness=v[f"kt_{axle}"])),
                 dampers=(Damper(name="c", between=("body", "wheel"), damping=v[f"c_{axle}"]),))


def quarter_car_model_file(*, gain: float = 18815.15, delay: float = 0.868) -> str:
    """The issue's quarter-car example as a model file (chain form), its delayed channel
    ``suspension`` at `gain` (N/m) and `delay` (s)."""
    return f"""\
format = 1
name = "my-quarter-car"
[[mass]]
name = "body"
mass = 345.0                     # kg
[[mass]]
name = "wheel"
mass = 40.5
[[spring]]
name = "k2"
between = ["body", "wheel"]
stiffness = 16000.0              # N/m
[[damper]]
name = "c2"
between = ["body", "wheel"]
damping = 1500.0
[[spring]]
name = "k3"
between = ["wheel", "road"]
stiffness = 190000.0
[[actuator]]
name = "suspension"
on = "wheel"
reaction = "body"
[[feedback]]
name = "suspension"
actuator = "suspension"
sensor = "wheel.displacement"
gain = {gain!r}
delay = {delay!r}
"""
