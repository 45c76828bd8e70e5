"""Design with several delayed channels: tune any subset of the channels' ``(g_j, tau_j)``.

A :class:`DesignSpace` names the tuned variables (``g_front``, ``tau_rear``, ...) with
their bounds; the channels' other gains and delays stay at the plant's values. A
:class:`ChannelEvaluator` screens every particle by the several-delay stability verdict
(:func:`screen_stability`) and measures the stable ones with a strategy:
:class:`SpectralMeasurement` (exact steady state of a sum-of-sinusoids road, every channel
in :func:`~tdsuspension.frequency.transfer_function`) or :class:`TimeMeasurement`
(batched :func:`~tdsuspension.simulation.simulate`). :func:`optimize_channels` runs
the optimiser of :data:`~tdsuspension.optimize.baselines.METHODS` on the design space.

The screen and its methods: ``docs/stability.md``; the evaluators: ``docs/objective.md``.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .._validation import check_array, check_callable, check_choice, check_flag, check_real
from ..errors import ParameterError
from ..frequency import line_statistics, transfer_function
from ..limits import MAX_DELAY, MAX_GAIN
from ..metrics import RideObjective, weighted_rms_lines
from ..road import Road
from ..stationary import exceedance_level, exceedance_probability, line_spectral_moments
from .baselines import METHODS
from .feedback import DEFAULT_G_BOUNDS, DEFAULT_TAU_BOUNDS
from .objective import (DEFAULT_SPECTRUM, BandQuadrature, _PlantOutputs, _PlantTerms, band_rms, check_scenario,
                        check_spectrum,
                        check_time_window, has_band_spectrum, measure_outputs, ride_constraints, window_statistics)
from .polish import Archive, PolishResult, polish as polish_search
from .result import OptimizationResult

__all__ = ["TunedVariable", "DesignSpace", "LineBound", "ExceedanceBound", "PEAK_RULES", "SpectralMeasurement",
           "TimeMeasurement", "ChannelEvaluation", "ChannelEvaluator", "make_channel_evaluator",
           "ChannelOptimization", "optimize_channels", "tunable_variables"]

#: The kinds of tuned variable, by their prefix in a name such as ``g_front``.
KINDS = {"g": "gain", "tau": "delay"}


def tunable_variables(plant) -> tuple[str, ...]:
    """``g_NAME`` and ``tau_NAME`` for every channel of `plant`."""
    return tuple(f"{kind}_{c.name}" for c in plant.channels for kind in KINDS)


@dataclass(frozen=True)
class TunedVariable:
    """One tuned parameter: the gain (N/m, N s/m for a velocity sensor) or the delay (s)
    of a channel, within ``[low, high]``."""

    name: str
    channel: str
    kind: str
    low: float
    high: float

    def to_dict(self) -> dict[str, object]:
        return {"name": self.name, "channel": self.channel, "kind": self.kind, "bounds": [self.low, self.high]}


def _check_bounds(name: str, option: str, kind: str, low: float, high: float, *,
                  shown: str | None = None) -> tuple[float, float]:
    """``(low, high)`` of the variable `name`, refused under `shown` (default
    ``option[name] = (low, high)``) with ``parameter=option`` and ``value={name: (low, high)}``."""
    low, high = float(low), float(high)
    subject = shown if shown is not None else f"{option}[{name!r}] = {(low, high)!r}"
    problem = None
    if not (np.isfinite(low) and np.isfinite(high)) or not high > low:
        problem = "must have finite ends, low < high"
    elif kind == "delay" and (low < 0 or high > MAX_DELAY):
        problem = f"delays must be within [0, {MAX_DELAY:g}] s"
    elif kind == "gain" and max(abs(low), abs(high)) > MAX_GAIN:
        problem = f"gains must be within +-{MAX_GAIN:g} (see tdsuspension.limits)"
    if problem is not None:
        raise ParameterError(f"{subject} is not allowed: {problem}", parameter=option, value={name: (low, high)})
    return low, high


@dataclass(frozen=True, eq=False)
class DesignSpace:
    """The tuned variables of a plant's channels; the others keep the plant's values.

    Attributes
    ----------
    plant : Plant
        Gives the fixed gains and delays.
    variables : tuple of TunedVariable
    """

    plant: object = field(repr=False)
    variables: tuple

    @classmethod
    def from_names(cls, plant, tune, *, bounds=None, g_bounds=DEFAULT_G_BOUNDS, tau_bounds=DEFAULT_TAU_BOUNDS,
                   option: str = "tune", bounds_option: str = "bounds") -> "DesignSpace":
        """The space of the variables named in `tune` (e.g. ``("g_front", "tau_front")``).

        Parameters
        ----------
        plant : Plant
        tune : sequence of str
            ``g_NAME`` / ``tau_NAME`` of the plant's channels, each at most once.
        bounds : dict of str -> (float, float), optional
            Bounds by variable name; default `g_bounds` for a gain, `tau_bounds` for a delay.
        g_bounds, tau_bounds : (float, float)
            Default ranges, N/m (N s/m) and s.
        option, bounds_option : str
            How the caller names `tune` and `bounds` in a refusal (e.g. ``--tune``).
        """
        allowed = tunable_variables(plant)
        names = [tune] if isinstance(tune, str) else list(tune)
        if not any(names):
            raise ParameterError(f"{option} = {names!r} is not allowed: name at least one of "
                                 f"{', '.join(allowed)}", parameter=option, value=tune)
        bounds = dict(bounds or {})
        for name in names:
            if name not in allowed:
                raise ParameterError(f"{option} = {names!r} is not allowed: model {plant.name!r} has no variable "
                                     f"{name!r} (its variables: {', '.join(allowed)})", parameter=option,
                                     value=tune)
        if len(set(names)) != len(names):
            twice = next(n for n in names if names.count(n) > 1)
            raise ParameterError(f"{option} = {names!r} is not allowed: {twice} is given twice",
                                 parameter=option, value=tune)
        for name, value in bounds.items():
            if name not in names:
                raise ParameterError(f"{bounds_option}[{name!r}] = {value!r} is not allowed: {name} is not "
                                     f"tuned (tuned: {', '.join(names)})", parameter=bounds_option,
                                     value={name: value})
        variables = []
        for name in names:
            prefix, _, channel = name.partition("_")
            kind = KINDS[prefix]
            if name in bounds:
                low, high = _check_bounds(name, bounds_option, kind, *bounds[name])
            else:
                # the default box of every gain or every delay, refused under its own name
                default = "g_bounds" if kind == "gain" else "tau_bounds"
                low, high = g_bounds if kind == "gain" else tau_bounds
                low, high = _check_bounds(name, default, kind, low, high,
                                          shown=f"{default} = {[float(low), float(high)]!r}")
            variables.append(TunedVariable(name, channel, kind, low, high))
        return cls(plant=plant, variables=tuple(variables))

    @classmethod
    def fixed(cls, plant) -> "DesignSpace":
        """No tuned variable: every channel at the plant's gain and delay (positions of shape (p, 0))."""
        return cls(plant=plant, variables=())

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.variables)

    @property
    def bounds(self) -> np.ndarray:
        """shape (d, 2): ``[low, high]`` per variable."""
        return np.array([[v.low, v.high] for v in self.variables], dtype=float)

    @property
    def tuned_delays(self) -> np.ndarray:
        """bool, shape (d,): which variables are delays."""
        return np.array([v.kind == "delay" for v in self.variables], dtype=bool)

    def channel_values(self, x) -> tuple[np.ndarray, np.ndarray]:
        """Every channel's gains and delays, each shape (p, n_channels), for positions `x` (p, d)."""
        x = check_array("x", x, ndim=2)
        if x.shape[1] != len(self.variables):
            raise ParameterError(f"x has shape {x.shape}, which is not allowed: must be (particles, "
                                 f"{len(self.variables)}) with columns {', '.join(self.names)}")
        names = self.plant.channel_names
        gains = np.tile([c.gain for c in self.plant.channels], (x.shape[0], 1)).astype(float)
        delays = np.tile([c.delay for c in self.plant.channels], (x.shape[0], 1)).astype(float)
        for i, v in enumerate(self.variables):
            (gains if v.kind == "gain" else delays)[:, names.index(v.channel)] = x[:, i]
        return gains, delays

    def to_dict(self) -> dict[str, object]:
        return {"tuned": list(self.names), "bounds": {v.name: [v.low, v.high] for v in self.variables}}


