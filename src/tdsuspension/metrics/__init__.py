"""Ride metrics: RMS and peaks, ISO 2631-1 comfort, and the constraints of Eq. (16)-(18).

By role: :mod:`.ride` (RMS, peaks, windows, constraints), :mod:`.iso2631` (weightings,
comfort, the seat point), :mod:`.report` (everything of a run at once) and
:mod:`.objective` (the objective of Eq. (15) and a plant's declared one).

All functions work on batches: signals of shape ``(p, n)`` (particles x samples) give
results of shape ``(p,)``. Metrics are taken over a window ``settle <= t <= until`` so
that the start-up transient can be skipped. A particle whose simulation diverged has
every metric ``inf`` (its response is unbounded) and fails every constraint; no NaN is
ever returned.

ISO 2631-1
----------
* The paper's weighting, Eq. (23): ``w(f) = 0.5`` on (0.5, 2] Hz, ``f/4`` on (2, 4],
  ``1`` on (4, 12.5], ``12.5/f`` on (12.5, 80], zero elsewhere, applied to the spectrum
  of the window (:func:`weighted_rms_paper`). Eq. (22) reduces to ``a_w = a_zw`` for
  vertical vibration only.
* The standard's ``W_k`` (ISO 2631-1:1997 Annex A; parameters as in ISO 8041): band
  limiting (2nd-order Butterworth high pass at f1 = 0.4 Hz and low pass at f2 = 100 Hz),
  acceleration-velocity transition ``(1 + s/w3) / (1 + s/(Q4 w4) + s^2/w4^2)`` with
  f3 = f4 = 12.5 Hz, Q4 = 0.63, and upward step
  ``(s^2 + s w5/Q5 + w5^2) / (s^2 + s w6/Q6 + w6^2)`` with f5 = 2.37 Hz, Q5 = 0.91,
  f6 = 3.35 Hz, Q6 = 0.91 (:func:`wk_response`). In the time domain it is applied as the
  bilinear transform of that analog filter (:func:`wk_filter`), from ``t = 0`` so that
  the filter's own transient has died out by the settle time; records with a step
  longer than 1 ms are resampled for it first (band-limited), so every step works.
* Weighted RMS ``a_w``, vibration dose value ``VDV = (int a_w^4 dt)^(1/4)``, crest factor
  ``max|a_w| / a_w`` (the basic RMS method is adequate for crest factors <= 9) and the
  comfort reactions of Annex C (overlapping bands; all that apply are reported).
"""

from __future__ import annotations

from .ride import (RIDE_QUANTITIES, DEFAULT_Z_MAX, rms, peak, RideMetrics, ride_metrics, ConstraintCheck,
                   check_constraints)
from .iso2631 import (WK_PARAMETERS, COMFORT_BANDS, CREST_FACTOR_LIMIT, WK_MAX_STEP, paper_weighting,
                      wk_response, wk_sos, wk_filter, weighted_rms_paper, weighted_rms_spectral,
                      comfort_reaction, ComfortMetrics, iso2631, COMFORT_POINTS, comfort_output, seat_output,
                      weighted_rms_lines)
from .report import RideReport, ride_report
from .objective import (OBJECTIVE_WEIGHTS, OBJECTIVE_CONSTRAINTS, check_objective_weights, RideConstraint,
                        ObjectiveValue, RideObjective, UNEXCITED, paper_objective, objective_constraints)

__all__ = [
    "RIDE_QUANTITIES",
    "DEFAULT_Z_MAX",
    "WK_PARAMETERS",
    "COMFORT_BANDS",
    "CREST_FACTOR_LIMIT",
    "WK_MAX_STEP",
    "rms",
    "peak",
    "RideMetrics",
    "ride_metrics",
    "paper_weighting",
    "wk_response",
    "wk_sos",
    "wk_filter",
    "weighted_rms_paper",
    "weighted_rms_spectral",
    "comfort_reaction",
    "ComfortMetrics",
    "iso2631",
    "ConstraintCheck",
    "check_constraints",
    "RideReport",
    "ride_report",
    "OBJECTIVE_WEIGHTS",
    "OBJECTIVE_CONSTRAINTS",
    "paper_objective",
    "objective_constraints",
    "RideObjective",
    "UNEXCITED",
    "RideConstraint",
    "COMFORT_POINTS",
    "comfort_output",
    "seat_output",
    "weighted_rms_lines",
    "ObjectiveValue",
    "check_objective_weights",
]
