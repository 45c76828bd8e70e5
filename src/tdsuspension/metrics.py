"""Ride metrics: RMS and peaks, ISO 2631-1 comfort, and the constraints of Eq. (16)-(18).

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

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ._validation import check_array, check_choice, check_real
from .errors import ParameterError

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
    "RideConstraint",
    "COMFORT_POINTS",
    "comfort_output",
    "weighted_rms_lines",
    "ObjectiveValue",
    "check_objective_weights",
]

#: The four quantities of the paper's objective (Eq. 15), sigma_1 .. sigma_4.
RIDE_QUANTITIES = ("passenger_acceleration", "body_acceleration", "suspension_deflection",
                   "tire_dynamic_load")

#: The weights mu_1..mu_4 of the paper's objective, Eq. (15), in the order of
#: :data:`RIDE_QUANTITIES` (the errata sheet: 0.3/0.3/0.2/0.2).
OBJECTIVE_WEIGHTS = (0.3, 0.3, 0.2, 0.2)

#: The ride constraints of Eq. (19) that :func:`objective_constraints` checks (with Eq.
#: 16-18); stability and ``tau > 0`` are the caller's (they decide whether a ride is
#: measured at all).
OBJECTIVE_CONSTRAINTS = (
    "passenger_acceleration_below_passive",    # sigma_1 < sigma_1,passive
    "body_acceleration_below_passive",         # sigma_2 < sigma_2,passive
    "suspension_travel",                       # max |x_s - x_u| <= z_max       (Eq. 16)
    "tire_load",                               # max |k3 (x_u - x_r)| <= F      (Eq. 17-18)
)

#: Suspension working space z_max of Eq. (16), m. The paper gives no value; 0.1 m is a
#: typical passenger-car rattle space (and above the passive harmonic case's 0.0875 m).
DEFAULT_Z_MAX = 0.1

#: ISO 2631-1 / ISO 8041 parameters of the W_k weighting (frequencies in Hz).
WK_PARAMETERS = {"f1": 0.4, "Q1": 1.0 / math.sqrt(2.0), "f2": 100.0, "Q2": 1.0 / math.sqrt(2.0),
                 "f3": 12.5, "f4": 12.5, "Q4": 0.63, "f5": 2.37, "Q5": 0.91, "f6": 3.35, "Q6": 0.91}

#: ISO 2631-1 Annex C comfort reactions: (low, high, label) in m/s^2; the bands overlap.
COMFORT_BANDS = (
    (0.0, 0.315, "not uncomfortable"),
    (0.315, 0.63, "a little uncomfortable"),
    (0.5, 1.0, "fairly uncomfortable"),
    (0.8, 1.6, "uncomfortable"),
    (1.25, 2.5, "very uncomfortable"),
    (2.0, math.inf, "extremely uncomfortable"),
)

#: ISO 2631-1: the basic (RMS) evaluation is adequate for crest factors up to 9.
CREST_FACTOR_LIMIT = 9.0

#: Longest sample step, s, at which the digital W_k filter is applied directly; coarser
#: records are resampled first (see :func:`wk_filter`).
WK_MAX_STEP = 1e-3


# ---------------------------------------------------------------------------------------
# RMS and peaks
# ---------------------------------------------------------------------------------------
def rms(x, axis: int = -1) -> np.ndarray:
    """Root mean square over `axis`: ``sqrt(sum x_k^2 / n)`` (the paper's sigma)."""
    x = _samples("x", x)
    return np.sqrt(np.mean(x * x, axis=axis))


def peak(x, axis: int = -1) -> np.ndarray:
    """Largest absolute value over `axis`."""
    return np.max(np.abs(_samples("x", x)), axis=axis)


def _samples(name: str, x) -> np.ndarray:
    """`x` as a float array with at least one sample (a ParameterError naming `name` otherwise;
    NaN and inf are kept: a diverged run's samples)."""
    if x is None or isinstance(x, (str, bytes)):
        raise ParameterError(f"{name} = {x!r} is not allowed: must be an array of samples", parameter=name,
                             value=x)
    try:
        array = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} is not allowed: must be an array of real numbers", parameter=name,
                             value=x) from None
    if array.ndim == 0 or array.size == 0:
        raise ParameterError(f"{name} with shape {array.shape} is not allowed: must hold at least one sample "
                             "along the axis", parameter=name, value=x)
    return array


def _check_result(result) -> None:
    if not (hasattr(result, "outputs") and hasattr(result, "time")):
        raise ParameterError(f"result = {result!r:.60} is not allowed: must be a simulation result "
                             "(SimulationResult or PlantSimulationResult)", parameter="result", value=result)


