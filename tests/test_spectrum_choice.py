"""The two spectra of the spectral evaluators on a random road, and the study's reproduction
command.

``continuous`` integrates the road's PSD (the band quadrature of ``stationary.py``);
``lines`` sums the realisation's sinusoids (the transfer function at the lines): a midpoint
rule of the same integral, so the two agree as the lines grow, and differ by a few 1e-4
for the paper's 200 lines. The time-domain evaluator simulates the lines: past the start-up
transient it is the lines' exact steady state on its samples, up to the step error.
"""

import io
import json
import math
from contextlib import redirect_stdout

import numpy as np
import pytest

from tdsuspension.cli import main
from tdsuspension.errors import ParameterError
from tdsuspension.paper.vehicle import VehicleModel
from tdsuspension.models import load_model
from tdsuspension.optimize import SpectralEvaluator, TimeDomainEvaluator, make_evaluator
from tdsuspension.optimize.channels import SpectralMeasurement, make_channel_evaluator, DesignSpace
from tdsuspension.optimize.objective import DEFAULT_SPECTRUM, SPECTRA, PlantSpectralEvaluator
from tdsuspension.road import HarmonicRoad, RandomRoad
from tdsuspension.scenarios import PAPER_RANDOM_OPTIMUM, get_scenario

RANDOM = get_scenario("paper-random")
#: the best delayed point of the time-domain search (README) and the paper's printed optimum
G = np.array([-12700.0, PAPER_RANDOM_OPTIMUM[0]])
TAU = np.array([0.291, PAPER_RANDOM_OPTIMUM[1]])


def _objective(road, spectrum):
    return SpectralEvaluator(road=road, spectrum=spectrum).evaluate(G, TAU)


def test_the_lines_converge_to_the_continuous_spectrum_as_they_grow():
    """The lines are the midpoint rule of the PSD integral: the gap to the band quadrature
    falls as 1 / N^2 (the paper's band, N = 200 ... 3200 lines)."""
    continuous = _objective(RandomRoad.paper(seed=3), "continuous")
    gaps = []
    for n in (200, 800, 3200):
        lines = _objective(RandomRoad.paper(seed=3, n_intervals=n), "lines")
        gaps.append(np.max(np.abs(lines.objective / continuous.objective - 1)))
    assert gaps[0] > 1e-4
    # second order: a factor 16 per factor 4 in N (at least 10, allowing the resonances' curvature)
    assert gaps[1] < gaps[0] / 10 and gaps[2] < gaps[1] / 10
    assert gaps[2] < 1e-5
    # the continuous spectrum does not depend on the realisation's lines at all
    again = _objective(RandomRoad.paper(seed=3, n_intervals=800), "continuous")
    np.testing.assert_allclose(again.objective, continuous.objective, rtol=1e-9)


def test_the_two_spectra_differ_at_the_issue_s_magnitude_for_the_default_road():
    """For the paper's 200 lines the passenger RMS of the two spectra differs by 1e-5 to
    1e-3 (relative) at the passive suspension and both points: the difference is real and
    small, and a study (continuous) and `evaluate --spectrum lines` therefore differ by it."""
    lines = _objective(RANDOM.road, "lines")
    continuous = _objective(RANDOM.road, "continuous")
    for ev_l, ev_c in ((lines.rms["passenger_acceleration"], continuous.rms["passenger_acceleration"]),
                       (np.array([lines.passive_rms["passenger_acceleration"]]),
                        np.array([continuous.passive_rms["passenger_acceleration"]]))):
        gap = np.abs(ev_l / ev_c - 1)
        assert np.all(gap > 1e-5) and np.all(gap < 1e-3), gap
    assert lines.spectrum == "lines" and continuous.spectrum == "continuous"
    assert lines.to_dict(0)["spectrum"] == "lines"
    assert "continuous spectrum" in continuous.to_dict(0)["window_definition"]


