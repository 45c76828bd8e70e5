"""The exact characteristic quasi-polynomial P(s) + Q(s) e^{-s tau}."""

import dataclasses
import json
from fractions import Fraction

import numpy as np
import pytest
import sympy as sp

from tdsuspension import ParameterError
from tdsuspension.paper.vehicle import VehicleModel
from tdsuspension.paper.parameters import VehicleParameters
from tdsuspension._json import dumps
from tdsuspension.models.paper import ACTUATORS, SENSORS
from tdsuspension.stability import (
    CharacteristicQuasiPolynomial,
    characteristic_quasi_polynomial,
    feedback_characteristic,
    symbolic_characteristic,
)

CHANNELS = [(s, a) for s in SENSORS for a in ACTUATORS]


def _sympy_reference(params: VehicleParameters, sensor: str, actuator: str):
    """det(M s^2 + C s + K - g E b (d + s v)^T) / det M with sympy, E = e^{-s tau}."""
    s, g, e = sp.symbols("s g E")
    r = lambda x: sp.Rational(repr(float(x)))  # noqa: E731
    mp, ms, mu = r(params.m_p), r(params.m_s), r(params.m_u)
    k1, k2, k3, c1, c2 = map(r, (params.k1, params.k2, params.k3, params.c1, params.c2))
    m = sp.diag(mp, ms, mu)
    c = sp.Matrix([[c1, -c1, 0], [-c1, c1 + c2, -c2], [0, -c2, c2]])
    k = sp.Matrix([[k1, -k1, 0], [-k1, k1 + k2, -k2], [0, -k2, k2 + k3]])
    d_row, v_row = SENSORS[sensor]
    b = sp.Matrix([sp.nsimplify(x) for x in ACTUATORS[actuator]])
    sensor_row = sp.Matrix([[sp.nsimplify(d_row[i]) + s * sp.nsimplify(v_row[i]) for i in range(3)]])
    det = sp.expand((m * s**2 + c * s + k - g * e * b * sensor_row).det() / (mp * ms * mu))
    p = sp.Poly(det.subs(e, 0), s)
    q = sp.Poly(sp.expand(det.coeff(e, 1) / g), s)
    return p, q


def _as_sympy(coefficients, symbol):
    return sp.Poly(sum(sp.Rational(Fraction(c).numerator, Fraction(c).denominator) * symbol**k
                       for k, c in enumerate(coefficients)) or 0, symbol)


@pytest.mark.parametrize("sensor, actuator", CHANNELS)
def test_p_and_q_equal_an_independent_sympy_determinant(sensor, actuator):
    params = VehicleParameters(c2=1234.5, m_s=321.0)
    fc = feedback_characteristic(params, sensor=sensor, actuator=actuator)
    p_ref, q_ref = _sympy_reference(params, sensor, actuator)
    s = p_ref.gens[0]
    assert _as_sympy(fc.p, s) == p_ref
    assert _as_sympy(fc.q_per_gain, s) == q_ref


@pytest.mark.parametrize("sensor, actuator", CHANNELS)
def test_quasi_polynomial_is_the_determinant_of_the_model_matrix(sensor, actuator, rng):
    model = VehicleModel().with_feedback(g=-23456.7, tau=0.4, sensor=sensor, actuator=actuator)
    d = characteristic_quasi_polynomial(model)
    s = rng.normal(size=6) * 5 + 1j * rng.normal(size=6) * 40
    delay = rng.normal(size=6) + 1j * rng.normal(size=6)
    z = model.characteristic_matrix(s, delay)
    det = np.linalg.det(z) / np.prod(np.diag(model.mass_matrix))
    np.testing.assert_allclose(d.P(s) + d.Q(s) * delay, det, rtol=1e-12)
    # and with the model's own delay factor
    np.testing.assert_allclose(d(s, 0.4), np.linalg.det(model.characteristic_matrix(s))
                               / np.prod(np.diag(model.mass_matrix)), rtol=1e-12)


def test_paper_loop_degrees_and_double_root_of_q_at_zero():
    p = VehicleParameters()
    fc = feedback_characteristic(p)
    assert len(fc.p) - 1 == 6 and fc.p[-1] == 1            # monic, degree 6
    assert len(fc.q_per_gain) - 1 == 4                     # degree 4
    assert fc.q_per_gain[0] == 0 and fc.q_per_gain[1] == 0 and fc.q_per_gain[2] != 0
    # P(0) = det K / det M = k1 k2 k3 / (m_p m_s m_u)
    assert fc.p[0] == Fraction(8000 * 16000 * 190000, 70 * 345 * 405) * 10
    # the closed form of the module docstring
    mp, ms, mu, k1, c1 = Fraction(70), Fraction(345), Fraction(81, 2), Fraction(8000), Fraction(800)
    expected = (0, 0, -k1 * (1 + ms / mp) / (ms * mu), -c1 * (1 + ms / mp) / (ms * mu), -1 / mu)
    assert fc.q_per_gain == expected


