"""ISO 2631-1 comfort: the W_k and the paper's Eq. (23) weightings, a_w, VDV, crest factor,
the Annex C bands, and the seat or driver point of a plant (see :mod:`tdsuspension.metrics`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validation import check_array, check_choice, check_real
from ..errors import ParameterError
from .ride import _check_result, _mark_unstable, _window, peak, rms

__all__ = ["WK_PARAMETERS", "COMFORT_BANDS", "CREST_FACTOR_LIMIT", "WK_MAX_STEP", "paper_weighting", "wk_response", "wk_sos", "wk_filter", "weighted_rms_paper", "weighted_rms_spectral", "comfort_reaction", "ComfortMetrics", "iso2631", "COMFORT_POINTS", "comfort_output", "seat_output", "weighted_rms_lines"]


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

    def summary(self, particle: int = 0) -> str:
        """One line: a_w (W_k and Eq. 23), VDV, crest factor and the Annex C bands of a particle."""
        d = self.to_dict(particle)
        if not math.isfinite(d["a_w"]):
            return f"ISO 2631-1 ({self.signal}): not evaluated (the run diverged)"
        return (f"ISO 2631-1 ({self.signal}): a_w = {d['a_w']:.4g} m/s^2 (Wk), {d['a_w_paper']:.4g} m/s^2 "
                f"(Eq. 23); VDV = {d['vdv']:.4g} m/s^1.75; crest factor {d['crest_factor']:.3g}; "
                f"{', '.join(d['comfort'])}")


def iso2631(result, *, signal: str = "passenger_acceleration", settle: float = 0.0,
            until: float | None = None) -> ComfortMetrics:
    """ISO 2631-1 comfort metrics of one acceleration output of a simulation.

    Parameters
    ----------
    result : SimulationResult
        The paper's model's run, or any plant's (a diverged or unsimulated particle gets
        ``inf``).
    signal : str
        Acceleration output to evaluate (default the passenger's, the seat surface; on a
        plant :func:`comfort_output` names its seat or driver point).
    settle, until : float
        The evaluation window, s. The W_k filter runs from t = 0.

    Returns
    -------
    ComfortMetrics
    """
    _check_result(result)
    check_choice("signal", signal, [k for k in result.outputs if k.endswith("acceleration")])
    if hasattr(result, "window"):
        mask = _window(result, settle, until)
        dt = result.dt * result.save_every
        stable = result.stable
    else:
        mask, dt = _plant_window(result, settle, until)
        stable = result.bounded if result.stable is None else result.stable & result.bounded
    a = result.outputs[signal]
    weighted = wk_filter(a, dt)[:, mask]
    a_w = rms(weighted)
    vdv = (np.sum(weighted**4, axis=-1) * dt) ** 0.25
    with np.errstate(divide="ignore", invalid="ignore"):
        crest = np.where(a_w > 0, peak(weighted) / np.where(a_w > 0, a_w, 1.0), 0.0)
    a_w = _mark_unstable(a_w, stable)
    paper = _mark_unstable(weighted_rms_paper(a[:, mask], dt), stable)
    return ComfortMetrics(signal=signal, a_w=a_w, a_w_paper=paper,
                          vdv=_mark_unstable(vdv, stable), crest_factor=_mark_unstable(crest, stable),
                          comfort=[comfort_reaction(float(v)) for v in a_w])


def _plant_window(result, settle: float, until: float | None) -> tuple[np.ndarray, float]:
    """(mask of ``settle <= t <= until``, sample step in s) of a plant run's samples."""
    time = np.asarray(result.time, dtype=float)
    dt = float(time[1] - time[0]) if time.size > 1 else float(result.dt)
    end = float(time[-1]) if until is None else float(until)
    mask = (time >= settle - 1e-9 * dt) & (time <= end + 1e-9 * dt)
    if mask.sum() < 2:
        raise ParameterError(f"settle = {settle!r} is not allowed: the window [{settle}, {end}] s holds fewer "
                             "than 2 samples", parameter="settle", value=settle)
    return mask, dt


#: Names of the node where ISO 2631-1 comfort is judged, in order of preference.
COMFORT_POINTS = ("passenger", "driver", "seat")


def comfort_output(plant) -> str:
    """The acceleration output where a plant's ride comfort is judged: that of its
    passenger, driver or seat node if it has one (:func:`seat_output`), else its
    most-weighted vertical (translational) acceleration -- a body's pitch or roll
    acceleration, rad/s^2, is never weighted by W_k.

    Raises
    ------
    ParameterError
        If the plant has no translational acceleration output.
    """
    seat = seat_output(plant)
    if seat is not None:
        return seat
    accelerations = _translational_accelerations(plant)
    weighted = sorted(((w, name) for name, w in plant.objective.weights
                       if name in accelerations.values()), reverse=True)
    if weighted:
        return weighted[0][1]
    if accelerations:
        return next(iter(accelerations.values()))
    raise ParameterError(f"model {plant.name!r} is not allowed here: it has no vertical acceleration output for "
                         "the ISO 2631-1 comfort")


def seat_output(plant) -> str | None:
    """The acceleration output of a plant's seat or driver point (its node named in
    :data:`COMFORT_POINTS`, as a model declares its nodes), or None if it has none."""
    accelerations = _translational_accelerations(plant)
    for point in COMFORT_POINTS:
        if point in accelerations:
            return accelerations[point]
    return None


def _translational_accelerations(plant) -> dict[str, str]:
    """Node (or point) -> the name of its vertical acceleration output."""
    from ..plant import Plant

    if not isinstance(plant, Plant):
        raise ParameterError(f"plant = {plant!r:.60} is not allowed: must be a Plant", parameter="plant", value=plant)
    rotations = {f"{b.name}_{axis}" for b in plant.bodies for axis in ("pitch", "roll")}
    return {o.of: o.name for o in plant.outputs if o.quantity == "acceleration" and o.of not in rotations}


def weighted_rms_lines(h, amplitude, phase, omega) -> np.ndarray:
    """ISO 2631-1 weighted RMS ``a_w`` of the steady state to a sum of sinusoids.

    ``a_w^2 = sum_i a_i^2 |H_i|^2 |W_k(f_i)|^2 / 2`` for distinct frequencies (lines of
    one frequency added as phasors first), with ``H`` an acceleration per unit road
    displacement ((m/s^2)/m) at the lines, shape (..., n_lines); m/s^2.
    """
    from ..lines import line_statistics

    omega = np.asarray(omega, dtype=float)
    weight = wk_response(omega / (2.0 * math.pi))
    rms_values, _ = line_statistics({"a": np.asarray(h) * weight}, amplitude, phase, omega)
    return rms_values["a"]