def _window(result, settle: float, until: float | None) -> np.ndarray:
    mask = result.window(settle=settle, until=until)
    if mask.sum() < 2:
        raise ParameterError(
            f"settle = {settle!r} is not allowed: the window [{settle}, "
            f"{result.duration if until is None else until}] s holds fewer than 2 samples"
        )
    return mask


def _mark_unstable(values: np.ndarray, stable: np.ndarray) -> np.ndarray:
    return np.where(stable, values, np.inf)


@dataclass(frozen=True, eq=False)
class RideMetrics:
    """RMS and peak of the ride quantities over a window, per particle.

    Attributes
    ----------
    rms, peak : dict of str -> ndarray, shape (p,)
        Units of the quantities (m/s^2, m, N); ``inf`` for diverged particles.
    stable : ndarray of bool, shape (p,)
    settle, until : float
        The window, s.
    samples : int
        Number of samples in the window.
    """

    rms: dict[str, np.ndarray]
    peak: dict[str, np.ndarray]
    stable: np.ndarray
    settle: float
    until: float
    samples: int

    def to_dict(self, particle: int | None = None) -> dict[str, object]:
        """JSON-ready values; a single particle gives scalars (default: the only one)."""
        if particle is None and self.stable.size == 1:
            particle = 0
        pick = (lambda v: v.tolist()) if particle is None else (lambda v: float(v[particle]))
        return {"rms": {k: pick(v) for k, v in self.rms.items()},
                "peak": {k: pick(v) for k, v in self.peak.items()},
                "window": {"settle": self.settle, "until": self.until, "samples": self.samples}}


def ride_metrics(result, *, settle: float = 0.0, until: float | None = None,
                 quantities: Sequence[str] = RIDE_QUANTITIES) -> RideMetrics:
    """RMS and peak of `quantities` of a :class:`~tdsuspension.simulation.SimulationResult`.

    Parameters
    ----------
    result : SimulationResult
    settle : float
        Start of the window, s (skips the start-up transient).
    until : float, optional
        End of the window, s (default: the end of the run).
    quantities : sequence of str
        Output names (default: the paper's four, Eq. 15).

    Returns
    -------
    RideMetrics
    """
    _check_result(result)
    mask = _window(result, settle, until)
    stable = result.stable
    out_rms, out_peak = {}, {}
    for name in quantities:
        check_choice("quantity", name, result.outputs)
        x = result.outputs[name][:, mask]
        out_rms[name] = _mark_unstable(rms(x), stable)
        out_peak[name] = _mark_unstable(peak(x), stable)
    end = result.duration if until is None else float(until)
    return RideMetrics(rms=out_rms, peak=out_peak, stable=stable.copy(), settle=float(settle),
                       until=end, samples=int(mask.sum()))


# ---------------------------------------------------------------------------------------
# ISO 2631-1 weightings
# ---------------------------------------------------------------------------------------
def paper_weighting(f) -> np.ndarray:
    """The paper's piecewise frequency weighting w(f), Eq. (23) (zero outside 0.5-80 Hz)."""
    f = check_array("f", f)
    w = np.zeros(f.shape)
    w = np.where((f > 0.5) & (f <= 2.0), 0.5, w)
    w = np.where((f > 2.0) & (f <= 4.0), f / 4.0, w)
    w = np.where((f > 4.0) & (f <= 12.5), 1.0, w)
    safe = np.where(f > 0, f, 1.0)
    w = np.where((f > 12.5) & (f <= 80.0), 12.5 / safe, w)
    return w


def _wk_zpk():
    p = WK_PARAMETERS
    w = {k: 2.0 * math.pi * v for k, v in p.items() if k.startswith("f")}
    quad = lambda wn, q: np.roots([1.0, wn / q, wn * wn])  # noqa: E731
    zeros = np.concatenate([[0.0, 0.0], [-w["f3"]], quad(w["f5"], p["Q5"])])
    poles = np.concatenate([quad(w["f1"], p["Q1"]), quad(w["f2"], p["Q2"]),
                            quad(w["f4"], p["Q4"]), quad(w["f6"], p["Q6"])])
    gain = w["f2"] ** 2 * w["f4"] ** 2 / w["f3"]
    return zeros, poles, gain


def wk_response(f) -> np.ndarray:
    """Complex analog W_k weighting ``H(i 2 pi f)`` of ISO 2631-1 Annex A (f in Hz)."""
    s = 2j * math.pi * check_array("f", f)
    p = WK_PARAMETERS
    w = {k: 2.0 * math.pi * v for k, v in p.items() if k.startswith("f")}
    with np.errstate(divide="ignore", invalid="ignore"):
        high = s**2 / (s**2 + s * w["f1"] / p["Q1"] + w["f1"] ** 2)
    low = w["f2"] ** 2 / (s**2 + s * w["f2"] / p["Q2"] + w["f2"] ** 2)
    transition = (1 + s / w["f3"]) / (1 + s / (p["Q4"] * w["f4"]) + (s / w["f4"]) ** 2)
    step = (s**2 + s * w["f5"] / p["Q5"] + w["f5"] ** 2) / (s**2 + s * w["f6"] / p["Q6"] + w["f6"] ** 2)
    return high * low * transition * step


