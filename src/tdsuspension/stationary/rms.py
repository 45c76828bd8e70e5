"""Stationary RMS of a plant's outputs on a road spectrum: the Lyapunov equation where it
applies, adaptive quadrature, and fixed panels shared by a batch of gains and delays."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._deprecation import moved
from .._validation import check_choice, check_names, check_real
from ..errors import ParameterError
from ..frequency import transfer_function
from .checks import _batch_arguments, _check_spectrum_arguments, _check_stable
from .lyapunov import _lyapunov, _lyapunov_applies
from .road_spectrum import RoadSpectrum

__all__ = ["StationaryResponse", "StationaryBatch", "stationary_rms", "METHODS",
           "PANEL_REFINEMENTS", "ROUNDOFF_FLOOR", "PANEL_NODES"]

#: The methods of :func:`stationary_rms`.
METHODS = ("auto", "lyapunov", "quadrature", "panels")

#: Subdivisions of each panel tried in turn by the panel quadrature (8 nodes per piece).
PANEL_REFINEMENTS = (4, 8, 16, 32, 64, 128)

#: An RMS at most this share of the loop's largest RMS is roundoff (an output zero by
#: symmetry): the refinement does not wait for its relative change to settle.
ROUNDOFF_FLOOR = 1e-14

#: Gauss-Legendre nodes per piece of a panel.
PANEL_NODES = 8



@dataclass(frozen=True)
class StationaryResponse:
    """RMS of each output (``inf`` where the variance is unbounded) and the method used."""

    rms: dict[str, float]
    method: str
    spectrum: RoadSpectrum

    def to_dict(self) -> dict[str, object]:
        return {"method": self.method, "spectrum": self.spectrum.to_dict(),
                "rms": {k: (None if math.isinf(v) else v) for k, v in self.rms.items()},
                "unbounded": [k for k, v in self.rms.items() if math.isinf(v)]}


@dataclass(frozen=True, eq=False)
class StationaryBatch:
    """Stationary RMS of each output for a batch of loops of one plant (panel quadrature).

    Attributes
    ----------
    rms : dict of str -> ndarray, shape (k,)
        RMS per loop (``inf`` where the variance is unbounded).
    gains, delays : ndarray, shape (k, n_channels)
        The loops' channel gains and delays (s).
    nodes : int
        Frequency nodes of the last refinement.
    change : float
        Largest relative change of an RMS between the last two refinements.
    converged : bool
        Whether `change` is below the requested tolerance.
    settled : ndarray of bool, shape (k,)
        Per loop: whether its own change is below the tolerance (a loop close to the
        stability boundary has a sharp resonance that may not settle).
    spectrum : RoadSpectrum
    """

    rms: dict
    gains: np.ndarray
    delays: np.ndarray
    nodes: int
    change: float
    converged: bool
    spectrum: RoadSpectrum
    settled: np.ndarray | None = None

    def to_dict(self) -> dict[str, object]:
        return {"method": "panels", "spectrum": self.spectrum.to_dict(), "gains": self.gains.tolist(),
                "delays": self.delays.tolist(), "nodes": self.nodes, "change": self.change,
                "converged": self.converged,
                "settled": None if self.settled is None else self.settled.tolist(),
                "rms": {k: [None if math.isinf(x) else float(x) for x in v] for k, v in self.rms.items()}}




def _breakpoints(plant) -> list[float]:
    from ..plant import modes

    freqs = sorted({m.frequency_hz for m in modes(plant).undamped}
                   | {m.frequency_hz for m in modes(plant, closed_loop=True).damped})
    return [f for f in freqs if f > 0]


def _quadrature(plant, spectrum: RoadSpectrum, names, *, speed, rtol: float) -> dict[str, float]:
    from scipy.integrate import quad_vec

    names = list(names)
    _check_stable(plant)

    def integrand(f):
        f = float(f)
        h = transfer_function(plant, [2 * math.pi * f], outputs=names, speed=speed)
        g = float(spectrum.psd(f))
        return np.array([abs(h[k][0]) ** 2 * g for k in names])

    lo, hi = spectrum.f_min, spectrum.f_max
    # responses to a static offset (H(0) != 0) make the white-velocity integral diverge at 0
    out = {}
    if lo == 0.0 and spectrum.waviness >= 1.0:
        h0 = transfer_function(plant, [0.0], outputs=names, speed=speed)
        probe = transfer_function(plant, [1.0], outputs=names, speed=speed)
        unbounded = {k for k in names if abs(h0[k][0]) > 1e-9 * max(abs(probe[k][0]), 1e-300)}
        out.update({k: math.inf for k in unbounded})
        names = [k for k in names if k not in unbounded]
    if not names:
        return out
    edges = [lo] + [f for f in _breakpoints(plant) if lo < f < hi] + [hi]
    total = np.zeros(len(names))
    for a, b in zip(edges[:-1], edges[1:]):
        value, _ = quad_vec(integrand, a, b, epsrel=rtol, epsabs=0.0, limit=20000)
        total += value
    out.update({k: float(math.sqrt(v)) for k, v in zip(names, total)})
    return out


def _gauss_panels(edges: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    x, w = np.polynomial.legendre.leggauss(n)
    a, b = edges[:-1, None], edges[1:, None]
    return ((a + b) / 2 + (b - a) / 2 * x).ravel(), np.broadcast_to((b - a) / 2 * w, (a.size, n)).ravel()


def _panel_nodes(edges: list[float], pieces: int) -> tuple[np.ndarray, np.ndarray]:
    """Frequency nodes (Hz) and weights of `pieces` Gauss pieces per panel; an infinite last
    edge maps ``[f_last, inf)`` onto ``u = f_last / f`` in ``(0, 1]`` (``df = f_last du / u^2``)."""
    finite = edges[:-1] if math.isinf(edges[-1]) else edges
    fine = np.unique(np.concatenate([np.linspace(a, b, pieces + 1) for a, b in zip(finite[:-1], finite[1:])])) \
        if len(finite) > 1 else np.array([])
    nodes, weights = _gauss_panels(fine, PANEL_NODES) if fine.size else (np.array([]), np.array([]))
    if math.isinf(edges[-1]):
        top = finite[-1]
        u, wu = _gauss_panels(np.linspace(0.0, 1.0, pieces + 1), PANEL_NODES)
        nodes = np.concatenate([nodes, top / u])
        weights = np.concatenate([weights, wu * top / u**2])
    return nodes, weights



def _settle_change(current: dict, previous: dict, *, skip: dict | None = None) -> np.ndarray:
    """Largest relative change per loop between two refinements of the RMS values `current`
    and `previous` (dicts of arrays, shape (k,)); the entries `skip` marks (bool arrays) and
    those at most :data:`ROUNDOFF_FLOOR` of the loop's largest RMS are left out: an output
    zero by symmetry (the roll of a symmetric car whose tracks have one profile) is roundoff,
    whose relative change never settles."""
    skip = {} if skip is None else skip
    floor = ROUNDOFF_FLOOR * np.max([np.abs(current[n]) for n in current], axis=0)
    return np.max([np.where(skip.get(n, False) | (np.abs(current[n]) <= floor), 0.0,
                            np.abs(current[n] - previous[n]) / np.maximum(np.abs(current[n]), 1e-300))
                   for n in current], axis=0)


@dataclass(frozen=True, eq=False)
class _Integrals:
    """Panel sums of ``|H|^2 G`` (and of ``omega^2 |H|^2 G``) per output and loop."""

    variance: dict
    rate_variance: dict | None
    nodes: int
    change: float
    per_loop: np.ndarray

    def settled(self, rtol: float) -> np.ndarray:
        return np.asarray(self.per_loop < rtol)


#: The decay exponent p of ``omega^2 |H|^2 G ~ f^-p`` at which the rate's variance on a band
#: reaching infinity is taken as unbounded (integrable needs p > 1; rational responses to a
#: spectrum ``f^-w`` with integer w give integer p).
RATE_TAIL_EXPONENT = 1.25


def _panel_integrals(plant, spectrum: RoadSpectrum, names, gains, delays, *, speed, rtol: float,
                     rate: bool) -> _Integrals:
    """The panel rule of :func:`stationary_rms` on a batch: the variance of each output, and with
    `rate` the variance of its rate (``lambda_2``); refined until every square root settles."""
    k = len(gains)
    unbounded: dict[str, np.ndarray] = {}
    if spectrum.f_min == 0.0 and spectrum.waviness >= 1.0:
        # a response to a static offset (H(0) != 0) makes the integral diverge at 0
        h0 = transfer_function(plant, [0.0, 1.0], outputs=names, gains=gains, delays=delays, speed=speed)
        for name in names:
            at0, probe = np.abs(h0[name][..., 0]), np.abs(h0[name][..., 1])
            if np.any(at0 > 1e-9 * np.maximum(probe, 1e-300)):
                unbounded[name] = at0 > 1e-9 * np.maximum(probe, 1e-300)
    from ..plant import modes

    natural = {m.frequency_hz for m in modes(plant).undamped} | {m.frequency_hz for m in modes(plant).damped}
    lo, hi = spectrum.f_min, spectrum.f_max
    edges = [lo] + sorted(f for f in natural if lo < f < hi) + [hi]
    if math.isinf(hi) and len(edges) == 2:
        edges = [lo, max(lo, 0.0) + 1.0, hi]
    rough_rate: dict[str, np.ndarray] = {}
    if rate and math.isinf(hi):
        # the rate's variance diverges where omega^2 |H|^2 G decays no faster than 1 / f
        top = edges[-2]
        probe = np.array([1e3 * top, 1e4 * top])
        h = transfer_function(plant, 2 * math.pi * probe, outputs=names, gains=gains, delays=delays,
                              speed=speed)
        tail = spectrum.psd(probe) * probe**2
        for name in names:
            power = np.abs(h[name]).reshape(k, -1) ** 2 * tail
            with np.errstate(divide="ignore", invalid="ignore"):
                exponent = -np.log10(power[:, 1] / power[:, 0])
            rough_rate[name] = ~(exponent > RATE_TAIL_EXPONENT) & (power[:, 0] > 0)
    previous, change, n_nodes, per_loop = None, math.inf, 0, np.full(k, math.inf)
    for pieces in PANEL_REFINEMENTS:
        nodes, weights = _panel_nodes(edges, pieces)
        n_nodes = nodes.size
        h = transfer_function(plant, 2 * math.pi * nodes, outputs=names, gains=gains, delays=delays,
                              speed=speed)
        g = spectrum.psd(nodes) * weights
        powers = {name: np.abs(h[name]).reshape(k, -1) ** 2 for name in names}
        variance = {name: powers[name] @ g for name in names}
        current = {name: np.sqrt(variance[name]) for name in names}
        if rate:
            g_rate = g * (2 * math.pi * nodes) ** 2
            rate_variance = {name: powers[name] @ g_rate for name in names}
            current.update({("rate", name): np.sqrt(np.where(rough_rate.get(name, False), 0.0, v))
                            for name, v in rate_variance.items()})
        if previous is not None:
            # an unbounded variance (H(0) != 0 under white velocity) never settles: it is inf
            per_loop = _settle_change(current, previous, skip=unbounded)
            change = float(np.max(per_loop))
            if change < rtol:
                break
        previous = current
    out = {}
    for name in names:
        value = variance[name]
        if name in unbounded:
            value = np.where(unbounded[name], math.inf, value)
        out[name] = value
    rates = None
    if rate:
        rates = {name: np.where(rough_rate.get(name, False), math.inf, rate_variance[name]) for name in names}
    return _Integrals(variance=out, rate_variance=rates, nodes=int(n_nodes), change=float(change),
                      per_loop=per_loop)


def stationary_rms_batch(plant, road, *, gains=None, delays=None, outputs=None,
                         speed: float | None = None, rtol: float = 1e-9, stable=None) -> StationaryBatch:
    """Deprecated: :func:`stationary_rms` with `gains` and `delays` (the same panel rule)."""
    moved("tdsuspension.stationary.stationary_rms_batch",
          "tdsuspension.stationary.stationary_rms(plant, road, gains=..., delays=...)")
    return _panel_batch(plant, road, gains=gains, delays=delays, outputs=outputs, speed=speed, rtol=rtol,
                        stable=stable)


def _panel_batch(plant, road, *, gains, delays, outputs, speed, rtol, stable) -> StationaryBatch:
    """Stationary RMS of a plant's outputs for a batch of channel gains and delays, by one
    fixed Gauss-Legendre rule shared by the whole batch.

    ``sigma^2 = int |H(2 pi f)|^2 G(f) df`` on panels split at the plant's natural
    frequencies (the tail above the last one mapped onto a finite interval), each panel cut
    into 4, 8, ... pieces of 8 nodes until the largest relative change of an RMS is below
    `rtol`. One transfer-function evaluation per refinement serves every loop.

    Parameters
    ----------
    plant : Plant
        Or an adapter carrying one (the paper's ``VehicleModel``).
    road : RoadSpectrum or RandomRoad
        The road's continuous spectrum, or the random road that samples it.
    gains, delays : array_like, shape (k, n_channels) or (n_channels,), optional
        Channel gains and delays (s) of each loop (default the plant's own).
    outputs : sequence of str, optional
        Output names (default all).
    speed : float, optional
        m/s, for wheelbase delays (default :data:`tdsuspension.frequency.DEFAULT_SPEED`).
    rtol : float
        Relative change between refinements at which the refinement stops.
    stable : array_like of bool, shape (k,), optional
        Stability verdicts the caller already holds for these loops (default: each loop is
        checked here).

    Returns
    -------
    StationaryBatch

    Raises
    ------
    StabilityError
        If a loop is unstable (a transfer function is no steady state then).
    ParameterError
        For bad arguments.
    """
    plant, spectrum = _check_spectrum_arguments(plant, road)
    rtol = float(check_real("rtol", rtol, positive=True, high=1e-2))
    names, gains, delays = _batch_arguments(plant, spectrum, gains=gains, delays=delays, outputs=outputs,
                                            speed=speed, stable=stable)
    integrals = _panel_integrals(plant, spectrum, names, gains, delays, speed=speed, rtol=rtol, rate=False)
    return StationaryBatch(rms={n: np.sqrt(integrals.variance[n]) for n in names}, gains=gains, delays=delays,
                           nodes=integrals.nodes, change=integrals.change, converged=bool(integrals.change < rtol),
                           spectrum=spectrum, settled=integrals.settled(rtol))


def stationary_rms(plant, road, *, outputs=None, speed: float | None = None, method: str = "auto",
                   rtol: float | None = None, gains=None, delays=None, stable=None):
    """Stationary RMS of a plant's outputs on a road spectrum (every track the same profile),
    for the plant's own loop or for a batch of channel gains and delays.

    Parameters
    ----------
    plant : Plant
        Or an adapter carrying one (the paper's ``VehicleModel``), with its channels' gains
        and delays (the loop must be stable).
    road : RoadSpectrum or RandomRoad
        The road's continuous spectrum, or the random road that samples it.
    outputs : sequence of str, optional
        Output names (default all).
    speed : float, optional
        m/s, for the wheelbase delays of multi-axle models (default the road's own speed,
        as the simulator takes it, else :data:`tdsuspension.frequency.DEFAULT_SPEED`).
    method : {"auto", "lyapunov", "quadrature", "panels"}
        ``"auto"`` takes the Lyapunov equation where it applies, else the adaptive
        quadrature; ``"panels"`` is the batch's panel rule on this one loop. A batch takes
        the panels.
    rtol : float, optional
        Relative tolerance of the quadrature (of the panels: the relative change between
        refinements); default 1e-10 for one loop, 1e-9 for a batch.
    gains, delays : array_like, shape (k, n_channels) or (n_channels,), optional
        A batch of loops: every loop's channel gains and delays (s). ``sigma^2 = int
        |H(2 pi f)|^2 G(f) df`` on panels split at the plant's natural frequencies (the tail
        above the last one mapped onto a finite interval), each panel cut into 4, 8, ...
        pieces of 8 nodes until the largest relative change of an RMS is below `rtol`; one
        transfer-function evaluation per refinement serves every loop.
    stable : array_like of bool, shape (k,), optional
        Stability verdicts the caller already holds for the batch's loops (default: each
        loop is checked here).

    Returns
    -------
    StationaryResponse or StationaryBatch
        :class:`StationaryBatch` (RMS per loop, the refinement's convergence) for a batch.

    Raises
    ------
    ParameterError
        For a method that does not apply, or bad arguments.
    StabilityError
        If the delay-free loop is unstable (the Lyapunov method).
    """
    check_choice("method", method, METHODS)
    if speed is None:
        # a road that drives at a speed sets the wheelbase delays, as in the simulator
        speed = getattr(road, "speed", None)
    if gains is not None or delays is not None or stable is not None:
        if method not in ("auto", "panels"):
            raise ParameterError(f"method = {method!r} is not allowed with gains and delays: a batch takes "
                                 "the panels ('auto' or 'panels')", parameter="method", value=method)
        return _panel_batch(plant, road, gains=gains, delays=delays, outputs=outputs, speed=speed,
                            rtol=1e-9 if rtol is None else rtol, stable=stable)
    plant, spectrum = _check_spectrum_arguments(plant, road)
    rtol = float(check_real("rtol", 1e-10 if rtol is None else rtol, positive=True, high=1e-2))
    names = plant.output_names if outputs is None else check_names("outputs", outputs, plant.output_names)
    if speed is not None:
        # checked even where one contact position makes it irrelevant, so a bad value never passes silently
        plant.contact_delays(speed)
    reason = _lyapunov_applies(plant, spectrum)
    if method == "lyapunov" and reason is not None:
        raise ParameterError(f"method = 'lyapunov' is not allowed: {reason}; use 'quadrature'")
    if method == "auto":
        method = "lyapunov" if reason is None else "quadrature"
    if method == "lyapunov":
        rms = _lyapunov(plant, spectrum, names)
    elif method == "panels":
        batch = _panel_batch(plant, spectrum, gains=None, delays=None, outputs=names, speed=speed, rtol=rtol,
                             stable=None)
        if not batch.converged:
            raise ParameterError(f"method = 'panels' is not allowed here: it did not settle to rtol = {rtol!r} "
                                 f"(last relative change {batch.change:.3g}); use 'quadrature'")
        rms = {k: float(v[0]) for k, v in batch.rms.items()}
    else:
        rms = _quadrature(plant, spectrum, names, speed=speed, rtol=rtol)
    return StationaryResponse(rms={k: rms[k] for k in names}, method=method, spectrum=spectrum)
