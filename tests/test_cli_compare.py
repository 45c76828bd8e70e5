import json

import pytest

from cli_helpers import assert_one_line_error, run_cli, run_json

KEYS = {"passenger_acceleration", "body_acceleration", "suspension_deflection", "tire_dynamic_load"}
DEFAULT = {"passive", "backstepping", "delay", "skyhook", "lqr"}


def test_compare_harmonic_json_has_the_documented_keys(tmp_path):
    png = tmp_path / "fig6.png"
    out = run_json("compare", "--road", "harmonic", "--plot", str(png))
    assert {"controllers", "improvement_vs_passive_percent", "improvement_vs_backstepping_percent"} <= set(out)
    assert set(out["controllers"]) == DEFAULT and out["stable"] is True
    for entry in out["controllers"].values():
        assert set(entry["rms"]) == KEYS and set(entry["peak"]) == KEYS
        assert set(entry["with_transient"]["rms"]) == KEYS
    assert set(out["improvement_vs_passive_percent"]) == DEFAULT - {"passive"}
    assert set(out["improvement_vs_passive_percent"]["delay"]) == KEYS
    assert set(out["with_transient"]["improvement_vs_backstepping_percent"]) == DEFAULT - {"backstepping"}
    delay = out["controllers"]["delay"]
    assert delay["controller"]["parameters"]["g"] == pytest.approx(18815.1535, rel=1e-8)
    assert out["improvement_vs_passive_percent"]["delay"]["body_acceleration"] > 99.9
    assert out["controllers"]["passive"]["peak"]["tire_dynamic_load"] == pytest.approx(1671, rel=1e-3)
    assert out["paper_table"]["passive"]["passenger_acceleration"] == 3.1906
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out["plot"] == str(png)


def test_compare_random_text_table():
    proc = run_cli("compare", "--road", "random", "--controllers", "passive,backstepping,delay",
                   "--duration", "6", "--settle", "1")
    assert proc.returncode == 0, proc.stderr
    text = proc.stdout
    assert "road: paper-random" in text and "g = -33108.8" in text
    assert "RMS over [1, 6] s, start-up transient excluded" in text
    assert "RMS over [0, 6] s, start-up transient included" in text
    assert text.count("improvement vs backstepping (%)") == 2


def test_compare_with_given_gains_and_an_unstable_loop_exits_1():
    proc = run_cli("compare", "--road", "harmonic", "--controllers", "delay,skyhook-semiactive",
                   "--g", "5e5", "--tau", "0.05", "--duration", "4", "--settle", "2", "--json")
    assert proc.returncode == 1, proc.stderr
    out = json.loads(proc.stdout)
    assert out["stable"] is False
    assert set(out["controllers"]) == {"passive", "delay", "skyhook-semiactive"}
    bad = out["controllers"]["delay"]
    assert bad["stable"] is False and bad["rms"] is None and bad["stability"]["spectral_abscissa"] > 0
    assert out["improvement_vs_passive_percent"]["delay"] is None
    assert out["improvement_vs_backstepping_percent"] is None


def test_compare_force_limit_applies_to_every_active_controller():
    out = run_json("compare", "--road", "harmonic", "--controllers", "delay,lqr", "--force-limit", "300",
                   "--duration", "4", "--settle", "2")
    for name in ("delay", "lqr"):
        entry = out["controllers"][name]
        assert entry["controller"]["force_limit"] == 300.0
        assert entry["with_transient"]["actuator_force"]["peak"] <= 300.0 * (1 + 1e-12)