# ---------------------------------------------------------------------------------------
# peak rules of the spectral measurement
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class LineBound:
    """The deterministic peak of a steady state to a sum of sinusoids: ``sum_i a_i |H(w_i)|``
    (exact for one line, attained for rationally independent frequencies; far above what a
    finite window of a random road of many lines reaches)."""

    name = "line-bound"

    def check(self, road) -> None:
        """Any sum of sinusoids."""

    def levels(self, h: dict, lines) -> dict:
        return line_statistics(h, lines.amplitude, lines.phase, lines.omega)[1]

    def to_dict(self) -> dict[str, object]:
        return {"rule": self.name}


#: Fewest lines of a random road taken as Gaussian: a sum of N random-phase sinusoids of
#: equal amplitude has the excess kurtosis -1.5 / N.
MIN_GAUSSIAN_LINES = 20


@dataclass(frozen=True)
class ExceedanceBound:
    """A peak constraint with a stated probability of violation on a random road.

    The steady state to many lines with independent random phases is (asymptotically) a
    stationary Gaussian process; its level exceeded by ``|x|`` with `probability` in
    `duration` (Rice's crossing rate, Poisson crossings:
    :func:`tdsuspension.stationary.exceedance_level`) is the peak a limit is compared with,
    so ``peak <= limit`` if and only if ``P(|x| > limit within duration) <= probability``.

    Parameters
    ----------
    probability : float
        0 < P < 1.
    duration : float
        The exposure window T, s.
    """

    probability: float
    duration: float

    name = "exceedance"

    def __post_init__(self) -> None:
        p = self.probability
        if isinstance(p, bool) or not isinstance(p, (int, float)) or not 0 < p < 1:
            raise ParameterError(f"probability = {p!r} is not allowed: must be a probability, 0 < P < 1",
                                 parameter="probability", value=p)
        object.__setattr__(self, "probability", float(p))
        object.__setattr__(self, "duration", float(check_real("duration", self.duration, positive=True)))

    def check(self, road) -> None:
        """A random road of at least :data:`MIN_GAUSSIAN_LINES` lines."""
        if getattr(road, "kind", None) != "random" or road.sinusoids().omega.size < MIN_GAUSSIAN_LINES:
            raise ParameterError(f"peak rule {self.name!r} is not allowed on road {getattr(road, 'kind', road)!r}: "
                                 f"only a random road of at least {MIN_GAUSSIAN_LINES} lines is Gaussian; a "
                                 "harmonic road or a few lines keep the line bound")

    def moments(self, h: dict, lines) -> tuple[dict, dict]:
        return line_spectral_moments(h, lines.amplitude, lines.omega)

    def levels(self, h: dict, lines) -> dict:
        lambda_0, lambda_2 = self.moments(h, lines)
        return {k: exceedance_level(lambda_0[k], lambda_2[k], self.probability, self.duration) for k in h}

    def probabilities(self, h: dict, lines, limits: dict) -> dict:
        """``P(|x| > limit within duration)`` per output of `limits` (name -> level)."""
        lambda_0, lambda_2 = self.moments({k: h[k] for k in limits}, lines)
        return {k: exceedance_probability(lambda_0[k], lambda_2[k], b, self.duration) for k, b in limits.items()}

    def to_dict(self) -> dict[str, object]:
        return {"rule": self.name, "probability": self.probability, "duration": self.duration}


