"""Robust design over several delayed channels: ``optimize --population`` with ``--tune``
of the half car's (g_j, tau_j), every member stable and within the model's constraints."""

from __future__ import annotations

import math

import pytest
from cli_helpers import assert_one_line_error, run_cli

from tdsuspension.errors import ParameterError
from tdsuspension.studies import parse_study
from tdsuspension.studies.robust import PopulationObjective, optimize_population

BODIES = (600.0, 800.0)
STUDY = f'''format = 1
name = "half-car-load"
model = "half-car"
road = "random"
[factors]
body = {{ values = [{BODIES[0]}, {BODIES[1]}] }}
[[controller]]
name = "passive"
'''
TUNE = ["g_front", "tau_front", "g_rear", "tau_rear"]
BOUNDS = {"g_front": (-20000.0, 20000.0), "g_rear": (-20000.0, 20000.0), "tau_front": (0.01, 0.5),
          "tau_rear": (0.01, 0.5)}
#: A small budget: the claims checked below hold for any design found.
BUDGET = {"particles": 5, "iterations": 2, "seed": 1, "polish": False}


def evaluated(body: float, design: dict) -> dict:
    """What ``evaluate --model half-car --set body=BODY --road random --evaluator spectral
    --channel ...`` reports of one vehicle at the design (the paper's random road: the line
    steady state does not depend on the lines' phases)."""
    import numpy as np

    from tdsuspension.models import load_model
    from tdsuspension.optimize import DesignSpace, make_evaluator
    from tdsuspension.scenarios import get_scenario

    plant = load_model("half-car").with_values({"body": body})
    for name in ("front", "rear"):
        plant = plant.with_channel(name, gain=design[f"g_{name}"], delay=design[f"tau_{name}"])
    ev = make_evaluator(plant, get_scenario("paper-random"), tune=DesignSpace.fixed(plant), evaluator="spectral")
    return ev.evaluate(np.empty((1, 0))).to_dict(0)


def test_the_robust_design_of_two_channels_is_feasible_on_every_member_as_evaluate_says():
    result = optimize_population(parse_study(STUDY), tune=TUNE, bounds=BOUNDS, **BUDGET)
    out = result.to_dict()
    assert result.feasible and out["tuned"] == TUNE and out["reference"] == "nominal"
    design = out["design"]
    assert set(design) == set(TUNE) and all(BOUNDS[k][0] <= v <= BOUNDS[k][1] for k, v in design.items())
    robust = out["robust"]
    assert robust["violated"] == [[], []] and robust["unstable"] == 0
    assert robust["cost"] == max(robust["objectives"])          # the default criterion: the worst member
    for body, j in zip(BODIES, robust["objectives"]):
        ev = evaluated(body, design)
        assert ev["constraints"]["stable"] and ev["feasible"] and ev["violated"] == []
        assert j == pytest.approx(ev["objective"], rel=1e-12)
    # the nominal optimum, searched on the base vehicle alone, on the same population
    nominal = out["paper"]
    for body, j in zip(BODIES, nominal["objectives"]):
        ev = evaluated(body, nominal["design"])
        assert (j is None) == (not ev["feasible"])
        assert j is None or j == pytest.approx(ev["objective"], rel=1e-12)


def test_a_member_outside_a_constraint_makes_the_design_infeasible_unless_allowed():
    """The model's constraints per member: a design that violates one on one member (the
    heavier body's travel or an acceleration above its passive) costs inf, unless
    ``max_violation`` allows that share; the criterion then runs over the others."""
    from tdsuspension.studies.robust import RobustCriterion

    objective = PopulationObjective(parse_study(STUDY), tune=TUNE, bounds=BOUNDS)
    allowed = PopulationObjective(parse_study(STUDY), tune=TUNE, bounds=BOUNDS,
                                         criterion=RobustCriterion("worst", max_violation=0.5))
    # a large front gain with a long delay: unstable or outside a constraint on some member
    designs = [[-20000.0, 0.5, -20000.0, 0.45], [-2605.6, 0.19, -6684.7, 0.32], [15000.0, 0.02, -3000.0, 0.05]]
    values, violated = objective.evaluate(designs)
    assert any(math.isinf(v) for v in values.ravel()) and any(math.isfinite(v) for v in values.ravel())
    for i, design in enumerate(designs):
        for column, body in enumerate(BODIES):
            ev = evaluated(body, dict(zip(TUNE, design)))
            assert math.isinf(values[i, column]) == (not ev["feasible"])
            assert violated[i][column] == ev["violated"]
            if ev["feasible"]:
                assert values[i, column] == pytest.approx(ev["objective"], rel=1e-12)
    costs, shares = objective(designs), allowed(designs)
    for i in range(len(designs)):
        finite = [v for v in values[i] if math.isfinite(v)]
        assert costs[i] == (max(values[i]) if len(finite) == 2 else math.inf)
        assert shares[i] == (max(finite) if finite else math.inf)


