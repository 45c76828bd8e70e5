"""The LQR controller on the paper's four objective terms (its preset) or any plant's
objective (:func:`~tdsuspension.controllers.design.lqr_design`)."""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Sequence
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .._validation import check_array, check_real
from ..errors import ParameterError
from ..metrics import OBJECTIVE_WEIGHTS
from ..plant import Plant, as_plant
from .base import RELATIVE_DISPLACEMENTS, _Active, _channel_actuators, _rigid_heave, _zero_gains
from .design import LQR_OUTPUTS, LQRDesign, lqr_design
from .laws import Passive
from ..models.paper import seat_quarter_car
from .vehicle import _parameters, _static_tire_load

__all__ = ["LQR"]


@dataclass(frozen=True, kw_only=True)
class LQR(_Active):
    """Full-state LQR on the paper's four objective terms and the actuator force.

    Minimises ``int (sum_i w_i z_i^2 + r f^2) dt`` over ``f = -K X_rel`` with z the
    passenger and body accelerations (m/s^2), the suspension deflection (m) and the tyre
    dynamic load (N) (:class:`LQRDesign`; solved by :func:`scipy.linalg.solve_continuous_are`,
    the cross term N included because the accelerations depend on f directly).

    Coordinates. With ``road_relative=True`` (default) the displacements are measured from
    the road under the wheel, ``X_rel = X - x_r [0, 0, 0, 1, 1, 1]``. The springs only
    see relative displacements, so ``A`` and the outputs are the same in these
    coordinates and the road enters only through its velocity:
    ``Xdot_rel = A X_rel + B f - [0, 0, 0, 1, 1, 1] xdot_r``. The LQR gain is therefore
    also the H2-optimal state feedback for a road whose *velocity* is white noise --
    exactly the ``1/f^2`` displacement PSD of ISO 8608 and of the paper's random road.
    Implemented in the simulator's absolute state this is ``f = -K X + (K . [0,0,0,1,1,1])
    x_r``: a state feedback plus a road feed-forward (the tyre deflection ``x_u - x_r`` is
    a state of the design). With ``road_relative=False`` the same gain acts on the
    absolute state (``k_r = 0``); it then regulates the vehicle to the absolute zero
    and does poorly on a road.

    Parameters
    ----------
    output_weights : sequence of 4 float
        ``w_i`` of the four outputs, 1/(unit)^2 (>= 0).
    force_weight : float
        ``r``, 1/N^2 (>= 0; R must be > 0 overall).
    road_relative : bool
        Coordinates of the design (see above).
    design_road : Road, optional
        The road the weights are made for (a sum of sinusoids): on a plant other than the
        paper's, :meth:`plant_design` weighs the plant's objective on it (default None:
        the paper-random road). :meth:`from_objective` sets it to its road.
    force_limit : float
        Saturation, N (default none).

    Defaults: :meth:`from_objective` on the paper-random scenario (weights
    ``mu_i / sigma_i,passive^2``, force weight ``1 / F_static^2``).

    Examples
    --------
    >>> lqr = LQR()
    >>> lqr.design().relative_residual() < 1e-12
    True
    """

    _name: ClassVar[str] = "lqr"
    output_weights: tuple = (6.391822552191238, 4.203881188588881, 17801.120369431508,
                             1.5118363622355553e-05)
    force_weight: float = 5.008241038837299e-08
    road_relative: bool = True
    design_road: object = None

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.design_road is not None and not getattr(self.design_road, "has_spectrum", False):
            raise ParameterError(f"design_road = {self.design_road!r} is not allowed: must be None or a sum of "
                                 "sinusoids (harmonic, multisine or random road), whose exact steady state "
                                 "gives the weights", parameter="design_road", value=self.design_road)
        w = np.array(check_array("output_weights", self.output_weights, ndim=1), dtype=float)
        if w.shape != (4,):
            raise ParameterError(
                f"output_weights has {w.size} entries, which is not allowed: must have 4 "
                f"({', '.join(LQR_OUTPUTS)})")
        if np.any(w < 0):
            raise ParameterError(f"output_weights = {w.tolist()!r} is not allowed: must be >= 0")
        object.__setattr__(self, "output_weights", tuple(float(v) for v in w))
        object.__setattr__(self, "force_weight",
                           float(check_real("force_weight", self.force_weight, nonnegative=True)))
        if not isinstance(self.road_relative, bool):
            raise ParameterError(f"road_relative = {self.road_relative!r} is not allowed: must be True or False")

    @classmethod
    def from_objective(cls, model=None, road=None, *, weights: Sequence[float] = OBJECTIVE_WEIGHTS,
                       force_weight: float | None = None, **options) -> "LQR":
        """Weights from the paper's objective (Eq. 15) on a road: ``w_i = mu_i / sigma_i,passive^2``.

        ``sigma_i,passive`` is the exact steady-state RMS of the passive suspension on
        `road` (a sum of sinusoids), so that the LQR cost is the quadratic analogue of
        Eq. (15). `force_weight` defaults to ``1 / F^2`` with the static tyre load F of
        Eq. (18): an RMS force equal to the vehicle's weight costs as much as the whole
        passive ride.

        `model` may be a :class:`~tdsuspension.plant.Plant`: on one whose objective weighs
        the four LQR outputs (the paper's preset) the same rule on its passive response and
        weight; on another plant the weights come from its own objective on `road`
        (:meth:`plant_design`; the four weights here are not used on it).
        """
        from ..frequency import line_statistics

        plant = model if isinstance(model, Plant) else None
        if plant is not None and not _weighs_lqr_outputs(plant):
            return cls(**{"design_road": road, **options})
        model = plant if plant is not None else _parameters(model)
        if road is None:
            from ..scenarios import get_scenario

            road = get_scenario("paper-random").road
        mu = np.array(check_array("weights", weights, ndim=1), dtype=float)
        if mu.shape != (4,):
            raise ParameterError(f"weights has {mu.size} entries, which is not allowed: must have 4")
        if not getattr(road, "has_spectrum", False):
            raise ParameterError(
                f"road = {road!r} is not allowed here: the exact steady state needs a sum of "
                "sinusoids (harmonic, multisine or random road)")
        lines = road.sinusoids()
        passive = Passive().transfer_function(model, lines.omega, outputs=LQR_OUTPUTS)
        sigma, _ = line_statistics(passive, lines.amplitude, lines.phase, lines.omega)
        w = mu / np.array([float(sigma[q]) for q in LQR_OUTPUTS]) ** 2
        if force_weight is None:
            load = (plant.static_equilibrium().total_weight if plant is not None
                    else _static_tire_load(model))
            force_weight = 1.0 / load**2
        return cls(output_weights=tuple(w), force_weight=force_weight, **{"design_road": road, **options})

    def design(self, model=None) -> LQRDesign:
        """Solve the Riccati equation on the paper's model (see :class:`LQRDesign`; cached
        per vehicle and weights): :meth:`plant_design` on its preset, with the one force of
        its delayed channel's actuator (``K`` and ``B`` 1-D).

        Raises
        ------
        ParameterError
            If ``R = D_z^T W D_z + r`` is not positive.
        """
        return _paper_lqr(_parameters(model), self.output_weights, self.force_weight)

    def state_gain(self, model=None) -> np.ndarray:
        return -self.design(model).K

    def parameters(self) -> dict[str, object]:
        out = super().parameters()
        out["design_road"] = None if self.design_road is None else self.design_road.to_dict()
        return out

    def road_gain(self, model=None) -> float:
        if not self.road_relative:
            return 0.0
        return float(self.design(model).K @ RELATIVE_DISPLACEMENTS)

    def plant_design(self, plant, road=None):
        """The LQR of any plant (:func:`~tdsuspension.controllers.design.lqr_design`).

        On a plant whose objective weighs the four outputs of :data:`LQR_OUTPUTS` (the
        paper's preset, recognised by that structure: :func:`_weighs_lqr_outputs`) and that
        has one delayed channel, the four weights and the force weight of this controller
        on that channel's actuator; on another plant the
        plant's objective, ``w_i = mu_i / sigma_i,passive^2`` on `road` (default
        :attr:`design_road`, else the paper-random road; at the road's speed for the
        wheelbase delays), with the force weight ``1 / (W / n_a)^2`` per actuator (W the
        vehicle's weight: each actuator's share costs as much as the passive ride).
        """
        plant = as_plant(plant)
        weights, force, actuated = self._plant_weights(plant, road)
        design = lqr_design(plant, output_weights={k: v for k, v in weights.items()
                                                   if _drives(plant, k, actuated)},
                            force_weight=force[actuated], actuators=[plant.actuator_names[a] for a in actuated])
        return design, actuated

    def _plant_weights(self, plant, road=None):
        """The output weights (by name), the force weight of every actuator and the actuated
        ones of :meth:`plant_design`."""
        from .design import objective_output_weights

        plant = as_plant(plant)
        if _weighs_lqr_outputs(plant):
            weights = dict(zip(LQR_OUTPUTS, self.output_weights))
            force = np.zeros(len(plant.actuators))
            force[plant.actuator_names.index(plant.channels[0].actuator)] = self.force_weight
            # the paper's design drives one actuator: the others are held at zero force
            actuated = [plant.actuator_names.index(plant.channels[0].actuator)]
        else:
            road = self.design_road if road is None else road
            if road is None:
                from ..scenarios import get_scenario

                road = get_scenario("paper-random").road
            weights = objective_output_weights(plant, road, speed=getattr(road, "speed", None))
            actuated = _channel_actuators(plant)
            share = plant.static_equilibrium().total_weight / len(actuated)
            force = np.full(len(plant.actuators), 1.0 / share**2)
        return weights, force, actuated

    def plant_parameters(self, plant) -> dict[str, object]:
        """On a plant whose objective weighs :data:`LQR_OUTPUTS` (the paper's preset)
        :meth:`parameters`; on another plant the weights that :meth:`plant_design` takes from
        the plant's objective (by output name) and the force weight of each actuator it
        drives, in place of the paper's four."""
        plant = as_plant(plant)
        out = self.parameters()
        if not _weighs_lqr_outputs(plant):
            weights, force, actuated = self._plant_weights(plant)
            out["output_weights"] = {k: float(v) for k, v in weights.items()}
            out["force_weight"] = {plant.actuators[a].name: float(force[a]) for a in actuated}
        return out

    def plant_gains(self, plant) -> tuple[np.ndarray, np.ndarray]:
        """``f = -K X_rel``; with ``road_relative`` the displacements are measured from the road
        (``X_rel = X - x_r [0; h]``, h the rigid heave of every node), which gives the road
        feed-forward ``K . [0; h]`` shared by the contacts (exact when every contact sees
        the same road, i.e. without wheelbase delay)."""
        design, actuated = self.plant_design(plant)
        k_x, k_r = _zero_gains(plant)
        k_x[actuated] = -design.K
        if self.road_relative:
            heave = np.concatenate([np.zeros(plant.n_dof), _rigid_heave(plant)])
            k_r[actuated] = (design.K @ heave)[:, None] / len(plant.contacts)
        return k_x, k_r


