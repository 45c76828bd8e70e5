import numpy as np
import pytest

from cli_helpers import assert_one_line_error, run_cli, run_json

KEYS = {"passenger_acceleration", "body_acceleration", "suspension_deflection", "tire_dynamic_load"}


def test_simulate_harmonic_passive_json():
    out = run_json("simulate", "--road", "harmonic")
    assert out["stable"] is True and out["scenario"] == "paper-harmonic"
    assert set(out["rms"]) == KEYS and set(out["peak"]) == KEYS
    # steady state after the default settle time: the paper's +-0.0875 m and +-1671 N
    assert out["peak"]["suspension_deflection"] == pytest.approx(0.08752, rel=1e-3)
    assert out["peak"]["tire_dynamic_load"] == pytest.approx(1671, rel=1e-3)
    assert {"a_w", "a_w_paper", "vdv", "crest_factor", "comfort"} <= set(out["iso2631"])
    assert out["constraints"]["satisfied"] is True


def test_simulate_delay_defaults_to_the_papers_optimum(tmp_path):
    csv = tmp_path / "h.csv"
    png = tmp_path / "h.png"
    out = run_json("simulate", "--road", "harmonic", "--controller", "delay",
                   "--csv", str(csv), "--plot", str(png))
    assert out["controller"]["g"] == pytest.approx(18815.1535, rel=1e-8)
    assert out["rms"]["body_acceleration"] < 1e-3 * out["passive"]["rms"]["body_acceleration"]
    data = np.loadtxt(csv, delimiter=",", skiprows=1)
    header = csv.read_text().splitlines()[0].split(",")
    assert header[:3] == ["time", "road_displacement", "passenger_acceleration"]
    assert data.shape == (20001, len(header))
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_simulate_other_roads(tmp_path):
    out = run_json("simulate", "--road", "random", "--road-class", "C", "--speed", "15",
                   "--duration", "5", "--settle", "1", "--seed", "3")
    assert out["scenario"] == "iso8608-C-15mps" and out["road"]["seed"] == 3
    bump = run_json("simulate", "--road", "bump", "--height", "-0.04", "--controller", "delay",
                    "--g", "3000", "--tau", "0.2")
    assert bump["stable"] and bump["duration"] == pytest.approx(5.0)
    profile = tmp_path / "p.csv"
    profile.write_text("distance,displacement\n0,0\n5,0.02\n10,0\n40,0\n")
    prof = run_json("simulate", "--road", "file", "--file", str(profile), "--speed", "10")
    assert prof["duration"] == pytest.approx(4.0) and prof["stable"]


@pytest.mark.parametrize("g, tau", [("1.5e5", "0.046"), ("5e5", "0.05")])
def test_unstable_loop_exits_1_not_simulated(g, tau):
    """1.5e5 N/m at 0.046 s is just past the critical delay 0.04508 s: a 20 s run stays
    bounded (it used to print "stable": true, RMS 60.8 m/s^2) but the loop has two roots
    in the right half-plane; 5e5 N/m at 0.05 s grows fast. Both are refused by the
    analysis before anything is simulated."""
    import json

    proc = run_cli("simulate", "--road", "harmonic", "--controller", "delay", "--g", g, "--tau", tau, "--json")
    assert proc.returncode == 1, proc.stderr
    out = json.loads(proc.stdout)
    assert out["stable"] is False and out["simulated"] is False and out["diverged_at"] is None
    assert out["closed_loop_stability"]["stable"] is False
    assert out["closed_loop_stability"]["spectral_abscissa"] > 0
    assert out["rms"]["body_acceleration"] is None       # nothing simulated, never NaN
    text = run_cli("simulate", "--road", "harmonic", "--controller", "delay", "--g", g, "--tau", tau)
    assert text.returncode == 1 and "UNSTABLE" in text.stdout and "not simulated" in text.stdout


