"""The model library, model files and ``tdsuspension models``."""

from __future__ import annotations

import json

import numpy as np
import pytest

from cli_helpers import assert_one_line_error, run_cli, run_json
from plant_helpers import quarter_car_model_file
from tdsuspension.paper import VehicleModel
from tdsuspension.errors import ParameterError
from tdsuspension.models import PRESETS, load_model, seat_quarter_car
from tdsuspension.plant import model_to_toml, parse_model, read_model

#: The paper's model written by hand in the chain form of a model file.
PAPER_MODEL_FILE = """\
format = 1
name = "paper-by-hand"
[[mass]]
name = "passenger"
mass = 70.0
[[mass]]
name = "body"
mass = 345.0
[[mass]]
name = "wheel"
mass = 40.5
[[spring]]
name = "k1"
between = ["passenger", "body"]
stiffness = 8000.0
[[damper]]
name = "c1"
between = ["body", "passenger"]
damping = 800.0
[[spring]]
name = "k2"
between = ["body", "wheel"]
stiffness = 16000.0
[[damper]]
name = "c2"
between = ["body", "wheel"]
damping = 1500.0
[[spring]]
name = "k3"
between = ["road", "wheel"]
stiffness = 190000.0
[[actuator]]
name = "suspension"
on = "wheel"
reaction = "body"
[[feedback]]
actuator = "suspension"
sensor = "wheel.displacement"
gain = 18815.15
delay = 0.868
"""

#: The issue's quarter-car example.
QUARTER_CAR_FILE = quarter_car_model_file()


def test_the_paper_written_as_a_model_file_gives_the_preset():
    from test_plant import hand_written

    from tdsuspension.paper import VehicleParameters

    plant = parse_model(PAPER_MODEL_FILE)
    ref = hand_written(VehicleParameters(), "wheel_displacement", "body_wheel", 18815.15)
    m = plant.matrices
    np.testing.assert_array_equal(m.A, seat_quarter_car().matrices.A)
    np.testing.assert_allclose(m.A, ref["A"], rtol=1e-12, atol=0)
    np.testing.assert_allclose(m.B_x[:, 0], ref["B"], rtol=1e-12, atol=0)
    np.testing.assert_allclose(m.E[:, 0], ref["E"], rtol=1e-12, atol=0)
    np.testing.assert_allclose(plant.delayed_matrices()[0], ref["A_delay"], rtol=1e-12, atol=0)
    assert plant.channels[0].name == "suspension" and plant.channels[0].delay == 0.868


def test_the_issue_quarter_car_example_reads():
    plant = parse_model(QUARTER_CAR_FILE)
    assert plant.dof_names == ("body", "wheel")
    assert plant.channels[0].gain == 18815.15
    np.testing.assert_array_equal(plant.matrices.A, load_model("quarter-car").matrices.A)


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_every_preset_round_trips_through_its_model_file(name, tmp_path):
    plant = PRESETS[name]()
    path = tmp_path / f"{name}.toml"
    path.write_text(model_to_toml(plant))
    again = read_model(path)
    assert again == plant
    for field in ("M", "C", "K", "A", "B_x", "E", "C_y", "D_y", "F_y", "sensors"):
        np.testing.assert_array_equal(getattr(again.matrices, field), getattr(plant.matrices, field))


