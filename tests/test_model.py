import numpy as np
import pytest

from tdsuspension import ParameterError
from tdsuspension.paper import ACTUATORS, OUTPUTS, SENSORS, DelayedFeedback, VehicleModel, VehicleParameters


def paper_eq4(p, x, x_r, f):
    """The paper's Eq. (4), written out by hand (state in the paper's order)."""
    vp, vs, vu, xp, xs, xu = x
    ap = -(p.c1 * (vp - vs) + p.k1 * (xp - xs)) / p.m_p
    as_ = (p.c1 * (vp - vs) + p.k1 * (xp - xs) - p.c2 * (vs - vu) - p.k2 * (xs - xu) - f) / p.m_s
    au = (p.c2 * (vs - vu) + p.k2 * (xs - xu) - p.k3 * (xu - x_r) + f) / p.m_u
    return np.array([ap, as_, au, vp, vs, vu])


def test_state_derivative_equals_eq4_for_random_states(rng):
    model = VehicleModel()
    ss = model.state_space
    for _ in range(50):
        x = rng.normal(size=6)
        x_r, f = rng.normal(), rng.normal() * 1e3
        np.testing.assert_allclose(ss.A @ x + ss.B * f + ss.E * x_r,
                                   paper_eq4(model.parameters, x, x_r, f), rtol=1e-12, atol=1e-9)


def test_second_order_form_matches_state_space(rng):
    model = VehicleModel(VehicleParameters(c1=123.0, k2=20000.0))
    ss = model.state_space
    for _ in range(10):
        x = rng.normal(size=6)
        x_r, f = rng.normal(), rng.normal()
        qdd = model.second_order_acceleration(x[3:], x[:3], x_r, f)
        np.testing.assert_allclose(qdd, (ss.A @ x + ss.B * f + ss.E * x_r)[:3], rtol=1e-12)