@pytest.mark.parametrize("args, fragments", [
    (["simulate"], ["--road"]),
    (["simulate", "--road", "harmonic", "--height", "0.1"], ["--height is not allowed with --road harmonic"]),
    (["simulate", "--road", "harmonic", "--g", "100"], ["--g is not allowed with --controller passive"]),
    (["simulate", "--road", "bump", "--controller", "delay"], ["--g and --tau are required"]),
    (["simulate", "--road", "harmonic", "--controller", "delay", "--tau", "0.5"], ["--tau without --g"]),
    (["simulate", "--road", "random", "--controller", "delay", "--g", "-3e4"], ["--g without --tau"]),
    (["simulate", "--road", "harmonic", "--dt", "0"], ["--dt = 0", "must be > 0"]),
    (["simulate", "--road", "harmonic", "--settle", "50"], ["--settle = 50 s is not allowed"]),
    (["simulate", "--road", "harmonic", "--controller", "delay", "--g", "1e3", "--tau", "-1"], ["--tau = -1", ">= 0"]),
    (["simulate", "--road", "file"], ["--file"]),
    (["simulate", "--road", "random", "--speed", "10"], ["--speed is not allowed with --road-class paper"]),
    # the step must resolve the excitation (aliased runs are refused, not printed as valid)
    (["simulate", "--road", "harmonic", "--omega", "1e6"], ["dt = 0.001 s is not allowed for this road",
                                                           "omega * dt <= 1", "dt <= 1e-06 s"]),
    (["simulate", "--road", "random", "--band", "1", "1e5"], ["dt = 0.001 s is not allowed for this road"]),
])
def test_bad_simulate_input_is_one_line_exit_2(args, fragments):
    assert_one_line_error(run_cli(*args), *fragments)


def test_simulate_hold_option():
    """--hold cubic at a 4 ms step gives the paper's random-road RMS values of the default
    linear hold at 1 ms (whose own error is ~1e-4 of them)."""
    cubic = run_json("simulate", "--road", "random", "--controller", "delay", "--hold", "cubic",
                     "--dt", "0.004", "--duration", "10")
    linear = run_json("simulate", "--road", "random", "--controller", "delay", "--duration", "10")
    assert cubic["hold"] == "cubic" and linear["hold"] == "linear"
    for name in KEYS:
        assert cubic["rms"][name] == pytest.approx(linear["rms"][name], rel=5e-4)
    assert_one_line_error(run_cli("simulate", "--road", "random", "--hold", "quadratic"),
                          "--hold", "quadratic")


def test_coarse_cubic_steps_get_their_iso2631_evaluation():
    """--hold cubic --dt 0.01 is a valid simulation: the W_k evaluation resamples instead of
    refusing it. Steady state: a_w = |W_k(f)| |H1 omega| x 0.05 / sqrt(2), by hand."""
    import math

    from tdsuspension.paper.vehicle import VehicleModel
    from tdsuspension.frequency import harmonic_steady_state
    from tdsuspension.metrics import wk_response

    out = run_json("simulate", "--road", "harmonic", "--hold", "cubic", "--dt", "0.01")
    amplitude = harmonic_steady_state(VehicleModel(), 6.6, 0.05).amplitudes["passenger_acceleration"]
    exact = abs(wk_response(6.6 / (2 * math.pi))) * amplitude / math.sqrt(2)
    assert out["iso2631"]["a_w"] == pytest.approx(exact, rel=2e-3)


def test_profiles_start_standing_on_the_road_and_report_file_lines(tmp_path):
    flat = tmp_path / "flat.csv"
    flat.write_text("# 1 m above the datum\ntime,displacement\n0,1\n2,1\n")
    out = run_json("simulate", "--road", "file", "--file", str(flat))
    assert out["peak"]["tire_dynamic_load"] < 1e-6          # was a 1.9e5 N step from rest at 0
    bad = tmp_path / "bad.csv"
    bad.write_text("# measured 2024\n\n# sensor A\ntime,displacement\n0,0\n0.5,abc\n")
    assert_one_line_error(run_cli("simulate", "--road", "file", "--file", str(bad)), "line 6 = '0.5,abc'")
    timed = tmp_path / "timed.csv"
    timed.write_text("time,displacement\n0,0\n1,0.01\n")
    assert_one_line_error(run_cli("simulate", "--road", "file", "--file", str(timed), "--speed", "10"),
                          "--speed = 10 is not allowed with the time profile")


