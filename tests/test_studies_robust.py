"""Robust design over a study's population: criteria, the delayed resonator's independence
of the masses, robust against nominal optima, and ``optimize --population``."""

from __future__ import annotations

import cmath
import json
import math

import numpy as np
import pytest
from studies_helpers import CONTROLLERS

from tdsuspension.cli import main
from tdsuspension.errors import ParameterError
from tdsuspension.parameters import VehicleParameters
from tdsuspension.scenarios import PAPER_HARMONIC_OPTIMUM
from tdsuspension.studies import parse_study, run_study
from tdsuspension.studies.robust import PopulationObjective, RobustCriterion, optimize_population

#: The paper's harmonic road, 0.05 sin(6.6 t) m.
OMEGA = 6.6

POPULATION = '''format = 1
name = "population"
road = "harmonic"
[factors]
{factors}
''' + CONTROLLERS

#: A small search budget (the searches' results are checked against closed forms).
BUDGET = {"particles": 10, "iterations": 10, "seed": 1}


def study(factors: str = ""):
    return parse_study(POPULATION.format(factors=factors))


def resonator_mismatch(g: float, tau: float, p: VehicleParameters = VehicleParameters()) -> float:
    """|g e^{-i w tau} - (k2 + i c2 w)| / |k2 + i c2 w|: zero for the delayed resonator,
    whose force cancels the suspension's at the road's frequency."""
    passive = complex(p.k2, p.c2 * OMEGA)
    return abs(g * cmath.exp(-1j * OMEGA * tau) - passive) / abs(passive)


def test_criteria_parse_and_aggregate():
    values = np.array([[1.0, 4.0, 2.0, 3.0], [1.0, np.inf, 2.0, 3.0]])
    assert RobustCriterion.parse("mean").aggregate(values).tolist() == [2.5, np.inf]
    assert RobustCriterion.parse("worst").aggregate(values).tolist() == [4.0, np.inf]
    q = RobustCriterion.parse("quantile:0.9")
    assert q.level == 0.9 and q.name == "quantile:0.9"
    assert q.aggregate(values)[0] == pytest.approx(np.quantile([1.0, 4.0, 2.0, 3.0], 0.9))
    assert q.aggregate(values)[1] == np.inf         # an unstable member: infeasible whatever the level
    # a stated share of unstable members: the criterion over the stable ones
    lenient = RobustCriterion.parse("worst", max_violation=0.25)
    assert lenient.aggregate(values).tolist() == [4.0, 3.0]
    assert RobustCriterion.parse("mean", max_violation=0.2).aggregate(values).tolist() == [2.5, np.inf]
    with pytest.raises(ParameterError, match="max_violation = 1.0 is not allowed"):
        RobustCriterion("worst", max_violation=1.0)
    for bad in ("median", "quantile", "quantile:1", "quantile:0", "quantile:x", "worst:0.5", ""):
        with pytest.raises(ParameterError, match=f"--robust = {bad!r} is not allowed"):
            RobustCriterion.parse(bad, option="--robust")


def test_the_resonator_cancels_for_any_passenger_mass_but_not_with_a_worn_damper_or_softer_spring():
    """At the paper's harmonic optimum (g e^{-i w tau} = k2 + i c2 w) the body stands still
    whatever the passenger's mass; a worn damper or a softer spring breaks the cancellation."""
    g, tau = PAPER_HARMONIC_OPTIMUM
    assert resonator_mismatch(g, tau) < 1e-9
    text = POPULATION.format(factors='m_p = { values = [50.0, 85.0, 120.0] }\nc2 = { values = [750.0, 1500.0] }\n'
                                     'k2 = { values = [12000.0, 16000.0] }') \
        .replace("g = 18815.15", f"g = {g!r}").replace("tau = 0.868", f"tau = {tau!r}")
    table = run_study(parse_study(text), workers=0)
    passive = table[table["controller"] == "passive"].set_index("member")
    delay = table[table["controller"] == "delay"].set_index("member")
    ratio = delay["body_acceleration"] / passive["body_acceleration"]
    nominal = (delay["c2"] == 1500.0) & (delay["k2"] == 16000.0)
    assert nominal.sum() == 3 and sorted(delay.loc[nominal, "m_p"]) == [50.0, 85.0, 120.0]
    assert (ratio[nominal] < 1e-8).all()
    for member, row in delay[~nominal].iterrows():
        p = VehicleParameters(m_p=row["m_p"], c2=row["c2"], k2=row["k2"])
        assert resonator_mismatch(g, tau, p) > 0.1
        assert ratio[member] > 0.05, (row["c2"], row["k2"], row["m_p"])


