"""The objective of Eq. (15) with the constraints of Eq. (19): both evaluators."""

import json
import math

import numpy as np
import pytest

from tdsuspension import ParameterError
from tdsuspension.paper.vehicle import VehicleModel
from tdsuspension.frequency import harmonic_steady_state, transfer_function
from tdsuspension._json import dumps
from tdsuspension.metrics import RIDE_QUANTITIES, check_constraints, ride_metrics
from tdsuspension.paper.vehicle import DelayedFeedback
from tdsuspension.optimize import (CONSTRAINTS, WEIGHTS, SpectralEvaluator, TimeDomainEvaluator,
                                   delayed_resonator, make_evaluator)
from tdsuspension.road import BumpRoad, HarmonicRoad, MultisineRoad, RandomRoad, Sinusoids
from tdsuspension.scenarios import PAPER_HARMONIC_OPTIMUM, get_scenario
from tdsuspension.simulation import Simulator, simulate

HARMONIC = get_scenario("paper-harmonic")
RANDOM = get_scenario("paper-random")


@pytest.fixture(scope="module")
def harmonic_time():
    return make_evaluator(HARMONIC, evaluator="time")


@pytest.fixture(scope="module")
def harmonic_spectral():
    return make_evaluator(HARMONIC, evaluator="spectral")


# ---------------------------------------------------------------------------------------
# the vectorised transfer function (Sherman-Morrison) against a direct solve per particle
# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("sensor, actuator", [("wheel_displacement", "body_wheel"),
                                              ("body_velocity", "body_wheel"),
                                              ("suspension_deflection", "seat_body")])
def test_swarm_responses_match_transfer_function(rng, sensor, actuator):
    model = VehicleModel(feedback=DelayedFeedback(sensor=sensor, actuator=actuator))
    ev = SpectralEvaluator(road=RandomRoad.paper(seed=4, n_intervals=40), model=model)
    g = rng.uniform(-5e4, 5e4, 5)
    tau = rng.uniform(0.0, 2.0, 5)
    h = ev.responses(g, tau)
    for p in range(g.size):
        direct = transfer_function(model.with_feedback(g=g[p], tau=tau[p]), ev.lines.omega,
                                   outputs=RIDE_QUANTITIES)
        for name in RIDE_QUANTITIES:
            np.testing.assert_allclose(h[name][p], direct[name], rtol=1e-10,
                                       atol=1e-12 * np.abs(direct[name]).max())


def test_stationary_statistics_of_one_line_are_the_harmonic_steady_state(harmonic_spectral):
    g, tau = 25000.0, 0.4
    e = harmonic_spectral.evaluate(g, tau)
    ss = harmonic_steady_state(VehicleModel().with_feedback(g=g, tau=tau), 6.6, 0.05)
    for name in RIDE_QUANTITIES:
        assert e.rms[name][0] == pytest.approx(ss.amplitudes[name] / math.sqrt(2), rel=1e-12)
    # one line: the peak bound is the exact amplitude
    assert e.max_suspension_deflection[0] == pytest.approx(ss.amplitudes["suspension_deflection"], rel=1e-12)
    assert e.max_tire_dynamic_load[0] == pytest.approx(ss.amplitudes["tire_dynamic_load"], rel=1e-12)
    passive = harmonic_steady_state(VehicleModel(), 6.6, 0.05)
    assert harmonic_spectral.passive_rms["tire_dynamic_load"] == pytest.approx(
        passive.amplitudes["tire_dynamic_load"] / math.sqrt(2), rel=1e-12)


