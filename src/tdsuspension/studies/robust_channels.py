"""The robust design of several delayed channels: :class:`~tdsuspension.studies.robust.PopulationObjective`
with ``tune``, every member one :class:`tdsuspension.optimize.Evaluator` (``docs/studies.md``)."""

from __future__ import annotations

import math

import numpy as np

from .._validation import check_array
from ..errors import ParameterError
from .cases import members as study_members
from .robust_criteria import PopulationSummary, RobustCriterion, check_violation_probability, exposure_window
from .spec import Study

__all__ = []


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
