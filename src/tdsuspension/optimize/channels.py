"""Old home of the several-channel design: every name now lives in
:mod:`tdsuspension.optimize.space`, :mod:`tdsuspension.optimize.measurement`,
:mod:`tdsuspension.optimize.evaluation`, :mod:`tdsuspension.optimize.engine` or
:mod:`tdsuspension.optimize.legacy`, and warns when taken from here."""

from .._deprecation import module_getattr

__getattr__ = module_getattr(__name__, {
    "TunedVariable": "tdsuspension.optimize.space:TunedVariable",
    "DesignSpace": "tdsuspension.optimize.space:DesignSpace",
    "tunable_variables": "tdsuspension.optimize.space:tunable_variables",
    "KINDS": "tdsuspension.optimize.space:KINDS",
    "LineBound": "tdsuspension.optimize.measurement:LineBound",
    "ExceedanceBound": "tdsuspension.optimize.measurement:ExceedanceBound",
    "PEAK_RULES": "tdsuspension.optimize.measurement:PEAK_RULES",
    "MIN_GAUSSIAN_LINES": "tdsuspension.optimize.measurement:MIN_GAUSSIAN_LINES",
    "SpectralMeasurement": "tdsuspension.optimize.measurement:SpectralMeasurement",
    "TimeMeasurement": "tdsuspension.optimize.measurement:TimeMeasurement",
    "MEASUREMENTS": "tdsuspension.optimize.measurement:MEASUREMENTS",
    "ChannelEvaluation": "tdsuspension.optimize.evaluation:Evaluation",
    "ChannelEvaluator": "tdsuspension.optimize.evaluation:Evaluator",
    "make_channel_evaluator": "tdsuspension.optimize.legacy:make_channel_evaluator",
    "ChannelOptimization": "tdsuspension.optimize.engine:Optimization",
    "optimize_channels": "tdsuspension.optimize.legacy:optimize_channels",
})