def test_stationary_values_are_the_long_window_limit_and_the_peak_an_upper_bound():
    # incommensurate lines: the long-window RMS tends to sum a^2|H|^2/2 and the sampled
    # maximum to the bound sum a|H| from below
    road = MultisineRoad(Sinusoids(omega=[5.0, 5.0 * math.sqrt(2), 11.0 * math.pi / 3],
                                   amplitude=[0.02, 0.01, 0.005], phase=[0.1, 1.0, 2.0]))
    g, tau = [12000.0, -30000.0], [0.3, 1.2]
    stationary = SpectralEvaluator(road=road).evaluate(g, tau)
    gaps = []
    for until in (200.0, 2000.0):
        sampled = SpectralEvaluator(road=road, window=(0.0, until, 0.005)).evaluate(g, tau)
        gaps.append(max(np.abs(sampled.rms[k] / stationary.rms[k] - 1).max() for k in RIDE_QUANTITIES))
        for peak in ("max_suspension_deflection", "max_tire_dynamic_load"):
            ratio = getattr(sampled, peak) / getattr(stationary, peak)
            assert np.all(ratio <= 1 + 1e-12) and np.all(ratio > 0.99)
    assert gaps[1] < 2e-4 and gaps[1] < gaps[0] / 3


# ---------------------------------------------------------------------------------------
# time domain against the exact steady state
# ---------------------------------------------------------------------------------------
# closed loops whose slowest mode decays at >= 1.45 1/s (rightmost roots), so that the
# start-up transient is below 1e-18 of its size after 30 s
SWARM_G = np.array([PAPER_HARMONIC_OPTIMUM[0], -11815.0, 13000.0, -50000.0, 50000.0])
SWARM_TAU = np.array([PAPER_HARMONIC_OPTIMUM[1], 0.287, 0.01, 0.1, 0.05])


def _max_relative_gaps(a, b):
    rms = max(np.abs(a.rms[k] - b.rms[k]).max() / b.passive_rms[k] for k in RIDE_QUANTITIES)
    j = np.abs(a.objective / b.objective - 1).max()
    peaks = max(np.abs(a.max_suspension_deflection / b.max_suspension_deflection - 1).max(),
                np.abs(a.max_tire_dynamic_load / b.max_tire_dynamic_load - 1).max())
    return rms, j, peaks


@pytest.mark.slow
@pytest.mark.parametrize("road", [HarmonicRoad(), RandomRoad.paper(seed=5, n_intervals=25)],
                         ids=["harmonic", "random-25-lines"])
def test_time_domain_agrees_with_the_steady_state_once_transients_are_gone(road):
    """Same samples, window after 30 s: the only difference left is the simulator's
    O(h^2) discretisation error, which falls ~4x when the step is halved."""
    gaps = []
    for dt in (1e-3, 5e-4):
        td = TimeDomainEvaluator(road=road, duration=40.0, settle=30.0, dt=dt)
        sp = SpectralEvaluator(road=road, window=(30.0, 40.0, dt))
        a, b = td.evaluate(SWARM_G, SWARM_TAU), sp.evaluate(SWARM_G, SWARM_TAU)
        assert a.feasible.tolist() == b.feasible.tolist()
        gaps.append(_max_relative_gaps(a, b))
        for k in RIDE_QUANTITIES:
            assert td.passive_rms[k] == pytest.approx(sp.passive_rms[k], rel=2e-4)
    rms, j, peaks = gaps[0]
    assert rms < 5e-4 and j < 1e-4 and peaks < 1e-3
    assert gaps[1][0] < gaps[0][0] / 2.5 and gaps[1][1] < gaps[0][1] / 2.5


def test_default_window_keeps_a_small_transient(harmonic_time):
    """With the scenario's window (after 10 s) the time-domain J at the paper's point
    differs from the sampled steady state by the transient still alive (small)."""
    sampled = make_evaluator(HARMONIC, evaluator="spectral", sampled=True)
    a = harmonic_time.evaluate(*PAPER_HARMONIC_OPTIMUM)
    b = sampled.evaluate(*PAPER_HARMONIC_OPTIMUM)
    assert a.objective[0] == pytest.approx(b.objective[0], rel=1e-4)
    assert b.window == {"kind": "sampled", "settle": 10.0, "until": 20.0, "dt": 1e-3}
    assert a.window["kind"] == "time" and a.window["settle"] == 10.0


