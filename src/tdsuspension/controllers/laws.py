"""Control laws behind one interface: passive, delayed feedback, skyhook and a general
state feedback (see :mod:`tdsuspension.controllers`; the LQR is in :mod:`.lqr`)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .._validation import check_array, check_choice, check_real
from ..errors import ParameterError
from ..plant import as_plant
from .base import _check_plant  # noqa: F401  (read here by tdsuspension.comparison)
from .base import Controller, _Active, _channel_actuators, _zero_gains
from .tuned import TUNED_PARAMETERS, _tuned
from .vehicle import ACTUATORS, SENSORS, STATE_NAMES, ChannelSetting, _parameters, _plant, check_delay, check_gain

__all__ = [
    "Passive",
    "DelayedFeedbackController",
    "ChannelFeedback",
    "Skyhook",
    "StateFeedback",
]

# ---------------------------------------------------------------------------------------
# the controllers
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True, kw_only=True)
class Passive(Controller):
    """The passive suspension: no actuator force.

    Examples
    --------
    >>> Passive().force([0.1, 0.2, 0.3, 0.01, 0.02, 0.03]).item()
    0.0
    """

    _name: ClassVar[str] = "passive"

    def plant_gains(self, plant) -> tuple[np.ndarray, np.ndarray]:
        plant = as_plant(plant)
        return _zero_gains(plant)


@dataclass(frozen=True, kw_only=True)
class DelayedFeedbackController(_Active):
    """The paper's controller: delayed wheel-displacement feedback ``f = g x_u(t - tau)``.

    Parameters
    ----------
    g : float
        Gain, N/m (N s/m for a velocity sensor).
    tau : float
        Delay, s (>= 0).
    sensor : str
        Measured signal (default ``"wheel_displacement"``, the paper's).
    force_limit : float
        Saturation, N (default none).

    Notes
    -----
    Its stability is decided by the exact stability-switch analysis of the paper's
    Section 3 (:func:`tdsuspension.stability.analyze_stability`).

    Examples
    --------
    >>> c = DelayedFeedbackController.paper_optimum("paper-harmonic")
    >>> round(c.g, 4), round(c.tau, 6)
    (18815.1535, 0.868044)
    """

    _name: ClassVar[str] = "delay"
    g: float = 0.0
    tau: float = 0.0
    sensor: str = "wheel_displacement"
    actuator: str = "body_wheel"

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "g", check_gain("g", self.g))
        object.__setattr__(self, "tau", check_delay("tau", self.tau))
        check_choice("sensor", self.sensor, SENSORS)
        check_choice("actuator", self.actuator, ACTUATORS)

    @property
    def feedback(self) -> ChannelSetting:
        return ChannelSetting(g=self.g, tau=self.tau, sensor=self.sensor, actuator=self.actuator)

    def plant_gains(self, plant) -> tuple[np.ndarray, np.ndarray]:
        plant = as_plant(plant)
        return _zero_gains(plant)

    def closed_loop_plant(self, plant):
        """`plant` with ``(g, tau)`` on its one delayed channel (the sensor and actuator are
        the plant's; on the paper's preset the ones of this controller)."""
        from ..models.paper import paper_channel, paper_parameters

        plant = super().closed_loop_plant(plant)
        if len(plant.channels) != 1:
            raise ParameterError(
                f"controller 'delay' is not allowed on model {plant.name!r}: it has {len(plant.channels)} "
                f"delayed channels ({', '.join(plant.channel_names) or 'none'}); one is supported")
        if paper_parameters(plant) is not None:
            channel = paper_channel(gain=self.g, delay=self.tau, sensor=self.sensor, actuator=self.actuator)
            return dataclasses.replace(plant, channels=(channel,))
        return plant.with_channel(plant.channel_names[0], gain=self.g, delay=self.tau)

    def stable_swarm(self, g, tau, *, model=None) -> np.ndarray:
        """Closed-loop stability of a whole swarm of ``(g, tau)`` with this sensor (vectorised).

        The optimiser's feasibility test: :func:`tdsuspension.stability.stable_mask` (exact
        crossing-delay theory), so that no unstable particle is ever simulated.

        Parameters
        ----------
        g, tau : array_like
            Gains (N/m) and delays (s), broadcast against each other.
        model : VehicleModel or VehicleParameters, optional

        Returns
        -------
        ndarray of bool
        """
        from ..stability import stable_mask

        return stable_mask(_parameters(model), g, tau, sensor=self.sensor, actuator=self.actuator)

    @classmethod
    def paper_optimum(cls, scenario: str, **options) -> "DelayedFeedbackController":
        """The paper's reported optimum ``(g, tau)`` for ``"paper-harmonic"`` or ``"paper-random"``."""
        from ..scenarios import get_scenario

        sc = get_scenario(scenario)
        if sc.paper_optimum is None:
            raise ParameterError(
                f"scenario = {scenario!r} is not allowed: the paper reports an optimum only for "
                "paper-harmonic and paper-random")
        g, tau = sc.paper_optimum
        return cls(g=g, tau=tau, **options)


