"""The one optimiser: ``optimize(plant, ...)``, the one evaluator and record, and the old names."""

import warnings

import numpy as np
import pytest

from tdsuspension.models import load_model
from tdsuspension.optimize import DesignSpace, Evaluation, Evaluator, Optimization, make_evaluator, optimize
from tdsuspension.scenarios import get_scenario

HARMONIC = get_scenario("paper-harmonic")
RANDOM = get_scenario("paper-random")


def test_an_output_the_road_does_not_excite_leaves_the_objective():
    # the full car on one profile for both tracks: the roll acceleration's passive RMS is
    # roundoff, and its ratio to passive was ~1e14 of J; the J over the excited outputs is
    # recomputed here from the stationary RMS of an independent method (stationary_rms)
    from tdsuspension.stationary import RoadSpectrum, stationary_rms

    plant = load_model("full-car").with_channel("front_left", gain=-2000.0, delay=0.02)
    evaluation = make_evaluator(plant, RANDOM, tune=DesignSpace.fixed(plant)).evaluate(np.empty((1, 0)))
    spectrum = RoadSpectrum.of_road(RANDOM.road)
    weights = dict(plant.objective.weights)
    active = stationary_rms(plant, spectrum, outputs=list(weights), method="quadrature").rms
    passive = stationary_rms(load_model("full-car"), spectrum, outputs=list(weights), method="quadrature").rms
    assert passive["body_roll_acceleration"] < 1e-12 * passive["body_acceleration"]
    # the weights left keep their sum: J = 1 stays the passive suspension
    kept = {k: w for k, w in weights.items() if k != "body_roll_acceleration"}
    scale = sum(weights.values()) / sum(kept.values())
    expected = sum(scale * w * active[k] / passive[k] for k, w in kept.items())
    j = float(evaluation.objective[0])
    assert np.isfinite(j) and j == pytest.approx(expected, rel=1e-6)
    assert "body_roll_acceleration" not in evaluation.terms
    assert "body_roll_acceleration_below_passive" not in evaluation.constraints
    assert float(evaluation.objective[0]) == pytest.approx(sum(np.ravel(v)[0] for v in evaluation.terms.values()),
                                                           rel=1e-12)


def test_the_roundoff_rule_leaves_the_paper_s_j_unchanged():
    # every output of the seat model is excited: J is the plain weighted sum of the ratios
    ev = make_evaluator(load_model("seat-quarter-car"), HARMONIC)
    e = ev.evaluate([[18815.1534673518, 0.868044394480619], [5e4, 0.3]])
    expected = sum(w * e.rms[k] / ev.passive_rms[k] for k, w in load_model("seat-quarter-car").objective.weights)
    np.testing.assert_allclose(e.objective, expected, rtol=1e-15)
    assert set(e.terms) == {"passenger_acceleration", "body_acceleration", "suspension_deflection",
                            "tire_dynamic_load"}


def test_the_paper_s_g_tau_is_a_one_channel_design_space():
    plant = load_model("seat-quarter-car")
    space = DesignSpace.feedback(plant)
    assert space.names == ("g", "tau") and space.channels == ("suspension",)
    by_name = make_evaluator(plant, HARMONIC, tune=("g_suspension", "tau_suspension"))
    x = np.array([[18815.1534673518, 0.868044394480619], [-2e4, 0.3], [3e5, 0.5]])
    a = make_evaluator(plant, HARMONIC, tune=space).evaluate(x)
    b = by_name.evaluate(x)
    np.testing.assert_array_equal(a.objective, b.objective)
    np.testing.assert_array_equal(a.g, x[:, 0])
    np.testing.assert_array_equal(a.tau, x[:, 1])


def test_one_result_type_for_the_paper_and_for_several_channels():
    budget = {"particles": 6, "iterations": 3, "seed": 1, "polish": False}
    paper = optimize(load_model("seat-quarter-car"), road=HARMONIC, **budget)
    half = optimize(load_model("half-car"), road=HARMONIC, tune=("g_front", "tau_front"), **budget)
    for result in (paper, half):
        assert isinstance(result, Optimization) and isinstance(result.evaluation, Evaluation)
        d = result.to_dict()
        assert d["evaluator"] == "spectral" and d["objective"] == result.objective
    assert paper.to_dict()["bounds"] == {"g": [-2e5, 2e5], "tau": [0.0, 2.0]}
    assert list(half.to_dict()["bounds"]) == ["g_front", "tau_front"]


def test_a_time_domain_search_beyond_the_work_limit_is_refused_on_every_model():
    from tdsuspension import ParameterError

    for plant in (load_model("seat-quarter-car"), load_model("quarter-car")):
        with pytest.raises(ParameterError, match="particles x iterations x simulation steps"):
            optimize(plant, road=HARMONIC, evaluator="time", particles=1000, iterations=1000, dt=1e-4)