# ---------------------------------------------------------------------------------------
# the harmonic case: the delayed resonator
# ---------------------------------------------------------------------------------------
def test_delayed_resonator_cancels_the_body_and_all_solutions_tie(harmonic_spectral):
    p = VehicleModel().parameters
    res = delayed_resonator(VehicleModel(), 6.6, tau_max=2.0)
    assert len(res.g) == 4 and res.gain == pytest.approx(math.hypot(p.k2, p.c2 * 6.6), rel=1e-15)
    # every solution satisfies g e^{-i w tau} = k2 + i c2 w
    np.testing.assert_allclose(res.g * np.exp(-1j * 6.6 * res.tau), p.k2 + 1j * p.c2 * 6.6, rtol=1e-13)
    np.testing.assert_allclose(np.diff(res.tau), math.pi / 6.6, rtol=1e-12)
    e = harmonic_spectral.evaluate(res.g, res.tau)
    passive = harmonic_spectral.passive_rms
    assert np.all(e.constraints["stable"]) and np.all(e.feasible)
    for name in ("passenger_acceleration", "body_acceleration"):
        assert np.all(e.rms[name] < 1e-12 * passive[name])
    # closed form: the wheel alone, m_u x_u'' + k3 x_u = k3 x_r
    wheel = 0.05 * p.k3 / (p.k3 - p.m_u * 6.6**2)
    deflection, load = wheel, p.k3 * abs(wheel - 0.05)
    np.testing.assert_allclose(e.max_suspension_deflection, deflection, rtol=1e-10)
    np.testing.assert_allclose(e.max_tire_dynamic_load, load, rtol=1e-9)
    j_star = (WEIGHTS[2] * deflection / math.sqrt(2) / passive["suspension_deflection"]
              + WEIGHTS[3] * load / math.sqrt(2) / passive["tire_dynamic_load"])
    np.testing.assert_allclose(e.objective, j_star, rtol=1e-9)


def test_the_papers_harmonic_optimum_is_the_first_positive_resonator(harmonic_time, harmonic_spectral):
    res = delayed_resonator(VehicleModel(), 6.6, tau_max=1.0)
    k = int(np.flatnonzero(res.g > 0)[0])
    assert res.g[k] == pytest.approx(PAPER_HARMONIC_OPTIMUM[0], rel=1e-12)
    assert res.tau[k] == pytest.approx(PAPER_HARMONIC_OPTIMUM[1], rel=1e-12)
    # in the time domain, after the settle time, the body is (almost) at rest
    e = harmonic_time.evaluate(*PAPER_HARMONIC_OPTIMUM)
    assert e.rms["body_acceleration"][0] < 1e-4 * harmonic_time.passive_rms["body_acceleration"]
    assert e.feasible[0]
    # the 10 s window holds 10.5 periods: its J differs from the stationary one by ~4e-4
    assert e.objective[0] == pytest.approx(harmonic_spectral.evaluate(res.g[k], res.tau[k]).objective[0],
                                           rel=1e-3)


def test_resonator_for_a_velocity_sensor_and_invalid_channels():
    model = VehicleModel(feedback=DelayedFeedback(sensor="wheel_velocity"))
    res = delayed_resonator(model, 6.6, tau_max=2.0)
    h = SpectralEvaluator(road=HarmonicRoad(), model=model).responses(res.g, res.tau)
    assert np.all(np.abs(h["body_acceleration"]) < 1e-9)
    with pytest.raises(ParameterError, match="actuator = 'seat_body'"):
        delayed_resonator(VehicleModel(feedback=DelayedFeedback(actuator="seat_body")), 6.6, tau_max=1)
    with pytest.raises(ParameterError, match="sensor = 'body_displacement'"):
        delayed_resonator(VehicleModel(feedback=DelayedFeedback(sensor="body_displacement")), 6.6,
                          tau_max=1)


