import json
import os
import subprocess
import sys

import pytest

from cli_helpers import HANG, assert_one_line_error, run_cli, run_json


def test_frf_json_prints_the_passive_peaks():
    out = run_json("frf")
    h1 = out["peaks"]["H1"]
    h2 = out["peaks"]["H2"]
    assert [round(p["magnitude"], 1) for p in h1] == [15.9]
    assert [round(p["magnitude"], 2) for p in h2] == [12.46, 8.17]
    assert h2[1]["omega_rad_s"] == pytest.approx(64.9, abs=0.05)
    assert h2[1]["frequency_hz"] == pytest.approx(64.9 / (2 * 3.141592653589793), abs=0.01)


def test_frf_with_feedback_reports_both(tmp_path):
    out = run_json("frf", "--g", "18815.1535", "--tau", "0.868044", "--omega-max", "100")
    assert out["model"]["feedback"]["g"] == 18815.1535
    assert [round(p["magnitude"], 2) for p in out["passive_peaks"]["H2"]] == [12.46, 8.17]
    assert out["peaks"]["H1"][0]["magnitude"] != out["passive_peaks"]["H1"][0]["magnitude"]


def test_frf_plot_writes_a_png(tmp_path):
    target = tmp_path / "frf.png"
    proc = run_cli("frf", "--plot", str(target), cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    data = target.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000


def test_python_dash_m_works():
    proc = subprocess.run([sys.executable, "-m", "tdsuspension", "params", "--json"],
                          capture_output=True, text=True, timeout=HANG)
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out["parameters"]["k3"] == 190000.0
    assert out["static_tire_load_N"] == pytest.approx(455.5 * 9.81)
    assert out["nondimensional"]["kappa2"] == pytest.approx(23.75)


def test_params_file_and_set(tmp_path):
    path = tmp_path / "car.toml"
    path.write_text("[vehicle]\nm_s = 300\n")
    out = run_json("params", "--params", str(path), "--set", "c2=500", "--set", "k1=9000")
    assert out["parameters"]["m_s"] == 300.0
    assert out["parameters"]["c2"] == 500.0
    assert out["parameters"]["k1"] == 9000.0


def test_params_feedback_groups():
    out = run_json("params", "--g", "18815.15", "--tau", "0.868")["nondimensional"]
    assert out["g1"] == 18815.15 / 8000.0
    assert out["tau_star"] == 0.868 / out["time_scale"]
    assert run_json("params")["nondimensional"]["g1"] == 0.0
    assert_one_line_error(run_cli("params", "--tau", "-1"), "--tau = -1 is not allowed")


@pytest.mark.parametrize("args, fragments", [
    (["frf", "--set", "m_p=-70"], ["--set m_p = -70", "must be > 0"]),
    (["frf", "--set", "m_s=0"], ["--set m_s = 0", "must be > 0"]),
    (["frf", "--set", "c2=nan"], ["c2 = nan", "finite"]),
    (["frf", "--set", "mass=3"], ["'mass'", "must be one of m_p"]),
    (["frf", "--set", "c2"], ["NAME=VALUE"]),
    (["frf", "--tau", "-0.5"], ["tau = -0.5", ">= 0"]),
    (["frf", "--g", "nan"], ["g = nan", "finite"]),
    (["frf", "--g", "abc"], ["--g", "invalid float value: 'abc'"]),
    (["frf", "--omega-max", "0.01"], ["--omega-max = 0.01", "must be > --omega-min"]),
    (["frf", "--points", "1"], ["points = 1", ">= 3"]),
    (["frf", "--bogus"], ["unrecognized arguments: --bogus"]),
    (["bogus"], ["invalid choice: 'bogus'"]),
    (["frf", "--sensor", "seat"], ["--sensor", "invalid choice: 'seat'"]),
    (["params", "--params", "/nonexistent/x.toml"], ["--params", "cannot read the file"]),
])
def test_bad_input_is_one_line_exit_2(args, fragments):
    assert_one_line_error(run_cli(*args), *fragments)


@pytest.mark.parametrize("text, fragments", [
    ("m_p = = 1\n", ["not valid TOML"]),
    ("m_p = 70\nwheelbase = 2.7\n", ["'wheelbase'", "not allowed"]),
    ("m_p = -1\n", ["m_p = -1", "must be > 0"]),
])
def test_bad_toml_is_one_line_exit_2(tmp_path, text, fragments):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    assert_one_line_error(run_cli("frf", "--params", str(path)), *fragments)


def test_no_command_is_one_line_naming_the_commands_and_exits_2():
    proc = run_cli()
    assert_one_line_error(proc, "a command is required", "simulate", "reproduce", "--help")


def test_version():
    proc = run_cli("--version")
    assert proc.returncode == 0 and proc.stdout.startswith("tdsuspension ")


def test_negative_numbers_in_scientific_notation_are_values():
    out = run_json("stability", "--g", "-3.3e4")
    assert out["model"]["feedback"]["g"] == -33000.0
    assert out["delay_independent"] is True       # |g| < 102306 N/m for Table 1
    chart = run_json("stability-map", "--plane", "g-tau", "--g-min", "-4e5", "--g-max", "-1E4",
                     "--resolution", "4", "3", "--abscissa-resolution", "0", "0", "--no-paper-points",
                     "--grid")
    assert chart["g"][0] == -4e5 and chart["g"][-1] == -1e4


@pytest.mark.parametrize("argv, dest, value", [
    (["frf", "--g", "-1.5e5"], "g", -1.5e5),
    (["frf", "--omega-min", "1e-1"], "omega_min", 0.1),
    (["stability", "--g", "-3.3E+4", "--tau", "1e-3"], "g", -3.3e4),
    (["simulate", "--road", "harmonic", "--controller", "delay", "--g", "-2e4", "--tau", "0.5"], "g", -2e4),
    (["compare", "--road", "harmonic", "--g", "-1.88e4"], "g", -1.88e4),
    (["evaluate", "--road", "harmonic", "--g", "-1.8815e4", "--tau", "0.4"], "g", -1.8815e4),
    (["optimize", "--road", "harmonic", "--g-bounds", "-2e5", "2e5"], "g_bounds", [-2e5, 2e5]),
    (["stability-map", "--plane", "g1-zeta2", "--g1-min", "-3e1"], "g1_min", -30.0),
])
def test_every_command_parses_negative_exponents(argv, dest, value):
    from tdsuspension.cli import build_parser

    assert getattr(build_parser().parse_args(argv), dest) == value


@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="needs a directory where no file can be created")
@pytest.mark.parametrize("args", [
    ["frf", "--plot", "/proc/tdsuspension-audit.png"],
    ["stability", "--g", "1000", "--plot", "/proc/tdsuspension-audit.svg"],
])
def test_an_unwritable_figure_is_one_line_exit_2(args):
    """The directory exists (checked first) but the file cannot be created: no traceback."""
    assert_one_line_error(run_cli(*args), "/proc/tdsuspension-audit", "cannot write")


