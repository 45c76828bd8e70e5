"""Robust design: the ``(g, tau)`` of a study's delayed controller that minimises the mean,
a quantile or the worst case of the case objective over the study's population (vehicles,
roads, speeds, controller drifts), every member's loop stable and, with a stated
probability of violation, within its travel and lift-off limits (``docs/studies.md``).

:class:`PopulationObjective` is the swarm objective (positions ``(p, 2)`` in, costs ``(p,)``
out) built from the study's members with the spectral evaluator; :func:`optimize_population`
runs an optimiser of :data:`tdsuspension.optimize.baselines.METHODS` on it and evaluates the
robust optimum and the paper's optimum on the same population.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .._deprecation import module_getattr
from .._validation import check_array, check_callable, check_choice, check_flag, check_real
from ..errors import ParameterError
from .cases import members as study_members
from .evaluators import case_objective
from .robust_channels import _ChannelPopulation
from .robust_criteria import (CRITERIA, PopulationSummary, RobustCriterion, check_population_budget,
                              check_violation_probability, exposure_window)
from .spec import Study

__all__ = ["CRITERIA", "RobustCriterion", "PopulationObjective", "PopulationSummary", "RobustOptimization",
           "optimize_population", "case_objective", "exposure_window", "check_violation_probability",
           "check_population_budget"]

@dataclass(frozen=True)
class _Prepared:
    """One population member ready for a swarm: its plant, road, channel and passive RMS."""

    index: int
    plant: object
    road: object
    speed: float
    reference: dict
    limits: tuple = ()


def _peak_limits(plant) -> tuple:
    """(constraint name, output, limit) of the model's travel limits and no lift-off."""
    from ..metrics import RideObjective

    return tuple((c.name, c.output, c.limit) for c in RideObjective.for_plant(plant).constraints if c.kind == "peak")