def test_one_default_everywhere():
    assert DEFAULT_SPECTRUM == "continuous" and SPECTRA == ("continuous", "lines")
    plant = load_model("quarter-car")
    assert SpectralEvaluator(road=RANDOM.road).spectrum == DEFAULT_SPECTRUM
    assert PlantSpectralEvaluator(road=RANDOM.road, plant=plant).spectrum == DEFAULT_SPECTRUM
    assert SpectralMeasurement(road=RANDOM.road).spectrum == DEFAULT_SPECTRUM
    assert make_evaluator(RANDOM, evaluator="spectral").spectrum == DEFAULT_SPECTRUM
    ev = make_channel_evaluator(RANDOM, plant=plant, tune=DesignSpace.fixed(plant))
    assert ev.evaluate(np.empty((1, 0))).spectrum == DEFAULT_SPECTRUM
    from tdsuspension.studies import parse_study

    assert parse_study("format = 1\n").spectrum == DEFAULT_SPECTRUM
    # a sampled window is the lines' steady state
    assert SpectralEvaluator(road=RANDOM.road, window=(2.0, 20.0, 1e-3)).spectrum == "lines"


def test_the_three_spectral_paths_give_one_value_per_spectrum():
    """The paper's evaluator, the plant evaluator on the paper's preset and the several-channel
    strategy: the same J for each spectrum."""
    plant = load_model("seat-quarter-car")
    for spectrum in SPECTRA:
        paper = SpectralEvaluator(road=RANDOM.road, spectrum=spectrum).evaluate(G, TAU).objective
        one = PlantSpectralEvaluator(road=RANDOM.road, plant=plant, spectrum=spectrum).evaluate(G, TAU).objective
        np.testing.assert_allclose(one, paper, rtol=1e-9)
        space = DesignSpace.from_names(plant, ["g_" + plant.channel_names[0], "tau_" + plant.channel_names[0]])
        from tdsuspension.optimize.channels import ChannelEvaluator

        several = ChannelEvaluator(space=space, measurement=SpectralMeasurement(road=RANDOM.road, spectrum=spectrum))
        np.testing.assert_allclose(several.evaluate(np.column_stack([G, TAU])).objective, paper, rtol=1e-9)


def test_on_a_road_of_lines_the_spectra_coincide():
    road = HarmonicRoad(amplitude=0.05, omega=6.6)
    a = SpectralEvaluator(road=road, spectrum="lines").evaluate(G, TAU)
    b = SpectralEvaluator(road=road, spectrum="continuous").evaluate(G, TAU)
    np.testing.assert_array_equal(a.objective, b.objective)


def test_bad_spectra_are_refused():
    with pytest.raises(ParameterError, match="spectrum = 'psd' is not allowed: must be one of continuous, lines"):
        SpectralEvaluator(road=RANDOM.road, spectrum="psd")
    with pytest.raises(ParameterError, match="spectrum"):
        SpectralMeasurement(road=RANDOM.road, spectrum=None)
    with pytest.raises(ParameterError, match="window .* is not allowed with spectrum = 'continuous'"):
        SpectralEvaluator(road=RANDOM.road, window=(2.0, 20.0, 1e-3), spectrum="continuous")
    from tdsuspension.studies import parse_study

    with pytest.raises(ParameterError, match="spectrum = 'fine' is not allowed"):
        parse_study('format = 1\nspectrum = "fine"\n')
    with pytest.raises(ParameterError, match="spectrum = 'lines' is not allowed: belongs to evaluator = 'spectral'"):
        parse_study('format = 1\nevaluator = "time"\nspectrum = "lines"\n')


def _cli_json(*argv):
    buffer = io.StringIO()
    with redirect_stdout(buffer):
        code = main(list(argv))
    return code, json.loads(buffer.getvalue())