def test_an_unknown_option_points_to_its_commands_help():
    assert_one_line_error(run_cli("simulate", "--road", "bump", "--bogus", "1"),
                          "unrecognized arguments: --bogus 1", "see 'tdsuspension simulate --help'")
    assert_one_line_error(run_cli("--bogus"), "unrecognized arguments: --bogus", "see 'tdsuspension --help'")


def _road(tmp_path):
    road = tmp_path / "road.csv"
    road.write_text("time,displacement\n0,0\n0.5,0.01\n1,0\n")
    return road


@pytest.mark.parametrize("file, csv", [
    ("road.csv", "road.csv"), ("road.csv", "./road.csv"), ("road.csv", "sub/../road.csv"),
    ("road.csv", "soft.csv"), ("road.csv", "hard.csv"), ("soft.csv", "road.csv"), ("soft.csv", "hard.csv"),
])
def test_an_output_is_never_an_input(tmp_path, file, csv):
    """Same name, another spelling, a symbolic or hard link, either way round: refused
    before anything is written, and the input is intact."""
    road = _road(tmp_path)
    (tmp_path / "sub").mkdir()
    (tmp_path / "soft.csv").symlink_to("road.csv")
    os.link(road, tmp_path / "hard.csv")
    before = road.read_bytes()
    proc = run_cli("simulate", "--road", "file", "--file", file, "--csv", csv, cwd=tmp_path)
    assert_one_line_error(proc, f"--csv = {csv!r} is not allowed: it is the --file input ({file!r})")
    assert road.read_bytes() == before


