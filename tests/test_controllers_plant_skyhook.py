"""Skyhook tuned for any plant (tdsuspension.tuning.tuned_plant_gains), checked against the
objective computed through the plant's first-order state space (not the tuner's
second-order transfer functions) and the closed loop's eigenvalues."""

import numpy as np
import pytest

from tdsuspension.controllers import TUNED_PARAMETERS, Skyhook
from tdsuspension.metrics import RideObjective
from tdsuspension.models import preset
from tdsuspension.scenarios import get_scenario
from tdsuspension.tuning import (
    DEFAULT_STABILITY_MARGIN,
    plant_steady_state_objective,
    tuned_controller,
    tuned_plant_gains,
)

PAPER_C_SKY = TUNED_PARAMETERS["skyhook"]["paper-harmonic"]["c_sky"]


def _state_space(plant, c_sky):
    """``X' = (A + B_x K) X + E r + E_dot r'``, ``Y = (C_y + D_y K) X + F_y r + G_y r'`` with the
    skyhook state gain built here from the plant's own matrices: every actuator the delayed
    channels drive feels ``f = c_sky * (velocity of its reaction node)``."""
    m = plant.matrices
    n = plant.n_dof
    k = np.zeros((len(plant.actuator_names), 2 * n))
    for channel in plant.channels:
        a = plant.actuator_names.index(channel.actuator)
        reaction = plant.actuators[a].reaction
        k[a, :n] = c_sky * np.array(plant._node_row(reaction, float))
    a_cl = np.asarray(m.A) + np.asarray(m.B_x) @ k
    c_cl = np.asarray(m.C_y) + np.asarray(m.D_y) @ k
    return a_cl, c_cl, m


def _independent(plant, road, c_sky):
    """(J, decay rate, feasible) from the state space on the road's lines (one contact)."""
    a_cl, c_cl, m = _state_space(plant, c_sky)
    decay = -float(np.max(np.linalg.eigvals(a_cl).real))
    lines = road.sinusoids()
    names = [o.name for o in plant.outputs]
    stack = RideObjective.for_plant(plant)

    def rms_and_peak(a, c):
        amp = {q: [] for q in names}
        for w, amplitude in zip(lines.omega, lines.amplitude):
            x = np.linalg.solve(1j * w * np.eye(a.shape[0]) - a, (np.asarray(m.E) + 1j * w * np.asarray(m.E_dot))[:, 0])
            y = c @ x + (np.asarray(m.F_y) + 1j * w * np.asarray(m.G_y))[:, 0]
            for q, v in zip(names, y):
                amp[q].append(amplitude * abs(v))
        return ({q: float(np.sqrt(np.sum(np.square(v)) / 2)) for q, v in amp.items()},
                {q: float(np.sum(v)) for q, v in amp.items()})

    a_p, c_p, _ = _state_space(plant, 0.0)
    passive, _ = rms_and_peak(a_p, c_p)
    rms, peak = rms_and_peak(a_cl, c_cl)
    ride = stack.evaluate(rms, passive, peak)
    feasible = all(ride.constraints.values()) and decay >= DEFAULT_STABILITY_MARGIN
    return ride.value, decay, feasible


@pytest.mark.parametrize("scenario", ["paper-harmonic", "paper-random"])
def test_quarter_car_skyhook_is_the_best_feasible_gain_by_an_independent_evaluation(scenario):
    plant = preset("quarter-car")
    road = get_scenario(scenario).road
    tuned = tuned_plant_gains(Skyhook(), scenario, plant)["c_sky"]
    j_tuned, decay, feasible = _independent(plant, road, tuned)
    assert feasible and decay >= DEFAULT_STABILITY_MARGIN - 1e-9
    # the tuner's exact steady state agrees with the state-space one
    own = plant_steady_state_objective(Skyhook(c_sky=tuned), plant, road, stability_margin=DEFAULT_STABILITY_MARGIN)
    assert own.feasible and own.value == pytest.approx(j_tuned, rel=1e-9)
    assert own.spectral_abscissa == pytest.approx(-decay, rel=1e-9)
    # the paper's gain, 0.5x and 2x of it and of the tuned one: infeasible or not better
    candidates = [PAPER_C_SKY, 0.5 * PAPER_C_SKY, 2 * PAPER_C_SKY, 0.5 * tuned, 2 * tuned, 0.99 * tuned]
    for c in candidates:
        j, _, ok = _independent(plant, road, c)
        assert not ok or j >= j_tuned - 1e-12, c
    assert _independent(plant, road, 0.5 * tuned)[2]            # a feasible comparison is made
    # J falls with c_sky here: the tuned gain sits on the decay-rate limit, just above it violates
    assert _independent(plant, road, 1.01 * tuned)[1] < DEFAULT_STABILITY_MARGIN
    assert tuned != pytest.approx(PAPER_C_SKY, rel=1e-6)