@pytest.mark.parametrize("spectrum", SPECTRA)
def test_evaluate_and_optimize_take_the_spectrum_and_record_it(spectrum):
    code, out = _cli_json("evaluate", "--road", "random", "--g", "-12700", "--tau", "0.291",
                          "--evaluator", "spectral", "--spectrum", spectrum, "--json")
    assert code == 0 and out["spectrum"] == spectrum
    expected = SpectralEvaluator(road=RANDOM.road, spectrum=spectrum).evaluate(-12700.0, 0.291)
    assert out["objective"] == pytest.approx(float(expected.objective[0]), rel=1e-12)
    code, out = _cli_json("evaluate", "--model", "quarter-car", "--road", "random", "--g", "2000", "--tau",
                          "0.05", "--spectrum", spectrum, "--json")
    assert code == 0 and out["spectrum"] == spectrum
    code, out = _cli_json("optimize", "--road", "random", "--evaluator", "spectral", "--spectrum", spectrum,
                          "--particles", "6", "--iterations", "3", "--no-polish", "--json")
    assert out["spectrum"] == spectrum and out["evaluation"]["spectrum"] == spectrum
    # several channels (--tune): the same option, and the best design's J is the evaluator's
    code, out = _cli_json("optimize", "--model", "half-car", "--road", "random", "--tune", "g_front,tau_front",
                          "--particles", "4", "--iterations", "1", "--no-polish", "--spectrum", spectrum, "--json")
    assert out["spectrum"] == spectrum and out["evaluation"]["spectrum"] == spectrum
    plant = load_model("half-car")
    again = make_channel_evaluator(RANDOM, plant=plant, tune=["g_front", "tau_front"], spectrum=spectrum)
    x = [[out["x"]["g_front"], out["x"]["tau_front"]]]
    if out["objective"] is not None:
        assert out["objective"] == pytest.approx(float(again.evaluate(x).objective[0]), rel=1e-12)


def test_the_default_of_evaluate_is_the_continuous_spectrum_and_time_refuses_one(capsys):
    code, out = _cli_json("evaluate", "--road", "random", "--g", "-12700", "--tau", "0.291", "--evaluator",
                          "spectral", "--json")
    assert code == 0 and out["spectrum"] == DEFAULT_SPECTRUM
    code = main(["evaluate", "--road", "random", "--g", "-12700", "--tau", "0.291", "--evaluator", "time",
                 "--spectrum", "lines"])
    err = capsys.readouterr().err
    assert code == 2 and "--spectrum lines is not allowed with --evaluator time" in err
    assert len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("command", ["evaluate", "optimize"])
def test_spectrum_without_evaluator_on_the_paper_model_names_the_default_not_an_option(capsys, command):
    """The paper's model takes the time evaluator by default: `--spectrum` alone is refused
    without naming an `--evaluator time` the user did not type."""
    extra = ["--g", "-12700", "--tau", "0.291"] if command == "evaluate" else []
    code = main([command, "--road", "random", *extra, "--spectrum", "lines"])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1, err
    assert "--spectrum lines is not allowed with the time evaluator, the paper's model's default" in err
    assert "--evaluator time" not in err and "--evaluator spectral" in err


STUDY = """
format = 1
name = "spectra"
model = "{model}"
road = "random"
evaluator = "spectral"
spectrum = "{spectrum}"
seed = 5
samples = 2
sampling = "lhs"

[parameters]
c2 = 1100.0

[factors]
{factor} = {{ distribution = "uniform", low = 0.9, high = 1.1, relative = true }}

[[controller]]
name = "passive"
[[controller]]
name = "delay"
g = {g}
tau = {tau}
"""


@pytest.mark.parametrize("model, factor, g, tau", [("seat-quarter-car", "m_s", -12700.0, 0.291),
                                                   ("seat-quarter-car", "c2", -12700.0, 0.291),
                                                   ("quarter-car", "m_s", 2000.0, 0.05)])
