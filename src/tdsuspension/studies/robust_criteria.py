"""How a robust design scores a population: the criteria (mean, quantile, worst case), the
probability of violation, the exposure window, the search budget and one design's summary
over the population (``docs/studies.md``)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validation import check_choice, check_real
from ..errors import ParameterError
from ..limits import MAX_EVALUATIONS, MAX_ITERATIONS, MAX_PARTICLES
from .cases import member_count
from .spec import Study

__all__ = ["CRITERIA", "RobustCriterion", "PopulationSummary", "check_violation_probability", "exposure_window",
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
