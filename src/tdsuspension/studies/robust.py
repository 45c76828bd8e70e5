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
from ..limits import MAX_EVALUATIONS, MAX_ITERATIONS, MAX_PARTICLES
from .cases import member_count
from .cases import members as study_members
from .evaluators import case_objective
from .spec import Study

__all__ = ["CRITERIA", "RobustCriterion", "PopulationObjective", "PopulationSummary", "RobustOptimization",
           "optimize_population", "case_objective", "exposure_window", "check_violation_probability",
           "check_population_budget"]

#: The robust criteria: ``mean``, ``quantile:Q`` (0 < Q < 1) and ``worst``.
CRITERIA = ("mean", "quantile", "worst")


@dataclass(frozen=True)
class RobustCriterion:
    """How a population's objectives become one cost: their mean, a quantile, or the worst.

    Attributes
    ----------
    kind : {"mean", "quantile", "worst"}
    level : float
        The quantile's level, 0 < level < 1 (``quantile`` only).
    max_violation : float
        The largest share of members allowed to be unstable, 0 <= share < 1 (default 0:
        every member stable); the criterion then runs over the stable members.
    """

    kind: str
    level: float | None = None
    max_violation: float = 0.0

    def __post_init__(self) -> None:
        check_choice("robust", self.kind, CRITERIA)
        v = self.max_violation
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0 <= v < 1:
            raise ParameterError(f"max_violation = {v!r} is not allowed: must be a share of the members, "
                                 "0 <= share < 1")
        if self.kind == "quantile":
            if not (isinstance(self.level, (int, float)) and 0 < self.level < 1):
                raise ParameterError(f"robust = 'quantile:{self.level}' is not allowed: the level must lie "
                                     "strictly between 0 and 1 (e.g. quantile:0.9)")
        elif self.level is not None:
            raise ParameterError(f"robust = '{self.kind}:{self.level}' is not allowed: only quantile takes a level")

    @classmethod
    def parse(cls, text, *, option: str = "robust", max_violation: float = 0.0) -> "RobustCriterion":
        """``"mean"``, ``"worst"`` or ``"quantile:0.9"``; refusals name `option`."""
        if isinstance(text, RobustCriterion):
            return text
        allowed = "mean, quantile:Q with 0 < Q < 1 (e.g. quantile:0.9), or worst"
        if not isinstance(text, str):
            raise ParameterError(f"{option} = {text!r} is not allowed: must be {allowed}")
        kind, sep, level = text.strip().partition(":")
        if kind not in CRITERIA or (kind == "quantile") != bool(sep):
            raise ParameterError(f"{option} = {text!r} is not allowed: must be {allowed}")
        if kind != "quantile":
            return cls(kind, max_violation=max_violation)
        try:
            q = float(level)
        except ValueError:
            q = math.nan
        if not 0 < q < 1:
            raise ParameterError(f"{option} = {text!r} is not allowed: must be {allowed}")
        return cls(kind, q, max_violation=max_violation)

    @property
    def name(self) -> str:
        return f"quantile:{self.level:g}" if self.kind == "quantile" else self.kind

    def aggregate(self, values) -> np.ndarray:
        """One cost per row of `values` (shape (p, n)) over its finite entries; ``inf`` where
        the share of members that are not finite (unstable) exceeds :attr:`max_violation`."""
        values = np.atleast_2d(np.asarray(values, dtype=float))
        finite = np.isfinite(values)
        bad = (1.0 - finite.mean(axis=1)) > self.max_violation
        masked = np.where(finite, values, np.nan)
        out = np.full(values.shape[0], math.inf)
        rows = ~bad & finite.any(axis=1)
        if rows.any():
            if self.kind == "mean":
                out[rows] = np.nanmean(masked[rows], axis=1)
            elif self.kind == "worst":
                out[rows] = np.nanmax(masked[rows], axis=1)
            else:
                out[rows] = np.nanquantile(masked[rows], self.level, axis=1)
        return out

    def to_dict(self) -> dict[str, object]:
        return {"kind": self.kind, "level": self.level, "name": self.name, "max_violation": self.max_violation}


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


