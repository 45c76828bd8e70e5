"""The paper's fitness, Eq. (15), with the constraints of Eq. (19), for a whole swarm.

For each particle ``(g, tau)``, ``J = sum_i mu_i sigma_i / sigma_i,passive`` with
``mu = (0.3, 0.3, 0.2, 0.2)`` over the RMS passenger and body acceleration, suspension
deflection and tyre dynamic load; a particle is feasible when ``tau > 0``, its loop is
stable (:func:`tdsuspension.stability.stable_mask`, decided before anything is
computed), ``sigma_1,2 < passive``, and suspension travel and tyre load stay within
Eq. (16)-(18). An infeasible particle costs ``+inf``; :meth:`evaluate` returns the full
:class:`Evaluation`. Two evaluators: :class:`TimeDomainEvaluator` (``"time"``, the
paper's method: one batched simulation of the stable particles) and
:class:`SpectralEvaluator` (``"spectral"``: the exact steady state of a sum-of-sinusoids
road, stationary or sampled at the time-domain evaluator's instants). On a random road the
spectral evaluators take one of two spectra (:data:`SPECTRA`, default
:data:`DEFAULT_SPECTRUM`): ``"continuous"``, the road's PSD integrated, or ``"lines"``, the
sum of the realisation's sinusoids.

The windows, the two spectra, the spectral bounds and the vectorised transfer function:
``docs/objective.md`` (the documentation's page "The objective and its two evaluators").

References
----------
The paper's Eq. (15)-(19); Section 4.1 for the time-domain method.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .._validation import check_array, check_choice, check_instance, check_real, refuse
from ..errors import ParameterError
from ..frequency import line_statistics, line_steady_state
from ..metrics import (DEFAULT_Z_MAX, OBJECTIVE_CONSTRAINTS, OBJECTIVE_WEIGHTS, RIDE_QUANTITIES,
                       RideObjective, check_objective_weights, peak, ride_metrics, rms, weighted_rms_lines)
from ..paper.vehicle import VehicleModel
from ..road import Road
from ..simulation import Simulator

__all__ = [
    "WEIGHTS",
    "CONSTRAINTS",
    "EVALUATORS",
    "Evaluation",
    "TimeDomainEvaluator",
    "SpectralEvaluator",
    "make_evaluator",
    "line_responses",
    "PlantEvaluation",
    "PlantSpectralEvaluator",
    "PlantTimeDomainEvaluator",
    "window_statistics",
    "describe_window",
    "SPECTRA",
    "DEFAULT_SPECTRUM",
    "check_spectrum",
    "has_band_spectrum",
    "band_rms",
    "BandQuadrature",
]

#: The weights mu_1..mu_4 of Eq. (15), in the order of
#: :data:`~tdsuspension.metrics.RIDE_QUANTITIES` (:data:`tdsuspension.metrics.OBJECTIVE_WEIGHTS`).
WEIGHTS = OBJECTIVE_WEIGHTS

#: The feasibility conditions of Eq. (19), in the order they are checked: ``tau > 0``,
#: stability (every characteristic root in Re s < 0), then the ride constraints of
#: :data:`tdsuspension.metrics.OBJECTIVE_CONSTRAINTS`.
CONSTRAINTS = ("tau_positive", "stable") + OBJECTIVE_CONSTRAINTS

#: The road spectra of a spectral evaluator on a random road (``docs/objective.md``):
#: ``"continuous"`` integrates the road's PSD (the exact stationary response to the road as
#: specified, ISO 8608 or the paper's); ``"lines"`` sums the realisation's sinusoids (the
#: exact steady state of the very road the time-domain evaluator simulates, a midpoint rule
#: of the same integral). On a road of a few lines (harmonic, multisine) the two coincide.
SPECTRA = ("continuous", "lines")
#: The spectrum of every spectral evaluator, command and study file unless told otherwise.
DEFAULT_SPECTRUM = "continuous"
#: Relative change at which the band quadrature of the continuous spectrum stops refining
#: (the design studies' :data:`tdsuspension.studies.evaluators.BAND_RTOL`).
BAND_RTOL = 1e-9


def check_spectrum(spectrum, *, option: str = "spectrum") -> str:
    """`spectrum` if it is one of :data:`SPECTRA`, else a ParameterError naming `option`."""
    return check_choice(option, spectrum, SPECTRA)


def has_band_spectrum(road) -> bool:
    """Whether `road` has a continuous spectrum of its own (a random road); a harmonic or
    multisine road is its lines, and both spectra give them."""
    from ..road import RandomRoad

    return isinstance(road, RandomRoad)


def band_rms(plant, road, gains, delays, *, outputs, speed: float | None = None) -> dict[str, np.ndarray]:
    """Stationary RMS of `outputs` on the continuous PSD of a random `road` for a batch of
    stable loops (gains and delays of shape (p, n_channels)): the band quadrature of
    :func:`tdsuspension.stationary.stationary_rms` (a batch) to :data:`BAND_RTOL`; ``inf`` for a
    loop whose quadrature did not settle (a sharp resonance near the stability boundary)."""
    from ..stationary import RoadSpectrum, stationary_rms

    gains = np.asarray(gains, dtype=float)
    batch = stationary_rms(plant, RoadSpectrum.of_road(road), gains=gains, delays=np.asarray(delays, float),
                           outputs=list(outputs), speed=speed, rtol=BAND_RTOL,
                           stable=np.ones(len(gains), dtype=bool))
    return {k: np.where(batch.settled, v, np.inf) for k, v in batch.rms.items()}


# ---------------------------------------------------------------------------------------
# the result
# ---------------------------------------------------------------------------------------
class BandQuadrature:
    """:func:`band_rms` for a swarm on one delayed channel, fast: the nodes of each panel
    refinement of :func:`tdsuspension.stationary.stationary_rms` on a batch (the same panels, nodes,
    weights and stopping rule) with the channel's gain- and delay-free parts
    (:func:`tdsuspension.frequency.channel_responses`) computed once per refinement, so a
    swarm costs a few operations per particle and node.

    Parameters
    ----------
    plant : Plant
    road : RandomRoad
    channel : str, optional
        The delayed channel (default the plant's only one); the others stay open.
    outputs : sequence of str
    speed : float, optional
        m/s, for the wheelbase delays.
    """

    def __init__(self, plant, road, *, channel: str | None = None, outputs, speed: float | None = None) -> None:
        from ..plant import modes
        from ..stationary import RoadSpectrum

        self.plant, self.channel, self.outputs, self.speed = plant, channel, list(outputs), speed
        self.spectrum = RoadSpectrum.of_road(road)
        lo, hi = self.spectrum.f_min, self.spectrum.f_max
        natural = {m.frequency_hz for m in modes(plant).undamped} | {m.frequency_hz for m in modes(plant).damped}
        self.edges = [lo] + sorted(f for f in natural if lo < f < hi) + [hi]
        self._levels: dict[int, tuple] = {}

    def _level(self, pieces: int):
        if pieces not in self._levels:
            from ..frequency import channel_responses
            from ..stationary import _panel_nodes

            nodes, weights = _panel_nodes(self.edges, pieces)
            parts = channel_responses(self.plant, 2 * math.pi * nodes, channel=self.channel, outputs=self.outputs,
                                      speed=self.speed)
            self._levels[pieces] = (self.spectrum.psd(nodes) * weights, parts)
        return self._levels[pieces]

    def rms(self, g, tau) -> dict[str, np.ndarray]:
        """RMS of each output for the stable loops ``(g[i], tau[i])``, shape (p,); ``inf`` where
        the refinement did not settle to :data:`BAND_RTOL`."""
        from ..stationary import PANEL_REFINEMENTS, _settle_change

        g, tau = np.atleast_1d(g).astype(float), np.atleast_1d(tau).astype(float)
        previous, per_loop = None, np.full(g.size, np.inf)
        for pieces in PANEL_REFINEMENTS:
            weights, parts = self._level(pieces)
            h = parts.closed_loop(g, tau)
            current = {k: np.sqrt((np.abs(h[k]) ** 2) @ weights) for k in self.outputs}
            if previous is not None:
                per_loop = _settle_change(current, previous)
                if float(np.max(per_loop)) < BAND_RTOL:
                    break
            previous = current
        settled = per_loop < BAND_RTOL
        return {k: np.where(settled, v, np.inf) for k, v in current.items()}


def describe_window(window: dict, *, spectrum: str | None = None) -> str:
    """What the RMS values and peaks of an evaluation are, for its ``window`` record and,
    for a spectral evaluation, its road `spectrum` (:data:`SPECTRA`).

    The two evaluators answer different questions on a road of several lines (see
    ``docs/objective.md``): ``"time"`` a finite window of a simulation from rest (the
    lines do not average out over it, and the part of the start-up transient still alive
    after ``settle`` is in it), ``"stationary"`` the long-time limit of the exact steady
    state (on the road's continuous spectrum or on its lines), ``"sampled"`` the exact
    steady state to the lines on a finite window's samples.
    """
    kind = window.get("kind")
    if kind == "time":
        return (f"RMS and peaks of the simulated response from rest over {window['settle']:g} <= t <= "
                f"{window['until']:g} s (a finite window: the road's sinusoids do not average out over it, "
                f"and the start-up transient still alive after {window['settle']:g} s is included)")
    if kind == "stationary":
        if spectrum == "continuous":
            rms = ("long-time RMS of the exact stationary response to the road's continuous spectrum, sigma^2 = "
                   "int |H(2 pi f)|^2 G(f) df (the road's PSD; a harmonic or multisine road is its lines; no "
                   "transient; the limit of an ever longer time window and of ever more lines); ")
        else:
            rms = ("long-time RMS of the exact steady state to the road's lines, sigma^2 = sum_i a_i^2 |H(w_i)|^2 / 2 "
                   "(no transient; the limit of an ever longer time window); ")
        peaks = window.get("peaks")
        if peaks is not None and peaks.get("rule") == "exceedance":
            return rms + (f"peaks: the level |y| exceeds with probability {peaks['probability']:g} in "
                          f"{peaks['duration']:g} s (Gaussian response, Rice's crossing rate, Poisson crossings)")
        return rms + ("peaks: the bound sum_i a_i |H(w_i)| over the realisation's lines (exact for one sinusoid, "
                      "above the largest value of a finite window for several)")
    if kind == "sampled":
        return (f"RMS and peaks of the exact steady state to the road's lines (no transient) at the samples k dt, "
                f"dt = {window['dt']:g} s, in {window['settle']:g} <= t <= {window['until']:g} s (the time "
                "window's samples)")
    raise ParameterError(f"window = {window!r} is not allowed: its kind must be time, stationary or sampled")


def _picker(evaluation, particle):
    """``(pick, violated)`` of ``to_dict``: lists of every particle, or scalars of `particle`
    (default: the only one, if there is one)."""
    if particle is None and evaluation.n_particles == 1:
        particle = 0
    if particle is None:
        return (lambda v: np.asarray(v).tolist()), evaluation.violated
    return (lambda v: np.asarray(v)[particle].item()), evaluation.violated[particle]


@dataclass(frozen=True, eq=False)
class Evaluation:
    """Objective, terms and constraints of Eq. (15)-(19) for a swarm of ``(g, tau)``.

    Attributes
    ----------
    evaluator : str
        ``"time"`` or ``"spectral"``.
    g, tau : ndarray, shape (p,)
        Gains (N/m) and delays (s).
    objective : ndarray, shape (p,)
        J of Eq. (15) wherever it is defined (``tau > 0`` and stable), else ``inf``.
    cost : ndarray, shape (p,)
        J where feasible, ``inf`` elsewhere (what the optimiser minimises).
    feasible : ndarray of bool, shape (p,)
        All conditions of :data:`CONSTRAINTS` hold.
    rms : dict of str -> ndarray, shape (p,)
        sigma_1..sigma_4 (m/s^2, m/s^2, m, N); ``inf`` where not computed.
    passive_rms : dict of str -> float
        The passive suspension's sigma_i,passive on the same road and window.
    weights : dict of str -> float
        mu_i.
    max_suspension_deflection, max_tire_dynamic_load : ndarray, shape (p,)
        Peaks used for Eq. (16)-(17), m and N (``inf`` where not computed); see the
        evaluator for exact or bound.
    z_max, static_load : float
        Limits of Eq. (16) (m) and Eq. (17)-(18) (N).
    constraints : dict of str -> ndarray of bool, shape (p,)
        Each condition of :data:`CONSTRAINTS`.
    window : dict
        How RMS and peaks were taken (``{"kind": "time", "settle": .., "until": ..}``,
        ``{"kind": "stationary"}`` or ``{"kind": "sampled", ...}``).
    spectrum : {"continuous", "lines"} or None
        The road spectrum of a spectral evaluation (:data:`SPECTRA`); None for the time domain.
    """

    evaluator: str
    g: np.ndarray
    tau: np.ndarray
    objective: np.ndarray
    cost: np.ndarray
    feasible: np.ndarray
    rms: dict[str, np.ndarray]
    passive_rms: dict[str, float]
    weights: dict[str, float]
    max_suspension_deflection: np.ndarray
    max_tire_dynamic_load: np.ndarray
    z_max: float
    static_load: float
    constraints: dict[str, np.ndarray]
    window: dict = field(default_factory=dict)
    spectrum: str | None = None

    @property
    def n_particles(self) -> int:
        return int(self.g.size)

    @property
    def ratios(self) -> dict[str, np.ndarray]:
        """sigma_i / sigma_i,passive."""
        return {k: self.rms[k] / self.passive_rms[k] for k in self.rms}

    @property
    def terms(self) -> dict[str, np.ndarray]:
        """The weighted terms mu_i sigma_i / sigma_i,passive; they sum to :attr:`objective`."""
        return {k: self.weights[k] * r for k, r in self.ratios.items()}

    @property
    def violated(self) -> list[list[str]]:
        """Names of the violated conditions, per particle.

        A particle with ``tau <= 0`` or an unstable loop is not simulated; only those
        two conditions are then reported (the others were not evaluated and are False
        in :attr:`constraints`).
        """
        out = []
        for i in range(self.n_particles):
            measured = self.constraints["tau_positive"][i] and self.constraints["stable"][i]
            names = CONSTRAINTS if measured else CONSTRAINTS[:2]
            out.append([c for c in names if not self.constraints[c][i]])
        return out

    def particle(self, i: int) -> "Evaluation":
        """Particle `i` alone, as a one-particle evaluation."""
        i = check_real("particle", i, integer=True, low=-self.n_particles, high=self.n_particles - 1)
        i = i % self.n_particles
        pick = lambda v: np.asarray(v)[i:i + 1].copy()  # noqa: E731
        return Evaluation(
            evaluator=self.evaluator, g=pick(self.g), tau=pick(self.tau),
            objective=pick(self.objective), cost=pick(self.cost), feasible=pick(self.feasible),
            rms={k: pick(v) for k, v in self.rms.items()}, passive_rms=dict(self.passive_rms),
            weights=dict(self.weights),
            max_suspension_deflection=pick(self.max_suspension_deflection),
            max_tire_dynamic_load=pick(self.max_tire_dynamic_load), z_max=self.z_max,
            static_load=self.static_load,
            constraints={k: pick(v) for k, v in self.constraints.items()}, window=dict(self.window),
            spectrum=self.spectrum)

    def to_dict(self, particle: int | None = None) -> dict[str, object]:
        """JSON-ready values; one particle gives scalars (default: the only one)."""
        pick, violated = _picker(self, particle)
        return {
            "evaluator": self.evaluator, "spectrum": self.spectrum,
            "g": pick(self.g), "tau": pick(self.tau),
            "objective": pick(self.objective), "feasible": pick(self.feasible),
            "terms": {k: pick(v) for k, v in self.terms.items()},
            "ratios": {k: pick(v) for k, v in self.ratios.items()},
            "rms": {k: pick(v) for k, v in self.rms.items()},
            "passive_rms": dict(self.passive_rms),
            "weights": dict(self.weights),
            "max_suspension_deflection": pick(self.max_suspension_deflection),
            "max_tire_dynamic_load": pick(self.max_tire_dynamic_load),
            "z_max": self.z_max, "static_load": self.static_load,
            "constraints": {k: pick(v) for k, v in self.constraints.items()},
            "violated": violated,
            "window": dict(self.window),
            "window_definition": describe_window(self.window, spectrum=self.spectrum),
        }


# ---------------------------------------------------------------------------------------
# shared machinery
# ---------------------------------------------------------------------------------------
def _swarm(g, tau) -> tuple[np.ndarray, np.ndarray]:
    g = np.atleast_1d(check_array("g", g, ndim=None)).astype(float)
    tau = np.atleast_1d(check_array("tau", tau, ndim=None)).astype(float)
    if g.ndim != 1 or tau.ndim != 1:
        raise ParameterError("g and tau are not allowed as multi-dimensional arrays: must be 1-D")
    try:
        g, tau = np.broadcast_arrays(g, tau)
    except ValueError:
        raise ParameterError(
            f"g has {g.size} and tau {tau.size} values, which is not allowed: they must have "
            "the same length (or one of them length 1)"
        ) from None
    return np.array(g, dtype=float), np.array(tau, dtype=float)


class _Evaluator:
    """Feasibility, stability screening and the assembly of :class:`Evaluation`.

    Subclasses provide ``name``, ``model``, ``z_max``, ``weights``, ``_window_info``,
    ``_passive`` (passive RMS) and ``_measure(g, tau) -> (rms, peak_deflection,
    peak_load)`` for stable particles with ``tau > 0``.
    """

    name = "evaluator"
    #: The road spectrum (None: the time domain).
    spectrum = None
    #: Actuator saturation, N (a field of the time-domain evaluator; the steady state of
    #: the spectral one needs a linear loop).
    force_limit = math.inf

    def _check_common(self) -> None:
        if not isinstance(self.model, VehicleModel):
            raise ParameterError("model is not allowed: must be a VehicleModel")
        if not isinstance(self.road, Road):
            raise ParameterError(f"road = {self.road!r} is not allowed: must be a Road")
        object.__setattr__(self, "z_max", float(check_real("z_max", self.z_max, positive=True)))
        object.__setattr__(self, "weights", check_objective_weights(self.weights))

    @property
    def static_load(self) -> float:
        """Static tyre load F of Eq. (18), N."""
        return float(self.model.parameters.static_tire_load)

    @property
    def objective(self) -> RideObjective:
        """The Eq. (15) objective and the ride constraints of Eq. (19) (the one stack)."""
        return RideObjective.paper(weights=self.weights, z_max=self.z_max, static_load=self.static_load)

    @property
    def passive_rms(self) -> dict[str, float]:
        """sigma_i,passive of the passive suspension on the same road and window."""
        return dict(self._passive)

    def stable(self, g, tau) -> np.ndarray:
        """The exact stability test of the swarm (tau >= 0 only; False for tau < 0)."""
        g, tau = _swarm(g, tau)
        out = np.zeros(g.shape, dtype=bool)
        ok = tau >= 0
        if ok.any():
            out[ok] = self.controller.stable_swarm(g[ok], tau[ok], model=self.model)
        return out

    @cached_property
    def controller(self):
        """The delayed-feedback controller on the model's channel (the controller interface
        ``simulate`` and ``compare`` use); its ``(g, tau)`` are the swarm's."""
        from ..controllers import DelayedFeedbackController

        fb = self.model.feedback
        return DelayedFeedbackController(sensor=fb.sensor, actuator=fb.actuator,
                                         force_limit=self.force_limit)

    def evaluate(self, g, tau) -> Evaluation:
        """J, terms and every constraint for the swarm ``(g[i], tau[i])``.

        Parameters
        ----------
        g : float or array_like, shape (p,)
            Feedback gains, N/m (N s/m for a velocity sensor).
        tau : float or array_like, shape (p,)
            Delays, s (broadcast against `g`).

        Returns
        -------
        Evaluation
            Unstable particles and those with ``tau <= 0`` are never simulated: their
            objective, RMS values and peaks are ``inf``.
        """
        g, tau = _swarm(g, tau)
        p = g.size
        tau_ok = tau > 0
        stable = self.stable(g, tau)
        measured = tau_ok & stable
        rms = {k: np.full(p, np.inf) for k in RIDE_QUANTITIES}
        deflection = np.full(p, np.inf)
        load = np.full(p, np.inf)
        if measured.any():
            r, d, f = self._measure(g[measured], tau[measured])
            for k in RIDE_QUANTITIES:
                rms[k][measured] = r[k]
            deflection[measured] = d
            load[measured] = f
        passive = self._passive
        weights = dict(zip(RIDE_QUANTITIES, self.weights))
        ride = self.objective.evaluate(rms, passive, {"suspension_deflection": deflection,
                                                      "tire_dynamic_load": load})
        objective = np.where(measured, ride.value, np.inf)
        constraints = {"tau_positive": tau_ok, "stable": stable,
                       **{k: measured & v for k, v in ride.constraints.items()}}
        feasible = np.logical_and.reduce([constraints[c] for c in CONSTRAINTS])
        return Evaluation(
            evaluator=self.name, g=g, tau=tau, objective=objective,
            cost=np.where(feasible, objective, np.inf), feasible=feasible, rms=rms,
            passive_rms=dict(passive), weights=weights, max_suspension_deflection=deflection,
            max_tire_dynamic_load=load, z_max=self.z_max, static_load=self.static_load,
            constraints=constraints, window=self._window_info, spectrum=self.spectrum,
        )

    def __call__(self, swarm) -> np.ndarray:
        """Costs of a swarm, shape (p,), from positions of shape (p, 2) = columns (g, tau).

        ``+inf`` marks an infeasible particle (the contract of
        :func:`~tdsuspension.optimize.particle_swarm`).
        """
        x = check_array("swarm", swarm, ndim=2)
        if x.shape[1] != 2:
            raise ParameterError(
                f"swarm has shape {x.shape}, which is not allowed: must be (particles, 2) "
                "with columns g (N/m) and tau (s)"
            )
        return self.evaluate(x[:, 0], x[:, 1]).cost


# ---------------------------------------------------------------------------------------
# the time-domain evaluator (the paper's method)
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False, kw_only=True)
class TimeDomainEvaluator(_Evaluator):
    """Eq. (15)-(19) from batched time simulations (the paper's method, Section 4.1).

    The simulator (first-order hold, exact matrix exponential) is prepared once; every
    :meth:`evaluate` runs all stable particles of the swarm in one batch from rest and
    takes RMS and peaks over ``settle <= t <= duration``. The passive reference is the
    same simulation with ``g = 0``.

    Parameters
    ----------
    road : Road
        Road input.
    duration : float
        Simulated time, s.
    settle : float
        Start of the window, s (``0 <= settle < duration``).
    model : VehicleModel
        Vehicle and feedback channel (its ``g``/``tau`` are ignored); default Table 1.
    dt : float
        Simulation step, s (default 1e-3).
    z_max : float
        Suspension working space of Eq. (16), m.
    weights : sequence of 4 floats
        mu_1..mu_4 of Eq. (15).
    divergence_limit : float, optional
        Passed to the simulator's safety net (default relative to the road; a stable
        particle never reaches it).
    force_limit : float
        Actuator saturation, N (default none). The simulator comes from the controller
        interface, :meth:`DelayedFeedbackController.simulator
        <tdsuspension.controllers.Controller.simulator>` on the model's feedback channel,
        so the swarm is simulated with the same force law as ``simulate`` and ``compare``.

    Examples
    --------
    >>> from tdsuspension.scenarios import get_scenario
    >>> ev = TimeDomainEvaluator.from_scenario(get_scenario("paper-harmonic"))
    >>> e = ev.evaluate([18815.1535, 3e5], [0.868044, 0.5])
    >>> e.feasible.tolist(), round(float(e.objective[0]), 4), e.constraints["stable"].tolist()
    ([True, False], 0.1259, [True, False])
    """

    road: Road
    duration: float
    settle: float
    model: VehicleModel = field(default_factory=VehicleModel)
    dt: float = 1e-3
    z_max: float = DEFAULT_Z_MAX
    weights: tuple[float, ...] = WEIGHTS
    divergence_limit: float | None = None
    force_limit: float = math.inf

    name = "time"

    def __post_init__(self) -> None:
        self._check_common()
        from ..controllers import _check_limit

        object.__setattr__(self, "force_limit", _check_limit(self.force_limit))
        check_time_window(self)
        if self.divergence_limit is not None:
            object.__setattr__(self, "divergence_limit",
                               float(check_real("divergence_limit", self.divergence_limit, positive=True)))

    @classmethod
    def from_scenario(cls, scenario, *, model: VehicleModel | None = None, **options) -> "TimeDomainEvaluator":
        """The evaluator for a :class:`~tdsuspension.scenarios.Scenario` (its duration,
        settle time and step unless given in `options`)."""
        settings = {"duration": scenario.duration, "settle": scenario.settle, "dt": scenario.dt}
        settings.update(options)
        return cls(road=scenario.road, model=VehicleModel() if model is None else model, **settings)

    @cached_property
    def simulator(self) -> Simulator:
        """The prepared batch simulator (outputs: the four ride quantities; no states kept)."""
        # check_stability=False: evaluate() screens the swarm with the same exact test
        # (the controller's stable_swarm: stable_mask) and runs only the stable particles
        return self.controller.simulator(self.model, self.road, duration=self.duration, dt=self.dt,
                                         divergence_limit=self.divergence_limit,
                                         outputs=RIDE_QUANTITIES, keep_states=False,
                                         check_stability=False)

    @property
    def _window_info(self) -> dict:
        return {"kind": "time", "settle": self.settle, "until": self.simulator.node_time[-1],
                "dt": self.dt}

    @cached_property
    def _passive(self) -> dict[str, float]:
        m = ride_metrics(self.simulator.run(0.0, 0.0), settle=self.settle)
        return {k: float(v[0]) for k, v in m.rms.items()}

    @cached_property
    def _window_slice(self) -> slice:
        """The samples ``settle <= t <= duration`` (contiguous), as a slice."""
        t = self.simulator.node_time
        first = int(np.searchsorted(t, self.settle - 1e-9 * self.dt))
        return slice(first, t.size)

    #: Particles simulated per call of the simulator (bounds the memory of a large swarm).
    chunk = 256

    def _measure(self, g, tau):
        # the definitions of metrics.ride_metrics / check_constraints (tested equal), on a
        # slice of the window instead of a boolean mask: no copy of the histories
        window = self._window_slice
        rms_values = {name: np.empty(g.size) for name in RIDE_QUANTITIES}
        peaks = {name: np.empty(g.size) for name in RIDE_QUANTITIES}
        for start in range(0, g.size, self.chunk):
            part = slice(start, start + self.chunk)
            result = self.simulator.run(g[part], tau[part])
            stable = result.stable
            for name in RIDE_QUANTITIES:
                x = result.outputs[name][:, window]
                rms_values[name][part] = np.where(stable, rms(x), np.inf)
                peaks[name][part] = np.where(stable, peak(x), np.inf)
        return rms_values, peaks["suspension_deflection"], peaks["tire_dynamic_load"]