def test_the_paper_preset_keeps_the_table_1_gains():
    plant = preset("seat-quarter-car")
    for scenario in ("paper-harmonic", "paper-random"):
        for kind, semi in (("skyhook", False), ("skyhook-semiactive", True)):
            assert tuned_plant_gains(Skyhook(semi_active=semi), scenario, plant) == TUNED_PARAMETERS[kind][scenario]
        ctrl = tuned_controller("skyhook", scenario=scenario, plant=plant)
        assert ctrl.c_sky == TUNED_PARAMETERS["skyhook"][scenario]["c_sky"] and ctrl.tuned_for is None
        assert "tuned_for" not in ctrl.plant_parameters(plant)


def test_the_clipped_skyhook_is_tuned_on_the_plant_time_simulation():
    """The clipped form on the quarter car: feasible and not worse than 0.5x and 2x its gain
    or the paper's clipped gain, each measured by the plant simulator over the scenario's
    steady window (the objective and constraints summed here from the simulated outputs)."""
    from tdsuspension.comparison import _plant_metrics
    from tdsuspension.controllers import Passive
    from tdsuspension.simulation import simulate_plant

    plant = preset("quarter-car")
    sc = get_scenario("paper-harmonic")
    tuned = tuned_plant_gains(Skyhook(semi_active=True), "paper-harmonic", plant)["c_sky"]
    names = [k for k, _ in plant.objective.weights]
    stack = RideObjective.for_plant(plant)

    def measured(ctrl):
        result = simulate_plant(ctrl.closed_loop_plant(plant), sc.road, duration=sc.duration, dt=sc.dt,
                                outputs=stack.outputs, force_law=ctrl.plant_force_law(plant), keep_states=False)
        m = _plant_metrics(result, stack.outputs, settle=sc.settle)
        return {q: float(m.rms[q][0]) for q in stack.outputs}, {q: float(m.peak[q][0]) for q in stack.outputs}

    passive, _ = measured(Passive())

    def objective(c):
        rms, peak = measured(Skyhook(c_sky=c, semi_active=True))
        j = sum(w * rms[q] / passive[q] for q, w in plant.objective.weights)
        return j, all(stack.check(rms, passive, peak).values())

    j_tuned, ok = objective(tuned)
    assert ok and set(names) <= set(stack.outputs)
    paper = TUNED_PARAMETERS["skyhook-semiactive"]["paper-harmonic"]["c_sky"]
    for c in (0.5 * tuned, 2 * tuned, paper):
        j, feasible = objective(c)
        assert not feasible or j >= j_tuned - 1e-12, c
    assert Skyhook(c_sky=tuned, semi_active=True).plant_stability(plant).spectral_abscissa <= -DEFAULT_STABILITY_MARGIN
    assert tuned != pytest.approx(tuned_plant_gains(Skyhook(), "paper-harmonic", plant)["c_sky"], rel=1e-3)


