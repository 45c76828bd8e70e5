"""The plant description: matrices against the hand-written paper model, closed forms for
quarter and half cars, the exact matrices against the exact characteristic polynomial."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import sympy
from plant_helpers import axle_quarter_car, with_unit_dynamic_index

from tdsuspension.paper.vehicle import VehicleModel
from tdsuspension.paper.parameters import VehicleParameters
from tdsuspension.errors import ParameterError
from tdsuspension.models.paper import ACTUATORS, SENSORS
from tdsuspension.paper.vehicle import DelayedFeedback
from tdsuspension.models import PAPER_SENSORS, full_car, half_car, paper_channel, quarter_car, seat_quarter_car
from tdsuspension.plant import (
    Actuator,
    Channel,
    Damper,
    Mass,
    Plant,
    Point,
    RigidBody,
    Sensor,
    Spring,
    modes,
)
from tdsuspension.stability import characteristic_quasi_polynomial

G = 9.81


def random_parameters(rng) -> VehicleParameters:
    base = VehicleParameters().to_dict()
    return VehicleParameters(**{k: v * rng.uniform(0.5, 2.0) for k, v in base.items()})


# ---------------------------------------------------------------------- the paper's model
def hand_written(p: VehicleParameters, sensor: str, actuator: str, g: float) -> dict:
    """The paper's Eq. (1)-(5) written out by hand (the reference for the plant)."""
    mass = np.diag([p.m_p, p.m_s, p.m_u])
    damping = np.array([[p.c1, -p.c1, 0.0], [-p.c1, p.c1 + p.c2, -p.c2], [0.0, -p.c2, p.c2]])
    stiffness = np.array([[p.k1, -p.k1, 0.0], [-p.k1, p.k1 + p.k2, -p.k2], [0.0, -p.k2, p.k2 + p.k3]])
    b = np.array({"body_wheel": (0.0, -1.0, 1.0), "seat_body": (-1.0, 1.0, 0.0)}[actuator])
    d, v = (np.array(x) for x in SENSORS[sensor])
    m_inv = np.diag(1.0 / np.diag(mass))
    a = np.block([[-m_inv @ damping, -m_inv @ stiffness], [np.eye(3), np.zeros((3, 3))]])
    bx = np.concatenate([m_inv @ b, np.zeros(3)])
    e = np.concatenate([m_inv @ np.array([0.0, 0.0, p.k3]), np.zeros(3)])
    c = np.zeros((8, 6))
    dd, ff = np.zeros(8), np.zeros(8)
    c[:3], dd[:3], ff[:3] = a[:3], bx[:3], e[:3]
    c[3, 4], c[3, 5] = 1.0, -1.0                   # suspension deflection
    c[4, 5], ff[4] = 1.0, -1.0                     # tyre deflection
    c[5, 5], ff[5] = p.k3, -p.k3                   # tyre dynamic load
    c[6, 3], c[6, 4] = 1.0, -1.0                   # seat deflection
    dd[7] = 1.0                                    # actuator force
    sensor_row = np.concatenate([v, d])
    return {"M": mass, "C": damping, "K": stiffness, "A": a, "B": bx, "E": e, "C_y": c, "D": dd, "F": ff,
            "sensor": sensor_row, "A_delay": g * np.outer(bx, sensor_row)}


@pytest.mark.parametrize("sensor", sorted(SENSORS))
@pytest.mark.parametrize("actuator", sorted(ACTUATORS))
def test_paper_preset_matches_the_hand_written_model(sensor, actuator, rng):
    for parameters in (VehicleParameters(), random_parameters(rng)):
        g, tau = rng.uniform(-5e4, 5e4), rng.uniform(0, 2)
        ref = hand_written(parameters, sensor, actuator, g)
        plant = seat_quarter_car(parameters, channel=paper_channel(gain=g, delay=tau, sensor=sensor,
                                                                   actuator=actuator))
        m = plant.matrices
        a = plant.actuator_names.index(plant.channels[0].actuator)
        for ours, theirs in ((m.M, ref["M"]), (m.C, ref["C"]), (m.K, ref["K"]), (m.A, ref["A"]),
                             (m.B_x[:, a], ref["B"]), (m.E[:, 0], ref["E"]), (m.C_y, ref["C_y"]),
                             (m.D_y[:, a], ref["D"]), (m.F_y[:, 0], ref["F"]), (m.sensors[0], ref["sensor"]),
                             (plant.delayed_matrices()[0], ref["A_delay"])):
            np.testing.assert_allclose(ours, theirs, rtol=1e-12, atol=1e-12 * np.abs(theirs).max())
        ss = VehicleModel(parameters=parameters,
                          feedback=DelayedFeedback(g=g, tau=tau, sensor=sensor, actuator=actuator)).state_space
        np.testing.assert_allclose(ss.A_delay, ref["A_delay"], rtol=1e-12, atol=1e-12 * np.abs(ref["A_delay"]).max())
        assert plant.output_names[:8] == ss.output_names
        assert plant.state_names == ss.state_names
        assert not m.E_dot.any() and not m.G_y.any()   # no tyre damping in Table 1