@pytest.mark.parametrize("module, name, new", [
    ("tdsuspension.optimize", "optimize_feedback", "tdsuspension.optimize.legacy.optimize_feedback"),
    ("tdsuspension.optimize", "PlantEvaluation", "tdsuspension.optimize.evaluation.Evaluation"),
    ("tdsuspension.optimize.channels", "ChannelEvaluation", "tdsuspension.optimize.evaluation.Evaluation"),
    ("tdsuspension.optimize.channels", "ChannelEvaluator", "tdsuspension.optimize.evaluation.Evaluator"),
    ("tdsuspension.optimize.channels", "optimize_channels", "tdsuspension.optimize.legacy.optimize_channels"),
    ("tdsuspension.optimize.feedback", "FeedbackOptimization", "tdsuspension.optimize.engine.Optimization"),
    ("tdsuspension.optimize.objective", "SpectralEvaluator", "tdsuspension.optimize.legacy.SpectralEvaluator"),
])
def test_old_names_warn_and_name_the_new_path(module, name, new):
    import importlib

    with pytest.warns(DeprecationWarning, match=new.replace(".", r"\.")):
        found = getattr(importlib.import_module(module), name)
    target_module, _, attribute = new.rpartition(".")
    assert found is getattr(importlib.import_module(target_module), attribute)


def test_the_old_entry_points_still_work_and_give_the_one_optimisation():
    from tdsuspension.optimize.legacy import evaluate_feedback, optimize_channels, optimize_feedback

    with pytest.warns(DeprecationWarning, match=r"tdsuspension\.optimize\.optimize"):
        old = optimize_feedback(HARMONIC, evaluator="spectral", particles=6, iterations=3, seed=1, polish=False)
    new = optimize(load_model("seat-quarter-car"), road=HARMONIC, particles=6, iterations=3, seed=1, polish=False)
    assert isinstance(old, Optimization) and old.g == new.g and old.tau == new.tau
    assert old.objective == pytest.approx(new.objective, rel=1e-12)
    assert old.paper is not None and old.to_dict()["paper"]["g"] == HARMONIC.paper_optimum[0]
    with pytest.warns(DeprecationWarning):
        point = evaluate_feedback(HARMONIC, old.g, old.tau, evaluator="spectral")
    assert float(point.objective[0]) == pytest.approx(old.objective, rel=1e-12)
    with pytest.warns(DeprecationWarning, match=r"tdsuspension\.optimize\.optimize"):
        several = optimize_channels(HARMONIC, plant=load_model("half-car"), tune=("g_front",), particles=6,
                                    iterations=3, seed=1, polish=False)
    assert isinstance(several, Optimization) and several.space.names == ("g_front",)


def test_the_evaluator_is_the_one_swarm_interface():
    ev = make_evaluator(load_model("seat-quarter-car"), HARMONIC)
    assert isinstance(ev, Evaluator)
    x = np.array([[18815.1534673518, 0.868044394480619], [3e5, 0.5]])
    np.testing.assert_array_equal(ev(x), ev.evaluate(x).cost)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        np.testing.assert_array_equal(ev.evaluate(x[:, 0], x[:, 1]).cost, ev(x))


def test_a_road_with_its_window_is_a_scenario():
    from tdsuspension import ParameterError

    plant = load_model("seat-quarter-car")
    budget = {"particles": 6, "iterations": 3, "seed": 1, "polish": False}
    by_road = optimize(plant, road=HARMONIC.road, **budget)
    by_scenario = optimize(plant, road=HARMONIC, **budget)
    assert by_road.objective == by_scenario.objective and by_road.scenario == "custom"
    with pytest.raises(ParameterError, match="duration and settle are required"):
        optimize(plant, road=HARMONIC.road, evaluator="time", **budget)


def test_bounds_apply_to_the_default_one_channel_design_and_bad_ones_are_refused():
    from tdsuspension import ParameterError, load_model
    from tdsuspension.optimize import optimize
    from tdsuspension.road import HarmonicRoad

    plant = load_model("quarter-car")
    res = optimize(plant, road=HarmonicRoad(), bounds={"g": (0.0, 100.0), "tau": (0.1, 0.2)}, particles=6,
                   iterations=3, polish=False, seed=1)
    assert res.to_dict()["bounds"] == {"g": [0.0, 100.0], "tau": [0.1, 0.2]}
    assert 0.0 <= res.x[0] <= 100.0 and 0.1 <= res.x[1] <= 0.2
    with pytest.raises(ParameterError, match=r"^bounds = \{'nope': \.\.\.\} is not allowed: .* 'g' and 'tau'"):
        optimize(plant, road=HarmonicRoad(), bounds={"nope": (0.0, 1.0)}, particles=6, iterations=3)
    with pytest.raises(ParameterError, match="tau_bounds"):
        optimize(plant, road=HarmonicRoad(), bounds={"tau": (-1.0, 1.0)}, particles=6, iterations=3)
    for bad in (None, "nope"):
        with pytest.raises(ParameterError, match=r"^road = .* is not allowed: must be a Road, a Scenario"):
            optimize(plant, road=bad, particles=6, iterations=3)


def test_the_spectral_evaluator_takes_the_roads_speed_as_the_stationary_rms_does():
    from tdsuspension import load_model
    from tdsuspension.optimize import make_evaluator
    from tdsuspension.road import RandomRoad
    from tdsuspension.scenarios import Scenario
    from tdsuspension.stationary import stationary_rms

    plant = load_model("half-car")
    slow = RandomRoad.iso8608("C", speed=5.0)
    sc = Scenario(name="slow", description="class C at 5 m/s", road=slow, duration=10.0, settle=0.0, dt=1e-3)
    ev = make_evaluator(plant, sc, tune=["g_front"], spectrum="continuous")
    passive = ev.passive_rms["body_acceleration"]
    assert passive == pytest.approx(stationary_rms(plant, slow, speed=5.0).rms["body_acceleration"], rel=1e-6)
    assert passive != pytest.approx(stationary_rms(plant, slow, speed=20.0).rms["body_acceleration"], rel=1e-2)