def check_violation_probability(value, *, option: str = "violation_probability") -> float | None:
    """None, or a probability 0 < P < 1 (refusals name `option`)."""
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value < 1:
        raise ParameterError(f"{option} = {value!r} is not allowed: must be a probability of violation of the "
                             "travel and lift-off limits in the road's window, 0 < P < 1 (e.g. 1e-3)",
                             parameter=option, value=value)
    return float(value)


def exposure_window(study: Study) -> float:
    """T, s: the window of the study's road in which a stated probability of violation
    holds, its time window ``duration - settle`` (the paper's random road: 18 s)."""
    from .evaluators import _time_settings

    duration, _, settle = _time_settings(study)
    return float(duration - settle)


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
        from ..frequency import plant_transfer_function
        from ..stationary import RoadSpectrum, spectral_moments_batch
        from .evaluators import BAND_RTOL

        outputs = list(dict.fromkeys(o for _, o, _ in member.limits))
        if self.study.road == "harmonic":
            h = plant_transfer_function(member.plant, [member.road.omega], outputs=outputs, gains=gains,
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


class _ChannelPopulation:
    """:class:`PopulationObjective` with ``tune``: the objective of every member of a study's population for a swarm of designs of
    several delayed channels (positions ``(p, d)`` over the tuned variables ``g_NAME``,
    ``tau_NAME``; the other channels keep the model's values).

    Each member is one :class:`tdsuspension.optimize.evaluation.Evaluator` on its own
    vehicle and road (the study's evaluator is ``spectral``: the exact steady state of the
    road's lines): its stability screen (one delay, equal delays or several) and the model's
    constraints (weighted accelerations below the member's passive ones, travel limits, no
    tyre lift-off) decide, per member, whether the design is feasible there; an infeasible
    member's J is ``inf``. A controller factor of the study's first ``delay`` controller
    (``delay.tau`` relative: a drifting actuator) acts on its channel's tuned variables. When
    that controller sets several channels (``g_NAME``, ``tau_NAME``) it is the starting design
    (:attr:`start`) and gives the untuned channels their values (the channels it does not name
    at gain 0, as in the study's table); its factors (``LABEL.tau_NAME``) act on the channel's
    tuned variable or, untuned, on the member's fixed value.

    Parameters
    ----------
    study : Study
    tune : sequence of str
        The tuned variables (``g_front``, ``tau_front``, ...).
    bounds : dict of str -> (float, float), optional
        Per variable; default `g_bounds` / `tau_bounds`.
    criterion : RobustCriterion or str
    violation_probability : float, optional
        On a random road, the travel and lift-off constraints hold where ``P(|x| > limit
        within T) <= violation_probability`` (the stationary Gaussian response of the road's
        random-phase lines: :class:`~tdsuspension.optimize.measurement.ExceedanceBound` over the
        study's window T, :func:`exposure_window`) instead of the line bound ``sum_i a_i
        |H_i|``; the harmonic road keeps its exact line peak.
    option, bounds_option : str
        How refusals name `tune` and `bounds` (``--tune``).
    """

    def __init__(self, study: Study, *, tune, bounds=None, g_bounds=None, tau_bounds=None, criterion="worst",
                 violation_probability: float | None = None, option: str = "tune",
                 bounds_option: str = "bounds") -> None:
        from ..optimize.evaluation import Evaluator
        from ..optimize.measurement import ExceedanceBound, SpectralMeasurement
        from ..optimize.space import DEFAULT_G_BOUNDS, DEFAULT_TAU_BOUNDS, DesignSpace
        from .evaluators import _base, _controller_settings, _road, _with_loop, member_plant

        if not isinstance(study, Study):
            raise ParameterError(f"study = {study!r} is not allowed: must be a Study")
        if study.evaluator != "spectral":
            raise ParameterError(f"{study.name}: evaluator = {study.evaluator!r} is not allowed for a robust design: "
                                 "it needs evaluator = 'spectral' (thousands of loops per iteration)")
        self.study = study
        self.criterion = RobustCriterion.parse(criterion)
        self.violation_probability = check_violation_probability(violation_probability)
        self.window = exposure_window(study)
        base = _base(study)
        if not base.channels:
            raise ParameterError(f"{study.name}: model {base.name!r} has no delayed channel, which is not allowed "
                                 "for a robust design")
        self.space = DesignSpace.from_names(base, list(tune), bounds=bounds,
                                            g_bounds=DEFAULT_G_BOUNDS if g_bounds is None else g_bounds,
                                            tau_bounds=DEFAULT_TAU_BOUNDS if tau_bounds is None else tau_bounds,
                                            option=option, bounds_option=bounds_option)
        self.names = self.space.names
        delays = [c for c in study.controllers if c.kind == "delay"]
        self.spec = delays[0] if delays else None
        names = base.channel_names
        gains0 = np.array([c.gain for c in base.channels], dtype=float)
        delays0 = np.array([c.delay for c in base.channels], dtype=float)
        #: A controller factor on one of the controller's parameters -> the tuned column it drifts.
        self._drift_columns: dict[str, int] = {}
        several = self.spec is not None and bool(self.spec.channels)
        if several:
            # the controller's own design: the channels it names, the others inactive (as in the table)
            gains0 = np.zeros(len(base.channels))
            for channel in self.spec.channels:
                j = names.index(channel)
                gains0[j], delays0[j] = self.spec.value(f"g_{channel}"), self.spec.value(f"tau_{channel}")
                self._drift_columns.update({f"{key}_{channel}": self.names.index(f"{key}_{channel}")
                                            for key in ("g", "tau") if f"{key}_{channel}" in self.names})
        elif self.spec is not None:
            j = names.index(self.spec.channel or base.channels[0].name)
            gains0[j], delays0[j] = self.spec.value("g"), self.spec.value("tau")
            self._drift_columns = {key: self.names.index(f"{key}_{names[j]}") for key in ("g", "tau")
                                   if f"{key}_{names[j]}" in self.names}
        #: The study's own design on the tuned variables: the model's channel values, with its
        #: delay controller's g and tau on that controller's channel (a controller that sets
        #: several channels: its channels' values, the others at gain 0).
        self.start = np.array([(gains0 if v.kind == "gain" else delays0)[names.index(v.channel)]
                               for v in self.space.variables])
        # the untuned channels: the model's values, or those of a controller that sets several
        # channels (with the member's factors on them, as in the study's table)
        fixed = (np.array([c.gain for c in base.channels], dtype=float),
                 np.array([c.delay for c in base.channels], dtype=float))
        self.evaluators: list = []
        self.member_indices: list[int] = []
        self.invalid: list[tuple[int, str]] = []
        self._member_values = {}
        for member in study_members(study):
            try:
                plant = member_plant(study, member, base)
                plant = _with_loop(plant, *(_controller_settings(study, member, self.spec, plant) if several
                                            else fixed))
                road, speed = _road(study, member)
                measurement = SpectralMeasurement(road=road, speed=speed, spectrum=study.spectrum)
            except ParameterError as exc:
                self.invalid.append((member.index, str(exc)))
                continue
            if self.violation_probability is not None and getattr(road, "kind", None) == "random":
                # a road the rule refuses (too few lines to be Gaussian) is refused, not left out
                measurement = SpectralMeasurement(road=road, speed=speed, spectrum=study.spectrum,
                                                  peak=ExceedanceBound(self.violation_probability, self.window))
            self.evaluators.append(Evaluator(space=DesignSpace(plant=plant, variables=self.space.variables),
                                                    measurement=measurement))
            self.member_indices.append(member.index)
            self._member_values[member.index] = member
        if not self.evaluators:
            raise ParameterError(f"{study.name}: every member of the population is invalid, which is not allowed "
                                 f"for a robust design (first: {self.invalid[0][1]})")
        self.evaluations = 0

    @property
    def bounds(self) -> np.ndarray:
        return self.space.bounds

    def _positions(self, member_index: int, x: np.ndarray) -> np.ndarray:
        """The member's positions: its controller factors applied to the drifting channel."""
        if self.spec is None or not self._drift_columns:
            return x
        member = self._member_values[member_index]
        relative = {f.name for f in self.study.factors if f.relative}
        x = x.copy()
        for key, column in self._drift_columns.items():
            name = f"{self.spec.label}.{key}"
            given = member.value(name)
            if given is not None:
                x[:, column] = x[:, column] * float(given) if name in relative else float(given)
        return x

    def evaluate(self, x) -> tuple[np.ndarray, list[list[list[str]]]]:
        """(J of every member for each position, shape (p, n_members), ``inf`` where the
        design is unstable or outside a constraint there; per position and member the
        violated constraints)."""
        x = np.atleast_2d(check_array("x", x))
        if x.ndim != 2 or x.shape[1] != len(self.names):
            raise ParameterError(f"swarm has shape {x.shape}, which is not allowed: must be (particles, "
                                 f"{len(self.names)}) with columns {', '.join(self.names)}")
        out = np.full((x.shape[0], len(self.evaluators)), math.inf)
        violated = [[[] for _ in self.evaluators] for _ in range(x.shape[0])]
        for column, (index, ev) in enumerate(zip(self.member_indices, self.evaluators)):
            evaluation = ev.evaluate(self._positions(index, x))
            out[:, column] = np.where(evaluation.feasible, evaluation.objective, math.inf)
            for i in range(x.shape[0]):
                violated[i][column] = list(evaluation.violated[i])
        self.evaluations += x.shape[0]
        return out, violated

    def objectives(self, x) -> np.ndarray:
        return self.evaluate(x)[0]

    def ratios(self, x) -> dict[str, np.ndarray]:
        """Each objective output's RMS over the member's passive RMS at one design `x` (d,),
        shape (n_members,) per output; ``inf`` where unstable."""
        x = check_array("x", x, ndim=1).reshape(1, -1)
        out: dict[str, np.ndarray] = {}
        for column, (index, ev) in enumerate(zip(self.member_indices, self.evaluators)):
            evaluation = ev.evaluate(self._positions(index, x))
            for k, v in evaluation.ratios.items():
                out.setdefault(k, np.full(len(self.evaluators), math.inf))[column] = float(np.asarray(v)[0])
        return out

    def factor_values(self) -> list[dict]:
        return [dict(self._member_values[i].values) for i in self.member_indices]

    def __call__(self, swarm) -> np.ndarray:
        """Costs of a swarm of positions (p, d): the criterion over the members."""
        return self.criterion.aggregate(self.objectives(swarm))

    def probabilities(self, x) -> list:
        """Per member at one design `x` (d,): each peak constraint's probability of violation
        in the window (None where the loop is unstable or the member's road keeps the line
        bound)."""
        x = check_array("x", x, ndim=1).reshape(1, -1)
        out = []
        for index, ev in zip(self.member_indices, self.evaluators):
            positions = self._positions(index, x)
            gains, delays = ev.space.channel_values(positions)
            screen = ev.screen(gains, delays)[0]
            limits = {c.output: c.limit for c in ev.objective.constraints if c.kind == "peak"}
            found = (ev.measurement.exceedance(ev.plant, gains, delays, limits=limits)
                     if screen is not None and screen.stable else None)
            out.append(None if found is None else
                       {c.name: float(found[c.output][0]) for c in ev.objective.constraints if c.kind == "peak"})
        return out

    def summary(self, x) -> "PopulationSummary":
        """The population's objectives at one design `x` (d,)."""
        x = check_array("x", x, ndim=1).reshape(1, -1)
        values, violated = self.evaluate(x)
        extra = {}
        if self.violation_probability is not None:
            extra = {"probabilities": self.probabilities(x[0]), "violation_probability": self.violation_probability,
                     "window": self.window}
        return PopulationSummary.of(math.nan, math.nan, values[0], criterion=self.criterion,
                                    members=self.member_indices, design=dict(zip(self.names, x[0].tolist())),
                                    violated=violated[0], **extra)


@dataclass(frozen=True, eq=False)
class PopulationSummary:
    """One design on the population: each member's J and their mean, quantiles and worst.

    Attributes
    ----------
    g, tau : float
        Gain (N/m) and delay (s) of the design (before the members' controller factors).
    objectives : ndarray, shape (n_members,)
        J of each member (``inf``: its loop is unstable).
    members : list of int
        The members' indices in the study.
    cost : float
        The criterion's value (``inf`` when a member is unstable).
    design : dict or None
        Several channels: the tuned variables (``g_front``, ``tau_front``, ...); g and tau
        are then NaN.
    violated : list of list of str or None
        Several channels, or one with a violation probability: per member, the constraints
        its loop violates (``stable``, ``front_suspension_deflection_travel``, ...; empty
        where feasible).
    probabilities : list of (dict or None) or None
        With a violation probability: per member, each travel and lift-off constraint's
        probability of violation in the window (None where the loop is unstable).
    violation_probability : float or None
        The stated probability the constraints are held to.
    window : float or None
        The window T of the probabilities, s.
    """

    g: float
    tau: float
    objectives: np.ndarray
    members: list
    cost: float
    criterion: RobustCriterion
    design: dict | None = None
    violated: list | None = None
    probabilities: list | None = None
    violation_probability: float | None = None
    window: float | None = None

    @classmethod
    def of(cls, g, tau, values, *, criterion: RobustCriterion, members, design=None, violated=None,
           probabilities=None, violation_probability=None, window=None) -> "PopulationSummary":
        values = np.asarray(values, dtype=float)
        return cls(g=float(g), tau=float(tau), objectives=values, members=list(members),
                   cost=float(criterion.aggregate(values[None, :])[0]), criterion=criterion,
                   design=None if design is None else dict(design), violated=violated,
                   probabilities=probabilities, violation_probability=violation_probability, window=window)

    @property
    def largest_probability(self) -> float | None:
        """The largest probability of violation over the members whose loop is stable."""
        if self.probabilities is None:
            return None
        # NaN: a quadrature that did not settle (listed in `violated`)
        values = [v for row in self.probabilities if row for v in row.values() if not math.isnan(v)]
        return float(max(values)) if values else None

    @property
    def unstable(self) -> int:
        return int(np.sum(~np.isfinite(self.objectives)))

    @property
    def mean(self) -> float:
        return float(np.mean(self.objectives)) if self.unstable == 0 else math.inf

    @property
    def worst(self) -> float:
        return float(np.max(self.objectives))

    def quantile(self, level: float) -> float:
        return float(np.quantile(self.objectives, level)) if self.unstable == 0 else math.inf

    def to_dict(self) -> dict[str, object]:
        def num(x):
            return None if not math.isfinite(x) else float(x)

        extra = {} if self.design is None else {"design": self.design}
        if self.violated is not None:
            extra["violated"] = self.violated
        if self.violation_probability is not None:
            extra.update(violation_probability=self.violation_probability, window_s=self.window,
                         largest_probability=self.largest_probability,
                         probabilities=[None if row is None else {k: num(v) for k, v in row.items()}
                                        for row in self.probabilities])
        return {"g": num(self.g), "tau": num(self.tau), **extra, "criterion": self.criterion.name,
                "cost": num(self.cost), "unstable": self.unstable, "mean": num(self.mean), "q50": num(self.quantile(0.5)),
                "q90": num(self.quantile(0.9)), "worst": num(self.worst),
                "objectives": [num(x) for x in self.objectives], "members": self.members}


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


def check_population_budget(study: Study, *, particles, iterations,
                            names: tuple[str, str, str] = ("particles", "iterations", "study")) -> int:
    """Refuse, before any member is built, a robust search whose work exceeds the limits.

    A robust design evaluates every member at every particle of every iteration:
    ``particles x iterations x members`` evaluations, at most
    :data:`~tdsuspension.limits.MAX_EVALUATIONS` (as one optimiser run's).

    Parameters
    ----------
    study : Study
    particles, iterations : int
    names : (str, str, str)
        How the swarm size, the iterations and the study are named in messages (the
        command line's ``--particles``, ``--iterations``, ``--population``).

    Returns
    -------
    int
        The number of evaluations.

    Raises
    ------
    ParameterError
        Naming the options and the estimate.
    """
    if not isinstance(study, Study):
        raise ParameterError(f"{names[2]} = {study!r} is not allowed: must be a Study", parameter=names[2],
                             value=study)
    particles = check_real(names[0], particles, integer=True, low=1, high=MAX_PARTICLES)
    iterations = check_real(names[1], iterations, integer=True, low=1, high=MAX_ITERATIONS)
    n = member_count(study)
    evaluations = particles * iterations * n
    if evaluations > MAX_EVALUATIONS:
        raise ParameterError(
            f"{names[0]} x {names[1]} x members = {particles} x {iterations} x {n} = {evaluations:.3g} evaluations "
            f"is not allowed: a robust design evaluates every member at every particle of every iteration, at most "
            f"{MAX_EVALUATIONS:g} in all (tdsuspension.limits.MAX_EVALUATIONS); lower {names[0]}, {names[1]} or the "
            f"members of {study.name!r} (its samples and grids)", parameter=names[0], value=particles)
    return evaluations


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