@pytest.mark.parametrize("text, fragment", [
    ("format = 2\n[[mass]]\nname='a'\nmass=1.0", "format = 2"),
    ("[[mass]]\nname='a'\nmass=1.0\nmas=2", "key 'mas' is not allowed"),
    ("[[mass]]\nname='a'\nmass=1.0\n[[spring]]\nbetween=['a','b']\nstiffness=1.0", "'b' is not allowed"),
    ("[[mass]]\nname='a'\nmass=1.0\n[[mass]]\nname='b'\nmass=1.0\n[[spring]]\nbetween=['a','road']\n"
     "stiffness=1.0\n[[damper]]\nbetween=['a','b']\ndamping=1.0", "no spring path"),
    ("[[mass]]\nname='a'\nmass=1.0\n[[mass]]\nname='a'\nmass=1.0\n[[spring]]\nbetween=['a','road']\n"
     "stiffness=1.0", "already used"),
    ("[[mass]]\nname='a'\nmass=0.0\n[[spring]]\nbetween=['a','road']\nstiffness=1.0", "[[mass]] 1 (a)"),
    ("[[body]]\nname='b'\nmass=1.0\npitch_inertia=1.0\n[[spring]]\nbetween=['b','road']\nstiffness=1.0",
     "free rigid-body mode"),
    ("[[mass]]\nname='a'\nmass=1.0\n[[spring]]\nbetween=['a','road']\nstiffness=1.0\n[[actuator]]\n"
     "name='u'\non='a'\n[[feedback]]\nactuator='v'\nsensor='a.velocity'", "actuator = 'v'"),
    ("[[mass]]\nname='a'\nmass=1.0\n[[spring]]\nbetween=['a','road']\nstiffness=1.0\n[[actuator]]\n"
     "name='u'\non='a'\n[[feedback]]\nactuator='u'\nsensor='a.speed'", "cannot read it"),
    ("[[mass]]\nname='a'\nmass=1.0\n[[spring]]\nbetween=['a','road']\nstiffness=1.0\n[[actuator]]\n"
     "name='u'\non='a'\n[[feedback]]\nactuator='u'", "key 'sensor' is missing"),
    ("mass = 3", "write each one as a [[mass]] table"),
    ("[[mass]]\nname='a'\nmass='heavy'\n[[spring]]\nbetween=['a','road']\nstiffness=1.0", "must be a real number"),
    ("[[mass]\n", "not valid TOML"),
])
def test_bad_model_files_name_the_entry(text, fragment):
    with pytest.raises(ParameterError) as info:
        parse_model(text, label="car.toml")
    assert fragment in str(info.value)


def test_a_byte_order_mark_is_accepted():
    plant = parse_model("\ufeff" + QUARTER_CAR_FILE)
    assert plant.name == "my-quarter-car"


def test_models_cli_lists_describes_and_exports(tmp_path):
    listing = run_json("models")
    assert [m["name"] for m in listing["models"]] == list(PRESETS)
    for m in listing["models"]:
        assert m["source"] and m["degrees_of_freedom"] and m["objective"]
    info = run_json("models", "--model", "half-car", "--set", "k_front=20000")
    assert info["parameters"]["k_front"] == 20000.0
    assert [m["dominant"] for m in info["modes"]][:2] == ["body", "body_pitch"]
    proc = run_cli("models", "--export", "full-car")
    assert proc.returncode == 0, proc.stderr
    path = tmp_path / "car.toml"
    path.write_text(proc.stdout)
    assert read_model(path) == PRESETS["full-car"]()
    described = run_json("models", "--model", str(path))
    assert described["name"] == "full-car"


@pytest.mark.parametrize("args, fragment", [
    (("models", "--model", "bus"), "--model = 'bus'"),
    (("models", "--export", "bus"), "--export = 'bus'"),
    (("models", "--model", "half-car", "--set", "k9=1"), "'k9' is not allowed"),
    (("models", "--model", "missing.toml"), "--model = 'missing.toml'"),
    (("models", "--set", "k2=1"), "--set is not allowed without --model"),
])
def test_models_cli_bad_input(args, fragment):
    assert_one_line_error(run_cli(*args), fragment)


def test_paper_preset_json_is_plain():
    text = json.dumps(seat_quarter_car().to_dict(), allow_nan=False)
    assert "passenger" in text


def test_modes_cli_quarter_car_closed_form_and_closed_loop():
    import math

    from tdsuspension.paper import VehicleParameters

    p = VehicleParameters()
    out = run_json("modes", "--model", "quarter-car", "--set", "k2=20000")
    k2 = 20000.0
    a, b, c = p.m_s * p.m_u, -(p.m_s * (k2 + p.k3) + p.m_u * k2), k2 * p.k3
    roots = sorted(((-b - math.sqrt(b * b - 4 * a * c)) / (2 * a), (-b + math.sqrt(b * b - 4 * a * c)) / (2 * a)))
    assert [m["omega_rad_s"] for m in out["undamped"]] == pytest.approx(np.sqrt(roots), rel=1e-12)
    closed = run_json("modes", "--g", "12000", "--tau", "0.3", "--closed-loop")
    ss = VehicleModel().with_feedback(g=12000.0, tau=0.3).state_space
    expected = np.linalg.eigvals(ss.A + ss.A_delay)
    ours = [complex(m["eigenvalue"]["real"], m["eigenvalue"]["imag"]) for m in closed["damped"]]
    for value in ours:
        assert np.min(np.abs(expected - value)) < 1e-9 * abs(value)