# ---------------------------------------------------------------------------------------
# constraints and feasibility
# ---------------------------------------------------------------------------------------
def test_unstable_and_nonpositive_delays_are_never_simulated(monkeypatch):
    import tdsuspension.simulation

    seen = []
    original = tdsuspension.simulation.simulate

    def spy(plant, road, *, gains=None, delays=None, **options):
        seen.append((np.array(gains, dtype=float)[:, 0], np.array(delays, dtype=float)[:, 0]))
        return original(plant, road, gains=gains, delays=delays, **options)

    monkeypatch.setattr(tdsuspension.simulation, "simulate", spy)
    ev = TimeDomainEvaluator(road=HarmonicRoad(), duration=4.0, settle=2.0)
    g = np.array([3e5, 10000.0, 10000.0, -3e5, 20000.0])
    tau = np.array([0.5, 0.0, -0.1, 0.5, 0.3])
    e = ev.evaluate(g, tau)
    assert e.constraints["stable"].tolist() == [False, True, False, False, True]
    assert e.constraints["tau_positive"].tolist() == [True, False, False, True, True]
    assert len(seen) == 2                       # the swarm and the passive reference
    simulated = sorted((float(np.ravel(a)[0]), float(np.ravel(b)[0])) for a, b in seen)
    assert simulated == [(0.0, 0.0), (20000.0, 0.3)] and all(np.size(a) == 1 for a, _ in seen)
    assert np.all(np.isinf(e.objective[:4])) and np.isfinite(e.objective[4])
    assert np.all(np.isinf(e.rms["body_acceleration"][:4]))
    assert e.violated[:4] == [["stable"], ["tau_positive"], ["tau_positive", "stable"], ["stable"]]
    assert e.feasible.tolist() == [False, False, False, False, bool(e.feasible[4])]


def test_constraints_follow_an_independent_simulation():
    road = RandomRoad.paper(seed=3, n_intervals=60)
    g = np.array([-11815.0, 60000.0, -90000.0])
    tau = np.array([0.287, 1.5, 0.9])
    ev = TimeDomainEvaluator(road=road, duration=6.0, settle=1.0, z_max=0.006,
                             weights=(0.4, 0.1, 0.25, 0.25))
    e = ev.evaluate(g, tau)
    model = VehicleModel()
    sims = simulate(model, road, duration=6.0, g=g, tau=tau)
    passive = ride_metrics(simulate(model, road, duration=6.0), settle=1.0).rms
    metrics = ride_metrics(sims, settle=1.0)
    check = check_constraints(sims, z_max=0.006, settle=1.0)
    j = sum(w * metrics.rms[k] / passive[k][0] for w, k in zip((0.4, 0.1, 0.25, 0.25), RIDE_QUANTITIES))
    np.testing.assert_allclose(e.objective, j, rtol=1e-12)
    np.testing.assert_array_equal(e.constraints["suspension_travel"], check.suspension_travel_ok)
    np.testing.assert_array_equal(e.constraints["tire_load"], check.tire_load_ok)
    for name in ("passenger_acceleration", "body_acceleration"):
        np.testing.assert_array_equal(e.constraints[f"{name}_below_passive"],
                                      metrics.rms[name] < passive[name][0])
    assert not e.constraints["suspension_travel"].all()    # the small z_max bites
    expected = np.logical_and.reduce([e.constraints[c] for c in CONSTRAINTS])
    np.testing.assert_array_equal(e.feasible, expected)
    np.testing.assert_array_equal(e.cost, np.where(expected, e.objective, np.inf))
    assert e.static_load == pytest.approx((70 + 345 + 40.5) * 9.81)


def test_terms_sum_to_the_objective_and_json(harmonic_spectral):
    e = harmonic_spectral.evaluate([18815.15, 3e5, 5000.0], [0.868, 0.5, 1.0])
    total = sum(e.terms.values())
    np.testing.assert_allclose(total[np.isfinite(total)], e.objective[np.isfinite(e.objective)], rtol=1e-14)
    d = e.particle(0).to_dict()
    assert {"g", "tau", "objective", "feasible", "terms", "ratios", "rms", "passive_rms",
            "constraints", "violated", "window", "evaluator"} <= set(d)
    assert set(d["constraints"]) == set(CONSTRAINTS) and set(d["terms"]) == set(RIDE_QUANTITIES)
    again = json.loads(dumps(e.to_dict()))          # whole swarm; inf becomes null
    assert again["objective"][1] is None and again["feasible"] == e.feasible.tolist()
    assert e.particle(-1).g.tolist() == [5000.0]


