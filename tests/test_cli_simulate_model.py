"""simulate --model: any vehicle through simulate_plant, outputs by the model's names."""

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
    (("--controller", "lqr"), ("--controller lqr", "passive or delay")),
    (("--controller", "delay", "--g", "1"), ("--g/--tau", "2 delayed channels")),
    (("--channel", "front:g=1,tau=0.1"), ("--channel", "--controller passive")),
    (("--controller", "delay", "--channel", "front:g=1,tau=0.0001"), ("tau = 0.0001", "at least the step")),
])
def test_refusals_name_the_option(args, words):
    proc = run_cli("simulate", "--model", "half-car", "--road", "random", "--duration", "3", *args)
    assert_one_line_error(proc, *words)
