"""The one evaluator of a design: a design space x a measurement strategy, a swarm in, costs out.

An :class:`Evaluator` takes positions of shape (p, d) over the tuned variables of a
:class:`~tdsuspension.optimize.space.DesignSpace`, screens every particle by the exact
stability verdict of its loop (:func:`~tdsuspension.stability.screen_loops`), measures the
stable ones with a strategy of :mod:`.measurement` (the exact steady state of a
sum-of-sinusoids road, or batched simulations) and scores them with one
:class:`~tdsuspension.metrics.RideObjective` (default the plant's declared one). The result
is one :class:`Evaluation` record, whatever the plant, the channels and the strategy. The
paper's ``(g, tau)`` evaluation is the one-channel space :meth:`DesignSpace.feedback` with
the objective :meth:`RideObjective.paper <tdsuspension.metrics.RideObjective.paper>`.
"""

from __future__ import annotations

from collections.abc import Mapping

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .._validation import check_array, check_choice, check_real, refuse
from ..errors import ParameterError
from .._deprecation import moved
from ..metrics import DEFAULT_Z_MAX, OBJECTIVE_CONSTRAINTS, OBJECTIVE_WEIGHTS, RideObjective
from .measurement import DEFAULT_SPECTRUM, MEASUREMENTS, SpectralMeasurement, TimeMeasurement, describe_window
from .space import DEFAULT_G_BOUNDS, DEFAULT_TAU_BOUNDS, DesignSpace

__all__ = ["WEIGHTS", "CONSTRAINTS", "Evaluation", "Evaluator", "make_evaluator", "check_scenario",
           "paper_objective", "feedback_setup", "feedback_evaluator"]

#: The weights mu_1..mu_4 of Eq. (15), in the order of
#: :data:`~tdsuspension.metrics.RIDE_QUANTITIES` (:data:`tdsuspension.metrics.OBJECTIVE_WEIGHTS`).
WEIGHTS = OBJECTIVE_WEIGHTS

#: The feasibility conditions of Eq. (19), in the order they are checked: ``tau > 0``,
#: stability (every characteristic root in Re s < 0), then the ride constraints of
#: :data:`tdsuspension.metrics.OBJECTIVE_CONSTRAINTS`.
CONSTRAINTS = ("tau_positive", "stable") + OBJECTIVE_CONSTRAINTS

#: The peak constraints of the paper's objective and the legacy keys of their peaks.
_PAPER_PEAKS = {"suspension_travel": ("max_suspension_deflection", "z_max"),
                "tire_load": ("max_tire_dynamic_load", "static_load")}