@pytest.mark.parametrize("spectrum", SPECTRA)
def test_the_manifest_command_reproduces_a_study_row(tmp_path, model, factor, g, tau, spectrum):
    """Every row's `evaluate` command (the manifest's template filled with the row) gives the
    row's objective and RMS values to 1e-9, with either spectrum (c2: a relative factor on the
    study's [parameters] value)."""
    from tdsuspension.studies import parse_study, run_study
    from tdsuspension.studies.reproduction import reproduction_command

    study = parse_study(STUDY.format(model=model, spectrum=spectrum, factor=factor, g=g, tau=tau))
    table = run_study(study, out=tmp_path / "out", workers=0)
    manifest = json.loads((tmp_path / "out" / "manifest.json").read_text())
    assert manifest["spectrum"] == spectrum
    template = manifest["reproduce"]
    assert template["reason"] is None and f"--spectrum" in template["commands"]["delay"]
    rows = table.to_dict("records")
    assert len(rows) == 4 and all(r["status"] == "ok" for r in rows)
    for row in rows:
        argv = reproduction_command(study, row, template=template)
        assert "--spectrum" in argv and spectrum in argv
        # the manifest alone fills the template: a relative factor's column times its base
        relative = template["relative"]
        assert set(relative) == {factor}        # the study's one factor is relative
        for name, base in relative.items():
            value = float(next(a for a in argv if a.startswith(f"{name}=")).partition("=")[2])
            assert value == pytest.approx(row[name] * base, rel=1e-15), name
        code, out = _cli_json(*argv)
        assert code == 0, argv
        assert out["spectrum"] == spectrum
        assert out["objective"] == pytest.approx(row["objective"], rel=1e-9), argv
        for name, value in out["rms"].items():
            if name in row:
                assert value == pytest.approx(row[name], rel=1e-9), (argv, name)
        # every column the manifest says the command reproduces is in the command's JSON
        for name in template["compare"]:
            value = out["objective"] if name == "objective" else out["rms"][name]
            assert value == pytest.approx(row[name], rel=1e-9), (argv, name)
    # evaluate's default is the study's default
    if spectrum == DEFAULT_SPECTRUM:
        argv = reproduction_command(study, rows[1], template=template)
        at = argv.index("--spectrum")
        _, out = _cli_json(*(argv[:at] + argv[at + 2:]))
        assert out["spectrum"] == spectrum and out["objective"] == pytest.approx(rows[1]["objective"], rel=1e-9)
    # the other spectrum gives the study's row only to the lines' midpoint error
    other = "lines" if spectrum == "continuous" else "continuous"
    argv = reproduction_command(study, rows[1], template=template)
    argv[argv.index("--spectrum") + 1] = other
    _, out = _cli_json(*argv)
    first = next(name for name in out["rms"] if name in rows[1])
    gap = abs(out["rms"][first] / rows[1][first] - 1)
    assert 1e-6 < gap < 1e-3, (first, gap)


def test_a_study_evaluate_cannot_express_has_no_command():
    from tdsuspension.studies import parse_study
    from tdsuspension.studies.reproduction import reproduction_command, reproduction_template

    study = parse_study('format = 1\nroad = "random"\nroad_class = "C"\nband = [0.5, 20.0]\n')
    template = reproduction_template(study)
    assert template["commands"] is None and "road option 'band'" in template["reason"]
    bump = reproduction_template(parse_study('format = 1\nroad = "bump"\nevaluator = "time"\n'))
    assert bump["commands"] is None and "road = 'bump'" in bump["reason"]
    assert reproduction_command(study, {"controller": "passive", "status": "ok"}) is None


@pytest.mark.slow
def test_the_transient_free_time_j_converges_to_the_lines_steady_state():
    """Past the start-up transient (the delay plus ten time constants of the loop's slowest
    root, and the passive reference's) the simulated J is the lines' exact steady state on
    the same samples (simulation against transfer function), to the step error: second order,
    a quarter of it at half the step."""
    from tdsuspension.paper.report.optimization import TRANSIENT_FREE_CONSTANTS, transient_end

    model = VehicleModel()
    # the paper's window starts inside the transient (five time constants end after 2 s)
    assert max(transient_end(model, g, t) for g, t in zip(G, TAU)) > RANDOM.settle + 5.0
    settle = math.ceil(max(transient_end(model, g, t, constants=TRANSIENT_FREE_CONSTANTS)
                           for g, t in zip(G, TAU)) * 10) / 10
    errors = []
    for dt in (2e-3, 1e-3):
        window = (settle, settle + 6.0, dt)
        timed = TimeDomainEvaluator(road=RANDOM.road, duration=window[1], settle=settle, dt=dt).evaluate(G, TAU)
        exact = SpectralEvaluator(road=RANDOM.road, window=window, spectrum="lines").evaluate(G, TAU)
        errors.append(np.abs(timed.objective - exact.objective))
    assert np.all(errors[1] < errors[0] / 2.5), errors
    assert np.all(errors[1] < 1e-4), errors
    # from the paper's settle time the transient left in the window is far above that error
    paper = (RANDOM.settle, RANDOM.settle + 6.0, 1e-3)
    timed = TimeDomainEvaluator(road=RANDOM.road, duration=paper[1], settle=paper[0], dt=1e-3).evaluate(G, TAU)
    exact = SpectralEvaluator(road=RANDOM.road, window=paper, spectrum="lines").evaluate(G, TAU)
    assert np.max(np.abs(timed.objective - exact.objective)) > 10 * np.max(errors[1])