def test_exact_matrices_give_the_exact_characteristic_polynomial():
    # det(M s^2 + C s + K - g z B_a c^T) / det M, with z standing for e^{-s tau}, expanded
    # directly: P is its z^0 part and Q its z^1 part (the stability module uses the
    # matrix-determinant lemma instead)
    s, z = sympy.symbols("s z")
    for sensor in ("wheel_displacement", "suspension_velocity"):
        g = -110000.5
        plant = seat_quarter_car(channel=paper_channel(gain=g, sensor=sensor))
        ex = plant.exact_matrices()
        n = plant.n_dof
        mass, damping, stiffness = (sympy.Matrix(x) for x in (ex.M, ex.C, ex.K))
        b = sympy.Matrix([row[0] for row in ex.B])
        c = sympy.Matrix(ex.sensors[0])
        sensor_q = sympy.Matrix([c[n + i] + s * c[i] for i in range(n)])   # d + s v
        gain = sympy.Rational(str(g))
        char = (mass * s**2 + damping * s + stiffness - gain * z * b * sensor_q.T).det() / mass.det()
        poly = sympy.Poly(sympy.expand(char), z)
        p = sympy.Poly(poly.coeff_monomial(1), s).all_coeffs()[::-1]
        q = sympy.Poly(poly.coeff_monomial(z), s).all_coeffs()[::-1]
        theirs = characteristic_quasi_polynomial(
            VehicleModel().with_feedback(g=g, sensor=sensor))
        assert [sympy.Rational(x) for x in theirs.p] == p
        assert [sympy.Rational(x) for x in theirs.q] == q


def test_exact_and_float_matrices_agree():
    for plant in (seat_quarter_car(), half_car(), full_car()):
        ex, fl = plant.exact_matrices(), plant.matrices
        for name in ("M", "C", "K", "A", "B_x", "E", "C_y", "F_y"):
            exact = np.array([[float(v) for v in row] for row in getattr(ex, name)])
            np.testing.assert_allclose(getattr(fl, name), exact, rtol=1e-15, atol=1e-12)


# ---------------------------------------------------------------------- quarter car
def test_quarter_car_natural_frequencies_closed_form():
    p = VehicleParameters()
    plant = quarter_car(p)
    # m_s m_u w^4 - (m_s (k2 + k3) + m_u k2) w^2 + k2 k3 = 0
    a, b, c = p.m_s * p.m_u, -(p.m_s * (p.k2 + p.k3) + p.m_u * p.k2), p.k2 * p.k3
    roots = sorted([(-b - math.sqrt(b * b - 4 * a * c)) / (2 * a), (-b + math.sqrt(b * b - 4 * a * c)) / (2 * a)])
    ours = [m.omega_rad_s for m in modes(plant).undamped]
    np.testing.assert_allclose(ours, np.sqrt(roots), rtol=1e-13)
    assert [m.dominant for m in modes(plant).undamped] == ["body", "wheel"]


def test_quarter_car_static_equilibrium_closed_form():
    p = VehicleParameters()
    static = quarter_car(p).static_equilibrium()
    wheel = -(p.m_s + p.m_u) * G / p.k3
    assert static.displacement["wheel"] == pytest.approx(wheel, rel=1e-14)
    assert static.displacement["body"] == pytest.approx(wheel - p.m_s * G / p.k2, rel=1e-14)
    assert static.contact_loads["wheel"] == pytest.approx((p.m_s + p.m_u) * G, rel=1e-14)