def test_a_figure_is_never_the_parameter_file(tmp_path):
    params = tmp_path / "car.png"       # any name: the figure must not replace it
    params.write_text("m_s = 320.0\n")
    link = tmp_path / "fig.png"
    link.symlink_to(params)
    for plot in ("car.png", "fig.png"):
        assert_one_line_error(run_cli("frf", "--params", "car.png", "--plot", plot, cwd=tmp_path),
                              f"--plot = {plot!r} is not allowed: it is the --params input")
    assert params.read_text() == "m_s = 320.0\n"


def test_two_outputs_are_never_the_same_file(tmp_path):
    (tmp_path / "x.png").write_text("")
    os.link(tmp_path / "x.png", tmp_path / "y.png")
    assert_one_line_error(run_cli("simulate", "--road", "bump", "--plot", "x.png", "--csv", "y.png",
                                  cwd=tmp_path), "--csv = 'y.png' is not allowed: it is the --plot file")


LONG_NAME = "n" * 300


@pytest.mark.parametrize("args, option", [
    (["frf", "--plot", LONG_NAME + ".png"], "--plot"),
    (["simulate", "--road", "bump", "--csv", LONG_NAME + ".csv"], "--csv"),
    (["reproduce", "--quick", "--out", LONG_NAME], "--out"),
    (["reproduce", "--quick", "--out", f"new/{LONG_NAME}/c"], "--out"),
    (["frf", "--params", LONG_NAME + ".toml"], "--params"),
])
def test_a_name_longer_than_the_system_allows_is_one_line(tmp_path, args, option):
    assert_one_line_error(run_cli(*args, cwd=tmp_path), option)
    assert not (tmp_path / "new").exists()


@pytest.mark.parametrize("args, fragments", [
    (["frf", "--plot", "loop.png"], ["--plot = 'loop.png'", "symbolic links"]),
    (["frf", "--plot", "loop/f.png"], ["--plot = 'loop/f.png'", "symbolic links"]),
    (["simulate", "--road", "bump", "--csv", "loop/f.csv"], ["--csv", "symbolic links"]),
    (["reproduce", "--quick", "--out", "loop"], ["--out = 'loop'", "symbolic links"]),
    (["reproduce", "--quick", "--out", "loop/a/b"], ["--out = 'loop/a/b'", "symbolic links"]),
    (["frf", "--params", "loop.png"], ["--params = 'loop.png'", "symbolic links"]),
    (["frf", "--plot", "file.txt/f.png"], ["--plot", "is a file, not a directory"]),
    (["reproduce", "--quick", "--out", "file.txt/a"], ["--out", "is a file, not a directory"]),
    (["frf", "--params", "."], ["--params = '.'", "it is a directory"]),
])
def test_loops_and_files_for_directories_are_one_line(tmp_path, args, fragments):
    (tmp_path / "loop").symlink_to("loop")
    (tmp_path / "loop.png").symlink_to("loop.png")
    (tmp_path / "file.txt").write_text("x")
    assert_one_line_error(run_cli(*args, cwd=tmp_path), *fragments)


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full")
@pytest.mark.parametrize("args", [["params"], ["params", "--json"], ["--version"], ["frf", "--help"]])
def test_a_full_standard_output_is_one_line_exit_2(args):
    from cli_helpers import command

    with open("/dev/full", "w") as full:
        proc = subprocess.run(command() + args, stdout=full, stderr=subprocess.PIPE, text=True, timeout=HANG)
    assert_one_line_error(proc, "standard output cannot be written", "No space left on device")