# ---------------------------------------------------------------------------------------
# the exact steady-state evaluator for sums of sinusoids
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False, kw_only=True)
class SpectralEvaluator(_Evaluator):
    """Eq. (15)-(19) from the exact steady state of a sum-of-sinusoids road.

    See the module docstring for the method, the two windows and what the peaks are
    (exact for one line, an upper bound for several in the stationary window; exact on
    the samples in the sampled window).

    Parameters
    ----------
    road : Road
        A road with ``has_spectrum`` (harmonic, multisine, random).
    model : VehicleModel
        Vehicle and feedback channel (its ``g``/``tau`` are ignored).
    z_max : float
        Suspension working space of Eq. (16), m.
    weights : sequence of 4 floats
        mu_1..mu_4 of Eq. (15).
    window : (settle, until, dt), optional
        Evaluate the steady state to the road's lines at the times ``k dt`` in ``[settle,
        until]`` (the time domain's samples) instead of the stationary RMS and the peak bound.
    spectrum : {"continuous", "lines"}, optional
        On a random road, the RMS from its continuous spectrum (the PSD integrated) or from
        the realisation's lines (:data:`SPECTRA`); default :data:`DEFAULT_SPECTRUM`, and
        ``"lines"`` with a `window` (its samples are the lines' steady state). The peaks are
        the lines' bound either way.

    Raises
    ------
    ParameterError
        If the road is not a sum of sinusoids, the window is invalid, or a window is asked
        with ``spectrum="continuous"``.

    Examples
    --------
    The delayed resonator at the paper's harmonic optimum cancels the body motion:

    >>> from tdsuspension.scenarios import get_scenario
    >>> ev = SpectralEvaluator.from_scenario(get_scenario("paper-harmonic"))
    >>> e = ev.evaluate(18815.1534673518, 0.868044394480619)
    >>> bool(e.rms["body_acceleration"][0] < 1e-9), round(float(e.objective[0]), 6)
    (True, 0.125955)
    """

    road: Road
    model: VehicleModel = field(default_factory=VehicleModel)
    z_max: float = DEFAULT_Z_MAX
    weights: tuple[float, ...] = WEIGHTS
    window: tuple[float, float, float] | None = None
    spectrum: str | None = None

    name = "spectral"

    def __post_init__(self) -> None:
        self._check_common()
        if not self.road.has_spectrum:
            raise ParameterError(
                f"road = {self.road.kind!r} is not allowed for the spectral evaluator: only sums "
                "of sinusoids (harmonic, multisine, random); use the time-domain evaluator"
            )
        if self.spectrum is None:
            object.__setattr__(self, "spectrum", DEFAULT_SPECTRUM if self.window is None else "lines")
        check_spectrum(self.spectrum)
        if self.window is not None and self.spectrum == "continuous":
            raise ParameterError(f"window = {self.window!r} is not allowed with spectrum = 'continuous': the "
                                 "sampled window is the steady state to the road's lines (spectrum = 'lines')",
                                 parameter="window", value=self.window)
        if self.window is not None:
            w = check_array("window", self.window, ndim=1)
            if w.shape != (3,):
                raise ParameterError(
                    f"window = {w.tolist()} is not allowed: must be (settle, until, dt) in s"
                )
            settle = check_real("window settle", float(w[0]), nonnegative=True)
            dt = check_real("window dt", float(w[2]), positive=True)
            until = check_real("window until", float(w[1]), low=settle + dt)
            object.__setattr__(self, "window", (settle, until, dt))

    @classmethod
    def from_scenario(cls, scenario, *, model: VehicleModel | None = None, sampled: bool = False,
                      **options) -> "SpectralEvaluator":
        """The evaluator for a scenario; ``sampled=True`` uses its time-domain window."""
        if sampled and "window" not in options:
            options["window"] = (scenario.settle, scenario.duration, scenario.dt)
        return cls(road=scenario.road, model=VehicleModel() if model is None else model, **options)

    @property
    def _window_info(self) -> dict:
        if self.window is None:
            return {"kind": "stationary"}
        settle, until, dt = self.window
        return {"kind": "sampled", "settle": settle, "until": until, "dt": dt}

    @cached_property
    def lines(self):
        """The road's :class:`~tdsuspension.road.Sinusoids`."""
        return self.road.sinusoids()

    @cached_property
    def _channel(self):
        """The channel's gain- and delay-free parts at the lines (see the module docstring)."""
        from ..frequency import channel_responses

        return channel_responses(self.model.plant, self.lines.omega, outputs=RIDE_QUANTITIES)

    def responses(self, g, tau) -> dict[str, np.ndarray]:
        """Closed-loop transfer functions at the road's lines, shape (p, n_lines) each.

        Output per unit road displacement (see :func:`tdsuspension.frequency.transfer_function`);
        meaningful for stable particles only.
        """
        g, tau = _swarm(g, tau)
        return self._channel.closed_loop(g, tau)

    def _statistics(self, h: dict[str, np.ndarray]):
        lines = self.lines
        if self.window is None:
            return line_statistics(h, lines.amplitude, lines.phase, lines.omega)
        settle, until, dt = self.window
        k0 = math.ceil(settle / dt - 1e-9)
        k1 = math.floor(until / dt + 1e-9)
        t = np.arange(k0, k1 + 1) * dt
        sums = {k: np.zeros(v.shape[:-1]) for k, v in h.items()}
        peak = {k: np.zeros(v.shape[:-1]) for k, v in h.items()}
        chunk = max(1, 1_000_000 // max(len(lines), 1))
        for start in range(0, t.size, chunk):
            part = line_steady_state(h, lines.amplitude, lines.phase, lines.omega, t[start:start + chunk])
            for k, y in part.items():
                sums[k] += np.sum(y * y, axis=-1)
                peak[k] = np.maximum(peak[k], np.max(np.abs(y), axis=-1))
        rms = {k: np.sqrt(s / t.size) for k, s in sums.items()}
        return rms, peak

    @property
    def _band(self) -> bool:
        """Whether the RMS comes from the road's continuous spectrum."""
        return self.spectrum == "continuous" and has_band_spectrum(self.road)

    @cached_property
    def _quadrature(self) -> BandQuadrature:
        return BandQuadrature(self.model.plant, self.road, outputs=RIDE_QUANTITIES)

    @cached_property
    def _passive(self) -> dict[str, float]:
        if self._band:
            rms = self._quadrature.rms(np.zeros(1), np.zeros(1))
        else:
            passive = self._channel.passive
            rms, _ = self._statistics({k: passive[k][None, :] for k in RIDE_QUANTITIES})
        return {k: float(v[0]) for k, v in rms.items()}

    def _measure(self, g, tau):
        rms, peak = self._statistics(self.responses(g, tau))
        if self._band:
            rms = self._quadrature.rms(g, tau)
        return rms, peak["suspension_deflection"], peak["tire_dynamic_load"]


def line_responses(model: VehicleModel, omega) -> tuple[dict, dict, np.ndarray, np.ndarray]:
    """The pieces of the closed-loop transfer function that do not depend on (g, tau).

    Parameters
    ----------
    model : VehicleModel
        Vehicle, sensor and actuator (its ``g``/``tau`` are ignored).
    omega : array_like, shape (n,)
        Angular frequencies, rad/s (> 0).

    Returns
    -------
    passive, forced : dict of str -> complex ndarray, shape (n,)
        For each ride quantity ``H = passive + forced * f``.
    alpha, beta : complex ndarray, shape (n,)
        ``f = gamma alpha / (1 - gamma beta)`` with ``gamma = g e^{-i omega tau}``.
    """
    from ..frequency import channel_responses

    check_instance("model", model, VehicleModel)
    omega = np.atleast_1d(check_array("omega", omega)).astype(float)
    if omega.ndim != 1:
        raise ParameterError(f"omega has {omega.ndim} dimensions, which is not allowed: must be a "
                             "1-D array of frequencies", parameter="omega", value=omega)
    if np.any(omega <= 0):
        raise ParameterError(f"omega = {float(omega[omega <= 0][0])!r} is not allowed: must be > 0 rad/s")
    parts = channel_responses(model.plant, omega, outputs=RIDE_QUANTITIES)
    return parts.passive, parts.forced, parts.alpha, parts.beta


# ---------------------------------------------------------------------------------------
# any vehicle: the plant's objective on its one delayed channel
# ---------------------------------------------------------------------------------------
class _PlantTerms:
    """``terms``, ``violated`` and the common keys of ``to_dict`` of an evaluation of the
    plant's objective (one channel or several); subclasses provide ``n_particles``, the
    measured arrays and dicts, ``objective_definition``, ``comfort`` and ``window``."""

    @property
    def terms(self) -> dict[str, np.ndarray]:
        """The weighted terms ``w_i sigma_i / sigma_i,passive``; they sum to :attr:`objective`."""
        return {k: w * np.asarray(self.ratios[k]) for k, w in self.objective_definition.weights}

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

    def _measured_dict(self, pick, violated) -> dict[str, object]:
        """The keys of ``to_dict`` every plant evaluation has, values taken by `pick`."""
        return {"objective": pick(self.objective), "feasible": pick(self.feasible),
                "terms": {k: pick(v) for k, v in self.terms.items()},
                "ratios": {k: pick(v) for k, v in self.ratios.items()},
                "rms": {k: pick(v) for k, v in self.rms.items()},
                "peaks": {k: pick(v) for k, v in self.peaks.items()},
                "passive_rms": dict(self.passive_rms), "weights": dict(self.objective_definition.weights),
                "constraints": {k: pick(v) for k, v in self.constraints.items()},
                "limits": {c.name: c.limit for c in self.objective_definition.constraints if c.kind == "peak"},
                "violated": violated, "window": dict(self.window),
                "window_definition": describe_window(self.window, spectrum=self.spectrum),
                "iso2631": ({"output": self.comfort["output"], "a_w": pick(self.comfort["a_w"]),
                             "passive_a_w": self.comfort["passive_a_w"]} if self.comfort else None)}


@dataclass(frozen=True, eq=False)
class PlantEvaluation(_PlantTerms):
    """The plant's objective and constraints for a swarm ``(g, tau)`` on one channel.

    Attributes
    ----------
    g, tau : ndarray, shape (p,)
    objective, cost : ndarray, shape (p,)
        J (inf where not measured) and J where feasible, else inf.
    feasible : ndarray of bool, shape (p,)
    rms, peaks : dict of str -> ndarray, shape (p,)
        By output name (peaks: the steady state's bound, exact for one line).
    passive_rms : dict of str -> float
    ratios : dict of str -> ndarray
        ``sigma_i / sigma_i,passive`` of the weighted outputs.
    constraints : dict of str -> ndarray of bool
        ``tau_positive``, ``stable`` and the plant's ride constraints.
    objective_definition : RideObjective
    comfort : dict
        ISO 2631-1 at the seat or driver point (:func:`~tdsuspension.metrics.comfort_output`):
        ``output``, ``a_w`` (m/s^2, shape (p,)) and ``passive_a_w``.
    """

    model: str
    channel: str
    g: np.ndarray
    tau: np.ndarray
    objective: np.ndarray
    cost: np.ndarray
    feasible: np.ndarray
    rms: dict
    peaks: dict
    passive_rms: dict
    ratios: dict
    constraints: dict
    objective_definition: RideObjective
    comfort: dict = field(default_factory=dict)
    evaluator: str = "spectral"
    window: dict = field(default_factory=lambda: {"kind": "stationary"})
    spectrum: str | None = None

    @property
    def n_particles(self) -> int:
        return int(self.g.size)

    def particle(self, i: int) -> "PlantEvaluation":
        """Particle `i` alone, as a one-particle evaluation."""
        i = check_real("particle", i, integer=True, low=-self.n_particles, high=self.n_particles - 1)
        i = i % self.n_particles
        pick = lambda v: np.asarray(v)[i:i + 1].copy()  # noqa: E731
        return PlantEvaluation(
            model=self.model, channel=self.channel, g=pick(self.g), tau=pick(self.tau),
            objective=pick(self.objective), cost=pick(self.cost), feasible=pick(self.feasible),
            rms={k: pick(v) for k, v in self.rms.items()}, peaks={k: pick(v) for k, v in self.peaks.items()},
            passive_rms=dict(self.passive_rms), ratios={k: pick(v) for k, v in self.ratios.items()},
            constraints={k: pick(v) for k, v in self.constraints.items()},
            objective_definition=self.objective_definition,
            comfort={**self.comfort, "a_w": pick(self.comfort["a_w"])} if self.comfort else {},
            evaluator=self.evaluator, window=dict(self.window), spectrum=self.spectrum)

    def to_dict(self, particle: int | None = None) -> dict[str, object]:
        """JSON-ready values; one particle gives scalars (default: the only one)."""
        pick, violated = _picker(self, particle)
        return {"evaluator": self.evaluator, "spectrum": self.spectrum, "model": self.model, "channel": self.channel,
                "g": pick(self.g), "tau": pick(self.tau), **self._measured_dict(pick, violated)}


def measure_outputs(names, measured, *, measure) -> tuple[dict, dict, np.ndarray]:
    """RMS values and peaks by output name and ``a_w`` of a swarm: ``measure() -> (rms, peaks,
    a_w)`` of the particles where `measured`, ``inf`` elsewhere."""
    p = measured.size
    rms_values = {k: np.full(p, np.inf) for k in names}
    peaks = {k: np.full(p, np.inf) for k in names}
    a_w = np.full(p, np.inf)
    if measured.any():
        r, b, w = measure()
        for k in names:
            rms_values[k][measured] = r[k]
            peaks[k][measured] = b[k]
        a_w[measured] = w
    return rms_values, peaks, a_w


def ride_constraints(objective, rms_values, passive_rms, peaks, *, measured, tau_ok, stable):
    """``(ride, J, constraints, feasible)`` of the plant's objective: J is ``inf`` where not
    `measured`; the constraints are ``tau_positive``, ``stable`` and the ride ones."""
    ride = objective.evaluate(rms_values, passive_rms, peaks)
    value = np.where(measured, ride.value, np.inf)
    constraints = {"tau_positive": tau_ok, "stable": stable,
                   **{k: measured & v for k, v in ride.constraints.items()}}
    return ride, value, constraints, np.logical_and.reduce(list(constraints.values()))


class _PlantOutputs:
    """The plant's declared objective, its comfort output and the outputs both need (one
    channel or several); subclasses provide ``plant``."""

    @cached_property
    def objective(self) -> RideObjective:
        """The plant's declared objective and constraints (:meth:`RideObjective.for_plant`)."""
        return RideObjective.for_plant(self.plant)

    @cached_property
    def comfort_output(self) -> str:
        """The acceleration output of the ISO 2631-1 comfort (the seat or driver point)."""
        from ..metrics import comfort_output

        return comfort_output(self.plant)

    @property
    def _outputs(self) -> list[str]:
        return list(dict.fromkeys([*self.objective.outputs, self.comfort_output]))


class _PlantEvaluator(_PlantOutputs):
    """The plant's objective for a swarm on one delayed channel: channel checks, the exact
    one-delay stability screen and the assembly of :class:`PlantEvaluation`.

    Subclasses provide ``road``, ``plant``, ``channel``, ``speed``, ``passive_rms``,
    ``_passive_a_w`` and ``_measure(g, tau) -> (rms, peaks, a_w)`` for stable particles
    with ``tau > 0``.
    """

    def _check_plant(self) -> None:
        from ..plant import Plant

        check_instance("plant", self.plant, Plant)
        if not isinstance(self.road, Road):
            raise ParameterError(f"road = {self.road!r} is not allowed: must be a Road")
        if self.channel is None:
            if len(self.plant.channels) != 1:
                raise ParameterError(
                    f"model {self.plant.name!r} with {len(self.plant.channels)} delayed channels is not allowed "
                    "here: the optimiser takes one channel (name it, the others at zero gain)")
            object.__setattr__(self, "channel", self.plant.channel_names[0])
        check_choice("channel", self.channel, self.plant.channel_names)
        others = [c.name for c in self.plant.channels if c.name != self.channel and c.gain != 0]
        if others:
            raise ParameterError(f"channel = {self.channel!r} is not allowed while {', '.join(others)} "
                                 "have nonzero gains: the optimiser takes one delayed channel")

    @cached_property
    def _characteristic(self):
        from ..stability.characteristic import plant_characteristic

        return plant_characteristic(self.plant, channel=self.channel)

    def stable(self, g, tau) -> np.ndarray:
        """The exact one-delay stability test of the swarm (False for tau < 0)."""
        from ..stability.switching import analyze_quasi_polynomial

        g, tau = _swarm(g, tau)
        out = np.zeros(g.shape, dtype=bool)
        for value in np.unique(g):
            at = (g == value) & (tau >= 0)
            if at.any():
                analysis = analyze_quasi_polynomial(self._characteristic.at_gain(float(value)))
                out[at] = analysis.is_stable(tau[at])
        return out

    def evaluate(self, g, tau) -> PlantEvaluation:
        """J, RMS values, peaks and every constraint for the swarm ``(g[i], tau[i])``;
        unstable particles and those with ``tau <= 0`` are never evaluated (``inf``)."""
        g, tau = _swarm(g, tau)
        tau_ok = tau > 0
        stable = self.stable(g, tau)
        measured = tau_ok & stable
        rms_values, peaks, a_w = measure_outputs(self.objective.outputs, measured,
                                                 measure=lambda: self._measure(g[measured], tau[measured]))
        comfort = {"output": self.comfort_output, "a_w": a_w, "passive_a_w": self._passive_a_w}
        ride, objective, constraints, feasible = ride_constraints(self.objective, rms_values, self.passive_rms,
                                                                  peaks, measured=measured, tau_ok=tau_ok,
                                                                  stable=stable)
        return PlantEvaluation(model=self.plant.name, channel=self.channel, g=g, tau=tau, objective=objective,
                               cost=np.where(feasible, objective, np.inf), feasible=feasible, rms=rms_values,
                               peaks=peaks, passive_rms=self.passive_rms, ratios=ride.ratios,
                               constraints=constraints, objective_definition=self.objective, comfort=comfort,
                               evaluator=self.name, window=self._window_info,
                               spectrum=getattr(self, "spectrum", None))

    def __call__(self, swarm) -> np.ndarray:
        """Costs of a swarm of shape (p, 2) = columns (g, tau); ``+inf`` where infeasible."""
        x = check_array("swarm", swarm, ndim=2)
        if x.shape[1] != 2:
            raise ParameterError(f"swarm has shape {x.shape}, which is not allowed: must be (particles, 2) "
                                 "with columns g and tau (s)")
        return self.evaluate(x[:, 0], x[:, 1]).cost


@dataclass(frozen=True, eq=False, kw_only=True)
class PlantSpectralEvaluator(_PlantEvaluator):
    """The plant's declared objective (by output name) from the exact steady state of a
    sum-of-sinusoids road, for a swarm on the plant's one delayed channel.

    Every particle is screened first by the exact one-delay stability analysis of the
    plant (:func:`tdsuspension.stability.characteristic.plant_characteristic`), so an
    unstable particle is never evaluated. The constraints are those of
    :meth:`~tdsuspension.metrics.RideObjective.for_plant` (travel limits, no wheel
    lift-off, weighted accelerations below passive) on the stationary peak bound
    ``sum_i a_i |H(w_i)|`` (exact for one line).

    Parameters
    ----------
    road : Road
        A sum of sinusoids (harmonic, multisine, random).
    plant : Plant
    channel : str, optional
        The delayed channel (default the plant's only one); the others must have zero gain.
    speed : float, optional
        m/s, for the wheelbase delays (default :data:`tdsuspension.frequency.DEFAULT_SPEED`).
    spectrum : {"continuous", "lines"}
        On a random road, the RMS from its continuous spectrum or from the realisation's
        lines (:data:`SPECTRA`, default :data:`DEFAULT_SPECTRUM`); peaks and the ISO 2631-1
        ``a_w`` from the lines either way.
    """

    road: Road
    plant: object
    channel: str | None = None
    speed: float | None = None
    spectrum: str = DEFAULT_SPECTRUM

    name = "spectral"

    _window_info = {"kind": "stationary"}

    def __post_init__(self) -> None:
        self._check_plant()
        if not self.road.has_spectrum:
            raise ParameterError(f"road = {self.road!r} is not allowed for the spectral evaluator: only sums "
                                 "of sinusoids (harmonic, multisine, random)")
        check_spectrum(self.spectrum)

    @property
    def _band(self) -> bool:
        return self.spectrum == "continuous" and has_band_spectrum(self.road)

    @cached_property
    def _parts(self):
        from ..frequency import channel_responses

        return channel_responses(self.plant, self.road.sinusoids().omega, channel=self.channel,
                                 outputs=self._outputs, speed=self.speed)

    @cached_property
    def _quadrature(self) -> BandQuadrature:
        return BandQuadrature(self.plant, self.road, channel=self.channel, outputs=self._outputs, speed=self.speed)

    @cached_property
    def passive_rms(self) -> dict[str, float]:
        if self._band:
            rms_values = self._quadrature.rms(np.zeros(1), np.zeros(1))
            return {k: float(v[0]) for k, v in rms_values.items()}
        lines = self.road.sinusoids()
        rms_values, _ = line_statistics(self._parts.passive, lines.amplitude, lines.phase, lines.omega)
        return {k: float(v) for k, v in rms_values.items()}

    @cached_property
    def _passive_a_w(self) -> float:
        lines = self.road.sinusoids()
        return float(weighted_rms_lines(self._parts.passive[self.comfort_output], lines.amplitude,
                                        lines.phase, lines.omega))

    def _measure(self, g, tau):
        lines = self.road.sinusoids()
        h = self._parts.closed_loop(g, tau)
        r, b = line_statistics(h, lines.amplitude, lines.phase, lines.omega)
        if self._band:
            r = self._quadrature.rms(g, tau)
        return r, b, weighted_rms_lines(h[self.comfort_output], lines.amplitude, lines.phase, lines.omega)


@dataclass(frozen=True, eq=False, kw_only=True)
class PlantTimeDomainEvaluator(_PlantEvaluator):
    """The plant's declared objective from batched time simulations of its one delayed
    channel (:func:`tdsuspension.simulation.simulate`), RMS and peaks over
    ``settle <= t <= duration``; stable particles only (the exact one-delay screen first).

    Parameters
    ----------
    road : Road
    plant : Plant
    duration, settle : float
        Simulated time and start of the window, s (``0 <= settle < duration``).
    dt : float
        Step, s.
    channel, speed
        As in :class:`PlantSpectralEvaluator`.
    hold : {"linear", "cubic"}
    """

    road: Road
    plant: object
    duration: float
    settle: float
    dt: float = 1e-3
    channel: str | None = None
    speed: float | None = None
    hold: str = "linear"

    name = "time"

    def __post_init__(self) -> None:
        self._check_plant()
        check_time_window(self)

    @classmethod
    def from_scenario(cls, scenario, *, plant, **options) -> "PlantTimeDomainEvaluator":
        settings = {"duration": scenario.duration, "settle": scenario.settle, "dt": scenario.dt, **options}
        return cls(road=scenario.road, plant=plant, **settings)

    @property
    def _window_info(self) -> dict:
        return {"kind": "time", "settle": self.settle, "until": self.duration, "dt": self.dt}

    #: Particles simulated per call (bounds the memory of a large swarm).
    chunk = 256

    def _run(self, g, tau) -> dict:
        """(rms, peaks, a_w) of the window for gains `g` and delays `tau` of the channel."""
        j = self.plant.channel_names.index(self.channel)
        k = len(self.plant.channels)
        gains = np.zeros((g.size, k))
        delays = np.zeros((g.size, k))
        gains[:, j], delays[:, j] = g, tau
        return window_statistics(self.plant, self.road, gains=gains, delays=delays, outputs=self._outputs,
                                 comfort_output=self.comfort_output, duration=self.duration, settle=self.settle,
                                 dt=self.dt, speed=self.speed, hold=self.hold, chunk=self.chunk)

    @cached_property
    def _passive(self):
        return self._run(np.zeros(1), np.zeros(1))

    @cached_property
    def passive_rms(self) -> dict[str, float]:
        return {k: float(v[0]) for k, v in self._passive[0].items()}

    @cached_property
    def _passive_a_w(self) -> float:
        return float(self._passive[2][0])

    def _measure(self, g, tau):
        return self._run(g, tau)


def check_time_window(evaluator) -> None:
    """Check `evaluator`'s ``duration``, ``settle`` (``0 <= settle < duration``) and ``dt``
    and set them as floats (on a frozen dataclass)."""
    duration = check_real("duration", evaluator.duration, positive=True)
    settle = check_real("settle", evaluator.settle, nonnegative=True)
    if settle >= duration:
        raise ParameterError(f"settle = {settle!r} is not allowed: must be < duration = {duration!r}")
    object.__setattr__(evaluator, "duration", float(duration))
    object.__setattr__(evaluator, "settle", float(settle))
    object.__setattr__(evaluator, "dt", float(check_real("dt", evaluator.dt, positive=True)))


def window_statistics(plant, road, *, gains, delays, outputs, comfort_output, duration, settle, dt,
                      speed=None, hold="linear", chunk=256) -> tuple[dict, dict, np.ndarray]:
    """RMS, peaks and ISO 2631-1 ``a_w`` over ``settle <= t <= duration`` of batched simulations.

    Parameters
    ----------
    plant : Plant
    road : Road
    gains, delays : ndarray, shape (p, n_channels)
        Every channel's gain and delay (s) per particle.
    outputs : list of str
    comfort_output : str
        The acceleration output weighted by W_k.
    duration, settle, dt : float
        s.

    Returns
    -------
    rms, peaks : dict of str -> ndarray, shape (p,)
        ``inf`` for an unbounded run.
    a_w : ndarray, shape (p,)
        m/s^2.
    """
    from ..metrics import wk_filter
    from ..simulation import simulate

    p = gains.shape[0]
    rms_values = {name: np.empty(p) for name in outputs}
    peaks = {name: np.empty(p) for name in outputs}
    a_w = np.empty(p)
    for start in range(0, p, chunk):
        part = slice(start, start + chunk)
        result = simulate(plant, road, duration=duration, dt=dt, gains=gains[part], delays=delays[part],
                          speed=speed, hold=hold, outputs=outputs, keep_states=False)
        window = result.time >= settle - 1e-9 * dt
        bounded = result.bounded
        for name in outputs:
            x = result.outputs[name][:, window]
            rms_values[name][part] = np.where(bounded, rms(x), np.inf)
            peaks[name][part] = np.where(bounded, peak(x), np.inf)
        # W_k from t = 0: its own transient has died out by the settle time
        weighted = wk_filter(result.outputs[comfort_output], dt)[:, window]
        a_w[part] = np.where(bounded, rms(weighted), np.inf)
    return rms_values, peaks, a_w


#: Evaluators by name.
EVALUATORS = {"time": TimeDomainEvaluator, "spectral": SpectralEvaluator}


def check_scenario(scenario):
    """`scenario` if it has what an evaluator reads (road, duration, settle, dt), else a
    ParameterError naming it (see :mod:`tdsuspension.scenarios`)."""
    if not all(hasattr(scenario, a) for a in ("road", "duration", "settle", "dt")):
        raise refuse("scenario", scenario, "must be a Scenario (tdsuspension.scenarios.get_scenario)")
    return scenario


def make_evaluator(scenario, *, evaluator: str = "time", model: VehicleModel | None = None,
                   **options):
    """The named evaluator (``"time"`` or ``"spectral"``) for a scenario.

    Parameters
    ----------
    scenario : Scenario
        Road, duration, settle time and step (see :mod:`tdsuspension.scenarios`).
    evaluator : {"time", "spectral"}
    model : VehicleModel or Plant, optional
        Vehicle and feedback channel (default Table 1, wheel-displacement feedback); a
        :class:`~tdsuspension.plant.Plant` gives :class:`PlantSpectralEvaluator` or
        :class:`PlantTimeDomainEvaluator` on its one delayed channel, with its declared objective.
    **options
        Keyword options of the evaluator class (``z_max``, ``weights``, ``dt``, the spectral
        evaluators' ``spectrum``, ...).

    Raises
    ------
    ParameterError
        For an unknown evaluator or option.
    """
    from ..plant import Plant

    check_choice("evaluator", evaluator, EVALUATORS)
    check_scenario(scenario)
    if isinstance(model, Plant):
        try:
            if evaluator == "time":
                return PlantTimeDomainEvaluator.from_scenario(scenario, plant=model, **options)
            return PlantSpectralEvaluator(road=scenario.road, plant=model, **options)
        except TypeError as exc:
            raise ParameterError(f"an option of the {evaluator} evaluator is not allowed: {exc}") from None
    if model is not None:
        check_instance("model", model, VehicleModel, "VehicleModel, Plant or None")
    try:
        return EVALUATORS[evaluator].from_scenario(scenario, model=model, **options)
    except TypeError as exc:
        raise ParameterError(f"an option of the {evaluator} evaluator is not allowed: {exc}") from None