def test_quarter_car_static_gains_closed_form():
    # at s = 0 a unit road displacement moves both masses by one unit and deflects nothing
    m = quarter_car().matrices
    x = -np.linalg.solve(m.A, m.E[:, 0])           # steady state of X' = A X + E r for r = 1
    y = m.C_y @ x + m.F_y[:, 0]
    names = quarter_car().output_names
    assert x[2:] == pytest.approx([1.0, 1.0], rel=1e-13)
    for name in ("body_acceleration", "suspension_deflection", "tire_deflection", "tire_dynamic_load"):
        assert abs(y[names.index(name)]) < 1e-9


def test_delay_free_closed_loop_modes_are_the_eigenvalues_of_a_plus_a_delay():
    g = 12000.0
    plant = seat_quarter_car(channel=paper_channel(gain=g, delay=0.3))
    ss = VehicleModel().with_feedback(g=g, tau=0.3).state_space
    expected = np.linalg.eigvals(ss.A + ss.A_delay)
    expected = sorted(expected[expected.imag >= 0], key=abs)
    ours = [m.eigenvalue for m in modes(plant, closed_loop=True).damped]
    np.testing.assert_allclose(sorted(ours, key=abs), expected, rtol=1e-10)
    for mode in modes(plant, closed_loop=True).damped:
        assert mode.damping_ratio == pytest.approx(-mode.eigenvalue.real / abs(mode.eigenvalue))


# ---------------------------------------------------------------------- half car
def _body_on_ride_rates(plant: Plant) -> Plant:
    """The half car's body on its ride rates k k_t / (k + k_t) (wheel masses removed)."""
    hc = plant
    springs = []
    for axle in ("front", "rear"):
        k = next(s.stiffness for s in hc.springs if s.name == f"k_{axle}")
        kt = next(s.stiffness for s in hc.springs if s.name == f"kt_{axle}")
        springs.append(Spring(name=f"ride_{axle}", between=(f"{axle}_corner", "road"), stiffness=k * kt / (k + kt)))
    return Plant(name="ride", bodies=hc.bodies, points=hc.points, springs=tuple(springs))


def test_half_car_bounce_and_pitch_against_the_classical_formula():
    hc = half_car()
    body = hc.bodies[0]
    front = next(p for p in hc.points if p.name == "front_corner")
    rear = next(p for p in hc.points if p.name == "rear_corner")
    b, c = front.x, -rear.x                           # distances of the axles from the CoM
    ride = _body_on_ride_rates(hc)
    kf, kr = (s.stiffness for s in ride.springs)
    m, k2 = body.mass, body.pitch_inertia / body.mass  # k = radius of gyration
    alpha, beta, gamma = (kf + kr) / m, (kr * c - kf * b) / m, (kf * b**2 + kr * c**2) / (m * k2)
    root = math.sqrt((alpha - gamma) ** 2 / 4 + beta**2 / k2)
    expected = [(alpha + gamma) / 2 - root, (alpha + gamma) / 2 + root]
    ours = [md.omega_rad_s**2 for md in modes(ride).undamped]
    np.testing.assert_allclose(ours, expected, rtol=1e-12)


def test_half_car_with_unit_dynamic_index_is_two_quarter_cars():
    hc = with_unit_dynamic_index(half_car())
    union = []
    for axle in ("front", "rear"):
        union += list(np.linalg.eigvals(axle_quarter_car(hc, axle).matrices.A))
    ours = np.linalg.eigvals(hc.matrices.A)
    key = lambda v: (round(v.real, 6), round(v.imag, 6))  # noqa: E731
    np.testing.assert_allclose(sorted(ours, key=key), sorted(union, key=key), rtol=1e-10)


def test_half_car_static_loads_closed_form():
    hc = half_car()
    body = hc.bodies[0]
    a = next(p.x for p in hc.points if p.name == "front_corner")
    b = -next(p.x for p in hc.points if p.name == "rear_corner")
    static = hc.static_equilibrium()
    masses = {m.name: m.mass for m in hc.masses}
    assert static.contact_loads["front_wheel"] == pytest.approx(G * (body.mass * b / (a + b) + masses["front_wheel"]),
                                                                rel=1e-12)
    assert static.contact_loads["rear_wheel"] == pytest.approx(G * (body.mass * a / (a + b) + masses["rear_wheel"]),
                                                               rel=1e-12)


def test_wheelbase_delays():
    hc = half_car()
    delays = hc.contact_delays(20.0)
    assert delays.tolist() == pytest.approx([0.0, (1.3 + 1.5) / 20.0], rel=1e-15)
    fc = full_car()
    assert fc.contact_delays(10.0).tolist() == pytest.approx([0, 0, 0.2814, 0.2814], rel=1e-12)
    assert [c.track for c in fc.contacts] == ["left", "right", "left", "right"]


