import numpy as np
import pytest

from tdsuspension import ParameterError
from tdsuspension.optimize import (AdaptiveInertia, ConstantInertia, LinearDecreasingInertia,
                                   particle_swarm)


def sphere(x):
    return np.sum((x - 1.5) ** 2, axis=1)


def rosenbrock(x):
    return np.sum(100.0 * (x[:, 1:] - x[:, :-1] ** 2) ** 2 + (1 - x[:, :-1]) ** 2, axis=1)


def rastrigin(x):
    return 10 * x.shape[1] + np.sum(x**2 - 10 * np.cos(2 * np.pi * x), axis=1)


INERTIAS = [AdaptiveInertia(), ConstantInertia(), LinearDecreasingInertia()]


@pytest.mark.parametrize("inertia", INERTIAS, ids=lambda i: i.to_dict()["kind"])
class TestKnownMinima:
    """One suite every inertia strategy must pass (known minima of test functions)."""

    def test_sphere(self, inertia):
        res = particle_swarm(sphere, [[-10, 10]] * 3, inertia=inertia, seed=3)
        np.testing.assert_allclose(res.x, 1.5, atol=1e-3)
        assert res.cost < 1e-6 and res.success

    def test_rosenbrock(self, inertia):
        res = particle_swarm(rosenbrock, [[-2, 2], [-1, 3]], inertia=inertia, iterations=300,
                             seed=5)
        np.testing.assert_allclose(res.x, [1.0, 1.0], atol=0.05)

    def test_rastrigin_2d_global_minimum(self, inertia):
        res = particle_swarm(rastrigin, [[-5.12, 5.12]] * 2, inertia=inertia, iterations=200,
                             particles=60, seed=11)
        assert res.cost < 1e-3

    def test_history_is_monotone_and_bounds_hold(self, inertia):
        seen = []

        def objective(x):
            seen.append(x.copy())
            return sphere(x)

        res = particle_swarm(objective, [[0, 1], [2, 3]], inertia=inertia, seed=0, iterations=30)
        assert np.all(np.diff(res.history_best) <= 0)
        allx = np.concatenate(seen)
        assert np.all(allx[:, 0] >= 0) and np.all(allx[:, 0] <= 1)
        assert np.all(allx[:, 1] >= 2) and np.all(allx[:, 1] <= 3)
        assert res.evaluations == 40 * 30 == sum(len(s) for s in seen)
        np.testing.assert_allclose(res.x, [1.0, 2.0], atol=1e-6)  # the constrained minimum


def test_adaptive_weight_by_hand():
    inertia = AdaptiveInertia(w_min=0.6, w_max=0.9)
    costs = np.array([1.0, 2.0, 3.0, 10.0, np.inf])
    f_min, f_avg = 1.0, 4.0  # over the finite costs
    expected = [0.6, 0.6 + 0.3 * (2 - f_min) / (f_avg - f_min), 0.6 + 0.3 * (3 - f_min) / (f_avg - f_min),
                0.9, 0.9]
    np.testing.assert_allclose(inertia.weights(costs, 0, 10), expected)
    assert np.all(inertia.weights(costs, 0, 10) <= 0.9)
    # guard: all costs equal
    np.testing.assert_allclose(inertia.weights(np.full(4, 2.0), 0, 10), 0.6)
    np.testing.assert_allclose(inertia.weights(np.full(3, np.inf), 0, 10), 0.9)


def test_same_seed_bit_identical_different_seed_differs():
    a = particle_swarm(rosenbrock, [[-2, 2], [-1, 3]], seed=42, iterations=20)
    b = particle_swarm(rosenbrock, [[-2, 2], [-1, 3]], seed=42, iterations=20)
    c = particle_swarm(rosenbrock, [[-2, 2], [-1, 3]], seed=43, iterations=20)
    assert a.x.tobytes() == b.x.tobytes() and a.history_mean.tobytes() == b.history_mean.tobytes()
    assert a.x.tobytes() != c.x.tobytes()
    assert a.seed == 42


def test_infeasible_particles_never_win():
    def objective(x):
        cost = sphere(x)
        return np.where(x[:, 0] > 1.0, np.inf, cost)  # the unconstrained minimum is infeasible

    res = particle_swarm(objective, [[-3, 3], [-3, 3]], seed=2)
    assert res.x[0] <= 1.0
    np.testing.assert_allclose(res.x, [1.0, 1.5], atol=1e-3)


def test_nothing_feasible_reports_failure():
    res = particle_swarm(lambda x: np.full(len(x), np.inf), [[0, 1]], seed=1, iterations=5)
    assert not res.success and res.cost == np.inf and "no feasible" in res.message