def test_tuned_controller_records_what_it_was_tuned_for():
    plant = preset("quarter-car")
    ideal = tuned_controller("skyhook", scenario="paper-harmonic", plant=plant)
    clipped = tuned_controller("skyhook-semiactive", scenario="paper-harmonic", plant=plant)
    assert ideal.c_sky == tuned_plant_gains(Skyhook(), "paper-harmonic", plant)["c_sky"]
    assert clipped.c_sky == tuned_plant_gains(Skyhook(semi_active=True), "paper-harmonic", plant)["c_sky"]
    assert clipped.semi_active and clipped.tuned_for == ideal.tuned_for == "quarter-car on paper-harmonic"
    assert ideal.plant_to_dict(plant)["parameters"]["tuned_for"] == "quarter-car on paper-harmonic"
    assert "tuned_for = quarter-car on paper-harmonic" in ideal.describe(plant)
    # another road than the paper's two: the gains of paper-random, as on the paper's model
    other = tuned_controller("skyhook", scenario="bump", plant=plant)
    assert other.tuned_for == "quarter-car on paper-random"
    assert other.c_sky == tuned_plant_gains(Skyhook(), "paper-random", plant)["c_sky"]


def test_a_road_that_leaves_an_output_unexcited_drops_it_from_the_objective():
    """The full car on one profile for both tracks: no roll, its passive RMS is rounding
    noise; the tuned gain sits on the decay-rate limit (the objective falls with c_sky)
    instead of on a noise ratio."""
    plant = preset("full-car")
    road = get_scenario("paper-harmonic").road
    c = tuned_plant_gains(Skyhook(), "paper-harmonic", plant)["c_sky"]
    obj = plant_steady_state_objective(Skyhook(c_sky=c), plant, road, stability_margin=DEFAULT_STABILITY_MARGIN)
    assert obj.feasible and "body_roll_acceleration" not in obj.terms
    assert obj.passive_rms["body_roll_acceleration"] < 1e-12 * obj.passive_rms["body_acceleration"]
    assert Skyhook(c_sky=1.01 * c).plant_stability(plant).spectral_abscissa > -DEFAULT_STABILITY_MARGIN


def test_the_cache_is_by_plant_content():
    """A changed plant is tuned again (not served the cached gain of its preset), and each
    tuned gain is the best feasible one for its own plant."""
    plant = preset("quarter-car")
    road = get_scenario("paper-harmonic").road
    base = tuned_plant_gains(Skyhook(), "paper-harmonic", plant)["c_sky"]
    heavier = plant.with_values({"body": 2 * plant.parameters()["body"]})
    c = tuned_plant_gains(Skyhook(), "paper-harmonic", heavier)["c_sky"]
    assert c != pytest.approx(base, rel=1e-3)
    assert _independent(heavier, road, c)[2] and not _independent(heavier, road, 1.01 * c)[2]
    assert tuned_plant_gains(Skyhook(), "paper-harmonic", plant)["c_sky"] == base


def test_compare_and_simulate_on_a_plant_use_the_same_tuned_skyhook():
    from cli_helpers import run_cli, run_json

    plant = preset("quarter-car")
    expected = tuned_plant_gains(Skyhook(), "paper-harmonic", plant)["c_sky"]
    out = run_json("compare", "--model", "quarter-car", "--road", "harmonic", "--controllers", "passive,skyhook",
                   "--duration", "2", "--settle", "1")
    record = out["controllers"]["skyhook"]["controller"]["parameters"]
    assert record["c_sky"] == expected and record["tuned_for"] == "quarter-car on paper-harmonic"
    sim = run_json("simulate", "--model", "quarter-car", "--controller", "skyhook", "--road", "harmonic",
                   "--duration", "12")
    assert sim["controller_parameters"]["c_sky"] == expected
    assert sim["controller_parameters"]["tuned_for"] == "quarter-car on paper-harmonic"
    text = run_cli("compare", "--model", "quarter-car", "--road", "harmonic", "--controllers", "passive,skyhook",
                   "--duration", "2", "--settle", "1").stdout
    assert f"skyhook: c_sky = {expected:.6g}, tuned_for = quarter-car on paper-harmonic" in text
    paper = run_json("compare", "--model", "seat-quarter-car", "--road", "harmonic", "--controllers",
                     "passive,skyhook", "--duration", "2", "--settle", "1")
    assert paper["controllers"]["skyhook"]["controller"]["parameters"] == {
        "force_limit": None, "c_sky": PAPER_C_SKY, "semi_active": False}