@dataclass(frozen=True, kw_only=True)
class ChannelFeedback(_Active):
    """The delayed loop of a plant's channels, ``f_j = g_j y_j(t - tau_j)``, any number of them.

    The registry's ``delay`` on a plant with several delayed channels (each channel keeps
    the plant's sensor and actuator; channels not named here keep zero gain).

    Parameters
    ----------
    channels : sequence of (str, float, float)
        ``(name, g, tau)`` per channel: the gain (N/m, N s/m for a velocity sensor) and the
        delay (s, >= 0).
    force_limit : float
        Saturation of every active channel, N (default none).

    Examples
    --------
    >>> from tdsuspension.models import half_car
    >>> loop = ChannelFeedback(channels=(("front", -2000.0, 0.02), ("rear", -2000.0, 0.04)))
    >>> [c.delay for c in loop.closed_loop_plant(half_car()).channels]
    [0.02, 0.04]
    """

    _name: ClassVar[str] = "delay"
    channels: tuple = ()

    def __post_init__(self) -> None:
        super().__post_init__()
        if isinstance(self.channels, (str, bytes)) or not isinstance(self.channels, Sequence):
            raise ParameterError(f"channels = {self.channels!r} is not allowed: must be a sequence of "
                                 "(name, g, tau)", parameter="channels", value=self.channels)
        checked = []
        for item in self.channels:
            if isinstance(item, (str, bytes)) or not isinstance(item, Sequence) or len(item) != 3 \
                    or not isinstance(item[0], str):
                raise ParameterError(f"channels entry {item!r} is not allowed: must be (name, g, tau)",
                                     parameter="channels", value=self.channels)
            checked.append((item[0], float(check_gain("g", item[1])), float(check_delay("tau", item[2]))))
        names = [c[0] for c in checked]
        if len(set(names)) != len(names):
            raise ParameterError(f"channels = {self.channels!r} is not allowed: a channel is named twice",
                                 parameter="channels", value=self.channels)
        object.__setattr__(self, "channels", tuple(checked))

    @property
    def is_delayed(self) -> bool:
        return any(g != 0.0 and tau > 0.0 for _, g, tau in self.channels)

    def parameters(self) -> dict[str, object]:
        return {"channels": [{"name": n, "g": g, "tau": tau} for n, g, tau in self.channels],
                "force_limit": None if self.force_limit == math.inf else self.force_limit}

    def describe(self, plant=None) -> str:
        text = "; ".join(f"{n}: g = {g:.6g}, tau = {tau:.6g} s" for n, g, tau in self.channels)
        return text + (f"; force_limit = {self.force_limit:.6g}" if self.force_limit != math.inf else "")

    def closed_loop_model(self, model=None):
        self._paper_setting()

    def _paper_setting(self) -> ChannelSetting:
        raise ParameterError("controller 'delay' with channels is not allowed on the paper's VehicleModel: it acts "
                             "on a plant's channels (use DelayedFeedbackController on the paper's model)")

    def plant_gains(self, plant) -> tuple[np.ndarray, np.ndarray]:
        plant = as_plant(plant)
        return _zero_gains(plant)

    def closed_loop_plant(self, plant):
        """`plant` with every named channel's ``(g, tau)`` (the others at zero gain)."""
        plant = super().closed_loop_plant(plant)
        for name, g, tau in self.channels:
            if name not in plant.channel_names:
                raise ParameterError(f"channel {name!r} is not allowed on model {plant.name!r}: its channels are "
                                     f"{', '.join(plant.channel_names) or 'none'}", parameter="channels",
                                     value=name)
            plant = plant.with_channel(name, gain=g, delay=tau)
        return plant