def _weighs_lqr_outputs(plant) -> bool:
    """True if the plant has one delayed channel and its objective weighs exactly the four
    outputs of :data:`LQR_OUTPUTS` (the structure of the paper's preset), on which the
    LQR's own four weights act."""
    objective = plant.objective
    return (len(plant.channels) == 1 and objective is not None
            and sorted(name for name, _ in objective.weights) == sorted(LQR_OUTPUTS))


def _drives(plant, output: str, actuated) -> bool:
    """False for the force output of an actuator the design does not drive (held at zero)."""
    o = plant.outputs[plant.output_names.index(output)]
    return o.quantity != "actuator_force" or o.of in {plant.actuators[a].name for a in actuated}


@functools.lru_cache(maxsize=128)
def _paper_lqr(parameters, output_weights: tuple, force_weight: float) -> LQRDesign:
    plant = seat_quarter_car(parameters)
    actuator = plant.channels[0].actuator
    design = lqr_design(plant, output_weights=dict(zip(LQR_OUTPUTS, output_weights)), force_weight=force_weight,
                        actuators=[actuator])
    design = dataclasses.replace(design, K=design.K[0], B=design.B[:, 0])
    for value in (design.K, design.P, design.Q, design.N, design.R, design.A, design.B,
                  design.closed_loop_eigenvalues):
        value.setflags(write=False)      # shared by the cache
    return design