def test_a_plant_where_no_skyhook_gain_keeps_the_constraints_is_told_not_run():
    """Quarter car with almost no passive damping and a soft spring: no c_sky reaches a decay
    rate of 0.5 1/s (the largest over the range is about 0.016 1/s)."""
    from cli_helpers import assert_one_line_error, run_cli, run_json

    sets = ("--set", "c2=1", "--set", "k2=100")
    plant = preset("quarter-car").with_values({"c2": 1.0, "k2": 100.0})
    best = max(-Skyhook(c_sky=c).plant_stability(plant).spectral_abscissa for c in np.geomspace(10, 1e6, 41))
    assert best < DEFAULT_STABILITY_MARGIN
    with pytest.raises(Exception, match="skyhook baseline is not allowed for model 'quarter-car'"):
        tuned_plant_gains(Skyhook(), "paper-harmonic", plant)
    out = run_json("compare", "--model", "quarter-car", *sets, "--road", "harmonic", "--duration", "2",
                   "--settle", "1")
    assert "skyhook" not in out["controllers"] and "decay rate of at least 0.5" in out["omitted"]["skyhook"]
    assert out["omitted"]["skyhook"].startswith("left out: with --model quarter-car --set c2=1 --set k2=100")
    assert_one_line_error(run_cli("compare", "--model", "quarter-car", *sets, "--road", "harmonic",
                                  "--controllers", "passive,skyhook"),
                          "--controllers entry 'skyhook' is not allowed with --model quarter-car --set c2=1")
    assert_one_line_error(run_cli("simulate", "--model", "quarter-car", *sets, "--road", "harmonic",
                                  "--controller", "skyhook"),
                          "--controller skyhook is not allowed with --model quarter-car --set c2=1")


def test_the_skyhook_search_computes_the_passive_reference_once(monkeypatch):
    """J is measured against passive: the tuner computes the passive RMS once for its whole
    search (not once per trial gain), J with that reference given is J computed afresh, and
    the reference is the passive RMS of the plant's state space on the road's lines."""
    import tdsuspension.tuning as tuning
    from tdsuspension.errors import ParameterError

    quarter = preset("quarter-car")
    plant = quarter.with_values({"body": 1.05 * quarter.parameters()["body"]})
    road = get_scenario("paper-harmonic").road
    calls = []
    original = tuning.passive_steady_state_rms
    monkeypatch.setattr(tuning, "passive_steady_state_rms", lambda p, r: calls.append(p) or original(p, r))
    c = tuned_plant_gains(Skyhook(), "paper-harmonic", plant)["c_sky"]
    assert len(calls) == 1
    passive = original(plant, road)
    given = plant_steady_state_objective(Skyhook(c_sky=c), plant, road, passive_rms=passive)
    fresh = plant_steady_state_objective(Skyhook(c_sky=c), plant, road)
    assert given.value == fresh.value and given.passive_rms == fresh.passive_rms
    a, c_y, m = _state_space(plant, 0.0)
    lines = road.sinusoids()
    names = [o.name for o in plant.outputs]
    square = dict.fromkeys(names, 0.0)
    for w, amplitude in zip(lines.omega, lines.amplitude):
        x = np.linalg.solve(1j * w * np.eye(a.shape[0]) - a, (np.asarray(m.E) + 1j * w * np.asarray(m.E_dot))[:, 0])
        y = c_y @ x + (np.asarray(m.F_y) + 1j * w * np.asarray(m.G_y))[:, 0]
        for q, v in zip(names, y):
            square[q] += (amplitude * abs(v)) ** 2 / 2
    for name, value in passive.items():
        assert value == pytest.approx(np.sqrt(square[name]), rel=1e-8)
    with pytest.raises(ParameterError, match="passive_rms has no"):
        plant_steady_state_objective(Skyhook(c_sky=c), plant, road, passive_rms={})
