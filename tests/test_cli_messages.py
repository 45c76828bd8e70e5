"""Every error message names the option as the user typed it and echoes the value as
typed; every command that checks a closed loop reports it with the same JSON keys."""

import json
import re

import pytest

from cli_helpers import assert_one_line_error, run_cli
from tdsuspension.cli import main


def _error_line(capsys, argv) -> str:
    code = main(argv)
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and err[0].startswith("tdsuspension: error: "), (code, err)
    return err[0]


HARMONIC = ["--road", "harmonic"]
HALF_CAR = [*HARMONIC, "--model", "half-car"]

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
    # text options: the value once, as typed, and the offending part of it in the reason
    (["optimize", *HALF_CAR, "--tune", "g_middle"],
     "--tune = 'g_middle' is not allowed: model 'half-car' has no variable 'g_middle' (its variables: g_front",
     None),
    (["optimize", *HALF_CAR, "--tune", "g_front, g_middle"],
     "--tune = 'g_front, g_middle' is not allowed: model 'half-car' has no variable 'g_middle'", None),
    (["optimize", *HALF_CAR, "--tune", "g_front,g_front"],
     "--tune = 'g_front,g_front' is not allowed: g_front is given twice", None),
    (["optimize", *HALF_CAR, "--tune", ""], "--tune = '' is not allowed: name at least one of g_front", None),
    (["optimize", *HALF_CAR, "--tune", "g_front", "--bounds", "g_rear=0:1"],
     "--bounds 'g_rear=0:1' is not allowed: g_rear is not tuned (tuned: g_front)", None),
    (["optimize", *HALF_CAR, "--bounds", "tau_front=0:1e9"],
     "--bounds 'tau_front=0:1e9' is not allowed: delays must be within [0, 100] s", "1e+09"),
    (["optimize", *HALF_CAR, "--bounds", "g_front=5:1"],
     "--bounds 'g_front=5:1' is not allowed: must have finite ends, low < high", None),
    (["optimize", *HALF_CAR, "--g-bounds", "5", "1"],
     "--g-bounds 5 1 is not allowed: must have finite ends, low < high", "--bounds"),
    (["optimize", *HARMONIC, "--robust", "mean"], "--robust = 'mean' is not allowed without --population", None),
    (["stability", "--model", "half-car", "--chart", "tau_front,tau_front"],
     "--chart = 'tau_front,tau_front' is not allowed: must be two different names", None),
    (["stability", "--model", "half-car", "--chart", "tau_front,g_front", "--chart-x", "0:1e9"],
     "--chart-x = '0:1e9' is not allowed: delays must be within [0, 100] s", None),
    (["stability-map", "--plane", "g1-zeta2", "--model", "half-car"],
     "--model = 'half-car' is not allowed with --plane g1-zeta2", None),
    (["stability-map", "--plane", "g-tau", "--model", "half-car", "--chart-channel", "middle"],
     "--chart-channel = 'middle' is not allowed for model 'half-car'", None),
]


def shows_the_value_once(line: str, argv: list[str]) -> bool:
    """Whether a refusal ``OPTION [LABEL] [=] VALUE is not allowed...`` (or ``contains``) of an option typed in
    `argv` shows, before "is not allowed", that option's value once and as typed (one of its
    values, for an option with several): ``--tune g_middle 'g_middle'`` or ``--bounds
    'g_x=1:2' g_x=...`` show it twice, ``--bounds tau_front=0:1e+09`` not as typed."""
    subject = re.split(r" (?:(?:is|are) not allowed|contains |has )", line.removeprefix("tdsuspension: error: "))[0]
    option, _, shown = subject.partition(" ")
    if option not in argv:
        return True                    # a default or a derived quantity, not the typed option
    start = argv.index(option) + 1
    end = next((i for i in range(start, len(argv)) if argv[i].startswith("--")), len(argv))
    typed = argv[start:end]
    shown = re.sub(r"^[A-Z][A-Z0-9]* (?==)", "", shown).removeprefix("= ")     # "--band F1 = 0"
    forms = {" ".join(typed), repr(" ".join(typed)), *typed, *map(repr, typed)}
    return shown in forms or re.sub(r" = ", "=", shown) in forms                # "--set c2 = 1e999"


@pytest.mark.parametrize("line, argv, once", [
    ("tdsuspension: error: --tune g_middle 'g_middle' is not allowed: x", ["--tune", "g_middle"], False),
    ("tdsuspension: error: --tune 'g_front,g_front' 'g_front' is not allowed twice",
     ["--tune", "g_front,g_front"], False),
    ("tdsuspension: error: --bounds 'g_x=1:2' g_x=... is not allowed: x", ["--bounds", "g_x=1:2"], False),
    ("tdsuspension: error: --bounds tau_front=0:1e+09 is not allowed: x", ["--bounds", "tau_front=0:1e9"], False),
    ("tdsuspension: error: --tune = 'g_middle' is not allowed: x", ["--tune", "g_middle"], True),
    ("tdsuspension: error: --band F2 = 2 is not allowed: x", ["--band", "3", "2"], True),
    ("tdsuspension: error: --set c2 = 1e999 is not allowed: x", ["--set", "c2=1e999"], True),
])
def test_the_value_check_tells_a_repeated_value(line, argv, once):
    assert shows_the_value_once(line, argv) is once


@pytest.mark.parametrize("argv, fragment, internal", BAD_LINES, ids=[" ".join(a) for a, _, _ in BAD_LINES])
def test_messages_name_the_option_and_the_value_as_typed(capsys, argv, fragment, internal):
    line = _error_line(capsys, argv)
    assert fragment in line
    if internal is not None:
        assert internal not in line
    assert shows_the_value_once(line, argv), line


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