def test_a_profile_starts_on_its_first_sample_whatever_its_clock(tmp_path):
    """A logger's time column need not start at 0: the run covers the profile from its
    first sample (no dropped samples before t = 0, no dead time before the first one)."""
    late = tmp_path / "late.csv"
    late.write_text("time,displacement\n10,0\n10.5,0.02\n11,0\n12,0\n")
    out = run_json("simulate", "--road", "file", "--file", str(late))
    assert out["duration"] == pytest.approx(2.0)
    early = tmp_path / "early.csv"
    early.write_text("time,displacement\n-1,0\n0,0.05\n1,0.05\n")
    out = run_json("simulate", "--road", "file", "--file", str(early))
    assert out["duration"] == pytest.approx(2.0)
    # a 1 s ramp of 5 cm, not a 5 cm step at t = 0 (9500 N)
    assert out["peak"]["tire_dynamic_load"] < 500


def test_lqr_on_a_bump_or_a_profile_uses_the_paper_random_weights(tmp_path):
    bump = run_json("simulate", "--road", "bump", "--controller", "lqr")
    assert bump["stable"] is True and bump["simulated"] is True
    profile = tmp_path / "p.csv"
    profile.write_text("time,displacement\n0,0\n0.5,0.02\n1,0\n3,0\n")
    out = run_json("simulate", "--road", "file", "--file", str(profile), "--controller", "lqr")
    assert out["simulated"] is True
    random = run_json("simulate", "--road", "random", "--controller", "lqr", "--duration", "3", "--settle", "1")
    assert out["controller"]["parameters"]["output_weights"] == random["controller"]["parameters"]["output_weights"]


def test_plot_and_csv_must_be_different_files(tmp_path):
    same = tmp_path / "x.png"
    assert_one_line_error(run_cli("simulate", "--road", "bump", "--plot", str(same), "--csv", str(same)),
                          "--csv", "--plot", "different")
    assert not same.exists()


@pytest.mark.parametrize("option", ["--plot", "--csv", "--params"])
def test_empty_file_names_are_errors_not_ignored(option):
    assert_one_line_error(run_cli("simulate", "--road", "bump", option, ""), f"{option} = ''")


def test_a_step_that_under_resolves_the_delayed_loop_is_pointed_out():
    """Close to its stability boundary (g = 1.5e5 N/m, tau = 0.045 s) the delayed loop has
    a root near 88 rad/s that decays slowly; dt = 0.05 s (|s| dt = 4.4) gets the body RMS
    wrong by a third, and the output says so. At dt = 1 ms there is no note."""
    args = ("simulate", "--road", "harmonic", "--controller", "delay", "--g", "1.5e5",
            "--tau", "0.045", "--json")
    coarse = run_json(*args, "--dt", "0.05")
    fine = run_json(*args, "--dt", "0.001")
    assert "under-resolves the delayed loop" in coarse["note"] and "dt <= 0.0113 s" in coarse["note"]
    assert "note" not in fine
    error = abs(coarse["rms"]["body_acceleration"] / fine["rms"]["body_acceleration"] - 1)
    assert error > 0.2
    compared = run_json("compare", "--road", "harmonic", "--g", "1.5e5", "--tau", "0.045",
                        "--dt", "0.05", "--controllers", "passive,delay")
    assert list(compared["notes"]) == ["delay"]


def test_a_changed_paper_road_is_not_called_the_papers():
    out = run_json("simulate", "--road", "random", "--band", "1", "6", "--intervals", "50",
                   "--duration", "2", "--settle", "1", "--json")
    assert out["scenario"] == "paper-level-1-6Hz-50-lines"
    assert run_json("simulate", "--road", "random", "--duration", "2", "--settle", "1",
                    "--json")["scenario"] == "paper-random"