class PopulationObjective:
    """The objective of every member of a study's population for a swarm of designs: of the
    ``(g, tau)`` of the study's delayed controller, or with `tune` of several channels'
    variables (then each member is one :class:`tdsuspension.optimize.Evaluator`, see
    :class:`_ChannelPopulation`).

    Each member's vehicle, road and speed come from its factor values; a controller factor
    (``LABEL.g``, ``LABEL.tau``) of the optimised controller acts on the swarm's values as
    in a study (``relative = true`` multiplies, otherwise replaces). A member whose values
    the model refuses is left out (:attr:`invalid`).

    Parameters
    ----------
    study : Study
        With ``evaluator = "spectral"`` and a controller of kind ``delay``.
    controller : str, optional
        The label of the delayed controller optimised (default the study's first ``delay``).
    criterion : RobustCriterion or str
        How :meth:`__call__` aggregates the members' objectives.
    violation_probability : float, optional
        With it, each member's travel limits and no lift-off (the model's peak constraints)
        hold where ``P(|x| > limit within T) <= violation_probability``: on a random road the
        stationary Gaussian response's Rice exceedance probability over the study's window T
        (:func:`exposure_window`), on the harmonic road the exact amplitude (P is 0 or 1). A
        member outside them is infeasible (J = ``inf``). Default: stability alone.
    """

    def __new__(cls, study: Study, *, tune=None, **options):
        if tune is not None and cls is PopulationObjective:
            return _ChannelPopulation(study, tune=tune, **options)
        return super().__new__(cls)

    def __init__(self, study: Study, *, controller: str | None = None, criterion="worst",
                 violation_probability: float | None = None, tune=None) -> None:
        from .evaluators import _base, _passive, _road, member_plant

        if not isinstance(study, Study):
            raise ParameterError(f"study = {study!r} is not allowed: must be a Study")
        if study.evaluator != "spectral":
            raise ParameterError(f"{study.name}: evaluator = {study.evaluator!r} is not allowed for a robust design: "
                                 "it needs evaluator = 'spectral' (thousands of loops per iteration)")
        delays = [c for c in study.controllers if c.kind == "delay"]
        if controller is not None:
            check_choice("controller", controller, [c.label for c in delays])
            delays = [c for c in delays if c.label == controller]
        if not delays:
            raise ParameterError(f"{study.name}: the study has no controller of kind 'delay', which is not allowed "
                                 "for a robust design: add [[controller]] name = \"delay\" (its g and tau are the "
                                 "starting design; the population's factors on it apply to the swarm)")
        if delays[0].channels:
            raise ParameterError(f"{study.name}: controller {delays[0].label!r} sets several channels "
                                 f"({', '.join(delays[0].channels)}), which is not allowed for a one-channel robust "
                                 "design: tune them with --tune g_NAME,tau_NAME,...")
        self.study = study
        self.spec = delays[0]
        self.criterion = RobustCriterion.parse(criterion)
        self.violation_probability = check_violation_probability(violation_probability)
        self.window = exposure_window(study)
        base = _base(study)
        self.weights = dict(base.objective.weights)
        self.outputs = list(self.weights)
        self.channel = base.channel_names.index(self.spec.channel or base.channels[0].name)
        self.members: list[_Prepared] = []
        self.invalid: list[tuple[int, str]] = []
        population = study_members(study)
        self._member_values = {m.index: m for m in population}
        for member in population:
            try:
                plant = _passive(member_plant(study, member, base))
                road, speed = _road(study, member)
                self._scales(member)
            except ParameterError as exc:
                self.invalid.append((member.index, str(exc)))
                continue
            rms = self._measure(plant, road, speed, np.zeros((1, len(plant.channels))),
                                np.array([[c.delay for c in plant.channels]]))
            still = [k for k in self.weights if not float(rms[k][0]) > 0]
            if still:       # J is an RMS over this passive RMS: 0 / 0 for every design
                self.invalid.append((member.index, f"its road leaves {still[0]} at rest (passive RMS "
                                                   f"{float(rms[still[0]][0]):g}): its objective is 0 / 0"))
                continue
            self.members.append(_Prepared(index=member.index, plant=plant, road=road, speed=speed,
                                          reference={k: float(v[0]) for k, v in rms.items()},
                                          limits=_peak_limits(plant)))
        if not self.members:
            raise ParameterError(f"{study.name}: every member of the population is invalid, which is not allowed "
                                 f"for a robust design (first: {self.invalid[0][1]})")
        self._screens: dict[int, dict] = {}
        self.evaluations = 0

    def _scales(self, member) -> dict[str, tuple[str, float]]:
        """How the member changes the swarm's (g, tau): name -> ("times" | "set", value)."""
        relative = {f.name for f in self.study.factors if f.relative}
        out = {}
        for key in ("g", "tau"):
            name = f"{self.spec.label}.{key}"
            given = member.value(name)
            if given is not None:
                out[key] = ("times" if name in relative else "set", float(given))
        return out

    def _settings(self, member_index: int, g: np.ndarray, tau: np.ndarray, n_channels: int):
        scales = self._scales(self._member_values[member_index])
        values = {"g": g.astype(float), "tau": tau.astype(float)}
        for key, (how, v) in scales.items():
            values[key] = values[key] * v if how == "times" else np.full_like(values[key], v)
        gains = np.zeros((g.size, n_channels))
        delays = np.zeros((g.size, n_channels))
        gains[:, self.channel] = values["g"]
        delays[:, self.channel] = values["tau"]
        return gains, delays

    def _measure(self, plant, road, speed, gains, delays) -> dict[str, np.ndarray]:
        from .evaluators import _spectral

        rms, _ = _spectral(self.study, plant, road, speed, gains, delays, self.outputs,
                           np.ones(len(gains), dtype=bool))
        return rms

    def _stable(self, member: _Prepared, gains: np.ndarray, delays: np.ndarray) -> np.ndarray:
        from .evaluators import swarm_stable

        return swarm_stable(member.plant, self.channel, gains, delays, cache=self._screens.setdefault(member.index, {}))

    def _exceedance(self, member: _Prepared, gains: np.ndarray, delays: np.ndarray) -> dict[str, np.ndarray]:
        """P(|x| > limit within the window) of each peak constraint for stable loops (NaN
        where the band quadrature did not settle)."""
        from ..frequency import transfer_function
        from ..stationary import RoadSpectrum, spectral_moments_batch
        from .evaluators import BAND_RTOL

        outputs = list(dict.fromkeys(o for _, o, _ in member.limits))
        if self.study.road == "harmonic":
            h = transfer_function(member.plant, [member.road.omega], outputs=outputs, gains=gains,
                                  delays=delays, speed=member.speed)
            # one sine: |x| reaches its amplitude in every period, and only it
            return {name: (member.road.amplitude * np.abs(h[o][..., 0]) > limit).astype(float)
                    for name, o, limit in member.limits}
        moments = spectral_moments_batch(member.plant, RoadSpectrum.of_road(member.road), gains=gains, delays=delays,
                                         outputs=outputs, speed=member.speed, rtol=BAND_RTOL,
                                         stable=np.ones(len(gains), dtype=bool))
        return {name: np.where(moments.settled, moments.exceedance_probability(o, limit, self.window), math.nan)
                for name, o, limit in member.limits}

    def evaluate(self, g, tau) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """(J of every member for each ``(g[i], tau[i])``, shape (p, n_members), ``inf`` where
        that member's loop is unstable (never evaluated) or, with a violation probability,
        outside a travel or lift-off limit; per peak constraint the probability of violation,
        shape (p, n_members), NaN where not evaluated (empty without a violation probability))."""
        g = np.atleast_1d(check_array("g", g))
        tau = np.atleast_1d(check_array("tau", tau))
        if g.ndim != 1 or tau.ndim != 1 or g.shape != tau.shape:
            raise ParameterError(f"g and tau have shapes {g.shape} and {tau.shape}, which is not allowed: must be "
                                 "two 1-D arrays of one length (one design each)", parameter="g")
        out = np.full((g.size, len(self.members)), math.inf)
        probabilities: dict[str, np.ndarray] = {}
        for column, member in enumerate(self.members):
            gains, delays = self._settings(member.index, g, tau, len(member.plant.channels))
            stable = self._stable(member, gains, delays)
            if not stable.any():
                continue
            rms = self._measure(member.plant, member.road, member.speed, gains[stable], delays[stable])
            values = case_objective(rms, member.reference, self.weights, plant=member.plant)
            if self.violation_probability is not None and member.limits:
                found = self._exceedance(member, gains[stable], delays[stable])
                within = np.ones(int(stable.sum()), dtype=bool)
                for name, p in found.items():
                    probabilities.setdefault(name, np.full(out.shape, math.nan))[stable, column] = p
                    within &= p <= self.violation_probability      # NaN (not settled) is outside
                values = np.where(within, values, math.inf)
            out[stable, column] = values
        self.evaluations += g.size
        return out, probabilities

    def objectives(self, g, tau) -> np.ndarray:
        """J of every member for each ``(g[i], tau[i])`` (:meth:`evaluate`)."""
        return self.evaluate(g, tau)[0]

    def ratios(self, g: float, tau: float) -> dict[str, np.ndarray]:
        """Each objective output's RMS over the member's passive RMS at one design, shape
        (n_members,) per output; ``inf`` where the member's loop is unstable."""
        g, tau = check_real("g", g), check_real("tau", tau, nonnegative=True)
        out = {k: np.full(len(self.members), math.inf) for k in self.outputs}
        for column, member in enumerate(self.members):
            gains, delays = self._settings(member.index, np.array([float(g)]), np.array([float(tau)]),
                                           len(member.plant.channels))
            if self._stable(member, gains, delays)[0]:
                rms = self._measure(member.plant, member.road, member.speed, gains, delays)
                for k in self.outputs:
                    out[k][column] = float(rms[k][0]) / member.reference[k]
        return out

    def factor_values(self) -> list[dict]:
        """The factor values of each member, in the members' order."""
        return [dict(self._member_values[m.index].values) for m in self.members]

    def __call__(self, swarm) -> np.ndarray:
        """Costs of a swarm of positions (p, 2) = columns (g, tau): the criterion over the members."""
        x = np.atleast_2d(np.asarray(swarm, dtype=float))
        if x.ndim != 2 or x.shape[1] != 2:
            raise ParameterError(f"swarm has shape {x.shape}, which is not allowed: must be (particles, 2) with "
                                 "columns g (N/m) and tau (s)")
        return self.criterion.aggregate(self.objectives(x[:, 0], x[:, 1]))

    def summary(self, g: float, tau: float) -> "PopulationSummary":
        """The population's objectives at one design (and the probabilities of violation)."""
        g, tau = check_real("g", g), check_real("tau", tau, nonnegative=True)
        values, found = self.evaluate([g], [tau])
        if self.violation_probability is None:
            return PopulationSummary.of(g, tau, values[0], criterion=self.criterion,
                                        members=[m.index for m in self.members])
        gains = [self._settings(m.index, np.array([float(g)]), np.array([float(tau)]), len(m.plant.channels))
                 for m in self.members]
        stable = [bool(self._stable(m, *gd)[0]) for m, gd in zip(self.members, gains)]
        probabilities = [({k: float(v[0, column]) for k, v in found.items()} if stable[column] else None)
                         for column in range(len(self.members))]
        violated = [(["stable"] if not stable[column] else
                     [k for k, v in probabilities[column].items() if not v <= self.violation_probability])
                    for column in range(len(self.members))]
        return PopulationSummary.of(g, tau, values[0], criterion=self.criterion,
                                    members=[m.index for m in self.members], violated=violated,
                                    probabilities=probabilities, violation_probability=self.violation_probability,
                                    window=self.window)


