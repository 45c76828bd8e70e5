"""The `stability` and `stability-map` commands, and the `stable` key of `frf`, run as a user would."""

import pytest

from cli_helpers import assert_one_line_error, run_cli, run_json

from tdsuspension.paper.vehicle import VehicleModel
from tdsuspension.stability import analyze_stability


def test_stability_json_for_the_harmonic_optimum():
    out = run_json("stability", "--g", "18815.1535", "--tau", "0.868044")
    assert out["stable_at_zero_delay"] is True and out["delay_independent"] is True
    assert out["real_roots_of_F"] == 0 and len(out["sign_list"]) == 12
    assert out["crossings"] == [] and out["stable_delay_intervals_s"] == [[0.0, None]]
    assert out["rightmost_root"]["real"] < 0


def test_stability_json_with_switches_matches_the_api():
    out = run_json("stability", "--g", "-110000", "--tau", "0.03", "--tau-max", "0.3")
    ref = analyze_stability(VehicleModel().with_feedback(g=-110000.0, tau=0.03), tau_max=0.3)
    assert out["delay_independent"] is False and out["real_roots_of_F"] == 8
    assert [c["direction"] for c in out["crossings"]] == [c.direction for c in ref.crossings]
    for got, want in zip(out["crossings"], ref.crossings):
        assert got["omega_rad_s"] == pytest.approx(want.omega, rel=1e-12)
        assert got["critical_delays_s"] == pytest.approx(want.critical_delays(0.3).tolist(), rel=1e-12)
    assert out["stable_delay_intervals_s"] == [list(i) for i in ref.stable_delay_intervals]
    assert out["rightmost_root"]["real"] > 0            # tau = 0.03 is in an unstable gap
    assert out["stable_at_tau"] is False


def test_stability_text_and_plot(tmp_path):
    target = tmp_path / "n.png"
    proc = run_cli("stability", "--g", "-110000", "--plot", str(target))
    assert proc.returncode == 0, proc.stderr
    assert "finitely many switches" in proc.stdout and "stable delay intervals" in proc.stdout
    assert target.read_bytes()[:4] == b"\x89PNG"


def test_stability_map_g_tau(tmp_path):
    target = tmp_path / "gtau.png"
    out = run_json("stability-map", "--plane", "g-tau", "--resolution", "60", "40",
                   "--abscissa-resolution", "8", "8", "--mark", "mine=150000,0.05",
                   "--plot", str(target))
    assert out["plane"] == "g-tau" and out["resolution"] == [60, 40]
    labels = [p["label"] for p in out["points"]]
    assert labels == ["harmonic optimum", "random optimum", "mine"]
    assert out["points"][0]["stable"] and out["points"][1]["stable"]
    assert target.stat().st_size > 10_000


def test_stability_map_g1_zeta2():
    out = run_json("stability-map", "--plane", "g1-zeta2", "--resolution", "9", "5",
                   "--g1-min", "-20", "--g1-max", "20")
    assert out["plane"] == "g1-zeta2" and out["resolution"] == [9, 5]
    assert all(p["delay_independent"] for p in out["points"])
    assert any(r["delay_independent"] for r in out["regions"])