@dataclass(frozen=True, kw_only=True)
class Skyhook(_Active):
    """Skyhook damping: a damper from the body to the "sky", ``f = c_sky xdot_s``.

    The actuator pushes the body with ``-f``, so the body feels ``-c_sky xdot_s`` in
    addition to the passive suspension (Karnopp, Crosby & Harwood, 1974).

    With ``semi_active=True`` the device is Karnopp's clipped skyhook: it can only
    dissipate, so the force is applied when ``xdot_s (xdot_s - xdot_u) > 0`` (then
    ``f (xdot_u - xdot_s) <= 0``: the actuator absorbs power) and is zero otherwise. That
    law is not linear; its stability follows from passivity.

    Parameters
    ----------
    c_sky : float
        Skyhook damping, N s/m (>= 0).
    semi_active : bool
        Clipped (semi-active) form.
    force_limit : float
        Saturation, N (default none).
    tuned_for : str, optional
        What `c_sky` was tuned for when not the paper's vehicle (e.g. ``"quarter-car on
        paper-harmonic"``; :func:`tdsuspension.tuning.tuned_plant_gains`); recorded only.

    Examples
    --------
    >>> Skyhook(c_sky=2000.0).force([0.0, 0.5, 0.0, 0.0, 0.0, 0.0]).item()
    1000.0
    """

    _name: ClassVar[str] = "skyhook"
    c_sky: float = TUNED_PARAMETERS["skyhook"]["paper-random"]["c_sky"]
    semi_active: bool = False
    tuned_for: str | None = None

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "c_sky", float(check_real("c_sky", self.c_sky, nonnegative=True)))
        if not isinstance(self.semi_active, bool):
            raise ParameterError(f"semi_active = {self.semi_active!r} is not allowed: must be True or False")
        if self.tuned_for is not None and not isinstance(self.tuned_for, str):
            raise ParameterError(f"tuned_for = {self.tuned_for!r:.60} is not allowed: must be a string or None",
                                 parameter="tuned_for", value=self.tuned_for)

    @property
    def name(self) -> str:
        return "skyhook-semiactive" if self.semi_active else "skyhook"

    def parameters(self) -> dict[str, object]:
        out = super().parameters()
        if out.get("tuned_for") is None:
            out.pop("tuned_for", None)
        return out

    @classmethod
    def tuned(cls, scenario: str = "paper-random", *, semi_active: bool = False, **options) -> "Skyhook":
        """``c_sky`` tuned on the Eq. (15) objective for a scenario (ideal or clipped form), for
        Table 1's vehicle (:func:`tdsuspension.tuning.tuned_gains` for another)."""
        kind = "skyhook-semiactive" if semi_active else "skyhook"
        return cls(**{**_tuned(kind, scenario), "semi_active": semi_active, **options})

    def state_gain(self, model=None) -> np.ndarray:
        k = np.zeros(6)
        k[STATE_NAMES.index("body_velocity")] = self.c_sky
        return k

    def plant_gains(self, plant) -> tuple[np.ndarray, np.ndarray]:
        """Per actuator of the plant's active suspension (the actuators its channels drive),
        ``f_a = c_sky zdot_reaction``: the sprung point the actuator pushes down with ``-f``
        feels a damper to the sky."""
        plant = as_plant(plant)
        k_x, k_r = _zero_gains(plant)
        for a in _channel_actuators(plant):
            reaction = plant.actuators[a].reaction
            k_x[a, :plant.n_dof] = self.c_sky * np.array(plant._node_row(reaction, float))
        return k_x, k_r