@pytest.mark.parametrize("given, expected", [((), "lines"), (("--spectrum", "continuous"), "continuous")])
def test_a_population_takes_the_study_s_spectrum_or_the_option(tmp_path, given, expected):
    """The study file's spectrum decides the robust design's objective; --spectrum overrides it."""
    path = tmp_path / "population.toml"
    path.write_text(STUDY.format(model="seat-quarter-car", spectrum="lines", factor="m_s", g=-12700.0,
                                 tau=0.291))
    code, out = _cli_json("optimize", "--population", str(path), "--particles", "5", "--iterations", "2",
                          "--no-polish", *given, "--json")
    assert out["spectrum"] == expected
    from tdsuspension.studies import read_study
    from tdsuspension.studies.robust import PopulationObjective
    import dataclasses

    study = dataclasses.replace(read_study(path), spectrum=expected)
    worst = PopulationObjective(study).summary(out["robust"]["g"], out["robust"]["tau"]).worst
    assert out["robust"]["worst"] == pytest.approx(worst, rel=1e-12)
    other = PopulationObjective(dataclasses.replace(study, spectrum="continuous" if expected == "lines" else "lines"))
    assert other.summary(out["robust"]["g"], out["robust"]["tau"]).worst != pytest.approx(worst, rel=1e-7)


def test_the_swarm_s_band_quadrature_is_the_stationary_batch():
    """The evaluators' quadrature (the channel's parts at the panel nodes, computed once) gives
    stationary_rms_batch's RMS (the full transfer function at every refinement): same panels,
    same stopping rule."""
    from tdsuspension.optimize.objective import BandQuadrature, band_rms

    plant = VehicleModel().plant
    rng = np.random.default_rng(4)
    g = np.concatenate([G, rng.uniform(-2e4, 2e4, 6)])
    tau = np.concatenate([TAU, rng.uniform(0.05, 0.6, 6)])
    stable = SpectralEvaluator(road=RANDOM.road).stable(g, tau)
    g, tau = g[stable], tau[stable]
    assert g.size >= 4
    names = ["passenger_acceleration", "tire_dynamic_load"]
    fast = BandQuadrature(plant, RANDOM.road, outputs=names).rms(g, tau)
    batch = band_rms(plant, RANDOM.road, g[:, None], tau[:, None], outputs=names)
    for name in names:
        np.testing.assert_allclose(fast[name], batch[name], rtol=1e-11)


ISO_STUDY = """
format = 1
name = "iso-spectra"
model = "{model}"
road = "random"
road_class = "D"
evaluator = "spectral"
spectrum = "{spectrum}"
seed = 2
samples = 1

[factors]
speed = {{ values = [12.0, 25.0] }}

[[controller]]
name = "passive"
[[controller]]
name = "delay"
{controller}
"""


@pytest.mark.parametrize("model, controller", [
    ("quarter-car", "g = 2000.0\ntau = 0.05"),
    ("half-car", "g_front = -20000.0\ntau_front = 0.02\ng_rear = -20000.0\ntau_rear = 0.04")])
@pytest.mark.parametrize("spectrum", SPECTRA)
def test_the_manifest_command_reproduces_an_iso_road_row_at_its_speed(tmp_path, model, controller, spectrum):
    """An ISO 8608 class driven at each row's speed (the road's spectrum and the wheelbase
    delays): `evaluate --road-class D --speed V` gives the row, one channel or several."""
    from tdsuspension.studies import parse_study, run_study
    from tdsuspension.studies.reproduction import reproduction_command, reproduction_template

    study = parse_study(ISO_STUDY.format(model=model, spectrum=spectrum, controller=controller))
    template = reproduction_template(study)
    assert template["reason"] is None, template["reason"]
    rows = run_study(study, workers=0).to_dict("records")
    assert len(rows) == 4 and all(r["status"] == "ok" for r in rows)
    for row in rows:
        argv = reproduction_command(study, row, template=template)
        assert argv[argv.index("--speed") + 1] == repr(row["speed"])
        code, out = _cli_json(*argv)
        assert code == 0, argv
        assert out["objective"] == pytest.approx(row["objective"], rel=1e-9), argv
        for name in template["compare"]:
            value = out["objective"] if name == "objective" else out["rms"][name]
            assert value == pytest.approx(row[name], rel=1e-9), (argv, name)