@pytest.mark.parametrize("args, fragments", [
    (["compare"], ["--road"]),
    (["compare", "--road", "bumpy"], ["--road"]),
    (["compare", "--road", "harmonic", "--road-class", "C"], ["--road-class is not allowed with --road harmonic"]),
    (["compare", "--road", "random", "--speed", "20"], ["--speed is not allowed with --road-class paper"]),
    (["compare", "--road", "file"], ["--file is required with --road file"]),
    (["compare", "--road", "bump", "--controllers", "passive,delay"],
     ["--controllers entry 'delay' is not allowed without gains", "give --g and --tau"]),
    (["compare", "--road", "harmonic", "--controllers", "passive,fuzzy"], ["'fuzzy'", "must be one of"]),
    (["compare", "--road", "harmonic", "--controllers", "passive,lqr", "--g", "1000"],
     ["--g is not allowed without 'delay'"]),
    (["compare", "--road", "harmonic", "--settle", "30"], ["--settle = 30 s is not allowed", "--duration = 20"]),
    (["compare", "--road", "harmonic", "--force-limit", "0"], ["--force-limit = 0", "> 0"]),
    (["compare", "--road", "random", "--dt", "-1"], ["--dt = -1 is not allowed"]),
    (["compare", "--road", "harmonic", "--tau", "0.5"], ["--tau without --g is not allowed"]),
])
def test_bad_compare_input_is_one_line_exit_2(args, fragments):
    assert_one_line_error(run_cli(*args), *fragments)


# ------------------------------------------------------------------ simulate --controller
def test_simulate_accepts_every_controller(tmp_path):
    lqr = run_json("simulate", "--road", "random", "--controller", "lqr", "--duration", "5", "--settle", "1")
    assert lqr["stable"] and lqr["controller"]["name"] == "lqr"
    assert lqr["closed_loop_stability"]["stable"] is True
    assert lqr["rms"]["passenger_acceleration"] < lqr["passive"]["rms"]["passenger_acceleration"]
    semi = run_json("simulate", "--road", "harmonic", "--controller", "skyhook-semiactive", "--force-limit",
                    "400", "--duration", "4", "--settle", "2", "--csv", str(tmp_path / "s.csv"))
    assert semi["controller"]["force_limit"] == 400.0 and semi["controller"]["semi_active"] is True
    bs = run_json("simulate", "--road", "bump", "--controller", "backstepping")
    assert bs["stable"] and bs["peak"]["body_acceleration"] < bs["passive"]["peak"]["body_acceleration"]
    delay = run_json("simulate", "--road", "harmonic", "--controller", "delay", "--force-limit", "200",
                     "--duration", "3", "--settle", "1")
    assert delay["peak"]["tire_dynamic_load"] > 0 and delay["controller"]["force_limit"] == 200.0


@pytest.mark.parametrize("args, fragments", [
    (["simulate", "--road", "harmonic", "--controller", "lqr", "--g", "10"],
     ["--g is not allowed with --controller lqr"]),
    (["simulate", "--road", "harmonic", "--force-limit", "100"], ["--force-limit is not allowed with --controller passive"]),
    (["simulate", "--road", "harmonic", "--controller", "skyhook", "--force-limit", "-3"], ["--force-limit = -3 is not allowed"]),
])
def test_bad_simulate_controller_input_is_one_line_exit_2(args, fragments):
    assert_one_line_error(run_cli(*args), *fragments)


def test_compare_force_limit_needs_an_active_controller():
    """As simulate: a saturation without any actuator is a mistake, not silently ignored."""
    assert_one_line_error(run_cli("compare", "--road", "harmonic", "--controllers", "passive",
                                  "--force-limit", "800"),
                          "--force-limit", "passive", "no actuator")


@pytest.mark.parametrize("args, fragments", [
    (["--road", "harmonic", "--dt", "0.2"], ["--dt = 0.2 s is not allowed", "6.6 rad/s", "--dt <= 0.151 s"]),
    (["--road", "harmonic", "--settle", "20"], ["--settle = 20 s", "--duration = 20.0 s", "empty"]),
    (["--road", "random", "--duration", "1.5"], ["--settle = 2.0 s", "--duration = 1.5 s", "empty"]),
    (["--road", "harmonic", "--controllers", "passive,delay", "--g", "18815", "--tau", "25"],
     ["--tau = 25 s", "--duration = 20.0 s"]),
])
def test_compare_refuses_runs_whose_numbers_would_mean_nothing(args, fragments):
    assert_one_line_error(run_cli("compare", *args), *fragments)