def test_pyswarms_contract(harmonic_spectral):
    x = np.array([[18815.15, 0.868], [3e5, 0.5], [5000.0, 1.0]])
    np.testing.assert_array_equal(harmonic_spectral(x), harmonic_spectral.evaluate(x[:, 0], x[:, 1]).cost)
    with pytest.raises(ParameterError, match=r"swarm has shape \(3, 3\)"):
        harmonic_spectral(np.ones((3, 3)))


@pytest.mark.parametrize("build, pattern", [
    (lambda: SpectralEvaluator(road=BumpRoad()), "road = 'bump' is not allowed"),
    (lambda: SpectralEvaluator(road=HarmonicRoad(), weights=(1, 2)), "weights = "),
    (lambda: SpectralEvaluator(road=HarmonicRoad(), weights=(0, 0, 0, 0)), "not all zero"),
    (lambda: SpectralEvaluator(road=HarmonicRoad(), window=(5.0, 4.0, 1e-3)), "window until"),
    (lambda: TimeDomainEvaluator(road=HarmonicRoad(), duration=5.0, settle=5.0), "settle = 5.0"),
    (lambda: TimeDomainEvaluator(road=HarmonicRoad(), duration=5.0, settle=1.0, z_max=0), "z_max = 0"),
    (lambda: make_evaluator(HARMONIC, evaluator="fast"), "evaluator = 'fast'"),
    (lambda: make_evaluator(HARMONIC, evaluator="spectral", dt=1e-3), "option of the spectral"),
])
def test_bad_evaluators(build, pattern):
    with pytest.raises(ParameterError, match=pattern):
        build()


def test_swarm_shape_errors(harmonic_spectral):
    with pytest.raises(ParameterError, match="g has 2 and tau 3 values"):
        harmonic_spectral.evaluate([1.0, 2.0], [0.1, 0.2, 0.3])
    with pytest.raises(ParameterError, match="tau contains nan"):
        harmonic_spectral.evaluate([1.0], [np.nan])


def test_lines_of_one_frequency_add_as_phasors():
    # two equal lines in antiphase cancel; one line split in two equal halves is one line
    cancel = MultisineRoad(Sinusoids(omega=[6.6, 6.6, 9.0], amplitude=[0.02, 0.02, 0.01],
                                     phase=[0.3, 0.3 + math.pi, 0.0]))
    alone = MultisineRoad(Sinusoids(omega=[9.0], amplitude=[0.01], phase=[0.0]))
    split = MultisineRoad(Sinusoids(omega=[9.0, 9.0], amplitude=[0.005, 0.005], phase=[0.0, 0.0]))
    g, tau = [15000.0, -40000.0], [0.2, 0.9]
    a, b, c = (SpectralEvaluator(road=r).evaluate(g, tau) for r in (cancel, alone, split))
    sampled = SpectralEvaluator(road=cancel, window=(0.0, 300.0, 0.01)).evaluate(g, tau)
    for k in RIDE_QUANTITIES:
        np.testing.assert_allclose(a.rms[k], b.rms[k], rtol=1e-12)
        np.testing.assert_allclose(c.rms[k], b.rms[k], rtol=1e-12)
        np.testing.assert_allclose(sampled.rms[k], b.rms[k], rtol=5e-3)
    assert np.all(a.max_tire_dynamic_load >= sampled.max_tire_dynamic_load)   # still a bound


def test_docstring_examples():
    import doctest

    import tdsuspension.optimize.baselines
    import tdsuspension.optimize.engine
    import tdsuspension.optimize.evaluation
    import tdsuspension.optimize.pso
    import tdsuspension.optimize.resonator

    for module in (tdsuspension.optimize.evaluation, tdsuspension.optimize.resonator,
                   tdsuspension.optimize.pso, tdsuspension.optimize.baselines,
                   tdsuspension.optimize.engine):
        result = doctest.testmod(module)
        assert result.attempted > 0 and result.failed == 0, module.__name__