def wk_sos(dt: float) -> np.ndarray:
    """Second-order sections of the digital W_k filter for sample step `dt` (bilinear).

    The digital response at f equals the analog one at the warped frequency
    ``(fs/pi) tan(pi f / fs)`` (exact property of the bilinear transform), so its
    magnitude falls short of the analog W_k by an error growing as ``(f/fs)^2``: at
    fs = 1 kHz 0.03 % at 12.5 Hz, 0.12 % at 20 Hz, 0.9 % at 50 Hz and 3.4 % (0.3 dB) at
    80 Hz, the top of ISO 2631-1's range; at fs = 4 kHz 0.2 % at 80 Hz.
    """
    from scipy import signal

    dt = check_real("dt", dt, positive=True)
    fs = 1.0 / dt
    if fs <= 2.0 * WK_PARAMETERS["f2"]:
        raise ParameterError(
            f"dt = {dt!r} is not allowed for the W_k filter: the sampling rate must exceed "
            f"{2 * WK_PARAMETERS['f2']:g} Hz (dt < {1 / (2 * WK_PARAMETERS['f2']):g} s)"
        )
    z, p, k = _wk_zpk()
    zd, pd, kd = signal.bilinear_zpk(z, p, k, fs)
    return signal.zpk2sos(zd, pd, kd)


def wk_filter(a, dt: float, axis: int = -1) -> np.ndarray:
    """W_k-weighted acceleration at the samples of `a`, the filter running from the first
    sample (causal).

    The digital filter (:func:`wk_sos`) runs at a step of at most :data:`WK_MAX_STEP`
    (1 ms, where the bilinear transform is within 0.03 % of the analog W_k up to 12.5 Hz,
    0.12 % at 20 Hz, and
    its 100 Hz band limit is representable). A coarser record -- e.g. a cubic-hold
    simulation at 10 ms -- is first resampled by band-limited polyphase interpolation
    (:func:`scipy.signal.resample_poly` with a Kaiser-windowed sinc, by the whole factor
    that brings the step to 1 ms or below), filtered, and read back at its own samples;
    its content above its Nyquist frequency is unknown and taken as zero. No step is
    refused.
    """
    from scipy import signal

    dt = check_real("dt", dt, positive=True)
    a = np.asarray(a, dtype=float)
    factor = max(1, math.ceil(dt / WK_MAX_STEP - 1e-9))
    if factor == 1:
        return signal.sosfilt(wk_sos(dt), a, axis=axis)
    # a long Kaiser-windowed sinc (40 input samples each side, beta 10): interpolation
    # error ~1e-6 of the amplitude up to 0.9 of the record's Nyquist frequency (scipy's
    # default filter, 10 samples and beta 5, errs by ~1e-3)
    taps = signal.firwin(2 * 40 * factor + 1, 1.0 / factor, window=("kaiser", 10.0))
    fine = signal.resample_poly(a, factor, 1, axis=axis, window=taps, padtype="line")
    weighted = signal.sosfilt(wk_sos(dt / factor), fine, axis=axis)
    return np.take(weighted, np.arange(a.shape[axis]) * factor, axis=axis)


def _spectral_weighted_rms(x: np.ndarray, dt: float, weight_of_f) -> np.ndarray:
    """RMS of the signal after multiplying its spectrum by weight(f), via Parseval.

    The record is tapered with a Hann window first (and the power normalised by the
    window's mean square): a window holding a non-integer number of periods would
    otherwise leak a line's power into bins far away, where a piecewise weighting such
    as Eq. (23) has other values. For weight = 1 the result is the Hann-weighted RMS of
    the record, which for a stationary signal estimates the plain RMS.
    """
    n = x.shape[-1]
    taper = np.hanning(n + 2)[1:-1] if n > 2 else np.ones(n)
    spectrum = np.fft.rfft(x * taper, axis=-1)
    f = np.fft.rfftfreq(n, dt)
    factor = np.full(f.size, 2.0)
    factor[0] = 1.0
    if n % 2 == 0:
        factor[-1] = 1.0
    power = np.abs(spectrum) ** 2 * (factor * np.abs(weight_of_f(f)) ** 2)
    return np.sqrt(np.sum(power, axis=-1) / (n * np.sum(taper**2)))


