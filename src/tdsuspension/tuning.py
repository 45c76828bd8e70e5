"""Exact steady state of linear controllers on sinusoidal roads, and gain tuning on Eq. (15).

For a road that is a sum of sinusoids ``x_r = sum_i a_i sin(w_i t + phi_i)`` and a linear,
stable closed loop, the steady-state output is ``sum_i a_i |H(w_i)| sin(w_i t + phi_i +
arg H(w_i))`` with the closed-loop transfer function H of
:meth:`tdsuspension.controllers.Controller.transfer_function`. Its mean square over a long
window is ``sum_i a_i^2 |H(w_i)|^2 / 2`` (distinct frequencies; exact for a whole number
of common periods, the limit for long windows): :func:`steady_state_rms`.

The paper's objective, Eq. (15) (the weights as the errata sheet says):

``J = sum_i mu_i sigma_i / sigma_i,passive``,  ``mu = (0.3, 0.3, 0.2, 0.2)``

over passenger acceleration, body acceleration, suspension deflection and tyre dynamic
load, with the constraints of Eq. (19): ``sigma_1 < sigma_1,passive``,
``sigma_2 < sigma_2,passive``, suspension travel ``<= z_max``, tyre dynamic load ``<=``
the static load, and a stable closed loop (here: a decay rate of at least
`stability_margin`). :func:`steady_state_objective` evaluates it; :func:`tune` minimises
it over named controller parameters (log-spaced grid, then Nelder-Mead in log space,
deterministic). This is how the defaults of the comparison controllers were chosen
(:data:`tdsuspension.controllers.TUNED_PARAMETERS`, :data:`TUNING_SPACES`).
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ._validation import check_choice, check_real
from .errors import ParameterError
from .frequency import line_statistics
from .metrics import DEFAULT_Z_MAX, OBJECTIVE_WEIGHTS, RIDE_QUANTITIES, RideObjective, check_objective_weights

__all__ = [
    "PAPER_OBJECTIVE_WEIGHTS",
    "DEFAULT_STABILITY_MARGIN",
    "TUNING_SPACES",
    "steady_state_rms",
    "steady_state_amplitude_bound",
    "SteadyStateObjective",
    "steady_state_objective",
    "time_domain_objective",
    "TuningResult",
    "tune",
    "tuned_gains",
    "plant_steady_state_objective",
    "passive_steady_state_rms",
    "tuned_plant_gains",
    "tuned_controller",
]

#: mu_1..mu_4 of Eq. (15) (:data:`tdsuspension.metrics.OBJECTIVE_WEIGHTS`, the one definition).
PAPER_OBJECTIVE_WEIGHTS = OBJECTIVE_WEIGHTS

#: Required closed-loop decay rate of a tuned design, 1/s: every mode decays at least
#: like e^{-0.5 t}. The paper's optima have 1.75 (harmonic) and 0.70 (random).
DEFAULT_STABILITY_MARGIN = 0.5

#: The parameters tuned for each controller and their search bounds (log-spaced).
TUNING_SPACES: dict[str, dict[str, tuple[float, float]]] = {
    "backstepping": {"k_a": (0.05, 50.0), "k_b": (10.0, 1e5), "wheel_damping": (1.0, 1e4)},
    "skyhook": {"c_sky": (10.0, 1e6)},
    "skyhook-semiactive": {"c_sky": (10.0, 1e6)},
}


def _lines(road):
    if not getattr(road, "has_spectrum", False):
        raise ParameterError(
            f"road = {road!r} is not allowed here: the exact steady state needs a sum of "
            "sinusoids (harmonic, multisine or random road)")
    return road.sinusoids()


def steady_state_rms(controller, model, road, *, quantities: Sequence[str] = RIDE_QUANTITIES) -> dict[str, float]:
    """Exact steady-state RMS of outputs of a linear, stable closed loop on a sinusoidal road.

    ``sigma^2 = sum_i a_i^2 |H(w_i)|^2 / 2`` (see the module docstring).

    Parameters
    ----------
    controller : Controller
        A linear controller (no saturation, not semi-active).
    model : VehicleModel or VehicleParameters or None
    road : Road
        With ``has_spectrum``.
    quantities : sequence of str
        Output names.

    Returns
    -------
    dict of str -> float
        In the outputs' units.
    """
    return {q: float(v) for q, v in _line_statistics(controller, model, road, quantities)[0].items()}


def steady_state_amplitude_bound(controller, model, road, *, quantities: Sequence[str] = RIDE_QUANTITIES) -> dict[str, float]:
    """``sum_i a_i |H(w_i)|``: an upper bound of the steady-state peak (exact for one sine)."""
    return {q: float(v) for q, v in _line_statistics(controller, model, road, quantities)[1].items()}


def _check_controller(controller) -> None:
    from .controllers import Controller

    if not isinstance(controller, Controller):
        raise ParameterError(f"controller = {controller!r:.60} is not allowed: must be a Controller "
                             "(tdsuspension.controllers)", parameter="controller", value=controller)


def _line_statistics(controller, model, road, quantities):
    _check_controller(controller)
    # the same stationary statistics as the optimiser's spectral evaluator
    lines = _lines(road)
    h = controller.transfer_function(model, lines.omega, outputs=quantities)
    return line_statistics(h, lines.amplitude, lines.phase, lines.omega)


@dataclass(frozen=True)
class SteadyStateObjective:
    """Eq. (15) in steady state, with the constraints of Eq. (19).

    Attributes
    ----------
    value : float
        J (inf if the loop is not stable enough).
    terms : dict of str -> float
        ``sigma_i / sigma_i,passive``.
    rms, passive_rms : dict of str -> float
    peak_bound : dict of str -> float
        Upper bounds of the steady-state peaks (exact for a harmonic road).
    spectral_abscissa : float
        1/s.
    constraints : dict of str -> bool
        Each constraint of Eq. (19) and the stability margin.
    feasible : bool
    """

    value: float
    terms: dict
    rms: dict
    passive_rms: dict
    peak_bound: dict
    spectral_abscissa: float
    constraints: dict
    feasible: bool

    def to_dict(self) -> dict[str, object]:
        return dataclasses.asdict(self)


def steady_state_objective(controller, model, road, *, weights: Sequence[float] = PAPER_OBJECTIVE_WEIGHTS,
                           z_max: float = DEFAULT_Z_MAX,
                           stability_margin: float = 0.0) -> SteadyStateObjective:
    """The paper's Eq. (15) objective in steady state, exactly (frequency domain).

    Parameters
    ----------
    controller : Controller
        Linear.
    model : VehicleModel or VehicleParameters or None
    road : Road
        A sum of sinusoids.
    weights : sequence of 4 float
        mu of Eq. (15).
    z_max : float
        Suspension working space, m.
    stability_margin : float
        Required decay rate, 1/s (0: plain asymptotic stability).

    Returns
    -------
    SteadyStateObjective
    """
    from .controllers import Passive
    from .controllers.vehicle import _parameters, _static_tire_load

    _check_controller(controller)
    model = _parameters(model)
    margin = check_real("stability_margin", stability_margin, nonnegative=True)
    z_max = check_real("z_max", z_max, positive=True)
    mu = check_objective_weights(weights)
    stab = controller.stability(model)
    stable_enough = stab.stable and stab.spectral_abscissa <= -margin
    passive = steady_state_rms(Passive(), model, road)
    if not stab.stable:
        inf = {q: math.inf for q in RIDE_QUANTITIES}
        return SteadyStateObjective(value=math.inf, terms=inf, rms=inf, passive_rms=passive, peak_bound=inf,
                                    spectral_abscissa=stab.spectral_abscissa,
                                    constraints={"stability_margin": False}, feasible=False)
    rms_values, bounds = _line_statistics(controller, model, road, RIDE_QUANTITIES)
    rms = {q: float(v) for q, v in rms_values.items()}
    bound = {q: float(v) for q, v in bounds.items()}
    stack = RideObjective.paper(weights=mu, z_max=z_max, static_load=_static_tire_load(model))
    ride = stack.evaluate(rms, passive, bound)
    value, terms = ride.value, ride.ratios
    constraints = {**ride.constraints, "stability_margin": bool(stable_enough)}
    return SteadyStateObjective(value=value, terms=terms, rms=rms, passive_rms=passive, peak_bound=bound,
                                spectral_abscissa=stab.spectral_abscissa, constraints=constraints,
                                feasible=all(constraints.values()))


@dataclass(frozen=True)
class TuningResult:
    """Result of :func:`tune`.

    Attributes
    ----------
    controller : Controller
        The tuned controller.
    parameters : dict of str -> float
        The tuned values.
    objective : SteadyStateObjective
        At the tuned values.
    evaluations : int
    success : bool
        True if a feasible point was found.
    """

    controller: object
    parameters: dict
    objective: SteadyStateObjective
    evaluations: int
    success: bool

    def to_dict(self) -> dict[str, object]:
        return {"controller": self.controller.name, "parameters": self.parameters,
                "objective": self.objective.to_dict(), "evaluations": self.evaluations,
                "success": self.success}


def time_domain_objective(controller, model, road, *, duration: float, settle: float,
                          dt: float = 1e-3, weights: Sequence[float] = PAPER_OBJECTIVE_WEIGHTS,
                          z_max: float = DEFAULT_Z_MAX, stability_margin: float = 0.0,
                          passive=None) -> SteadyStateObjective:
    """Eq. (15) from a time simulation over ``[settle, duration]`` (any controller).

    The paper's way of evaluating the objective; needed for nonlinear controllers
    (saturation, semi-active). Peaks are the simulated ones. `passive` may carry a
    precomputed passive :class:`~tdsuspension.metrics.RideMetrics` of the same window.
    """
    from .controllers import Passive
    from .controllers.vehicle import _parameters, _static_tire_load
    from .models.paper import seat_quarter_car as _preset
    from .metrics import ride_metrics

    _check_controller(controller)
    model = _parameters(model)
    mu = check_objective_weights(weights)
    stab = controller.stability(model)
    if passive is None:
        passive = ride_metrics(Passive().simulate(_preset(model), road, duration=duration, dt=dt), settle=settle)
    p_rms = {q: float(passive.rms[q][0]) for q in RIDE_QUANTITIES}
    inf = {q: math.inf for q in RIDE_QUANTITIES}
    if not stab.stable:
        return SteadyStateObjective(value=math.inf, terms=inf, rms=inf, passive_rms=p_rms, peak_bound=inf,
                                    spectral_abscissa=stab.spectral_abscissa,
                                    constraints={"stability_margin": False}, feasible=False)
    result = controller.simulate(_preset(model), road, duration=duration, dt=dt, check_stability=False,
                                 outputs=RIDE_QUANTITIES)
    m = ride_metrics(result, settle=settle)
    rms = {q: float(m.rms[q][0]) for q in RIDE_QUANTITIES}
    peak = {q: float(m.peak[q][0]) for q in RIDE_QUANTITIES}
    if not bool(result.stable[0]):
        return SteadyStateObjective(value=math.inf, terms=inf, rms=inf, passive_rms=p_rms, peak_bound=inf,
                                    spectral_abscissa=stab.spectral_abscissa,
                                    constraints={"stability_margin": False}, feasible=False)
    stack = RideObjective.paper(weights=mu, z_max=z_max, static_load=_static_tire_load(model))
    ride = stack.evaluate(rms, p_rms, peak)
    value, terms = ride.value, ride.ratios
    constraints = {**ride.constraints, "stability_margin": bool(stab.spectral_abscissa <= -stability_margin)}
    return SteadyStateObjective(value=value, terms=terms, rms=rms, passive_rms=p_rms, peak_bound=peak,
                                spectral_abscissa=stab.spectral_abscissa, constraints=constraints,
                                feasible=all(constraints.values()))


def tune(controller, model, road, *, space: Mapping[str, tuple[float, float]] | None = None,
         weights: Sequence[float] = PAPER_OBJECTIVE_WEIGHTS, z_max: float = DEFAULT_Z_MAX,
         stability_margin: float = DEFAULT_STABILITY_MARGIN, grid_points: int = 9,
         max_evaluations: int = 2000, evaluator: str = "spectral", duration: float | None = None,
         settle: float | None = None, dt: float = 1e-3) -> TuningResult:
    """Tune a controller's parameters on the Eq. (15) objective.

    A log-spaced grid over `space` (``grid_points`` per parameter) finds a start, then
    Nelder-Mead in the logarithms of the parameters refines it; infeasible points
    (Eq. 19 or the stability margin violated) are rejected. Deterministic.

    Parameters
    ----------
    controller : Controller
        Template; the parameters of `space` are replaced (:func:`dataclasses.replace`).
    model : VehicleModel or VehicleParameters or None
    road : Road
        A sum of sinusoids for the spectral evaluator; any road for the time one.
    space : mapping of str -> (low, high), optional
        Parameters and bounds (> 0); default :data:`TUNING_SPACES` for the controller.
    weights, z_max, stability_margin
        As in :func:`steady_state_objective` (margin default
        :data:`DEFAULT_STABILITY_MARGIN`).
    grid_points : int
        Grid points per parameter.
    max_evaluations : int
        Budget of the Nelder-Mead stage.
    evaluator : {"spectral", "time"}
        Exact steady state (linear controllers) or a time simulation over
        ``[settle, duration]`` (:func:`time_domain_objective`; nonlinear controllers).
    duration, settle, dt : float
        Time evaluator only (s).

    Returns
    -------
    TuningResult
    """
    from scipy.optimize import minimize

    from .controllers import Passive
    from .controllers.vehicle import _parameters, _static_tire_load
    from .models.paper import seat_quarter_car as _preset

    _check_controller(controller)
    model = _parameters(model)
    check_choice("evaluator", evaluator, ("spectral", "time"))
    if evaluator == "time":
        if duration is None or settle is None:
            raise ParameterError("duration and settle = None are not allowed with evaluator 'time': give both")
        from .metrics import ride_metrics

        passive = ride_metrics(Passive().simulate(_preset(model), road, duration=duration, dt=dt), settle=settle)

        def evaluate(ctrl):
            return time_domain_objective(ctrl, model, road, duration=duration, settle=settle, dt=dt,
                                         weights=weights, z_max=z_max, stability_margin=stability_margin,
                                         passive=passive)
    else:
        def evaluate(ctrl):
            return steady_state_objective(ctrl, model, road, weights=weights, z_max=z_max,
                                          stability_margin=stability_margin)
    if space is None:
        if controller.name not in TUNING_SPACES:
            raise ParameterError(f"controller {controller.name!r} is not allowed without `space`: "
                                 f"default spaces exist for {', '.join(TUNING_SPACES)}")
        space = TUNING_SPACES[controller.name]
    names = list(space)
    lo = np.log(np.array([space[n][0] for n in names], dtype=float))
    hi = np.log(np.array([space[n][1] for n in names], dtype=float))
    if not np.all(np.isfinite(lo)) or np.any(hi <= lo):
        raise ParameterError(f"space = {dict(space)!r} is not allowed: bounds must be 0 < low < high")
    grid_points = check_real("grid_points", grid_points, integer=True, low=2)
    count = [0]

    def build(logp):
        values = dict(zip(names, (float(v) for v in np.exp(logp))))
        return dataclasses.replace(controller, **values), values

    def penalised(logp) -> float:
        count[0] += 1
        if np.any(logp < lo - 1e-12) or np.any(logp > hi + 1e-12):
            return 1e6 + float(np.sum(np.maximum(lo - logp, 0) + np.maximum(logp - hi, 0)))
        ctrl, _ = build(logp)
        obj = evaluate(ctrl)
        if not obj.feasible:
            # a smooth penalty keeps the search moving back towards the feasible set
            return 1e3 + max(0.0, obj.spectral_abscissa + stability_margin) if math.isfinite(
                obj.spectral_abscissa) else 1e6
        return obj.value

    best, best_x = math.inf, None
    axes = [np.linspace(a, b, grid_points) for a, b in zip(lo, hi)]
    for point in itertools.product(*axes):
        x = np.array(point)
        v = penalised(x)
        if v < best:
            best, best_x = v, x
    res = minimize(penalised, best_x, method="Nelder-Mead",
                   options={"maxfev": int(max_evaluations), "xatol": 1e-6, "fatol": 1e-10})
    x = res.x if res.fun <= best else best_x
    ctrl, values = build(x)
    obj = evaluate(ctrl)
    return TuningResult(controller=ctrl, parameters=values, objective=obj, evaluations=count[0],
                        success=bool(obj.feasible))


def tuned_gains(template, scenario: str, model=None) -> dict[str, float]:
    """The gains of `template`'s kind tuned on the Eq. (15) objective for a scenario and vehicle.

    For the paper's vehicle (Table 1, or `model` None) the stored
    :data:`~tdsuspension.controllers.TUNED_PARAMETERS`; for another vehicle :func:`tune` from
    the same search space (:data:`TUNING_SPACES`) with the same evaluator (exact steady state;
    a time simulation of the scenario for the clipped skyhook), so that a baseline is as
    well tuned for the vehicle compared as for the paper's (seconds; cached per vehicle and
    scenario).

    Parameters
    ----------
    template : Controller
        A Backstepping or Skyhook (its kind: ``template.name``).
    scenario : str
        ``"paper-harmonic"`` or ``"paper-random"``.
    model : VehicleModel or VehicleParameters, optional
        The vehicle (default Table 1).

    Returns
    -------
    dict of str -> float
        The gains by parameter name.

    Raises
    ------
    ParameterError
        If no gains of the space satisfy the constraints for this vehicle.
    """
    from .controllers.vehicle import _parameters, _static_tire_load
    from .controllers.tuned import _tuned

    _check_controller(template)
    kind = template.name
    stored = _tuned(kind, scenario)
    parameters = _parameters(model)
    if parameters == _parameters(None):      # Table 1
        return stored
    return dict(_retuned(type(template), kind, scenario, parameters))


@functools.lru_cache(maxsize=32)
def _retuned(cls, kind: str, scenario: str, parameters) -> tuple:
    from .controllers.vehicle import _parameters, _static_tire_load
    from .scenarios import get_scenario

    sc = get_scenario(scenario)
    model = parameters
    template = cls(semi_active=True) if kind == "skyhook-semiactive" else cls()
    if kind == "skyhook-semiactive":
        result = tune(template, model, sc.road, evaluator="time", duration=sc.duration, settle=sc.settle,
                      dt=sc.dt, max_evaluations=60)
    else:
        result = tune(template, model, sc.road)
    if not result.success:
        table1 = _parameters(None).to_dict()
        changed = ", ".join(f"{k} = {v:g}" for k, v in parameters.to_dict().items() if v != table1[k])
        raise ParameterError(
            f"the {kind} baseline is not allowed for this vehicle ({changed}): no gains in "
            f"{dict(TUNING_SPACES[kind])!r} keep the Eq. (19) constraints with a decay rate of at least "
            f"{DEFAULT_STABILITY_MARGIN:g} 1/s on {scenario}")
    return tuple(sorted(result.parameters.items()))


def plant_steady_state_objective(controller, plant, road, *, stability_margin: float = 0.0,
                                 passive_rms: Mapping[str, float] | None = None) -> SteadyStateObjective:
    """The Eq. (15)-style objective of `plant` in steady state, exactly (frequency domain).

    ``J = sum_i w_i sigma_i / sigma_i,passive`` over the plant's declared objective outputs
    with its constraints (:meth:`tdsuspension.metrics.RideObjective.for_plant`: weighted
    accelerations below passive, travel limits, no lift-off, on the steady-state peak
    bounds; an output the road does not excite, passive RMS below 1e-9 of the largest of its
    quantity, is left out), the closed loop of :meth:`Controller.plant_transfer_function` on the road's
    lines, and a decay rate of at least `stability_margin` (1/s) from the eigenvalues of
    :meth:`Controller.plant_stability`.

    Parameters
    ----------
    controller : Controller
        Linear, defined on `plant`.
    plant : Plant
    road : Road
        A sum of sinusoids.
    stability_margin : float
        Required decay rate, 1/s.
    passive_rms : mapping of output name -> float, optional
        The passive suspension's steady-state RMS of the objective's outputs on `road`
        (default: computed here; a tuning loop computes it once, :func:`passive_steady_state_rms`).

    Returns
    -------
    SteadyStateObjective
    """
    from .plant import as_plant

    _check_controller(controller)
    plant = as_plant(plant)
    margin = check_real("stability_margin", stability_margin, nonnegative=True)
    stack = RideObjective.for_plant(plant)
    outputs = stack.outputs
    lines = _lines(road)
    speed = getattr(road, "speed", None)

    def stats(ctrl):
        h = ctrl.plant_transfer_function(plant, lines.omega, outputs=outputs, speed=speed)
        rms, bound = line_statistics(h, lines.amplitude, lines.phase, lines.omega)
        return {q: float(v) for q, v in rms.items()}, {q: float(v) for q, v in bound.items()}

    if passive_rms is None:
        passive = passive_steady_state_rms(plant, road)
    else:
        missing = [q for q in outputs if q not in passive_rms]
        if missing:
            raise ParameterError(f"passive_rms has no {missing[0]!r}, which is not allowed: give the passive RMS of "
                                 f"every objective output ({', '.join(outputs)})", parameter="passive_rms")
        passive = {q: float(passive_rms[q]) for q in outputs}
    stab = controller.plant_stability(plant)
    if not stab.stable:
        inf = {q: math.inf for q in outputs}
        return SteadyStateObjective(value=math.inf, terms=inf, rms=inf, passive_rms=passive, peak_bound=inf,
                                    spectral_abscissa=stab.spectral_abscissa,
                                    constraints={"stability_margin": False}, feasible=False)
    rms, bound = stats(controller)
    ride = _excited(stack, plant, passive).evaluate(rms, passive, bound)
    constraints = {**ride.constraints, "stability_margin": bool(stab.spectral_abscissa <= -margin)}
    return SteadyStateObjective(value=ride.value, terms=ride.ratios, rms=rms, passive_rms=passive,
                                peak_bound=bound, spectral_abscissa=stab.spectral_abscissa,
                                constraints=constraints, feasible=all(constraints.values()))


def passive_steady_state_rms(plant, road) -> dict[str, float]:
    """The passive suspension's exact steady-state RMS of `plant`'s objective outputs on
    `road` (a sum of sinusoids), in the outputs' units: the reference of
    :func:`plant_steady_state_objective`."""
    from .controllers import Passive
    from .plant import as_plant

    plant = as_plant(plant)
    lines = _lines(road)
    outputs = RideObjective.for_plant(plant).outputs
    h = Passive().plant_transfer_function(plant, lines.omega, outputs=outputs, speed=getattr(road, "speed", None))
    rms, _ = line_statistics(h, lines.amplitude, lines.phase, lines.omega)
    return {q: float(v) for q, v in rms.items()}


#: An output whose passive RMS is below this fraction of the largest passive RMS of its
#: quantity is not excited by the road (a roll acceleration on one profile for both tracks):
#: its ratio to passive is rounding noise, and it leaves the objective and its constraints.
_UNEXCITED = 1e-9


def _excited(stack, plant, passive: dict):
    """`stack` without the terms and below-passive constraints of outputs the road does not excite."""
    from .metrics import RideObjective

    quantity = {o.name: o.quantity for o in plant.outputs}
    scale: dict = {}
    for q, v in passive.items():
        scale[quantity[q]] = max(scale.get(quantity[q], 0.0), abs(v))
    quiet = {q for q, v in passive.items() if abs(v) <= _UNEXCITED * scale[quantity[q]]}
    if not quiet:
        return stack
    weights = tuple((q, w) for q, w in stack.weights if q not in quiet)
    if not any(w > 0 for _, w in weights):
        return stack
    constraints = tuple(c for c in stack.constraints if not (c.kind == "below_passive" and c.output in quiet))
    return RideObjective(weights=weights, constraints=constraints)


#: Tuned skyhook gains by (kind, scenario, plant): a Plant is frozen and hashes by content.
_PLANT_TUNED: dict = {}
_INFEASIBLE = 1e3


def tuned_plant_gains(template, scenario: str, plant) -> dict[str, float]:
    """``c_sky`` of a skyhook tuned for any plant by the rule of :func:`tuned_gains`.

    On the paper's vehicle (:func:`tdsuspension.models.paper.paper_parameters` decides by
    structure) the gains of :func:`tuned_gains` for its parameters; on another plant the
    bounded 1-D search of :data:`TUNING_SPACES` (a log-spaced grid of 41 points, then
    bounded Brent in ``log c_sky`` between the best point's neighbours) on
    :func:`plant_steady_state_objective` over the scenario's road, with a decay rate of at
    least :data:`DEFAULT_STABILITY_MARGIN`. The clipped (semi-active) skyhook, not linear,
    is tuned the same way on the objective of a plant time simulation of the scenario (its
    duration, settle and step; the same grid, then at most 25 bounded steps), as on the
    paper's vehicle. Cached per plant content and scenario.

    Parameters
    ----------
    template : Controller
        A Skyhook (ideal or clipped).
    scenario : str
        ``"paper-harmonic"`` or ``"paper-random"``.
    plant : Plant

    Returns
    -------
    dict of str -> float
        ``{"c_sky": N s/m}``.

    Raises
    ------
    ParameterError
        If no gain of the space satisfies the constraints on this plant.
    """
    from .controllers import Skyhook
    from .models.paper import paper_parameters
    from .plant import as_plant

    _check_controller(template)
    plant = as_plant(plant)
    if template.name not in ("skyhook", "skyhook-semiactive"):
        raise ParameterError(f"template = {template.name!r} is not allowed: tuned on a plant are skyhook and "
                             "skyhook-semiactive")
    parameters = paper_parameters(plant)
    if parameters is not None:
        return tuned_gains(template, scenario, parameters)
    key = (template.name, scenario, plant)
    if key not in _PLANT_TUNED:
        _PLANT_TUNED[key] = _tune_plant_skyhook(Skyhook(semi_active=template.semi_active), scenario, plant)
    return {"c_sky": _PLANT_TUNED[key]}


def _plant_time_objective(controller, plant, scenario, passive=None) -> SteadyStateObjective:
    """The objective of :func:`plant_steady_state_objective` from a plant time simulation of
    `scenario` over ``[settle, duration]`` (RMS and peaks simulated); `passive` the passive
    RMS of the same window."""
    from .controllers import Passive
    from .simulation import simulate

    stack = RideObjective.for_plant(plant)
    outputs = stack.outputs

    def run(ctrl):
        result = simulate(ctrl.closed_loop_plant(plant), scenario.road, duration=scenario.duration,
                          dt=scenario.dt, outputs=outputs, force_law=ctrl.plant_force_law(plant),
                          keep_states=False, check_stability=False)
        if not bool(result.bounded[0]):
            return {q: math.inf for q in outputs}, {q: math.inf for q in outputs}
        window = result.time >= scenario.settle - 1e-9 * result.dt
        y = {q: result.outputs[q][0, window] for q in outputs}
        return ({q: float(np.sqrt(np.mean(v * v))) for q, v in y.items()},
                {q: float(np.max(np.abs(v))) for q, v in y.items()})

    if passive is None:
        passive = run(Passive())[0]
    stab = controller.plant_stability(plant)
    rms, peak = run(controller)
    ride = _excited(stack, plant, passive).evaluate(rms, passive, peak)
    constraints = {**ride.constraints,
                   "stability_margin": bool(stab.spectral_abscissa <= -DEFAULT_STABILITY_MARGIN)}
    return SteadyStateObjective(value=ride.value, terms=ride.ratios, rms=rms, passive_rms=passive,
                                peak_bound=peak, spectral_abscissa=stab.spectral_abscissa,
                                constraints=constraints, feasible=all(constraints.values()))


def _tune_plant_skyhook(template, scenario: str, plant) -> float:
    from scipy.optimize import minimize_scalar

    from .controllers import Passive
    from .scenarios import get_scenario

    sc = get_scenario(scenario)
    low, high = TUNING_SPACES[template.name]["c_sky"]
    if template.semi_active:
        passive = _plant_time_objective(Passive(), plant, sc).rms
        points, steps = 41, 25

        def evaluate(ctrl):
            return _plant_time_objective(ctrl, plant, sc, passive)
    else:
        points, steps = 41, 500
        passive = passive_steady_state_rms(plant, sc.road)      # J's reference, once for the search

        def evaluate(ctrl):
            return plant_steady_state_objective(ctrl, plant, sc.road, stability_margin=DEFAULT_STABILITY_MARGIN,
                                                passive_rms=passive)

    def objective(logc: float) -> float:
        obj = evaluate(dataclasses.replace(template, c_sky=float(np.exp(logc))))
        if obj.feasible:
            return obj.value
        # a finite penalty above every feasible J keeps the bounded search well defined
        excess = obj.spectral_abscissa + DEFAULT_STABILITY_MARGIN
        return _INFEASIBLE + (max(0.0, excess) if math.isfinite(excess) else _INFEASIBLE)

    grid = np.linspace(math.log(low), math.log(high), points)
    values = np.array([objective(x) for x in grid])
    if not np.any(values < _INFEASIBLE):
        raise ParameterError(
            f"the {template.name} baseline is not allowed for model {plant.name!r} (plant): no c_sky in "
            f"[{low:g}, {high:g}] N s/m keeps its objective's constraints with a decay rate of at least "
            f"{DEFAULT_STABILITY_MARGIN:g} 1/s on {scenario}")
    i = int(np.argmin(values))
    a, b = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
    res = minimize_scalar(objective, bounds=(a, b), method="bounded", options={"xatol": 1e-6, "maxiter": steps})
    best = float(res.x) if res.fun <= values[i] else float(grid[i])
    return float(np.exp(best))


def tuned_controller(name: str, *, scenario: str | None = None, model=None, plant=None, **options):
    """:func:`tdsuspension.controllers.controller_for` with backstepping and skyhook tuned for
    `model` (:func:`tuned_gains`; the stored gains for Table 1).

    Parameters
    ----------
    name : str
        A registry name (:data:`tdsuspension.controllers.CONTROLLERS`).
    scenario : str, optional
        As in ``controller_for`` (the gains of a road other than the paper's two are those
        of ``paper-random``).
    model : VehicleModel or VehicleParameters, optional
        The vehicle (default Table 1).
    plant : Plant, optional
        A plant the controller acts on instead: skyhook (ideal or clipped) gets
        :func:`tuned_plant_gains` for it, recorded as ``tuned_for`` (the paper's preset keeps
        the gains of `model`).
    **options
        The other arguments of ``controller_for`` (``road``, ``g``, ``tau``,
        ``force_limit``, ``sensor``, ``actuator``).

    Returns
    -------
    Controller
    """
    from .controllers import controller_for
    from .models.paper import paper_parameters
    from .plant import as_plant

    plant = None if plant is None else as_plant(plant)
    controller = controller_for(name, scenario=scenario, model=model, **options)
    tuned_for = scenario if scenario in ("paper-harmonic", "paper-random") else "paper-random"
    if (plant is not None and name in ("skyhook", "skyhook-semiactive")
            and paper_parameters(plant) is None and np.any(controller.plant_gains(plant)[0])):
        return dataclasses.replace(controller, **tuned_plant_gains(controller, tuned_for, plant),
                                   tuned_for=f"{plant.name} on {tuned_for}")
    if name not in TUNING_SPACES or model is None:
        return controller
    return dataclasses.replace(controller, **tuned_gains(controller, tuned_for, model))