def test_outputs_by_hand(rng):
    model = VehicleModel()
    p = model.parameters
    ss = model.state_space
    x = rng.normal(size=6)
    x_r, f = 0.01, 250.0
    y = ss.C @ x + ss.D * f + ss.F * x_r
    acc = paper_eq4(p, x, x_r, f)
    expected = {
        "passenger_acceleration": acc[0],
        "body_acceleration": acc[1],
        "wheel_acceleration": acc[2],
        "suspension_deflection": x[4] - x[5],
        "tire_deflection": x[5] - x_r,
        "tire_dynamic_load": p.k3 * (x[5] - x_r),
        "seat_deflection": x[3] - x[4],
        "actuator_force": f,
    }
    assert set(expected) == set(OUTPUTS)
    for name, value in expected.items():
        assert y[ss.output_index(name)] == pytest.approx(value, rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("sensor, index", [
    ("wheel_displacement", {5: 1.0}), ("body_displacement", {4: 1.0}),
    ("suspension_deflection", {4: 1.0, 5: -1.0}), ("wheel_velocity", {2: 1.0}),
    ("body_velocity", {1: 1.0}), ("suspension_velocity", {1: 1.0, 2: -1.0}),
])
def test_sensor_rows(sensor, index):
    model = VehicleModel(feedback=DelayedFeedback(g=2.0, sensor=sensor))
    expected = np.zeros(6)
    for i, v in index.items():
        expected[i] = v
    np.testing.assert_array_equal(model.state_space.sensor, expected)
    np.testing.assert_allclose(model.state_space.A_delay,
                               2.0 * np.outer(model.state_space.B, expected))


def test_paper_feedback_enters_body_with_plus_f_on_lhs():
    """Eq. (2) has +f on its left-hand side and Eq. (3) -f: force on body -f, wheel +f."""
    model = VehicleModel()
    p = model.parameters
    b = model.state_space.B
    assert b[1] == pytest.approx(-1.0 / p.m_s) and b[2] == pytest.approx(1.0 / p.m_u)
    assert b[0] == 0.0 and not b[3:].any()
    seat = VehicleModel(feedback=DelayedFeedback(actuator="seat_body")).state_space.B
    assert seat[0] == pytest.approx(-1 / p.m_p) and seat[1] == pytest.approx(1 / p.m_s)
    assert set(ACTUATORS) == {"body_wheel", "seat_body"}


def test_undelayed_closed_loop_equals_characteristic_roots():
    """tau = 0: eig(A + A_delay) are the zeros of det Z(s)."""
    for sensor in SENSORS:
        model = VehicleModel(feedback=DelayedFeedback(g=5000.0, sensor=sensor))
        ss = model.state_space
        eig = np.linalg.eigvals(ss.A + ss.A_delay)
        dets = np.linalg.det(model.characteristic_matrix(eig, delay_factor=np.ones_like(eig)))
        scale = np.prod(np.diag(model.mass_matrix)) * np.abs(eig) ** 6
        assert np.max(np.abs(dets) / scale) < 1e-9


def test_static_stiffness_independent_of_gain():
    """Q(0) = 0: the internal actuator force cannot move the static equilibrium."""
    p = VehicleParameters()
    for g in (0.0, 1e4, -3e4):
        z0 = VehicleModel(p, DelayedFeedback(g=g)).characteristic_matrix(0.0)
        assert np.linalg.det(z0).real == pytest.approx(p.k1 * p.k2 * p.k3, rel=1e-12)


def test_characteristic_matrix_is_affine_in_the_delay_factor(rng):
    model = VehicleModel(feedback=DelayedFeedback(g=7000.0, tau=0.3))
    s = rng.normal(size=4) + 1j * rng.normal(size=4) * 10
    z = model.characteristic_matrix(s)
    expected = model.characteristic_matrix(s, delay_factor=np.exp(-0.3 * s))
    np.testing.assert_allclose(z, expected)


@pytest.mark.parametrize("kwargs, pattern", [
    (dict(tau=-0.1), r"^tau = -0.1 is not allowed: must be >= 0"),
    (dict(tau=float("nan")), r"^tau = nan is not allowed: must be finite"),
    (dict(g=float("inf")), r"^g = inf is not allowed"),
    (dict(sensor="seat"), r"^sensor = 'seat' is not allowed: must be one of"),
    (dict(actuator="roof"), r"^actuator = 'roof' is not allowed"),
])
def test_feedback_validation(kwargs, pattern):
    with pytest.raises(ParameterError, match=pattern):
        DelayedFeedback(**kwargs)


def test_with_feedback_and_passive():
    m = VehicleModel().with_feedback(g=10.0, tau=0.5)
    assert (m.feedback.g, m.feedback.tau) == (10.0, 0.5)
    assert not m.passive().feedback.is_active
    assert DelayedFeedback(sensor="wheel_velocity").gain_unit == "N s/m"


def test_wrong_argument_types_are_parameter_errors():
    with pytest.raises(ParameterError, match="parameters = 'Table 1' is not allowed: must be a VehicleParameters"):
        VehicleModel(parameters="Table 1")
    with pytest.raises(ParameterError, match="feedback = 3.0 is not allowed: must be a DelayedFeedback"):
        VehicleModel(feedback=3.0)


def test_options_are_keyword_only():
    """STYLE.md habit 5: VehicleParameters and DelayedFeedback take names, not positions;
    the outputs of the frequency functions and the window of a result too."""
    from tdsuspension.frequency import harmonic_steady_state, transfer_function
    from tdsuspension.road import HarmonicRoad
    from tdsuspension.simulation import simulate

    with pytest.raises(TypeError):
        VehicleParameters(70.0)
    with pytest.raises(TypeError):
        DelayedFeedback(1000.0, 0.1)
    with pytest.raises(TypeError):
        transfer_function(VehicleModel(), [1.0], ["body_acceleration"])
    with pytest.raises(TypeError):
        harmonic_steady_state(VehicleModel(), 6.6, 0.05, ["body_acceleration"])
    res = simulate(VehicleModel(), HarmonicRoad(), duration=0.01)
    with pytest.raises(TypeError):
        res.window(0.0, 0.005)
    assert res.window(settle=0.0, until=0.005).sum() == 6


# ---------------------------------------------------------------- the earlier import path
@pytest.mark.parametrize("name, home", [
    ("VehicleModel", "tdsuspension.paper.vehicle"), ("DelayedFeedback", "tdsuspension.paper.vehicle"),
    ("StateSpace", "tdsuspension.paper.vehicle"), ("SENSORS", "tdsuspension.models.paper"),
    ("ACTUATORS", "tdsuspension.models.paper"), ("OUTPUTS", "tdsuspension.models.paper"),
    ("STATE_NAMES", "tdsuspension.models.paper"), ("check_gain", "tdsuspension._validation"),
    ("check_delay", "tdsuspension._validation"), ("VehicleParameters", "tdsuspension.paper.parameters")])
def test_the_earlier_model_module_warns_names_the_new_home_and_still_works(name, home):
    import importlib

    import tdsuspension.model as old

    with pytest.warns(DeprecationWarning, match=rf"tdsuspension\.model\.{name} is deprecated.*use {home}\.{name}") as caught:
        value = getattr(old, name)
    assert [w.filename for w in caught] == [__file__]
    assert value is getattr(importlib.import_module(home), name)
    with pytest.warns(DeprecationWarning, match=rf"tdsuspension\.model\.{name}"):
        exec(f"from tdsuspension.model import {name}", {})   # the import statement warns too
    with pytest.raises(AttributeError, match="no_such_name"):
        old.no_such_name


def test_the_vehicle_model_from_the_earlier_path_is_the_same_model():
    import tdsuspension.model as old

    with pytest.warns(DeprecationWarning):
        model = old.VehicleModel().with_feedback(g=18815.1535, tau=0.868044)
    assert isinstance(model, VehicleModel)
    assert np.array_equal(model.state_space.A_delay, VehicleModel().with_feedback(g=18815.1535, tau=0.868044)
                          .state_space.A_delay)


def test_the_sensor_rows_are_the_presets_sensor_expressions():
    """The rows (d, v) of :data:`SENSORS` are what the preset's sensor expressions read, each
    built independently: the plant's sensor row in the state order [v; d]."""
    from tdsuspension.models.paper import PAPER_SENSORS, paper_channel, seat_quarter_car

    assert set(SENSORS) == set(PAPER_SENSORS)
    for name, (d, v) in SENSORS.items():
        plant = seat_quarter_car(channel=paper_channel(sensor=name))
        assert np.array_equal(plant.matrices.sensors[0], np.array(v + d)), name


def test_the_model_takes_the_presets_record_as_the_same_vehicle_parameters():
    from tdsuspension.models.paper import SeatQuarterCarParameters, paper_parameters, seat_quarter_car

    record = paper_parameters(seat_quarter_car(VehicleParameters(c2=1234.0)))
    assert type(record) is SeatQuarterCarParameters and record.c2 == 1234.0
    model = VehicleModel(parameters=record)
    assert type(model.parameters) is VehicleParameters and model.parameters == VehicleParameters(c2=1234.0)
    assert model.plant == VehicleParameters(c2=1234.0).to_plant()