def test_compare_notes_controllers_still_in_their_start_up_transient():
    """On the random road the window starts at 2 s: the passive loop decays at 1.48 1/s
    (five time constants 3.4 s) and the tuned backstepping at 0.5 1/s (10 s), both still
    in their transients; LQR decays at 3.6 1/s (1.4 s) and is not noted. Backstepping also
    gets its design note (what it feeds back)."""
    args = ("compare", "--road", "random", "--controllers", "passive,backstepping,lqr", "--duration", "12")
    out = run_json(*args)
    assert set(out["notes"]) == {"passive", "backstepping"}
    [passive] = out["notes"]["passive"]
    transient, design = out["notes"]["backstepping"]
    assert "inside the start-up transient" in passive and "inside the start-up transient" in transient
    assert design.startswith("backstepping feeds back the full state without delay")
    text = run_cli(*args).stdout
    assert "start-up transient excluded (but not yet over for passive, backstepping: see the notes)" in text
    short = run_json("compare", "--road", "harmonic", "--controllers", "passive", "--duration", "10.5")
    assert any("shorter than one period" in n for n in short["window_notes"])


def test_compare_takes_the_paper_channel_as_channel_option_like_g_and_tau():
    args = ("compare", "--road", "harmonic", "--controllers", "passive,delay", "--duration", "12")
    by_channel = run_json(*args, "--channel", "suspension:g=18815.15,tau=0.868")
    by_shorthand = run_json(*args, "--g", "18815.15", "--tau", "0.868")
    assert by_channel["controllers"] == by_shorthand["controllers"]
    assert by_channel["controllers"]["delay"]["rms"] != by_channel["controllers"]["passive"]["rms"]
    for channel, fragment in (("front:g=1,tau=1", "has no channel 'front'"),
                              ("suspension:g=1", "give both g and tau"),
                              ("suspension:g=1,tau=-1", "must be >= 0")):
        assert_one_line_error(run_cli(*args, "--channel", channel), f"--channel {channel!r}", fragment)
    assert_one_line_error(run_cli(*args, "--channel", "suspension:g=1,tau=1", "--g", "1", "--tau", "1"),
                          "--g/--tau are not allowed with --channel")


# ------------------------------------------------------------------ compare --model
def _numbers(out: dict) -> dict:
    """Every number of a comparison's controllers and improvements, by a path of keys."""
    found = {}

    def walk(path, value):
        if isinstance(value, dict):
            for k, v in value.items():
                walk(path + (k,), v)
        elif isinstance(value, (int, float)) and not isinstance(value, bool):
            found[path] = float(value)

    for name, entry in out["controllers"].items():
        for key in ("rms", "peak", "with_transient", "actuator_force", "exact_steady_state_rms"):
            walk((name, key), entry[key])
    for key in ("improvement_vs_passive_percent", "improvement_vs_backstepping_percent", "with_transient"):
        walk((key,), out[key])
    return found


@pytest.mark.parametrize("road", ["harmonic", "random"])
def test_compare_model_seat_quarter_car_gives_the_paper_path_numbers(road):
    """The paper's preset on the plant simulator (generic kernel, plant gains, the plant's
    stability verdicts) against the paper's own simulator, every controller."""
    args = ("compare", "--road", road, "--duration", "4", "--settle", "2")
    paper = run_json(*args)
    plant = run_json(*args, "--model", "seat-quarter-car")
    assert set(plant["controllers"]) == set(paper["controllers"]) == DEFAULT
    assert plant["model"] == "seat-quarter-car" and "model" not in paper
    assert plant["paper_table"] == paper["paper_table"]
    expected, got = _numbers(paper), _numbers(plant)
    assert set(got) == set(expected) and len(expected) > 150
    for path, value in expected.items():
        assert got[path] == pytest.approx(value, rel=1e-12, abs=1e-300), path
    for name, entry in paper["controllers"].items():
        assert plant["controllers"][name]["stable"] is entry["stable"] is True
        assert plant["controllers"][name]["stability"]["spectral_abscissa"] == pytest.approx(
            entry["stability"]["spectral_abscissa"], rel=1e-6), name