@pytest.mark.parametrize("sensor, g, tau", [("wheel_velocity", 1000.0, 0.1),
                                            ("body_displacement", -5000.0, 0.3),
                                            ("suspension_deflection", 4000.0, 0.2)])
def test_simulate_another_feedback_channel_matches_its_transfer_function(sensor, g, tau):
    """--sensor: the steady-state RMS of the delayed loop equals |T(i w)| A / sqrt(2) of the
    same channel's exact transfer function (x_r = 0.05 sin 6.6 t)."""
    from tdsuspension.paper.vehicle import DelayedFeedback, VehicleModel
    from tdsuspension.frequency import transfer_function

    out = run_json("simulate", "--road", "harmonic", "--controller", "delay", "--sensor", sensor,
                   "--g", repr(g), "--tau", repr(tau), "--duration", "30", "--settle", "20")
    assert out["controller"]["delayed_feedback"]["sensor"] == sensor
    model = VehicleModel(feedback=DelayedFeedback(g=g, tau=tau, sensor=sensor))
    t = transfer_function(model, [6.6], outputs=["body_acceleration"])["body_acceleration"][0]
    assert out["rms"]["body_acceleration"] == pytest.approx(abs(t) * 0.05 / np.sqrt(2), rel=2e-3)


def test_sensor_options_belong_to_the_delayed_feedback():
    assert_one_line_error(run_cli("simulate", "--road", "harmonic", "--sensor", "wheel_velocity"),
                          "--sensor is not allowed with --controller passive")
    assert_one_line_error(run_cli("simulate", "--road", "harmonic", "--controller", "delay",
                                  "--actuator", "body_wheel"),
                          "--actuator without --g and --tau is not allowed")


def _sine_profile(path, *, duration=20.0, bom=False):
    t = np.arange(0.0, duration + 5e-4, 1e-3)
    rows = "\n".join(f"{a:.3f},{0.05 * np.sin(6.6 * a):.12g}" for a in t)
    data = ("time,displacement\n" + rows + "\n").encode()
    path.write_bytes((b"\xef\xbb\xbf" if bom else b"") + data)
    return path


def _exact_passenger_rms(omega=6.6, amplitude=0.05):
    from tdsuspension.paper.vehicle import VehicleModel
    from tdsuspension.frequency import transfer_function

    h = transfer_function(VehicleModel(), omega, outputs=["passenger_acceleration"])["passenger_acceleration"]
    return float(np.abs(h).ravel()[0]) * amplitude / np.sqrt(2)


def test_a_profile_with_a_step_that_aliases_it_is_refused(tmp_path):
    """A 1 ms profile of 0.05 sin(6.6 t) with --dt 0.5 printed a passenger RMS of 0.21 m/s^2
    ("not uncomfortable"); the steady state is 3.54 m/s^2 (transfer function at 6.6 rad/s),
    which a step that resolves the profile reproduces."""
    profile = _sine_profile(tmp_path / "sine.csv")
    assert_one_line_error(run_cli("simulate", "--road", "file", "--file", str(profile), "--dt", "0.5"),
                          "--dt = 0.5 s is not allowed", "99 % of its velocity's variance", "--dt <= 0.151 s")
    out = run_json("simulate", "--road", "file", "--file", str(profile), "--settle", "10")
    assert out["rms"]["passenger_acceleration"] == pytest.approx(_exact_passenger_rms(), rel=5e-3)
    assert _exact_passenger_rms() == pytest.approx(3.54, abs=0.01)


