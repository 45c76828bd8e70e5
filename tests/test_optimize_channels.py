"""Design with several delayed channels: the optimiser on a half car's (g_front, tau_front,
g_rear), checked against the argument principle at the optimum and a coarse grid search
of the same objective; the CLI's --tune/--bounds/--channel and evaluate's margins."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cli_helpers import HANG
from tdsuspension.errors import ParameterError
from tdsuspension.models import load_model
from tdsuspension.optimize import DesignSpace, make_evaluator, optimize
from tdsuspension.scenarios import get_scenario
from tdsuspension.stability.delays import argument_principle_count

CLI = str(Path(sys.executable).with_name("tdsuspension"))
TUNE = ["g_front", "tau_front", "g_rear"]
BOUNDS = {"g_front": (-6000.0, 6000.0), "tau_front": (0.005, 0.06), "g_rear": (-6000.0, 6000.0)}


@pytest.fixture(scope="module")
def problem():
    plant = load_model("half-car").with_channel("rear", delay=0.03)
    return get_scenario("paper-random"), plant


def _at(plant, channels):
    for name, c in channels.items():
        plant = plant.with_channel(name, gain=c["g"], delay=c["tau"])
    return plant


def test_optimum_is_stable_by_the_argument_principle_and_beats_a_grid(problem):
    scenario, plant = problem
    result = optimize(plant, road=scenario, tune=TUNE, bounds=BOUNDS, particles=8, iterations=6,
                      seed=3, polish=True)
    assert result.feasible
    out = result.to_dict()
    assert set(out["channels"]) == {"front", "rear"}
    assert out["channels"]["rear"]["tau"] == 0.03          # the untuned delay stays fixed
    # the search's record as the one-channel design gives it: a history per tuned variable
    # (and the swarm's inertia), the polish's evaluations counted in
    assert set(out["history"]) == {"best", "mean", "weight", *TUNE}
    for i, name in enumerate(TUNE):
        assert len(out["history"][name]) == 6 and out["history"][name][-1] == result.search.x[i]
    assert out["evaluations"] == out["search_evaluations"] + result.polish.evaluations
    assert out["search_evaluations"] == 8 * 6 and result.polish.evaluations > 0
    at = _at(plant, out["channels"])
    assert argument_principle_count(at).count == 0
    ev = make_evaluator(plant, scenario, tune=TUNE, bounds=BOUNDS)
    axes = [np.linspace(lo, hi, 4) for lo, hi in ev.space.bounds]
    grid = np.array(np.meshgrid(*axes, indexing="ij")).reshape(3, -1).T
    best_grid = float(np.min(ev(grid)))
    assert np.isfinite(best_grid)
    assert result.objective <= best_grid + 1e-12


def test_untuned_channel_keeps_its_values_and_bad_names_are_refused(problem):
    _, plant = problem
    space = DesignSpace.from_names(plant, ["tau_rear"], bounds={"tau_rear": (0.0, 0.1)})
    gains, delays = space.channel_values(np.array([[0.05]]))
    assert gains.tolist() == [[0.0, 0.0]] and delays.tolist() == [[0.0, 0.05]]
    with pytest.raises(ParameterError, match="g_middle"):
        DesignSpace.from_names(plant, ["g_middle"])
    with pytest.raises(ParameterError, match="tau_front"):
        DesignSpace.from_names(plant, ["tau_front"], bounds={"tau_front": (-1.0, 1.0)})


def test_distinct_and_equal_delays_use_their_own_verdicts(problem):
    scenario, plant = problem
    ev = make_evaluator(plant, scenario, tune=TUNE, bounds=BOUNDS)
    e = ev.evaluate(np.array([[3000.0, 0.02, 2000.0], [3000.0, 0.03, 2000.0], [0.0, 0.02, 2000.0]]))
    assert [s.method for s in e.stability] == ["several delays", "equal delays", "one delay"]
    # an unstable design (large gains beyond the gain margin) is screened out, not measured
    bad = ev.evaluate(np.array([[-2.0e5, 0.05, -2.0e5]]))
    assert not bad.constraints["stable"][0] and np.isinf(bad.rms["body_acceleration"][0])
    assert argument_principle_count(_at(plant, bad.to_dict(0)["channels"])).count > 0


def _run(*args):
    return subprocess.run([CLI, *args], capture_output=True, text=True, timeout=HANG)


def test_cli_optimize_tune_json_and_refusals():
    r = _run("optimize", "--model", "half-car", "--road", "random", "--tune", "g_front,tau_front,g_rear",
             "--channel", "rear:tau=0.03", "--bounds", "g_front=-6000:6000", "--bounds", "g_rear=-6000:6000",
             "--bounds", "tau_front=0.005:0.06", "--particles", "4", "--iterations", "2", "--no-polish", "--json")
    assert r.returncode in (0, 1), r.stderr
    out = json.loads(r.stdout)
    assert out["tuned"] == TUNE and out["bounds"]["tau_front"] == [0.005, 0.06]
    assert set(out["channels"]["front"]) == {"g", "tau"} and out["channels"]["rear"]["tau"] == 0.03
    for bad in (["--bounds", "g_front=1:0"], ["--bounds", "g_front"], ["--tune", "g_middle"],
                ["--bounds", "tau_rear=0:1"]):
        r = _run("optimize", "--model", "half-car", "--road", "random", "--tune", "g_front,tau_front", *bad)
        assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr
        assert bad[1].split("=")[0] in r.stderr
    r = _run("optimize", "--road", "harmonic", "--tune", "g_front")
    assert r.returncode == 2 and "--tune" in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_cli_evaluate_several_channels_with_margins():
    r = _run("evaluate", "--model", "half-car", "--road", "random", "--channel", "front:g=3000,tau=0.02",
             "--channel", "rear:g=2000,tau=0.03", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["channels"] == {"front": {"g": 3000.0, "tau": 0.02}, "rear": {"g": 2000.0, "tau": 0.03}}
    assert out["stable"] and out["stability"]["method"] == "several delays"
    gm = out["gain_margin"]
    # scaling both gains by the margin's bounds puts the loop on the edge of stability
    plant = _at(load_model("half-car"), out["channels"])
    inside, outside = 0.98 * gm["upper"], 1.02 * gm["upper"]
    counts = [argument_principle_count(plant.with_channel("front", gain=3000.0 * k).with_channel(
        "rear", gain=2000.0 * k)).count for k in (inside, outside)]
    assert counts[0] == 0 and counts[1] > 0
    assert set(out["delay_margin"]) >= {"lower", "upper", "unbounded"}
    r = _run("evaluate", "--model", "half-car", "--road", "random", "--channel", "front:g=-2e5,tau=0.05",
             "--channel", "rear:g=-2e5,tau=0.03")
    assert r.returncode == 1 and "UNSTABLE" in r.stdout and "margins: none" in r.stdout