#: The peak rules of :class:`SpectralMeasurement`, by name.
PEAK_RULES = {"line-bound": LineBound, "exceedance": ExceedanceBound}


# ---------------------------------------------------------------------------------------
# measurement strategies
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False, kw_only=True)
class SpectralMeasurement:
    """The exact steady state of a sum-of-sinusoids road, every channel's gain and delay
    in the closed loop (:func:`~tdsuspension.frequency.transfer_function`); peaks by
    the `peak` rule: the bound ``sum_i a_i |H(w_i)|`` (:class:`LineBound`, exact for one
    line), or on a random road the level exceeded with a stated probability in a window
    (:class:`ExceedanceBound`).

    Parameters
    ----------
    road : Road
        A sum of sinusoids.
    speed : float, optional
        m/s, for the wheelbase delays.
    peak : LineBound or ExceedanceBound
    spectrum : {"continuous", "lines"}
        On a random road, the RMS from its continuous spectrum (the PSD integrated) or from
        the realisation's lines (:data:`~tdsuspension.optimize.objective.SPECTRA`, default
        ``DEFAULT_SPECTRUM``); the peak rules and ``a_w`` read the lines either way.
    """

    road: Road
    speed: float | None = None
    peak: object = field(default_factory=LineBound)
    spectrum: str = DEFAULT_SPECTRUM

    name = "spectral"
    #: Particles per batched transfer function (bounds the memory).
    chunk = 64

    def __post_init__(self) -> None:
        if not isinstance(self.road, Road):
            raise ParameterError(f"road = {self.road!r} is not allowed: must be a Road")
        if not self.road.has_spectrum:
            raise ParameterError(f"road = {self.road!r} is not allowed for the spectral evaluator: only sums "
                                 "of sinusoids (harmonic, multisine, random)")
        if not isinstance(self.peak, tuple(PEAK_RULES.values())):
            raise ParameterError(f"peak = {self.peak!r} is not allowed: must be a LineBound or an ExceedanceBound")
        self.peak.check(self.road)
        check_spectrum(self.spectrum)
        object.__setattr__(self, "_quadratures", {})

    def _band_rms(self, plant, gains, delays, outputs) -> dict:
        """The continuous spectrum's RMS: where at most one channel has a gain in the batch,
        that channel's :class:`~tdsuspension.optimize.objective.BandQuadrature` (kept per plant,
        channel and outputs), else :func:`~tdsuspension.optimize.objective.band_rms`."""
        active = np.flatnonzero(np.any(gains != 0, axis=0))
        if active.size > 1:
            return band_rms(plant, self.road, gains, delays, outputs=outputs, speed=self.speed)
        j = int(active[0]) if active.size else 0
        key = (id(plant), j, tuple(outputs))
        if key not in self._quadratures:
            self._quadratures[key] = (plant, BandQuadrature(plant, self.road, channel=plant.channel_names[j],
                                                            outputs=outputs, speed=self.speed))
        return self._quadratures[key][1].rms(gains[:, j], delays[:, j])

    @property
    def window(self) -> dict:
        if isinstance(self.peak, LineBound):
            return {"kind": "stationary"}
        return {"kind": "stationary", "peaks": self.peak.to_dict()}

    @cached_property
    def lines(self):
        return self.road.sinusoids()

    def exceedance(self, plant, gains, delays, *, limits: dict) -> dict | None:
        """``P(|x| > limit within the window)`` per output of `limits` for gains and delays of
        shape (p, n_channels), stable loops; None under the line bound (no probability)."""
        if not isinstance(self.peak, ExceedanceBound):
            return None
        lines = self.lines
        h = transfer_function(plant, lines.omega, outputs=list(limits), gains=gains, delays=delays,
                              speed=self.speed)
        return self.peak.probabilities(h, lines, limits)

    def measure(self, plant, gains, delays, *, outputs, comfort):
        """(rms, peaks, a_w) for gains and delays of shape (p, n_channels)."""
        lines = self.lines
        p = gains.shape[0]
        rms_values = {k: np.empty(p) for k in outputs}
        peaks = {k: np.empty(p) for k in outputs}
        a_w = np.empty(p)
        for start in range(0, p, self.chunk):
            part = slice(start, start + self.chunk)
            h = transfer_function(plant, lines.omega, outputs=outputs, gains=gains[part],
                                  delays=delays[part], speed=self.speed)
            if self.spectrum == "continuous" and has_band_spectrum(self.road):
                r = self._band_rms(plant, gains[part], delays[part], outputs)
            else:
                r, _ = line_statistics(h, lines.amplitude, lines.phase, lines.omega)
            b = self.peak.levels(h, lines)
            for k in outputs:
                rms_values[k][part], peaks[k][part] = r[k], b[k]
            a_w[part] = weighted_rms_lines(h[comfort], lines.amplitude, lines.phase, lines.omega)
        return rms_values, peaks, a_w


