import numpy as np
import pytest

from tdsuspension import ParameterError
from tdsuspension.optimize.polish import Archive, polish


def two_basins(x):
    """Minima at (-1, 0) (cost 0) and (+1, 0) (cost 0.5), separated by a ridge at x0 = 0."""
    a = (x[:, 0] + 1) ** 2 + x[:, 1] ** 2
    b = 0.5 + (x[:, 0] - 1) ** 2 + x[:, 1] ** 2
    return np.minimum(a, b)


BOUNDS = np.array([[-2.0, 2.0], [-2.0, 2.0]])


def test_polish_refines_the_best_point_of_another_basin():
    archive = Archive(two_basins)
    archive(np.array([[0.9, 0.1], [1.1, -0.1], [-0.7, 0.3]]))   # mostly the worse basin
    res = polish(two_basins, BOUNDS, archive, best_x=[0.9, 0.1], best_cost=float(two_basins(np.array([[0.9, 0.1]]))[0]))
    np.testing.assert_allclose(res.x, [-1.0, 0.0], atol=1e-6)
    assert res.cost < 1e-10 and res.improved
    assert len(res.starts) == 2                                  # two distinct basins
    assert res.evaluations == sum(s["evaluations"] for s in res.starts) <= 2 * 150


def test_polish_never_makes_the_result_worse_and_respects_bounds():
    def ramp(x):  # minimum on the bound x0 = 2
        return -x[:, 0] + 0.0 * x[:, 1]

    archive = Archive(ramp)
    archive(np.array([[1.5, 0.0]]))
    res = polish(ramp, BOUNDS, archive, best_x=[1.5, 0.0], best_cost=-1.5)
    assert res.cost <= -1.5
    assert np.all(res.x >= BOUNDS[:, 0]) and np.all(res.x <= BOUNDS[:, 1])
    assert res.x[0] == pytest.approx(2.0, abs=1e-6)


def test_infeasible_archive_points_are_not_starts():
    archive = Archive(lambda x: np.full(len(x), np.inf))
    archive(np.zeros((3, 2)))
    res = polish(two_basins, BOUNDS, archive, best_x=[1.0, 0.0], best_cost=0.5)
    assert len(res.starts) == 1                                  # only the search's result


def test_bad_options():
    archive = Archive(two_basins)
    with pytest.raises(ParameterError, match="starts = 0"):
        polish(two_basins, BOUNDS, archive, best_x=[0, 0], best_cost=1.0, starts=0)
