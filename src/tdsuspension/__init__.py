"""tdsuspension: design and analysis of time-delay active vehicle suspensions.

Any linear vehicle as a plant description (:mod:`tdsuspension.plant`; the presets of
:mod:`tdsuspension.models` and model files) with delayed feedback channels
``f_j = g_j y_j(t - tau_j)``: frequency responses, exact stability, simulation, metrics,
controllers and the choice of the gains and delays. The paper "Time-Delay Vibration
Reduction Control of 3-DOF Vehicle Model with Vehicle Seat" (MDPI, 2021) is reproduced
on its seat-body-wheel model, the default preset; what is specific to it lives in
:mod:`tdsuspension.paper`. Computation never imports matplotlib; plots live in
:mod:`tdsuspension.plotting`.
"""

from .errors import ParameterError, SimulationError, StabilityError, TdsuspensionError
from .frequency import (
    FrequencyResponse,
    HarmonicSteadyState,
    Peak,
    frequency_response,
    harmonic_steady_state,
    transfer_function,
)
from .model import ACTUATORS, OUTPUTS, SENSORS, DelayedFeedback, StateSpace, VehicleModel
from .parameters import NondimensionalGroups, VehicleParameters
from .stability import (
    StabilityAnalysis,
    analyze_stability,
    characteristic_quasi_polynomial,
    rightmost_roots,
    stable_mask,
    unstable_root_count,
)

__version__ = "0.1.0"

__all__ = [
    "__version__",
    "TdsuspensionError",
    "ParameterError",
    "StabilityError",
    "SimulationError",
    "VehicleParameters",
    "NondimensionalGroups",
    "DelayedFeedback",
    "VehicleModel",
    "StateSpace",
    "SENSORS",
    "ACTUATORS",
    "OUTPUTS",
    "FrequencyResponse",
    "Peak",
    "HarmonicSteadyState",
    "frequency_response",
    "transfer_function",
    "harmonic_steady_state",
    "StabilityAnalysis",
    "analyze_stability",
    "characteristic_quasi_polynomial",
    "stable_mask",
    "unstable_root_count",
    "rightmost_roots",
    "gain_delay_chart",
    "damping_gain_map",
]

from ._deprecation import module_getattr as _module_getattr  # noqa: E402

#: The paper's charts live in tdsuspension.paper.charts; these names warn and point there
#: (nothing generic imports the paper's package).
__getattr__ = _module_getattr(__name__, {"damping_gain_map": "tdsuspension.paper.charts:damping_gain_map",
                                         "gain_delay_chart": "tdsuspension.paper.charts:gain_delay_chart"})
