"""Optimise a plant's channel gains and delays on a road: the one optimiser entry point.

:func:`optimize` builds the :class:`~tdsuspension.optimize.evaluation.Evaluator` of a
design space on a scenario's road (the exact spectral steady state or the time domain),
runs an optimiser of :data:`~tdsuspension.optimize.baselines.METHODS` on the space's box
(the paper's adaptive PSO with 40 particles and 100 iterations by default), polishes the
result locally, and evaluates the best point (and a reference point, such as the paper's
optimum) on the same objective. The paper's Section 4 is the one-channel ``(g, tau)``
space of the seat preset (:meth:`DesignSpace.feedback`) with the paper's objective.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .._validation import check_callable, check_choice, check_flag, check_real
from ..errors import ParameterError
from ..limits import MAX_ITERATIONS, MAX_OPTIMIZER_STEPS, MAX_PARTICLES
from ..metrics import RideObjective
from .baselines import METHODS
from .evaluation import Evaluation, Evaluator, build_evaluator, check_scenario, feedback_evaluator, feedback_setup
from .measurement import TimeMeasurement
from .polish import Archive, PolishResult, polish as polish_search
from .result import OptimizationResult
from .space import DEFAULT_G_BOUNDS, DEFAULT_TAU_BOUNDS, DesignSpace

__all__ = ["Optimization", "optimize", "check_work", "run_feedback", "evaluate_point"]


@dataclass(frozen=True, eq=False)
class Optimization:
    """Outcome of :func:`optimize`: the best design, its evaluation and the search.

    Attributes
    ----------
    scenario : str
    space : DesignSpace
    x : ndarray, shape (d,)
        The best point found, in the order of ``space.names``.
    evaluation : Evaluation
        The objective at `x` (one particle).
    search : OptimizationResult
        The optimiser's record (history, evaluations, seed, method).
    seconds : float
        Wall time of the whole call (evaluator preparation included).
    polish : PolishResult or None
    reference_x : ndarray or None
        A reference point (the paper's optimum), evaluated on the same objective.
    reference : Evaluation or None
    reference_label : str
        The key of the reference in :meth:`to_dict` (``"paper"`` for the paper's optimum; a
        named key is there, None, even without a reference).
    """

    scenario: str
    space: DesignSpace
    x: np.ndarray
    evaluation: Evaluation
    search: OptimizationResult
    seconds: float
    polish: PolishResult | None = None
    reference_x: np.ndarray | None = None
    reference: Evaluation | None = None
    reference_label: str = "reference"

    @property
    def feasible(self) -> bool:
        return bool(self.evaluation.feasible[0])

    @property
    def objective(self) -> float:
        return float(self.evaluation.objective[0])

    @property
    def evaluator(self) -> str:
        return self.evaluation.evaluator

    @property
    def method(self) -> str:
        return self.search.method

    @property
    def bounds(self) -> np.ndarray:
        """shape (d, 2): the box searched."""
        return self.space.bounds

    @property
    def g(self) -> float:
        """The best gain of a one-channel design, N/m."""
        return float(self.evaluation.g[0])

    @property
    def tau(self) -> float:
        """The best delay of a one-channel design, s."""
        return float(self.evaluation.tau[0])

    @property
    def paper(self) -> Evaluation | None:
        """The reference evaluation (the paper's optimum of :func:`optimize_feedback`)."""
        return self.reference

    @property
    def paper_optimum(self) -> tuple[float, ...] | None:
        return None if self.reference_x is None else tuple(float(v) for v in self.reference_x)

    def to_dict(self) -> dict[str, object]:
        ev = self.evaluation.to_dict(0)
        out = {"scenario": self.scenario, "model": self.evaluation.model, "evaluator": ev["evaluator"],
               "spectrum": ev["spectrum"], "method": self.search.method, **self.space.to_dict(),
               "x": {n: float(v) for n, v in zip(self.space.names, self.x)}, "channels": ev.get("channels")}
        if "g" in ev:
            out.update(g=ev["g"], tau=ev["tau"])
        out.update({"objective": ev["objective"], "terms": ev["terms"], "feasible": ev["feasible"],
                    **self.search.design_record(self.space.names, polish=self.polish, seconds=self.seconds),
                    "evaluation": ev})
        reference = None
        if self.reference is not None:
            reference = {**dict(zip(self.space.names, (float(v) for v in self.reference_x))),
                         **{k: v for k, v in self.reference.to_dict(0).items() if k not in self.space.names}}
        if reference is not None or self.reference_label != "reference":
            out[self.reference_label] = reference
        if self.evaluation.paper_record:
            for key in ("model", "tuned", "x", "channels"):
                del out[key]
            out = {"scenario": out.pop("scenario"), "evaluator": out.pop("evaluator"), "spectrum": out.pop("spectrum"),
                   "method": out.pop("method"), "g": out.pop("g"), "tau": out.pop("tau"), **out}
        return out


def _scenario_of(road, options: dict, evaluator: str):
    """The scenario of `road` (a Scenario, a scenario's name, or a Road with the window of
    `options`: ``duration``, ``settle`` and ``dt`` are taken out of them)."""
    from ..road import Road
    from ..scenarios import Scenario, get_scenario

    if isinstance(road, str):
        try:
            return get_scenario(road)
        except ParameterError as exc:
            allowed = str(exc).partition("is not allowed: ")[2]
            raise ParameterError(f"road = {road!r:.60} is not allowed: must be a Road, a Scenario or a scenario's "
                                 f"name ({allowed.removeprefix('must be ')})", parameter="road", value=road) from None
    if not isinstance(road, Road):
        try:
            return check_scenario(road)
        except ParameterError as exc:
            raise ParameterError(f"road = {road!r:.60} is not allowed: must be a Road, a Scenario or a scenario's "
                                 "name", parameter="road", value=road) from None
    duration, settle = options.pop("duration", None), options.pop("settle", None)
    dt = options.pop("dt", 1e-3)
    if evaluator == "time" and (duration is None or settle is None):
        raise ParameterError("duration and settle are required with road = a Road and the time evaluator: the "
                             "window settle <= t <= duration, s", parameter="duration", value=duration)
    return Scenario(name="custom", description="a road given as a Road", road=road,
                    duration=10.0 if duration is None else duration, settle=0.0 if settle is None else settle, dt=dt)


def check_work(evaluator: Evaluator, particles, iterations) -> None:
    """Refuse a time-domain search whose simulation work exceeds
    :data:`~tdsuspension.limits.MAX_OPTIMIZER_STEPS` (particles x iterations x steps)."""
    if not isinstance(evaluator.measurement, TimeMeasurement):
        return
    particles = check_real("particles", particles, integer=True, low=2, high=MAX_PARTICLES)
    iterations = check_real("iterations", iterations, integer=True, low=1, high=MAX_ITERATIONS)
    steps = evaluator.measurement.n_steps
    if float(particles) * float(iterations) * steps > MAX_OPTIMIZER_STEPS:
        raise ParameterError(
            f"particles x iterations x simulation steps = {particles} x {iterations} x {steps} "
            f"is not allowed: at most {MAX_OPTIMIZER_STEPS:g} for the time-domain evaluator "
            "(see tdsuspension.limits; the spectral evaluator, a coarser dt or a smaller "
            "budget keeps within it)")


def optimize(plant, *, road, tune=None, bounds=None, evaluator: str = "spectral", method: str = "adaptive-pso",
             particles: int = 40, iterations: int = 100, seed: int | None = 0, g_bounds=DEFAULT_G_BOUNDS,
             tau_bounds=DEFAULT_TAU_BOUNDS, objective: RideObjective | None = None, reference=None,
             reference_label: str = "reference", callback: Callable[[int, float], None] | None = None,
             polish: bool = True, **options) -> Optimization:
    """Optimise the tuned gains and delays of `plant`'s channels on a road.

    Parameters
    ----------
    plant : Plant or an adapter carrying one
        Its channels' gains and delays are the fixed values of the untuned variables.
    road : Scenario, str or Road
        Road, duration, settle time and step (:func:`tdsuspension.scenarios.get_scenario`;
        a name is looked up); a :class:`~tdsuspension.road.Road` takes the time window from
        the options ``duration`` and ``settle`` (s, required by the time evaluator) and ``dt``.
    tune : sequence of str or DesignSpace, optional
        ``g_NAME`` / ``tau_NAME`` (:func:`~tdsuspension.optimize.space.tunable_variables`);
        default the ``(g, tau)`` of the plant's only channel (:meth:`DesignSpace.feedback`).
    bounds : dict of str -> (float, float), optional
        Per tuned variable (``"g"`` and ``"tau"`` without `tune`); default `g_bounds` (N/m)
        or `tau_bounds` (s).
    evaluator : {"spectral", "time"}
        The exact steady state (sums of sinusoids) or batched simulations.
    method : {"adaptive-pso", "pso", "linear-pso", "de"}
        All on ``particles * iterations`` evaluations.
    particles, iterations : int
    seed : int, optional
        Seed of the optimiser's generator; the same seed gives bit-identical results.
    objective : RideObjective, optional
        Default the plant's declared objective.
    reference : sequence of float, optional
        A point of the space (the paper's optimum) evaluated on the same objective.
    reference_label : str
        Its key in :meth:`Optimization.to_dict`.
    callback : callable, optional
        ``callback(iteration, best_cost)`` after every iteration.
    polish : bool
        Refine by bounded Nelder-Mead from the best point of each distinct basin the
        search visited (:mod:`.polish`); ``False`` gives the search alone.
    **options
        Of the evaluator (``speed``, ``dt``, ``hold``, ``force_limit``, ``spectrum``,
        ``peak``, ``window``; :func:`~tdsuspension.optimize.evaluation.make_evaluator`).

    Returns
    -------
    Optimization

    Examples
    --------
    >>> from tdsuspension.models import load_model
    >>> res = optimize(load_model("seat-quarter-car"), road="paper-harmonic", seed=1)
    >>> round(abs(res.g), 1), res.feasible     # a delayed resonator, |g| = |k2 + i c2 w|
    (18815.2, True)
    """
    from ..plant import as_plant

    started = time.perf_counter()
    plant = as_plant(plant)
    road = _scenario_of(road, options, evaluator)
    check_choice("method", method, METHODS)
    check_callable("callback", callback, optional=True)
    polish = check_flag("polish", polish)
    ev = build_evaluator(plant, road, tune=tune, bounds=bounds, evaluator=evaluator, g_bounds=g_bounds,
                        tau_bounds=tau_bounds, objective=objective, **options)
    check_work(ev, particles, iterations)
    space = ev.space
    archive = Archive(ev)
    search = METHODS[method](archive, space.bounds, particles=particles, iterations=iterations, seed=seed,
                             callback=callback)
    refined, x_best = None, search.x
    if polish and search.success:
        refined = polish_search(ev, space.bounds, archive, best_x=search.x, best_cost=search.cost)
        x_best = refined.x
    points = [np.asarray(x_best, dtype=float)]
    if reference is not None:
        points.append(np.asarray(reference, dtype=float))
    both = ev.evaluate(np.array(points))
    return Optimization(scenario=getattr(road, "name", "custom"), space=space, x=points[0],
                        evaluation=both.particle(0), search=search, seconds=time.perf_counter() - started,
                        polish=refined, reference_x=None if reference is None else points[1],
                        reference=None if reference is None else both.particle(1), reference_label=reference_label)


def _paper_optimum(scenario, plant, is_paper: bool):
    """The paper's reported optimum of the scenario, on the paper's vehicle only."""
    from ..models.paper import paper_parameters

    optimum = getattr(scenario, "paper_optimum", None)
    if optimum is None or (not is_paper and paper_parameters(plant) is None):
        return None
    return np.asarray(optimum, dtype=float)


def run_feedback(scenario, *, evaluator: str = "time", method: str = "adaptive-pso", particles: int = 40,
                 iterations: int = 100, seed: int | None = 0, g_bounds=DEFAULT_G_BOUNDS, tau_bounds=DEFAULT_TAU_BOUNDS,
                 model=None, callback: Callable[[int, float], None] | None = None, polish: bool = True,
                 **evaluator_options) -> Optimization:
    """:func:`optimize` of the ``(g, tau)`` of `model`'s one channel on a scenario, with the
    paper's objective for the paper's model (an adapter, or None for Table 1) and its
    reported optimum evaluated beside (``paper``); the command line's path and that of
    :func:`~tdsuspension.optimize.legacy.optimize_feedback`."""
    check_scenario(scenario)
    plant, objective, channel, is_paper, options = feedback_setup(model, evaluator_options)
    space = DesignSpace.feedback(plant, channel=channel, g_bounds=g_bounds, tau_bounds=tau_bounds)
    return optimize(plant, road=scenario, tune=space, evaluator=evaluator, method=method, particles=particles,
                    iterations=iterations, seed=seed, objective=objective,
                    reference=_paper_optimum(scenario, plant, is_paper), reference_label="paper", callback=callback,
                    polish=polish, **options)


def evaluate_point(scenario, g: float, tau: float, *, evaluator: str = "time", model=None,
                   **evaluator_options) -> Evaluation:
    """J, its terms and every constraint at one point ``(g, tau)`` of `model`'s one channel."""
    from ..limits import MAX_DELAY, MAX_GAIN

    # a negative delay is bad input, not an unstable loop (the swarm's evaluator counts
    # such a particle as unstable)
    g, tau = float(check_real("g", g)), float(check_real("tau", tau, nonnegative=True))
    if abs(g) > MAX_GAIN:
        raise ParameterError(f"g = {g!r} is not allowed: |g| must be <= {MAX_GAIN:g} (N/m, or N s/m for a velocity "
                             "sensor; see tdsuspension.limits)", parameter="g", value=g)
    if tau > MAX_DELAY:
        raise ParameterError(f"tau = {tau!r} is not allowed: must be <= {MAX_DELAY:g} s (see tdsuspension.limits)",
                             parameter="tau", value=tau)
    ev = feedback_evaluator(scenario, evaluator=evaluator, model=model, **evaluator_options)
    return ev.evaluate(np.array([[g, tau]]))