def test_evaluate_refuses_a_speed_without_an_iso_class(capsys):
    code = main(["evaluate", "--road", "random", "--g", "-12700", "--tau", "0.291", "--speed", "20"])
    err = capsys.readouterr().err
    assert code == 2 and "--speed = 20 is not allowed without an ISO 8608 --road-class" in err
    code = main(["evaluate", "--road", "harmonic", "--road-class", "C", "--g", "1", "--tau", "0.1"])
    err = capsys.readouterr().err
    assert code == 2 and "--road-class is not allowed with --road harmonic" in err


def test_the_several_channel_strategy_takes_the_fast_quadrature_for_one_active_channel():
    """Half car on an ISO road: with one channel active the strategy's continuous RMS (the
    channel's quadrature) is the stationary batch's (the full transfer function)."""
    from tdsuspension.optimize.objective import band_rms

    plant = load_model("half-car")
    road = RandomRoad.iso8608("C", 20.0, seed=1)
    measurement = SpectralMeasurement(road=road, speed=20.0)
    gains = np.array([[-20000.0, 0.0], [-5000.0, 0.0], [0.0, 0.0]])
    delays = np.array([[0.02, 0.0], [0.05, 0.0], [0.0, 0.0]])
    names = [k for k, _ in plant.objective.weights]
    rms, _, _ = measurement.measure(plant, gains, delays, outputs=names, comfort=names[0])
    reference = band_rms(plant, road, gains, delays, outputs=names, speed=20.0)
    for name in names:
        np.testing.assert_allclose(rms[name], reference[name], rtol=1e-11)
    assert len(measurement._quadratures) == 1


@pytest.mark.slow
@pytest.mark.parametrize("model, g, tau", [("seat-quarter-car", 18815.15, 0.868), ("quarter-car", 2000.0, 0.05)])
def test_the_manifest_command_reproduces_a_time_domain_row(model, g, tau):
    """A study on the time evaluator: its rows' commands (no --spectrum) simulate the same run."""
    from tdsuspension.studies import parse_study, run_study
    from tdsuspension.studies.reproduction import reproduction_command, reproduction_template

    study = parse_study(f'format = 1\nmodel = "{model}"\nroad = "harmonic"\nevaluator = "time"\nsamples = 1\n'
                        f'[[controller]]\nname = "passive"\n[[controller]]\nname = "delay"\ng = {g}\ntau = {tau}\n')
    template = reproduction_template(study)
    assert "--spectrum" not in template["commands"]["delay"]
    for row in run_study(study, workers=0).to_dict("records"):
        code, out = _cli_json(*reproduction_command(study, row, template=template))
        assert code == 0 and out["spectrum"] is None
        assert out["objective"] == pytest.approx(row["objective"], rel=1e-9)
        for name, value in out["rms"].items():
            if name in row:
                assert value == pytest.approx(row[name], rel=1e-9), name


def test_the_full_car_on_the_papers_road_has_a_continuous_passive_reference():
    """Both tracks take one profile, so the passive body roll is zero (roundoff): the
    continuous spectrum's quadrature still settles, and `evaluate` gives J = 1 for a zero
    gain, as with the lines."""
    for spectrum in SPECTRA:
        code, out = _cli_json("evaluate", "--model", "full-car", "--road", "random", "--channel",
                              "front_left:g=0,tau=0.01", "--spectrum", spectrum, "--json")
        assert code == 0 and out["spectrum"] == spectrum
        assert out["objective"] == pytest.approx(1.0, rel=1e-12), spectrum
        assert all(v is not None and v > 0 for k, v in out["passive_rms"].items() if "roll" not in k)