@dataclass(frozen=True, eq=False)
class RobustOptimization:
    """Outcome of :func:`optimize_population`.

    Attributes
    ----------
    study : str
    criterion : RobustCriterion
    g, tau : float
        The robust optimum, N/m and s.
    robust : PopulationSummary
        The population at the robust optimum.
    paper : PopulationSummary
        The population at the paper's optimum for the study's road (harmonic or random);
        over several channels at the nominal optimum (`reference` ``"nominal"``: the same
        search on the study's base vehicle and road alone), or at the study's own design
        where that search found nothing feasible (``"study"``).
    search : OptimizationResult
    polish : PolishResult or None
    invalid : list of (int, str)
        Members left out (values the model refuses) and why.
    evaluations : int
        Designs evaluated on the whole population.
    seconds : float
    bounds : ndarray, shape (d, 2)
    tuned : tuple of str
        The tuned variables (``("g", "tau")`` for one channel).
    reference : {"paper", "nominal", "study"}
        What :attr:`paper` is.
    table : tuple of dict
        Per member: its index and factor values, J at both designs (``J_robust``,
        ``J_reference``; None where infeasible) and each objective output's RMS over the
        member's passive RMS (``ratio_robust``, ``ratio_reference``; None where unstable).
    spectrum : {"continuous", "lines"}
        The study's road spectrum of the spectral evaluator.
    """

    study: str
    criterion: RobustCriterion
    g: float
    tau: float
    robust: PopulationSummary
    paper: PopulationSummary
    search: object
    polish: object
    invalid: list
    evaluations: int
    seconds: float
    bounds: np.ndarray
    tuned: tuple = ("g", "tau")
    reference: str = "paper"
    table: tuple = ()
    spectrum: str | None = None

    @property
    def feasible(self) -> bool:
        return math.isfinite(self.robust.cost)

    @property
    def note(self) -> str | None:
        """Said when the paper's optimum scores better than the search's result."""
        if self.paper.cost < self.robust.cost:
            who = {"paper": "the paper's optimum", "nominal": "the nominal optimum"}.get(self.reference,
                                                                                        "the study's own design")
            return (f"{who} scores better on this criterion ({self.paper.cost:.6g} against "
                    f"{self.robust.cost:.6g}): the search budget is too small for this population (more "
                    "--particles / --iterations, or keep the polish)")
        return None

    def to_dict(self) -> dict[str, object]:
        s = self.search
        design = ({} if self.robust.design is None else
                  {"design": self.robust.design, "tuned": list(self.tuned), "reference": self.reference})
        return {"note": self.note, "study": self.study, "evaluator": "spectral", "spectrum": self.spectrum,
                "criterion": self.criterion.to_dict(),
                "g": None if math.isnan(self.g) else self.g, "tau": None if math.isnan(self.tau) else self.tau,
                **design,
                "feasible": self.feasible, "robust": self.robust.to_dict(), "paper": self.paper.to_dict(),
                "members": len(self.robust.members), "invalid": [{"member": i, "error": e} for i, e in self.invalid],
                "method": s.method, "particles": s.particles, "iterations": s.iterations, "seed": s.seed,
                "search": {"x": s.x.tolist(), "cost": s.cost if math.isfinite(s.cost) else None,
                           "success": s.success, "message": s.message, "history_best": s.history_best.tolist()},
                "polish": None if self.polish is None else self.polish.to_dict(),
                "bounds": dict(zip(self.tuned, self.bounds.tolist())),
                "evaluations": self.evaluations, "seconds": self.seconds, "table": list(self.table)}


