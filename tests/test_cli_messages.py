"""Every error message names the option as the user typed it and echoes the value as
typed; every command that checks a closed loop reports it with the same JSON keys."""

import json

import pytest

from cli_helpers import assert_one_line_error, run_cli
from tdsuspension.cli import main


def _error_line(capsys, argv) -> str:
    code = main(argv)
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and err[0].startswith("tdsuspension: error: "), (code, err)
    return err[0]


HARMONIC = ["--road", "harmonic"]

# (command line, fragment the message must contain, internal name it must not show)
BAD_LINES = [
    (["frf", "--g", "1e999"], "--g = 1e999 is not allowed: must be finite", "= inf"),
    (["frf", "--tau", "-1e999"], "--tau = -1e999 is not allowed: must be finite", "= -inf"),
    (["frf", "--points", "1"], "--points = 1 is not allowed: must be >= 3", None),
    (["frf", "--omega-max", "0.01"], "--omega-max = 0.01 is not allowed: must be > --omega-min = 0.1",
     "omega_max"),
    (["frf", "--omega-min", "300"], "--omega-max = 200.0 is not allowed: must be > --omega-min = 300",
     "omega_min"),
    (["frf", "--omega-min", "1e999"], "--omega-min = 1e999 is not allowed", "omega_min"),
    (["frf", "--set", "c2=1e999"], "--set c2 = 1e999 is not allowed: must be finite", "= inf"),
    (["frf", "--set", "m_p=-70"], "--set m_p = -70 is not allowed: must be > 0", None),
    (["params", "--tau", "-1"], "--tau = -1 is not allowed: must be >= 0", None),
    (["params", "--g", "1e300"], "--g = 1e300 is not allowed", None),
    (["stability", "--tau-max", "0"], "--tau-max = 0 is not allowed: must be > 0", "tau_max"),
    (["stability", "--g", "1e300"], "--g = 1e300 is not allowed: |g| must be <= 1e+08", None),
    (["stability-map", "--plane", "g-tau", "--g-max", "1e999"], "--g-max = 1e999 is not allowed", "= inf"),
    (["stability-map", "--plane", "g-tau", "--tau-min", "-1"], "--tau-min = -1 is not allowed: must be >= 0",
     None),
    (["simulate", *HARMONIC, "--amplitude", "1e999"], "--amplitude = 1e999 is not allowed: must be finite",
     "= inf"),
    (["simulate", *HARMONIC, "--omega", "-1"], "--omega = -1 is not allowed: must be > 0", None),
    (["simulate", *HARMONIC, "--dt", "0"], "--dt = 0 is not allowed: must be > 0", None),
    (["simulate", "--road", "random", "--band", "0", "5"], "--band F1 = 0 is not allowed: must be > 0",
     "f_min"),
    (["simulate", "--road", "random", "--band", "3", "2"],
     "--band F2 = 2 is not allowed: must be > --band F1 = 3", "f_max"),
    (["simulate", "--road", "random", "--intervals", "0"], "--intervals = 0 is not allowed: must be >= 1",
     "n_intervals"),
    (["simulate", "--road", "random", "--seed", "-1"], "--seed = -1 is not allowed: must be >= 0", None),
    (["simulate", "--road", "bump", "--length", "-1"], "--length = -1 is not allowed: must be > 0", None),
    (["simulate", *HARMONIC, "--controller", "lqr", "--force-limit", "0"],
     "--force-limit = 0 is not allowed: must be > 0", "force_limit"),
    (["compare", *HARMONIC, "--g", "1e999", "--tau", "0.1"], "--g = 1e999 is not allowed: must be finite",
     None),
    (["optimize", *HARMONIC, "--particles", "1"], "--particles = 1 is not allowed: must be >= 2", None),
    (["optimize", *HARMONIC, "--g-bounds", "5", "5"], "--g-bounds 5 5 is not allowed", "g_bounds"),
    (["optimize", *HARMONIC, "--tau-bounds", "0", "1e999"], "--tau-bounds 0 1e999", "tau_bounds"),
    (["optimize", *HARMONIC, "--z-max", "0"], "--z-max = 0 is not allowed: must be > 0", "z_max"),
    (["optimize", "--road", "random", "--road-seed", "-1"], "--road-seed = -1 is not allowed: must be >= 0",
     None),
    (["evaluate", *HARMONIC, "--g", "nan", "--tau", "0.1"], "--g = nan is not allowed: must be finite", None),
    (["evaluate", *HARMONIC, "--g", "1", "--tau", "1e999"], "--tau = 1e999 is not allowed: must be finite",
     None),
    (["evaluate", *HARMONIC, "--g", "1", "--tau", "0.1", "--force-limit", "-5"],
     "--force-limit = -5 is not allowed: must be > 0", "force_limit"),
]


@pytest.mark.parametrize("argv, fragment, internal", BAD_LINES, ids=[" ".join(a) for a, _, _ in BAD_LINES])
def test_messages_name_the_option_and_the_value_as_typed(capsys, argv, fragment, internal):
    line = _error_line(capsys, argv)
    assert fragment in line
    if internal is not None:
        assert internal not in line


def test_the_console_script_prints_the_typed_option_too():
    assert_one_line_error(run_cli("frf", "--omega-max", "1e999", process=True),
                          "--omega-max = 1e999 is not allowed")


def _json(capsys, argv) -> tuple[int, dict]:
    code = main(argv + ["--json"])
    return code, json.loads(capsys.readouterr().out)


@pytest.mark.parametrize("evaluator", ["time", "spectral"])
def test_evaluate_reports_an_unstable_loop_as_simulate_does(capsys, evaluator):
    code, out = _json(capsys, ["evaluate", *HARMONIC, "--evaluator", evaluator,
                               "--g", "1.5e5", "--tau", "0.046"])
    assert code == 1
    assert out["stable"] is False and out["simulated"] is False
    assert out["force_limit"] is None


def test_evaluate_of_a_stable_loop_says_whether_it_simulated(capsys):
    code, out = _json(capsys, ["evaluate", *HARMONIC, "--evaluator", "spectral", "--g", "1000", "--tau", "0.1"])
    assert code == 0 and out["stable"] is True and out["simulated"] is False


def test_compare_reports_an_unstable_loop_as_simulate_does(capsys):
    code, out = _json(capsys, ["compare", *HARMONIC, "--controllers", "passive,delay", "--g", "1.5e5",
                               "--tau", "0.046", "--duration", "1", "--settle", "0.5"])
    assert code == 1
    assert out["stable"] is False and out["simulated"] is False
    delay, passive = out["controllers"]["delay"], out["controllers"]["passive"]
    assert delay["stable"] is False and delay["simulated"] is False and delay["bounded"] is None
    assert delay["diverged_at"] is None
    assert delay["closed_loop_stability"]["stable"] is False
    assert passive["stable"] is True and passive["simulated"] is True and passive["bounded"] is True