@pytest.mark.parametrize("args, fragments", [
    (["stability", "--g", "1e4", "--tau", "-1"], ["--tau = -1", ">= 0"]),
    (["stability", "--g", "1e4", "--tau-max", "0"], ["--tau-max = 0", "> 0"]),
    (["stability-map", "--plane", "g-tau", "--resolution", "1", "5"], ["--resolution 1"]),
    (["stability-map", "--plane", "g-tau", "--mark", "oops"], ["--mark 'oops'"]),
    (["stability-map", "--plane", "g-tau", "--mark", "=1,2"], ["--mark '=1,2'", "label before '=' is empty"]),
    (["stability-map", "--plane", "g-tau", "--grid"], ["--grid is not allowed without --json"]),
    (["stability-map", "--plane", "g-tau", "--g-min", "5", "--g-max", "1"], ["--g-max = 1 is not allowed", "--g-min = 5"]),
    (["stability-map", "--plane", "x-y"], ["--plane", "invalid choice"]),
    # each bound is checked on its own first, under its own name, as a plain float
    (["stability-map", "--plane", "g-tau", "--g-min", "nan"], ["--g-min = nan", "finite"]),
    (["stability-map", "--plane", "g-tau", "--g-max", "inf"], ["--g-max = inf", "finite"]),
    (["stability-map", "--plane", "g-tau", "--tau-min", "nan"], ["--tau-min = nan", "finite"]),
    (["stability-map", "--plane", "g-tau", "--tau-min", "-1"], ["--tau-min = -1 is not allowed", ">= 0"]),
    (["stability-map", "--plane", "g1-zeta2", "--g1-min", "nan"], ["--g1-min = nan", "finite"]),
    (["stability-map", "--plane", "g1-zeta2", "--zeta2-min", "0"], ["--zeta2-min = 0", "> 0"]),
    # the other plane's options are errors, not silently ignored
    (["stability-map", "--plane", "g1-zeta2", "--tau-max", "2"], ["--tau-max is not allowed with --plane g1-zeta2"]),
    (["stability-map", "--plane", "g-tau", "--zeta2-max", "2"], ["--zeta2-max is not allowed with --plane g-tau"]),
    (["stability-map", "--plane", "g1-zeta2", "--abscissa-resolution", "0", "0"],
     ["--abscissa-resolution is not allowed with --plane g1-zeta2"]),
])
def test_bad_input_is_one_line_exit_2(args, fragments):
    assert_one_line_error(run_cli(*args), *fragments)


def test_frf_reports_closed_loop_stability():
    stable = run_json("frf", "--g", "18815.1535", "--tau", "0.868044", "--omega-max", "50",
                      "--points", "50")
    assert stable["stable"] is True
    unstable = run_cli("frf", "--g", "-110000", "--tau", "0.03", "--omega-max", "50",
                       "--points", "50")
    assert unstable.returncode == 0 and "UNSTABLE" in unstable.stdout
    passive = run_json("frf", "--omega-max", "50", "--points", "50")
    assert "stable" not in passive


def test_a_crossing_without_critical_delays_below_tau_max_says_so():
    """--tau-max 0.1 at g = 1.5e5: the 5.0 rad/s crossing's first critical delay is 0.417 s."""
    text = run_cli("stability", "--g", "1.5e5", "--tau-max", "0.1").stdout
    line = next(l for l in text.splitlines() if "crossing omega = 5.0009" in l)
    assert line.endswith("tau = none up to 0.1 s"), line
    assert "0.0450812" in next(l for l in text.splitlines() if "crossing omega = 9.574" in l)


def _far_horizon_analysis():
    # a very soft tyre under a very heavy wheel: the last possible switch is ~3.7e4 s away
    from tdsuspension.paper.parameters import VehicleParameters

    params = VehicleParameters(k3=1.0, m_u=1e7)
    return analyze_stability(VehicleModel(parameters=params).with_feedback(g=-1e8, tau=5.0))


def test_switch_horizon_is_not_listed_beyond_the_delay_limit():
    analysis = _far_horizon_analysis()
    assert analysis.switch_horizon > 100.0
    out = analysis.to_dict()
    assert out["switch_horizon_s"] == 100.0
    assert out["switch_horizon_beyond_delay_limit"] is True
    assert out["stable_at_tau"] is True


def test_stability_plot_axis_stops_at_the_delay_limit():
    import matplotlib

    matplotlib.use("Agg")
    from tdsuspension.plotting.stability import plot_stability_analysis

    fig, axes = plot_stability_analysis(_far_horizon_analysis())
    assert axes[0].get_xlim()[1] <= 100.0 * 1.06