def weighted_rms_paper(a, dt: float) -> np.ndarray:
    """Weighted RMS with the paper's Eq. (23) applied to the DFT of `a` (last axis)."""
    dt = check_real("dt", dt, positive=True)
    return _spectral_weighted_rms(np.asarray(a, dtype=float), dt, paper_weighting)


def weighted_rms_spectral(a, dt: float) -> np.ndarray:
    """Weighted RMS with the analog ``|W_k|`` applied to the DFT of `a` (last axis).

    An independent way to the same number as ``rms(wk_filter(a))`` for records much
    longer than the filter's memory (the DFT treats the window as periodic).
    """
    dt = check_real("dt", dt, positive=True)

    def weight(f):
        out = np.abs(wk_response(np.where(f > 0, f, 1.0)))
        return np.where(f > 0, out, 0.0)

    return _spectral_weighted_rms(np.asarray(a, dtype=float), dt, weight)


def comfort_reaction(a_w: float) -> list[str]:
    """ISO 2631-1 Annex C comfort reactions whose band ``[low, high)`` contains `a_w` (m/s^2).

    Examples
    --------
    >>> comfort_reaction(0.55)
    ['a little uncomfortable', 'fairly uncomfortable']
    """
    if isinstance(a_w, bool) or not isinstance(a_w, (int, float, np.floating, np.integer)) or np.isnan(a_w):
        raise ParameterError(f"a_w = {a_w!r:.60} is not allowed: must be a real number, m/s^2", parameter="a_w",
                             value=a_w)
    if not math.isfinite(a_w):
        return ["extremely uncomfortable"]
    return [label for low, high, label in COMFORT_BANDS if low <= a_w < high]


@dataclass(frozen=True, eq=False)
class ComfortMetrics:
    """ISO 2631-1 evaluation of one acceleration signal, per particle.

    Attributes
    ----------
    signal : str
        The output evaluated (e.g. ``"passenger_acceleration"``).
    a_w : ndarray, shape (p,)
        W_k-weighted RMS acceleration (time-domain filter), m/s^2.
    a_w_paper : ndarray, shape (p,)
        Weighted RMS with the paper's Eq. (23), m/s^2.
    vdv : ndarray, shape (p,)
        Vibration dose value over the window, m/s^1.75.
    crest_factor : ndarray, shape (p,)
        Peak of the weighted signal over a_w.
    comfort : list of list of str
        Annex C comfort reactions for a_w.
    """

    signal: str
    a_w: np.ndarray
    a_w_paper: np.ndarray
    vdv: np.ndarray
    crest_factor: np.ndarray
    comfort: list[list[str]]

    @property
    def basic_method_valid(self) -> np.ndarray:
        """ISO 2631-1: the RMS method is adequate when the crest factor is <= 9."""
        return self.crest_factor <= CREST_FACTOR_LIMIT

    def to_dict(self, particle: int | None = None) -> dict[str, object]:
        if particle is None and self.a_w.size == 1:
            particle = 0
        if particle is None:
            pick = lambda v: v.tolist()  # noqa: E731
            comfort = self.comfort
        else:
            pick = lambda v: v[particle].item()  # noqa: E731
            comfort = self.comfort[particle]
        return {"signal": self.signal, "a_w": pick(self.a_w), "a_w_paper": pick(self.a_w_paper),
                "vdv": pick(self.vdv), "crest_factor": pick(self.crest_factor),
                "basic_method_valid": pick(self.basic_method_valid), "comfort": comfort}


def iso2631(result, *, signal: str = "passenger_acceleration", settle: float = 0.0,
            until: float | None = None) -> ComfortMetrics:
    """ISO 2631-1 comfort metrics of one acceleration output of a simulation.

    Parameters
    ----------
    result : SimulationResult
    signal : str
        Acceleration output to evaluate (default the passenger's, the seat surface).
    settle, until : float
        The evaluation window, s. The W_k filter runs from t = 0.

    Returns
    -------
    ComfortMetrics
    """
    _check_result(result)
    check_choice("signal", signal, [k for k in result.outputs if k.endswith("acceleration")])
    mask = _window(result, settle, until)
    dt = result.dt * result.save_every
    a = result.outputs[signal]
    weighted = wk_filter(a, dt)[:, mask]
    stable = result.stable
    a_w = rms(weighted)
    vdv = (np.sum(weighted**4, axis=-1) * dt) ** 0.25
    with np.errstate(divide="ignore", invalid="ignore"):
        crest = np.where(a_w > 0, peak(weighted) / np.where(a_w > 0, a_w, 1.0), 0.0)
    a_w = _mark_unstable(a_w, stable)
    paper = _mark_unstable(weighted_rms_paper(a[:, mask], dt), stable)
    return ComfortMetrics(signal=signal, a_w=a_w, a_w_paper=paper,
                          vdv=_mark_unstable(vdv, stable), crest_factor=_mark_unstable(crest, stable),
                          comfort=[comfort_reaction(float(v)) for v in a_w])


