"""`stability --model` and `--channel`: any vehicle, one or several delayed channels."""

from __future__ import annotations

import pytest

from cli_helpers import assert_one_line_error, run_cli, run_json

from tdsuspension.models import load_model
from tdsuspension.stability.characteristic import plant_quasi_polynomial
from tdsuspension.stability.switching import analyze_quasi_polynomial

KEYS = ("stable_at_tau", "unstable_roots_at_tau", "rightmost_root", "rightmost_root_residual",
        "delay_margin", "gain_margin", "methods_agree", "argument_principle")


def test_the_paper_model_through_its_preset_gives_the_default_analysis():
    default = run_json("stability", "--g", "-110000", "--tau", "0.06", "--margins")
    preset = run_json("stability", "--model", "seat-quarter-car", "--g", "-110000", "--tau", "0.06", "--margins")
    for key, value in default.items():
        if key in ("model", "rightmost_root", "rightmost_root_residual"):
            continue
        assert preset[key] == pytest.approx(value, rel=1e-12) if isinstance(value, float) else preset[key] == value, key
    assert preset["rightmost_root"]["real"] == pytest.approx(default["rightmost_root"]["real"], rel=1e-12)
    assert preset["method"] == "one delay" and preset["methods_agree"] is True
    assert default["delay_margin"]["lower"] == pytest.approx(0.0408917538 / 0.06, rel=1e-8)


def test_a_model_file_gives_each_channel_its_defaults(tmp_path):
    text = run_cli("models", "--export", "quarter-car").stdout
    text = text.replace("gain = 0.0\ndelay = 0.0", "gain = -60000.0\ndelay = 0.02")
    path = tmp_path / "qc.toml"
    path.write_text(text)
    out = run_json("stability", "--model", str(path))
    plant = load_model("quarter-car").with_channel("suspension", gain=-6e4, delay=0.02)
    ref = analyze_quasi_polynomial(plant_quasi_polynomial(plant))
    assert out["channels"][0]["gain"] == -60000.0 and out["tau_s"] == 0.02
    assert out["stable_at_tau"] == bool(ref.is_stable(0.02))
    assert [c["omega_rad_s"] for c in out["crossings"]] == pytest.approx([c.omega for c in ref.crossings], rel=1e-12)


def test_two_channels_with_distinct_delays():
    out = run_json("stability", "--model", "half-car", "--channel", "front:g=-1e5,tau=0.05",
                   "--channel", "rear:g=-8e4,tau=0.03", "--margins")
    for key in KEYS:
        assert key in out
    assert out["method"] == "several delays" and out["stable_at_tau"] is False
    assert out["unstable_roots_at_tau"] == 2 == out["argument_principle"]["unstable_roots"]
    assert out["rightmost_root"]["real"] > 0 and out["delay_margin"]["stable"] is False
    assert "tau_s" not in out


def test_two_channels_with_one_common_delay_are_analysed_exactly():
    out = run_json("stability", "--model", "half-car", "--channel", "front:g=-1e5,tau=0.05",
                   "--channel", "rear:g=-8e4,tau=0.05", "--margins")
    assert out["method"] == "equal delays" and out["stable_at_tau"] is True
    intervals = out["exact"]["stable_delay_intervals_s"]
    assert any(lo < 0.05 < hi for lo, hi in intervals)
    assert out["delay_margin"]["lower"] * 0.05 == pytest.approx(intervals[1][0], rel=1e-9)


@pytest.mark.parametrize(("option", "fragments"), [
    ("front:g=abc", ("--channel 'front:g=abc'", "not a number")),
    ("front:g=1e999", ("--channel 'front:g=1e999'", "not finite")),
    ("front:tau=-1", ("--channel 'front:tau=-1'", ">= 0")),
    ("back:g=1", ("--channel 'back:g=1'", "front, rear")),
    ("front:gain=1", ("--channel 'front:gain=1'", "g=VALUE or tau=VALUE")),
    ("front", ("--channel 'front'", "NAME:g=VALUE,tau=VALUE")),
])
def test_bad_channel_values_are_one_line_naming_the_option(option, fragments):
    assert_one_line_error(run_cli("stability", "--model", "half-car", "--channel", option), *fragments)


def test_g_and_tau_are_refused_for_a_model_with_two_channels():
    assert_one_line_error(run_cli("stability", "--model", "half-car", "--g", "1000"), "--g/--tau", "--channel")


def test_channel_is_accepted_by_the_commands_taking_the_model_option():
    out = run_json("modes", "--model", "half-car", "--channel", "front:g=2e4", "--closed-loop")
    assert out["stable"] is True
    assert_one_line_error(run_cli("modes", "--model", "half-car", "--channel", "front:g=x"), "--channel")


def test_paper_only_options_are_refused_with_a_model(tmp_path):
    assert_one_line_error(run_cli("stability", "--model", "quarter-car", "--sensor", "body_velocity"),
                          "--sensor body_velocity", "--model")
    params = tmp_path / "p.toml"
    params.write_text("k2 = 17000.0\n")
    assert_one_line_error(run_cli("stability", "--model", "quarter-car", "--params", str(params)),
                          "--params", "--model")


def test_margins_are_computed_only_on_request():
    args = ("stability", "--model", "half-car", "--channel", "front:g=-21657.8,tau=0.03",
            "--channel", "rear:g=-82967.4,tau=0.05")
    plain = run_json(*args)
    assert plain["delay_margin"] is None and plain["gain_margin"] is None and plain["margins_computed"] is False
    asked = run_json(*args, "--margins")
    assert asked["margins_computed"] is True and asked["delay_margin"]["stable"] is True
    # the verdict does not depend on the option
    assert {k: v for k, v in plain.items() if "margin" not in k} == \
        {k: v for k, v in asked.items() if "margin" not in k}
    assert "margins: not computed (add --margins)" in run_cli(*args).stdout


def test_margins_with_a_chart_are_refused():
    r = run_cli("stability", "--model", "half-car", "--chart", "tau_front,tau_rear", "--margins")
    assert_one_line_error(r, "--margins", "--chart")


@pytest.mark.parametrize("args, fragment", [
    (["stability", "--model", "half-car", "--params", "x.toml"], "--params is not allowed with --model or --channel: "
     "a model file gives the whole vehicle (see 'tdsuspension models --export NAME')"),
    (["stability", "--model", "half-car", "--sensor", "body_velocity"], "--sensor body_velocity is not allowed with "
     "--model or --channel: the model names each channel's sensor and actuator"),
    (["stability-map", "--plane", "g-tau", "--model", "half-car", "--params", "x.toml"], "--params is not allowed "
     "with --model, --set or --channel: a model file gives the whole vehicle"),
    (["stability-map", "--plane", "g-tau", "--model", "half-car", "--actuator", "seat_body"], "--actuator seat_body is "
     "not allowed with --model: the model names each channel's sensor and actuator (choose the channel with "
     "--chart-channel)"),
])
def test_the_papers_own_options_beside_a_model_are_refused_in_one_line(args, fragment):
    assert_one_line_error(run_cli(*args), fragment)
