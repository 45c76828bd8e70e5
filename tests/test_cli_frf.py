"""``frf --model``: the peaks of every mass's acceleration per road velocity, on any vehicle."""

from __future__ import annotations

import numpy as np
import pytest
from cli_helpers import assert_one_line_error, run_cli, run_json


def test_paper_model_keeps_h1_and_h2_as_aliases_of_passenger_and_body():
    out = run_json("frf", "--omega-max", "100", "--points", "800")
    assert out["peaks"]["H1"] == out["peaks"]["passenger"]
    assert out["peaks"]["H2"] == out["peaks"]["body"]
    assert [round(p["magnitude"], 2) for p in out["peaks"]["body"]] == [12.46, 8.17]
    assert [round(p["omega_rad_s"], 1) for p in out["peaks"]["wheel"]] == [70.3]
    assert out["model"]["parameters"]["k3"] == 190000.0          # the paper path's record


def _quarter_car_body(omega, m_s, m_u, k2, c2, k3):
    """Body acceleration per road velocity of the undamped-tyre quarter car, in closed form."""
    s = 1j * np.asarray(omega)
    z2 = c2 * s + k2
    det = (m_s * s**2 + z2) * (m_u * s**2 + z2 + k3) - z2**2
    return np.abs(s**2 * z2 * k3 / det) / np.asarray(omega)


def test_quarter_car_peaks_are_local_maxima_of_the_closed_form():
    out = run_json("frf", "--model", "quarter-car", "--set", "c2=900")
    values = dict(m_s=345.0, m_u=40.5, k2=16000.0, c2=900.0, k3=190000.0)
    peaks = out["peaks"]["body"]
    assert len(peaks) == 2 and out["model"]["name"] == "quarter-car"
    for p in peaks:
        w = p["omega_rad_s"]
        assert p["magnitude"] == pytest.approx(_quarter_car_body(w, **values), rel=1e-10)
        side = _quarter_car_body([w * (1 - 1e-4), w * (1 + 1e-4)], **values)
        assert np.all(side < p["magnitude"])
    assert set(out["peaks"]) == {"body", "wheel"}


def test_full_car_gives_each_track_alone_mirrored():
    out = run_json("frf", "--model", "full-car", "--omega-min", "1", "--omega-max", "100", "--points", "600")
    both, left, right = out["peaks"], out["peaks_by_track"]["left"], out["peaks_by_track"]["right"]
    assert ([p["magnitude"] for p in both["front_left_corner"]]
            == pytest.approx([p["magnitude"] for p in both["front_right_corner"]], rel=1e-12))
    for a, b in (("front_left_corner", "front_right_corner"), ("rear_left_corner", "rear_right_corner")):
        assert [p["magnitude"] for p in left[a]] == pytest.approx([p["magnitude"] for p in right[b]], rel=1e-9)
    # one track excites the body heave half as much as both (linearity, roll aside)
    assert left["body"][0]["magnitude"] == pytest.approx(both["body"][0]["magnitude"] / 2, rel=1e-9)


def test_a_delayed_loop_on_a_preset_is_checked_for_stability():
    stable = run_json("frf", "--model", "quarter-car", "--g", "5000", "--tau", "0.01", "--points", "500")
    assert stable["stable"] is True and "passive_peaks" in stable
    # a wheel feedback stiffer than suspension and tyre together diverges statically
    unstable = run_json("frf", "--model", "quarter-car", "--g", "3e5", "--tau", "0.001", "--points", "500")
    assert unstable["stable"] is False


@pytest.mark.parametrize("argv, fragments", [
    (["--model", "half-car", "--g", "1000"], ["--g/--tau are not allowed with --model = 'half-car'",
                                              "2 delayed channels"]),
    (["--model", "half-car", "--sensor", "body_velocity"], ["--sensor is not allowed with --model = 'half-car'"]),
    (["--model", "full-car", "--set", "m_p=3"], ["m_p"]),
])
def test_paper_only_options_and_bad_names_are_refused_in_one_line(argv, fragments):
    assert_one_line_error(run_cli("frf", *argv), *fragments)


def test_the_papers_path_is_the_default_preset_whatever_spells_it_and_a_file_is_generic(tmp_path):
    """``--model`` left out or naming the default preset: the paper's path (|H1|, |H2| and its
    parameters); a model file of the paper's vehicle, unchanged or renamed, the generic one."""
    from tdsuspension.cli._model import is_default_model

    options = ("frf", "--omega-max", "100", "--points", "200")
    default = run_json(*options)
    assert run_json(*options, "--model", "seat-quarter-car") == default
    assert {"H1", "H2"} <= set(default["peaks"]) and default["model"]["parameters"]["k3"] == 190000.0
    exported = tmp_path / "seat.toml"
    exported.write_text(run_cli("models", "--export", "seat-quarter-car").stdout)
    from_file = run_json(*options, "--model", str(exported))
    assert "H1" not in from_file["peaks"] and from_file["model"] != default["model"]
    # the same curves on both paths
    for name in ("passenger", "body", "wheel"):
        for key in ("magnitude", "omega_rad_s"):
            assert [p[key] for p in from_file["peaks"][name]] == pytest.approx(
                [p[key] for p in default["peaks"][name]], rel=1e-9), (name, key)
    assert [is_default_model(spec) for spec in (None, "seat-quarter-car", "quarter-car", str(exported), "nonsense")
            ] == [True, True, False, False, False]
