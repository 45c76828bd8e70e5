"""Optimisation of a plant's delayed-feedback gains and delays (the paper's Section 4).

- :mod:`.space`: the design space, which channel gains and delays are tuned in which box;
- :mod:`.measurement`: the measurement strategies (exact spectral steady state, batched
  simulations), the road spectra, the peak rules and the windows;
- :mod:`.evaluation`: the one evaluator (a design space x a measurement, a swarm in, costs
  out) and its one record, scored by one :class:`~tdsuspension.metrics.RideObjective`;
- :mod:`.engine`: :func:`optimize`, the one entry point, and its :class:`Optimization`;
- :mod:`.pso`: particle swarm with the paper's adaptive inertia weight (Eq. 20, sign
  corrected) and the constant / linearly decreasing weights;
- :mod:`.baselines`: standard PSO and SciPy's differential evolution on equal budgets;
- :mod:`.resonator`: the delayed-resonator solutions of the harmonic case;
- :mod:`.legacy`: the previous release's ``(g, tau)`` entry points, as deprecated wrappers.
"""

from .._deprecation import module_getattr
from .baselines import METHODS, adaptive_pso, differential_evolution, standard_pso
from .engine import Optimization, optimize
from .evaluation import CONSTRAINTS, WEIGHTS, Evaluation, Evaluator, make_evaluator
from .measurement import (DEFAULT_SPECTRUM, MEASUREMENTS, SPECTRA, ExceedanceBound, LineBound, SpectralMeasurement,
                          TimeMeasurement)
from .pso import (
    AdaptiveInertia,
    ConstantInertia,
    LinearDecreasingInertia,
    PSOResult,
    particle_swarm,
)
from .resonator import DelayedResonator, delayed_resonator
from .result import OptimizationResult
from .space import DEFAULT_G_BOUNDS, DEFAULT_TAU_BOUNDS, DesignSpace, TunedVariable, tunable_variables

__all__ = [
    "optimize",
    "Optimization",
    "make_evaluator",
    "Evaluator",
    "Evaluation",
    "DesignSpace",
    "TunedVariable",
    "tunable_variables",
    "SpectralMeasurement",
    "TimeMeasurement",
    "MEASUREMENTS",
    "LineBound",
    "ExceedanceBound",
    "SPECTRA",
    "DEFAULT_SPECTRUM",
    "particle_swarm",
    "OptimizationResult",
    "PSOResult",
    "AdaptiveInertia",
    "ConstantInertia",
    "LinearDecreasingInertia",
    "adaptive_pso",
    "standard_pso",
    "differential_evolution",
    "METHODS",
    "WEIGHTS",
    "CONSTRAINTS",
    "DelayedResonator",
    "delayed_resonator",
    "DEFAULT_G_BOUNDS",
    "DEFAULT_TAU_BOUNDS",
]

_LEGACY = "tdsuspension.optimize.legacy"
__getattr__ = module_getattr(__name__, {
    "optimize_feedback": f"{_LEGACY}:optimize_feedback",
    "evaluate_feedback": f"{_LEGACY}:evaluate_feedback",
    "FeedbackOptimization": "tdsuspension.optimize.engine:Optimization",
    "PlantEvaluation": "tdsuspension.optimize.evaluation:Evaluation",
    "TimeDomainEvaluator": f"{_LEGACY}:TimeDomainEvaluator",
    "SpectralEvaluator": f"{_LEGACY}:SpectralEvaluator",
    "PlantSpectralEvaluator": f"{_LEGACY}:PlantSpectralEvaluator",
    "PlantTimeDomainEvaluator": f"{_LEGACY}:PlantTimeDomainEvaluator",
    "line_responses": f"{_LEGACY}:line_responses",
    "EVALUATORS": "tdsuspension.optimize.measurement:MEASUREMENTS",
})