# ---------------------------------------------------------------------------------------
# constraints of Eq. (16)-(18)
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class ConstraintCheck:
    """The constraints of Eq. (16)-(18) over a window, per particle.

    ``|x_s - x_u| <= z_max`` (Eq. 16) and ``|k3 (x_u - x_r)| <= F`` with the static tyre
    load ``F = (m_p + m_s + m_u) 9.81`` (Eq. 17-18; the paper prints k2, the tyre
    stiffness k3 is meant).
    """

    z_max: float
    static_load: float
    max_suspension_deflection: np.ndarray
    max_tire_dynamic_load: np.ndarray
    stable: np.ndarray

    @property
    def suspension_travel_ok(self) -> np.ndarray:
        return self.stable & (self.max_suspension_deflection <= self.z_max)

    @property
    def tire_load_ok(self) -> np.ndarray:
        return self.stable & (self.max_tire_dynamic_load <= self.static_load)

    @property
    def satisfied(self) -> np.ndarray:
        return self.suspension_travel_ok & self.tire_load_ok

    def to_dict(self, particle: int | None = None) -> dict[str, object]:
        if particle is None and self.stable.size == 1:
            particle = 0
        pick = (lambda v: v.tolist()) if particle is None else (lambda v: v[particle].item())
        return {"z_max": self.z_max, "static_load": self.static_load,
                "max_suspension_deflection": pick(self.max_suspension_deflection),
                "max_tire_dynamic_load": pick(self.max_tire_dynamic_load),
                "suspension_travel_ok": pick(self.suspension_travel_ok),
                "tire_load_ok": pick(self.tire_load_ok), "satisfied": pick(self.satisfied)}


def check_constraints(result, *, z_max: float = DEFAULT_Z_MAX, settle: float = 0.0,
                      until: float | None = None) -> ConstraintCheck:
    """Check Eq. (16)-(18) on a simulation (see :class:`ConstraintCheck`).

    Parameters
    ----------
    result : SimulationResult
        Must hold the outputs ``suspension_deflection`` and ``tire_dynamic_load``.
    z_max : float
        Suspension working space, m (default :data:`DEFAULT_Z_MAX`).
    settle, until : float
        The window, s.
    """
    _check_result(result)
    z_max = check_real("z_max", z_max, positive=True)
    for name in ("suspension_deflection", "tire_dynamic_load"):
        if name not in result.outputs:
            raise ParameterError(f"output {name!r} is missing from the result, which is not allowed here")
    mask = _window(result, settle, until)
    stable = result.stable
    deflection = _mark_unstable(peak(result.outputs["suspension_deflection"][:, mask]), stable)
    load = _mark_unstable(peak(result.outputs["tire_dynamic_load"][:, mask]), stable)
    return ConstraintCheck(z_max=float(z_max), static_load=result.model.parameters.static_tire_load,
                           max_suspension_deflection=deflection, max_tire_dynamic_load=load,
                           stable=stable.copy())


# ---------------------------------------------------------------------------------------
# everything at once
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class RideReport:
    """RMS, peaks, ISO 2631-1 and constraints of one simulation batch."""

    metrics: RideMetrics
    comfort: ComfortMetrics
    constraints: ConstraintCheck

    @property
    def stable(self) -> np.ndarray:
        return self.metrics.stable

    def to_dict(self, particle: int | None = None) -> dict[str, object]:
        if particle is None and self.stable.size == 1:
            particle = 0
        stable = self.stable.tolist() if particle is None else bool(self.stable[particle])
        return {"stable": stable, **self.metrics.to_dict(particle),
                "iso2631": self.comfort.to_dict(particle),
                "constraints": self.constraints.to_dict(particle)}


def ride_report(result, *, settle: float = 0.0, until: float | None = None,
                z_max: float = DEFAULT_Z_MAX) -> RideReport:
    """All ride metrics of a simulation over the window after `settle` (see the module)."""
    return RideReport(metrics=ride_metrics(result, settle=settle, until=until),
                      comfort=iso2631(result, settle=settle, until=until),
                      constraints=check_constraints(result, z_max=z_max, settle=settle, until=until))