def test_a_profile_with_a_byte_order_mark_or_semicolons(tmp_path):
    marked = _sine_profile(tmp_path / "marked.csv", duration=4.0, bom=True)
    out = run_json("simulate", "--road", "file", "--file", str(marked))
    assert out["duration"] == pytest.approx(4.0) and out["stable"] is True
    semi = tmp_path / "semi.csv"
    semi.write_text("time;displacement\n0;0\n0,5;0,01\n")
    assert_one_line_error(run_cli("simulate", "--road", "file", "--file", str(semi)),
                          "semi.csv: line 1", "semicolons", "decimal commas", "comma-separated")
    assert_one_line_error(run_cli("simulate", "--road", "file", "--file", str(tmp_path)),
                          f"--file = {str(tmp_path)!r} is not allowed: it is a directory")


@pytest.mark.parametrize("args, fragments", [
    (["--road", "bump", "--start", "6", "--duration", "5"],
     ["--duration = 5 s is not allowed", "--start = 6 s", "reaches it after the run ends", "--duration >= 6.2 s"]),
    (["--road", "bump", "--duration", "0.6"],
     ["--duration = 0.6 s", "leaves it at t = 0.7 s", "whole passage", "--duration >= 0.7 s"]),
    (["--road", "harmonic", "--settle", "20"], ["--settle = 20 s", "--duration = 20.0 s", "empty"]),
    (["--road", "random", "--settle", "25"], ["--settle = 25 s", "empty"]),
    (["--road", "harmonic", "--controller", "delay", "--g", "18815", "--tau", "25"],
     ["--tau = 25 s", "--duration = 20.0 s", "passive suspension's"]),
])
def test_runs_whose_numbers_would_mean_nothing_are_refused(args, fragments):
    assert_one_line_error(run_cli("simulate", *args), *fragments)


def test_a_profile_shorter_than_the_run_is_refused(tmp_path):
    profile = _sine_profile(tmp_path / "short.csv", duration=3.0)
    assert_one_line_error(run_cli("simulate", "--road", "file", "--file", str(profile), "--duration", "5"),
                          "--duration = 5 s", "ends at t = 3 s", "--duration <= 3 s")


def test_a_window_inside_the_start_up_transient_is_noted():
    """The passive loop's slowest root (eigenvalues of its state matrix) decays at
    1.48 1/s: five time constants are 3.37 s; a window from 1 s holds the transient."""
    from tdsuspension.paper.vehicle import VehicleModel

    decay = -np.max(np.linalg.eigvals(VehicleModel().state_space.A).real)
    steady = 5 / decay
    assert 3 < steady < 4
    early = run_json("simulate", "--road", "harmonic", "--settle", "1")
    [note] = early["notes"]
    assert "--settle = 1 s, inside the start-up transient" in note and f"t = {steady:.3g} s" in note
    assert "note" not in early                       # the step note's key stays the step note's
    text = run_cli("simulate", "--road", "harmonic", "--settle", "1").stdout
    assert "note: the metrics window starts at --settle = 1 s" in text
    late = run_json("simulate", "--road", "harmonic", "--settle", f"{steady + 0.01:.2f}")
    assert late["notes"] == []


@pytest.mark.parametrize("args, fragment", [
    (["--road", "bump", "--settle", "0.6"], "part of its passage lies before the window"),
    (["--road", "bump", "--settle", "1"], "its whole passage lies before the window"),
    (["--road", "harmonic", "--duration", "10.5"], "shorter than one period of the road's slowest sine (0.952 s)"),
    (["--road", "harmonic", "--amplitude", "0"], "the road is flat"),
    (["--road", "bump", "--height", "0"], "the road is flat"),
])
def test_doubtful_windows_and_flat_roads_are_noted(args, fragment):
    out = run_json("simulate", *args)
    assert any(fragment in note for note in out["notes"]), out["notes"]


def test_a_constant_profile_says_every_response_is_zero(tmp_path):
    flat = tmp_path / "flat.csv"
    flat.write_text("time,displacement\n0,0.1\n2,0.1\n")
    out = run_json("simulate", "--road", "file", "--file", str(flat))
    assert max(out["rms"].values()) < 1e-9
    assert any("the road is flat" in note and "0.1 m throughout" in note for note in out["notes"])