def test_reflect_keeps_particles_inside():
    seen = []

    def objective(x):
        seen.append(x.copy())
        return -x[:, 0]  # pushes to the upper bound

    particle_swarm(objective, [[0, 1]], bound_handling="reflect", velocity_clamp=3.0, seed=4,
                   iterations=20)
    allx = np.concatenate(seen)
    assert allx.min() >= 0 and allx.max() <= 1


@pytest.mark.parametrize("kwargs, pattern", [
    (dict(bounds=[[1, 0]]), r"bounds\[0\] = \[1.0, 0.0\] is not allowed"),
    (dict(bounds=[1, 2]), r"bounds has 1 dimension"),
    (dict(bounds=[[0, 1]], particles=1), r"particles = 1 is not allowed"),
    (dict(bounds=[[0, 1]], iterations=0), r"iterations = 0 is not allowed"),
    (dict(bounds=[[0, 1]], bound_handling="wrap"), r"bound_handling = 'wrap'"),
    (dict(bounds=[[0, np.nan]]), r"bounds contains nan"),
])
def test_bad_options(kwargs, pattern):
    with pytest.raises(ParameterError, match=pattern):
        particle_swarm(sphere, **kwargs)


def test_bad_objective():
    with pytest.raises(ParameterError, match=r"objective returned shape \(3,\)"):
        particle_swarm(lambda x: np.zeros(3), [[0, 1]], particles=5)
    with pytest.raises(ParameterError, match="NaN"):
        particle_swarm(lambda x: np.full(len(x), np.nan), [[0, 1]])
    with pytest.raises(ParameterError, match="w_max"):
        AdaptiveInertia(w_min=0.9, w_max=0.5)


# ---------------------------------------------------------------------------------------
# baselines on equal budgets
# ---------------------------------------------------------------------------------------
from tdsuspension.optimize import METHODS, OptimizationResult, differential_evolution  # noqa: E402


@pytest.mark.parametrize("method", sorted(METHODS))
def test_every_method_spends_exactly_the_budget_and_finds_known_minima(method):
    calls = []

    def objective(x):
        calls.append(len(x))
        return sphere(x)

    res = METHODS[method](objective, [[-10, 10]] * 3, particles=30, iterations=120, seed=7)
    assert isinstance(res, OptimizationResult) and res.method == method
    assert res.evaluations == sum(calls) == 30 * 120 and set(calls) == {30}
    assert res.history_best.shape == (120,) and np.all(np.diff(res.history_best) <= 0)
    np.testing.assert_allclose(res.x, 1.5, atol=1e-3)
    rosen = METHODS[method](rosenbrock, [[-2, 2], [-1, 3]], iterations=300, seed=5)
    np.testing.assert_allclose(rosen.x, [1.0, 1.0], atol=0.05)


def test_differential_evolution_is_seeded_and_respects_infeasibility():
    def objective(x):
        return np.where(x[:, 0] > 1.0, np.inf, sphere(x))

    a = differential_evolution(objective, [[-3, 3], [-3, 3]], seed=2)
    b = differential_evolution(objective, [[-3, 3], [-3, 3]], seed=2)
    assert a.x.tobytes() == b.x.tobytes() and a.history_mean.tobytes() == b.history_mean.tobytes()
    np.testing.assert_allclose(a.x, [1.0, 1.5], atol=1e-3)
    assert a.history_weight is None and a.to_dict()["history"].keys() == {"best", "mean", "x"}
    none = differential_evolution(lambda x: np.full(len(x), np.inf), [[0, 1]], seed=1, iterations=6,
                                  particles=8)
    assert not none.success and none.evaluations == 48 and "no feasible" in none.message


def test_result_to_dict_and_options():
    res = particle_swarm(sphere, [[-1, 2]], seed=0, iterations=5, particles=4)
    d = res.to_dict()
    assert d["method"] == "adaptive-pso" and d["options"]["inertia"]["kind"] == "adaptive"
    assert d["options"]["c1"] == 1.49445 and len(d["history"]["weight"]) == 5
    assert res.inertia == {"kind": "adaptive", "w_min": 0.6, "w_max": 0.9}
    with pytest.raises(ParameterError, match="inertia = 0.7 is not allowed"):
        particle_swarm(sphere, [[0, 1]], inertia=0.7)
    with pytest.raises(ParameterError, match="w_max"):
        LinearDecreasingInertia(w_min=0.9, w_max=0.4)
    with pytest.raises(ParameterError, match="particles = 3 is not allowed"):
        differential_evolution(sphere, [[0, 1]], particles=3)