def test_optimize_population_with_tune_on_the_command_line(tmp_path):
    path = tmp_path / "study.toml"
    path.write_text(STUDY)
    args = ["optimize", "--population", str(path), "--tune", ",".join(TUNE), "--particles", "5",
            "--iterations", "1", "--no-polish", "--seed", "1"]
    args += [f"--bounds={k}={lo!r}:{hi!r}" for k, (lo, hi) in BOUNDS.items()]
    proc = run_cli(*args)
    assert proc.returncode == 0, proc.stderr
    assert "robust optimum: g_front = " in proc.stdout and "nominal optimum: " in proc.stdout
    assert "within the constraints" in proc.stdout
    assert_one_line_error(run_cli("optimize", "--population", str(path), "--tune", "g_middle"),
                          "--tune = 'g_middle' is not allowed: model 'half-car' has no variable 'g_middle' "
                          "(its variables: g_front")
    assert_one_line_error(run_cli("optimize", "--population", str(path), "--tune", "g_front",
                                  "--bounds", "g_rear=0:1"), "--bounds 'g_rear=0:1' is not allowed: g_rear is not tuned (tuned: g_front)")
    with pytest.raises(ParameterError, match="bounds is not allowed without tune"):
        optimize_population(parse_study(STUDY), bounds=BOUNDS)


#: A study whose delay controller sets both channels, its rear delay drifting per member.
DESIGN = {"g_front": -2605.6, "tau_front": 0.19, "g_rear": -6684.7, "tau_rear": 0.32}
DRIFT = (0.95, 1.05)
SEVERAL = STUDY.replace("[factors]\n", f'[factors]\n"both.tau_rear" = {{ values = {list(DRIFT)!r}, relative = true }}\n') \
    + '[[controller]]\nname = "delay"\nlabel = "both"\n' + "".join(f"{k} = {v!r}\n" for k, v in DESIGN.items())


def member_design(values: dict, design: dict) -> dict:
    """The loop of a member at `design` (the tuned variables, the rest the controller's):
    the member's relative factor on the rear delay."""
    return {**DESIGN, **design, "tau_rear": {**DESIGN, **design}["tau_rear"] * values["both.tau_rear"]}


@pytest.mark.parametrize("tune", [TUNE, ["g_front", "tau_front"]])
def test_a_several_channel_controller_is_the_starting_design_and_gives_the_untuned_channels(tune):
    """The study's controller sets both channels: it is the starting design; a channel it sets
    but the search does not tune keeps its values (its delay drifting per member as in the
    table); each member's J at the start is what evaluate says of that vehicle and loop."""
    objective = PopulationObjective(parse_study(SEVERAL), tune=tune, bounds={k: BOUNDS[k] for k in tune})
    assert objective.start.tolist() == [DESIGN[k] for k in tune]
    summary = objective.summary(objective.start)
    values = objective.factor_values()
    assert sorted(v["both.tau_rear"] for v in values) == sorted(DRIFT * 2)
    for j, violated, member in zip(summary.objectives, summary.violated, values):
        ev = evaluated(member["body"], member_design(member, {}))
        assert ev["feasible"] and violated == []
        assert j == pytest.approx(ev["objective"], rel=1e-12)
    # a design off the start: the tuned variables move, the untuned rear channel stays the controller's
    moved = {"g_front": -2000.0, "tau_front": 0.2, "g_rear": -6000.0, "tau_rear": 0.3}
    x = [moved[k] for k in tune]
    for j, member in zip(objective.objectives([x])[0], values):
        ev = evaluated(member["body"], member_design(member, dict(zip(tune, x))))
        assert (math.isinf(j) and not ev["feasible"]) or j == pytest.approx(ev["objective"], rel=1e-12)


def test_the_robust_design_from_a_several_channel_controller_and_its_nominal_reference(tmp_path):
    """optimize --population --tune on a study whose controller sets both channels: the
    search runs (no refusal), and the nominal optimum beside it is searched with the
    controller's untuned rear channel (each member's J as evaluate says)."""
    result = optimize_population(parse_study(SEVERAL), tune=["g_front", "tau_front"],
                                 bounds={"g_front": BOUNDS["g_front"], "tau_front": BOUNDS["tau_front"]}, **BUDGET)
    out = result.to_dict()
    assert out["tuned"] == ["g_front", "tau_front"] and out["reference"] == "nominal"
    population = PopulationObjective(parse_study(SEVERAL), tune=["g_front", "tau_front"])
    for label in ("robust", "paper"):
        design = out["design"] if label == "robust" else out["paper"]["design"]
        for j, member in zip(out[label]["objectives"], population.factor_values()):
            ev = evaluated(member["body"], member_design(member, design))
            assert (j is None) == (not ev["feasible"])
            assert j is None or j == pytest.approx(ev["objective"], rel=1e-12)
    path = tmp_path / "study.toml"
    path.write_text(SEVERAL)
    proc = run_cli("optimize", "--population", str(path), "--tune", "g_front,tau_front", "--particles", "5", "--seed", "1",
                   "--iterations", "2", "--no-polish", "--bounds=g_front=-20000:20000", "--bounds=tau_front=0.01:0.5")
    assert proc.returncode == 0, proc.stderr
    assert "robust optimum: g_front = " in proc.stdout


def test_the_several_channel_population_objective_is_the_one_population_objective():
    import pytest

    import tdsuspension.studies.robust as robust

    with pytest.warns(DeprecationWarning, match=r"tdsuspension\.studies\.robust\.PopulationObjective"):
        old = robust.ChannelPopulationObjective
    assert old is PopulationObjective
    one = PopulationObjective(parse_study(STUDY), tune=TUNE, bounds=BOUNDS)
    assert one.names == tuple(TUNE)
