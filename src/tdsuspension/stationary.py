"""Stationary RMS of a plant's outputs on a road with a continuous spectrum.

The road's one-sided displacement PSD is ``G(f) = level f^-w`` (m^2/Hz) on a band
(:class:`RoadSpectrum`; ISO 8608 gives ``w = 2``, white road velocity). An output with
transfer function ``H`` (per unit road displacement) has the variance
``int |H(2 pi f)|^2 G(f) df``. Two methods (``docs/stationary.md``):

- ``"lyapunov"`` (white road velocity on the whole axis, delay-free loop, every contact at
  one position, no channel measuring an absolute displacement): the loop in coordinates relative to the road, driven by the white road
  velocity, solves ``A P + P A^T + q B_w B_w^T = 0`` exactly;
- ``"quadrature"`` (any loop, with delays and wheelbase delays): adaptive Gauss-Kronrod
  quadrature of ``|H|^2 G`` with breakpoints at the natural frequencies;
- ``"panels"`` (any loop, and batches of gains and delays through
  :func:`stationary_rms_batch`): fixed Gauss-Legendre panels split at the natural
  frequencies (the tail above the last one mapped onto a finite interval), refined until
  the result settles.

An output whose response to a static road offset is not zero (an absolute displacement)
has an unbounded variance under white road velocity: it is reported as ``inf``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._validation import check_choice, check_names, check_real
from .errors import ParameterError, StabilityError
from .frequency import plant_transfer_function

__all__ = ["RoadSpectrum", "StationaryResponse", "StationaryBatch", "stationary_rms", "stationary_rms_batch",
           "METHODS"]

#: The methods of :func:`stationary_rms`.
METHODS = ("auto", "lyapunov", "quadrature", "panels")

#: Subdivisions of each panel tried in turn by the panel quadrature (8 nodes per piece).
PANEL_REFINEMENTS = (4, 8, 16, 32, 64, 128)

#: Gauss-Legendre nodes per piece of a panel.
PANEL_NODES = 8


@dataclass(frozen=True, kw_only=True)
class RoadSpectrum:
    """One-sided road displacement PSD ``G(f) = level f^-waviness`` on ``[f_min, f_max]`` Hz.

    Parameters
    ----------
    level : float
        m^2/Hz at 1 Hz (for ``waviness = 2``: ``G_v = 4 pi^2 level`` is the one-sided PSD
        of the road velocity, (m/s)^2/Hz).
    waviness : float
        The exponent w (ISO 8608: 2).
    f_min, f_max : float
        Band, Hz (default the whole axis: 0 to infinity).
    """

    level: float
    waviness: float = 2.0
    f_min: float = 0.0
    f_max: float = math.inf

    def __post_init__(self) -> None:
        object.__setattr__(self, "level", float(check_real("level", self.level, positive=True)))
        object.__setattr__(self, "waviness", float(check_real("waviness", self.waviness, low=0.0, high=4.0)))
        object.__setattr__(self, "f_min", float(check_real("f_min", self.f_min, nonnegative=True)))
        f_max = self.f_max
        if not (isinstance(f_max, (int, float)) and not isinstance(f_max, bool) and f_max == math.inf):
            f_max = float(check_real("f_max", f_max, positive=True))
        if f_max <= self.f_min:
            raise ParameterError(f"f_max = {f_max!r} is not allowed: must be > f_min = {self.f_min!r}")
        object.__setattr__(self, "f_max", float(f_max))

    @classmethod
    def iso8608(cls, road_class: str, speed: float, *, waviness: float = 2.0, f_min: float = 0.0,
                f_max: float = math.inf) -> "RoadSpectrum":
        """ISO 8608 class `road_class` driven at `speed` m/s (temporal PSD)."""
        from .road import iso8608_level

        # the exponent enters the level, so it is checked before the level is computed
        waviness = float(check_real("waviness", waviness, low=0.0, high=4.0))
        return cls(level=iso8608_level(road_class, speed, waviness=waviness), waviness=waviness,
                   f_min=f_min, f_max=f_max)

    @classmethod
    def of_road(cls, road) -> "RoadSpectrum":
        """The continuous spectrum a :class:`~tdsuspension.road.RandomRoad` samples."""
        from .road import RandomRoad

        if not isinstance(road, RandomRoad):
            raise ParameterError(f"road = {road!r} is not allowed: must be a RandomRoad")
        return cls(level=road.level, waviness=road.waviness, f_min=road.f_min, f_max=road.f_max)

    @property
    def white_velocity(self) -> bool:
        """True for white road velocity on the whole axis (w = 2, band 0 to infinity)."""
        return self.waviness == 2.0 and self.f_min == 0.0 and self.f_max == math.inf

    def psd(self, f) -> np.ndarray:
        """``G(f)``, m^2/Hz (zero outside the band)."""
        f = np.asarray(f, dtype=float)
        inside = (f >= self.f_min) & (f <= self.f_max) & (f > 0)
        safe = np.where(inside, f, 1.0)
        return np.where(inside, self.level * safe ** (-self.waviness), 0.0)

    def to_dict(self) -> dict[str, object]:
        return {"level_m2_per_Hz": self.level, "waviness": self.waviness, "f_min_Hz": self.f_min,
                "f_max_Hz": None if self.f_max == math.inf else self.f_max}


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


def _lyapunov_applies(plant, spectrum: RoadSpectrum) -> str | None:
    """Why the Lyapunov method does not apply (None when it does)."""
    if not spectrum.white_velocity:
        return "the road velocity is not white on the whole axis"
    if any(c.delay > 0 and c.gain != 0 for c in plant.channels):
        return "the loop has a delay"
    if len({c.x for c in plant.contacts}) > 1:
        return "the contacts see the road at different times (wheelbase delays)"
    n, one = plant.n_dof, _heave_vector(plant)
    for j, ch in enumerate(plant.channels):
        if ch.gain != 0 and abs(plant.matrices.sensors[j][n:] @ one) > 0:
            return (f"channel {ch.name!r} measures an absolute displacement (the road's random walk "
                    "enters through the feedback)")
    return None


def _heave_vector(plant) -> np.ndarray:
    """The rigid vertical translation: every heave coordinate 1, rotations 0."""
    one = np.zeros(plant.n_dof)
    i = 0
    for part in (*plant.masses, *plant.bodies):
        one[i] = 1.0
        i += len(part.dof_names)
    return one


def _lyapunov(plant, spectrum: RoadSpectrum, names) -> dict[str, float]:
    import scipy.linalg

    m = plant.matrices
    n = plant.n_dof
    one = _heave_vector(plant)
    # X = [q'; q - 1 r] with white w = r': K 1 = K_road 1 and C 1 = C_road 1 cancel the
    # road displacement, leaving the input [M^-1 C_road 1; -1] w
    a = np.array(m.A)
    rows = np.array(m.C_y)
    for j, ch in enumerate(plant.channels):
        if ch.gain == 0:
            continue
        column = m.B_x[:, plant.actuator_names.index(ch.actuator)]
        a = a + ch.gain * np.outer(column, m.sensors[j])
        rows = rows + ch.gain * np.outer(m.D_y[:, plant.actuator_names.index(ch.actuator)], m.sensors[j])
    eigenvalues = np.linalg.eigvals(a)
    if np.max(eigenvalues.real) >= 0:
        raise StabilityError(f"the loop is not allowed: it is unstable (rightmost root "
                             f"{eigenvalues[np.argmax(eigenvalues.real)]:.4g}); no stationary response")
    b_w = np.concatenate([np.linalg.solve(m.M, m.C_road @ np.ones(len(plant.contacts))), -one])
    offset = rows[:, n:] @ one + m.F_y @ np.ones(len(plant.contacts))   # response to a static offset
    feedthrough = m.G_y @ np.ones(len(plant.contacts))                   # white noise straight through
    q = 2.0 * math.pi**2 * spectrum.level      # two-sided intensity of r' (one-sided G_v / 2)
    p = scipy.linalg.solve_continuous_lyapunov(a, -q * np.outer(b_w, b_w))
    out = {}
    scale = np.abs(rows).max(axis=1) + np.abs(m.F_y).max(axis=1, initial=0.0) + 1e-300
    for name in names:
        i = plant.output_names.index(name)
        if abs(offset[i]) > 1e-9 * scale[i] or feedthrough[i] != 0:
            out[name] = math.inf
        else:
            out[name] = float(math.sqrt(max(rows[i] @ p @ rows[i], 0.0)))
    return out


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


def _check_stable(plant) -> None:
    """The quadrature needs a stable loop (else |H| is no steady state): the plant's own
    gains and delays through :func:`tdsuspension.stability.screen_loops`."""
    from .stability.screen import screen_loops

    gains = [[c.gain for c in plant.channels]]
    delays = [[c.delay for c in plant.channels]]
    stable = bool(screen_loops(plant, gains, delays).stable[0])
    if not stable:
        raise StabilityError("the loop is not allowed: it is unstable; no stationary response")


def _breakpoints(plant) -> list[float]:
    from .plant import modes

    freqs = sorted({m.frequency_hz for m in modes(plant).undamped}
                   | {m.frequency_hz for m in modes(plant, closed_loop=True).damped})
    return [f for f in freqs if f > 0]


def _quadrature(plant, spectrum: RoadSpectrum, names, *, speed, rtol: float) -> dict[str, float]:
    from scipy.integrate import quad_vec

    names = list(names)
    _check_stable(plant)

    def integrand(f):
        f = float(f)
        h = plant_transfer_function(plant, [2 * math.pi * f], outputs=names, speed=speed)
        g = float(spectrum.psd(f))
        return np.array([abs(h[k][0]) ** 2 * g for k in names])

    lo, hi = spectrum.f_min, spectrum.f_max
    # responses to a static offset (H(0) != 0) make the white-velocity integral diverge at 0
    out = {}
    if lo == 0.0 and spectrum.waviness >= 1.0:
        h0 = plant_transfer_function(plant, [0.0], outputs=names, speed=speed)
        probe = plant_transfer_function(plant, [1.0], outputs=names, speed=speed)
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


def _batch_stable(plant, gains: np.ndarray, delays: np.ndarray) -> np.ndarray:
    """Each loop's verdict (:func:`tdsuspension.stability.screen_loops`: eigenvalues without
    an active delay, the vectorised exact test for one delayed channel, the several-delay
    analyses otherwise)."""
    from .stability.screen import screen_loops

    return np.asarray(screen_loops(plant, gains, delays).stable, dtype=bool)


def stationary_rms_batch(plant, spectrum: RoadSpectrum, *, gains=None, delays=None, outputs=None,
                         speed: float | None = None, rtol: float = 1e-9, stable=None) -> StationaryBatch:
    """Stationary RMS of a plant's outputs for a batch of channel gains and delays, by one
    fixed Gauss-Legendre rule shared by the whole batch.

    ``sigma^2 = int |H(2 pi f)|^2 G(f) df`` on panels split at the plant's natural
    frequencies (the tail above the last one mapped onto a finite interval), each panel cut
    into 4, 8, ... pieces of 8 nodes until the largest relative change of an RMS is below
    `rtol`. One transfer-function evaluation per refinement serves every loop.

    Parameters
    ----------
    plant : Plant
    spectrum : RoadSpectrum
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
    from .plant import Plant

    if not isinstance(plant, Plant):
        raise ParameterError(f"plant = {plant!r} is not allowed: must be a Plant")
    if not isinstance(spectrum, RoadSpectrum):
        raise ParameterError(f"spectrum = {spectrum!r} is not allowed: must be a RoadSpectrum")
    rtol = float(check_real("rtol", rtol, positive=True, high=1e-2))
    names = list(plant.output_names if outputs is None else check_names("outputs", outputs, plant.output_names))
    if speed is not None:
        plant.contact_delays(speed)
    n_ch = len(plant.channels)
    gains = np.atleast_2d(np.asarray([c.gain for c in plant.channels] if gains is None else gains, dtype=float))
    delays = np.atleast_2d(np.asarray([c.delay for c in plant.channels] if delays is None else delays, dtype=float))
    for label, value in (("gains", gains), ("delays", delays)):
        if value.ndim != 2 or value.shape[1] != n_ch:
            raise ParameterError(f"{label} of shape {value.shape} is not allowed: must be (k, {n_ch}) "
                                 f"(one column per channel of {plant.name!r})")
    if gains.shape != delays.shape:
        raise ParameterError(f"gains of shape {gains.shape} and delays of shape {delays.shape} are not allowed: "
                             "must have the same shape")
    if not np.all(np.isfinite(gains)) or not np.all(np.isfinite(delays)) or np.any(delays < 0):
        raise ParameterError("gains and delays are not allowed: must be finite, delays >= 0 s")
    verdicts = _batch_stable(plant, gains, delays) if stable is None else np.asarray(stable, dtype=bool)
    if verdicts.shape != (len(gains),):
        raise ParameterError(f"stable of shape {verdicts.shape} is not allowed: must be ({len(gains)},)")
    if not verdicts.all():
        bad = int(np.flatnonzero(~verdicts)[0])
        raise StabilityError(f"loop {bad} (gains {gains[bad].tolist()}, delays {delays[bad].tolist()} s) is not "
                             "allowed: it is unstable; no stationary response")
    k = len(gains)
    rms: dict[str, np.ndarray] = {}
    if spectrum.f_min == 0.0 and spectrum.waviness >= 1.0:
        # a response to a static offset (H(0) != 0) makes the integral diverge at 0
        h0 = plant_transfer_function(plant, [0.0, 1.0], outputs=names, gains=gains, delays=delays, speed=speed)
        for name in names:
            at0, probe = np.abs(h0[name][..., 0]), np.abs(h0[name][..., 1])
            if np.any(at0 > 1e-9 * np.maximum(probe, 1e-300)):
                rms[name] = np.where(at0 > 1e-9 * np.maximum(probe, 1e-300), math.inf, math.nan)
    from .plant import modes

    natural = {m.frequency_hz for m in modes(plant).undamped} | {m.frequency_hz for m in modes(plant).damped}
    lo, hi = spectrum.f_min, spectrum.f_max
    edges = [lo] + sorted(f for f in natural if lo < f < hi) + [hi]
    if math.isinf(hi) and len(edges) == 2:
        edges = [lo, max(lo, 0.0) + 1.0, hi]
    previous, change, n_nodes, per_loop = None, math.inf, 0, np.full(k, math.inf)
    for pieces in PANEL_REFINEMENTS:
        nodes, weights = _panel_nodes(edges, pieces)
        n_nodes = nodes.size
        h = plant_transfer_function(plant, 2 * math.pi * nodes, outputs=names, gains=gains, delays=delays,
                                    speed=speed)
        g = spectrum.psd(nodes) * weights
        current = {name: np.sqrt(np.abs(h[name]).reshape(k, -1) ** 2 @ g) for name in names}
        if previous is not None:
            per_loop = np.max([np.abs(current[n] - previous[n]) / np.maximum(np.abs(current[n]), 1e-300)
                               for n in names], axis=0)
            change = float(np.max(per_loop))
            if change < rtol:
                break
        previous = current
    for name in names:
        value = current[name]
        if name in rms:
            value = np.where(np.isinf(rms[name]), math.inf, value)
        rms[name] = value
    return StationaryBatch(rms={n: rms[n] for n in names}, gains=gains, delays=delays, nodes=int(n_nodes),
                           change=float(change), converged=bool(change < rtol), spectrum=spectrum,
                           settled=np.asarray(per_loop < rtol))


