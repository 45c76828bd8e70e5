"""The optimiser on the paper's ``(g, tau)`` end to end: its harmonic and random cases."""

import json
import math

import numpy as np
import pytest

from tdsuspension import ParameterError
from tdsuspension.paper.vehicle import VehicleModel
from tdsuspension._json import dumps
from tdsuspension.optimize import METHODS, delayed_resonator, make_evaluator, optimize
from tdsuspension.optimize.evaluation import paper_objective
from tdsuspension.scenarios import PAPER_HARMONIC_OPTIMUM, get_scenario

#: The paper's model (Table 1) and its objective of Eq. (15)-(19).
MODEL = VehicleModel()
OBJECTIVE = paper_objective(MODEL)


def optimize_feedback(scenario, *, evaluator="time", **options):
    """:func:`optimize` on the ``(g, tau)`` of the paper's model, its objective, its reported
    optimum evaluated beside (``paper``)."""
    return optimize(MODEL, road=scenario, evaluator=evaluator, objective=OBJECTIVE,
                    reference=scenario.paper_optimum, reference_label="paper", **options)


def evaluate_feedback(scenario, g, tau, *, evaluator="time"):
    """J and its terms at one ``(g, tau)`` of the paper's model on its objective."""
    return make_evaluator(MODEL, scenario, evaluator=evaluator, objective=OBJECTIVE).evaluate([g], [tau])

HARMONIC = get_scenario("paper-harmonic")
RANDOM = get_scenario("paper-random")
#: Every delayed resonator in the default box (tau <= 2 s).
RESONATORS = delayed_resonator(VehicleModel(), 6.6, tau_max=2.0)


def _nearest_resonator(g, tau):
    k = int(np.argmin(np.abs(RESONATORS.tau - tau) + np.abs(RESONATORS.g - g) / RESONATORS.gain))
    return k, RESONATORS.g[k], RESONATORS.tau[k]


def test_harmonic_spectral_reaches_the_papers_objective_from_every_seed():
    """The paper's settings (40 x 100, adaptive w) find a delayed resonator each time; in
    the steady state all resonators tie with the paper's optimum, so J matches it to the
    precision of the swarm (the objective is a cone at the resonator)."""
    found = set()
    j_paper = evaluate_feedback(HARMONIC, *PAPER_HARMONIC_OPTIMUM, evaluator="spectral").objective[0]
    for seed in range(5):
        res = optimize_feedback(HARMONIC, evaluator="spectral", seed=seed)
        k, g, tau = _nearest_resonator(res.g, res.tau)
        assert res.g == pytest.approx(g, rel=1e-9) and res.tau == pytest.approx(tau, abs=1e-9)
        # the swarm alone reaches the cone's tip to ~1e-5; the polish to rounding
        assert res.search.cost <= j_paper * (1 + 1e-4)
        assert res.feasible and res.objective <= j_paper * (1 + 1e-10)
        assert res.objective <= res.search.cost
        assert res.paper.objective[0] == pytest.approx(j_paper, rel=1e-14)
        found.add(k)
    assert len(found) >= 2          # the optimum is not unique: tau + 2 pi k / omega, +-g


@pytest.mark.slow
def test_harmonic_time_domain_is_no_worse_than_the_exact_resonator_of_its_basin():
    """The paper's method. In a finite window the equivalent resonators differ by the
    transient still alive, and the windowed minimum sits slightly off the exact
    resonator: the optimiser must do at least as well as the exact resonator it
    converged to (the paper's optimum is the k = 1, g > 0 one)."""
    res = optimize_feedback(HARMONIC, evaluator="time", seed=0, polish=False)
    assert res.search.evaluations == 4000 and res.feasible and res.polish is None
    _, g, tau = _nearest_resonator(res.g, res.tau)
    assert res.g == pytest.approx(g, rel=1e-3) and res.tau == pytest.approx(tau, abs=1e-4)
    exact = evaluate_feedback(HARMONIC, g, tau, evaluator="time").objective[0]
    assert res.objective <= exact
    assert res.objective == pytest.approx(res.search.cost, rel=0, abs=0)   # re-evaluation agrees