@dataclass(frozen=True, eq=False)
class Evaluation:
    """The objective, its terms and every constraint for a swarm of designs.

    Attributes
    ----------
    model : str
    channels : tuple of str
    tuned : tuple of str
    x : ndarray, shape (p, d)
        The tuned variables.
    gains, delays : ndarray, shape (p, n_channels)
        Every channel's gain (N/m, N s/m for a velocity sensor) and delay (s).
    objective, cost : ndarray, shape (p,)
        J (``inf`` where not measured) and J where feasible, else ``inf``.
    feasible : ndarray of bool, shape (p,)
    rms, peaks, ratios : dict of str -> ndarray, shape (p,)
        By output name (``inf`` where not measured; ratios ``sigma / sigma_passive`` of the
        objective's terms).
    passive_rms : dict of str -> float
        The passive suspension's RMS values on the same road and window.
    constraints : dict of str -> ndarray of bool
        ``tau_positive`` (every tuned delay > 0), ``stable`` and the objective's ride constraints.
    stability : list of LoopVerdict
        Per particle (:class:`~tdsuspension.stability.screen.LoopVerdict`; None where a delay
        is negative: not analysed).
    objective_definition : RideObjective
        The objective actually scored (outputs the road does not excite left out).
    comfort : dict
        ISO 2631-1 at the seat or driver point: ``output``, ``a_w`` (m/s^2, shape (p,)),
        ``passive_a_w``.
    evaluator : str
        ``"spectral"`` or ``"time"``.
    window : dict
        How RMS and peaks were taken (:func:`~tdsuspension.optimize.measurement.describe_window`).
    spectrum : {"continuous", "lines"} or None
        The road spectrum of a spectral evaluation; None for the time domain.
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
    design_channels: tuple = field(default=())

    @property
    def n_particles(self) -> int:
        return int(self.x.shape[0])

    @property
    def channel(self) -> str | None:
        """The one channel with tuned variables (None for zero or several)."""
        return self.design_channels[0] if len(self.design_channels) == 1 else None

    @property
    def g(self) -> np.ndarray:
        """Gains of :attr:`channel`, shape (p,)."""
        return self._of_channel(self.gains)

    @property
    def tau(self) -> np.ndarray:
        """Delays of :attr:`channel`, s, shape (p,)."""
        return self._of_channel(self.delays)

    def _of_channel(self, values) -> np.ndarray:
        name = self.channel if self.channel is not None else (self.channels[0] if len(self.channels) == 1 else None)
        if name is None:
            raise ParameterError("g and tau are not allowed here: the evaluation has several channels (read gains "
                                 "and delays, by channel)")
        return values[:, self.channels.index(name)]

    @property
    def terms(self) -> dict[str, np.ndarray]:
        """The weighted terms ``w_i sigma_i / sigma_i,passive``; they sum to :attr:`objective`."""
        return {k: w * np.asarray(self.ratios[k]) for k, w in self.objective_definition.weights}

    @property
    def weights(self) -> dict[str, float]:
        return dict(self.objective_definition.weights)

    def _peak_of(self, constraint: str):
        found = [c for c in self.objective_definition.constraints if c.name == constraint]
        return (self.peaks[found[0].output], found[0].limit) if found else (None, None)

    @property
    def max_suspension_deflection(self):
        """Peaks of the travel constraint of the paper's objective (m; None without one)."""
        return self._peak_of("suspension_travel")[0]

    @property
    def max_tire_dynamic_load(self):
        """Peaks of the tyre-load constraint of the paper's objective (N; None without one)."""
        return self._peak_of("tire_load")[0]

    @property
    def z_max(self):
        return self._peak_of("suspension_travel")[1]

    @property
    def static_load(self):
        return self._peak_of("tire_load")[1]

    @property
    def violated(self) -> list[list[str]]:
        """Names of the violated conditions per particle (only ``tau_positive`` and ``stable``
        for a particle that was not evaluated)."""
        out = []
        for i in range(self.n_particles):
            measured = self.constraints["tau_positive"][i] and self.constraints["stable"][i]
            names = list(self.constraints) if measured else ["tau_positive", "stable"]
            out.append([c for c in names if not self.constraints[c][i]])
        return out

    def particle(self, i: int) -> "Evaluation":
        """Particle `i` alone, as a one-particle evaluation."""
        i = check_real("particle", i, integer=True, low=-self.n_particles, high=self.n_particles - 1)
        i %= self.n_particles
        pick = lambda v: np.asarray(v)[i:i + 1].copy()  # noqa: E731
        return Evaluation(
            model=self.model, channels=self.channels, tuned=self.tuned, x=pick(self.x), gains=pick(self.gains),
            delays=pick(self.delays), objective=pick(self.objective), cost=pick(self.cost),
            feasible=pick(self.feasible), rms={k: pick(v) for k, v in self.rms.items()},
            peaks={k: pick(v) for k, v in self.peaks.items()}, passive_rms=dict(self.passive_rms),
            ratios={k: pick(v) for k, v in self.ratios.items()},
            constraints={k: pick(v) for k, v in self.constraints.items()}, stability=[self.stability[i]],
            objective_definition=self.objective_definition,
            comfort={**self.comfort, "a_w": pick(self.comfort["a_w"])} if self.comfort else {},
            evaluator=self.evaluator, window=dict(self.window), spectrum=self.spectrum,
            design_channels=self.design_channels)

    @property
    def paper_record(self) -> bool:
        """Whether the objective is the paper's Eq. (15)-(19) (its travel and tyre-load
        constraints): :meth:`to_dict` then has the paper's keys (``g``, ``tau``, the peaks as
        ``max_suspension_deflection``, ``max_tire_dynamic_load``) and no per-channel ones."""
        return set(_PAPER_PEAKS) <= {c.name for c in self.objective_definition.constraints}

    def to_dict(self, particle: int | None = None) -> dict[str, object]:
        """JSON-ready values; one particle gives scalars (default: the only one), else lists."""
        if particle is None and self.n_particles == 1:
            particle = 0
        if particle is None:
            pick = lambda v: np.asarray(v).tolist()  # noqa: E731
            violated, rows = self.violated, slice(None)
            screen = [None if s is None else s.to_dict() for s in self.stability]
        else:
            i = check_real("particle", particle, integer=True, low=-self.n_particles, high=self.n_particles - 1)
            i %= self.n_particles
            pick = lambda v: np.asarray(v)[i].item()  # noqa: E731
            violated, rows = self.violated[i], i
            screen = None if self.stability[i] is None else self.stability[i].to_dict()
        out = {"evaluator": self.evaluator, "spectrum": self.spectrum, "model": self.model}
        if self.channel is not None:
            out.update(channel=self.channel, g=pick(self.g), tau=pick(self.tau))
        out["channels"] = {name: {"g": np.asarray(self.gains[rows, j]).tolist(),
                                  "tau": np.asarray(self.delays[rows, j]).tolist()}
                           for j, name in enumerate(self.channels)}
        out["tuned"] = {name: np.asarray(self.x[rows, k]).tolist() for k, name in enumerate(self.tuned)}
        definition = self.objective_definition
        out.update({
            "objective": pick(self.objective), "feasible": pick(self.feasible),
            "terms": {k: pick(v) for k, v in self.terms.items()},
            "ratios": {k: pick(v) for k, v in self.ratios.items()},
            "rms": {k: pick(v) for k, v in self.rms.items()},
            "peaks": {k: pick(v) for k, v in self.peaks.items()},
            "passive_rms": dict(self.passive_rms), "weights": dict(definition.weights),
            "constraints": {k: pick(v) for k, v in self.constraints.items()},
            "limits": {c.name: c.limit for c in definition.constraints if c.kind == "peak"},
            "violated": violated, "window": dict(self.window),
            "window_definition": describe_window(self.window, spectrum=self.spectrum),
            "iso2631": ({"output": self.comfort["output"], "a_w": pick(self.comfort["a_w"]),
                         "passive_a_w": self.comfort["passive_a_w"]} if self.comfort else None),
            "stability": screen})
        if self.paper_record:
            for name, (key, limit_key) in _PAPER_PEAKS.items():
                peaks, limit = self._peak_of(name)
                out[key], out[limit_key] = pick(peaks), limit
            for key in ("model", "channel", "channels", "tuned", "peaks", "limits", "iso2631", "stability"):
                del out[key]
        return out


