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

The package is itself callable as its entry point: ``tdsuspension.optimize(plant, road=...)``
is ``tdsuspension.optimize.optimize(plant, road=...)`` (the public name ``optimize`` of
:mod:`tdsuspension` is this package, so ``import tdsuspension.optimize as opt`` and
``from tdsuspension.optimize import pso`` keep their meaning).

Examples
--------
>>> import tdsuspension
>>> import tdsuspension.optimize as opt
>>> tdsuspension.optimize is opt and callable(opt)
True
"""

import inspect as _inspect
import sys as _sys
import types as _types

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


class _OptimizePackage(_types.ModuleType):
    """The package :mod:`tdsuspension.optimize`, callable as :func:`~tdsuspension.optimize.optimize`."""

    def __call__(self, plant, **options) -> Optimization:
        """Run :func:`tdsuspension.optimize.optimize` (``plant`` first, the options by keyword)."""
        return optimize(plant, **options)


_sys.modules[__name__].__class__ = _OptimizePackage
#: What ``inspect.signature(tdsuspension.optimize)`` reports: the entry point's.
__signature__ = _inspect.signature(optimize)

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