def test_velocity_sensors_give_degree_five_and_a_retarded_equation():
    for sensor in ("wheel_velocity", "body_velocity", "suspension_velocity"):
        fc = feedback_characteristic(sensor=sensor, actuator="body_wheel")
        assert len(fc.q_per_gain) - 1 == 5 < len(fc.p) - 1


def test_neutral_type_is_refused_with_a_reason():
    with pytest.raises(ParameterError, match="neutral") as info:
        CharacteristicQuasiPolynomial(p=(1, 2, 1), q=(0, 0, 3))
    assert "deg Q = 2 >= deg P = 2" in str(info.value)
    with pytest.raises(ParameterError, match="degree >= 1"):
        CharacteristicQuasiPolynomial(p=(3,), q=())
    with pytest.raises(ParameterError, match="finite"):
        CharacteristicQuasiPolynomial(p=(1, float("nan")), q=())


def test_floats_are_read_as_the_decimal_the_user_typed():
    fc = feedback_characteristic(dataclasses.replace(VehicleParameters(), c2=0.1))
    p_ref, _ = _sympy_reference(dataclasses.replace(VehicleParameters(), c2=0.1),
                                "wheel_displacement", "body_wheel")
    assert _as_sympy(fc.p, p_ref.gens[0]) == p_ref
    assert all(Fraction(c).denominator < 10**12 for c in fc.p)


def test_normalised_form_equals_the_dimensionless_equations_6_to_8():
    """T^6 P(s*/T) from the dimensional matrices = the symbolic Eq. (6)-(8) (with sqrt(kappa1))."""
    params = VehicleParameters()
    g = 18815.1535
    fc = feedback_characteristic(params)
    p_star, q_star = fc.at_gain(g).normalized(fc.time_scale())
    p_sym, q_sym, symbols = symbolic_characteristic()
    groups = params.nondimensional()
    subs = {symbols[name]: getattr(groups, name) for name in
            ("zeta1", "zeta2", "gamma1", "gamma2", "kappa1", "kappa2")}
    subs[symbols["g1"]] = g / params.k1
    for exact_poly, symbolic in ((p_star, p_sym), (q_star, q_sym)):
        a = [float(c) for c in exact_poly.all_coeffs()]
        b = [float(symbolic.as_expr().subs(subs).expand().coeff(symbolic.gens[0], k))
             for k in range(len(a) - 1, -1, -1)]
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12)
    # the erratum: dropping sqrt(kappa1) (the printed Eq. 7-8) gives a different a1
    a1 = p_sym.as_expr().coeff(p_sym.gens[0], 5)
    printed = (symbols["zeta1"] * (1 + symbols["gamma1"])
               + symbols["zeta2"] * (symbols["gamma1"] + symbols["gamma2"]))
    assert sp.simplify(a1 - printed) != 0
    assert sp.simplify(a1.subs(symbols["kappa1"], 1) - printed) == 0


def test_normalised_form_is_exact_when_the_time_scale_is_rational():
    params = VehicleParameters(m_p=80.0, k1=8000.0)       # T = 0.1 s
    fc = feedback_characteristic(params)
    assert fc.time_scale() == sp.Rational(1, 10)
    p_star, q_star = fc.at_gain(1000.0).normalized(fc.time_scale())
    for k, c in enumerate(reversed(p_star.all_coeffs())):
        assert c == sp.Rational(Fraction(fc.p[k]).numerator, Fraction(fc.p[k]).denominator) \
            * sp.Rational(1, 10) ** (6 - k)
    assert p_star.LC() == 1 and q_star.degree() == 4


def test_to_dict_is_json_and_describe_is_text():
    d = characteristic_quasi_polynomial(VehicleModel().with_feedback(g=1000.0))
    out = json.loads(dumps(d.to_dict()))
    assert out["degree_P"] == 6 and out["degree_Q"] == 4
    assert Fraction(out["P_exact"][-1]) == 1
    assert d.describe().startswith("P(s) = s^6")


def test_derivative_matches_a_finite_difference():
    d = characteristic_quasi_polynomial(VehicleModel().with_feedback(g=-5e4))
    s0, h = 1.3 + 20j, 1e-6
    numeric = (d(s0 + h, 0.3) - d(s0 - h, 0.3)) / (2 * h)
    assert abs(d.derivative(s0, 0.3) - numeric) <= 1e-7 * abs(numeric)


def test_unknown_channel_is_a_parameter_error():
    with pytest.raises(ParameterError, match="sensor = 'seat'"):
        feedback_characteristic(sensor="seat")