@pytest.mark.skipif(os.name != "posix", reason="closes a file descriptor")
def test_a_closed_standard_output_is_one_line_exit_2():
    from cli_helpers import command

    proc = subprocess.run(command() + ["params"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                          text=True, timeout=HANG, preexec_fn=lambda: os.close(1))
    assert_one_line_error(proc, "standard output cannot be written (it is closed)")


def test_a_parameter_file_with_a_byte_order_mark_is_read(tmp_path):
    (tmp_path / "car.toml").write_bytes(b"\xef\xbb\xbf[vehicle]\r\nm_s = 320.0\r\n")
    out = run_json("params", "--params", str(tmp_path / "car.toml"))
    assert out["parameters"]["m_s"] == 320.0


@pytest.mark.parametrize("kind", ["fifo", "zero", "large"])
def test_a_parameter_file_that_is_no_file_or_too_large_is_refused_before_reading(tmp_path, kind):
    if kind == "fifo":
        path = tmp_path / "car.toml"
        os.mkfifo(path)
        fragment = "it is a FIFO"
    elif kind == "zero":
        if not os.path.exists("/dev/zero"):
            pytest.skip("needs /dev/zero")
        path, fragment = "/dev/zero", "it is a character device"
    else:
        path = tmp_path / "car.toml"
        path.write_text("# comment\n" * 120_000)
        fragment = "more than the 1048576 allowed"
    assert_one_line_error(run_cli("params", "--params", str(path)), "--params", fragment)


def test_a_model_file_is_an_input_no_output_may_overwrite(tmp_path):
    import argparse

    from tdsuspension.cli import _check_outputs
    from tdsuspension.errors import ParameterError

    model = tmp_path / "car.toml"
    model.write_text("format = 1\n")
    os.link(model, tmp_path / "car.csv")
    for dest in ("model", "export"):
        args = argparse.Namespace(**{dest: str(model)}, csv=str(tmp_path / "car.csv"))
        with pytest.raises(ParameterError, match=f"it is the --{dest} input"):
            _check_outputs(args)
        args = argparse.Namespace(**{dest: str(model)}, out=str(tmp_path))
        with pytest.raises(ParameterError, match=f"it holds the --{dest} input"):
            _check_outputs(args)
    # a preset is a name, not a file: an output of that name is no collision
    _check_outputs(argparse.Namespace(model="quarter-car", csv=str(tmp_path / "quarter-car")))


@pytest.mark.parametrize("stop, code, line", [
    ("term", 143, "tdsuspension: terminated (SIGTERM)"),
    ("int", 130, "tdsuspension: interrupted"),
])
def test_a_signal_while_the_command_is_loaded_ends_with_one_line(monkeypatch, capsys, stop, code, line):
    import signal

    import tdsuspension.cli as cli

    def interrupted():
        # what the handler raises when the signal lands during the imports of build_parser
        raise cli.Terminated(signal.SIGTERM) if stop == "term" else KeyboardInterrupt

    monkeypatch.setattr(cli, "build_parser", interrupted)
    assert cli.main(["params"]) == code
    assert capsys.readouterr().err.strip().splitlines() == [line]


def test_frf_takes_each_channel_of_a_model_and_judges_the_loop_with_several_delays():
    from tdsuspension.models import load_model
    from tdsuspension.stability import argument_principle_count

    for front, expected in (("front:g=1000,tau=0.01", True), ("front:g=-3e5,tau=0.2", False)):
        out = run_json("frf", "--model", "half-car", "--channel", front, "--channel", "rear:g=1000,tau=0.02",
                       "--points", "50")
        assert out["stable"] is expected and out["stability_method"] == "several delays"
        g, tau = (float(v.split("=")[1]) for v in front.split(":")[1].split(","))
        plant = load_model("half-car").with_channel("front", gain=g, delay=tau) \
            .with_channel("rear", gain=1000.0, delay=0.02)
        assert (argument_principle_count(plant).count == 0) is expected
    # a --channel on the paper's model is its channel, never ignored
    on = run_json("frf", "--channel", "suspension:g=18815.15,tau=0.868", "--points", "50")
    off = run_json("frf", "--points", "50")
    assert on["peaks"] != off["peaks"] and on["stable"] is True


def test_evaluate_reports_the_comfort_band_of_its_seat_a_w():
    """evaluate --model: the Annex C bands of the a_w its evaluator gives, at the seat."""
    from tdsuspension.metrics import comfort_reaction

    args = ("evaluate", "--road", "random", "--model", "half-car-seat", "--channel", "front:g=1000,tau=0.01")
    out = run_json(*args)
    iso = out["iso2631"]
    assert iso["output"] == "passenger_acceleration"
    assert iso["comfort"] == comfort_reaction(iso["a_w"]) and iso["passive_comfort"] == comfort_reaction(
        iso["passive_a_w"])
    assert f"ISO 2631-1 at passenger_acceleration: a_w = {iso['a_w']:.4g} m/s^2" in run_cli(*args).stdout


def test_reproduce_model_runs_the_sections_that_apply_and_says_which_do_not(tmp_path):
    out_dir = tmp_path / "qc"
    proc = run_cli("reproduce", "--model", "quarter-car", "--quick", "--out", str(out_dir))
    assert proc.returncode == 0, proc.stderr
    results = json.loads((out_dir / "results.json").read_text())
    assert results["model"] == "quarter-car"
    assert {"modes", "frequency", "stability", "comparison"} <= set(results)
    for road in ("paper-harmonic", "paper-random"):
        comparison = results["comparison"][road]
        assert comparison["model"] == "quarter-car" and "passive" in comparison["controllers"]
        assert comparison["iso2631"]["signal"] == "body_acceleration"
    skipped = results["not_applicable"]
    assert {"table1", "backstepping", "paper_tables", "optimisation"} <= set(skipped)
    lines = [line for line in proc.stdout.splitlines() if line.startswith("  not applicable: ")]
    assert len(lines) == len(skipped) and all(": " in line[18:] for line in lines)
    assert "## Modes" in (out_dir / "report.md").read_text()
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "notes.txt").write_text("mine")
    assert_one_line_error(run_cli("reproduce", "--model", "quarter-car", "--quick", "--out", str(tmp_path / "other")),
                          "--out", "not a model report")