# ---------------------------------------------------------------------------------------
# the paper's objective, Eq. (15), and the ride constraints of Eq. (19)
# ---------------------------------------------------------------------------------------
def check_objective_weights(weights) -> tuple[float, ...]:
    """mu_1..mu_4 of Eq. (15) as floats: four values >= 0, not all zero."""
    from ._validation import check_array

    mu = check_array("weights", weights, ndim=1)
    if mu.shape != (len(RIDE_QUANTITIES),) or np.any(mu < 0) or not np.any(mu > 0):
        raise ParameterError(
            f"weights = {mu.tolist()} is not allowed: must be {len(RIDE_QUANTITIES)} values >= 0 "
            f"(not all zero), one per {', '.join(RIDE_QUANTITIES)}")
    return tuple(float(x) for x in mu)


#: Names of the node where ISO 2631-1 comfort is judged, in order of preference.
COMFORT_POINTS = ("passenger", "driver", "seat")


def comfort_output(plant) -> str:
    """The acceleration output where a plant's ride comfort is judged: that of its
    passenger, driver or seat node if it has one, else its most-weighted acceleration.

    Raises
    ------
    ParameterError
        If the plant has no acceleration output.
    """
    from .plant import Plant

    if not isinstance(plant, Plant):
        raise ParameterError(f"plant = {plant!r:.60} is not allowed: must be a Plant", parameter="plant", value=plant)
    accelerations = {o.of: o.name for o in plant.outputs if o.quantity == "acceleration"}
    for point in COMFORT_POINTS:
        if point in accelerations:
            return accelerations[point]
    weighted = sorted(((w, name) for name, w in plant.objective.weights
                       if name in accelerations.values()), reverse=True)
    if weighted:
        return weighted[0][1]
    if accelerations:
        return next(iter(accelerations.values()))
    raise ParameterError(f"model {plant.name!r} is not allowed here: it has no acceleration output for "
                         "the ISO 2631-1 comfort")


def weighted_rms_lines(h, amplitude, phase, omega) -> np.ndarray:
    """ISO 2631-1 weighted RMS ``a_w`` of the steady state to a sum of sinusoids.

    ``a_w^2 = sum_i a_i^2 |H_i|^2 |W_k(f_i)|^2 / 2`` for distinct frequencies (lines of
    one frequency added as phasors first), with ``H`` an acceleration per unit road
    displacement ((m/s^2)/m) at the lines, shape (..., n_lines); m/s^2.
    """
    from .frequency import line_statistics

    omega = np.asarray(omega, dtype=float)
    weight = wk_response(omega / (2.0 * math.pi))
    rms_values, _ = line_statistics({"a": np.asarray(h) * weight}, amplitude, phase, omega)
    return rms_values["a"]


@dataclass(frozen=True)
class RideConstraint:
    """One ride constraint of an Eq. (19)-like objective.

    ``kind = "below_passive"``: the output's RMS must be below the passive one;
    ``kind = "peak"``: the output's largest magnitude must be ``<= limit`` (m for a
    deflection, N for a load).
    """

    name: str
    output: str
    kind: str
    limit: float = math.inf

    def to_dict(self) -> dict[str, object]:
        return {"name": self.name, "output": self.output, "kind": self.kind, "limit": self.limit}


@dataclass(frozen=True)
class ObjectiveValue:
    """J, its ratios and the ride constraints of :meth:`RideObjective.evaluate`."""

    value: object
    ratios: dict
    constraints: dict

    def to_dict(self) -> dict[str, object]:
        def plain(x):
            return x.tolist() if isinstance(x, np.ndarray) else x

        return {"value": plain(self.value), "ratios": {k: plain(v) for k, v in self.ratios.items()},
                "constraints": {k: plain(v) for k, v in self.constraints.items()}}


#: An output whose passive RMS is at most this fraction of the largest passive RMS of its
#: quantity is not excited by the road (:meth:`RideObjective.excited`).
UNEXCITED = 1e-9


