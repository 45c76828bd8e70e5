"""The controllers' interface, :class:`Controller`: the law ``f = limit(g y_m(t - tau) + k @ X
+ k_r x_r)`` on the paper's model and on any plant, its analysis, simulation and
description (see :mod:`tdsuspension.controllers`)."""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .._validation import check_array, check_choice, check_real
from ..errors import ParameterError
from ..plant import Plant, as_plant
from .loop import ClosedLoopStability, _eigen_stability, _upper_half, plant_loop_stability
from ..models.paper import SeatQuarterCarParameters, paper_channel, seat_quarter_car
from .._deprecation import call_moved
from .vehicle import OUTPUTS, ChannelSetting, _actuator_column, _is_adapter, _paper_loop, _parameters, _plant

__all__ = ["Controller", "closed_loop_transfer_function", "RELATIVE_DISPLACEMENTS"]


#: Indices of the displacements in the state (x_p, x_s, x_u); ``X - x_r * 1_disp`` is the
#: state relative to the road.
RELATIVE_DISPLACEMENTS = np.array([0.0, 0.0, 0.0, 1.0, 1.0, 1.0])


def _check_plant(plant):
    """The plant behind `plant` (:func:`tdsuspension.plant.as_plant`)."""
    return as_plant(plant)


def _zero_gains(plant) -> tuple[np.ndarray, np.ndarray]:
    return (np.zeros((len(plant.actuators), 2 * plant.n_dof)),
            np.zeros((len(plant.actuators), len(plant.contacts))))


def _rigid_heave(plant) -> np.ndarray:
    """The coordinates in which every node of the plant is 1 m higher (heave 1, no rotation),
    in the order of the plant's degrees of freedom."""
    h = [1.0] * len(plant.masses)
    for body in plant.bodies:
        h += [1.0] + [0.0] * sum(v is not None for v in (body.pitch_inertia, body.roll_inertia))
    return np.array(h)


def _channel_actuators(plant) -> list[int]:
    """The actuators the plant's delayed channels drive (its active suspension)."""
    names = dict.fromkeys(c.actuator for c in plant.channels)
    return [plant.actuator_names.index(a) for a in names]


def _check_limit(value) -> float:
    if isinstance(value, (int, float)) and not isinstance(value, bool) and value == math.inf:
        return math.inf
    return float(check_real("force_limit", value, positive=True))

# ---------------------------------------------------------------------------------------
# closed-loop frequency response and stability
# ---------------------------------------------------------------------------------------
def closed_loop_transfer_function(model, omega, *, state_gain=None,
                                  road_gain: float = 0.0, g: float = 0.0, tau: float = 0.0,
                                  sensor: str = "wheel_displacement",
                                  outputs: Sequence[str] = OUTPUTS) -> dict[str, np.ndarray]:
    """Transfer functions from road displacement to the outputs of a linear closed loop.

    ``f = k . X + k_r x_r + g e^{-s tau} c . X`` on the paper's actuator: the paper
    preset's plant through :func:`tdsuspension.frequency.transfer_function` (the one
    closed-loop transfer function; accelerations as ``s^2`` times the displacements, no
    cancellation at low frequency).

    Parameters
    ----------
    model : VehicleModel, VehicleParameters, Plant or None
        A vehicle of the seat-quarter-car structure (default Table 1; its own feedback is
        ignored, the loop is given here).
    omega : float or array_like, shape (n,)
        Angular frequencies, rad/s (>= 0).
    state_gain : array_like, shape (6,), optional
        ``k`` (default zero).
    road_gain : float
        ``k_r``, N/m.
    g, tau : float
        Delayed channel (gain in N/m or N s/m, delay in s).
    sensor : str
        Measured signal of the delayed channel (:data:`~tdsuspension.model.SENSORS`).
    outputs : sequence of str
        Names from :data:`~tdsuspension.model.OUTPUTS`.

    Returns
    -------
    dict of str -> complex ndarray, shape (n,)
        Output per unit road displacement.
    """
    from ..frequency import transfer_function

    parameters = _parameters(model)
    omega = np.atleast_1d(check_array("omega", omega)).astype(float)
    if omega.size == 0:
        raise ParameterError("omega = [] is not allowed: give at least one frequency, rad/s", parameter="omega",
                             value=omega)
    if np.any(omega < 0):
        raise ParameterError(f"omega = {float(omega[omega < 0][0])!r} is not allowed: must be >= 0 rad/s")
    for name in outputs:
        check_choice("output", name, OUTPUTS)
    plant = seat_quarter_car(parameters, channel=paper_channel(sensor=sensor))
    actuator = plant.actuator_names.index(plant.channels[0].actuator)
    k_x = np.zeros((len(plant.actuators), 2 * plant.n_dof))
    k_r = np.zeros((len(plant.actuators), len(plant.contacts)))
    if state_gain is not None:
        k_x[actuator] = np.asarray(state_gain, dtype=float)
    k_r[actuator] = road_gain
    return transfer_function(plant, omega, outputs=list(outputs), gains=[float(g)], delays=[float(tau)],
                             state_gain=k_x, road_gain=k_r)

