"""tdsuspension: design and analysis of time-delay active vehicle suspensions.

Any linear vehicle is a :class:`Plant` (the presets of :data:`PRESETS`, or a model file, by
:func:`load_model`) with delayed feedback channels ``f_j = g_j y_j(t - tau_j)``; every
analysis takes the plant first: :func:`frequency_response`, :func:`analyze_stability`,
:func:`simulate`, :func:`stationary_rms`, :func:`optimize` and :func:`compare`, with the
controllers and the roads named here (``optimize`` is the package :mod:`tdsuspension.optimize`,
callable as its entry point). The paper "Time-Delay Vibration Reduction Control of 3-DOF Vehicle Model
with Vehicle Seat" (MDPI, 2021) is reproduced on its seat-body-wheel model, the default
preset ``seat-quarter-car``; what is specific to it (its ``VehicleModel``, Table 1, Figure 3,
backstepping, the report) lives in :mod:`tdsuspension.paper`. Computation never imports
matplotlib; plots live in :mod:`tdsuspension.plotting`.

The names are looked up on first use, so ``import tdsuspension`` loads only this list.

Examples
--------
>>> import tdsuspension as tds
>>> plant = tds.load_model("half-car")
>>> plant.channel_names
('front', 'rear')
"""

from __future__ import annotations

import importlib

from ._deprecation import module_getattr
from .errors import ParameterError, SimulationError, StabilityError, TdsuspensionError

__version__ = "0.1.0"

#: The public names and where each is defined (``module:attribute``).
_PUBLIC = {
    "Plant": "tdsuspension.plant:Plant",
    "load_model": "tdsuspension.models:load_model",
    "PRESETS": "tdsuspension.models:PRESETS",
    "frequency_response": "tdsuspension.frequency:frequency_response",
    "FrequencyResponse": "tdsuspension.frequency:FrequencyResponse",
    "analyze_stability": "tdsuspension.stability:analyze_stability",
    "StabilityAnalysis": "tdsuspension.stability:StabilityAnalysis",
    "simulate": "tdsuspension.simulation:simulate",
    "stationary_rms": "tdsuspension.stationary:stationary_rms",
    "RoadSpectrum": "tdsuspension.stationary:RoadSpectrum",
    # the package, callable as its entry point tdsuspension.optimize.optimize
    "optimize": "tdsuspension.optimize",
    "compare": "tdsuspension.comparison:compare",
    **{name: f"tdsuspension.controllers:{name}"
       for name in ("Controller", "Passive", "DelayedFeedbackController", "ChannelFeedback", "Skyhook", "LQR")},
    "StateFeedback": "tdsuspension.controllers:StateFeedback",
    **{name: f"tdsuspension.road:{name}"
       for name in ("Road", "HarmonicRoad", "MultisineRoad", "RandomRoad", "BumpRoad", "ProfileRoad")},
}

#: Names this package had before it was plant-first, each kept for one release with a
#: ``DeprecationWarning`` naming its home.
_DEPRECATED = {
    **{name: f"tdsuspension.paper.vehicle:{name}"
       for name in ("VehicleModel", "DelayedFeedback", "StateSpace", "SENSORS", "ACTUATORS", "OUTPUTS")},
    **{name: f"tdsuspension.paper.parameters:{name}" for name in ("VehicleParameters", "NondimensionalGroups")},
    **{name: f"tdsuspension.paper.charts:{name}" for name in ("gain_delay_chart", "damping_gain_map")},
    **{name: f"tdsuspension.frequency:{name}"
       for name in ("Peak", "HarmonicSteadyState", "transfer_function", "harmonic_steady_state")},
    **{name: f"tdsuspension.stability:{name}"
       for name in ("characteristic_quasi_polynomial", "stable_mask", "unstable_root_count", "rightmost_roots")},
}

__all__ = ["__version__", "TdsuspensionError", "ParameterError", "StabilityError", "SimulationError", *_PUBLIC]


def _public(name: str):
    """A public name, imported from its module on first use."""
    if name not in _PUBLIC:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    module, _, attribute = _PUBLIC[name].partition(":")
    value = importlib.import_module(module)
    if attribute:
        value = getattr(value, attribute)
    globals()[name] = value
    return value


__getattr__ = module_getattr(__name__, _DEPRECATED, fallback=_public)


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