@dataclass(frozen=True, eq=False, kw_only=True)
class Evaluator:
    """An objective on a :class:`DesignSpace`, for a swarm of shape (p, d): the one evaluator.

    Every particle is screened by :func:`~tdsuspension.stability.screen_loops` first (what
    it reuses cached per evaluator); unstable particles and those with a tuned delay ``<= 0``
    are never measured. Outputs the road does not excite (a passive RMS that is rounding
    noise, :meth:`RideObjective.excited <tdsuspension.metrics.RideObjective.excited>`) leave
    the objective.

    Parameters
    ----------
    space : DesignSpace
    measurement : SpectralMeasurement or TimeMeasurement
    objective : RideObjective, optional
        Default the plant's declared objective (:meth:`RideObjective.for_plant`).

    Examples
    --------
    The paper's harmonic optimum in the time domain, beside an unstable loop:

    >>> from tdsuspension.models import load_model
    >>> from tdsuspension.scenarios import get_scenario
    >>> ev = make_evaluator(load_model("seat-quarter-car"), get_scenario("paper-harmonic"), evaluator="time")
    >>> e = ev.evaluate([18815.1535, 3e5], [0.868044, 0.5])
    >>> e.feasible.tolist(), round(float(e.objective[0]), 4), e.constraints["stable"].tolist()
    ([True, False], 0.1259, [True, False])
    """

    space: DesignSpace
    measurement: object
    objective: RideObjective | None = None

    def __post_init__(self) -> None:
        from ..plant import Plant
        from ..stability.screen import ScreenCache

        if not isinstance(self.space, DesignSpace) or not isinstance(self.space.plant, Plant):
            raise ParameterError("space is not allowed: must be a DesignSpace of a Plant")
        if not isinstance(self.measurement, tuple(MEASUREMENTS.values())):
            raise ParameterError(f"measurement = {self.measurement!r} is not allowed: must be a "
                                 "SpectralMeasurement or a TimeMeasurement")
        if self.objective is None:
            object.__setattr__(self, "objective", RideObjective.for_plant(self.space.plant))
        elif not isinstance(self.objective, RideObjective):
            raise refuse("objective", self.objective, "must be a RideObjective")
        missing = [k for k in self.objective.outputs if k not in self.space.plant.output_names]
        if missing:
            raise ParameterError(f"objective is not allowed: model {self.space.plant.name!r} has no output "
                                 f"{missing[0]!r}")
        object.__setattr__(self, "_screen_cache", ScreenCache())

    @property
    def plant(self):
        return self.space.plant

    @property
    def name(self) -> str:
        return self.measurement.name

    @property
    def spectrum(self) -> str | None:
        return getattr(self.measurement, "spectrum", None)

    @cached_property
    def comfort_output(self) -> str:
        """The acceleration output of the ISO 2631-1 comfort (the seat or driver point)."""
        from ..metrics import comfort_output

        return comfort_output(self.plant)

    @cached_property
    def _outputs(self) -> list[str]:
        return list(dict.fromkeys([*self.objective.outputs, self.comfort_output]))

    @cached_property
    def _passive(self):
        k = len(self.plant.channels)
        return self.measurement.measure(self.plant, np.zeros((1, k)), np.zeros((1, k)), outputs=self._outputs,
                                        comfort=self.comfort_output)

    @property
    def passive_rms(self) -> dict[str, float]:
        """The passive suspension's RMS value of every output read, on the same road and window."""
        return {k: float(v[0]) for k, v in self._passive[0].items()}

    @cached_property
    def scored(self) -> RideObjective:
        """:attr:`objective` without the outputs the road does not excite."""
        return self.objective.excited(self.passive_rms)

    def screen(self, gains: np.ndarray, delays: np.ndarray) -> list:
        """:class:`~tdsuspension.stability.screen.LoopVerdict` per particle (None where a
        delay is negative)."""
        from ..stability.screen import screen_loops

        verdicts = screen_loops(self.plant, gains, delays, cache=self._screen_cache)
        return [None if np.any(t_row < 0) else verdicts.verdict(i) for i, t_row in enumerate(delays)]

    def evaluate(self, x, tau=None) -> Evaluation:
        """J, RMS values, peaks, the stability verdict and every constraint for positions `x`
        of shape (p, d); on a space of two variables (the ``(g, tau)`` of
        :meth:`DesignSpace.feedback`) also ``evaluate(g, tau)`` with 1-D gains and delays
        (broadcast against each other)."""
        if tau is not None:
            x = _pairs(x, tau)
            if len(self.space.names) != 2:
                raise ParameterError(f"tau is not allowed here: the space has {len(self.space.names)} variables "
                                     f"({', '.join(self.space.names)}); pass positions of shape (p, d)")
        x = np.atleast_2d(check_array("x", x, ndim=None)).astype(float)
        gains, delays = self.space.channel_values(x)
        tuned_delays = x[:, self.space.tuned_delays]
        tau_ok = np.all(tuned_delays > 0, axis=1) & np.all(delays >= 0, axis=1)
        screens = self.screen(gains, delays)
        stable = np.array([s is not None and s.stable for s in screens], dtype=bool)
        measured = tau_ok & stable
        objective = self.scored
        p = measured.size
        rms_values = {k: np.full(p, np.inf) for k in objective.outputs}
        peaks = {k: np.full(p, np.inf) for k in objective.outputs}
        a_w = np.full(p, np.inf)
        if measured.any():
            r, b, w = self.measurement.measure(self.plant, gains[measured], delays[measured], outputs=self._outputs,
                                               comfort=self.comfort_output)
            for k in objective.outputs:
                rms_values[k][measured] = r[k]
                peaks[k][measured] = b[k]
            a_w[measured] = w
        passive = self.passive_rms
        ride = objective.evaluate(rms_values, passive, peaks)
        value = np.where(measured, ride.value, np.inf)
        constraints = {"tau_positive": tau_ok, "stable": stable,
                       **{k: measured & v for k, v in ride.constraints.items()}}
        feasible = np.logical_and.reduce(list(constraints.values()))
        comfort = {"output": self.comfort_output, "a_w": a_w, "passive_a_w": float(self._passive[2][0])}
        return Evaluation(model=self.plant.name, channels=self.plant.channel_names, tuned=self.space.names,
                          x=x, gains=gains, delays=delays, objective=value,
                          cost=np.where(feasible, value, np.inf), feasible=feasible, rms=rms_values,
                          peaks=peaks, passive_rms=passive, ratios=ride.ratios,
                          constraints=constraints, stability=screens, objective_definition=objective,
                          comfort=comfort, evaluator=self.name, window=dict(self.measurement.window),
                          spectrum=self.spectrum, design_channels=self.space.channels)

    def __call__(self, swarm) -> np.ndarray:
        """Costs of a swarm of shape (p, d); ``+inf`` where infeasible."""
        x = check_array("swarm", swarm, ndim=2)
        if x.shape[1] != len(self.space.names):
            raise ParameterError(f"swarm has shape {x.shape}, which is not allowed: must be (particles, "
                                 f"{len(self.space.names)}) with columns {', '.join(self.space.names)}")
        return self.evaluate(x).cost


