"""Local refinement after a global search ("polish"), from the best point of each basin.

A swarm of 40 particles for 100 iterations locates the basin of a minimum but not its
bottom to many digits, and it may settle in one of several nearly equivalent basins (on
the harmonic road the four delayed resonators tie in the steady state and differ only by
the start-up transient in a finite window). :func:`polish` therefore

1. keeps the archive of every position the search evaluated (with its cost);
2. picks, best first, up to `starts` feasible archive points that lie at least
   `separation` apart (distance measured in units of the box width in each coordinate),
   i.e. the best point of each distinct basin the search visited;
3. runs bounded Nelder-Mead (:func:`scipy.optimize.minimize`) from each on the same
   objective, and returns the best result.

It never makes the result worse (the starting points are candidates too) and it counts
its own evaluations. It is a step beyond the paper's algorithm, which stops after the
swarm; ``polish=False`` in :func:`~tdsuspension.optimize.optimize_feedback` gives the
paper's run alone, and the equal-budget comparisons of the baselines use it that way.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .._validation import check_real

__all__ = ["Archive", "PolishResult", "polish"]


class Archive:
    """Wraps a swarm objective and remembers every position and cost it was asked for."""

    def __init__(self, objective: Callable[[np.ndarray], np.ndarray]) -> None:
        self._objective = objective
        self._x: list[np.ndarray] = []
        self._cost: list[np.ndarray] = []

    def __call__(self, x: np.ndarray) -> np.ndarray:
        costs = np.asarray(self._objective(x), dtype=float)
        self._x.append(np.array(x, dtype=float, copy=True))
        self._cost.append(costs.copy())
        return costs

    @property
    def x(self) -> np.ndarray:
        return np.concatenate(self._x) if self._x else np.empty((0, 0))

    @property
    def cost(self) -> np.ndarray:
        return np.concatenate(self._cost) if self._cost else np.empty(0)


@dataclass(frozen=True)
class PolishResult:
    """Outcome of :func:`polish`.

    Attributes
    ----------
    x : ndarray, shape (n_dims,)
        Best position after refinement.
    cost : float
    starts : list of dict
        Each start: ``{"x0", "cost0", "x", "cost", "evaluations"}``.
    evaluations : int
        Objective evaluations spent by the refinement.
    improved : bool
        True if the refinement lowered the best cost of the search.
    """

    x: np.ndarray
    cost: float
    starts: list = field(default_factory=list)
    evaluations: int = 0
    improved: bool = False

    def to_dict(self) -> dict[str, object]:
        return {"x": self.x.tolist(), "cost": self.cost, "starts": self.starts,
                "evaluations": self.evaluations, "improved": self.improved}


def _distinct_starts(x: np.ndarray, cost: np.ndarray, width: np.ndarray, starts: int,
                     separation: float) -> list[int]:
    order = np.argsort(cost, kind="stable")
    chosen: list[int] = []
    for i in order:
        if not np.isfinite(cost[i]):
            break
        if all(np.max(np.abs(x[i] - x[j]) / width) >= separation for j in chosen):
            chosen.append(int(i))
            if len(chosen) == starts:
                break
    return chosen


def polish(objective: Callable[[np.ndarray], np.ndarray], bounds, archive: Archive, *,
           best_x, best_cost: float, starts: int = 4, separation: float = 0.1,
           max_evaluations: int = 150, xatol: float = 1e-9, fatol: float = 1e-12) -> PolishResult:
    """Refine a global search's result by bounded Nelder-Mead from distinct basins.

    Parameters
    ----------
    objective : callable
        The swarm objective ``(n, d) -> (n,)`` (``+inf``: infeasible).
    bounds : array_like, shape (d, 2)
    archive : Archive
        The positions the global search evaluated.
    best_x, best_cost
        The global search's result.
    starts : int
        How many distinct basins to refine (best first).
    separation : float
        Minimum distance between starts, as a fraction of the box width per coordinate.
    max_evaluations : int
        Objective evaluations per start.
    xatol, fatol : float
        Nelder-Mead tolerances, relative to the box width (x) and absolute (cost).

    Returns
    -------
    PolishResult
    """
    from scipy.optimize import minimize

    starts = check_real("starts", starts, integer=True, low=1)
    separation = check_real("separation", separation, positive=True)
    max_evaluations = check_real("max_evaluations", max_evaluations, integer=True, low=3)
    bounds = np.asarray(bounds, dtype=float)
    lo, width = bounds[:, 0], bounds[:, 1] - bounds[:, 0]
    best_x = np.asarray(best_x, dtype=float)
    x_all = np.vstack([best_x[None, :], archive.x]) if archive.x.size else best_x[None, :]
    c_all = np.concatenate([[best_cost], archive.cost])
    chosen = _distinct_starts(x_all, c_all, width, starts, separation)
    count = 0

    def scalar(u: np.ndarray) -> float:  # u: position scaled to the unit box
        nonlocal count
        count += 1
        return float(objective((lo + u * width)[None, :])[0])

    record = []
    x_best, c_best = best_x.copy(), float(best_cost)
    for i in chosen:
        u0 = (x_all[i] - lo) / width
        before = count
        res = minimize(scalar, u0, method="Nelder-Mead", bounds=[(0.0, 1.0)] * len(lo),
                       options={"maxfev": max_evaluations, "xatol": xatol, "fatol": fatol,
                                "initial_simplex": _simplex(u0)})
        x = lo + np.clip(res.x, 0.0, 1.0) * width
        cost = float(res.fun)
        record.append({"x0": x_all[i].tolist(), "cost0": float(c_all[i]), "x": x.tolist(),
                       "cost": cost, "evaluations": count - before})
        if cost < c_best:
            x_best, c_best = x, cost
    return PolishResult(x=x_best, cost=c_best, starts=record, evaluations=count,
                        improved=c_best < best_cost)


def _simplex(u0: np.ndarray, step: float = 0.01) -> np.ndarray:
    """A small simplex around u0 inside the unit box (1 % of the box per coordinate)."""
    d = u0.size
    simplex = np.repeat(u0[None, :], d + 1, axis=0)
    for k in range(d):
        simplex[k + 1, k] += step if u0[k] + step <= 1.0 else -step
    return simplex
