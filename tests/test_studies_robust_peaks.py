"""Robust design with a stated probability of violation of the travel and lift-off limits
(``optimize --population --violation-probability P``): the line bound against Rice's
exceedance on a random road, checked by simulation, and the per-member probabilities."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
from cli_helpers import assert_one_line_error, run_cli, run_json

from tdsuspension.errors import ParameterError
from tdsuspension.frequency import harmonic_steady_state, plant_transfer_function
from tdsuspension.models import load_model
from tdsuspension.plant.modelfile import model_to_toml
from tdsuspension.road import RandomRoad
from tdsuspension.stationary import exceedance_probability, line_spectral_moments
from tdsuspension.studies import parse_study
from tdsuspension.studies.robust import PopulationObjective, optimize_population

TUNE = ["g_front", "tau_front", "g_rear", "tau_rear"]
#: Two stable delayed channels of the half car.
DESIGN = np.array([-2605.6, 0.19, -6684.7, 0.32])
TRAVEL = 0.025       # m: below the line bound of either axle (0.061 m), above Rice's level at 1e-3 (0.021 m)
WINDOW = (2.0, 20.0)  # the paper's random scenario: settle, duration (s)


def model_file(tmp_path, name: str, travel: float) -> str:
    plant = load_model(name)
    plant = dataclasses.replace(plant, travel_limits={t.element: travel for t in plant.travel_limits})
    path = tmp_path / f"{name}-{travel!r}.toml"
    path.write_text(model_to_toml(plant))
    return str(path)


def study_text(model: str, *, road: str = "random", extra: str = "", controller: str = "") -> str:
    return f'''format = 1
name = "travel"
model = "{model}"
road = "{road}"
evaluator = "spectral"
{extra}
[[controller]]
name = "passive"
{controller}
'''


def test_a_design_the_line_bound_rejects_is_accepted_at_1e_3_and_its_simulated_peaks_stay_under_the_limit(tmp_path):
    from tdsuspension.simulation import simulate_plant

    study = parse_study(study_text(model_file(tmp_path, "half-car", TRAVEL)))
    bound = PopulationObjective(study, tune=TUNE)
    rice = PopulationObjective(study, tune=TUNE, violation_probability=1e-3)
    assert rice.window == WINDOW[1] - WINDOW[0]
    old, new = bound.evaluators[0].evaluate(DESIGN[None]), rice.evaluators[0].evaluate(DESIGN[None])
    assert not old.feasible[0] and set(old.violated[0]) == {"front_suspension_deflection_travel",
                                                           "rear_suspension_deflection_travel"}
    assert old.peaks["front_suspension_deflection"][0] > 2 * TRAVEL
    assert new.feasible[0] and new.violated[0] == []
    assert new.objective[0] == old.objective[0]          # the RMS values and J are the same steady state
    assert "probability 0.001 in 18 s" in new.to_dict(0)["window_definition"]
    summary = rice.summary(DESIGN).to_dict()
    assert summary["violated"] == [[]] and summary["largest_probability"] < 1e-3
    travel_p = summary["probabilities"][0]["front_suspension_deflection_travel"]
    assert 0 < travel_p < 1e-3
    assert math.isinf(bound.summary(DESIGN).cost) and math.isfinite(rice.summary(DESIGN).cost)
    # the member's own road and five more draws of it, simulated from rest: the peak after
    # the settle time stays under the limit the line bound says it crosses
    ev = rice.evaluators[0]
    gains, delays = ev.space.channel_values(DESIGN[None])
    names = ["front_suspension_deflection", "rear_suspension_deflection"]
    roads = [ev.measurement.road] + [dataclasses.replace(ev.measurement.road, seed=s) for s in range(5)]
    for road in roads:
        result = simulate_plant(ev.plant, road, duration=WINDOW[1], dt=2e-3, gains=gains, delays=delays,
                                speed=ev.measurement.speed, outputs=names, keep_states=False)
        inside = result.time >= WINDOW[0]
        for name in names:
            peak = float(np.abs(result.outputs[name][0][inside]).max())
            assert peak < TRAVEL, (road.seed, name, peak)
            assert peak > 0.25 * TRAVEL        # the road does excite the travel


def test_the_one_channel_design_holds_the_travel_limit_to_the_stated_probability(tmp_path):
    """The quarter car with a 15 mm travel limit on the paper's random road: the passive loop
    exceeds it in 18 s with a probability of about 2 % (checked against the moments of a
    fine line sum of the same spectrum), so it is infeasible at 1e-3 and feasible at 0.1;
    without a probability the robust design checks stability alone."""
    controller = "[[controller]]\nname = \"delay\"\ng = 0.0\ntau = 0.1"
    study = parse_study(study_text(model_file(tmp_path, "quarter-car", 0.015), controller=controller))
    loose = PopulationObjective(study, violation_probability=0.1)
    strict = PopulationObjective(study, violation_probability=1e-3)
    stability = PopulationObjective(study)
    values, found = loose.evaluate([0.0], [0.1])
    probability = found["suspension_deflection_travel"][0, 0]
    plant = loose.members[0].plant
    road = RandomRoad.paper(n_intervals=6000)
    lines = road.sinusoids()
    h = plant_transfer_function(plant, lines.omega, outputs=["suspension_deflection"])
    lambda_0, lambda_2 = line_spectral_moments(h, lines.amplitude, lines.omega)
    expected = exceedance_probability(lambda_0["suspension_deflection"], lambda_2["suspension_deflection"], 0.015,
                                      18.0)
    assert probability == pytest.approx(float(expected), rel=1e-3)
    assert 1e-3 < probability < 0.1
    assert math.isfinite(values[0, 0]) and math.isinf(strict.objectives([0.0], [0.1])[0, 0])
    assert stability.objectives([0.0], [0.1])[0, 0] == values[0, 0]
    summary = strict.summary(0.0, 0.1).to_dict()
    assert summary["violated"] == [["suspension_deflection_travel"]]
    assert summary["probabilities"][0]["suspension_deflection_travel"] == pytest.approx(probability)
    assert "probabilities" not in stability.summary(0.0, 0.1).to_dict()


def test_the_harmonic_road_keeps_its_exact_peak(tmp_path):
    """One sine: P is 1 where the amplitude exceeds the limit, else 0 (the paper's model, its
    harmonic road; the amplitude from the paper model's own transfer function)."""
    amplitude = harmonic_steady_state(load_model_paper(), 6.6, 0.05).amplitudes["suspension_deflection"]
    controller = "[[controller]]\nname = \"delay\"\ng = 0.0\ntau = 0.1"
    for travel, expected in ((0.9 * amplitude, 1.0), (1.1 * amplitude, 0.0)):
        study = parse_study(study_text(model_file(tmp_path, "seat-quarter-car", travel), road="harmonic",
                                       controller=controller))
        _, found = PopulationObjective(study, violation_probability=1e-3).evaluate([0.0], [0.1])
        assert found["suspension_deflection_travel"][0, 0] == expected


def load_model_paper():
    from tdsuspension import VehicleModel

    return VehicleModel()


def test_violation_probability_options_and_the_per_member_table(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(study_text(model_file(tmp_path, "half-car", TRAVEL), extra="[factors]\nbody = { values = [600.0, 800.0] }"))
    with pytest.raises(ParameterError, match="violation_probability = 0 is not allowed"):
        optimize_population(parse_study(path.read_text()), tune=TUNE, violation_probability=0)
    budget = ["--particles", "3", "--iterations", "1", "--no-polish", "--seed", "1", "--tune", ",".join(TUNE),
              "--bounds=g_front=-3000:-2000", "--bounds=g_rear=-7000:-6000", "--bounds=tau_front=0.18:0.2",
              "--bounds=tau_rear=0.3:0.33"]
    data = run_json("optimize", "--population", str(path), "--violation-probability", "1e-3", *budget)
    assert data["robust"]["violation_probability"] == 1e-3 and data["robust"]["window_s"] == 18.0
    assert len(data["robust"]["probabilities"]) == 2
    for row in data["table"]:
        assert set(row["P_robust"]) == {"front_suspension_deflection_travel", "rear_suspension_deflection_travel",
                                        "front_tire_dynamic_load_no_lift_off", "rear_tire_dynamic_load_no_lift_off"}
    assert data["feasible"]
    text = run_cli("optimize", "--population", str(path), "--violation-probability", "1e-3", *budget)
    assert text.returncode == 0, text.stderr
    assert "largest probability of exceeding a travel or lift-off limit in 18 s" in text.stdout
    assert "largest P(exceed) robust" in text.stdout
    assert_one_line_error(run_cli("optimize", "--population", str(path), "--violation-probability", "1.5"),
                          "--violation-probability = 1.5 is not allowed", "0 < P < 1")
    assert_one_line_error(run_cli("optimize", "--road", "random", "--violation-probability", "1e-3"),
                          "--violation-probability = 1e-3 is not allowed without --population")


def _near(design, width: float = 1e-4) -> list[str]:
    """--bounds of a box of relative width `width` around `design` (TUNE's order)."""
    out = []
    for name, value in zip(TUNE, design):
        lo, hi = sorted((float(value) * (1 - width), float(value) * (1 + width)))
        out += ["--bounds", f"{name}={lo!r}:{hi!r}"]
    return out


def test_optimize_tune_takes_the_violation_probability_the_line_bound_rejects_the_design(tmp_path):
    model = model_file(tmp_path, "half-car", TRAVEL)
    command = ["optimize", "--model", model, "--road", "random", "--tune", ",".join(TUNE), *_near(DESIGN),
               "--particles", "4", "--iterations", "2", "--no-polish"]
    line = run_cli(*command, "--json")
    assert line.returncode == 1, line.stderr              # every design of the box crosses the line bound
    line = json.loads(line.stdout)
    assert not line["feasible"] and "front_suspension_deflection_travel" in line["evaluation"]["violated"]
    rice = run_json(*command, "--violation-probability", "1e-3")
    assert rice["feasible"] and rice["evaluation"]["violated"] == []
    assert rice["violation_probability"] == 1e-3
    assert "probability 0.001 in 18 s" in rice["evaluation"]["window_definition"]
    # the reported probabilities are Rice's from the moments of the best design's line response
    plant = load_model(model)
    x = [rice["x"][name] for name in TUNE]
    for name, value in zip(("front", "rear"), (x[:2], x[2:])):
        plant = plant.with_channel(name, gain=value[0], delay=value[1])
    lines = RandomRoad.paper().sinusoids()
    names = ["front_suspension_deflection", "rear_suspension_deflection"]
    h = plant_transfer_function(plant, lines.omega, outputs=names)
    lambda_0, lambda_2 = line_spectral_moments(h, lines.amplitude, lines.omega)
    for output in names:
        expected = exceedance_probability(lambda_0[output], lambda_2[output], TRAVEL, WINDOW[1] - WINDOW[0])
        assert rice["probabilities"][f"{output}_travel"] == pytest.approx(float(np.ravel(expected)[0]), rel=1e-9)
        assert 0 < rice["probabilities"][f"{output}_travel"] < 1e-3
    text = run_cli(*command, "--violation-probability", "1e-3")
    assert text.returncode == 0 and "P(limit exceeded within 18 s)" in text.stdout
    for value, fragment in (("1.5", "--violation-probability = 1.5 is not allowed"),
                            ("0", "--violation-probability = 0 is not allowed")):
        assert_one_line_error(run_cli(*command, "--violation-probability", value), fragment, "0 < P < 1")
    assert_one_line_error(run_cli(*command, "--violation-probability", "1e-3", "--evaluator", "time"),
                          "--violation-probability = 1e-3 is not allowed with --evaluator time")
    assert_one_line_error(run_cli(*command, "--max-violation", "0.1"),
                          "--max-violation = 0.1 is not allowed without --population")
