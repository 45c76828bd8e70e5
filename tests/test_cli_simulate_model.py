"""simulate --model: any vehicle through simulate_plant, outputs by the model's names; the
paper's preset with every controller against the paper's own simulator (the default path)."""

import re

import numpy as np
import pytest

from cli_helpers import assert_one_line_error, run_cli, run_json

PAPER = ("passenger_acceleration", "body_acceleration", "suspension_deflection", "tire_dynamic_load")


def test_the_papers_preset_through_the_plant_gives_the_papers_run():
    """Two paths (the paper's kernel and ride metrics; the generic kernel on the plant)."""
    options = ("simulate", "--road", "harmonic", "--controller", "delay", "--g", "3000", "--tau", "0.5",
               "--duration", "12", "--hold", "cubic")
    paper = run_json(*options)
    plant = run_json(*options, "--model", "seat-quarter-car")
    assert plant["model"] == "seat-quarter-car" and plant["stability_method"] == "one delay"
    assert plant["stable"] is True and plant["simulated"] is True and plant["bounded"] is True
    for name in PAPER:
        assert plant["rms"][name] == pytest.approx(paper["rms"][name], rel=1e-7), name
        assert plant["peak"][name] == pytest.approx(paper["peak"][name], rel=1e-7), name
    assert {"wheel_acceleration", "seat_deflection", "actuator_force"} <= set(plant["rms"])


def test_several_channels_by_name_and_an_unstable_loop_refused(tmp_path):
    csv = tmp_path / "half.csv"
    out = run_json("simulate", "--model", "half-car", "--road", "random", "--duration", "3", "--controller",
                   "delay", "--channel", "front:g=4000,tau=0.1", "--channel", "rear:g=-3000,tau=0.07",
                   "--csv", str(csv))
    assert out["stability_method"] == "several delays" and out["stable"] is True
    assert [c["name"] for c in out["channels"]] == ["front", "rear"]
    assert {"front_force", "rear_force", "body_pitch_acceleration"} <= set(out["rms"])
    header = csv.read_text().splitlines()[0].split(",")
    assert header[0] == "time" and set(header[1:]) == set(out["rms"])
    proc = run_cli("simulate", "--model", "half-car", "--road", "harmonic", "--duration", "2", "--settle", "1",
                   "--controller", "delay", "--channel", "front:g=3e5,tau=0.12", "--channel",
                   "rear:g=3e5,tau=0.0731")
    assert proc.returncode == 1 and "UNSTABLE" in proc.stdout and "not simulated" in proc.stdout


@pytest.mark.parametrize("args, words", [
    (("--sensor", "wheel_velocity"), ("--sensor", "paper's model")),
    (("--controller", "backstepping"), ("--controller backstepping", "derived for the paper's")),
    (("--controller", "skyhook", "--channel", "front:g=1,tau=0.1"), ("--channel", "--controller skyhook")),
    (("--controller", "delay", "--g", "1"), ("--g/--tau", "2 delayed channels")),
    (("--controller", "passive", "--channel", "front:g=1,tau=0.1"), ("--channel", "--controller passive")),
    (("--controller", "delay"), ("--controller delay", "declares none", "--channel")),
])
def test_refusals_name_the_option(args, words):
    proc = run_cli("simulate", "--model", "half-car", "--road", "random", "--duration", "3", *args)
    assert_one_line_error(proc, *words)


def _table(text: str) -> dict[str, tuple[float, ...]]:
    """The rows ``name  RMS  peak [passive RMS]`` of a simulate text table."""
    rows = {}
    for line in text.splitlines():
        m = re.fullmatch(r"\s+([a-z_]+)((?:\s+[-+0-9.e]+){2,3})", line)
        if m:
            rows[m.group(1)] = tuple(float(x) for x in m.group(2).split())
    return rows


@pytest.mark.parametrize("road", ["harmonic", "random"])
@pytest.mark.parametrize("controller", ["passive", "delay", "skyhook", "skyhook-semiactive", "lqr", "backstepping"])
def test_each_controller_on_the_papers_preset_equals_the_papers_simulator(controller, road):
    """The same gains (the paper's optimum for the delayed feedback, the tuned skyhook and
    backstepping, the LQR from the road's objective) on the generic kernel: the RMS and
    peaks of the four ride quantities and the passive reference, in the JSON and the table."""
    options = ("simulate", "--road", road, "--controller", controller, "--duration", "4", "--settle", "1")
    paper = run_json(*options)
    plant = run_json(*options, "--model", "seat-quarter-car")
    assert plant["stable"] is True and plant["bounded"] is True
    assert plant["stability_method"] == ("one delay" if controller == "delay" else "delay-free")
    for name in PAPER:
        for key in ("rms", "peak"):
            assert plant[key][name] == pytest.approx(paper[key][name], rel=1e-10, abs=0), (key, name)
        if controller != "passive":
            assert plant["passive"]["rms"][name] == pytest.approx(paper["passive"]["rms"][name], rel=1e-10, abs=0)
    if controller != "passive":       # an active law: the actuator works, unlike the passive run
        assert plant["rms"]["actuator_force"] > 0 and plant["passive"]["rms"]["actuator_force"] == 0
    text_paper, text_plant = _table(run_cli(*options).stdout), _table(run_cli(*options, "--model",
                                                                              "seat-quarter-car").stdout)
    assert all(text_plant[name] == text_paper[name] for name in PAPER), (text_plant, text_paper)
    assert len(text_paper[PAPER[0]]) == (2 if controller == "passive" else 3)