def test_compare_model_matches_the_exact_steady_state_on_another_model():
    """Quarter car on the harmonic road, the window exactly ten periods long after the
    transients: the simulated RMS of every controller (skyhook and LQR through the
    simulator's instantaneous state feedback, the delayed channel through its delay)
    against the frequency-domain steady state of the same loop."""
    import math

    settle = 20.0 - 10 * 2 * math.pi / 6.6
    out = run_json("compare", "--road", "harmonic", "--model", "quarter-car", "--g", "2000", "--tau", "0.05",
                   "--settle", repr(settle))
    assert set(out["controllers"]) == {"passive", "delay", "skyhook", "lqr"} and out["model"] == "quarter-car"
    assert "paper_table" not in out and out["stable"] is True and out["simulated"] is True
    quantities = {"body_acceleration", "suspension_deflection", "tire_dynamic_load"}
    for name, entry in out["controllers"].items():
        assert set(entry["rms"]) == quantities, name
        for q in quantities:
            assert entry["rms"][q] == pytest.approx(entry["exact_steady_state_rms"][q], rel=1e-3), (name, q)
    delay = out["controllers"]["delay"]
    assert delay["channels"] == [{"name": "suspension", "sensor": "wheel.displacement", "actuator": "suspension",
                                  "g": 2000.0, "tau": 0.05, "gain_unit": "N/m"}]
    assert "one delay" in delay["stability"]["method"]
    assert out["controllers"]["skyhook"]["rms"]["body_acceleration"] < out["controllers"]["passive"]["rms"][
        "body_acceleration"] / 10


def test_compare_model_half_car_drives_each_actuator_and_keeps_the_table_layout():
    proc = run_cli("compare", "--road", "random", "--model", "half-car", "--duration", "4", "--settle", "2")
    assert proc.returncode == 0, proc.stderr
    text = proc.stdout
    assert text.startswith("model: half-car; road: paper-random")
    assert "body_pitch_acceleration (rad/s^2)" in text and "rear_force (N)" in text
    assert text.count("improvement vs passive (%)") == 2 and "improvement vs backstepping" not in text
    out = run_json("compare", "--road", "random", "--model", "half-car", "--controllers", "passive,lqr",
                   "--duration", "4", "--settle", "2")
    lqr = out["controllers"]["lqr"]
    assert set(lqr["actuator_force"]) == {"front_force", "rear_force"}
    assert all(lqr["actuator_force"][f]["rms"] > 0 for f in ("front_force", "rear_force"))
    assert out["improvement_vs_backstepping_percent"] is None


def test_compare_model_reports_an_unstable_loop_without_simulating_it():
    proc = run_cli("compare", "--road", "harmonic", "--model", "quarter-car", "--controllers", "passive,delay",
                   "--g", "5e5", "--tau", "0.05", "--duration", "4", "--settle", "2", "--json")
    assert proc.returncode == 1, proc.stderr
    out = json.loads(proc.stdout)
    bad = out["controllers"]["delay"]
    assert out["stable"] is False and out["simulated"] is False
    assert bad["stable"] is False and bad["simulated"] is False and bad["rms"] is None
    assert bad["stability"]["spectral_abscissa"] > 0
    assert out["controllers"]["passive"]["simulated"] is True


def test_compare_model_set_changes_the_vehicle():
    args = ("compare", "--road", "harmonic", "--model", "quarter-car", "--controllers", "passive",
            "--duration", "4", "--settle", "2")
    soft = run_json(*args, "--set", "c2=800")
    firm = run_json(*args)
    assert soft["controllers"]["passive"]["rms"]["body_acceleration"] != firm["controllers"]["passive"]["rms"][
        "body_acceleration"]