def test_modes_cli_refuses_g_on_a_model_with_several_channels():
    assert_one_line_error(run_cli("modes", "--model", "full-car", "--g", "100"), "--g/--tau are not allowed",
                          "4 delayed channels")


@pytest.mark.parametrize("args, fragment", [
    (("modes", "--set", "k2=-1"), "--set k2 = -1 is not allowed: must be > 0"),
    (("modes", "--set", "k2=1e999"), "--set k2 = 1e999 is not allowed"),
    (("modes", "--model", "quarter-car", "--set", "m_s=nan"), "--set m_s = nan is not allowed"),
    (("models", "--export", "half-car", "--set", "body=0"), "--set body = 0 is not allowed"),
    (("modes", "--g", "1e999"), "--g = 1e999 is not allowed"),
    (("modes", "--g", "nan"), "--g = nan is not allowed"),
    (("modes", "--tau", "-1"), "--tau = -1 is not allowed: must be >= 0"),
])
def test_model_options_name_the_option_and_the_value_as_typed(args, fragment):
    assert_one_line_error(run_cli(*args), fragment)


def test_modes_cli_reports_an_unstable_delay_free_loop_with_exit_1():
    # wheel-displacement feedback of 1e8 N/m with no delay: det(K - g b d^T) < 0 makes the
    # static characteristic negative, so a real eigenvalue lies right of the axis
    proc = run_cli("modes", "--model", "quarter-car", "--g", "1e8", "--closed-loop", "--json")
    assert proc.returncode == 1, proc.stderr
    out = json.loads(proc.stdout)
    assert out["stable"] is False and out["rightmost_root"]["real"] > 0
    plant = load_model("quarter-car").with_channel("suspension", gain=1e8)
    m = plant.matrices
    expected = np.linalg.eigvals(m.A + plant.delayed_matrices()[0])
    assert out["rightmost_root"]["real"] == pytest.approx(float(np.max(expected.real)), rel=1e-9)
    text = run_cli("modes", "--model", "quarter-car", "--g", "1e8", "--closed-loop")
    assert text.returncode == 1 and "UNSTABLE" in text.stdout and "real root" in text.stdout
    assert run_json("modes", "--model", "quarter-car")["stable"] is True


# ------------------------------------------------------------------ where the numbers come from
@pytest.mark.parametrize("name", sorted(PRESETS))
def test_every_preset_value_says_where_it_comes_from(name):
    """Every parameter (and, on a vehicle with a rigid body, every position) has a provenance
    that begins with source:, derived: or assumed:."""
    plant = PRESETS[name]()
    provenance = dict(plant.provenance)
    names = list(plant.parameters()) + (list(plant.position_names()) if plant.bodies else [])
    for value in names:
        assert value in provenance, value
        kind, _, text = provenance[value].partition(": ")
        assert kind in ("source", "derived", "assumed") and text.strip(), (value, provenance[value])


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_every_preset_has_a_full_citation(name):
    from tdsuspension.models import PRESET_REFERENCES

    plant = PRESETS[name]()
    references = PRESET_REFERENCES[name]
    assert references
    for ref in references:
        assert len(ref.authors) >= 1 and all(a.strip() for a in ref.authors)
        assert ref.title.strip() and ref.venue.strip() and ref.pages.strip() and ref.checked.strip()
        assert 1900 < ref.year < 2100
        assert ref.citation() in plant.source
    cited = {ref.authors[0].split()[-1] for ref in references}
    for text in dict(plant.provenance).values():
        if text.startswith("source:"):
            assert any(author in text for author in cited), text


def test_the_citations_of_the_presets():
    from tdsuspension.models import PRESET_REFERENCES

    full = PRESET_REFERENCES["full-car"][0]
    assert full.authors == ("S. Ikenaga", "F. L. Lewis", "J. Campos", "L. Davis")
    assert (full.year, full.pages) == (2000, "pp. 4019-4024") and "American Control Conference" in full.venue
    half = PRESET_REFERENCES["half-car"][0]
    assert half.authors == ("H. Chen", "K.-H. Guo") and (half.year, half.pages) == (2005, "pp. 412-421")
    assert "13(3)" in half.venue
    paper = PRESET_REFERENCES["seat-quarter-car"][0]
    assert paper.doi == "10.3390/app11209426" and paper.authors == ("K. Wu", "C. Ren", "Y. Chen")