@pytest.mark.parametrize("options", [
    ("--controller", "lqr", "--force-limit", "300"),
    ("--controller", "skyhook-semiactive", "--force-limit", "200"),
    ("--controller", "delay", "--g", "15000", "--tau", "0.0004", "--dt", "0.001"),
    ("--controller", "delay", "--g", "15000", "--tau", "0.0004", "--dt", "0.001", "--hold", "cubic"),
])
def test_limiters_devices_and_delays_below_the_step_equal_the_papers_simulator(options):
    """A limiter around a state feedback, the clipped skyhook and a delay shorter than the
    step on the generic kernel, against the paper's simulator and its kernel."""
    args = ("simulate", "--road", "random", "--duration", "3", "--settle", "1", *options)
    paper = run_json(*args)
    plant = run_json(*args, "--model", "seat-quarter-car")
    assert plant["stable"] is True and plant["bounded"] is True
    for name in PAPER:
        for key in ("rms", "peak"):
            assert plant[key][name] == pytest.approx(paper[key][name], rel=1e-10, abs=0), (options, key, name)
    if "--force-limit" in options:
        limit = float(options[options.index("--force-limit") + 1])
        assert 0.0 < plant["peak"]["actuator_force"] <= limit * (1 + 1e-12)


def test_a_limited_state_feedback_and_a_short_delay_on_the_half_car():
    """Each axle's LQR force inside its limiter; two delayed channels, one shorter than the step."""
    lqr = run_json("simulate", "--model", "half-car", "--road", "random", "--duration", "3", "--controller",
                   "lqr", "--force-limit", "250")
    assert lqr["stable"] is True and lqr["bounded"] is True
    assert 0.0 < lqr["peak"]["front_force"] <= 250.0 * (1 + 1e-12)
    assert 0.0 < lqr["peak"]["rear_force"] <= 250.0 * (1 + 1e-12)
    short = run_json("simulate", "--model", "half-car", "--road", "random", "--duration", "3", "--controller",
                     "delay", "--channel", "front:g=2000,tau=0.0005", "--channel", "rear:g=1500,tau=0.02")
    assert short["stable"] is True and short["bounded"] is True and short["rms"]["front_force"] > 0.0


def _profile(tmp_path, start: float):
    t = np.arange(0.0, 6.0 + 1e-9, 0.005)
    r = start + 0.02 * np.sin(2 * np.pi * 1.3 * t) + 0.01 * np.sin(2 * np.pi * 3.1 * t + 0.4)
    path = tmp_path / "profile.csv"
    np.savetxt(path, np.column_stack([t, r]), delimiter=",", header="time,displacement", comments="")
    return path


@pytest.mark.parametrize("controller", ["passive", "delay", "lqr"])
def test_a_measured_profile_starts_in_static_equilibrium_on_its_first_sample(controller, tmp_path):
    """A profile starting 3 cm up: the paper's simulator starts at rest in equilibrium there;
    the plant's run from the same equilibrium gives its RMS, and its history equals the run
    on the profile lowered to start at 0 (the vehicle's state shifts by its static response)."""
    gains = ("--g", "18815", "--tau", "0.868") if controller == "delay" else ()
    options = ("simulate", "--road", "file", "--controller", controller, "--duration", "5", *gains)
    raised, level = _profile(tmp_path, 0.03), None
    paper = run_json(*options, "--file", str(raised))
    plant = run_json(*options, "--file", str(raised), "--model", "seat-quarter-car")
    for name in PAPER:
        assert plant["rms"][name] == pytest.approx(paper["rms"][name], rel=1e-10, abs=0), name
    # on the half car: the raised profile's accelerations and deflections are the lowered one's
    level = tmp_path / "level"
    level.mkdir()
    lowered = _profile(level, 0.0)
    half = ("simulate", "--model", "half-car", "--road", "file", "--controller",
            "passive" if controller == "delay" else controller, "--duration", "5")
    up = run_json(*half, "--file", str(raised))
    down = run_json(*half, "--file", str(lowered))
    for name in ("body_acceleration", "body_pitch_acceleration", "front_suspension_deflection",
                 "rear_tire_dynamic_load"):
        assert up["rms"][name] == pytest.approx(down["rms"][name], rel=1e-9), name