@dataclass(frozen=True)
class RideObjective:
    """An Eq. (15)-like fitness by output name, ``J = sum_i w_i sigma_i / sigma_i,passive``,
    with ride constraints (Eq. 19): the one objective stack of the optimiser's evaluators
    and the controller tuning.

    Attributes
    ----------
    weights : tuple of (output name, weight)
        In the order the terms are summed.
    constraints : tuple of RideConstraint
    quantities : tuple of (output name, quantity)
        What each output measures (``"acceleration"``, ``"deflection"``, ...; from the
        plant's outputs): an output whose passive RMS is roundoff beside the largest passive
        RMS of its quantity is not excited by the road and leaves J (:meth:`excited`).
    """

    weights: tuple
    constraints: tuple = ()
    quantities: tuple = ()

    def __post_init__(self) -> None:
        items = self.weights
        if isinstance(items, (str, bytes)) or not hasattr(items, "__iter__") or not all(
                isinstance(i, (tuple, list)) and len(i) == 2 for i in items):
            raise ParameterError(f"weights = {items!r:.60} is not allowed: must be (output name, weight) pairs",
                                 parameter="weights", value=items)
        try:
            weights = tuple((str(k), float(v)) for k, v in items)
        except (TypeError, ValueError):
            raise ParameterError(f"weights = {items!r:.60} is not allowed: each weight must be a number",
                                 parameter="weights", value=items) from None
        if not weights or any(v < 0 for _, v in weights) or not any(v > 0 for _, v in weights):
            raise ParameterError(f"weights = {dict(weights)!r} is not allowed: name at least one output, "
                                 "every weight >= 0 and one > 0")
        for c in self.constraints:
            check_choice("constraint kind", c.kind, ("below_passive", "peak"))
        object.__setattr__(self, "weights", weights)
        object.__setattr__(self, "constraints", tuple(self.constraints))
        object.__setattr__(self, "quantities", tuple((str(k), str(q)) for k, q in self.quantities))

    @classmethod
    def paper(cls, *, weights=OBJECTIVE_WEIGHTS, z_max: float = DEFAULT_Z_MAX,
              static_load: float = math.inf) -> "RideObjective":
        """Eq. (15) over :data:`RIDE_QUANTITIES` with the constraints of Eq. (19)
        (:data:`OBJECTIVE_CONSTRAINTS`): travel ``<= z_max`` (m), tyre load ``<= static_load`` (N)."""
        mu = check_objective_weights(weights)
        return cls(weights=tuple(zip(RIDE_QUANTITIES, mu)), constraints=(
            RideConstraint("passenger_acceleration_below_passive", "passenger_acceleration", "below_passive"),
            RideConstraint("body_acceleration_below_passive", "body_acceleration", "below_passive"),
            RideConstraint("suspension_travel", "suspension_deflection", "peak", float(z_max)),
            RideConstraint("tire_load", "tire_dynamic_load", "peak", float(static_load)),
        ))

    @classmethod
    def for_plant(cls, plant) -> "RideObjective":
        """The plant's declared objective with its constraints, by output name.

        Terms: ``plant.objective``. Constraints: every weighted acceleration's RMS below
        the passive one (``NAME_below_passive``; the paper's sigma_1, sigma_2), every
        travel limit on the output of that element's deflection (``NAME_travel``, m) and
        no wheel lift-off, each tyre's dynamic load at most its static load
        (``NAME_no_lift_off``, N, from :meth:`Plant.static_equilibrium`).
        """
        outputs = {o.name: o for o in plant.outputs}
        constraints = [RideConstraint(f"{name}_below_passive", name, "below_passive")
                       for name, w in plant.objective.weights
                       if w > 0 and outputs[name].quantity == "acceleration"]
        for limit in plant.travel_limits:
            found = [o.name for o in plant.outputs if o.quantity == "deflection" and o.of == limit.element]
            if not found:
                raise ParameterError(f"travel limit on {limit.element!r} is not allowed without an output of "
                                     f"its deflection: add one (quantity = \"deflection\", of = {limit.element!r})")
            constraints.append(RideConstraint(f"{found[0]}_travel", found[0], "peak", float(limit.limit)))
        loads = plant.static_equilibrium().contact_loads
        constraints += [RideConstraint(f"{o.name}_no_lift_off", o.name, "peak", float(loads[o.of]))
                        for o in plant.outputs if o.quantity == "dynamic_load"]
        return cls(weights=plant.objective.weights, constraints=tuple(constraints),
                   quantities=tuple((o.name, o.quantity) for o in plant.outputs))

    def excited(self, passive_rms: dict) -> "RideObjective":
        """This objective without the terms and below-passive constraints of the outputs the
        road does not excite: a passive RMS at most :data:`UNEXCITED` times the largest
        passive RMS (in `passive_rms`) of the same quantity, whose ratio to passive is rounding
        noise (a roll acceleration on one profile for both tracks). The weights left are scaled
        to keep their sum (J = 1 stays the passive suspension). Itself when every output is
        excited, when no quantity is known, or when no weighted output would be left."""
        quantity = dict(self.quantities)
        if not quantity:
            return self
        scale: dict = {}
        for name, v in passive_rms.items():
            if name in quantity:
                scale[quantity[name]] = max(scale.get(quantity[name], 0.0), abs(float(v)))
        quiet = {name for name, v in passive_rms.items()
                 if name in quantity and abs(float(v)) <= UNEXCITED * scale[quantity[name]]}
        weights = tuple((q, w) for q, w in self.weights if q not in quiet)
        if not quiet.intersection(self.outputs) or not any(w > 0 for _, w in weights):
            return self
        # the weights left keep their sum, so that J = 1 remains the passive suspension's
        total, kept = sum(w for _, w in self.weights), sum(w for _, w in weights)
        weights = tuple((q, w * total / kept) for q, w in weights)
        constraints = tuple(c for c in self.constraints if not (c.kind == "below_passive" and c.output in quiet))
        return RideObjective(weights=weights, constraints=constraints, quantities=self.quantities)

    @property
    def outputs(self) -> tuple[str, ...]:
        """Every output the objective and its constraints read."""
        names = [k for k, _ in self.weights] + [c.output for c in self.constraints]
        return tuple(dict.fromkeys(names))

    @property
    def peak_outputs(self) -> tuple[str, ...]:
        """The outputs whose peaks the constraints read."""
        return tuple(dict.fromkeys(c.output for c in self.constraints if c.kind == "peak"))

    def value(self, rms: dict, passive_rms: dict):
        """(J, ratios) over the outputs the road excites (:meth:`excited`): J is ``inf``
        wherever a sigma is not finite; float for scalars."""
        scored = self.excited(passive_rms)
        with np.errstate(invalid="ignore", divide="ignore"):
            ratios = {q: np.asarray(rms[q], dtype=float) / passive_rms[q] for q, _ in scored.weights}
            value = sum(w * ratios[q] for q, w in scored.weights)
        value = np.where(np.isfinite(value), value, np.inf)
        if value.ndim == 0:
            return float(value), {q: float(r) for q, r in ratios.items()}
        return value, ratios

    def check(self, rms: dict, passive_rms: dict, peaks: dict) -> dict:
        """Each constraint by name (of the outputs the road excites, :meth:`excited`): bool
        or bool array, False where not finite."""
        scored = self.excited(passive_rms)
        out = {}
        for c in scored.constraints:
            if c.kind == "below_passive":
                v = np.asarray(rms[c.output], dtype=float) < passive_rms[c.output]
            else:
                v = np.asarray(peaks[c.output], dtype=float) <= c.limit
            out[c.name] = bool(v) if np.ndim(v) == 0 else v
        return out

    def evaluate(self, rms: dict, passive_rms: dict, peaks: dict) -> ObjectiveValue:
        """J, ratios and constraints from the RMS values, the passive ones and the peaks
        (whatever the caller measured: a simulated window or the steady state's bound)."""
        value, ratios = self.value(rms, passive_rms)
        return ObjectiveValue(value=value, ratios=ratios, constraints=self.check(rms, passive_rms, peaks))

    def to_dict(self) -> dict[str, object]:
        return {"weights": dict(self.weights), "constraints": [c.to_dict() for c in self.constraints]}