def optimize_population(study: Study, *, robust="worst", method: str = "adaptive-pso", particles: int = 40,
                        iterations: int = 100, seed: int | None = 0, g_bounds=None, tau_bounds=None,
                        controller: str | None = None, polish: bool = True, tune=None, bounds=None,
                        violation_probability: float | None = None,
                        callback: Callable[[int, float], None] | None = None) -> RobustOptimization:
    """Robust ``(g, tau)`` over a study's population (spectral evaluator).

    Parameters
    ----------
    study : Study
    robust : str or RobustCriterion
        ``"mean"``, ``"quantile:Q"`` or ``"worst"`` of the members' J; a design with any
        unstable member is infeasible.
    method, particles, iterations, seed, g_bounds, tau_bounds, polish, callback
        As for :func:`tdsuspension.optimize.optimize_feedback` (default box
        ``[-2e5, 2e5] N/m x [0, 2] s``).
    controller : str, optional
        Label of the study's delayed controller to optimise (default its first).
    tune : sequence of str, optional
        Several channels: the variables tuned (``g_front``, ``tau_front``, ...; see
        :class:`PopulationObjective` with ``tune``), each within `bounds` (a dict by name; default
        `g_bounds` / `tau_bounds`). The design is then compared with the nominal optimum
        (the same search on the study's base vehicle) instead of the paper's.
    violation_probability : float, optional
        The travel and lift-off limits hold on a member where their probability of
        violation in the study's window is at most this (0 < P < 1): Rice's exceedance
        probability of the stationary Gaussian response on a random road, the exact peak on
        the harmonic one (:class:`PopulationObjective`, :class:`PopulationObjective` with ``tune``).

    Returns
    -------
    RobustOptimization

    Raises
    ------
    ParameterError
        For a study the robust design cannot take, or bad options.
    """
    from ..optimize.baselines import METHODS
    from ..optimize.space import DEFAULT_G_BOUNDS, DEFAULT_TAU_BOUNDS
    from ..optimize.space import check_box as _bounds
    from ..optimize.polish import Archive, polish as polish_search
    from ..scenarios import PAPER_HARMONIC_OPTIMUM, PAPER_RANDOM_OPTIMUM

    started = time.perf_counter()
    check_population_budget(study, particles=particles, iterations=iterations)
    check_choice("method", method, METHODS)
    check_callable("callback", callback, optional=True)
    polish = check_flag("polish", polish)
    if tune is not None:
        if controller is not None:
            raise ParameterError(f"controller = {controller!r} is not allowed with tune: the tuned variables name "
                                 "the channels")
        return _optimize_channels(study, robust=robust, method=method, particles=particles, iterations=iterations,
                                  seed=seed, g_bounds=g_bounds, tau_bounds=tau_bounds, polish=polish, tune=tune,
                                  bounds=bounds, callback=callback, started=started,
                                  violation_probability=violation_probability)
    if bounds is not None:
        raise ParameterError("bounds is not allowed without tune: g_bounds and tau_bounds give the box of (g, tau)")
    bounds = np.array([_bounds("g_bounds", DEFAULT_G_BOUNDS if g_bounds is None else g_bounds),
                       _bounds("tau_bounds", DEFAULT_TAU_BOUNDS if tau_bounds is None else tau_bounds, delay=True)])
    objective = PopulationObjective(study, controller=controller, criterion=robust,
                                    violation_probability=violation_probability)
    archive = Archive(objective)
    search = METHODS[method](archive, bounds, particles=particles, iterations=iterations, seed=seed,
                             callback=callback)
    refined, x = None, search.x
    if polish and search.success:
        refined = polish_search(objective, bounds, archive, best_x=search.x, best_cost=search.cost)
        x = refined.x
    paper_g, paper_tau = PAPER_HARMONIC_OPTIMUM if study.road == "harmonic" else PAPER_RANDOM_OPTIMUM
    robust_summary = objective.summary(float(x[0]), float(x[1]))
    paper = objective.summary(paper_g, paper_tau)
    table = _table(objective, robust_summary, paper, objective.ratios(float(x[0]), float(x[1])),
                   objective.ratios(paper_g, paper_tau))
    return RobustOptimization(
        study=study.name, criterion=objective.criterion, g=float(x[0]), tau=float(x[1]),
        robust=robust_summary, paper=paper, search=search, polish=refined, invalid=list(objective.invalid),
        evaluations=objective.evaluations, seconds=time.perf_counter() - started, bounds=bounds, table=table,
        spectrum=study.spectrum)