#: Cheap options for every command with ``--model half-car-seat`` (``{tmp}``: a fresh
#: directory); a new command must be added here.
SEAT_MODEL_RUNS = {
    "models": (), "modes": (), "params": (), "frf": ("--points", "60"), "stability": (),
    "stability-map": ("--plane", "g-tau"),
    "simulate": ("--road", "bump", "--duration", "5"),
    "compare": ("--road", "bump", "--duration", "5", "--controllers", "passive,skyhook"),
    "optimize": ("--road", "harmonic", "--evaluator", "spectral", "--particles", "4", "--iterations", "2"),
    "evaluate": ("--road", "harmonic", "--evaluator", "spectral"),
    "reproduce": ("--quick", "--out", "{tmp}/report"),
}

_SEAT_STUDY = """format = 1
name = "seat-audit"
model = "half-car-seat"
road = "harmonic"
evaluator = "spectral"
seed = 1
samples = 2
sampling = "random"

[factors]
k_passenger = { values = [7000.0, 9000.0] }

[[controller]]
name = "passive"
"""


def _commands() -> list[str]:
    import argparse

    from tdsuspension.cli import build_parser

    action = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    return list(action.choices)


def test_the_audit_covers_every_command():
    assert set(_commands()) == set(SEAT_MODEL_RUNS) | {"study"}


@pytest.mark.parametrize("command", sorted(SEAT_MODEL_RUNS))
def test_every_command_runs_on_the_half_car_with_a_seat_or_refuses_in_one_line(command, tmp_path):
    """Each command with --model half-car-seat: a result (exit 0, or 1 for a verdict such as
    an unstable loop or no feasible design) on stdout without a traceback, or one line on
    stderr saying why the analysis does not apply (exit 2)."""
    args = [a.replace("{tmp}", str(tmp_path)) for a in SEAT_MODEL_RUNS[command]]
    proc = run_cli(command, "--model", "half-car-seat", *args)
    if proc.returncode == 2:
        assert_one_line_error(proc, "half-car-seat")
        return
    assert proc.returncode in (0, 1), (proc.returncode, proc.stderr)
    assert proc.stdout.strip() and "Traceback" not in proc.stderr


def test_a_study_runs_on_the_half_car_with_a_seat(tmp_path):
    study = tmp_path / "seat.toml"
    study.write_text(_SEAT_STUDY)
    proc = run_cli("study", "run", str(study), "--out", str(tmp_path / "out"), "--workers", "0")
    assert proc.returncode == 0, proc.stderr
    assert "ok 4" in proc.stdout