@dataclass(frozen=True, eq=False, kw_only=True)
class TimeMeasurement:
    """Batched simulations of every channel (:func:`~tdsuspension.simulation.simulate`),
    RMS and peaks over ``settle <= t <= duration``.

    Parameters
    ----------
    road : Road
    duration, settle, dt : float
        s (``0 <= settle < duration``).
    speed : float, optional
    hold : {"linear", "cubic"}
    """

    road: Road
    duration: float
    settle: float
    dt: float = 1e-3
    speed: float | None = None
    hold: str = "linear"

    name = "time"
    chunk = 256

    def __post_init__(self) -> None:
        if not isinstance(self.road, Road):
            raise ParameterError(f"road = {self.road!r} is not allowed: must be a Road")
        check_time_window(self)

    @property
    def window(self) -> dict:
        return {"kind": "time", "settle": self.settle, "until": self.duration, "dt": self.dt}

    def measure(self, plant, gains, delays, *, outputs, comfort):
        return window_statistics(plant, self.road, gains=gains, delays=delays, outputs=outputs,
                                 comfort_output=comfort, duration=self.duration, settle=self.settle, dt=self.dt,
                                 speed=self.speed, hold=self.hold, chunk=self.chunk)


#: Measurement strategies by evaluator name.
MEASUREMENTS = {"spectral": SpectralMeasurement, "time": TimeMeasurement}


