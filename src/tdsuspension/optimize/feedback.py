"""Choose the feedback gain and delay for a road: the paper's Section 4 end to end.

:func:`optimize_feedback` builds the evaluator of a scenario (time domain or exact
spectral steady state, :mod:`.objective`), runs the optimiser on the box
``g_bounds x tau_bounds`` (the paper's adaptive PSO with 40 particles and 100
iterations by default, or a baseline of :data:`~tdsuspension.optimize.baselines.METHODS`
on the same budget), and evaluates the best point and the paper's reported optimum on
the same objective.

Default box
-----------
``g`` in [-2e5, 2e5] N/m and ``tau`` in [0, 2] s. It contains both reported optima
(18815 N/m, 0.868 s; -33109 N/m, 0.992 s) and, for Table 1, reaches beyond the
delay-independent stability region ``|g| < 102306 N/m``, so that the stability
constraint is active in part of the box. ``tau = 0`` itself is infeasible (Eq. 19:
``tau > 0``). For the harmonic road the box holds four delayed-resonator solutions
(``g = +-18815 N/m`` at ``tau = 0.392, 0.868, 1.344, 1.820`` s, see :mod:`.resonator`),
equivalent in the steady state.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .._validation import check_array, check_callable, check_choice, check_flag, check_real
from ..errors import ParameterError
from ..limits import MAX_DELAY, MAX_GAIN, MAX_ITERATIONS, MAX_OPTIMIZER_STEPS, MAX_PARTICLES
from ..paper.vehicle import VehicleModel
from .._validation import check_delay, check_gain
from .baselines import METHODS
from .objective import Evaluation, TimeDomainEvaluator, make_evaluator
from .polish import Archive, PolishResult, polish as polish_search
from .result import OptimizationResult

__all__ = ["FeedbackOptimization", "optimize_feedback", "evaluate_feedback",
           "DEFAULT_G_BOUNDS", "DEFAULT_TAU_BOUNDS"]

#: Default search range of the gain, N/m.
DEFAULT_G_BOUNDS = (-2.0e5, 2.0e5)
#: Default search range of the delay, s.
DEFAULT_TAU_BOUNDS = (0.0, 2.0)


@dataclass(frozen=True, eq=False)
class FeedbackOptimization:
    """Outcome of :func:`optimize_feedback`.

    Attributes
    ----------
    scenario : str
        Scenario name.
    evaluator : str
        ``"time"`` or ``"spectral"``.
    g, tau : float
        Best gain (N/m) and delay (s) found.
    evaluation : Evaluation
        J, terms and constraints at ``(g, tau)``.
    search : OptimizationResult
        The optimiser's record (history, evaluations, seed, method).
    bounds : ndarray, shape (2, 2)
        ``[[g_lo, g_hi], [tau_lo, tau_hi]]``.
    paper_optimum : (float, float) or None
        The paper's reported ``(g, tau)`` for this scenario.
    paper : Evaluation or None
        The same objective at the paper's optimum.
    seconds : float
        Wall time of the whole call (evaluator preparation included).
    """

    scenario: str
    evaluator: str
    g: float
    tau: float
    evaluation: Evaluation
    search: OptimizationResult
    bounds: np.ndarray
    paper_optimum: tuple[float, float] | None
    paper: Evaluation | None
    seconds: float
    polish: PolishResult | None = None

    @property
    def objective(self) -> float:
        return float(self.evaluation.objective[0])

    @property
    def feasible(self) -> bool:
        return bool(self.evaluation.feasible[0])

    @property
    def method(self) -> str:
        return self.search.method

    def to_dict(self) -> dict[str, object]:
        ev = self.evaluation.to_dict(0)
        return {
            "scenario": self.scenario, "evaluator": self.evaluator, "spectrum": ev["spectrum"],
            "method": self.search.method,
            "g": self.g, "tau": self.tau, "objective": ev["objective"], "terms": ev["terms"],
            "feasible": ev["feasible"],
            **self.search.design_record(("g", "tau"), polish=self.polish, seconds=self.seconds),
            "bounds": {"g": self.bounds[0].tolist(), "tau": self.bounds[1].tolist()},
            "evaluation": ev,
            "paper": None if self.paper is None else {
                "g": self.paper_optimum[0], "tau": self.paper_optimum[1],
                **{k: v for k, v in self.paper.to_dict(0).items() if k not in ("g", "tau")}},
        }


def _bounds(name: str, value, *, delay: bool = False) -> tuple[float, float]:
    b = check_array(name, value, ndim=1)
    if b.shape != (2,) or not b[1] > b[0]:
        raise ParameterError(f"{name} = {b.tolist()} is not allowed: must be (low, high) with high > low")
    if delay and (b[0] < 0 or b[1] > MAX_DELAY):
        raise ParameterError(f"{name} = {b.tolist()} is not allowed: delays must be within [0, {MAX_DELAY:g}] s")
    if not delay and np.max(np.abs(b)) > MAX_GAIN:
        raise ParameterError(f"{name} = {b.tolist()} is not allowed: gains must be within +-{MAX_GAIN:g} N/m "
                             "(see tdsuspension.limits)")
    return float(b[0]), float(b[1])


def _check_work(ev, particles, iterations) -> None:
    """Refuse a time-domain run whose simulation work exceeds MAX_OPTIMIZER_STEPS."""
    if not isinstance(ev, TimeDomainEvaluator):
        return
    particles = check_real("particles", particles, integer=True, low=2, high=MAX_PARTICLES)
    iterations = check_real("iterations", iterations, integer=True, low=1, high=MAX_ITERATIONS)
    steps = ev.simulator.n_steps
    if float(particles) * float(iterations) * steps > MAX_OPTIMIZER_STEPS:
        raise ParameterError(
            f"particles x iterations x simulation steps = {particles} x {iterations} x {steps} "
            f"is not allowed: at most {MAX_OPTIMIZER_STEPS:g} for the time-domain evaluator "
            "(see tdsuspension.limits; the spectral evaluator, a coarser dt or a smaller "
            "budget keeps within it)")


def optimize_feedback(scenario, *, evaluator: str = "time", method: str = "adaptive-pso",
                      particles: int = 40, iterations: int = 100, seed: int | None = 0,
                      g_bounds=DEFAULT_G_BOUNDS, tau_bounds=DEFAULT_TAU_BOUNDS,
                      model: VehicleModel | None = None,
                      callback: Callable[[int, float], None] | None = None,
                      polish: bool = True, **evaluator_options) -> FeedbackOptimization:
    """Optimise ``(g, tau)`` of the delayed feedback for a scenario (the paper's Section 4).

    Parameters
    ----------
    scenario : Scenario
        Road and window (:func:`tdsuspension.scenarios.get_scenario`).
    evaluator : {"time", "spectral"}
        The paper's time-domain objective or the exact steady state (sums of sinusoids).
    method : {"adaptive-pso", "pso", "de"}
        The paper's adaptive PSO, standard PSO (constant w) or differential evolution,
        all on ``particles * iterations`` evaluations.
    particles, iterations : int
        Swarm size and iterations (paper: 40 and 100).
    seed : int, optional
        Seed of the optimiser's generator; the same seed gives bit-identical results.
    g_bounds : (float, float)
        Gain range, N/m (default :data:`DEFAULT_G_BOUNDS`).
    tau_bounds : (float, float)
        Delay range, s, low >= 0 (default :data:`DEFAULT_TAU_BOUNDS`).
    model : VehicleModel, optional
        Vehicle and feedback channel (default Table 1, wheel displacement).
    callback : callable, optional
        ``callback(iteration, best_cost)`` after every iteration.
    polish : bool
        Refine the result by bounded Nelder-Mead from the best point of each distinct
        basin the search visited (:mod:`.polish`; at most 4 x 150 extra evaluations).
        ``False`` gives the paper's algorithm alone.
    **evaluator_options
        ``z_max``, ``weights``, ``dt``, ``window``, ``spectrum``... of the evaluator.

    Returns
    -------
    FeedbackOptimization

    Raises
    ------
    ParameterError
        For invalid options, bounds or a road the evaluator cannot handle.

    Examples
    --------
    >>> from tdsuspension.scenarios import get_scenario
    >>> res = optimize_feedback(get_scenario("paper-harmonic"), evaluator="spectral", seed=1)
    >>> round(abs(res.g), 1), res.feasible     # a delayed resonator, |g| = |k2 + i c2 w|
    (18815.2, True)
    """
    started = time.perf_counter()
    check_choice("method", method, METHODS)
    check_callable("callback", callback, optional=True)
    polish = check_flag("polish", polish)
    bounds = np.array([_bounds("g_bounds", g_bounds), _bounds("tau_bounds", tau_bounds, delay=True)])
    ev = make_evaluator(scenario, evaluator=evaluator, model=model, **evaluator_options)
    _check_work(ev, particles, iterations)
    archive = Archive(ev)
    search = METHODS[method](archive, bounds, particles=particles, iterations=iterations,
                             seed=seed, callback=callback)
    refined = None
    x_best = search.x
    if polish and search.success:
        refined = polish_search(ev, bounds, archive, best_x=search.x, best_cost=search.cost)
        x_best = refined.x
    from ..models.paper import paper_parameters

    optimum = getattr(scenario, "paper_optimum", None)
    plant = getattr(ev, "plant", None)
    if plant is not None and paper_parameters(plant) is None:
        optimum = None          # the paper's optimum is a point of the paper's vehicle only
    points = [x_best] + ([np.asarray(optimum, dtype=float)] if optimum is not None else [])
    both = ev.evaluate([p[0] for p in points], [p[1] for p in points])
    best = both.particle(0)
    paper = both.particle(1) if optimum is not None else None
    return FeedbackOptimization(
        scenario=getattr(scenario, "name", "custom"), evaluator=ev.name, g=float(x_best[0]),
        tau=float(x_best[1]), evaluation=best, search=search, bounds=bounds,
        paper_optimum=None if optimum is None else (float(optimum[0]), float(optimum[1])),
        paper=paper, seconds=time.perf_counter() - started, polish=refined)


def evaluate_feedback(scenario, g: float, tau: float, *, evaluator: str = "time",
                      model: VehicleModel | None = None, **evaluator_options) -> Evaluation:
    """J of Eq. (15), its terms and the constraints of Eq. (19) at one point ``(g, tau)``.

    Parameters are those of :func:`optimize_feedback`; returns a one-particle
    :class:`~tdsuspension.optimize.objective.Evaluation`.
    """
    # a negative delay is bad input, not an unstable loop (the swarm's evaluator counts
    # such a particle as unstable)
    g, tau = check_gain("g", check_real("g", g)), check_delay("tau", check_real("tau", tau))
    ev = make_evaluator(scenario, evaluator=evaluator, model=model, **evaluator_options)
    return ev.evaluate(g, tau)

