"""Time simulation of delayed loops: batched, exact discretisation with held inputs.

:func:`simulate` is the one entry point (any :class:`~tdsuspension.plant.Plant`, or an
adapter carrying one); it runs the engine of :data:`ENGINES` that serves the loop's
structure. :mod:`.inputs` (force law, history, step check), :mod:`.guards` (grid, memory and
divergence checks of every engine), :mod:`.discretisation` (hold matrices, interpolation
weights), :mod:`.kernels` (the registry of compiled loops: :mod:`.kernel_unrolled`,
:mod:`.kernel_lanes`, :mod:`.kernel_generic`), :mod:`.result` (the one result),
:mod:`.simulator` (the prepared one-channel engine, for any plant of one channel on six
states and one contact, :mod:`.one_channel`), :mod:`.plant` (the generic engine),
:mod:`.steady` (the exact steady state on a road of sinusoids). The method is described in ``docs/simulation.md``.
"""

from .._deprecation import module_getattr
from .discretisation import HOLDS, Discretisation, _interpolation_weights, _jump_correction, _lags, discretise
from .discretisation import _DISCRETISATIONS  # noqa: F401  (cleared by the benchmark)
from .engine import ENGINES, Engine, LoopStructure, engine_for, simulate, simulate_plant
from .inputs import RESOLUTION, ForceLaw, History, PlantForceLaw, PlantHistory, check_step
from .kernels import PARALLEL_PARTICLES, _kernel
from .result import STATUS, SimulationResult
from .simulator import _KERNEL_DATA, DIVERGENCE_FACTOR, KERNELS, Simulator  # noqa: F401
from .steady import steady_state_response

__all__ = [
    "ForceLaw",
    "History",
    "PlantForceLaw",
    "PlantHistory",
    "Discretisation",
    "Simulator",
    "SimulationResult",
    "STATUS",
    "simulate",
    "ENGINES",
    "Engine",
    "LoopStructure",
    "engine_for",
    "discretise",
    "steady_state_response",
    "DIVERGENCE_FACTOR",
    "RESOLUTION",
    "check_step",
    "HOLDS",
    "KERNELS",
    "PARALLEL_PARTICLES",
]

__getattr__ = module_getattr(__name__, {
    "PlantSimulationResult": "tdsuspension.simulation.result:SimulationResult",
})
