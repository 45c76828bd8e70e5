"""Old home of the paper's ``(g, tau)`` optimiser: every name now lives in
:mod:`tdsuspension.optimize.engine`, :mod:`tdsuspension.optimize.space` or
:mod:`tdsuspension.optimize.legacy`, and warns when taken from here."""

from .._deprecation import module_getattr

__getattr__ = module_getattr(__name__, {
    "FeedbackOptimization": "tdsuspension.optimize.engine:Optimization",
    "optimize_feedback": "tdsuspension.optimize.legacy:optimize_feedback",
    "evaluate_feedback": "tdsuspension.optimize.legacy:evaluate_feedback",
    "DEFAULT_G_BOUNDS": "tdsuspension.optimize.space:DEFAULT_G_BOUNDS",
    "DEFAULT_TAU_BOUNDS": "tdsuspension.optimize.space:DEFAULT_TAU_BOUNDS",
    "_bounds": "tdsuspension.optimize.space:check_box",
})