@pytest.mark.parametrize("args, fragments", [
    (["--model", "quarter-car", "--controllers", "passive,backstepping"],
     ["--controllers entry 'backstepping' is not allowed with --model quarter-car", "paper's model only"]),
    (["--model", "half-car", "--controllers", "passive,delay"],
     ["--controllers entry 'delay' with --model half-car needs the gains", "front, rear", "--channel"]),
    (["--model", "quarter-car", "--controllers", "passive,delay"],
     ["--controllers entry 'delay' with --model quarter-car needs", "--g and --tau"]),
    (["--model", "quarter-car", "--controllers", "passive,lqr", "--g", "2000", "--tau", "0.05"],
     ["--g is not allowed without 'delay'"]),
    (["--model", "quarter-car", "--controllers", "passive", "--channel", "suspension:g=1,tau=1"],
     ["--channel 'suspension:g=1,tau=1' is not allowed without 'delay'"]),
    (["--model", "quarter-car", "--plot", "x.png"], ["--plot is not allowed with --model"]),
    (["--model", "no-such-car"], ["--model = 'no-such-car' is not allowed"]),
    (["--model", "quarter-car", "--set", "c9=1"], ["c9"]),
])
def test_bad_compare_model_input_is_one_line_exit_2(args, fragments, tmp_path):
    assert_one_line_error(run_cli("compare", "--road", "harmonic", "--duration", "4", "--settle", "2", *args,
                                  cwd=tmp_path), *fragments)


def test_compare_model_reads_a_model_file(tmp_path):
    exported = run_cli("models", "--export", "quarter-car")
    assert exported.returncode == 0, exported.stderr
    path = tmp_path / "my_car.toml"
    path.write_text(exported.stdout, encoding="utf-8")
    args = ("compare", "--road", "harmonic", "--controllers", "passive,skyhook,lqr", "--duration", "4",
            "--settle", "2")
    from_file = run_json(*args, "--model", str(path))
    preset = run_json(*args, "--model", "quarter-car")
    assert _numbers(from_file) == _numbers(preset)


@pytest.mark.parametrize("road, limit", [("harmonic", 300.0), ("random", 30.0)])
def test_compare_model_limited_and_semi_active_laws_give_the_paper_path_numbers(road, limit):
    """A limiter around the skyhook and LQR forces and the clipped (dissipative-only)
    skyhook on the plant simulator against the paper's own simulator and its kernel."""
    args = ("compare", "--road", road, "--duration", "4", "--settle", "2", "--controllers",
            "passive,skyhook,skyhook-semiactive,lqr")
    paper = run_json(*args, "--force-limit", str(limit))
    plant = run_json(*args, "--force-limit", str(limit), "--model", "seat-quarter-car")
    expected, got = _numbers(paper), _numbers(plant)
    assert set(got) == set(expected) and len(expected) > 60
    for path, value in expected.items():
        assert got[path] == pytest.approx(value, rel=1e-10, abs=1e-300), path
    free = run_json(*args, "--model", "seat-quarter-car")["controllers"]
    for name in ("skyhook", "skyhook-semiactive", "lqr"):
        force = plant["controllers"][name]["with_transient"]["actuator_force"]["peak"]
        assert 0.0 < force <= limit * (1 + 1e-12) < free[name]["with_transient"]["actuator_force"]["peak"], name


def test_compare_model_semi_active_skyhook_on_the_half_car_is_clipped():
    """The clipped skyhook at each axle runs on the half car, and the clipping acts: its
    force is smaller than the ideal skyhook's, and not zero."""
    args = ("compare", "--road", "random", "--model", "half-car", "--duration", "4", "--settle", "1",
            "--controllers", "passive,skyhook,skyhook-semiactive")
    out = run_json(*args)["controllers"]
    for axle in ("front_force", "rear_force"):
        active = out["skyhook"]["actuator_force"][axle]["rms"]
        clipped = out["skyhook-semiactive"]["actuator_force"][axle]["rms"]
        assert 0.0 < clipped < active, axle


