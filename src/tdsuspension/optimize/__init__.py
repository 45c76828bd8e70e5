"""Optimisation of the delayed-feedback parameters (the paper's Section 4).

- :mod:`.pso`: particle swarm with the paper's adaptive inertia weight (Eq. 20, sign
  corrected) and the constant / linearly decreasing weights;
- :mod:`.baselines`: standard PSO and SciPy's differential evolution on equal budgets;
- :mod:`.objective`: the fitness of Eq. (15) with the constraints of Eq. (19), a
  time-domain and an exact spectral evaluator;
- :mod:`.resonator`: the delayed-resonator solutions of the harmonic case;
- :mod:`.feedback`: :func:`optimize_feedback` end to end.
"""

from .baselines import METHODS, adaptive_pso, differential_evolution, standard_pso
from .feedback import (
    DEFAULT_G_BOUNDS,
    DEFAULT_TAU_BOUNDS,
    FeedbackOptimization,
    evaluate_feedback,
    optimize_feedback,
)
from .objective import (
    CONSTRAINTS,
    EVALUATORS,
    WEIGHTS,
    Evaluation,
    PlantEvaluation,
    PlantSpectralEvaluator,
    PlantTimeDomainEvaluator,
    SpectralEvaluator,
    TimeDomainEvaluator,
    line_responses,
    make_evaluator,
)
from .pso import (
    AdaptiveInertia,
    ConstantInertia,
    LinearDecreasingInertia,
    PSOResult,
    particle_swarm,
)
from .resonator import DelayedResonator, delayed_resonator
from .result import OptimizationResult

__all__ = [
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
    "EVALUATORS",
    "PlantEvaluation",
    "PlantSpectralEvaluator",
    "PlantTimeDomainEvaluator",
    "Evaluation",
    "TimeDomainEvaluator",
    "SpectralEvaluator",
    "line_responses",
    "make_evaluator",
    "DelayedResonator",
    "delayed_resonator",
    "FeedbackOptimization",
    "optimize_feedback",
    "evaluate_feedback",
    "DEFAULT_G_BOUNDS",
    "DEFAULT_TAU_BOUNDS",
]