@pytest.mark.slow
def test_harmonic_time_domain_with_polish_is_no_worse_than_the_papers_optimum():
    """The issue's check, with the paper's settings (40 x 100, adaptive w, time domain)
    followed by the local polish: J no worse than at the paper's reported optimum. Seed 0
    is one where the swarm alone settles in the tau = 1.82 s resonator (J 8e-4 higher):
    the polish refines the best point of each basin the swarm visited."""
    j_paper = evaluate_feedback(HARMONIC, *PAPER_HARMONIC_OPTIMUM, evaluator="time").objective[0]
    res = optimize_feedback(HARMONIC, evaluator="time", seed=0)
    assert res.search.cost > j_paper            # the swarm alone does not get there ...
    assert res.feasible and res.objective <= j_paper   # ... the polish does
    assert res.polish.improved and res.polish.evaluations <= 4 * 150
    assert res.to_dict()["evaluations"] == 4000 + res.polish.evaluations


def test_random_spectral_optimum_is_the_best_point_of_a_grid_and_a_local_minimum():
    from scipy.optimize import minimize

    bounds = (0.05, 2.0)
    res = optimize_feedback(RANDOM, evaluator="spectral", seed=0, tau_bounds=bounds)
    ev = make_evaluator(MODEL, RANDOM, evaluator="spectral", objective=OBJECTIVE)
    g, tau = np.meshgrid(np.linspace(-2e5, 2e5, 201), np.linspace(*bounds, 79), indexing="ij")
    grid = ev(np.column_stack([g.ravel(), tau.ravel()]))
    assert np.isfinite(grid).any() and res.objective <= grid.min()
    local = minimize(lambda x: float(ev(x[None, :])[0]), [res.g, res.tau], method="Nelder-Mead",
                     options={"initial_simplex": [[res.g, res.tau], [res.g + 50, res.tau],
                                                  [res.g, res.tau + 2e-3]],
                              "xatol": 1e-9, "fatol": 1e-14})
    assert local.fun >= res.objective * (1 - 1e-9)
    assert res.feasible and res.objective < 1.0           # better than passive


def test_same_seed_gives_bit_identical_results():
    short = get_scenario("paper-random")
    runs = [optimize_feedback(short, evaluator=ev, seed=s, particles=8, iterations=6, duration=3.0,
                              settle=1.0) if ev == "time" else
            optimize_feedback(short, evaluator=ev, seed=s, particles=8, iterations=6)
            for ev in ("time", "spectral") for s in (5, 5, 6)]
    for a, b, c in (runs[:3], runs[3:]):
        for name in ("history_best", "history_mean", "history_x", "x"):
            assert getattr(a.search, name).tobytes() == getattr(b.search, name).tobytes()
        assert a.evaluation.objective.tobytes() == b.evaluation.objective.tobytes()
        assert a.search.history_x.tobytes() != c.search.history_x.tobytes()
        assert a.search.seed == 5


def test_result_dictionary_has_the_documented_keys():
    res = optimize_feedback(HARMONIC, evaluator="spectral", seed=3, particles=10, iterations=7)
    d = json.loads(dumps(res))
    assert {"g", "tau", "objective", "terms", "feasible", "history", "evaluations", "seconds",
            "seed"} <= set(d)
    assert d["search_evaluations"] == 70 and d["seed"] == 3 and len(d["history"]["best"]) == 7
    assert d["evaluations"] == 70 + d["polish"]["evaluations"]
    assert d["polish"]["cost"] <= min(d["history"]["best"])
    assert set(d["history"]) >= {"best", "mean", "g", "tau"}
    assert d["bounds"] == {"g": [-2e5, 2e5], "tau": [0.0, 2.0]}
    assert math.isclose(sum(d["terms"].values()), d["objective"], rel_tol=1e-12)
    assert d["paper"]["g"] == PAPER_HARMONIC_OPTIMUM[0] and d["paper"]["feasible"] is True


@pytest.mark.parametrize("method", sorted(METHODS))
def test_every_method_on_the_same_budget(method):
    res = optimize_feedback(HARMONIC, evaluator="spectral", method=method, seed=1)
    assert res.search.evaluations == 4000 and res.method == method and res.feasible
    _, g, tau = _nearest_resonator(res.g, res.tau)
    assert res.g == pytest.approx(g, rel=1e-4) and res.tau == pytest.approx(tau, abs=1e-4)


@pytest.mark.parametrize("kwargs, pattern", [
    (dict(tau_bounds=(-1.0, 2.0)), r"tau_bounds = \[-1.0, 2.0\] is not allowed"),
    (dict(g_bounds=(1.0, 1.0)), r"g_bounds = \[1.0, 1.0\] is not allowed"),
    (dict(method="annealing"), "method = 'annealing'"),
    (dict(evaluator="spectral", dt=1e-3), "option of the spectral evaluator"),
])
def test_bad_options(kwargs, pattern):
    with pytest.raises(ParameterError, match=pattern):
        optimize_feedback(HARMONIC, **kwargs)
