"""Spectral moments of a stationary Gaussian response and the statistics of its peaks
(rate of upcrossings, exceedance over a duration, the expected largest peak)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validation import check_choice, check_names, check_real
from ..errors import ParameterError
from .checks import _batch_arguments, _check_spectrum_arguments
from .lyapunov import _lyapunov_applies, _relative_loop
from .rms import _panel_integrals
from .road_spectrum import RoadSpectrum

__all__ = ["SpectralMoments", "spectral_moments", "spectral_moments_batch", "line_spectral_moments",
           "upcrossing_rate", "exceedance_probability", "exceedance_level", "expected_peak", "EULER_GAMMA"]


def _moment_arrays(lambda_0, lambda_2):
    lambda_0 = np.asarray(lambda_0, dtype=float)
    lambda_2 = np.asarray(lambda_2, dtype=float)
    if np.any(lambda_0 < 0) or np.any(lambda_2 < 0) or np.any(np.isnan(lambda_0)) or np.any(np.isnan(lambda_2)):
        raise ParameterError("lambda_0 and lambda_2 are not allowed: must be variances, >= 0 (inf: unbounded)")
    return lambda_0, lambda_2


def upcrossing_rate(lambda_0, lambda_2, level):
    """Rice's mean rate of up-crossings of `level` by a zero-mean stationary Gaussian process.

    ``nu(b) = (1 / 2 pi) sqrt(lambda_2 / lambda_0) exp(-b^2 / (2 lambda_0))``, 1/s.

    Parameters
    ----------
    lambda_0, lambda_2 : float or ndarray
        Variance of the process and of its rate (units^2, units^2/s^2); ``inf`` where
        unbounded (the rate is then ``inf``: no finite crossing rate).
    level : float or ndarray
        b, in the units of the process.

    Returns
    -------
    float or ndarray, 1/s

    References
    ----------
    S. O. Rice, Mathematical analysis of random noise, Bell Syst. Tech. J. 23 (1944),
    24 (1945); L. D. Lutes, S. Sarkani, Random Vibrations (2004), ch. 7.
    """
    lambda_0, lambda_2 = _moment_arrays(lambda_0, lambda_2)
    level = np.asarray(level, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        zero_rate = np.sqrt(lambda_2 / lambda_0) / (2.0 * math.pi)
        out = zero_rate * np.exp(-level**2 / (2.0 * lambda_0))
    # an output that does not move never crosses a level above zero; an unbounded one always does
    out = np.where(lambda_0 == 0.0, 0.0, out)
    out = np.where(np.isinf(lambda_0) | (np.isinf(lambda_2) & (lambda_0 > 0)), math.inf, out)
    return out[()] if out.ndim == 0 else out


def exceedance_probability(lambda_0, lambda_2, level, duration):
    """Probability that ``|x|`` exceeds `level` at least once in `duration` (Poisson crossings).

    ``P = 1 - exp(-2 nu(b) T)``: up-crossings of ``b`` and down-crossings of ``-b`` as
    independent Poisson events (two-sided; :func:`upcrossing_rate`). Good for high levels
    (``b > 2 sigma``) and wideband responses; conservative for narrowband ones, whose
    crossings come in clumps (``docs/stationary.md``). 1 where the variance or its rate is
    unbounded.

    Parameters
    ----------
    lambda_0, lambda_2 : float or ndarray
        Variances of the process and of its rate.
    level : float or ndarray
        b >= 0.
    duration : float
        T, s (> 0).

    Returns
    -------
    float or ndarray in [0, 1]
    """
    duration = float(check_real("duration", duration, positive=True))
    nu = np.asarray(upcrossing_rate(lambda_0, lambda_2, level))
    with np.errstate(invalid="ignore"):
        out = -np.expm1(-2.0 * nu * duration)
    out = np.where(np.isinf(nu), 1.0, out)
    return out[()] if out.ndim == 0 else out


def exceedance_level(lambda_0, lambda_2, probability, duration):
    """The level that ``|x|`` exceeds in `duration` with `probability` (the inverse of
    :func:`exceedance_probability` in the level).

    ``b^2 = 2 lambda_0 ln(T sqrt(lambda_2 / lambda_0) / (pi (-ln(1 - P))))``, and 0 where
    even the zero crossings are rarer than that (``2 nu(0) T <= -ln(1 - P)``); ``inf``
    where unbounded. ``P(|x| > b within T) <= P`` if and only if ``b >= exceedance_level``.

    Parameters
    ----------
    lambda_0, lambda_2 : float or ndarray
    probability : float
        0 < P < 1.
    duration : float
        T, s (> 0).
    """
    lambda_0, lambda_2 = _moment_arrays(lambda_0, lambda_2)
    probability = float(check_real("probability", probability, positive=True, high=1.0))
    if probability >= 1.0:
        raise ParameterError(f"probability = {probability!r} is not allowed: must be 0 < P < 1")
    duration = float(check_real("duration", duration, positive=True))
    rate = -math.log1p(-probability) / (2.0 * duration)      # the crossing rate nu(b) that gives P
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        zero_rate = np.sqrt(lambda_2 / lambda_0) / (2.0 * math.pi)
        ratio = zero_rate / rate
        out = np.sqrt(2.0 * lambda_0 * np.log(np.maximum(ratio, 1.0)))
    out = np.where(lambda_0 == 0.0, 0.0, out)
    out = np.where(np.isinf(lambda_0) | (np.isinf(lambda_2) & (lambda_0 > 0)), math.inf, out)
    return out[()] if out.ndim == 0 else out


#: Euler-Mascheroni constant (Davenport's peak factor).
EULER_GAMMA = 0.5772156649015329


def expected_peak(lambda_0, lambda_2, duration):
    """Davenport's expected largest ``|x|`` in `duration`: ``sigma (sqrt(2 ln n) + gamma /
    sqrt(2 ln n))`` with ``n = 2 nu(0) T`` the expected number of zero crossings of either
    sign (gamma: Euler's constant). An asymptotic form for ``n >> 1``; NaN where ``n <= e``.

    References
    ----------
    A. G. Davenport, Note on the distribution of the largest value of a random function with
    application to gust loading, Proc. ICE 28 (1964) 187-196.
    """
    lambda_0, lambda_2 = _moment_arrays(lambda_0, lambda_2)
    duration = float(check_real("duration", duration, positive=True))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        n = duration * np.sqrt(lambda_2 / lambda_0) / math.pi
        root = np.sqrt(2.0 * np.log(n))
        out = np.sqrt(lambda_0) * (root + EULER_GAMMA / root)
    out = np.where(n > math.e, out, math.nan)
    out = np.where(lambda_0 == 0.0, 0.0, out)
    out = np.where(np.isinf(lambda_0) | (np.isinf(lambda_2) & (lambda_0 > 0)), math.inf, out)
    return out[()] if out.ndim == 0 else out


@dataclass(frozen=True, eq=False)
class SpectralMoments:
    """Spectral moments of each output for a batch of loops of one plant.

    ``lambda_0 = int S(f) df`` (the variance) and ``lambda_2 = int (2 pi f)^2 S(f) df`` (the
    variance of the rate), with ``S = |H|^2 G`` the output's one-sided PSD.

    Attributes
    ----------
    lambda_0, lambda_2 : dict of str -> ndarray, shape (k,)
        units^2 and units^2/s^2 of each output; ``inf`` where unbounded.
    gains, delays : ndarray, shape (k, n_channels)
    method : {"panels", "lyapunov", "lines"}
    nodes : int
        Frequency nodes of the last refinement (panels) or lines.
    change : float
        Largest relative change of a square root between the last two refinements (panels).
    converged : bool
    settled : ndarray of bool, shape (k,)
    spectrum : RoadSpectrum or None
        None for a line road.
    """

    lambda_0: dict
    lambda_2: dict
    gains: np.ndarray
    delays: np.ndarray
    method: str
    nodes: int = 0
    change: float = 0.0
    converged: bool = True
    settled: np.ndarray | None = None
    spectrum: RoadSpectrum | None = None

    @property
    def rms(self) -> dict:
        """sqrt(lambda_0) per output."""
        return {k: np.sqrt(v) for k, v in self.lambda_0.items()}

    def zero_crossing_rate(self, name: str) -> np.ndarray:
        """nu(0), 1/s: the mean rate of up-crossings of zero."""
        return upcrossing_rate(self.lambda_0[name], self.lambda_2[name], 0.0)

    def upcrossing_rate(self, name: str, level) -> np.ndarray:
        """nu(level), 1/s (:func:`upcrossing_rate`)."""
        return upcrossing_rate(self.lambda_0[name], self.lambda_2[name], level)

    def exceedance_probability(self, name: str, level, duration: float) -> np.ndarray:
        """P(|x| > level at least once in duration) (:func:`exceedance_probability`)."""
        return exceedance_probability(self.lambda_0[name], self.lambda_2[name], level, duration)

    def exceedance_level(self, name: str, probability: float, duration: float) -> np.ndarray:
        """The level exceeded with `probability` in `duration` (:func:`exceedance_level`)."""
        return exceedance_level(self.lambda_0[name], self.lambda_2[name], probability, duration)

    def expected_peak(self, name: str, duration: float) -> np.ndarray:
        """Davenport's expected largest |x| in `duration` (:func:`expected_peak`)."""
        return expected_peak(self.lambda_0[name], self.lambda_2[name], duration)

    def to_dict(self) -> dict[str, object]:
        def listed(v):
            return [None if not math.isfinite(x) else float(x) for x in np.asarray(v, dtype=float)]

        return {"method": self.method, "spectrum": None if self.spectrum is None else self.spectrum.to_dict(),
                "gains": self.gains.tolist(), "delays": self.delays.tolist(), "nodes": self.nodes,
                "change": self.change, "converged": self.converged,
                "settled": None if self.settled is None else self.settled.tolist(),
                "lambda_0": {k: listed(v) for k, v in self.lambda_0.items()},
                "lambda_2": {k: listed(v) for k, v in self.lambda_2.items()}}


def spectral_moments_batch(plant, road, *, gains=None, delays=None, outputs=None,
                           speed: float | None = None, rtol: float = 1e-9, stable=None) -> SpectralMoments:
    """lambda_0 and lambda_2 of a plant's outputs for a batch of channel gains and delays.

    The panel rule of :func:`stationary_rms` on a batch applied to ``|H|^2 G`` and to ``omega^2
    |H|^2 G``, refined until the square roots of both settle to `rtol`. On a band reaching
    infinity, a rate whose PSD ``omega^2 |H|^2 G`` decays no faster than ``1 / f`` (a tyre
    load under white road velocity: the spring passes the road's velocity straight through)
    has ``lambda_2 = inf``.

    Parameters
    ----------
    plant, road, gains, delays, outputs, speed, rtol, stable
        As for :func:`stationary_rms` on a batch.

    Returns
    -------
    SpectralMoments

    Raises
    ------
    StabilityError
        If a loop is unstable.
    ParameterError
        For bad arguments.
    """
    plant, spectrum = _check_spectrum_arguments(plant, road)
    rtol = float(check_real("rtol", rtol, positive=True, high=1e-2))
    names, gains, delays = _batch_arguments(plant, spectrum, gains=gains, delays=delays, outputs=outputs,
                                            speed=speed, stable=stable)
    integrals = _panel_integrals(plant, spectrum, names, gains, delays, speed=speed, rtol=rtol, rate=True)
    return SpectralMoments(lambda_0=integrals.variance, lambda_2=integrals.rate_variance, gains=gains,
                           delays=delays, method="panels", nodes=integrals.nodes, change=integrals.change,
                           converged=bool(integrals.change < rtol), settled=integrals.settled(rtol),
                           spectrum=spectrum)


def spectral_moments(plant, road, *, outputs=None, speed: float | None = None,
                     method: str = "auto", rtol: float = 1e-9) -> SpectralMoments:
    """lambda_0 and lambda_2 of a plant's outputs for its own loop (batch of one).

    Parameters
    ----------
    plant, road, outputs, speed
        As for :func:`stationary_rms`.
    method : {"auto", "lyapunov", "panels"}
        ``"lyapunov"``: the covariance ``P`` of the loop in road-relative coordinates
        (:func:`stationary_rms`) gives ``lambda_0 = c P c^T`` and, for ``y' = c A X + (c B_w
        + d) r'`` (``d`` the response to a static road offset), ``lambda_2 = c A P A^T c^T``
        (``inf`` where ``c B_w + d != 0``: white noise in the rate); ``"auto"`` takes it
        where it applies, else the panels.
    rtol : float
        Of the panels.

    Returns
    -------
    SpectralMoments
    """
    plant, spectrum = _check_spectrum_arguments(plant, road)
    check_choice("method", method, ("auto", "lyapunov", "panels"))
    names = list(plant.output_names if outputs is None else check_names("outputs", outputs, plant.output_names))
    if speed is not None:
        plant.contact_delays(speed)
    reason = _lyapunov_applies(plant, spectrum)
    if method == "lyapunov" and reason is not None:
        raise ParameterError(f"method = 'lyapunov' is not allowed: {reason}; use 'panels'")
    if method == "panels" or (method == "auto" and reason is not None):
        moments = spectral_moments_batch(plant, spectrum, outputs=names, speed=speed, rtol=rtol)
        if not moments.converged:
            raise ParameterError(f"method = 'panels' did not settle to rtol = {rtol!r} (last relative change "
                                 f"{moments.change:.3g}), which is not allowed: loosen rtol")
        return moments
    loop = _relative_loop(plant, spectrum)
    lambda_0, lambda_2 = {}, {}
    for name in names:
        i = plant.output_names.index(name)
        if loop.unbounded[i]:
            lambda_0[name] = math.inf
        else:
            lambda_0[name] = max(float(loop.rows[i] @ loop.p @ loop.rows[i]), 0.0)
        # y = rows X + offset r, so y' = rows A X + (rows b_w + offset) r'
        rate_row = loop.rows[i] @ loop.a
        noise = float(loop.rows[i] @ loop.b_w + loop.offset[i])
        scale = float(np.abs(loop.rows[i]).max() * np.abs(loop.b_w).max() + abs(loop.offset[i])) + 1e-300
        if abs(noise) > 1e-9 * scale or loop.feedthrough[i] != 0:
            lambda_2[name] = math.inf
        else:
            lambda_2[name] = max(float(rate_row @ loop.p @ rate_row), 0.0)
    gains = np.array([[c.gain for c in plant.channels]], dtype=float)
    delays = np.array([[c.delay for c in plant.channels]], dtype=float)
    return SpectralMoments(lambda_0={k: np.array([v]) for k, v in lambda_0.items()},
                           lambda_2={k: np.array([v]) for k, v in lambda_2.items()}, gains=gains, delays=delays,
                           method="lyapunov", settled=np.array([True]), spectrum=spectrum)


def line_spectral_moments(responses: dict, amplitude, omega) -> tuple[dict, dict]:
    """lambda_0 and lambda_2 of the steady state to a sum of sinusoids of distinct frequencies.

    For ``y = sum_i a_i |H_i| sin(omega_i t + ...)``: ``lambda_0 = sum_i a_i^2 |H_i|^2 / 2`` and
    ``lambda_2 = sum_i omega_i^2 a_i^2 |H_i|^2 / 2`` (the long-time mean squares of ``y`` and
    ``y'``). With many lines and independent uniform phases (a random road by harmonic
    superposition) ``y`` is asymptotically Gaussian, and these are its spectral moments.

    Parameters
    ----------
    responses : dict of str -> complex ndarray, shape (..., n_lines)
    amplitude, omega : array_like, shape (n_lines,)
        m and rad/s; the frequencies distinct.

    Returns
    -------
    (lambda_0, lambda_2) : dicts of str -> ndarray, shape (...)
    """
    amplitude = np.asarray(amplitude, dtype=float)
    omega = np.asarray(omega, dtype=float)
    if np.unique(omega).size != omega.size:
        raise ParameterError("omega is not allowed with repeated frequencies: lines of one frequency add as "
                             "phasors (use tdsuspension.frequency.line_statistics for their RMS)")
    lambda_0, lambda_2 = {}, {}
    for name, h in responses.items():
        power = (np.abs(h) * amplitude) ** 2 / 2.0
        lambda_0[name] = np.sum(power, axis=-1)
        lambda_2[name] = np.sum(power * omega**2, axis=-1)
    return lambda_0, lambda_2
