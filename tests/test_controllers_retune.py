"""A comparison records the gains of the vehicle it simulated, and the baselines are tuned
for that vehicle: under ``--set`` the paper's Table 1 gains are neither recorded nor used."""

import numpy as np
import pytest

from cli_helpers import run_json
from tdsuspension import VehicleModel, VehicleParameters
from tdsuspension.paper.comparison import compare_controllers
from tdsuspension.controllers import LQR, TUNED_PARAMETERS, Skyhook
from tdsuspension.scenarios import get_scenario
from tdsuspension.tuning import steady_state_objective, tuned_controller

SOFT = VehicleModel(parameters=VehicleParameters(c2=800.0))


def test_the_record_holds_the_lqr_gain_of_the_vehicle_simulated():
    sc = get_scenario("paper-harmonic")
    lqr = LQR.from_objective(SOFT, sc.road)
    comp = compare_controllers({"lqr": lqr}, road=sc.road, model=SOFT, duration=2.0, settle=1.0)
    record = comp.to_dict()["controllers"]["lqr"]["controller"]
    used = lqr.state_gain(SOFT)
    np.testing.assert_allclose(record["state_gain"], used, rtol=1e-12)
    assert record["road_gain"] == pytest.approx(lqr.road_gain(SOFT), rel=1e-12)
    # the default vehicle's gain for the same weights is another one
    assert not np.allclose(record["state_gain"], lqr.state_gain(VehicleModel()), rtol=1e-3)


def test_compare_with_set_records_the_gain_the_simulation_used():
    args = ("compare", "--road", "harmonic", "--duration", "2", "--settle", "1", "--controllers", "passive,lqr")
    soft = run_json(*args, "--set", "c2=800")["controllers"]["lqr"]["controller"]
    firm = run_json(*args)["controllers"]["lqr"]["controller"]
    lqr = LQR.from_objective(SOFT, get_scenario("paper-harmonic").road)
    actuator = soft["actuators"].index("suspension")
    np.testing.assert_allclose(soft["state_gain"][actuator], lqr.state_gain(SOFT), rtol=1e-9)
    assert soft["state_gain"] != firm["state_gain"]


@pytest.mark.parametrize("scenario", ["paper-harmonic", "paper-random"])
def test_skyhook_is_retuned_for_another_vehicle(scenario):
    road = get_scenario(scenario).road
    stored = Skyhook(**TUNED_PARAMETERS["skyhook"][scenario])
    tuned = tuned_controller("skyhook", scenario=scenario, model=SOFT)
    assert tuned.c_sky != stored.c_sky
    at_tuned = steady_state_objective(tuned, SOFT, road)
    at_stored = steady_state_objective(stored, SOFT, road)
    assert at_tuned.feasible
    assert at_tuned.value <= at_stored.value + 1e-12 or not at_stored.feasible
    # Table 1 keeps the stored gains
    assert tuned_controller("skyhook", scenario=scenario, model=VehicleModel()).c_sky == stored.c_sky


@pytest.mark.slow
def test_backstepping_is_retuned_for_another_vehicle():
    from tdsuspension.paper.backstepping import Backstepping

    stiff = VehicleModel(parameters=VehicleParameters(k2=30000.0, c2=800.0))
    road = get_scenario("paper-harmonic").road
    stored = Backstepping(**TUNED_PARAMETERS["backstepping"]["paper-harmonic"])
    tuned = tuned_controller("backstepping", scenario="paper-harmonic", model=stiff)
    assert (tuned.k_a, tuned.k_b, tuned.wheel_damping) != (stored.k_a, stored.k_b, stored.wheel_damping)
    at_tuned = steady_state_objective(tuned, stiff, road)
    at_stored = steady_state_objective(stored, stiff, road)
    assert at_tuned.feasible
    assert at_tuned.value <= at_stored.value + 1e-12 or not at_stored.feasible


def test_a_baseline_that_cannot_be_tuned_for_the_vehicle_is_named_with_the_users_value():
    from cli_helpers import assert_one_line_error, run_cli

    args = ("compare", "--road", "harmonic", "--duration", "4", "--settle", "2", "--set", "m_s=1e7")
    proc = run_cli(*args, "--controllers", "passive,skyhook")
    assert_one_line_error(proc, "--controllers entry 'skyhook' is not allowed with --set m_s=1e7", "c_sky")
    assert "345" not in proc.stderr          # Table 1's body mass is not the vehicle built
    out = run_json(*args, "--controllers", "passive,lqr")
    lqr = out["controllers"]["lqr"]["controller"]
    heavy = VehicleModel(parameters=VehicleParameters(m_s=1e7))
    design = LQR.from_objective(heavy, get_scenario("paper-harmonic").road)
    np.testing.assert_allclose(lqr["state_gain"][lqr["actuators"].index("suspension")], design.state_gain(heavy),
                               rtol=1e-6)