def test_compare_model_force_limit_saturates_the_delayed_channel():
    args = ("compare", "--road", "harmonic", "--model", "quarter-car", "--controllers", "passive,delay",
            "--g", "20000", "--tau", "0.05", "--duration", "4", "--settle", "2")
    free = run_json(*args)["controllers"]["delay"]
    limited = run_json(*args, "--force-limit", "300")["controllers"]["delay"]
    assert free["with_transient"]["actuator_force"]["peak"] > 300.0
    assert limited["with_transient"]["actuator_force"]["peak"] <= 300.0 * (1 + 1e-12)
    assert limited["controller"]["force_limit"] == 300.0


def test_the_loop_record_of_the_paper_s_comparison_has_the_keys_simulate_records():
    """compare and simulate on the paper's model record the loop that ran with the same keys
    (the gain's unit included), so that one reader takes both."""
    args = ("--road", "harmonic", "--duration", "12", "--settle", "10", "--g", "900", "--tau", "0.05")
    compare = run_json("compare", "--controllers", "passive,delay", *args)
    simulate = run_json("simulate", "--controller", "delay", *args)
    assert compare["loop"] == simulate["loop"]
    assert compare["loop"]["channels"][0]["gain_unit"] == "N/m"


# ------------------------------------------------------------------ compare: every road of simulate
def _profile(path, t, x):
    path.write_text("time,displacement\n" + "".join(f"{a:.6f},{b:.9e}\n" for a, b in zip(t, x)))
    return path


@pytest.mark.parametrize("model", ["half-car", "quarter-car", "half-car-seat", "full-car"])
def test_compare_takes_every_road_simulate_takes_on_every_model(model, tmp_path):
    import numpy as np

    t = np.arange(0.0, 3.0005, 1e-3)
    csv = _profile(tmp_path / "p.csv", t, 0.01 * np.sin(8.0 * t))
    runs = {"iso8608-C-20mps": ("--road", "random", "--road-class", "C", "--speed", "20"),
            "bump": ("--road", "bump", "--height", "0.03"), "file": ("--road", "file", "--file", str(csv))}
    for scenario, road in runs.items():
        out = run_json("compare", "--model", model, *road, "--duration", "3", "--settle", "0.5",
                       "--controllers", "passive,skyhook")
        assert out["scenario"] == scenario and out["model"] == model
        assert set(out["controllers"]) == {"passive", "skyhook"} and out["stable"] is True
        assert all(v > 0 for v in out["controllers"]["passive"]["rms"].values()), scenario
    assert out["road"]["kind"] == "file"


def test_compare_iso_road_converges_to_the_exact_steady_state():
    """ISO 8608 class C at 20 m/s on the quarter car: the simulated RMS over 25 s against the
    frequency-domain steady state of the road's 300 lines (the finite window's cross terms
    leave a few percent)."""
    out = run_json("compare", "--model", "quarter-car", "--road", "random", "--road-class", "C", "--speed", "20",
                   "--duration", "30", "--settle", "5", "--controllers", "passive,lqr")
    assert (out["road"]["road_class"], out["road"]["speed"]) == ("C", 20.0)
    for name in ("passive", "lqr"):
        entry = out["controllers"][name]
        for q, exact in entry["exact_steady_state_rms"].items():
            assert entry["rms"][q] == pytest.approx(exact, rel=0.06), (name, q)


def test_compare_bump_options_reach_the_run_linearly():
    """A linear loop's RMS scales with the bump's height, and a pothole gives the bump's RMS."""
    args = ("compare", "--model", "half-car-seat", "--road", "bump", "--duration", "5", "--settle", "0",
            "--controllers", "passive,lqr")
    base, double, hole = (run_json(*args, "--height", h) for h in ("0.02", "0.04", "-0.02"))
    for name in ("passive", "lqr"):
        for q, value in base["controllers"][name]["rms"].items():
            assert double["controllers"][name]["rms"][q] == pytest.approx(2.0 * value, rel=1e-9), q
            assert hole["controllers"][name]["rms"][q] == pytest.approx(value, rel=1e-9), q