def test_the_full_cars_track_is_marked_assumed_and_the_rest_sourced():
    provenance = dict(PRESETS["full-car"]().provenance)
    assert all(provenance[f"{c}_corner.y"].startswith("assumed:") for c in
               ("front_left", "front_right", "rear_left", "rear_right"))
    assert provenance["front_left_corner.x"].startswith("source:")
    assert provenance["body.roll_inertia"].startswith("source:")
    seat = dict(PRESETS["full-car-seat"]().provenance)
    assert seat["passenger"].startswith("source:") and seat["passenger.x"].startswith("assumed:")


def test_changed_values_are_marked_given():
    from tdsuspension.paper import VehicleParameters

    changed = PRESETS["half-car"]().with_values(["k_front=20000"])
    assert dict(changed.provenance)["k_front"] == "given: --set k_front=20000"
    assert dict(changed.provenance)["k_rear"].startswith("source:")
    aliased = seat_quarter_car().with_values({"m_p": 80.0}, source="study")
    assert dict(aliased.provenance)["passenger"] == "given: study: m_p = 80.0"
    built = seat_quarter_car(VehicleParameters(k2=20000.0))
    assert dict(built.provenance)["k2"] == "given: parameters k2=20000.0"
    assert dict(built.provenance)["k1"].startswith("source: Wu, Ren and Chen (2021), Table 1")


@pytest.mark.parametrize("provenance, fragment", [
    ({"k9": "source: x"}, "provenance 'k9' is not allowed: no parameter or position"),
    ({"k2": "from the paper"}, "must begin with one of source:, derived:, assumed:, given:"),
    ({"k2": "source:   "}, "must begin with one of"),
    ({"k2": 3.0}, "provenance 'k2' = 3.0 is not allowed"),
])
def test_bad_provenance_is_refused(provenance, fragment):
    import dataclasses

    with pytest.raises(ParameterError, match=fragment.replace("(", r"\(").replace(")", r"\)")):
        dataclasses.replace(load_model("quarter-car"), provenance=provenance)


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_provenance_round_trips_through_the_model_file(name):
    plant = PRESETS[name]()
    again = parse_model(model_to_toml(plant), label=f"{name}.toml")
    assert again.provenance == plant.provenance


def test_a_model_file_with_bad_provenance_names_the_file():
    with pytest.raises(ParameterError, match=r"car.toml: provenance 'k9' is not allowed"):
        parse_model(QUARTER_CAR_FILE + '\n[provenance]\nk9 = "source: x"\n', label="car.toml")
    with pytest.raises(ParameterError, match=r"car.toml: provenance is not allowed as given"):
        parse_model('provenance = 3\n' + QUARTER_CAR_FILE, label="car.toml")


def test_models_cli_shows_provenance_and_references():
    info = run_json("models", "--model", "full-car")
    assert info["provenance"]["front_left_corner.y"].startswith("assumed: half-track 0.761 m")
    [ref] = info["references"]
    assert ref["authors"][0] == "S. Ikenaga" and ref["pages"] == "pp. 4019-4024" and ref["year"] == 2000
    text = run_cli("models", "--model", "full-car").stdout
    assert "    front_left_corner.y = 0.761: assumed: half-track 0.761 m" in text
    assert "    body = 1460: source: Ikenaga et al. (2000) (sprung mass)" in text
    changed = run_json("models", "--model", "full-car", "--set", "body=1500")
    assert changed["provenance"]["body"] == "given: --set body=1500"
    listing = run_json("models")
    assert all(m["references"] and m["provenance"] for m in listing["models"])


def test_the_presets_are_built_without_the_papers_package():
    """The model library stands below the paper: building every preset (the paper's too) and
    recognising the paper's structure loads nothing of :mod:`tdsuspension.paper`."""
    import subprocess
    import sys

    from cli_helpers import HANG

    code = ("import sys\n"
            "from tdsuspension.models import PRESETS, load_model\n"
            "from tdsuspension.models.paper import paper_parameters\n"
            "plants = [load_model(name) for name in PRESETS]\n"
            "print(paper_parameters(plants[0]).c2, [paper_parameters(p) for p in plants[1:]].count(None))\n"
            "print(sorted(m for m in sys.modules if m.startswith('tdsuspension.paper')))\n")
    done = subprocess.run([sys.executable, "-W", "error", "-c", code], capture_output=True, text=True, timeout=HANG)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines() == [f"1500.0 {len(PRESETS) - 1}", "[]"]