def stationary_rms(plant, spectrum: RoadSpectrum, *, outputs=None, speed: float | None = None,
                   method: str = "auto", rtol: float = 1e-10) -> StationaryResponse:
    """Stationary RMS of a plant's outputs on a road spectrum (every track the same profile).

    Parameters
    ----------
    plant : Plant
        With its channels' gains and delays (the loop must be stable).
    spectrum : RoadSpectrum
    outputs : sequence of str, optional
        Output names (default all).
    speed : float, optional
        m/s, for the wheelbase delays of multi-axle models (default
        :data:`tdsuspension.frequency.DEFAULT_SPEED`).
    method : {"auto", "lyapunov", "quadrature", "panels"}
        ``"auto"`` takes the Lyapunov equation where it applies, else the adaptive
        quadrature; ``"panels"`` is :func:`stationary_rms_batch` on this one loop.
    rtol : float
        Relative tolerance of the quadrature (of the panels: the relative change between
        refinements).

    Returns
    -------
    StationaryResponse

    Raises
    ------
    ParameterError
        For a method that does not apply, or bad arguments.
    StabilityError
        If the delay-free loop is unstable (the Lyapunov method).
    """
    from .plant import Plant

    if not isinstance(plant, Plant):
        raise ParameterError(f"plant = {plant!r} is not allowed: must be a Plant")
    if not isinstance(spectrum, RoadSpectrum):
        raise ParameterError(f"spectrum = {spectrum!r} is not allowed: must be a RoadSpectrum")
    check_choice("method", method, METHODS)
    rtol = float(check_real("rtol", rtol, positive=True, high=1e-2))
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
        batch = stationary_rms_batch(plant, spectrum, outputs=names, speed=speed, rtol=rtol)
        if not batch.converged:
            raise ParameterError(f"method = 'panels' is not allowed here: it did not settle to rtol = {rtol!r} "
                                 f"(last relative change {batch.change:.3g}); use 'quadrature'")
        rms = {k: float(v[0]) for k, v in batch.rms.items()}
    else:
        rms = _quadrature(plant, spectrum, names, speed=speed, rtol=rtol)
    return StationaryResponse(rms={k: rms[k] for k in names}, method=method, spectrum=spectrum)