def test_the_figure_shows_the_models_outputs_and_no_input_is_overwritten(tmp_path):
    model = tmp_path / "half.toml"
    model.write_text(run_cli("models", "--export", "half-car").stdout)
    before = model.read_text()
    figure = tmp_path / "half.png"
    out = run_json("simulate", "--model", str(model), "--road", "random", "--duration", "3", "--controller",
                   "skyhook", "--plot", str(figure))
    assert out["plot"] == str(figure) and figure.stat().st_size > 10_000
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    proc = run_cli("simulate", "--model", str(model), "--road", "random", "--duration", "3", "--controller",
                   "lqr", "--plot", str(tmp_path / "half.toml"))
    assert proc.returncode == 2 and model.read_text() == before
    profile = _profile(tmp_path, 0.0)
    written = profile.read_bytes()
    proc = run_cli("simulate", "--model", "half-car", "--road", "file", "--file", str(profile), "--duration", "2",
                   "--csv", str(profile))
    assert_one_line_error(proc, "--csv", "overwrite the input")
    assert profile.read_bytes() == written


def test_the_papers_preset_through_the_plant_gives_the_papers_notes():
    """The start-up transient and the under-resolved delayed loop, in the JSON and the text,
    as the paper's own path words them."""
    options = ("simulate", "--road", "harmonic", "--controller", "delay", "--duration", "4", "--settle", "1",
               "--dt", "0.02", "--hold", "cubic")
    paper = run_json(*options)
    plant = run_json(*options, "--model", "seat-quarter-car")
    assert len(paper["notes"]) == 2 and plant["notes"] == paper["notes"] and plant["note"] == paper["note"]
    assert "under-resolves the delayed loop" in plant["note"] and "start-up transient" in plant["notes"][1]
    text = run_cli(*options, "--model", "seat-quarter-car").stdout
    assert all(f"note: {n}" in text for n in paper["notes"])


def test_a_loop_with_two_delays_gets_the_notes_from_its_own_roots():
    """Half car, distinct delays: the transient note's decay rate and the step's root are the
    loop's rightmost roots by the plant analysis (not the paper's)."""
    from tdsuspension.models import load_model
    from tdsuspension.stability import analyze_stability

    options = ("simulate", "--model", "half-car", "--road", "harmonic", "--duration", "3", "--settle", "0.5",
               "--controller", "delay", "--channel", "front:g=-20000,tau=0.02", "--channel", "rear:g=-20000,tau=0.04")
    loop = load_model("half-car").with_channel("front", gain=-2e4, delay=0.02).with_channel("rear", gain=-2e4,
                                                                                             delay=0.04)
    roots = analyze_stability(loop).spectrum.roots
    fine = run_json(*options, "--dt", "0.01")
    assert fine["closed_loop_stability"]["spectral_abscissa"] == pytest.approx(roots[0].real, rel=1e-9)
    assert len(fine["notes"]) == 1 and f"decays at {-roots[0].real:.3g} 1/s" in fine["notes"][0]
    assert "note" not in fine
    # a step that leaves |s| dt > 1 for a slowly decaying root (Re s > -10 1/s)
    slow = roots[(roots.real > -10.0) & (np.abs(roots) * 0.02 > 1.0)]
    assert slow.size
    coarse = run_json(*options, "--dt", "0.02")
    worst = slow[np.argmax(np.abs(slow))]
    assert coarse["notes"][0] == coarse["note"] and f"{worst.real:.4g}{worst.imag:+.4g}i 1/s" in coarse["note"]
    assert "--settle" in coarse["notes"][1]


@pytest.mark.parametrize("model, signal, seat", [("half-car-seat", "passenger_acceleration", True),
                                                 ("full-car", "body_acceleration", False)])
def test_simulate_model_reports_iso_2631_comfort_at_its_seat(model, signal, seat):
    out = run_json("simulate", "--model", model, "--road", "bump", "--duration", "5", "--controller", "skyhook")
    iso = out["iso2631"]
    assert (iso["signal"], iso["seat"]) == (signal, seat)
    assert iso["a_w"] > 0 and iso["vdv"] > 0 and iso["comfort"] and iso["crest_factor"] >= 1.0
    assert out["passive"]["iso2631"]["signal"] == signal
    text = run_cli("simulate", "--model", model, "--road", "bump", "--duration", "5").stdout
    assert f"ISO 2631-1 ({signal}): a_w = " in text and ("no seat or driver node" in text) is (not seat)