@dataclass(frozen=True, kw_only=True)
class StateFeedback(_Active):
    """A given linear state feedback on any plant, ``f = K_x X + K_r r`` (e.g. from another
    design tool).

    Parameters
    ----------
    gain : array_like or mapping
        ``K_x`` (N s/m, N/m) in the plant's state order ``X = [q'; q]``
        (:attr:`~tdsuspension.plant.Plant.state_names`; the paper's model:
        ``[xdot_p, xdot_s, xdot_u, x_p, x_s, x_u]``): shape (n_actuators, n_states), or one
        row, shape (n_states,), or a mapping of state name -> gain, for the one actuator of
        the plant's delayed channels (or its only actuator). Default none (zero).
    road_feedforward : float or array_like
        ``K_r``, N/m: shape (n_actuators, n_contacts) with a 2-D gain; with one row a number
        (on the road under every contact) or one value per contact. Default 0.
    semi_active : bool
        Zero the force whenever it would add energy.
    force_limit : float
        Saturation, N.

    Examples
    --------
    >>> from tdsuspension.models import load_model
    >>> k_x, k_r = StateFeedback(gain={"body_velocity": 2000.0}).plant_gains(load_model("quarter-car"))
    >>> k_x.tolist(), k_r.tolist()
    ([[2000.0, 0.0, 0.0, 0.0]], [[0.0]])
    """

    _name: ClassVar[str] = "state-feedback"
    gain: object = ()
    road_feedforward: object = 0.0
    semi_active: bool = False

    def __post_init__(self) -> None:
        super().__post_init__()
        if isinstance(self.gain, Mapping):
            items = []
            for name, value in self.gain.items():
                if not isinstance(name, str):
                    raise ParameterError(f"gain = {self.gain!r:.80} is not allowed: a mapping's keys must be "
                                         "state names", parameter="gain", value=self.gain)
                items.append((name, float(check_real(f"gain[{name!r}]", value))))
            object.__setattr__(self, "gain", tuple(items))
        elif not self._named:
            k = np.array(check_array("gain", self.gain, ndim=None), dtype=float)
            if k.ndim not in (1, 2) or (k.ndim == 2 and 0 in k.shape):
                raise ParameterError(f"gain has shape {k.shape}, which is not allowed: must be (n_states,) or "
                                     "(n_actuators, n_states)", parameter="gain", value=self.gain)
            object.__setattr__(self, "gain", tuple(map(tuple, k.tolist())) if k.ndim == 2 else tuple(k.tolist()))
        r = np.array(check_array("road_feedforward", self.road_feedforward, ndim=None), dtype=float)
        if r.ndim == 0:
            object.__setattr__(self, "road_feedforward", float(r))
        elif r.ndim == 1:
            object.__setattr__(self, "road_feedforward", tuple(r.tolist()))
        elif r.ndim == 2:
            object.__setattr__(self, "road_feedforward", tuple(map(tuple, r.tolist())))
        else:
            raise ParameterError(f"road_feedforward has shape {r.shape}, which is not allowed: must be a number, "
                                 "(n_contacts,) or (n_actuators, n_contacts)", parameter="road_feedforward",
                                 value=self.road_feedforward)
        if not isinstance(self.semi_active, bool):
            raise ParameterError(f"semi_active = {self.semi_active!r} is not allowed: must be True or False")

    @property
    def _named(self) -> bool:
        return isinstance(self.gain, tuple) and len(self.gain) > 0 and all(
            isinstance(g, tuple) and len(g) == 2 and isinstance(g[0], str) for g in self.gain)

    def _row_actuator(self, plant) -> int:
        """The actuator a one-row gain acts on: that of the plant's delayed channels, or its only one."""
        driven = _channel_actuators(plant)
        if len(driven) == 1:
            return driven[0]
        if len(plant.actuators) == 1:
            return 0
        raise ParameterError(f"controller 'state-feedback' with a one-row gain is not allowed on model "
                             f"{plant.name!r}: its channels drive {len(driven)} actuators "
                             f"({', '.join(plant.actuator_names)}); give gain of shape (actuators, states) = "
                             f"({len(plant.actuators)}, {2 * plant.n_dof})", parameter="gain")

    def plant_gains(self, plant) -> tuple[np.ndarray, np.ndarray]:
        """``K_x`` and ``K_r`` on `plant` (see the class docstring)."""
        plant = as_plant(plant)
        k_x, k_r = _zero_gains(plant)
        shape = f"(n_states,) = ({2 * plant.n_dof},) or (actuators, states) = {k_x.shape}"
        if self._named:
            row = np.zeros(2 * plant.n_dof)
            for name, value in self.gain:
                if name not in plant.state_names:
                    raise ParameterError(f"gain state {name!r} is not allowed on model {plant.name!r}: its states "
                                         f"are {', '.join(plant.state_names)}", parameter="gain", value=name)
                row[plant.state_names.index(name)] = value
            k = row
        else:
            k = np.array(self.gain, dtype=float) if len(self.gain) else np.zeros(0)
        r = np.array(self.road_feedforward, dtype=float)
        if k.ndim == 2:
            if k.shape != k_x.shape:
                raise ParameterError(f"gain has shape {k.shape}, which is not allowed on model {plant.name!r}: "
                                     f"must be {shape}", parameter="gain")
            if r.ndim == 0 and r == 0.0:
                return k, k_r
            if r.shape != k_r.shape:
                raise ParameterError(f"road_feedforward has shape {r.shape}, which is not allowed on model "
                                     f"{plant.name!r} with a 2-D gain: must be (actuators, contacts) = "
                                     f"{k_r.shape}", parameter="road_feedforward")
            return k, r
        if k.size == 0 and not np.any(r):
            return k_x, k_r
        if k.size and k.shape != (2 * plant.n_dof,):
            raise ParameterError(f"gain has {k.size} entries, which is not allowed on model {plant.name!r}: must "
                                 f"have {2 * plant.n_dof} ({', '.join(plant.state_names)}), or shape {shape}",
                                 parameter="gain")
        if r.ndim > 1 or (r.ndim == 1 and r.shape != (len(plant.contacts),)):
            raise ParameterError(f"road_feedforward has shape {r.shape}, which is not allowed on model "
                                 f"{plant.name!r} with a one-row gain: must be a number or one per contact "
                                 f"({len(plant.contacts)})", parameter="road_feedforward")
        a = self._row_actuator(plant)
        if k.size:
            k_x[a] = k
        k_r[a] = r
        return k_x, k_r

    def parameters(self) -> dict[str, object]:
        out = super().parameters()
        if self._named:
            out["gain"] = dict(self.gain)
        elif out["gain"] and isinstance(out["gain"][0], tuple):
            out["gain"] = [list(row) for row in out["gain"]]
        if isinstance(out["road_feedforward"], list) and out["road_feedforward"] \
                and isinstance(out["road_feedforward"][0], tuple):
            out["road_feedforward"] = [list(row) for row in out["road_feedforward"]]
        return out

    def _paper_row(self, model):
        plant = _plant(model)
        k_x, k_r = self.plant_gains(plant)
        a = plant.actuator_names.index(plant.channels[0].actuator)
        if np.any(np.delete(k_x, a, axis=0)) or np.any(np.delete(k_r, a, axis=0)):
            raise ParameterError(f"controller 'state-feedback' is not allowed on the paper's VehicleModel with a "
                                 f"gain on actuator(s) other than {plant.actuator_names[a]!r}: its force acts on "
                                 "that actuator only (use plant_gains on the plant)", parameter="gain")
        return k_x[a], float(k_r[a].sum())

    def state_gain(self, model=None) -> np.ndarray:
        return self._paper_row(model)[0]

    def road_gain(self, model=None) -> float:
        return self._paper_row(model)[1]


def __getattr__(name: str):
    if name == "PlantStateFeedback":
        from .._deprecation import moved

        moved("tdsuspension.controllers.PlantStateFeedback", "tdsuspension.controllers.StateFeedback")
        return StateFeedback
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