def test_the_robust_optimum_over_the_passenger_load_is_the_resonator():
    result = optimize_population(study('m_p = { values = [50.0, 85.0, 120.0] }'), robust="worst", **BUDGET)
    assert result.feasible and result.robust.unstable == 0
    assert resonator_mismatch(result.g, result.tau) < 1e-5
    assert result.robust.worst == pytest.approx(result.paper.worst, rel=1e-6)


@pytest.fixture(scope="module")
def worn():
    """Worn dampers (c2 = 500-1500 N s/m) and the robust optimum of the worst case."""
    population = study('c2 = { values = [500.0, 1000.0, 1500.0] }')
    return population, optimize_population(population, robust="worst", **BUDGET)


def test_the_robust_worst_case_is_no_worse_than_the_nominal_optimum_on_the_population(worn):
    """The nominal optimum (the base vehicle's, a resonator) loses its cancellation on the
    worn members; the robust design's worst case is no worse than the nominal optimum's,
    and here much better."""
    nominal = optimize_population(study(), robust="worst", **BUDGET)
    assert len(nominal.robust.members) == 1
    assert resonator_mismatch(nominal.g, nominal.tau) < 1e-5
    population, robust = worn
    at_nominal = PopulationObjective(population, criterion="worst").summary(nominal.g, nominal.tau)
    assert robust.robust.unstable == 0 and at_nominal.unstable == 0
    assert robust.robust.worst <= at_nominal.worst * (1 + 1e-9)
    assert robust.robust.worst < 0.7 * at_nominal.worst
    assert robust.paper.worst == pytest.approx(at_nominal.worst, rel=1e-6)     # both are the resonator
    # the nominal member (c2 = 1500) pays for the others: the resonator is best on it alone
    nominal_member = robust.robust.members.index(2)
    assert at_nominal.objectives[nominal_member] < robust.robust.objectives[nominal_member]


def test_the_mean_is_minimised_too_and_never_above_the_worst(worn):
    population, worst = worn
    result = optimize_population(population, robust="mean", **BUDGET)
    assert result.robust.cost == pytest.approx(float(np.mean(result.robust.objectives)))
    assert result.robust.mean <= worst.robust.mean * (1 + 1e-9)
    assert result.robust.mean <= result.robust.worst


def test_the_exact_swarm_screen_agrees_with_the_stability_analysis_per_loop():
    """The swarm's vectorised exact screen against one exact stability-switch analysis of
    the member plant's characteristic per loop: the same verdicts on a random swarm."""
    from tdsuspension.stability.characteristic import plant_characteristic
    from tdsuspension.stability.switching import analyze_quasi_polynomial
    from tdsuspension.studies.evaluators import paper_structure, swarm_stable

    objective = PopulationObjective(study('c2 = { values = [700.0] }'))
    plant = objective.members[0].plant
    assert paper_structure(plant, 0) is not None
    rng = np.random.default_rng(12)
    gains = np.zeros((16, 1))
    gains[:, 0] = rng.uniform(-2e5, 2e5, 16)
    delays = rng.uniform(0.0, 2.0, (16, 1))
    fast = swarm_stable(plant, 0, gains, delays)
    characteristic = plant_characteristic(plant, channel=plant.channels[0].name)
    slow = np.array([analyze_quasi_polynomial(characteristic.at_gain(gains[i, 0])).is_stable(delays[i, 0])
                     for i in range(16)])
    assert fast.any() and (~fast).any()
    np.testing.assert_array_equal(fast, slow)