# ---------------------------------------------------------------------------------------
# the interface
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True, kw_only=True)
class Controller:
    """Base class: a control law ``f = limit(g y_m(t - tau) + k @ X + k_r x_r)``.

    Subclasses provide :meth:`state_gain` (and :attr:`feedback`, :meth:`road_gain`,
    :attr:`force_limit`, :attr:`semi_active` where they differ from the defaults).
    """

    _name: ClassVar[str] = "controller"

    # ----------------------------------------------------------------- the law
    @property
    def name(self) -> str:
        """Registry name (see :data:`CONTROLLERS`)."""
        return self._name

    @property
    def feedback(self) -> ChannelSetting:
        """The delayed channel (default none)."""
        return ChannelSetting()

    @property
    def force_limit(self) -> float:
        """Saturation ``|f| <= force_limit``, N (inf: none)."""
        return math.inf

    @property
    def semi_active(self) -> bool:
        """True for a device that may only dissipate (the force is zeroed otherwise)."""
        return False

    def state_gain(self, model=None) -> np.ndarray:
        """``k`` of ``f = k @ X``, shape (6,), in the order of :data:`STATE_NAMES`."""
        return np.zeros(6)

    def road_gain(self, model=None) -> float:
        """Road feed-forward ``k_r`` of ``f = ... + k_r x_r``, N/m (default 0)."""
        return 0.0

    @property
    def is_linear(self) -> bool:
        """True without a limiter (no saturation, not semi-active)."""
        return self.force_limit == math.inf and not self.semi_active

    @property
    def is_delayed(self) -> bool:
        fb = self.feedback
        return fb.g != 0.0 and fb.tau > 0.0

    def _paper_setting(self) -> ChannelSetting:
        """The delayed channel on the paper's model (refused by a law that has none there)."""
        return self.feedback

    def closed_loop_model(self, model=None):
        """Deprecated: :func:`tdsuspension.paper.controllers.closed_loop_model` (the paper's
        VehicleModel with this controller's delayed channel); on any plant
        :meth:`closed_loop_plant`."""
        return call_moved("tdsuspension.controllers.Controller.closed_loop_model",
                          "tdsuspension.paper.controllers:closed_loop_model", self, model)

    def force_law(self, model=None):
        """The simulator's :class:`~tdsuspension.simulation.ForceLaw` for this controller."""
        from ..simulation import ForceLaw

        return ForceLaw(state_gain=self.state_gain(model), force_limit=self.force_limit,
                        dissipative_only=self.semi_active, road_gain=self.road_gain(model))

    def force(self, state, *, model=None, road_displacement=0.0, delayed_measurement=0.0) -> np.ndarray:
        """The actuator force the law gives at a state (what the simulator applies at a node).

        Parameters
        ----------
        state : array_like, shape (..., 6)
            ``X`` in the order of :data:`STATE_NAMES` (m/s, m).
        model : VehicleModel, VehicleParameters or Plant, optional
            The vehicle of the seat-quarter-car structure (default Table 1).
        road_displacement : float or array_like
            ``x_r`` at that time, m.
        delayed_measurement : float or array_like
            ``y_m(t - tau)`` of the delayed channel (m or m/s).

        Returns
        -------
        ndarray
            Force, N (shape of the leading axes of `state`).
        """
        x = np.asarray(check_array("state", state), dtype=float)
        if x.shape[-1:] != (6,):
            raise ParameterError(f"state has shape {x.shape}, which is not allowed: the last axis must have 6 entries")
        model = _plant(model)
        f = (x @ self.state_gain(model) + self.road_gain(model) * np.asarray(road_displacement, dtype=float)
             + self.feedback.g * np.asarray(delayed_measurement, dtype=float))
        if self.force_limit != math.inf:
            f = np.clip(f, -self.force_limit, self.force_limit)
        if self.semi_active:
            b = _actuator_column(_paper_loop(model, self._paper_setting()))
            power = f * (x[..., :3] @ b)
            f = np.where(power > 0.0, 0.0, f)
        return np.asarray(f, dtype=float)

    # ----------------------------------------------------------------- analysis
    def stability(self, model=None) -> ClosedLoopStability:
        """Check the closed loop before it is simulated (see the module docstring).

        Undelayed loops: eigenvalues of ``A + B k^T + g B c^T``. Delayed loop: the exact
        stability-switch analysis (:func:`tdsuspension.stability.analyze_stability`) with
        its spectral rightmost roots. Semi-active: the device only dissipates, so the
        passive suspension's energy is a Lyapunov function (stable if the passive
        suspension is). With saturation the linear (unsaturated) loop is checked: a
        stable linear loop is locally stable, and because the passive suspension is
        exponentially stable a bounded force keeps every state bounded.

        The result is cached per controller and vehicle (a check-then-simulate sequence
        analyses the loop once). On a :class:`~tdsuspension.plant.Plant`: :meth:`plant_stability`.
        """
        if isinstance(model, Plant):
            return self.plant_stability(model)
        return _cached_stability(self, _parameters(model))

    def _stability(self, parameters: SeatQuarterCarParameters) -> ClosedLoopStability:
        clm = _paper_loop(parameters, self._paper_setting())
        m = clm.matrices
        actuator = clm.actuator_names.index(clm.channels[0].actuator)
        a_open, b, sensor = np.array(m.A), np.array(m.B_x[:, actuator]), np.array(m.sensors[0])
        k = self.state_gain(parameters)
        fb = self.feedback
        note = ""
        if self.force_limit != math.inf and not self.semi_active:
            note = ("saturation: the unsaturated linear loop is checked (local stability); "
                    "the bounded force keeps the states bounded since the passive suspension is stable")
        if self.semi_active:
            passive = _eigen_stability(self.name, a_open, "passivity")
            return dataclasses.replace(
                passive, method="passivity (dissipative device; the passive eigenvalues are shown)",
                note="the clipped force never adds energy: V = kinetic + spring energy is non-increasing without road input")
        if self.is_delayed:
            if np.any(k != 0):
                raise ParameterError(
                    f"controller {self.name!r} is not allowed: a delayed channel together with an "
                    "instantaneous state feedback is not supported by the stability analysis")
            from ..stability import analyze_stability

            analysis = analyze_stability(clm)
            roots = _upper_half(analysis.spectrum.roots)
            stable = bool(analysis.is_stable(fb.tau))
            return ClosedLoopStability(
                controller=self.name, stable=stable,
                method="delay stability switches (exact; tdsuspension.stability) with spectral roots",
                spectral_abscissa=float(analysis.spectrum.abscissa), rightmost_roots=roots,
                classification=analysis.classification, delayed=True,
                note="; ".join(n for n in (note, analysis.spectral_note) if n))
        a = a_open + np.outer(b, k) + fb.g * np.outer(b, sensor)
        if not np.any(k):
            # f = g y_m(t) (passive: g = 0): the exact root count decides, the eigenvalues
            # are shown (the same test as the simulator's, robust for stiff vehicles)
            from ..stability import loop_stability

            exact = loop_stability(parameters, fb.g, 0.0, sensor=fb.sensor, actuator=fb.actuator)
            shown = _eigen_stability(self.name, a, "", note)
            return dataclasses.replace(shown, stable=bool(exact.stable[0]),
                                       method="exact root count (Routh-Hurwitz; tdsuspension.stability) "
                                              "with the eigenvalues of A + g B c^T")
        return _eigen_stability(self.name, a, "eigenvalues of A + B k^T", note)

    def transfer_function(self, model=None, omega=None, *, outputs: Sequence[str] = OUTPUTS):
        """Closed-loop transfer functions (road displacement to outputs) of a linear controller.

        See :func:`closed_loop_transfer_function`; on a :class:`~tdsuspension.plant.Plant`
        :meth:`plant_transfer_function` (default outputs: the plant's).

        Raises
        ------
        ParameterError
            If the controller is not linear (saturation or semi-active).
        """
        if not self.is_linear:
            raise ParameterError(
                f"controller {self.name!r} with force_limit = {self.force_limit!r}, semi_active = "
                f"{self.semi_active!r} is not allowed here: only a linear controller has a transfer function")
        if omega is None:
            raise ParameterError("omega = None is not allowed: give the angular frequencies, rad/s")
        if isinstance(model, Plant):
            return self.plant_transfer_function(model, omega, outputs=None if outputs is OUTPUTS else list(outputs))
        fb = self.feedback
        model = _plant(model)
        return closed_loop_transfer_function(model, omega, state_gain=self.state_gain(model),
                                             road_gain=self.road_gain(model), g=fb.g, tau=fb.tau,
                                             sensor=fb.sensor, outputs=outputs)

    # ----------------------------------------------------------------- any vehicle
    def plant_gains(self, plant) -> tuple[np.ndarray, np.ndarray]:
        """The instantaneous law on a plant: ``f = K_x X + K_r r``.

        Returns
        -------
        K_x : ndarray, shape (n_actuators, 2 n_dof)
            N per m/s and N per m, state ``X = [q'; q]``.
        K_r : ndarray, shape (n_actuators, n_contacts)
            N/m on the road under each contact.

        Raises
        ------
        ParameterError
            If this law is not defined on `plant`.
        """
        plant = as_plant(plant)
        raise ParameterError(f"controller {self.name!r} is not allowed on model {plant.name!r}: it is "
                             "defined for the paper's seat-quarter-car model only")

    def closed_loop_plant(self, plant):
        """`plant` with this controller's delayed channel (its gains otherwise zero)."""
        plant = as_plant(plant)
        return dataclasses.replace(plant, channels=tuple(dataclasses.replace(c, gain=0.0, delay=0.0)
                                                         for c in plant.channels))

    def plant_transfer_function(self, plant, omega, *, outputs=None, speed: float | None = None,
                                track: str | None = None) -> dict[str, np.ndarray]:
        """Closed-loop transfer functions of a linear controller on any plant
        (:func:`tdsuspension.frequency.transfer_function`)."""
        plant = as_plant(plant)
        from ..frequency import transfer_function

        if not self.is_linear:
            raise ParameterError(
                f"controller {self.name!r} with force_limit = {self.force_limit!r}, semi_active = "
                f"{self.semi_active!r} is not allowed here: only a linear controller has a transfer function")
        k_x, k_r = self.plant_gains(plant)
        return transfer_function(self.closed_loop_plant(plant), omega, outputs=outputs, speed=speed,
                                 track=track, state_gain=k_x, road_gain=k_r)

    def plant_stability(self, plant) -> ClosedLoopStability:
        """The closed loop on any plant (:func:`plant_loop_stability` on
        :meth:`closed_loop_plant` with ``K_x`` of :meth:`plant_gains`): the stability
        screen's verdict with the eigenvalues, or for a delayed loop the spectral rightmost
        roots; the semi-active device by passivity."""
        plant = as_plant(plant)
        k_x, _ = self.plant_gains(plant)
        loop = self.closed_loop_plant(plant)
        if self.semi_active:
            passive = _eigen_stability(self.name, np.array(loop.matrices.A), "passivity")
            return dataclasses.replace(passive, method="passivity (dissipative device; the passive "
                                                       "eigenvalues are shown)")
        return plant_loop_stability(loop, state_gain=k_x, controller=self.name)

    def plant_force_law(self, plant):
        """This controller's force law on `plant` for
        :func:`~tdsuspension.simulation.simulate` (run on :meth:`closed_loop_plant`).

        The instantaneous feedback ``K_x X + K_r r`` of :meth:`plant_gains` per actuator; a
        finite :attr:`force_limit` bounds every active channel's whole force (its delayed
        part and the feedback of its actuator); :attr:`semi_active` makes the channels of
        the fed-back actuators dissipative-only devices.

        Returns
        -------
        PlantForceLaw

        Raises
        ------
        ParameterError
            If a limited or semi-active feedback acts on an actuator that drives no
            delayed channel (the plant gives its limiter no channel to carry it).
        """
        plant = as_plant(plant)
        from ..simulation import PlantForceLaw

        k_x, k_r = self.plant_gains(plant)
        loop = self.closed_loop_plant(plant)
        fed = [a for i, a in enumerate(loop.actuator_names) if np.any(k_x[i]) or np.any(k_r[i])]
        nonlinear = self.force_limit != math.inf or self.semi_active
        carried = {c.actuator for c in loop.channels}
        missing = [a for a in fed if a not in carried]
        if nonlinear and missing:
            raise ParameterError(
                f"controller {self.name!r} with force_limit = {self.force_limit!r}, semi_active = "
                f"{self.semi_active!r} is not allowed on model {plant.name!r}: actuator {missing[0]!r} drives "
                "no delayed channel to carry its limiter or device")
        bounded = [c.name for c in loop.channels if c.gain != 0.0 or c.actuator in fed]
        limits = {n: self.force_limit for n in bounded} if self.force_limit != math.inf else None
        devices = tuple(c.name for c in loop.channels if c.actuator in fed) if self.semi_active else ()
        return PlantForceLaw.from_gains(loop, state_gain=k_x, road_gain=k_r, force_limits=limits,
                                        dissipative_only=devices)

    # ----------------------------------------------------------------- simulation
    def simulator(self, model=None, road=None, *, duration: float, dt: float = 1e-3, history=None,
                  save_every: int = 1, outputs: Sequence[str] = OUTPUTS, check_stability: bool = True,
                  divergence_limit: float | None = None, hold: str = "linear", keep_states: bool = True):
        """A :class:`~tdsuspension.simulation.Simulator` for this controller (stability checked first).

        Its :meth:`~tdsuspension.simulation.Simulator.run` defaults to this controller's
        ``(g, tau)``; an optimiser may pass a swarm instead (the force law, including the
        saturation, stays this controller's). With `check_stability` the simulator also
        checks every particle of a swarm before running it (the same tests, see
        :func:`tdsuspension.stability.loop_stability`).

        Raises
        ------
        StabilityError
            If `check_stability` and the closed loop is not asymptotically stable.
        """
        from ..simulation import Simulator

        if not _is_adapter(model):
            if isinstance(model, Plant):
                raise ParameterError(f"model {model.name!r} is not allowed here: the Simulator runs the paper's "
                                     "VehicleModel; on a Plant use simulate(plant, road, ...)", parameter="model")
            return call_moved("tdsuspension.controllers.Controller.simulator(model=None or VehicleParameters)",
                              "tdsuspension.paper.controllers:simulator", self, model, road, duration=duration,
                              dt=dt, history=history, save_every=save_every, outputs=outputs,
                              check_stability=check_stability, divergence_limit=divergence_limit, hold=hold,
                              keep_states=keep_states)
        if road is None:
            raise ParameterError("road = None is not allowed: give a Road")
        if check_stability:
            self.stability(model).raise_if_unstable(self.describe())
        loop = model.with_feedback(**self._paper_setting().to_dict())
        return Simulator(model=loop, road=road, duration=duration, dt=dt,
                         history=history,
                         force_law=self.force_law(model), save_every=save_every,
                         divergence_limit=divergence_limit, outputs=tuple(outputs), hold=hold,
                         check_stability=check_stability, keep_states=keep_states)

    def simulate(self, model=None, road=None, *, duration: float, dt: float = 1e-3, history=None,
                 save_every: int = 1, outputs: Sequence[str] = OUTPUTS, check_stability: bool = True,
                 hold: str = "linear"):
        """Simulate this controller on a road (after the stability check).

        On the paper's VehicleModel its :meth:`simulator`; on a
        :class:`~tdsuspension.plant.Plant` :func:`tdsuspension.simulation.simulate` of
        :meth:`closed_loop_plant` with :meth:`plant_force_law` (`divergence` and the
        history by the plant's names). `model` None (Table 1) or VehicleParameters:
        deprecated, :func:`tdsuspension.paper.controllers.simulate`.

        Returns
        -------
        SimulationResult
            One particle.

        Raises
        ------
        StabilityError
            For an unstable closed loop (nothing is simulated).
        """
        if isinstance(model, Plant):
            from ..simulation import simulate

            if road is None:
                raise ParameterError("road = None is not allowed: give a Road")
            if check_stability:
                self.plant_stability(model).raise_if_unstable(self.describe(model))
            return simulate(self.closed_loop_plant(model), road, duration=duration, dt=dt, history=history,
                            save_every=save_every, outputs=None if outputs is OUTPUTS else list(outputs),
                            hold=hold, force_law=self.plant_force_law(model), check_stability=check_stability)
        if not _is_adapter(model):
            return call_moved("tdsuspension.controllers.Controller.simulate(model=None or VehicleParameters)",
                              "tdsuspension.paper.controllers:simulate", self, model, road, duration=duration,
                              dt=dt, history=history, save_every=save_every, outputs=outputs,
                              check_stability=check_stability, hold=hold)
        return self.simulator(model, road, duration=duration, dt=dt, history=history,
                              save_every=save_every, outputs=outputs, hold=hold,
                              check_stability=check_stability).run()

    # ----------------------------------------------------------------- description
    def parameters(self) -> dict[str, object]:
        """The controller's own parameters (JSON-ready)."""
        out = {}
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if isinstance(v, np.ndarray):
                v = v.tolist()
            elif isinstance(v, tuple):
                v = list(v)
            elif isinstance(v, float) and v == math.inf:
                v = None
            out[f.name] = v
        return out

    def plant_parameters(self, plant) -> dict[str, object]:
        """:meth:`parameters` as they act on `plant` (the design's own values where the
        controller derives them from the plant, as :class:`LQR` does)."""
        return self.parameters()

    def describe(self, plant=None) -> str:
        """A one-line description with the parameters (for tables and legends); with
        `plant`, those acting on it (:meth:`plant_parameters`)."""
        parts = []
        shown = self.parameters() if plant is None else self.plant_parameters(plant)
        for key, value in shown.items():
            if value is None or value is False:
                continue
            if isinstance(value, dict) and "kind" in value:       # a road: by its kind
                value = value["kind"]
            elif isinstance(value, dict):       # values by name
                value = "{" + ", ".join(f"{k}: {v:.4g}" for k, v in value.items()) + "}"
            elif isinstance(value, list):
                value = _list_text(value)
            elif isinstance(value, float):
                value = f"{value:.6g}"
            parts.append(f"{key} = {value}")
        return ", ".join(parts)

    def plant_to_dict(self, plant) -> dict[str, object]:
        """:meth:`to_dict` on any plant: the gains ``K_x`` and ``K_r`` of :meth:`plant_gains`
        (per actuator) and the delayed channels of :meth:`closed_loop_plant`."""
        plant = as_plant(plant)
        k_x, k_r = self.plant_gains(plant)
        loop = self.closed_loop_plant(plant)
        return {"name": self.name, "parameters": self.plant_parameters(plant),
                "state_gain": k_x.tolist(), "road_gain": k_r.tolist(), "actuators": list(plant.actuator_names),
                "states": list(plant.state_names),
                "delayed_feedback": [{"name": c.name, "g": c.gain, "tau": c.delay, "sensor": str(c.sensor),
                                      "actuator": c.actuator} for c in loop.channels if c.gain != 0.0],
                "force_limit": None if self.force_limit == math.inf else self.force_limit,
                "semi_active": self.semi_active, "linear": self.is_linear}

    def to_dict(self, model=None) -> dict[str, object]:
        """The controller as JSON, with its gains on `model` (default Table 1; on a
        :class:`~tdsuspension.plant.Plant`: :meth:`plant_to_dict`)."""
        if isinstance(model, Plant):
            return self.plant_to_dict(model)
        model = _plant(model)
        return {"name": self.name, "parameters": self.parameters(),
                "state_gain": self.state_gain(model).tolist(), "road_gain": self.road_gain(model),
                "delayed_feedback": self.feedback.to_dict(),
                "force_limit": None if self.force_limit == math.inf else self.force_limit,
                "semi_active": self.semi_active, "linear": self.is_linear}


def _list_text(values: list) -> str:
    return "[" + ", ".join(_list_text(list(v)) if isinstance(v, (list, tuple)) else f"{v:.4g}"
                           for v in values) + "]"


@functools.lru_cache(maxsize=256)
def _cached_stability(controller: Controller, parameters: SeatQuarterCarParameters) -> ClosedLoopStability:
    result = controller._stability(parameters)
    result.rightmost_roots.setflags(write=False)       # shared by the cache
    return result


@dataclass(frozen=True, kw_only=True)
class _Active(Controller):
    """An active controller: has a saturation ``force_limit`` (N; default inf, none)."""

    force_limit: float = math.inf

    def __post_init__(self) -> None:
        object.__setattr__(self, "force_limit", _check_limit(self.force_limit))


