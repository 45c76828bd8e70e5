"""`tdsuspension optimize` and `tdsuspension evaluate` through the command line (tests/cli_helpers.py)."""

import io
import json

import pytest

from cli_helpers import assert_one_line_error, run_cli, run_json
from tdsuspension.optimize import evaluate_feedback
from tdsuspension.scenarios import PAPER_HARMONIC_OPTIMUM, get_scenario

KEYS = {"g", "tau", "objective", "terms", "feasible", "history", "evaluations", "seconds", "seed"}


def test_optimize_harmonic_spectral_json(tmp_path):
    png = tmp_path / "fig5.png"
    out = run_json("optimize", "--road", "harmonic", "--evaluator", "spectral", "--seed", "4",
                   "--plot", str(png))
    assert KEYS <= set(out) and out["feasible"] is True
    assert out["search_evaluations"] == 4000 and out["seed"] == 4 and out["method"] == "adaptive-pso"
    assert out["evaluations"] == 4000 + out["polish"]["evaluations"]
    assert len(out["history"]["best"]) == len(out["history"]["mean"]) == 100
    assert set(out["terms"]) == {"passenger_acceleration", "body_acceleration",
                                 "suspension_deflection", "tire_dynamic_load"}
    assert abs(abs(out["g"]) - 18815.1535) < 1.0           # a delayed resonator
    assert out["paper"]["objective"] == pytest.approx(out["objective"], rel=1e-5)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    again = run_json("optimize", "--road", "harmonic", "--evaluator", "spectral", "--seed", "4")
    assert again["history"] == out["history"] and again["g"] == out["g"]


def test_optimize_time_domain_random_small_budget_and_text_output():
    proc = run_cli("optimize", "--road", "random", "--particles", "6", "--iterations", "3",
                   "--method", "de", "--road-seed", "7", "--tau-bounds", "0.1", "1.5")
    # 18 evaluations find no feasible point on this road: the check failed, exit code 1
    assert proc.returncode == 1, proc.stderr
    assert "no feasible point was found" in proc.stdout
    assert proc.stderr == ""                 # no progress bar: stderr is not a terminal
    assert "method: de, 6 particles x 3 iterations" in proc.stdout
    assert "paper's optimum: g = -33108.79989 N/m" in proc.stdout
    assert "18 evaluations" in proc.stdout


def test_evaluate_json_matches_the_library():
    g, tau = PAPER_HARMONIC_OPTIMUM
    out = run_json("evaluate", "--road", "harmonic", "--g", repr(g), "--tau", repr(tau),
                   "--evaluator", "spectral")
    ref = evaluate_feedback(get_scenario("paper-harmonic"), g, tau, evaluator="spectral")
    assert out["objective"] == ref.objective[0] and out["feasible"] is True
    assert out["scenario"] == "paper-harmonic" and out["window"] == {"kind": "stationary"}
    proc = run_cli("evaluate", "--road", "random", "--g", "3e5", "--tau", "0.5", "--json")
    assert proc.returncode == 1, proc.stderr           # unstable: reported, not evaluated
    unstable = json.loads(proc.stdout)
    assert unstable["stable"] is False
    assert unstable["objective"] is None and unstable["violated"] == ["stable"]
    text = run_cli("evaluate", "--road", "harmonic", "--g", "1.5e5", "--tau", "0.046", "--evaluator", "spectral")
    assert text.returncode == 1 and "UNSTABLE" in text.stdout


def test_progress_bar_only_on_a_terminal(monkeypatch, capsys):
    from tdsuspension.cli import main

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    fake = Terminal()
    monkeypatch.setattr("sys.stderr", fake)
    assert main(["optimize", "--road", "harmonic", "--evaluator", "spectral", "--particles", "5",
                 "--iterations", "4"]) == 0
    assert "optimize [" in fake.getvalue() and "4/4" in fake.getvalue()
    fake.truncate(0)
    fake.seek(0)
    assert main(["optimize", "--road", "harmonic", "--evaluator", "spectral", "--particles", "5",
                 "--iterations", "4", "--json"]) == 0
    assert fake.getvalue() == ""
    capsys.readouterr()