def test_tuning_and_the_spectral_evaluator_share_one_objective():
    """The controller tuning (closed-loop transfer function of controllers.py) and the
    optimiser's spectral evaluator (Sherman-Morrison line responses) evaluate Eq. (15) and
    the ride constraints of Eq. (19) with the same definition: same J, same verdicts (the
    tuning takes the road's lines)."""
    from tdsuspension.controllers import DelayedFeedbackController
    from tdsuspension.tuning import steady_state_objective

    for scenario in ("paper-harmonic", "paper-random"):
        sc = get_scenario(scenario)
        g, tau = sc.paper_optimum
        tuned = steady_state_objective(DelayedFeedbackController(g=g, tau=tau), None, sc.road)
        spectral = SpectralEvaluator(road=sc.road, spectrum="lines").evaluate(g, tau)
        assert tuned.value == pytest.approx(float(spectral.objective[0]), rel=1e-9), scenario
        for name in CONSTRAINTS[2:]:
            assert tuned.constraints[name] == bool(spectral.constraints[name][0]), (scenario, name)


def test_time_evaluator_simulates_through_the_controller_interface():
    """The swarm is simulated with the delayed-feedback controller's force law (the same
    path as `simulate` and `compare`): with a 300 N actuator limit the evaluator's RMS
    equal a saturated DelayedFeedbackController run, and differ from the ideal actuator."""
    from tdsuspension.controllers import DelayedFeedbackController

    sc = get_scenario("paper-harmonic")
    g, tau = PAPER_HARMONIC_OPTIMUM
    limited = TimeDomainEvaluator.from_scenario(sc, force_limit=300.0).evaluate([g, 0.5 * g], [tau, tau])
    ideal = TimeDomainEvaluator.from_scenario(sc).evaluate([g], [tau])
    for i, gi in enumerate((g, 0.5 * g)):
        run = DelayedFeedbackController(g=gi, tau=tau, force_limit=300.0).simulate(
            VehicleModel(), sc.road, duration=sc.duration, dt=sc.dt, outputs=RIDE_QUANTITIES)
        rms = ride_metrics(run, settle=sc.settle).rms
        for name in RIDE_QUANTITIES:
            assert limited.rms[name][i] == pytest.approx(rms[name][0], rel=1e-12), name
        assert np.max(np.abs(run.actuator_force[0])) <= 300.0 + 1e-9
    assert limited.objective[0] > 1.5 * ideal.objective[0]
    with pytest.raises(ParameterError, match=r"^force_limit = -1.0 is not allowed"):
        TimeDomainEvaluator.from_scenario(sc, force_limit=-1.0)


# ---------------------------------------------------------------------------------------
# any vehicle: the plant's objective on its one delayed channel
# ---------------------------------------------------------------------------------------
def test_the_plant_evaluator_on_the_paper_preset_gives_the_paper_evaluator():
    # independent pieces: the paper's fast exact stability engine and constraints from
    # VehicleParameters against the plant's one-delay analysis and static equilibrium
    from tdsuspension.models import load_model
    from tdsuspension.optimize import Evaluator

    sc = get_scenario("paper-harmonic")
    g = np.array([18815.1534673518, 3000.0, -2.0e4, 3.0e5])
    tau = np.array([0.868044394480619, 0.1, 0.3, 0.01])
    paper = make_evaluator(sc, evaluator="spectral").evaluate(g, tau)
    plant = make_evaluator(sc, evaluator="spectral", model=load_model("seat-quarter-car")).evaluate(g, tau)
    assert isinstance(make_evaluator(sc, evaluator="spectral", model=load_model("quarter-car")), Evaluator)
    np.testing.assert_array_equal(plant.constraints["stable"], paper.constraints["stable"])
    np.testing.assert_array_equal(plant.feasible, paper.feasible)
    finite = np.isfinite(paper.objective)
    np.testing.assert_allclose(plant.objective[finite], paper.objective[finite], rtol=1e-12)
    assert np.array_equal(np.isfinite(plant.objective), finite)
    assert plant.constraints["tire_dynamic_load_no_lift_off"].tolist() == paper.constraints["tire_load"].tolist()