def _pairs(g, tau) -> np.ndarray:
    """Positions (p, 2) of gains `g` and delays `tau` (1-D, broadcast)."""
    g = np.atleast_1d(check_array("g", g, ndim=None)).astype(float)
    tau = np.atleast_1d(check_array("tau", tau, ndim=None)).astype(float)
    if g.ndim != 1 or tau.ndim != 1:
        raise ParameterError("g and tau are not allowed as multi-dimensional arrays: must be 1-D")
    try:
        g, tau = np.broadcast_arrays(g, tau)
    except ValueError:
        raise ParameterError(f"g has {g.size} and tau {tau.size} values, which is not allowed: they must have "
                             "the same length (or one of them length 1)") from None
    return np.column_stack([g, tau]).astype(float)


def check_scenario(scenario):
    """`scenario` if it has what an evaluator reads (road, duration, settle, dt), else a
    ParameterError naming it (see :mod:`tdsuspension.scenarios`)."""
    if not all(hasattr(scenario, a) for a in ("road", "duration", "settle", "dt")):
        raise refuse("scenario", scenario, "must be a Scenario (tdsuspension.scenarios.get_scenario)")
    return scenario


def build_evaluator(plant, scenario, *, tune=None, bounds=None, evaluator: str = "spectral",
                   g_bounds=DEFAULT_G_BOUNDS, tau_bounds=DEFAULT_TAU_BOUNDS, objective: RideObjective | None = None,
                   speed: float | None = None, **options) -> Evaluator:
    """The evaluator of a scenario on the variables `tune` of `plant`.

    Parameters
    ----------
    plant : Plant or an adapter carrying one
    scenario : Scenario
        Road, duration, settle time and step (see :mod:`tdsuspension.scenarios`).
    tune : sequence of str or DesignSpace, optional
        ``g_NAME`` / ``tau_NAME`` (:meth:`DesignSpace.from_names`); default the ``(g, tau)``
        of the plant's only channel (:meth:`DesignSpace.feedback`). A DesignSpace is taken
        as it is (`bounds` and the default boxes unused).
    bounds : dict of str -> (float, float), optional
        Per tuned variable (``"g"`` and ``"tau"`` for the default one-channel design).
    evaluator : {"spectral", "time"}
    g_bounds, tau_bounds : (float, float)
        Default ranges of tuned gains (N/m) and delays (s).
    objective : RideObjective, optional
        Default the plant's declared one.
    speed : float, optional
        m/s, for the wheelbase delays (default the road's own speed, else
        :data:`tdsuspension.frequency.DEFAULT_SPEED`).
    **options
        ``dt``, ``hold``, ``force_limit``, ``divergence_limit`` of the time evaluator;
        ``peak``, ``spectrum``, ``window`` of the spectral one.
    """
    from ..plant import as_plant

    plant = as_plant(plant)
    check_choice("evaluator", evaluator, MEASUREMENTS)
    check_scenario(scenario)
    if isinstance(tune, DesignSpace):
        if tune.plant is not plant:
            raise ParameterError("tune is not allowed: its DesignSpace belongs to another plant")
        space = tune
    elif tune is None:
        if bounds is not None:
            if not isinstance(bounds, Mapping):
                raise ParameterError(f"bounds = {bounds!r:.60} is not allowed: must be a dict of variable "
                                     "name -> (low, high)", parameter="bounds", value=bounds)
            unknown = sorted(set(bounds) - {"g", "tau"})
            if unknown:
                raise ParameterError(f"bounds = {{{unknown[0]!r}: ...}} is not allowed: the variables tuned "
                                     "(the plant's one channel) are 'g' and 'tau'", parameter="bounds",
                                     value=bounds)
            g_bounds, tau_bounds = bounds.get("g", g_bounds), bounds.get("tau", tau_bounds)
        space = DesignSpace.feedback(plant, g_bounds=g_bounds, tau_bounds=tau_bounds)
    else:
        space = DesignSpace.from_names(plant, tune, bounds=bounds, g_bounds=g_bounds, tau_bounds=tau_bounds)
    if speed is None:
        # a road that drives at a speed sets the wheelbase delays, as in the simulator
        speed = getattr(scenario.road, "speed", None)
    try:
        if evaluator == "time":
            settings = {"duration": scenario.duration, "settle": scenario.settle, "dt": scenario.dt, **options}
            measurement = TimeMeasurement(road=scenario.road, speed=speed, **settings)
        else:
            if options.get("window") is not None:
                options["window_samples"] = options.pop("window")
                options.setdefault("spectrum", "lines")
            options.pop("window", None)
            if options.get("spectrum", "") is None:
                options["spectrum"] = "lines" if "window_samples" in options else DEFAULT_SPECTRUM
            measurement = SpectralMeasurement(road=scenario.road, speed=speed, **options)
    except TypeError as exc:
        raise ParameterError(f"an option of the {evaluator} evaluator is not allowed: {exc}") from None
    return Evaluator(space=space, measurement=measurement, objective=objective)


