"""Time simulation of delayed loops: batched, exact discretisation with held inputs.

:mod:`.inputs` (force law, history, step check), :mod:`.discretisation` (hold matrices,
interpolation weights), :mod:`.kernels` (the compiled loops), :mod:`.result` (the result
object), :mod:`.simulator` (the paper's model). The method is described in
``docs/simulation.md``.
"""

from .discretisation import HOLDS, Discretisation, _interpolation_weights, _jump_correction, _lags, discretise
from .discretisation import _DISCRETISATIONS  # noqa: F401  (cleared by the benchmark)
from .inputs import RESOLUTION, ForceLaw, History, PlantForceLaw, PlantHistory, check_step
from .kernels import PARALLEL_PARTICLES, _kernel
from .plant import PlantSimulationResult, simulate_plant
from .result import SimulationResult
from .simulator import _KERNEL_DATA, DIVERGENCE_FACTOR, KERNELS, Simulator, simulate, steady_state_response  # noqa: F401

__all__ = [
    "ForceLaw",
    "History",
    "PlantForceLaw",
    "PlantHistory",
    "Discretisation",
    "Simulator",
    "SimulationResult",
    "simulate",
    "simulate_plant",
    "PlantSimulationResult",
    "discretise",
    "steady_state_response",
    "DIVERGENCE_FACTOR",
    "RESOLUTION",
    "check_step",
    "HOLDS",
    "KERNELS",
    "PARALLEL_PARTICLES",
]