def _optimize_channels(study: Study, *, robust, method, particles, iterations, seed, g_bounds, tau_bounds, polish,
                       tune, bounds, callback, started, violation_probability) -> RobustOptimization:
    """:func:`optimize_population` over several channels (:class:`PopulationObjective` with ``tune``)."""
    from ..optimize.baselines import METHODS
    from ..optimize.polish import Archive, polish as polish_search

    objective = PopulationObjective(study, tune=tune, bounds=bounds, g_bounds=g_bounds,
                                           tau_bounds=tau_bounds, criterion=robust,
                                           violation_probability=violation_probability)
    archive = Archive(objective)
    box = objective.bounds
    search = METHODS[method](archive, box, particles=particles, iterations=iterations, seed=seed, callback=callback)
    refined, x = None, search.x
    if polish and search.success:
        refined = polish_search(objective, box, archive, best_x=search.x, best_cost=search.cost)
        x = refined.x
    # the nominal optimum: the same search on the study's base vehicle and road alone
    import dataclasses

    nominal = PopulationObjective(dataclasses.replace(study, factors=(), samples=1, sampling="random"),
                                         tune=tune, bounds=bounds, g_bounds=g_bounds, tau_bounds=tau_bounds,
                                         criterion=robust, violation_probability=violation_probability)
    found = METHODS[method](Archive(nominal), box, particles=particles, iterations=iterations, seed=seed)
    reference = found.x if found.success else objective.start
    robust_summary, paper = objective.summary(x), objective.summary(reference)
    table = _table(objective, robust_summary, paper, objective.ratios(x), objective.ratios(reference))
    return RobustOptimization(
        study=study.name, criterion=objective.criterion, g=math.nan, tau=math.nan, robust=robust_summary,
        paper=paper, search=search, polish=refined, invalid=list(objective.invalid),
        evaluations=objective.evaluations, seconds=time.perf_counter() - started, bounds=box,
        tuned=objective.names, reference="nominal" if found.success else "study", table=table,
        spectrum=study.spectrum)


def _table(objective, robust: "PopulationSummary", reference: "PopulationSummary", robust_ratios: dict,
           reference_ratios: dict) -> tuple[dict, ...]:
    """Per member: factors, J and the output ratios at the robust and the reference design."""
    def num(x):
        return float(x) if math.isfinite(x) else None

    def probabilities(summary, column):
        row = summary.probabilities[column]
        return None if row is None else {k: num(v) for k, v in row.items()}

    rows = []
    for column, (index, values) in enumerate(zip(robust.members, objective.factor_values())):
        row = {"member": index, "factors": values,
               "J_robust": num(robust.objectives[column]), "J_reference": num(reference.objectives[column]),
               "ratio_robust": {k: num(v[column]) for k, v in robust_ratios.items()},
               "ratio_reference": {k: num(v[column]) for k, v in reference_ratios.items()}}
        if robust.probabilities is not None:
            row["P_robust"] = probabilities(robust, column)
            row["P_reference"] = probabilities(reference, column)
        rows.append(row)
    return tuple(rows)


__getattr__ = module_getattr(__name__, {"ChannelPopulationObjective": "tdsuspension.studies.robust:PopulationObjective"})