def paper_objective(rms: dict, passive_rms: dict, *, weights=OBJECTIVE_WEIGHTS):
    """The paper's fitness, Eq. (15): ``J = sum_i mu_i sigma_i / sigma_i,passive``.

    The one definition used by the optimiser's evaluators
    (:mod:`tdsuspension.optimize.evaluation`) and the controller tuning
    (:mod:`tdsuspension.tuning`).

    Parameters
    ----------
    rms : dict of str -> float or ndarray, shape (p,)
        sigma_1..sigma_4 over :data:`RIDE_QUANTITIES` (``inf`` where not measured).
    passive_rms : dict of str -> float
        The passive suspension's values on the same road and window.
    weights : sequence of 4 float
        mu_1..mu_4 (default :data:`OBJECTIVE_WEIGHTS`).

    Returns
    -------
    (J, ratios)
        J (float or ndarray, ``inf`` wherever a sigma is not finite) and the ratios
        ``sigma_i / sigma_i,passive`` per quantity.
    """
    return RideObjective.paper(weights=weights).value(rms, passive_rms)


def objective_constraints(rms: dict, passive_rms: dict, *, max_suspension_deflection,
                          max_tire_dynamic_load, z_max: float, static_load: float) -> dict:
    """The ride constraints of Eq. (19) (:data:`OBJECTIVE_CONSTRAINTS`), by name.

    ``sigma_1 < sigma_1,passive``, ``sigma_2 < sigma_2,passive``, the largest suspension
    deflection ``<= z_max`` (Eq. 16, m) and the largest tyre dynamic load ``<=`` the static
    load (Eq. 17-18, N). The peaks are whatever the caller measured (a simulated window,
    or the steady state's bound). Values are bool or bool arrays, False where not finite.
    """
    stack = RideObjective.paper(z_max=z_max, static_load=static_load)
    return stack.check(rms, passive_rms, {"suspension_deflection": max_suspension_deflection,
                                          "tire_dynamic_load": max_tire_dynamic_load})
