"""The paper's objective, Eq. (15), and the ride constraints of Eq. (19); a plant's declared
objective (:class:`RideObjective`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validation import check_array, check_choice
from ..errors import ParameterError
from .ride import DEFAULT_Z_MAX, RIDE_QUANTITIES

__all__ = ["OBJECTIVE_WEIGHTS", "OBJECTIVE_CONSTRAINTS", "paper_objective", "objective_constraints", "RideObjective", "RideConstraint", "ObjectiveValue", "check_objective_weights"]


#: The weights mu_1..mu_4 of the paper's objective, Eq. (15), in the order of
#: :data:`RIDE_QUANTITIES` (the errata sheet: 0.3/0.3/0.2/0.2).
OBJECTIVE_WEIGHTS = (0.3, 0.3, 0.2, 0.2)

#: The ride constraints of Eq. (19) that :func:`objective_constraints` checks (with Eq.
#: 16-18); stability and ``tau > 0`` are the caller's (they decide whether a ride is
#: measured at all).
OBJECTIVE_CONSTRAINTS = (
    "passenger_acceleration_below_passive",    # sigma_1 < sigma_1,passive
    "body_acceleration_below_passive",         # sigma_2 < sigma_2,passive
    "suspension_travel",                       # max |x_s - x_u| <= z_max       (Eq. 16)
    "tire_load",                               # max |k3 (x_u - x_r)| <= F      (Eq. 17-18)
)


# ---------------------------------------------------------------------------------------
# the paper's objective, Eq. (15), and the ride constraints of Eq. (19)
# ---------------------------------------------------------------------------------------
def check_objective_weights(weights) -> tuple[float, ...]:
    """mu_1..mu_4 of Eq. (15) as floats: four values >= 0, not all zero."""
    from .._validation import check_array

    mu = check_array("weights", weights, ndim=1)
    if mu.shape != (len(RIDE_QUANTITIES),) or np.any(mu < 0) or not np.any(mu > 0):
        raise ParameterError(
            f"weights = {mu.tolist()} is not allowed: must be {len(RIDE_QUANTITIES)} values >= 0 "
            f"(not all zero), one per {', '.join(RIDE_QUANTITIES)}")
    return tuple(float(x) for x in mu)


@dataclass(frozen=True)
class RideConstraint:
    """One ride constraint of an Eq. (19)-like objective.

    ``kind = "below_passive"``: the output's RMS must be below the passive one;
    ``kind = "peak"``: the output's largest magnitude must be ``<= limit`` (m for a
    deflection, N for a load).
    """

    name: str
    output: str
    kind: str
    limit: float = math.inf

    def to_dict(self) -> dict[str, object]:
        return {"name": self.name, "output": self.output, "kind": self.kind, "limit": self.limit}


@dataclass(frozen=True)
class ObjectiveValue:
    """J, its ratios and the ride constraints of :meth:`RideObjective.evaluate`."""

    value: object
    ratios: dict
    constraints: dict

    def to_dict(self) -> dict[str, object]:
        def plain(x):
            return x.tolist() if isinstance(x, np.ndarray) else x

        return {"value": plain(self.value), "ratios": {k: plain(v) for k, v in self.ratios.items()},
                "constraints": {k: plain(v) for k, v in self.constraints.items()}}


#: An output whose passive RMS is at most this fraction of the largest passive RMS of its
#: quantity is not excited by the road (:meth:`RideObjective.excited`).
UNEXCITED = 1e-9


@dataclass(frozen=True)
class RideObjective:
    """An Eq. (15)-like fitness by output name, ``J = sum_i w_i sigma_i / sigma_i,passive``,
    with ride constraints (Eq. 19): the one objective stack of the optimiser's evaluators
    and the controller tuning.

    Attributes
    ----------
    weights : tuple of (output name, weight)
        In the order the terms are summed.
    constraints : tuple of RideConstraint
    quantities : tuple of (output name, quantity)
        What each output measures (``"acceleration"``, ``"deflection"``, ...; from the
        plant's outputs): an output whose passive RMS is roundoff beside the largest passive
        RMS of its quantity is not excited by the road and leaves J (:meth:`excited`).
    """

    weights: tuple
    constraints: tuple = ()
    quantities: tuple = ()

    def __post_init__(self) -> None:
        items = self.weights
        if isinstance(items, (str, bytes)) or not hasattr(items, "__iter__") or not all(
                isinstance(i, (tuple, list)) and len(i) == 2 for i in items):
            raise ParameterError(f"weights = {items!r:.60} is not allowed: must be (output name, weight) pairs",
                                 parameter="weights", value=items)
        try:
            weights = tuple((str(k), float(v)) for k, v in items)
        except (TypeError, ValueError):
            raise ParameterError(f"weights = {items!r:.60} is not allowed: each weight must be a number",
                                 parameter="weights", value=items) from None
        if not weights or any(v < 0 for _, v in weights) or not any(v > 0 for _, v in weights):
            raise ParameterError(f"weights = {dict(weights)!r} is not allowed: name at least one output, "
                                 "every weight >= 0 and one > 0")
        for c in self.constraints:
            check_choice("constraint kind", c.kind, ("below_passive", "peak"))
        object.__setattr__(self, "weights", weights)
        object.__setattr__(self, "constraints", tuple(self.constraints))
        object.__setattr__(self, "quantities", tuple((str(k), str(q)) for k, q in self.quantities))

    @classmethod
    def paper(cls, *, weights=OBJECTIVE_WEIGHTS, z_max: float = DEFAULT_Z_MAX,
              static_load: float = math.inf) -> "RideObjective":
        """Eq. (15) over :data:`RIDE_QUANTITIES` with the constraints of Eq. (19)
        (:data:`OBJECTIVE_CONSTRAINTS`): travel ``<= z_max`` (m), tyre load ``<= static_load`` (N)."""
        mu = check_objective_weights(weights)
        return cls(weights=tuple(zip(RIDE_QUANTITIES, mu)), constraints=(
            RideConstraint("passenger_acceleration_below_passive", "passenger_acceleration", "below_passive"),
            RideConstraint("body_acceleration_below_passive", "body_acceleration", "below_passive"),
            RideConstraint("suspension_travel", "suspension_deflection", "peak", float(z_max)),
            RideConstraint("tire_load", "tire_dynamic_load", "peak", float(static_load)),
        ))

    @classmethod
    def for_plant(cls, plant) -> "RideObjective":
        """The plant's declared objective with its constraints, by output name.

        Terms: ``plant.objective``. Constraints: every weighted acceleration's RMS below
        the passive one (``NAME_below_passive``; the paper's sigma_1, sigma_2), every
        travel limit on the output of that element's deflection (``NAME_travel``, m) and
        no wheel lift-off, each tyre's dynamic load at most its static load
        (``NAME_no_lift_off``, N, from :meth:`Plant.static_equilibrium`).
        """
        outputs = {o.name: o for o in plant.outputs}
        constraints = [RideConstraint(f"{name}_below_passive", name, "below_passive")
                       for name, w in plant.objective.weights
                       if w > 0 and outputs[name].quantity == "acceleration"]
        for limit in plant.travel_limits:
            found = [o.name for o in plant.outputs if o.quantity == "deflection" and o.of == limit.element]
            if not found:
                raise ParameterError(f"travel limit on {limit.element!r} is not allowed without an output of "
                                     f"its deflection: add one (quantity = \"deflection\", of = {limit.element!r})")
            constraints.append(RideConstraint(f"{found[0]}_travel", found[0], "peak", float(limit.limit)))
        loads = plant.static_equilibrium().contact_loads
        constraints += [RideConstraint(f"{o.name}_no_lift_off", o.name, "peak", float(loads[o.of]))
                        for o in plant.outputs if o.quantity == "dynamic_load"]
        return cls(weights=plant.objective.weights, constraints=tuple(constraints),
                   quantities=tuple((o.name, o.quantity) for o in plant.outputs))

    def excited(self, passive_rms: dict) -> "RideObjective":
        """This objective without the terms and below-passive constraints of the outputs the
        road does not excite: a passive RMS at most :data:`UNEXCITED` times the largest
        passive RMS (in `passive_rms`) of the same quantity, whose ratio to passive is rounding
        noise (a roll acceleration on one profile for both tracks). The weights left are scaled
        to keep their sum (J = 1 stays the passive suspension). Itself when every output is
        excited, when no quantity is known, or when no weighted output would be left."""
        quantity = dict(self.quantities)
        if not quantity:
            return self
        scale: dict = {}
        for name, v in passive_rms.items():
            if name in quantity:
                scale[quantity[name]] = max(scale.get(quantity[name], 0.0), abs(float(v)))
        quiet = {name for name, v in passive_rms.items()
                 if name in quantity and abs(float(v)) <= UNEXCITED * scale[quantity[name]]}
        weights = tuple((q, w) for q, w in self.weights if q not in quiet)
        if not quiet.intersection(self.outputs) or not any(w > 0 for _, w in weights):
            return self
        # the weights left keep their sum, so that J = 1 remains the passive suspension's
        total, kept = sum(w for _, w in self.weights), sum(w for _, w in weights)
        weights = tuple((q, w * total / kept) for q, w in weights)
        constraints = tuple(c for c in self.constraints if not (c.kind == "below_passive" and c.output in quiet))
        return RideObjective(weights=weights, constraints=constraints, quantities=self.quantities)

    @property
    def outputs(self) -> tuple[str, ...]:
        """Every output the objective and its constraints read."""
        names = [k for k, _ in self.weights] + [c.output for c in self.constraints]
        return tuple(dict.fromkeys(names))

    @property
    def peak_outputs(self) -> tuple[str, ...]:
        """The outputs whose peaks the constraints read."""
        return tuple(dict.fromkeys(c.output for c in self.constraints if c.kind == "peak"))

    def value(self, rms: dict, passive_rms: dict):
        """(J, ratios) over the outputs the road excites (:meth:`excited`): J is ``inf``
        wherever a sigma is not finite; float for scalars."""
        scored = self.excited(passive_rms)
        with np.errstate(invalid="ignore", divide="ignore"):
            ratios = {q: np.asarray(rms[q], dtype=float) / passive_rms[q] for q, _ in scored.weights}
            value = sum(w * ratios[q] for q, w in scored.weights)
        value = np.where(np.isfinite(value), value, np.inf)
        if value.ndim == 0:
            return float(value), {q: float(r) for q, r in ratios.items()}
        return value, ratios

    def check(self, rms: dict, passive_rms: dict, peaks: dict) -> dict:
        """Each constraint by name (of the outputs the road excites, :meth:`excited`): bool
        or bool array, False where not finite."""
        scored = self.excited(passive_rms)
        out = {}
        for c in scored.constraints:
            if c.kind == "below_passive":
                v = np.asarray(rms[c.output], dtype=float) < passive_rms[c.output]
            else:
                v = np.asarray(peaks[c.output], dtype=float) <= c.limit
            out[c.name] = bool(v) if np.ndim(v) == 0 else v
        return out

    def evaluate(self, rms: dict, passive_rms: dict, peaks: dict) -> ObjectiveValue:
        """J, ratios and constraints from the RMS values, the passive ones and the peaks
        (whatever the caller measured: a simulated window or the steady state's bound)."""
        value, ratios = self.value(rms, passive_rms)
        return ObjectiveValue(value=value, ratios=ratios, constraints=self.check(rms, passive_rms, peaks))

    def to_dict(self) -> dict[str, object]:
        return {"weights": dict(self.weights), "constraints": [c.to_dict() for c in self.constraints]}


def paper_objective(rms: dict, passive_rms: dict, *, weights=OBJECTIVE_WEIGHTS):
    """The paper's fitness, Eq. (15): ``J = sum_i mu_i sigma_i / sigma_i,passive``.

    The one definition used by the optimiser's evaluators
    (:mod:`tdsuspension.optimize.evaluation`) and the controller tuning
    (:mod:`tdsuspension.tuning`).

    Parameters
    ----------
    rms : dict of str -> float or ndarray, shape (p,)
        sigma_1..sigma_4 over :data:`RIDE_QUANTITIES` (``inf`` where not measured).
    passive_rms : dict of str -> float
        The passive suspension's values on the same road and window.
    weights : sequence of 4 float
        mu_1..mu_4 (default :data:`OBJECTIVE_WEIGHTS`).

    Returns
    -------
    (J, ratios)
        J (float or ndarray, ``inf`` wherever a sigma is not finite) and the ratios
        ``sigma_i / sigma_i,passive`` per quantity.
    """
    return RideObjective.paper(weights=weights).value(rms, passive_rms)


def objective_constraints(rms: dict, passive_rms: dict, *, max_suspension_deflection,
                          max_tire_dynamic_load, z_max: float, static_load: float) -> dict:
    """The ride constraints of Eq. (19) (:data:`OBJECTIVE_CONSTRAINTS`), by name.

    ``sigma_1 < sigma_1,passive``, ``sigma_2 < sigma_2,passive``, the largest suspension
    deflection ``<= z_max`` (Eq. 16, m) and the largest tyre dynamic load ``<=`` the static
    load (Eq. 17-18, N). The peaks are whatever the caller measured (a simulated window,
    or the steady state's bound). Values are bool or bool arrays, False where not finite.
    """
    stack = RideObjective.paper(z_max=z_max, static_load=static_load)
    return stack.check(rms, passive_rms, {"suspension_deflection": max_suspension_deflection,
                                          "tire_dynamic_load": max_tire_dynamic_load})