def test_the_plant_objective_names_its_outputs_and_flags_lift_off():
    from tdsuspension.metrics import RideObjective
    from tdsuspension.models import load_model

    plant = load_model("half-car")
    objective = RideObjective.for_plant(plant)
    loads = plant.static_equilibrium().contact_loads
    by_name = {c.name: c for c in objective.constraints}
    assert by_name["front_tire_dynamic_load_no_lift_off"].limit == loads["front_wheel"]
    assert by_name["rear_suspension_deflection_travel"].limit == 0.1
    assert {"body_acceleration_below_passive", "body_pitch_acceleration_below_passive"} <= set(by_name)
    # a dynamic load above the static one lifts the wheel off
    peaks = {k: 0.0 for k in objective.outputs}
    peaks["front_tire_dynamic_load"] = loads["front_wheel"] * 1.001
    rms = {k: 1.0 for k in objective.outputs}
    checked = objective.check(rms, {k: 2.0 for k in objective.outputs}, peaks)
    assert checked["front_tire_dynamic_load_no_lift_off"] is False
    assert checked["rear_tire_dynamic_load_no_lift_off"] is True


def test_the_plant_evaluator_refuses_several_channels():
    from tdsuspension.models import load_model

    for evaluator in ("spectral", "time"):
        with pytest.raises(ParameterError, match="2 delayed channels is not allowed here"):
            make_evaluator(get_scenario("paper-random"), evaluator=evaluator, model=load_model("half-car"))


def test_plant_time_and_spectral_evaluators_agree_on_the_harmonic_road():
    # the batched generic simulation's window after the transient against the exact
    # steady state (one line: RMS and peak both exact in the spectral evaluator)
    from tdsuspension.models import load_model

    plant = load_model("quarter-car")
    sc = get_scenario("paper-harmonic")
    g, tau = np.array([2000.0, -3000.0]), np.array([0.05, 0.3])
    spectral = make_evaluator(sc, evaluator="spectral", model=plant).evaluate(g, tau)
    timed = make_evaluator(sc, evaluator="time", model=plant, duration=30.0, settle=20.0).evaluate(g, tau)
    assert timed.evaluator == "time" and timed.to_dict(0)["window"]["kind"] == "time"
    np.testing.assert_array_equal(timed.constraints["stable"], spectral.constraints["stable"])
    for name in spectral.rms:
        np.testing.assert_allclose(timed.rms[name], spectral.rms[name], rtol=2e-3)
        np.testing.assert_allclose(timed.peaks[name], spectral.peaks[name], rtol=5e-3)
    np.testing.assert_allclose(timed.comfort["a_w"], spectral.comfort["a_w"], rtol=5e-3)


def test_the_resonator_is_derived_on_any_plant_of_the_seat_quarter_car_structure():
    """A renamed copy of the preset is recognised by its structure (the same solutions as on
    the paper's VehicleModel); another vehicle is refused in one line naming it."""
    import dataclasses

    from tdsuspension.models import load_model

    renamed = dataclasses.replace(load_model("seat-quarter-car"), name="my-car")
    on_plant = delayed_resonator(renamed, 6.6, tau_max=2.0)
    on_model = delayed_resonator(VehicleModel(), 6.6, tau_max=2.0)
    np.testing.assert_array_equal(on_plant.g, on_model.g)
    np.testing.assert_array_equal(on_plant.tau, on_model.tau)
    assert on_plant.wheel_amplitude_per_road == on_model.wheel_amplitude_per_road
    with pytest.raises(ParameterError, match="model 'half-car' is not allowed here") as info:
        delayed_resonator(load_model("half-car"), 6.6, tau_max=1.0)
    assert "\n" not in str(info.value)