# ---------------------------------------------------------------------------------------
# the evaluation and the evaluator
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class ChannelEvaluation(_PlantTerms):
    """The plant's objective and constraints for a swarm of designs of several channels.

    Attributes
    ----------
    model : str
    channels : tuple of str
    tuned : tuple of str
    x : ndarray, shape (p, d)
        The tuned variables.
    gains, delays : ndarray, shape (p, n_channels)
        Every channel's gain and delay (s).
    objective, cost : ndarray, shape (p,)
    feasible : ndarray of bool, shape (p,)
    rms, peaks, ratios : dict of str -> ndarray, shape (p,)
    passive_rms : dict of str -> float
    constraints : dict of str -> ndarray of bool
        ``tau_positive`` (every tuned delay > 0), ``stable`` and the plant's ride constraints.
    stability : list of LoopVerdict
        Per particle (:class:`~tdsuspension.stability.screen.LoopVerdict`; None where a delay
        is negative: not analysed).
    objective_definition : RideObjective
    comfort : dict
        ``output``, ``a_w`` (m/s^2, shape (p,)), ``passive_a_w``.
    evaluator : str
    window : dict
    """

    model: str
    channels: tuple
    tuned: tuple
    x: np.ndarray
    gains: np.ndarray
    delays: np.ndarray
    objective: np.ndarray
    cost: np.ndarray
    feasible: np.ndarray
    rms: dict
    peaks: dict
    passive_rms: dict
    ratios: dict
    constraints: dict
    stability: list
    objective_definition: RideObjective
    comfort: dict
    evaluator: str
    window: dict
    spectrum: str | None = None

    @property
    def n_particles(self) -> int:
        return int(self.x.shape[0])

    def to_dict(self, particle: int = 0) -> dict[str, object]:
        """JSON-ready values of one particle."""
        i = check_real("particle", particle, integer=True, low=-self.n_particles, high=self.n_particles - 1)
        i %= self.n_particles
        pick = lambda v: np.asarray(v)[i].item()  # noqa: E731
        screen = self.stability[i]
        return {"evaluator": self.evaluator, "spectrum": self.spectrum, "model": self.model,
                "channels": {name: {"g": float(self.gains[i, j]), "tau": float(self.delays[i, j])}
                             for j, name in enumerate(self.channels)},
                "tuned": {name: float(self.x[i, k]) for k, name in enumerate(self.tuned)},
                **self._measured_dict(pick, self.violated[i]),
                "stability": None if screen is None else screen.to_dict()}


