import math

import numpy as np
import pytest

from tdsuspension import ParameterError
from tdsuspension.paper import VehicleModel, VehicleParameters
from tdsuspension.paper.parameters import c2_from_zeta2, parse_assignments

TABLE_1 = dict(m_p=70, m_s=345, m_u=40.5, k1=8000, k2=16000, k3=190000, c1=800, c2=1500)


def test_defaults_are_table_1():
    assert VehicleParameters().to_dict() == {k: float(v) for k, v in TABLE_1.items()}


@pytest.mark.parametrize("name", ["m_p", "m_s", "m_u", "k1", "k2", "k3"])
@pytest.mark.parametrize("value", [0.0, -1.0])
def test_masses_and_stiffnesses_must_be_positive(name, value):
    with pytest.raises(ParameterError, match=rf"^{name} = {value!r} is not allowed: must be > 0"):
        VehicleParameters(**{name: value})


@pytest.mark.parametrize("name", ["c1", "c2"])
def test_dampings_may_be_zero_not_negative(name):
    assert getattr(VehicleParameters(**{name: 0.0}), name) == 0.0
    with pytest.raises(ParameterError, match=rf"^{name} = -5.0 .*>= 0"):
        VehicleParameters(**{name: -5.0})


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf, "70", True, None])
def test_non_finite_or_non_numbers_rejected(value):
    with pytest.raises(ParameterError, match=r"^m_p = .* is not allowed"):
        VehicleParameters(m_p=value)


def test_values_are_stored_as_float():
    p = VehicleParameters(m_p=np.int64(80))
    assert type(p.m_p) is float and p.m_p == 80.0


def test_frozen():
    with pytest.raises(AttributeError):
        VehicleParameters().m_p = 3.0


def test_overrides_from_mapping_and_assignments():
    p = VehicleParameters().with_overrides(["c2=500", "k1 = 9000"])
    assert (p.c2, p.k1, p.m_p) == (500.0, 9000.0, 70.0)
    assert VehicleParameters().with_overrides({"m_s": 300}).m_s == 300.0


@pytest.mark.parametrize("item, pattern", [
    ("foo=1", r"parameter 'foo' is not allowed: must be one of m_p, .*c2"),
    ("c2", r"must be NAME=VALUE"),
    ("c2=abc", r"c2 = 'abc' is not allowed: must be a real number"),
    ("=3", r"must be NAME=VALUE"),
])
def test_bad_assignments(item, pattern):
    with pytest.raises(ParameterError, match=pattern):
        VehicleParameters().with_overrides([item])


def test_parse_assignments_later_wins():
    assert parse_assignments(["c2=1", "c2=2"]) == {"c2": 2.0}


def test_toml_flat_and_table(tmp_path):
    flat = tmp_path / "flat.toml"
    flat.write_text("m_p = 80\nc2 = 1200.5\n")
    table = tmp_path / "table.toml"
    table.write_text("[vehicle]\nm_p = 80\nc2 = 1200.5\n")
    for path in (flat, table):
        p = VehicleParameters.from_toml(path)
        assert (p.m_p, p.c2, p.k3) == (80.0, 1200.5, 190000.0)


@pytest.mark.parametrize("text, pattern", [
    ("m_p = 80\nmass = 3\n", r"parameter 'mass' is not allowed"),
    ("[vehicle]\nm_p = 1\n[other]\nx = 1\n", r"key 'other' is not allowed"),
    ("m_p = = 3\n", r"not valid TOML"),
    ("m_p = -3\n", r"m_p = -3 is not allowed: must be > 0"),
    ("m_p = 'heavy'\n", r"m_p = 'heavy' is not allowed: must be a real number"),
    ("vehicle = 3\n", r"must be a table"),
])
def test_toml_errors(tmp_path, text, pattern):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ParameterError, match=pattern):
        VehicleParameters.from_toml(path)


def test_toml_missing_file(tmp_path):
    with pytest.raises(ParameterError, match=r"--params = .*cannot read the file"):
        VehicleParameters.from_toml(tmp_path / "nope.toml")


def test_nondimensional_groups_by_hand():
    g = VehicleParameters().nondimensional()
    assert g.zeta1 == pytest.approx(800 / math.sqrt(70 * 8000))
    assert g.zeta2 == pytest.approx(1500 / math.sqrt(70 * 16000))
    assert g.gamma1 == pytest.approx(70 / 345)
    assert g.gamma2 == pytest.approx(70 / 40.5)
    assert g.kappa1 == pytest.approx(2.0)
    assert g.kappa2 == pytest.approx(23.75)
    assert g.time_scale == pytest.approx(math.sqrt(70 / 8000))
    assert VehicleParameters().g1_from_gain(-33108.8) == pytest.approx(-4.1386, abs=1e-4)
    p = VehicleParameters()
    assert c2_from_zeta2(p, g.zeta2) == pytest.approx(p.c2)


def _dimensionless_matrices(n):
    """C* and K* of Eq. (6)-(8) (with the sqrt(kappa1) correction), written out by hand."""
    z1, z2, g1, g2, k1, k2 = (n.zeta1, n.suspension_damping, n.gamma1, n.gamma2, n.kappa1, n.kappa2)
    c_star = np.array([[z1, -z1, 0], [-g1 * z1, g1 * (z1 + z2), -g1 * z2], [0, -g2 * z2, g2 * z2]])
    k_star = np.array([[1, -1, 0], [-g1, g1 * (1 + k1), -g1 * k1], [0, -g2 * k1, g2 * (k1 + k2)]])
    return c_star, k_star


