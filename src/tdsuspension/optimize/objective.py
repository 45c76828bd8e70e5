"""Old home of the evaluators and their record: every name now lives in
:mod:`.evaluation`, :mod:`.measurement` or :mod:`.legacy`, and warns when taken from here."""

from .._deprecation import module_getattr

__getattr__ = module_getattr(__name__, {
    "WEIGHTS": "tdsuspension.optimize.evaluation:WEIGHTS",
    "CONSTRAINTS": "tdsuspension.optimize.evaluation:CONSTRAINTS",
    "EVALUATORS": "tdsuspension.optimize.measurement:MEASUREMENTS",
    "Evaluation": "tdsuspension.optimize.evaluation:Evaluation",
    "PlantEvaluation": "tdsuspension.optimize.evaluation:Evaluation",
    "TimeDomainEvaluator": "tdsuspension.optimize.legacy:TimeDomainEvaluator",
    "SpectralEvaluator": "tdsuspension.optimize.legacy:SpectralEvaluator",
    "PlantSpectralEvaluator": "tdsuspension.optimize.legacy:PlantSpectralEvaluator",
    "PlantTimeDomainEvaluator": "tdsuspension.optimize.legacy:PlantTimeDomainEvaluator",
    "make_evaluator": "tdsuspension.optimize.evaluation:make_evaluator",
    "line_responses": "tdsuspension.optimize.legacy:line_responses",
    "window_statistics": "tdsuspension.optimize.measurement:window_statistics",
    "describe_window": "tdsuspension.optimize.measurement:describe_window",
    "SPECTRA": "tdsuspension.optimize.measurement:SPECTRA",
    "DEFAULT_SPECTRUM": "tdsuspension.optimize.measurement:DEFAULT_SPECTRUM",
    "BAND_RTOL": "tdsuspension.optimize.measurement:BAND_RTOL",
    "check_spectrum": "tdsuspension.optimize.measurement:check_spectrum",
    "has_band_spectrum": "tdsuspension.optimize.measurement:has_band_spectrum",
    "band_rms": "tdsuspension.optimize.measurement:band_rms",
    "BandQuadrature": "tdsuspension.optimize.measurement:BandQuadrature",
    "check_time_window": "tdsuspension.optimize.measurement:check_time_window",
    "check_scenario": "tdsuspension.optimize.evaluation:check_scenario",
})