def make_evaluator(plant, scenario=None, *, evaluator: str | None = None, **options) -> Evaluator:
    """The evaluator of `scenario` on the design space of `plant` (:func:`build_evaluator`:
    ``tune``, ``bounds``, ``objective``, the measurement's options; default the spectral
    evaluator of the ``(g, tau)`` of the plant's only channel).

    The previous release's ``make_evaluator(scenario, evaluator=..., model=...)`` (the
    scenario first, default the time evaluator, the paper's objective for the paper's model)
    still works and warns.

    Examples
    --------
    >>> from tdsuspension.models import load_model
    >>> from tdsuspension.scenarios import get_scenario

    The delayed resonator at the paper's harmonic optimum cancels the body motion:

    >>> ev = make_evaluator(load_model("seat-quarter-car"), get_scenario("paper-harmonic"))
    >>> e = ev.evaluate([[18815.1534673518, 0.868044394480619]])
    >>> bool(e.rms["body_acceleration"][0] < 1e-9), round(float(e.objective[0]), 6)
    (True, 0.125955)
    """
    if scenario is None and all(hasattr(plant, a) for a in ("road", "duration", "settle", "dt")):
        moved("make_evaluator(scenario, model=...)", "tdsuspension.optimize.make_evaluator(plant, scenario, ...)")
        return feedback_evaluator(plant, evaluator="time" if evaluator is None else evaluator, **options)
    if scenario is None:
        raise refuse("scenario", scenario, "must be a Scenario (tdsuspension.scenarios.get_scenario)")
    return build_evaluator(plant, scenario, evaluator="spectral" if evaluator is None else evaluator, **options)