def test_controller_drift_factors_act_on_the_swarm_as_in_the_study_table():
    """``delay.tau`` drifting by +-10 % (relative): the population objective at (g, tau) is
    the table's objective of the same members with that controller."""
    g, tau = 15000.0, 0.9
    text = POPULATION.format(factors='"delay.tau" = { values = [0.9, 1.1], relative = true }') \
        .replace("g = 18815.15", f"g = {g!r}").replace("tau = 0.868", f"tau = {tau!r}")
    population = parse_study(text)
    table = run_study(population, workers=0)
    delay = table[table["controller"] == "delay"].sort_values("member")
    assert delay["tau"].tolist() == pytest.approx([0.81, 0.99])
    values = PopulationObjective(population).objectives([g], [tau])[0]
    np.testing.assert_allclose(values, delay["objective"].to_numpy(), rtol=1e-12)
    assert abs(values[0] / values[1] - 1) > 1e-3


def test_a_study_the_robust_design_cannot_take_is_refused_by_name():
    with pytest.raises(ParameterError, match="evaluator = 'time' is not allowed for a robust design"):
        PopulationObjective(parse_study(POPULATION.format(factors="").replace('road = "harmonic"',
                                                                              'road = "harmonic"\nevaluator = "time"')))
    no_delay = POPULATION.format(factors="").split("[[controller]]\nname = \"delay\"")[0]
    with pytest.raises(ParameterError, match="no controller of kind 'delay'"):
        PopulationObjective(parse_study(no_delay))