@dataclass(frozen=True, eq=False, kw_only=True)
class ChannelEvaluator(_PlantOutputs):
    """The plant's declared objective on a :class:`DesignSpace`, for a swarm of shape (p, d).

    Every particle is screened by :func:`~tdsuspension.stability.screen_loops` first (what
    it reuses cached per evaluator); unstable particles and those with a tuned delay ``<= 0``
    are never measured.

    Parameters
    ----------
    space : DesignSpace
    measurement : SpectralMeasurement or TimeMeasurement
    """

    space: DesignSpace
    measurement: object

    def __post_init__(self) -> None:
        from ..plant import Plant

        if not isinstance(self.space, DesignSpace) or not isinstance(self.space.plant, Plant):
            raise ParameterError("space is not allowed: must be a DesignSpace of a Plant")
        if not isinstance(self.measurement, tuple(MEASUREMENTS.values())):
            raise ParameterError(f"measurement = {self.measurement!r} is not allowed: must be a "
                                 "SpectralMeasurement or a TimeMeasurement")
        from ..stability.screen import ScreenCache

        object.__setattr__(self, "_screen_cache", ScreenCache())

    @property
    def plant(self):
        return self.space.plant

    @property
    def name(self) -> str:
        return self.measurement.name

    @cached_property
    def _passive(self):
        k = len(self.plant.channels)
        return self.measurement.measure(self.plant, np.zeros((1, k)), np.zeros((1, k)), outputs=self._outputs,
                                        comfort=self.comfort_output)

    @property
    def passive_rms(self) -> dict[str, float]:
        return {k: float(v[0]) for k, v in self._passive[0].items()}

    def screen(self, gains: np.ndarray, delays: np.ndarray) -> list:
        """:class:`~tdsuspension.stability.screen.LoopVerdict` per particle (None where a
        delay is negative)."""
        from ..stability.screen import screen_loops

        verdicts = screen_loops(self.plant, gains, delays, cache=self._screen_cache)
        return [None if np.any(t_row < 0) else verdicts.verdict(i) for i, t_row in enumerate(delays)]

    def evaluate(self, x) -> ChannelEvaluation:
        """J, RMS values, peaks, the stability verdict and every constraint for positions `x` (p, d)."""
        x = np.atleast_2d(check_array("x", x, ndim=None)).astype(float)
        gains, delays = self.space.channel_values(x)
        tuned_delays = x[:, self.space.tuned_delays]
        tau_ok = np.all(tuned_delays > 0, axis=1) & np.all(delays >= 0, axis=1)
        screens = self.screen(gains, delays)
        stable = np.array([s is not None and s.stable for s in screens], dtype=bool)
        measured = tau_ok & stable
        rms_values, peaks, a_w = measure_outputs(
            self.objective.outputs, measured,
            measure=lambda: self.measurement.measure(self.plant, gains[measured], delays[measured],
                                                     outputs=self._outputs, comfort=self.comfort_output))
        passive = self.passive_rms
        ride, objective, constraints, feasible = ride_constraints(self.objective, rms_values, passive, peaks,
                                                                  measured=measured, tau_ok=tau_ok, stable=stable)
        comfort = {"output": self.comfort_output, "a_w": a_w, "passive_a_w": float(self._passive[2][0])}
        return ChannelEvaluation(model=self.plant.name, channels=self.plant.channel_names, tuned=self.space.names,
                                 x=x, gains=gains, delays=delays, objective=objective,
                                 cost=np.where(feasible, objective, np.inf), feasible=feasible, rms=rms_values,
                                 peaks=peaks, passive_rms=passive, ratios=ride.ratios, constraints=constraints,
                                 stability=screens, objective_definition=self.objective, comfort=comfort,
                                 evaluator=self.name, window=dict(self.measurement.window),
                                 spectrum=getattr(self.measurement, "spectrum", None))

    def __call__(self, swarm) -> np.ndarray:
        """Costs of a swarm of shape (p, d); ``+inf`` where infeasible."""
        return self.evaluate(check_array("swarm", swarm, ndim=2)).cost


def make_channel_evaluator(scenario, *, plant, tune, bounds=None, evaluator: str = "spectral",
                           g_bounds=DEFAULT_G_BOUNDS, tau_bounds=DEFAULT_TAU_BOUNDS, speed: float | None = None,
                           **options) -> ChannelEvaluator:
    """The evaluator of a scenario on the variables `tune` of `plant` (see :meth:`DesignSpace.from_names`).

    Parameters
    ----------
    scenario : Scenario
    plant : Plant
    tune : sequence of str or DesignSpace
        The tuned variables (a DesignSpace as it is: `bounds` and the defaults are unused).
    bounds : dict of str -> (float, float), optional
    evaluator : {"spectral", "time"}
    g_bounds, tau_bounds : (float, float)
        Default ranges of tuned gains and delays.
    speed : float, optional
        m/s.
    **options
        ``dt``, ``hold`` of the time evaluator; ``peak``, ``spectrum`` of the spectral one.
    """
    check_choice("evaluator", evaluator, MEASUREMENTS)
    check_scenario(scenario)
    if isinstance(tune, DesignSpace):
        if tune.plant is not plant:
            raise ParameterError("tune is not allowed: its DesignSpace belongs to another plant")
        space = tune
    else:
        space = DesignSpace.from_names(plant, tune, bounds=bounds, g_bounds=g_bounds, tau_bounds=tau_bounds)
    try:
        if evaluator == "time":
            settings = {"duration": scenario.duration, "settle": scenario.settle, "dt": scenario.dt, **options}
            measurement = TimeMeasurement(road=scenario.road, speed=speed, **settings)
        else:
            measurement = SpectralMeasurement(road=scenario.road, speed=speed, **options)
    except TypeError as exc:
        raise ParameterError(f"an option of the {evaluator} evaluator is not allowed: {exc}") from None
    return ChannelEvaluator(space=space, measurement=measurement)