def test_dimensionless_equations_have_the_scaled_spectrum(rng):
    """Eq. (6)-(8) (with the sqrt(kappa1) correction) in t* = t/T have eigenvalues lambda*T."""
    for _ in range(5):
        p = VehicleParameters(**{k: v * rng.uniform(0.5, 2.0) for k, v in TABLE_1.items()})
        n = p.nondimensional()
        c_star, k_star = _dimensionless_matrices(n)
        a_star = np.block([[-c_star, -k_star], [np.eye(3), np.zeros((3, 3))]])
        dimensionless = np.sort_complex(np.linalg.eigvals(a_star))
        dimensional = np.sort_complex(np.linalg.eigvals(VehicleModel(p).state_space.A) * n.time_scale)
        np.testing.assert_allclose(dimensionless, dimensional, rtol=1e-9)


def test_dimensionless_feedback_groups_give_the_scaled_delayed_roots(rng):
    """g1 = g/k1 and tau* = tau/T: the delayed loop's rightmost root s (spectral method, in
    1/s) satisfies the dimensionless characteristic equation of Eq. (6)-(8) at s* = s T."""
    from tdsuspension.stability import rightmost_roots

    for g, tau in ((18815.15, 0.868), (-33108.8, 0.992), (-1.1e5, 0.03)):
        p = VehicleParameters(**{k: v * rng.uniform(0.7, 1.4) for k, v in TABLE_1.items()})
        n = p.nondimensional(g=g, tau=tau)
        assert n.g1 == pytest.approx(g / p.k1) and n.tau_star == pytest.approx(tau / n.time_scale)
        c_star, k_star = _dimensionless_matrices(n)
        b_star = np.outer([0.0, -n.gamma1, n.gamma2], [0.0, 0.0, 1.0]) * n.g1   # f / (m_i k1 / m_p)
        s = complex(rightmost_roots(VehicleModel(p).with_feedback(g=g, tau=tau)).rightmost) * n.time_scale
        char = s * s * np.eye(3) + s * c_star + k_star - np.exp(-s * n.tau_star) * b_star
        scale = np.linalg.det(abs(s) ** 2 * np.eye(3) + abs(s) * np.abs(c_star) + np.abs(k_star))
        assert abs(np.linalg.det(char)) < 1e-8 * scale
    assert VehicleParameters().nondimensional().g1 == 0.0
    with pytest.raises(ParameterError, match=r"^tau = -1.0 is not allowed: must be >= 0"):
        VehicleParameters().nondimensional(tau=-1.0)


def test_a_model_file_given_as_params_is_named_as_such(tmp_path):
    from tdsuspension.models import quarter_car
    from tdsuspension.plant import model_to_toml

    path = tmp_path / "car.toml"
    path.write_text(model_to_toml(quarter_car()))
    with pytest.raises(ParameterError, match=r"--params = '.*car.toml' is not allowed: it is a model file"):
        VehicleParameters.from_toml(path)
    # every command reads a model file with --model: the message says so, not "models and modes"
    with pytest.raises(ParameterError, match=r"give it as --model '.*car.toml' instead") as caught:
        VehicleParameters.from_toml(path)
    assert "models and modes" not in str(caught.value)


# ---------------------------------------------------------------- the earlier import path
@pytest.mark.parametrize("name, home", [
    ("VehicleParameters", "tdsuspension.paper.parameters"), ("NondimensionalGroups", "tdsuspension.paper.parameters"),
    ("c2_from_zeta2", "tdsuspension.paper.parameters"), ("GRAVITY", "tdsuspension.plant"),
    ("parse_assignments", "tdsuspension.paper.parameters")])
def test_the_earlier_parameters_module_warns_names_the_new_home_and_still_works(name, home):
    import importlib

    import tdsuspension.parameters as old

    with pytest.warns(DeprecationWarning, match=rf"tdsuspension\.parameters\.{name} is deprecated.*use {home}\.{name}"):
        value = getattr(old, name)
    assert value is getattr(importlib.import_module(home), name)
    with pytest.raises(AttributeError, match="no_such_name"):
        old.no_such_name


def test_gravity_is_defined_once():
    import tdsuspension.paper.parameters as paper_parameters
    import tdsuspension.plant as plant

    assert paper_parameters.GRAVITY is plant.GRAVITY == 9.81
    assert VehicleParameters().static_tire_load == pytest.approx((70.0 + 345.0 + 40.5) * 9.81, rel=1e-15)


def test_table_1_is_the_presets_record_with_the_papers_quantities():
    from tdsuspension.models import seat_quarter_car
    from tdsuspension.models.paper import SeatQuarterCarParameters
    from tdsuspension.paper import PAPER_TABLE1

    assert PAPER_TABLE1 == VehicleParameters() and isinstance(PAPER_TABLE1, SeatQuarterCarParameters)
    assert PAPER_TABLE1.to_dict() == SeatQuarterCarParameters().to_dict() == {k: float(v) for k, v in TABLE_1.items()}
    assert PAPER_TABLE1.to_plant() == seat_quarter_car()
    p = VehicleParameters(m_p=80.0, c2=900.0)
    values = p.to_plant().parameters()
    assert (values["passenger"], values["c2"], values["k3"]) == (80.0, 900.0, 190000.0)
    with pytest.raises(ParameterError, match="m_p"):
        SeatQuarterCarParameters(m_p=-1.0)