@pytest.mark.parametrize("args, fragments", [
    (("optimize", "--road", "harmonic", "--road-seed", "3"), ("--road-seed is not allowed",)),
    (("optimize", "--road", "harmonic", "--tau-bounds", "-1", "2"), ("--tau-bounds -1 2 is not allowed",)),
    (("optimize", "--road", "harmonic", "--iterations", "0"), ("iterations = 0 is not allowed",)),
    (("optimize", "--road", "bump"), ("--road", "invalid choice")),
    (("optimize", "--road", "harmonic", "--evaluator", "spectral", "--force-limit", "300"),
     ("--force-limit is not allowed with --evaluator spectral",)),
    (("evaluate", "--road", "harmonic", "--g", "1e4", "--tau", "0.1", "--force-limit", "0"),
     ("--force-limit = 0 is not allowed",)),
    # a budget that would run for days is refused before anything runs
    (("optimize", "--road", "harmonic", "--particles", "10000", "--iterations", "100000"),
     ("particles x iterations x simulation steps = 10000 x 100000 x 20000 is not allowed", "at most 1e+10")),
    (("optimize", "--road", "harmonic", "--evaluator", "spectral", "--particles", "10000",
      "--iterations", "1000"), ("particles x iterations = 10000 x 1000 is not allowed", "at most 2e+06")),
    (("evaluate", "--road", "harmonic", "--g", "1e4"), ("--tau",)),
    (("evaluate", "--road", "harmonic", "--g", "1e4", "--tau", "0.1", "--z-max", "-1"),
     ("--z-max = -1 is not allowed",)),
])
def test_errors_are_one_line(args, fragments):
    assert_one_line_error(run_cli(*args), *fragments)


@pytest.mark.parametrize("tau, fragment", [("-0.1", "tau = -0.1"), ("-1e-300", "tau = -1e-300")])
def test_evaluate_a_negative_delay_is_bad_input_not_an_unstable_loop(tau, fragment):
    """g = 1000 N/m is delay-independent stable: a negative delay is an error (exit 2),
    never reported as an UNSTABLE closed loop (exit 1)."""
    assert_one_line_error(run_cli("evaluate", "--road", "harmonic", "--g", "1000", "--tau", tau),
                          fragment, ">= 0")


def test_an_optimum_on_the_lower_delay_bound_is_pointed_out():
    """On the paper's random road the best design found has tau -> 0 (no delay): the
    output says so and how to ask for the best delayed design instead."""
    out = run_json("optimize", "--road", "random", "--evaluator", "spectral")
    assert out["tau"] < 1e-3 and "lower delay bound" in out["note"]
    delayed = run_json("optimize", "--road", "random", "--evaluator", "spectral",
                       "--tau-bounds", "0.01", "2")
    assert delayed["tau"] >= 0.01 + 1e-3 and "note" not in delayed


def test_optimize_and_evaluate_with_an_actuator_limit():
    g, tau = PAPER_HARMONIC_OPTIMUM
    point = ("evaluate", "--road", "harmonic", "--g", repr(g), "--tau", repr(tau))
    ideal, limited = run_json(*point), run_json(*point, "--force-limit", "300")
    assert limited["objective"] > ideal["objective"]
    out = run_json("optimize", "--road", "harmonic", "--particles", "6", "--iterations", "2",
                   "--force-limit", "300", "--no-polish")
    assert out["force_limit"] == 300.0 and out["evaluations"] == 12