# ---------------------------------------------------------------------------------------
# the optimiser
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class ChannelOptimization:
    """Outcome of :func:`optimize_channels`: the best design, its evaluation and the search."""

    scenario: str
    space: DesignSpace
    x: np.ndarray
    evaluation: ChannelEvaluation
    search: OptimizationResult
    seconds: float
    polish: PolishResult | None = None

    @property
    def feasible(self) -> bool:
        return bool(self.evaluation.feasible[0])

    @property
    def objective(self) -> float:
        return float(self.evaluation.objective[0])

    @property
    def evaluator(self) -> str:
        return self.evaluation.evaluator

    def to_dict(self) -> dict[str, object]:
        ev = self.evaluation.to_dict(0)
        return {
            "scenario": self.scenario, "model": ev["model"], "evaluator": ev["evaluator"],
            "spectrum": ev["spectrum"],
            "method": self.search.method,
            **self.space.to_dict(), "x": {n: float(v) for n, v in zip(self.space.names, self.x)},
            "channels": ev["channels"], "objective": ev["objective"], "terms": ev["terms"],
            "feasible": ev["feasible"],
            **self.search.design_record(self.space.names, polish=self.polish, seconds=self.seconds),
            "evaluation": ev,
        }


def optimize_channels(scenario, *, plant, tune, bounds=None, evaluator: str = "spectral",
                      method: str = "adaptive-pso", particles: int = 40, iterations: int = 100,
                      seed: int | None = 0, g_bounds=DEFAULT_G_BOUNDS, tau_bounds=DEFAULT_TAU_BOUNDS,
                      callback: Callable[[int, float], None] | None = None, polish: bool = True,
                      **options) -> ChannelOptimization:
    """Optimise the variables `tune` of the plant's channels on a scenario's road.

    Parameters
    ----------
    scenario : Scenario
    plant : Plant
        Its channels' gains and delays are the fixed values of the untuned variables.
    tune : sequence of str or DesignSpace
        ``g_NAME`` / ``tau_NAME`` (see :func:`tunable_variables`).
    bounds : dict of str -> (float, float), optional
        Per tuned variable; default `g_bounds` (N/m) or `tau_bounds` (s).
    evaluator : {"spectral", "time"}
    method, particles, iterations, seed, callback, polish
        As in :func:`~tdsuspension.optimize.optimize_feedback`.
    **options
        Of the evaluator (``speed``, ``dt``, ``hold``).

    Returns
    -------
    ChannelOptimization
    """
    started = time.perf_counter()
    check_choice("method", method, METHODS)
    check_callable("callback", callback, optional=True)
    polish = check_flag("polish", polish)
    ev = make_channel_evaluator(scenario, plant=plant, tune=tune, bounds=bounds, evaluator=evaluator,
                                g_bounds=g_bounds, tau_bounds=tau_bounds, **options)
    space = ev.space
    archive = Archive(ev)
    search = METHODS[method](archive, space.bounds, particles=particles, iterations=iterations, seed=seed,
                             callback=callback)
    refined = None
    x_best = search.x
    if polish and search.success:
        refined = polish_search(ev, space.bounds, archive, best_x=search.x, best_cost=search.cost)
        x_best = refined.x
    best = ev.evaluate(np.asarray(x_best, dtype=float)[None, :])
    return ChannelOptimization(scenario=getattr(scenario, "name", "custom"), space=space,
                               x=np.asarray(x_best, dtype=float), evaluation=best, search=search,
                               seconds=time.perf_counter() - started, polish=refined)
