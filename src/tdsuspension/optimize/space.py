"""The design space of an optimisation: which channel gains and delays are tuned, in which box.

A :class:`DesignSpace` names the tuned variables (``g_front``, ``tau_rear``, ...) with
their bounds; the channels' other gains and delays stay at the plant's values. The paper's
``(g, tau)`` optimisation is the one-channel space :meth:`DesignSpace.feedback`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._validation import check_array
from ..errors import ParameterError
from ..limits import MAX_DELAY, MAX_GAIN

__all__ = ["TunedVariable", "DesignSpace", "tunable_variables", "check_box", "DEFAULT_G_BOUNDS", "DEFAULT_TAU_BOUNDS", "KINDS"]

#: Default search range of a gain, N/m (N s/m for a velocity sensor).
DEFAULT_G_BOUNDS = (-2.0e5, 2.0e5)
#: Default search range of a delay, s.
DEFAULT_TAU_BOUNDS = (0.0, 2.0)

#: The kinds of tuned variable, by their prefix in a name such as ``g_front``.
KINDS = {"g": "gain", "tau": "delay"}


def tunable_variables(plant) -> tuple[str, ...]:
    """``g_NAME`` and ``tau_NAME`` for every channel of `plant` (a Plant or an adapter carrying one)."""
    from ..plant import as_plant

    plant = as_plant(plant)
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
    def feedback(cls, plant, *, channel: str | None = None, g_bounds=DEFAULT_G_BOUNDS,
                 tau_bounds=DEFAULT_TAU_BOUNDS) -> "DesignSpace":
        """The paper's design: the gain ``g`` and the delay ``tau`` of one channel (default the
        plant's only one; every other channel must be at zero gain), within `g_bounds` (N/m)
        and `tau_bounds` (s)."""
        from .._validation import check_choice

        if channel is None:
            if len(plant.channels) != 1:
                raise ParameterError(
                    f"model {plant.name!r} with {len(plant.channels)} delayed channels is not allowed here: the "
                    "optimiser of (g, tau) takes one channel (name it, the others at zero gain)")
            channel = plant.channel_names[0]
        check_choice("channel", channel, plant.channel_names)
        others = [c.name for c in plant.channels if c.name != channel and c.gain != 0]
        if others:
            raise ParameterError(f"channel = {channel!r} is not allowed while {', '.join(others)} "
                                 "have nonzero gains: the optimiser of (g, tau) takes one delayed channel")
        g_low, g_high = check_box("g_bounds", g_bounds)
        tau_low, tau_high = check_box("tau_bounds", tau_bounds, delay=True)
        return cls(plant=plant, variables=(TunedVariable("g", channel, "gain", g_low, g_high),
                                           TunedVariable("tau", channel, "delay", tau_low, tau_high)))

    @property
    def channels(self) -> tuple[str, ...]:
        """The channels with a tuned variable, in the order of their first variable."""
        return tuple(dict.fromkeys(v.channel for v in self.variables))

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


def check_box(name: str, value, *, delay: bool = False) -> tuple[float, float]:
    """``(low, high)`` of a gain box (N/m, within the gain limit) or, with `delay`, a delay
    box (s, within ``[0, MAX_DELAY]``); a ParameterError naming `name` otherwise."""
    b = check_array(name, value, ndim=1)
    if b.shape != (2,) or not b[1] > b[0]:
        raise ParameterError(f"{name} = {b.tolist()} is not allowed: must be (low, high) with high > low")
    if delay and (b[0] < 0 or b[1] > MAX_DELAY):
        raise ParameterError(f"{name} = {b.tolist()} is not allowed: delays must be within [0, {MAX_DELAY:g}] s")
    if not delay and np.max(np.abs(b)) > MAX_GAIN:
        raise ParameterError(f"{name} = {b.tolist()} is not allowed: gains must be within +-{MAX_GAIN:g} N/m "
                             "(see tdsuspension.limits)")
    return float(b[0]), float(b[1])