def test_evaluate_on_another_model_uses_its_objective_and_the_exact_steady_state():
    # the quarter car on the harmonic road: one line, so the RMS is |H| a / sqrt(2) exactly,
    # with |H| from the closed form of the passive quarter car (g = 0 channel aside)
    import numpy as np

    out = run_json("evaluate", "--model", "quarter-car", "--road", "harmonic", "--g", "2000", "--tau", "0.05")
    assert out["model"] == "quarter-car" and out["evaluator"] == "spectral"
    assert set(out["terms"]) == {"body_acceleration", "suspension_deflection", "tire_dynamic_load"}
    assert out["constraints"]["stable"] is True
    m_s, m_u, k2, c2, k3, w, a = 345.0, 40.5, 16000.0, 1500.0, 190000.0, 6.6, 0.05
    s = 1j * w
    z2 = c2 * s + k2
    det = (m_s * s**2 + z2) * (m_u * s**2 + z2 + k3) - z2**2
    body = abs(s**2 * z2 * k3 / det)
    assert out["passive_rms"]["body_acceleration"] == pytest.approx(body * a / np.sqrt(2), rel=1e-10)
    assert out["limits"]["tire_dynamic_load_no_lift_off"] == pytest.approx((345.0 + 40.5) * 9.81)


def test_optimize_on_another_model_runs_without_the_papers_optimum():
    out = run_json("optimize", "--model", "quarter-car", "--road", "harmonic", "--particles", "10",
                   "--iterations", "8", "--no-polish", "--seed", "1")
    assert out["evaluator"] == "spectral" and out["paper"] is None
    assert out["feasible"] is True and 0 < out["objective"] < 1
    assert out["objective"] == pytest.approx(sum(out["terms"].values()), rel=1e-12)


@pytest.mark.parametrize("args, fragments", [
    (["evaluate", "--model", "half-car", "--road", "harmonic", "--g", "1", "--tau", "0.1"],
     ["--model = 'half-car' is not allowed here: it has 2 delayed channels"]),
    (["evaluate", "--model", "quarter-car", "--road", "harmonic", "--g", "1", "--tau", "0.1", "--evaluator",
      "time", "--force-limit", "100"], ["--force-limit is not allowed with --model = 'quarter-car'"]),
    (["optimize", "--model", "quarter-car", "--road", "harmonic", "--z-max", "0.2"],
     ["--z-max is not allowed with --model = 'quarter-car'"]),
])
def test_paper_only_options_on_another_model_are_refused_in_one_line(args, fragments):
    assert_one_line_error(run_cli(*args), *fragments)


def _option_help(command: str, option: str) -> str:
    """The help text of `option` in `tdsuspension COMMAND --help`, as argparse holds it."""
    from tdsuspension.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._subparsers._group_actions if hasattr(a, "choices")).choices[command]
    return " ".join(next(a.help for a in sub._actions if option in a.option_strings).split())


def test_the_help_says_what_each_command_does_with_a_model_and_its_spectrum():
    """evaluate evaluates (it does not optimise) and takes --channel; optimize also tunes
    --tune's variables and, with --population, takes the study file's spectrum; --set names a
    model's parameters where the command takes --model."""
    evaluate, optimize = _option_help("evaluate", "--model"), _option_help("optimize", "--model")
    assert "optimised" not in evaluate and "evaluated" in evaluate and "--channel" in evaluate
    assert "optimised" in optimize and "--tune" in optimize
    assert "with --population: the study file's spectrum" in _option_help("optimize", "--spectrum")
    assert "--population" not in _option_help("evaluate", "--spectrum")
    for command in ("evaluate", "optimize", "simulate", "frf", "params"):
        assert "with --model the model's parameter names" in _option_help(command, "--set"), command


def test_the_terms_table_shows_a_missing_value_as_a_dash():
    """An output without a value (not evaluated, or a passive reference without one) is '-'
    in the text table, never a TypeError from the command."""
    from tdsuspension.cli.optimize import _terms_lines

    ev = {"terms": {"body_acceleration": None, "tire_dynamic_load": None},
          "rms": {"body_acceleration": None, "tire_dynamic_load": 120.0},
          "ratios": {"body_acceleration": None, "tire_dynamic_load": None},
          "passive_rms": {"body_acceleration": None, "tire_dynamic_load": None}}
    lines = _terms_lines(ev)
    assert lines[1].split() == ["body_acceleration", "-", "-", "-", "-"]
    assert lines[2].split() == ["tire_dynamic_load", "120", "-", "-", "-"]
