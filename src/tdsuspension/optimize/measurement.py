"""How an evaluator measures a swarm of closed loops: the strategies of the one evaluator.

:class:`SpectralMeasurement` takes the exact steady state of a sum-of-sinusoids road (every
channel's gain and delay in :func:`~tdsuspension.frequency.transfer_function`; on a
random road the RMS from its continuous spectrum or its lines, :data:`SPECTRA`; peaks by a
rule, :data:`PEAK_RULES`; or the steady state on a finite window's samples);
:class:`TimeMeasurement` batched simulations (:func:`~tdsuspension.simulation.simulate`)
over ``settle <= t <= duration``. Both take gains and delays of shape (p, n_channels) and
return RMS values and peaks by output name and the ISO 2631-1 ``a_w``.

The windows, the two spectra and the spectral bounds: ``docs/objective.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .._validation import check_array, check_choice, check_real
from ..errors import ParameterError
from ..frequency import line_statistics, line_steady_state, transfer_function
from ..metrics import peak, rms, weighted_rms_lines
from ..road import Road
from ..stationary import exceedance_level, exceedance_probability, line_spectral_moments

__all__ = ["SPECTRA", "DEFAULT_SPECTRUM", "BAND_RTOL", "check_spectrum", "has_band_spectrum", "band_rms",
           "BandQuadrature", "describe_window", "LineBound", "ExceedanceBound", "MIN_GAUSSIAN_LINES", "PEAK_RULES",
           "SpectralMeasurement", "TimeMeasurement", "MEASUREMENTS", "check_time_window", "window_statistics",
           "sampled_statistics"]

#: The road spectra of a spectral evaluator on a random road (``docs/objective.md``):
#: ``"continuous"`` integrates the road's PSD (the exact stationary response to the road as
#: specified, ISO 8608 or the paper's); ``"lines"`` sums the realisation's sinusoids (the
#: exact steady state of the very road the time-domain evaluator simulates, a midpoint rule
#: of the same integral). On a road of a few lines (harmonic, multisine) the two coincide.
SPECTRA = ("continuous", "lines")
#: The spectrum of every spectral evaluator, command and study file unless told otherwise.
DEFAULT_SPECTRUM = "continuous"
#: Relative change at which the band quadrature of the continuous spectrum stops refining
#: (the design studies' :data:`tdsuspension.studies.evaluators.BAND_RTOL`).
BAND_RTOL = 1e-9


def check_spectrum(spectrum, *, option: str = "spectrum") -> str:
    """`spectrum` if it is one of :data:`SPECTRA`, else a ParameterError naming `option`."""
    return check_choice(option, spectrum, SPECTRA)


def has_band_spectrum(road) -> bool:
    """Whether `road` has a continuous spectrum of its own (a random road); a harmonic or
    multisine road is its lines, and both spectra give them."""
    from ..road import RandomRoad

    return isinstance(road, RandomRoad)


def band_rms(plant, road, gains, delays, *, outputs, speed: float | None = None) -> dict[str, np.ndarray]:
    """Stationary RMS of `outputs` on the continuous PSD of a random `road` for a batch of
    stable loops (gains and delays of shape (p, n_channels)): the band quadrature of
    :func:`tdsuspension.stationary.stationary_rms` to :data:`BAND_RTOL`; ``inf`` for a
    loop whose quadrature did not settle (a sharp resonance near the stability boundary)."""
    from ..stationary import RoadSpectrum, stationary_rms

    gains = np.asarray(gains, dtype=float)
    batch = stationary_rms(plant, RoadSpectrum.of_road(road), gains=gains, delays=np.asarray(delays, float),
                           outputs=list(outputs), speed=speed, rtol=BAND_RTOL,
                           stable=np.ones(len(gains), dtype=bool))
    return {k: np.where(batch.settled, v, np.inf) for k, v in batch.rms.items()}


class BandQuadrature:
    """:func:`band_rms` for a swarm on one delayed channel, fast: the nodes of each panel
    refinement of :func:`tdsuspension.stationary.stationary_rms` (the same panels, nodes,
    weights and stopping rule) with the channel's gain- and delay-free parts
    (:func:`tdsuspension.frequency.channel_responses`) computed once per refinement, so a
    swarm costs a few operations per particle and node.

    Parameters
    ----------
    plant : Plant
    road : RandomRoad
    channel : str, optional
        The delayed channel (default the plant's only one); the others stay open.
    outputs : sequence of str
    speed : float, optional
        m/s, for the wheelbase delays.
    """

    def __init__(self, plant, road, *, channel: str | None = None, outputs, speed: float | None = None) -> None:
        from ..plant import modes
        from ..stationary import RoadSpectrum

        self.plant, self.channel, self.outputs, self.speed = plant, channel, list(outputs), speed
        self.spectrum = RoadSpectrum.of_road(road)
        lo, hi = self.spectrum.f_min, self.spectrum.f_max
        natural = {m.frequency_hz for m in modes(plant).undamped} | {m.frequency_hz for m in modes(plant).damped}
        self.edges = [lo] + sorted(f for f in natural if lo < f < hi) + [hi]
        self._levels: dict[int, tuple] = {}

    def _level(self, pieces: int):
        if pieces not in self._levels:
            from ..frequency import channel_responses
            from ..stationary import _panel_nodes

            nodes, weights = _panel_nodes(self.edges, pieces)
            parts = channel_responses(self.plant, 2 * math.pi * nodes, channel=self.channel, outputs=self.outputs,
                                      speed=self.speed)
            self._levels[pieces] = (self.spectrum.psd(nodes) * weights, parts)
        return self._levels[pieces]

    def rms(self, g, tau) -> dict[str, np.ndarray]:
        """RMS of each output for the stable loops ``(g[i], tau[i])``, shape (p,); ``inf`` where
        the refinement did not settle to :data:`BAND_RTOL`."""
        from ..stationary import PANEL_REFINEMENTS, _settle_change

        g, tau = np.atleast_1d(g).astype(float), np.atleast_1d(tau).astype(float)
        previous, per_loop = None, np.full(g.size, np.inf)
        for pieces in PANEL_REFINEMENTS:
            weights, parts = self._level(pieces)
            h = parts.closed_loop(g, tau)
            current = {k: np.sqrt((np.abs(h[k]) ** 2) @ weights) for k in self.outputs}
            if previous is not None:
                per_loop = _settle_change(current, previous)
                if float(np.max(per_loop)) < BAND_RTOL:
                    break
            previous = current
        settled = per_loop < BAND_RTOL
        return {k: np.where(settled, v, np.inf) for k, v in current.items()}


def describe_window(window: dict, *, spectrum: str | None = None) -> str:
    """What the RMS values and peaks of an evaluation are, for its ``window`` record and,
    for a spectral evaluation, its road `spectrum` (:data:`SPECTRA`).

    The two evaluators answer different questions on a road of several lines (see
    ``docs/objective.md``): ``"time"`` a finite window of a simulation from rest (the
    lines do not average out over it, and the part of the start-up transient still alive
    after ``settle`` is in it), ``"stationary"`` the long-time limit of the exact steady
    state (on the road's continuous spectrum or on its lines), ``"sampled"`` the exact
    steady state to the lines on a finite window's samples.
    """
    kind = window.get("kind")
    if kind == "time":
        return (f"RMS and peaks of the simulated response from rest over {window['settle']:g} <= t <= "
                f"{window['until']:g} s (a finite window: the road's sinusoids do not average out over it, "
                f"and the start-up transient still alive after {window['settle']:g} s is included)")
    if kind == "stationary":
        if spectrum == "continuous":
            rms = ("long-time RMS of the exact stationary response to the road's continuous spectrum, sigma^2 = "
                   "int |H(2 pi f)|^2 G(f) df (the road's PSD; a harmonic or multisine road is its lines; no "
                   "transient; the limit of an ever longer time window and of ever more lines); ")
        else:
            rms = ("long-time RMS of the exact steady state to the road's lines, sigma^2 = sum_i a_i^2 |H(w_i)|^2 / 2 "
                   "(no transient; the limit of an ever longer time window); ")
        peaks = window.get("peaks")
        if peaks is not None and peaks.get("rule") == "exceedance":
            return rms + (f"peaks: the level |y| exceeds with probability {peaks['probability']:g} in "
                          f"{peaks['duration']:g} s (Gaussian response, Rice's crossing rate, Poisson crossings)")
        return rms + ("peaks: the bound sum_i a_i |H(w_i)| over the realisation's lines (exact for one sinusoid, "
                      "above the largest value of a finite window for several)")
    if kind == "sampled":
        return (f"RMS and peaks of the exact steady state to the road's lines (no transient) at the samples k dt, "
                f"dt = {window['dt']:g} s, in {window['settle']:g} <= t <= {window['until']:g} s (the time "
                "window's samples)")
    raise ParameterError(f"window = {window!r} is not allowed: its kind must be time, stationary or sampled")



# ---------------------------------------------------------------------------------------
# peak rules of the spectral measurement
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class LineBound:
    """The deterministic peak of a steady state to a sum of sinusoids: ``sum_i a_i |H(w_i)|``
    (exact for one line, attained for rationally independent frequencies; far above what a
    finite window of a random road of many lines reaches)."""

    name = "line-bound"

    def check(self, road) -> None:
        """Any sum of sinusoids."""

    def levels(self, h: dict, lines) -> dict:
        return line_statistics(h, lines.amplitude, lines.phase, lines.omega)[1]

    def to_dict(self) -> dict[str, object]:
        return {"rule": self.name}


#: Fewest lines of a random road taken as Gaussian: a sum of N random-phase sinusoids of
#: equal amplitude has the excess kurtosis -1.5 / N.
MIN_GAUSSIAN_LINES = 20


@dataclass(frozen=True)
class ExceedanceBound:
    """A peak constraint with a stated probability of violation on a random road.

    The steady state to many lines with independent random phases is (asymptotically) a
    stationary Gaussian process; its level exceeded by ``|x|`` with `probability` in
    `duration` (Rice's crossing rate, Poisson crossings:
    :func:`tdsuspension.stationary.exceedance_level`) is the peak a limit is compared with,
    so ``peak <= limit`` if and only if ``P(|x| > limit within duration) <= probability``.

    Parameters
    ----------
    probability : float
        0 < P < 1.
    duration : float
        The exposure window T, s.
    """

    probability: float
    duration: float

    name = "exceedance"

    def __post_init__(self) -> None:
        p = self.probability
        if isinstance(p, bool) or not isinstance(p, (int, float)) or not 0 < p < 1:
            raise ParameterError(f"probability = {p!r} is not allowed: must be a probability, 0 < P < 1",
                                 parameter="probability", value=p)
        object.__setattr__(self, "probability", float(p))
        object.__setattr__(self, "duration", float(check_real("duration", self.duration, positive=True)))

    def check(self, road) -> None:
        """A random road of at least :data:`MIN_GAUSSIAN_LINES` lines."""
        if getattr(road, "kind", None) != "random" or road.sinusoids().omega.size < MIN_GAUSSIAN_LINES:
            raise ParameterError(f"peak rule {self.name!r} is not allowed on road {getattr(road, 'kind', road)!r}: "
                                 f"only a random road of at least {MIN_GAUSSIAN_LINES} lines is Gaussian; a "
                                 "harmonic road or a few lines keep the line bound")

    def moments(self, h: dict, lines) -> tuple[dict, dict]:
        return line_spectral_moments(h, lines.amplitude, lines.omega)

    def levels(self, h: dict, lines) -> dict:
        lambda_0, lambda_2 = self.moments(h, lines)
        return {k: exceedance_level(lambda_0[k], lambda_2[k], self.probability, self.duration) for k in h}

    def probabilities(self, h: dict, lines, limits: dict) -> dict:
        """``P(|x| > limit within duration)`` per output of `limits` (name -> level)."""
        lambda_0, lambda_2 = self.moments({k: h[k] for k in limits}, lines)
        return {k: exceedance_probability(lambda_0[k], lambda_2[k], b, self.duration) for k, b in limits.items()}

    def to_dict(self) -> dict[str, object]:
        return {"rule": self.name, "probability": self.probability, "duration": self.duration}


#: The peak rules of :class:`SpectralMeasurement`, by name.
PEAK_RULES = {"line-bound": LineBound, "exceedance": ExceedanceBound}


# ---------------------------------------------------------------------------------------
# measurement strategies
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False, kw_only=True)
class SpectralMeasurement:
    """The exact steady state of a sum-of-sinusoids road, every channel's gain and delay
    in the closed loop (:func:`~tdsuspension.frequency.transfer_function`); peaks by
    the `peak` rule: the bound ``sum_i a_i |H(w_i)|`` (:class:`LineBound`, exact for one
    line), or on a random road the level exceeded with a stated probability in a window
    (:class:`ExceedanceBound`).

    Parameters
    ----------
    road : Road
        A sum of sinusoids.
    speed : float, optional
        m/s, for the wheelbase delays.
    peak : LineBound or ExceedanceBound
    spectrum : {"continuous", "lines"}
        On a random road, the RMS from its continuous spectrum (the PSD integrated) or from
        the realisation's lines (:data:`~SPECTRA`, default
        ``DEFAULT_SPECTRUM``; a `window` takes ``"lines"``); the peak rules and ``a_w`` read
        the lines either way.
    window : (settle, until, dt), optional
        The steady state to the road's lines at the times ``k dt`` in ``[settle, until]`` (a
        time window's samples: RMS and peaks of those samples) instead of the stationary RMS
        and the peak rule.
    """

    road: Road
    speed: float | None = None
    peak: object = field(default_factory=LineBound)
    spectrum: str = DEFAULT_SPECTRUM
    window_samples: tuple[float, float, float] | None = None

    name = "spectral"
    #: Particles per batched transfer function (bounds the memory).
    chunk = 64

    def __post_init__(self) -> None:
        if not isinstance(self.road, Road):
            raise ParameterError(f"road = {self.road!r} is not allowed: must be a Road")
        if not self.road.has_spectrum:
            raise ParameterError(f"road = {getattr(self.road, 'kind', self.road)!r} is not allowed for the spectral "
                                 "evaluator: only sums of sinusoids (harmonic, multisine, random); use the time-domain "
                                 "evaluator")
        if not isinstance(self.peak, tuple(PEAK_RULES.values())):
            raise ParameterError(f"peak = {self.peak!r} is not allowed: must be a LineBound or an ExceedanceBound")
        self.peak.check(self.road)
        check_spectrum(self.spectrum)
        if self.window_samples is not None:
            if self.spectrum == "continuous":
                raise ParameterError(f"window = {self.window_samples!r} is not allowed with spectrum = 'continuous': "
                                     "the sampled window is the steady state to the road's lines (spectrum = "
                                     "'lines')", parameter="window", value=self.window_samples)
            w = check_array("window", self.window_samples, ndim=1)
            if w.shape != (3,):
                raise ParameterError(f"window = {w.tolist()} is not allowed: must be (settle, until, dt) in s")
            settle = check_real("window settle", float(w[0]), nonnegative=True)
            dt = check_real("window dt", float(w[2]), positive=True)
            until = check_real("window until", float(w[1]), low=settle + dt)
            object.__setattr__(self, "window_samples", (settle, until, dt))
        object.__setattr__(self, "_quadratures", {})
        object.__setattr__(self, "_parts", {})

    def _band_rms(self, plant, gains, delays, outputs) -> dict:
        """The continuous spectrum's RMS: where at most one channel has a gain in the batch,
        that channel's :class:`BandQuadrature` (kept per plant,
        channel and outputs), else :func:`band_rms`."""
        active = np.flatnonzero(np.any(gains != 0, axis=0))
        if active.size > 1:
            return band_rms(plant, self.road, gains, delays, outputs=outputs, speed=self.speed)
        j = int(active[0]) if active.size else 0
        key = (id(plant), j, tuple(outputs))
        if key not in self._quadratures:
            self._quadratures[key] = (plant, BandQuadrature(plant, self.road, channel=plant.channel_names[j],
                                                            outputs=outputs, speed=self.speed))
        return self._quadratures[key][1].rms(gains[:, j], delays[:, j])

    @property
    def window(self) -> dict:
        if self.window_samples is not None:
            settle, until, dt = self.window_samples
            return {"kind": "sampled", "settle": settle, "until": until, "dt": dt}
        if isinstance(self.peak, LineBound):
            return {"kind": "stationary"}
        return {"kind": "stationary", "peaks": self.peak.to_dict()}

    @cached_property
    def lines(self):
        return self.road.sinusoids()

    def exceedance(self, plant, gains, delays, *, limits: dict) -> dict | None:
        """``P(|x| > limit within the window)`` per output of `limits` for gains and delays of
        shape (p, n_channels), stable loops; None under the line bound (no probability)."""
        if not isinstance(self.peak, ExceedanceBound):
            return None
        lines = self.lines
        h = transfer_function(plant, lines.omega, outputs=list(limits), gains=gains, delays=delays,
                              speed=self.speed)
        return self.peak.probabilities(h, lines, limits)

    def responses(self, plant, gains, delays, *, outputs) -> dict:
        """Closed-loop transfer functions at the road's lines, shape (p, n_lines) per output,
        for gains and delays of shape (p, n_channels): where at most one channel has a gain
        in the batch, that channel's gain- and delay-free parts
        (:func:`~tdsuspension.frequency.channel_responses`, kept per plant, channel and
        outputs) closed by each ``(g, tau)``; else every channel in
        :func:`~tdsuspension.frequency.transfer_function`."""
        from ..frequency import channel_responses

        active = np.flatnonzero(np.any(gains != 0, axis=0))
        if active.size > 1:
            return transfer_function(plant, self.lines.omega, outputs=outputs, gains=gains, delays=delays,
                                     speed=self.speed)
        j = int(active[0]) if active.size else 0
        key = (id(plant), j, tuple(outputs))
        if key not in self._parts:
            self._parts[key] = (plant, channel_responses(plant, self.lines.omega, channel=plant.channel_names[j],
                                                         outputs=list(outputs), speed=self.speed))
        return self._parts[key][1].closed_loop(gains[:, j], delays[:, j])

    def measure(self, plant, gains, delays, *, outputs, comfort):
        """(rms, peaks, a_w) for gains and delays of shape (p, n_channels)."""
        lines = self.lines
        p = gains.shape[0]
        rms_values = {k: np.empty(p) for k in outputs}
        peaks = {k: np.empty(p) for k in outputs}
        a_w = np.empty(p)
        for start in range(0, p, self.chunk):
            part = slice(start, start + self.chunk)
            h = self.responses(plant, gains[part], delays[part], outputs=outputs)
            if self.window_samples is not None:
                r, b = sampled_statistics(h, lines, self.window_samples)
            else:
                if self.spectrum == "continuous" and has_band_spectrum(self.road):
                    r = self._band_rms(plant, gains[part], delays[part], outputs)
                else:
                    r, _ = line_statistics(h, lines.amplitude, lines.phase, lines.omega)
                b = self.peak.levels(h, lines)
            for k in outputs:
                rms_values[k][part], peaks[k][part] = r[k], b[k]
            a_w[part] = weighted_rms_lines(h[comfort], lines.amplitude, lines.phase, lines.omega)
        return rms_values, peaks, a_w


@dataclass(frozen=True, eq=False, kw_only=True)
class TimeMeasurement:
    """Batched simulations of every channel (:func:`~tdsuspension.simulation.simulate`),
    RMS and peaks over ``settle <= t <= duration``.

    Parameters
    ----------
    road : Road
    duration, settle, dt : float
        s (``0 <= settle < duration``).
    speed : float, optional
    hold : {"linear", "cubic"}
    force_limit : float
        Actuator saturation of every channel, N (default none).
    divergence_limit : float, optional
        The simulator's safety net (default relative to the road; a stable loop never
        reaches it).
    """

    road: Road
    duration: float
    settle: float
    dt: float = 1e-3
    speed: float | None = None
    hold: str = "linear"
    force_limit: float = math.inf
    divergence_limit: float | None = None

    name = "time"
    chunk = 256

    def __post_init__(self) -> None:
        from ..controllers import _check_limit

        if not isinstance(self.road, Road):
            raise ParameterError(f"road = {self.road!r} is not allowed: must be a Road")
        object.__setattr__(self, "force_limit", _check_limit(self.force_limit))
        check_time_window(self)
        if self.divergence_limit is not None:
            object.__setattr__(self, "divergence_limit",
                               float(check_real("divergence_limit", self.divergence_limit, positive=True)))

    @property
    def n_steps(self) -> int:
        """Steps of one simulation."""
        return int(round(self.duration / self.dt))

    @property
    def window(self) -> dict:
        return {"kind": "time", "settle": self.settle, "until": self.duration, "dt": self.dt}

    def measure(self, plant, gains, delays, *, outputs, comfort):
        return window_statistics(plant, self.road, gains=gains, delays=delays, outputs=outputs,
                                 comfort_output=comfort, duration=self.duration, settle=self.settle, dt=self.dt,
                                 speed=self.speed, hold=self.hold, chunk=self.chunk,
                                 force_limits=(None if self.force_limit == math.inf else
                                               {c.name: self.force_limit for c in plant.channels}),
                                 divergence_limit=self.divergence_limit)


#: Measurement strategies by evaluator name.
MEASUREMENTS = {"spectral": SpectralMeasurement, "time": TimeMeasurement}


def check_time_window(evaluator) -> None:
    """Check `evaluator`'s ``duration``, ``settle`` (``0 <= settle < duration``) and ``dt``
    and set them as floats (on a frozen dataclass)."""
    duration = check_real("duration", evaluator.duration, positive=True)
    settle = check_real("settle", evaluator.settle, nonnegative=True)
    if settle >= duration:
        raise ParameterError(f"settle = {settle!r} is not allowed: must be < duration = {duration!r}")
    object.__setattr__(evaluator, "duration", float(duration))
    object.__setattr__(evaluator, "settle", float(settle))
    object.__setattr__(evaluator, "dt", float(check_real("dt", evaluator.dt, positive=True)))


def window_statistics(plant, road, *, gains, delays, outputs, comfort_output, duration, settle, dt,
                      speed=None, hold="linear", chunk=256, force_limits=None,
                      divergence_limit=None) -> tuple[dict, dict, np.ndarray]:
    """RMS, peaks and ISO 2631-1 ``a_w`` over ``settle <= t <= duration`` of batched simulations.

    Parameters
    ----------
    plant : Plant
    road : Road
    gains, delays : ndarray, shape (p, n_channels)
        Every channel's gain and delay (s) per particle.
    outputs : list of str
    comfort_output : str
        The acceleration output weighted by W_k.
    duration, settle, dt : float
        s.

    Returns
    -------
    rms, peaks : dict of str -> ndarray, shape (p,)
        ``inf`` for an unbounded run.
    a_w : ndarray, shape (p,)
        m/s^2.
    """
    from ..metrics import wk_filter
    from ..simulation import simulate

    p = gains.shape[0]
    rms_values = {name: np.empty(p) for name in outputs}
    peaks = {name: np.empty(p) for name in outputs}
    a_w = np.empty(p)
    for start in range(0, p, chunk):
        part = slice(start, start + chunk)
        result = simulate(plant, road, duration=duration, dt=dt, gains=gains[part], delays=delays[part],
                          speed=speed, hold=hold, outputs=outputs, keep_states=False,
                          force_limits=force_limits, divergence_limit=divergence_limit)
        window = result.time >= settle - 1e-9 * dt
        bounded = result.bounded
        for name in outputs:
            x = result.outputs[name][:, window]
            rms_values[name][part] = np.where(bounded, rms(x), np.inf)
            peaks[name][part] = np.where(bounded, peak(x), np.inf)
        # W_k from t = 0: its own transient has died out by the settle time
        weighted = wk_filter(result.outputs[comfort_output], dt)[:, window]
        a_w[part] = np.where(bounded, rms(weighted), np.inf)
    return rms_values, peaks, a_w


def sampled_statistics(h: dict, lines, window) -> tuple[dict, dict]:
    """RMS values and peaks of the steady state to `lines` (transfer functions `h`, shape
    (p, n_lines) each) at the samples ``k dt`` in ``[settle, until]`` of `window`."""
    settle, until, dt = window
    k0 = math.ceil(settle / dt - 1e-9)
    k1 = math.floor(until / dt + 1e-9)
    t = np.arange(k0, k1 + 1) * dt
    sums = {k: np.zeros(v.shape[:-1]) for k, v in h.items()}
    peaks = {k: np.zeros(v.shape[:-1]) for k, v in h.items()}
    chunk = max(1, 1_000_000 // max(len(lines), 1))
    for start in range(0, t.size, chunk):
        part = line_steady_state(h, lines.amplitude, lines.phase, lines.omega, t[start:start + chunk])
        for k, y in part.items():
            sums[k] += np.sum(y * y, axis=-1)
            peaks[k] = np.maximum(peaks[k], np.max(np.abs(y), axis=-1))
    return {k: np.sqrt(s / t.size) for k, s in sums.items()}, peaks