def run(argv, capsys) -> tuple[int, str, str]:
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_optimize_population_on_the_command_line(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.toml").write_text(POPULATION.format(factors='c2 = { values = [500.0, 1500.0] }'))
    budget = ["--particles", "8", "--iterations", "6", "--seed", "2", "--no-polish"]
    code, out, err = run(["optimize", "--population", "s.toml", "--robust", "quantile:0.9", *budget, "--json"],
                         capsys)
    assert code == 0, err
    data = json.loads(out)
    assert data["criterion"]["name"] == "quantile:0.9" and data["members"] == 2
    assert data["evaluator"] == "spectral" and data["spectrum"] == "continuous"
    assert data["robust"]["q90"] is not None and data["robust"]["cost"] == pytest.approx(
        float(np.quantile(data["robust"]["objectives"], 0.9)))
    assert data["paper"]["g"] == PAPER_HARMONIC_OPTIMUM[0]
    assert data["paper"]["cost"] == pytest.approx(RobustCriterion.parse("quantile:0.9").aggregate(
        [data["paper"]["objectives"]])[0])
    code, out, err = run(["optimize", "--population", "s.toml", *budget], capsys)
    assert code == 0, err
    assert "robust optimum: g = " in out and "paper's optimum: g = 18815.15347" in out
    for argv, fragment in (
            (["--population", "s.toml", "--robust", "quantile:1.5"], "--robust = 'quantile:1.5' is not allowed"),
            (["--population", "s.toml", "--road", "harmonic"], "--road is not allowed with --population"),
            (["--population", "s.toml", "--set", "k2=1"], "--set is not allowed with --population"),
            (["--population", "s.toml", "--tune", "g_suspension"], "--tune is not allowed with --population"),
            (["--road", "harmonic", "--robust", "mean"], "--robust = 'mean' is not allowed without --population"),
            (["--population", "s.toml", "--max-violation", "1.5"], "--max-violation = 1.5 is not allowed"),
            (["--population", "missing.toml"], "--population = 'missing.toml' is not allowed"),
            (["--evaluator", "spectral"], "--road is required")):
        code, out, err = run(["optimize", *argv], capsys)
        assert code == 2 and out == "", (argv, out)
        lines = err.strip().splitlines()
        assert len(lines) == 1 and fragment in lines[0], (argv, err)


def test_margins_as_study_columns_against_the_exact_delay_intervals_and_the_stability_test():
    """``margins = ["delay", "gain"]``: the delay factor's bounds are the ends of the exact
    stable-delay interval holding tau (crossing analysis of P + g Q e^{-s tau}) over tau;
    the gain factor's bounds are where the exact stability test changes its verdict. The
    resonator is stable for every delay (upper bound inf); a stiff gain of -1.5e5 N/m at
    0.08 s lies in a bounded delay interval on both sides."""
    from tdsuspension.stability.characteristic import plant_characteristic
    from tdsuspension.stability.switching import analyze_quasi_polynomial
    from tdsuspension.studies import members
    from tdsuspension.studies.evaluators import loop_stable, member_plant

    text = POPULATION.format(factors='m_p = { values = [120.0] }').replace(
        'road = "harmonic"', 'road = "harmonic"\nmargins = ["delay", "gain"]') \
        + '[[controller]]\nname = "delay"\nlabel = "stiff"\ng = -150000.0\ntau = 0.08\n'
    population = parse_study(text)
    table = run_study(population, workers=0).set_index("controller")
    assert np.isnan(table.loc["passive", "delay_margin_upper"]) and np.isnan(table.loc["passive", "gain_margin_lower"])
    plant = member_plant(population, members(population)[0])
    characteristic = plant_characteristic(plant, channel="suspension")
    for label, g, tau in (("delay", 18815.15, 0.868), ("stiff", -150000.0, 0.08)):
        row = table.loc[label]
        assert row["status"] == "ok" and bool(row["margins_complete"])
        analysis = analyze_quasi_polynomial(characteristic.at_gain(g))
        (lo, hi), = [(a, b) for a, b in analysis.stable_delay_intervals if a <= tau and (b is None or tau < b)]
        assert row["delay_margin_lower"] == pytest.approx(lo / tau, rel=1e-6, abs=1e-12)
        assert row["delay_margin_upper"] == (math.inf if hi is None else pytest.approx(hi / tau, rel=1e-6))
        for bound in (row["gain_margin_lower"], row["gain_margin_upper"]):
            assert math.isfinite(bound)
            inside, outside = bound * (1 - 1e-4), bound * (1 + 1e-4)
            assert loop_stable(plant, np.array([g * inside]), np.array([tau]))
            assert not loop_stable(plant, np.array([g * outside]), np.array([tau]))
    stiff = table.loc["stiff"]
    assert 0.5 < stiff["delay_margin_lower"] < 1 < stiff["delay_margin_upper"] < 2
    assert "delay_margin_lower" not in run_study(parse_study(POPULATION.format(factors="")), workers=0)
    with pytest.raises(ParameterError, match=r"margins = \['phase'\] is not allowed"):
        parse_study(text.replace('margins = ["delay", "gain"]', 'margins = ["phase"]'))


def test_an_optimised_controller_finds_each_case_its_own_design():
    """``name = "optimised"``: (g, tau) searched per case on that case's J. On worn dampers
    it beats the nominal resonator (tuned for the new damper) by far; the row records the design it
    evaluated (the same J as a fixed controller at those values), the same whatever the
    chunking."""
    from tdsuspension.studies import members
    from tdsuspension.studies.evaluators import evaluate_case

    g, tau = PAPER_HARMONIC_OPTIMUM
    text = POPULATION.format(factors='c2 = { values = [500.0] }\nm_p = { values = [50.0, 120.0] }') \
        .replace("g = 18815.15", f"g = {g!r}").replace("tau = 0.868", f"tau = {tau!r}") \
        + '[[controller]]\nname = "optimised"\nparticles = 12\niterations = 12\n'
    population = parse_study(text)
    table = run_study(population, workers=0)
    resonator = table[table["controller"] == "delay"].set_index("member")
    found = table[table["controller"] == "optimised"].set_index("member")
    assert (found["status"] == "ok").all() and found["stable"].all()
    assert (found["objective"] < 0.7 * resonator["objective"]).all()
    assert found["g"].nunique() == 2                      # one design per case
    for member, row in found.iterrows():
        fixed = parse_study(text.replace(f"g = {g!r}", f"g = {row['g']!r}").replace(
            f"tau = {tau!r}", f"tau = {row['tau']!r}"))
        again = run_study(fixed, workers=0)
        check = again[(again["controller"] == "delay") & (again["member"] == member)].iloc[0]
        assert check["objective"] == pytest.approx(row["objective"], rel=1e-12)
    alone = evaluate_case(population, members(population)[1], 2)
    assert (alone["g"], alone["tau"]) == (found.loc[1, "g"], found.loc[1, "tau"])
    with pytest.raises(ParameterError, match="g_high = -3.0 is not allowed: must be > g_low"):
        parse_study(text + "g_low = 5.0\ng_high = -3.0\n")


def test_random_road_population_objective_is_the_tables():
    """The paper's random road (continuous spectrum, panel quadrature): the population's J at
    a design is the study table's objective of the same members with that controller."""
    g, tau = -33108.8, 0.992
    text = POPULATION.format(factors='m_p = { values = [50.0, 120.0] }').replace(
        'road = "harmonic"', 'road = "random"').replace("g = 18815.15", f"g = {g!r}").replace(
        "tau = 0.868", f"tau = {tau!r}")
    population = parse_study(text)
    table = run_study(population, workers=0)
    delay = table[table["controller"] == "delay"].sort_values("member")
    values = PopulationObjective(population).objectives([g], [tau])[0]
    np.testing.assert_allclose(values, delay["objective"].to_numpy(), rtol=1e-12)
    assert np.all(np.isfinite(values)) and abs(values[0] / values[1] - 1) > 1e-3


def test_the_report_beside_the_paper_optimum_shows_the_resonator_holds_for_every_passenger_only(tmp_path):
    """The per-member table of ``optimize --population`` (and its figure): at the paper's
    harmonic optimum the body's response is ~0 against passive for every passenger mass
    (the resonator condition g e^{-i w tau} = k2 + i c2 w holds whatever the masses, closed
    form), not with a worn damper or on another road frequency; the ratios are the study
    table's own (delay row over passive row of each member)."""
    g, tau = PAPER_HARMONIC_OPTIMUM
    text = POPULATION.format(factors='m_p = { values = [50.0, 120.0] }\nc2 = { values = [750.0, 1500.0] }\n'
                                     'omega = { values = [6.6, 9.0] }') \
        .replace("g = 18815.15", f"g = {g!r}").replace("tau = 0.868", f"tau = {tau!r}")
    population = parse_study(text)
    result = optimize_population(population, particles=5, iterations=1, seed=0, polish=False)
    table = result.to_dict()["table"]
    assert len(table) == 8 and [row["member"] for row in table] == list(range(8))
    frame = run_study(population, workers=0)
    for row in table:
        f = row["factors"]
        p = VehicleParameters(m_p=f["m_p"], c2=f["c2"])
        mismatch = abs(g * cmath.exp(-1j * f["omega"] * tau) - complex(p.k2, p.c2 * f["omega"])) / abs(
            complex(p.k2, p.c2 * f["omega"]))
        body = row["ratio_reference"]["body_acceleration"]
        cancels = f["c2"] == 1500.0 and f["omega"] == 6.6
        assert (mismatch < 1e-9) == cancels
        if cancels:
            assert body < 1e-9 and row["ratio_reference"]["passenger_acceleration"] < 1e-9
        else:
            assert body > 1e-2
        cases = frame[frame["member"] == row["member"]].set_index("controller")
        assert row["J_reference"] == pytest.approx(cases.loc["delay", "objective"], rel=1e-9)
        for name, ratio in row["ratio_reference"].items():
            assert ratio == pytest.approx(cases.loc["delay", name] / cases.loc["passive", name], rel=1e-9, abs=1e-12)
    from tdsuspension.plotting.studies import plot_population

    fig, axes = plot_population(table, path=tmp_path / "population.png")
    assert (tmp_path / "population.png").stat().st_size > 0 and len(axes) == 2