#: Options of the paper's objective (not of a measurement).
_OBJECTIVE_OPTIONS = ("z_max", "weights")


def _default_model():
    from ..models import DEFAULT_MODEL, load_model

    return load_model(DEFAULT_MODEL)


def paper_objective(model, *, z_max: float = DEFAULT_Z_MAX, weights=WEIGHTS) -> RideObjective:
    """The objective of Eq. (15)-(19) on `model` (an adapter of the paper's vehicle, or its
    preset): travel ``<= z_max`` (m), tyre load ``<=`` its static load (N)."""
    from ..plant import as_plant

    static = getattr(getattr(model, "parameters", None), "static_tire_load", None)
    if static is None:
        loads = [c.limit for c in RideObjective.for_plant(as_plant(model, argument="model")).constraints
                 if c.output == "tire_dynamic_load" and c.kind == "peak"]
        static = loads[0] if loads else np.inf
    return RideObjective.paper(weights=weights, z_max=check_real("z_max", z_max, positive=True),
                               static_load=float(static))


def feedback_setup(model, options: dict) -> tuple:
    """``(plant, objective, channel, is_paper, options)`` of the paper's ``(g, tau)`` entry
    points: a Plant keeps its declared objective and refuses the paper's objective options; the
    paper's model (an adapter, or None for Table 1) takes ``z_max`` and ``weights``."""
    from ..plant import Plant, as_plant

    options = dict(options)
    if isinstance(model, Plant):
        given = [k for k in _OBJECTIVE_OPTIONS if k in options]
        if given:
            raise ParameterError(f"an option of the evaluator is not allowed: unexpected keyword argument "
                                 f"{given[0]!r} (a model file declares its objective and travel limits)")
        return model, None, options.pop("channel", None), False, options
    model = _default_model() if model is None else model
    plant = as_plant(model, argument="model")
    objective = paper_objective(model, **{k: options.pop(k) for k in _OBJECTIVE_OPTIONS if k in options})
    return plant, objective, options.pop("channel", None), True, options


def feedback_evaluator(scenario, *, evaluator: str = "time", model=None, **evaluator_options) -> Evaluator:
    """The evaluator of the ``(g, tau)`` of `model`'s one channel on a scenario (no warning)."""
    check_scenario(scenario)
    plant, objective, channel, _, options = feedback_setup(model, evaluator_options)
    if options.pop("sampled", False) and "window" not in options:
        options["window"] = (scenario.settle, scenario.duration, scenario.dt)
    return build_evaluator(plant, scenario, tune=DesignSpace.feedback(plant, channel=channel), evaluator=evaluator,
                          objective=objective, **options)