@pytest.mark.parametrize("model", [None, "quarter-car"])
def test_compare_measured_profile_of_the_paper_sine_gives_the_harmonic_road(model, tmp_path):
    """The paper's harmonic road sampled every 1 ms in a file against the road itself."""
    import numpy as np

    t = np.arange(0.0, 12.0005, 1e-3)
    csv = _profile(tmp_path / "sine.csv", t, 0.05 * np.sin(6.6 * t))
    vehicle = () if model is None else ("--model", model)
    args = ("--duration", "12", "--settle", "10", "--controllers", "passive,skyhook", *vehicle)
    road = run_json("compare", "--road", "harmonic", *args)
    measured = run_json("compare", "--road", "file", "--file", str(csv), *args)
    for name in ("passive", "skyhook"):
        for q, value in road["controllers"][name]["rms"].items():
            assert measured["controllers"][name]["rms"][q] == pytest.approx(value, rel=1e-4), (name, q)


@pytest.mark.parametrize("model, signal, seat", [("half-car-seat", "passenger_acceleration", True),
                                                 ("half-car", "body_acceleration", False),
                                                 (None, "passenger_acceleration", True)])
def test_compare_reports_iso_2631_comfort_at_the_seat(model, signal, seat):
    vehicle = () if model is None else ("--model", model)
    args = ("compare", "--road", "harmonic", "--duration", "12", "--settle", "10", "--controllers", "passive,lqr",
            *vehicle)
    out = run_json(*args)
    comfort = out["iso2631"]
    assert (comfort["signal"], comfort["seat"]) == (signal, seat)
    for window in ("steady_state", "with_transient"):
        assert set(comfort[window]) == {"passive", "lqr"}
    passive = comfort["steady_state"]["passive"]
    assert passive["signal"] == signal and passive["a_w"] > 0 and passive["vdv"] > 0 and passive["comfort"]
    # the same run in simulate gives the same seat a_w
    sim = run_json("simulate", "--road", "harmonic", "--duration", "12", "--settle", "10", "--controller", "lqr",
                   *vehicle)
    assert sim["iso2631"]["a_w"] == pytest.approx(comfort["steady_state"]["lqr"]["a_w"], rel=1e-9)
    text = run_cli(*args).stdout
    assert f"ISO 2631-1 at {signal}" in text and ("no seat or driver node" in text) is (not seat)


@pytest.mark.parametrize("model", [None, "quarter-car"])
def test_compare_random_road_seed_draws_a_new_road(model):
    vehicle = () if model is None else ("--model", model)
    args = ("compare", "--road", "random", "--duration", "4", "--settle", "2", "--controllers", "passive", *vehicle)
    default, same, other = run_json(*args), run_json(*args, "--seed", "2021"), run_json(*args, "--seed", "5")
    assert other["road"]["seed"] == 5 and default["road"]["seed"] == 2021
    assert same["controllers"]["passive"]["rms"] == default["controllers"]["passive"]["rms"]
    assert other["controllers"]["passive"]["rms"] != default["controllers"]["passive"]["rms"]


def test_a_quarter_car_renamed_seat_quarter_car_is_compared_as_what_it_is(tmp_path):
    """Structure, not names: the quarter car exported under the paper's preset name is compared
    (and reported) as a quarter car, with no seat and no backstepping."""
    text = run_cli("models", "--export", "quarter-car").stdout
    path = tmp_path / "renamed.toml"
    path.write_text(text.replace('name = "quarter-car"', 'name = "seat-quarter-car"', 1))
    out = run_json("compare", "--model", str(path), "--road", "harmonic", "--duration", "12", "--settle", "10")
    assert out["model"] == "seat-quarter-car" and "backstepping" not in out["controllers"]
    assert "paper_table" not in out
    assert (out["iso2631"]["signal"], out["iso2631"]["seat"]) == ("body_acceleration", False)
    proc = run_cli("reproduce", "--model", str(path), "--quick", "--out", str(tmp_path / "report"))
    assert proc.returncode == 0, proc.stderr
    assert "backstepping: derived for the paper's seat-quarter-car structure only" in proc.stdout