# ---------------------------------------------------------------------- full car
def test_full_car_contains_the_half_car_built_from_its_numbers():
    fc = full_car()
    body = fc.bodies[0]
    v = fc.parameters()
    corners = {p.name: p for p in fc.points}
    half = Plant(
        name="half", bodies=(RigidBody(name="body", mass=body.mass / 2, pitch_inertia=body.pitch_inertia / 2),),
        points=(Point(name="f", body="body", x=corners["front_left_corner"].x),
                Point(name="r", body="body", x=corners["rear_left_corner"].x)),
        masses=(Mass(name="fw", mass=v["front_left_wheel"]), Mass(name="rw", mass=v["rear_left_wheel"])),
        springs=(Spring(name="kf", between=("f", "fw"), stiffness=v["k_front_left"]),
                 Spring(name="kr", between=("r", "rw"), stiffness=v["k_rear_left"]),
                 Spring(name="ktf", between=("fw", "road"), stiffness=v["kt_front_left"]),
                 Spring(name="ktr", between=("rw", "road"), stiffness=v["kt_rear_left"])),
        dampers=(Damper(name="cf", between=("f", "fw"), damping=v["c_front_left"]),
                 Damper(name="cr", between=("r", "rw"), damping=v["c_rear_left"])))
    full_values = np.linalg.eigvals(fc.matrices.A)
    for value in np.linalg.eigvals(half.matrices.A):
        assert np.min(np.abs(full_values - value)) < 1e-9 * abs(value)


def test_full_car_equal_tracks_do_not_excite_roll():
    fc = full_car()
    m = fc.matrices
    delays = fc.contact_delays(20.0)
    roll = fc.output_names.index("body_roll_acceleration")
    heave = fc.output_names.index("body_acceleration")
    for omega in (2.0, 8.0, 60.0):
        road = np.exp(-1j * omega * delays)        # the same profile on both tracks
        x = np.linalg.solve(1j * omega * np.eye(len(m.A)) - m.A, (m.E + 1j * omega * m.E_dot) @ road)
        y = m.C_y @ x + m.F_y @ road
        assert abs(y[roll]) < 1e-12 * abs(y[heave])
        left = road * np.array([1, 0, 1, 0])        # one track only: roll is excited
        x = np.linalg.solve(1j * omega * np.eye(len(m.A)) - m.A, m.E @ left)
        assert abs((m.C_y @ x + m.F_y @ left)[roll]) > 1e-3 * abs(y[heave])


def test_static_loads_sum_to_the_weight():
    from tdsuspension.models import PRESETS

    for make in PRESETS.values():
        static = make().static_equilibrium()
        assert sum(static.contact_loads.values()) == pytest.approx(static.total_weight, rel=1e-12)


def test_point_kinematics_follow_iso8855():
    # a point ahead of the centre of mass goes down for a positive pitch, one to the left
    # goes up for a positive roll
    plant = full_car()
    m = plant.matrices
    index = {d: i for i, d in enumerate(plant.dof_names)}
    row = plant.output_names.index("front_left_corner_acceleration")
    n = plant.n_dof
    # acceleration of the point from the body's accelerations: the output row is T M^-1 (...)
    t = np.zeros(n)
    t[index["body"]], t[index["body_pitch"]], t[index["body_roll"]] = 1.0, -1.011, 0.761
    np.testing.assert_allclose(m.C_y[row], t @ m.A[:n], rtol=1e-14, atol=1e-12)


