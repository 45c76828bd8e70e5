"""The result object shared by every optimiser of this package."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["OptimizationResult"]


@dataclass(frozen=True, eq=False)
class OptimizationResult:
    """Outcome of a bounded global search (:func:`~tdsuspension.optimize.particle_swarm`,
    :func:`~tdsuspension.optimize.differential_evolution`).

    Attributes
    ----------
    x : ndarray, shape (n_dims,)
        Best position found.
    cost : float
        Its cost (``inf`` if no feasible position was ever found).
    success : bool
        True if a feasible (finite-cost) position was found.
    message : str
    history_best : ndarray, shape (iterations,)
        Best cost found so far after each iteration (generation).
    history_mean : ndarray, shape (iterations,)
        Mean finite cost of the positions evaluated in that iteration (``inf`` if none
        was feasible).
    history_weight : ndarray, shape (iterations,) or None
        Mean inertia weight used in each iteration (particle swarms only).
    history_x : ndarray, shape (iterations, n_dims)
        Best position after each iteration.
    evaluations : int
        Number of objective evaluations (positions evaluated).
    iterations, particles : int
        Iterations (generations) and swarm (population) size.
    seed : int or None
        Seed of the generator (None when a generator was passed).
    seconds : float
        Wall time.
    method : str
        ``"adaptive-pso"``, ``"pso"``, ``"linear-pso"`` or ``"de"``.
    options : dict
        The method's settings (inertia, learning factors, mutation, ...).
    """

    x: np.ndarray
    cost: float
    success: bool
    message: str
    history_best: np.ndarray
    history_mean: np.ndarray
    history_weight: np.ndarray | None
    history_x: np.ndarray
    evaluations: int
    iterations: int
    particles: int
    seed: int | None
    seconds: float
    method: str = "pso"
    options: dict = field(default_factory=dict)

    @property
    def inertia(self) -> dict:
        """The inertia strategy of a particle swarm (empty for other methods)."""
        return dict(self.options.get("inertia", {}))

    def design_record(self, names, *, polish=None, seconds: float) -> dict[str, object]:
        """The search's part of a design's ``to_dict``
        (:class:`~tdsuspension.optimize.engine.Optimization`):
        the history with one list per tuned variable of
        `names`, the evaluations with those of `polish` (a PolishResult or None), the
        call's `seconds` and the search's seed, size, outcome and options."""
        history = {"best": self.history_best.tolist(), "mean": self.history_mean.tolist(),
                   **{name: self.history_x[:, i].tolist() for i, name in enumerate(names)}}
        if self.history_weight is not None:
            history["weight"] = self.history_weight.tolist()
        return {"history": history,
                "evaluations": self.evaluations + (polish.evaluations if polish else 0),
                "search_evaluations": self.evaluations,
                "polish": None if polish is None else polish.to_dict(),
                "seconds": seconds, "seed": self.seed, "particles": self.particles,
                "iterations": self.iterations, "success": self.success, "message": self.message,
                "options": self.options}

    def to_dict(self) -> dict[str, object]:
        history = {"best": self.history_best.tolist(), "mean": self.history_mean.tolist(),
                   "x": self.history_x.tolist()}
        if self.history_weight is not None:
            history["weight"] = self.history_weight.tolist()
        return {
            "method": self.method, "x": self.x.tolist(), "cost": self.cost,
            "success": self.success, "message": self.message, "history": history,
            "evaluations": self.evaluations, "iterations": self.iterations,
            "particles": self.particles, "seed": self.seed, "seconds": self.seconds,
            "options": self.options,
        }