# ---------------------------------------------------------------------- validation
@pytest.mark.parametrize("build, fragment", [
    (lambda: Plant(name="x", masses=(Mass(name="a", mass=1.0), Mass(name="a", mass=2.0)),
                   springs=(Spring(name="k", between=("a", "road"), stiffness=1.0),)), "already used"),
    (lambda: Plant(name="x", masses=(Mass(name="a", mass=1.0),),
                   springs=(Spring(name="k", between=("b", "road"), stiffness=1.0),)), "'b' is not allowed"),
    (lambda: Plant(name="x", masses=(Mass(name="a", mass=1.0), Mass(name="b", mass=1.0)),
                   springs=(Spring(name="k", between=("a", "road"), stiffness=1.0),),
                   dampers=(Damper(name="c", between=("a", "b"), damping=1.0),)), "no spring path"),
    (lambda: Plant(name="x", bodies=(RigidBody(name="b", mass=1.0, pitch_inertia=1.0),),
                   springs=(Spring(name="k", between=("b", "road"), stiffness=1.0),)), "free rigid-body"),
    (lambda: Plant(name="x", masses=(Mass(name="a", mass=1.0),),
                   springs=(Spring(name="k", between=("a", "road"), stiffness=1.0),),
                   actuators=(Actuator(name="u", on="a"),),
                   channels=(Channel(name="u", actuator="v", sensor="a.displacement"),)), "actuator = 'v'"),
    (lambda: Mass(name="a", mass=0.0), "a.mass = 0.0"),
    (lambda: Sensor.parse("wheel.position"), "cannot read it"),
    (lambda: Sensor.parse("wheel.velocity wheel.displacement"), "cannot read it"),
    (lambda: Spring(name="k", between=("a", "a"), stiffness=1.0), "two different ends"),
    (lambda: Channel(name="u", actuator="u", sensor="a.velocity", delay=-1.0), "u.delay = -1.0"),
    (lambda: seat_quarter_car().with_values("c2=5"), "list of NAME=VALUE"),
    (lambda: seat_quarter_car().with_values(["c9=5"]), "'c9' is not allowed"),
])
def test_bad_plants_are_refused_with_a_named_message(build, fragment):
    with pytest.raises(ParameterError) as info:
        build()
    assert fragment in str(info.value)


def test_sensor_expressions():
    s = Sensor.parse("body.velocity - 0.5 * wheel.velocity + wheel.displacement")
    assert [(t.coefficient, t.node, t.signal) for t in s.terms] == [
        (1.0, "body", "velocity"), (-0.5, "wheel", "velocity"), (1.0, "wheel", "displacement")]
    assert Sensor.parse(str(s)) == s
    for name, text in PAPER_SENSORS.items():
        d, v = SENSORS[name]
        plant = seat_quarter_car(channel=paper_channel(sensor=name))
        np.testing.assert_array_equal(plant.matrices.sensors[0], np.concatenate([v, d]))
        assert str(plant.channels[0].sensor) == text


def test_values_by_name_and_alias():
    plant = seat_quarter_car().with_values(["m_p=80", "c2=1200"])
    assert plant.parameters()["passenger"] == 80.0 and plant.parameters()["c2"] == 1200.0
    expected = VehicleModel(parameters=VehicleParameters(m_p=80.0, c2=1200.0)).state_space.A
    np.testing.assert_array_equal(plant.matrices.A, expected)
    hc = half_car().with_values({"body.pitch_inertia": 1500.0})
    assert hc.matrices.M[3, 3] == 1500.0


def test_plant_characteristic_of_a_half_car_channel_matches_the_determinant_expansion():
    from tdsuspension.stability.characteristic import plant_characteristic

    s = sympy.symbols("s")
    hc = half_car().with_values({"c_front": 1234.5})
    pc = plant_characteristic(hc, channel="rear")
    ex = hc.exact_matrices()
    n = hc.n_dof
    z0 = sympy.Matrix(ex.M) * s**2 + sympy.Matrix(ex.C) * s + sympy.Matrix(ex.K)
    b = sympy.Matrix([row[hc.actuator_names.index("rear")] for row in ex.B])
    c = ex.sensors[hc.channel_names.index("rear")]
    sensor = sympy.Matrix([[c[n + i] + s * c[i] for i in range(n)]])
    det_m = sympy.Matrix(ex.M).det()
    p = sympy.Poly(z0.det() / det_m, s).all_coeffs()[::-1]
    q = sympy.Poly(sympy.expand(-(sensor * z0.adjugate() * b)[0, 0] / det_m), s).all_coeffs()[::-1]
    assert [sympy.Rational(x) for x in pc.p] == p
    assert [sympy.Rational(x) for x in pc.q_per_gain] == q


def test_plant_characteristic_refuses_two_active_channels():
    from tdsuspension.stability.characteristic import plant_quasi_polynomial

    hc = half_car().with_channel("front", gain=100.0).with_channel("rear", gain=200.0)
    with pytest.raises(ParameterError, match="2 active delayed channels"):
        plant_quasi_polynomial(hc)
    assert plant_quasi_polynomial(hc.with_channel("rear", gain=0.0)).degree_p == 8
