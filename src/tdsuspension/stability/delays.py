"""Characteristic roots of a plant with several delayed channels (any delays).

``M q'' + C q' + K q = sum_j g_j b_j y_j(t - tau_j)``, ``y_j = d_j . q + v_j . q'``, has
the characteristic matrix

``Z(s) = M s^2 + C s + K - sum_j g_j e^{-s tau_j} b_j (d_j + s v_j)^T``.

Two independent methods (docs/stability.md explains them):

- :func:`channel_roots`: the rightmost roots by Chebyshev collocation of the
  infinitesimal generator on ``[-tau_max, 0]`` (Breda, Maset & Vermiglio 2005; the method
  of DDE-BIFTOOL and TDS-CONTROL), refined by Newton on ``det Z(s)``, the discretisation
  grown until the refined roots right of a line settle;
- :func:`argument_principle_count`: the number of roots with ``Re s > 0`` from the winding
  of ``det Z(s)`` around a half-disc that holds every such root, sampled adaptively.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from . import spectrum as sp_
from .._characteristic import MAX_STABILITY_DOF, ChannelSystem, _root_bound, channel_system  # noqa: F401 (re-exported)

__all__ = ["StateDelaySystem", "ChannelSystem", "channel_system", "channel_generator", "channel_roots",
           "ArgumentCount", "argument_principle_count"]


@dataclass(frozen=True, eq=False)
class StateDelaySystem:
    """``X' = A X + sum_j g_j B[:, j] (Cs[j] @ X(t - tau_j))`` (any first-order system).

    Attributes
    ----------
    A : ndarray, shape (N, N)
    B : ndarray, shape (N, m)
    Cs : ndarray, shape (m, N)
    gains, delays : ndarray, shape (m,)
        Gains and delays (s) of the channels.

    Examples
    --------
    ``x' = -a x(t - t1) - b x(t - t2)``:

    >>> sys = StateDelaySystem(A=[[0.0]], B=[[1.0, 1.0]], Cs=[[1.0], [1.0]], gains=[-1.0, -0.5],
    ...                        delays=[1.0, 2.0])
    >>> sys.tau_max
    2.0
    """

    A: np.ndarray
    B: np.ndarray
    Cs: np.ndarray
    gains: np.ndarray
    delays: np.ndarray
    names: tuple = ()

    def __post_init__(self) -> None:
        try:
            a = np.atleast_2d(np.asarray(self.A, dtype=float))
            ns = a.shape[0]
            b = np.asarray(self.B, dtype=float).reshape(ns, -1)
            m = b.shape[1]
            cs = np.asarray(self.Cs, dtype=float).reshape(m, ns)
            g = np.asarray(self.gains, dtype=float).reshape(m)
            t = np.asarray(self.delays, dtype=float).reshape(m)
        except (TypeError, ValueError):
            raise ParameterError("A, B, Cs, gains, delays are not allowed: A must be N x N, B N x m, Cs m x N, "
                                 "gains and delays of length m (real numbers)") from None
        if a.shape != (ns, ns):
            raise ParameterError(f"A of shape {a.shape} is not allowed: must be square")
        for name, value in (("A", a), ("B", b), ("Cs", cs), ("gains", g), ("delays", t)):
            if not np.all(np.isfinite(value)):
                raise ParameterError(f"{name} = {value.tolist()!r} is not allowed: entries must be finite")
        if np.any(t < 0):
            raise ParameterError(f"delays = {t.tolist()!r} is not allowed: delays must be >= 0 (s)")
        for name, value in (("A", a), ("B", b), ("Cs", cs), ("gains", g), ("delays", t)):
            object.__setattr__(self, name, value)

    @property
    def state_matrices(self):
        return self.A, self.B, self.Cs

    @property
    def tau_max(self) -> float:
        return float(self.delays.max()) if self.delays.size else 0.0

    def delayed_matrices(self) -> list[np.ndarray]:
        return [g * np.outer(self.B[:, j], self.Cs[j]) for j, g in enumerate(self.gains)]

    def with_values(self, *, gains=None, delays=None) -> "StateDelaySystem":
        from dataclasses import replace

        return replace(self, gains=self.gains if gains is None else gains,
                       delays=self.delays if delays is None else delays)

    def characteristic_matrix(self, s):
        """``sI - A - sum_j A_j e^{-s tau_j}`` and its derivative (vectorised in s)."""
        s = np.asarray(s, dtype=complex)[..., None, None]
        eye = np.eye(self.A.shape[0])
        z, dz = s * eye - self.A, eye + 0j * s
        for j, ad in enumerate(self.delayed_matrices()):
            e = np.exp(-s * self.delays[j])
            z = z - ad * e
            dz = dz + self.delays[j] * ad * e
        return z, dz

    def residual_scale(self, s):
        s = np.asarray(s, dtype=complex)
        out = np.abs(s) + np.linalg.norm(self.A, 2)
        for j, ad in enumerate(self.delayed_matrices()):
            out = out + np.linalg.norm(ad, 2) * np.abs(np.exp(-s * self.delays[j]))
        return out

    def normalised_determinant(self, s, w0: float):
        """``det Delta(s) / (s + w0)^N``."""
        z, _ = self.characteristic_matrix(s)
        return np.linalg.det(z / (np.asarray(s)[..., None, None] + w0))

    def static_matrix(self) -> np.ndarray:
        """``-Delta(0)``'s negative: ``Delta(0) = -(A + sum A_j)``; sign of det is the parity."""
        return -(self.A + sum(self.delayed_matrices()))

    def root_bound(self) -> float:
        return _root_bound(self)

    def natural_scale(self) -> float:
        return max(float(np.max(np.abs(np.linalg.eigvals(self.A)))), 1e-3)


def _as_system(system):
    if isinstance(system, (ChannelSystem, StateDelaySystem)):
        return system
    return channel_system(system)


# ---------------------------------------------------------------------- collocation
def _barycentric_row(x: float, nodes: np.ndarray) -> np.ndarray:
    """Lagrange basis at `x` for the Chebyshev points `nodes` (``cos(k pi / N)``)."""
    n = nodes.size - 1
    w = (-1.0) ** np.arange(n + 1)
    w[0] *= 0.5
    w[-1] *= 0.5
    diff = x - nodes
    hit = np.flatnonzero(np.abs(diff) <= 1e-15)
    if hit.size:
        row = np.zeros(n + 1)
        row[hit[0]] = 1.0
        return row
    terms = w / diff
    return terms / terms.sum()


def channel_generator(system: ChannelSystem, n: int) -> np.ndarray:
    """Chebyshev collocation of the generator, size ``2 n_dof + N r`` (r delayed channels).

    Unknowns: the state ``X(0)`` and each delayed channel's sensor signal ``y_j`` at the N
    Chebyshev points of ``[-tau_max, 0)``; ``y_j(0) = c_j . X(0)``, and ``y_j(-tau_j)`` is
    the collocation polynomial's value there (barycentric interpolation). Channels with
    zero delay act on ``X(0)`` directly; channels with zero gain are left out.
    """
    a, bx, cs = system.state_matrices
    tau = system.tau_max
    if tau <= 0:
        raise ParameterError("the generator needs a positive delay")
    nodes, dmat = sp_.chebyshev_differentiation(n)
    dmat = dmat * (2.0 / tau)
    active = [j for j, g in enumerate(system.gains) if g != 0.0]
    delayed = [j for j in active if system.delays[j] > 0]
    ns, r = a.shape[0], len(delayed)
    size = ns + n * r
    out = np.zeros((size, size))
    out[:ns, :ns] = a
    for j in active:
        if system.delays[j] == 0:
            out[:ns, :ns] += system.gains[j] * np.outer(bx[:, j], cs[j])
    c_delayed = cs[delayed] if r else np.zeros((0, ns))
    for col, j in enumerate(delayed):
        row = _barycentric_row(1.0 - 2.0 * system.delays[j] / tau, nodes)
        gb = system.gains[j] * bx[:, j]
        out[:ns, :ns] += row[0] * np.outer(gb, cs[j])
        for k in range(1, n + 1):
            out[:ns, ns + (k - 1) * r + col] += row[k] * gb
    if r:
        out[ns:, :ns] = np.kron(dmat[1:, :1], c_delayed)
        out[ns:, ns:] = np.kron(dmat[1:, 1:], np.eye(r))
    return out


def _initial_n(system: ChannelSystem) -> int:
    a = system.state_matrices[0]
    total = a + sum(system.delayed_matrices())
    rho = max(float(np.max(np.abs(np.linalg.eigvals(a)))), float(np.max(np.abs(np.linalg.eigvals(total)))))
    return int(min(max(12, math.ceil(0.6 * rho * system.tau_max) + 12), 600))


def channel_roots(system, *, count: int = 6, n_initial: int | None = None, n_max: int = 400,
                  tol: float = 1e-9) -> "sp_.SpectrumResult":
    """Rightmost characteristic roots of a loop with several delays.

    Parameters
    ----------
    system : ChannelSystem, StateDelaySystem or Plant
    count : int
        How many rightmost distinct roots to return (every root with ``Re s >= 0`` is kept).
    n_initial, n_max : int, optional
        First and largest number of Chebyshev intervals.
    tol : float
        Relative agreement of the refined roots between two successive discretisations.

    Returns
    -------
    SpectrumResult
        ``converged`` is True when two successive N gave the same refined rightmost roots
        (those right of the line through the `count`-th) and the same unstable count.
    """
    system = _without_negligible_channels(_as_system(system))
    count = int(count)
    active = system.gains != 0
    a, _, _ = system.state_matrices
    static = _static_sign(system)
    if not np.any(active & (system.delays > 0)):
        lam = np.linalg.eigvals(a + sum(system.delayed_matrices()))
        lam = lam[np.argsort(-lam.real, kind="stable")]
        roots, res = sp_._refined_set(system, lam, -np.inf, tol, want=count)
        if not roots.size:
            roots, res = lam[lam.imag >= 0][:count], sp_.backward_error(system, lam[lam.imag >= 0][:count])
        return _result(roots, res, 0, True, lam, system, static, count)
    roots, res, _, n, converged, lam = sp_._collocation(
        system, lambda n: channel_generator(system, n), count=count, n_start=n_initial or _initial_n(system),
        n_max=n_max, tol=tol, static=static)
    return _result(roots, res, n, converged, lam, system, static, count)


def _without_negligible_channels(system):
    """`system` with the gains of channels whose delayed term is below rounding of ``A``
    (``|g_j| |b_j| |c_j| <= eps |A|``) set to zero: such a term moves no root beyond
    rounding, while its history block would add collocation eigenvalues that never settle."""
    if not isinstance(system, ChannelSystem) or not np.any(system.gains != 0):
        return system
    a, _, _ = system.state_matrices
    scale = np.linalg.norm(a, 2)
    negligible = np.array([np.linalg.norm(m, 2) <= 4 * np.finfo(float).eps * scale
                           for m in system.delayed_matrices()])
    if not np.any(negligible & (system.gains != 0)):
        return system
    return system.with_values(gains=np.where(negligible, 0.0, system.gains))


def _result(roots, res, n, converged, lam, system, static, count):
    unstable = sp_._unstable(roots)
    keep = max(count, int(np.sum(roots.real >= 0)))
    if static and ((unstable % 2 == 1) != (static < 0)):
        converged = False
    return sp_.SpectrumResult(roots=roots[:keep], residuals=np.asarray(res)[:keep], unstable_count=unstable,
                              discretisation=n, converged=converged, raw_eigenvalues=lam,
                              tau=system.tau_max, static_sign=static)


def _static_sign(system) -> int:
    """Sign of the characteristic function at s = 0 (+1 for large real s): the parity of
    the number of roots with ``Re s > 0``; 0 if rounding could flip it."""
    m = system.static_matrix()
    sign, _ = np.linalg.slogdet(m)
    if sign == 0 or np.linalg.cond(m) > 1e12:
        return 0
    return int(np.sign(sign.real))


# ---------------------------------------------------------------------- argument principle
@dataclass(frozen=True)
class ArgumentCount:
    """Roots with ``Re s > 0`` from the argument principle.

    Attributes
    ----------
    count : int or None
        Winding number of ``det Z(s)`` around the contour; None where the contour passes
        (numerically) through a root -- a root on the imaginary axis.
    radius : float
        Radius of the half-disc, 1/s (beyond :meth:`ChannelSystem.root_bound`).
    samples : int
        Points on the contour after the adaptive refinement.
    max_step : float
        Largest change of ``arg det Z`` between neighbouring samples, rad.
    on_axis : bool
        The contour passed within rounding of a root.
    """

    count: int | None
    radius: float
    samples: int
    max_step: float
    on_axis: bool

    def to_dict(self) -> dict[str, object]:
        return {"unstable_roots": self.count, "radius": self.radius, "samples": self.samples,
                "max_phase_step_rad": self.max_step, "root_on_axis": self.on_axis}


def argument_principle_count(system, *, max_step: float = 0.4, max_samples: int = 400_000) -> ArgumentCount:
    """Number of characteristic roots with ``Re s > 0``, by the argument principle.

    The contour is the imaginary axis from ``i R`` to ``-i R`` and the half-circle
    ``|s| = R``, ``Re s >= 0``, with R beyond :meth:`ChannelSystem.root_bound`; the
    function followed is ``det Z(s) / (det M (s + w0)^{2n})`` (same zeros inside, since
    ``-w0`` lies outside; nearly constant on the arc). Samples are added where the phase
    moves more than `max_step` between neighbours, until no step is larger.

    Parameters
    ----------
    system : ChannelSystem, StateDelaySystem or Plant
    max_step : float
        Largest accepted phase change between samples, rad.
    max_samples : int
        Refinement stops here (the count is then None).
    """
    system = _as_system(system)
    radius = 1.05 * system.root_bound() + 1.0
    w0 = system.natural_scale()

    size = system.A.shape[0] if isinstance(system, StateDelaySystem) else system.n_dof
    block = max(1, 2_000_000 // (size * size))

    def f(s):
        # in blocks: a large plant's matrices at every sample at once would not fit in memory
        s = np.asarray(s)
        out = np.empty(s.shape, dtype=complex)
        with np.errstate(all="ignore"):
            for start in range(0, s.size, block):
                out[start:start + block] = system.normalised_determinant(s[start:start + block], w0)
        return out

    # the contour by a parameter t in [0, 3]: [0, 2] the axis from iR to -iR, [2, 3] the arc
    def point(t):
        t = np.asarray(t, dtype=float)
        axis = 1j * radius * (1.0 - t)
        arc = radius * np.exp(1j * math.pi * (-0.5 + (t - 2.0)))
        return np.where(t <= 2.0, axis, arc)

    periods = max(system.tau_max * radius / math.pi, 1.0)
    t = np.linspace(0.0, 3.0, int(min(max(2000, 40 * periods), max_samples // 4)) + 1)
    values = f(point(t))
    scale = np.max(np.abs(values))
    on_axis = False
    while True:
        ratio = values[1:] / values[:-1]
        step = np.abs(np.angle(ratio))
        if not np.all(np.isfinite(values)):
            on_axis = True
            break
        # a sample within rounding of a root: the backward error of Z there, not |det|
        # (which may be small merely because the modes' scales are far apart)
        near = np.flatnonzero(np.abs(values) <= 1e-6 * scale)
        if near.size and np.any(sp_.backward_error(system, point(t[near])) <= 1e-13):
            on_axis = True
            break
        bad = np.flatnonzero(step > max_step)
        if not bad.size or t.size + bad.size > max_samples:
            break
        mid = 0.5 * (t[bad] + t[bad + 1])
        t = np.insert(t, bad + 1, mid)
        values = np.insert(values, bad + 1, f(point(mid)))
    steps = np.angle(values[1:] / values[:-1])
    largest = float(np.max(np.abs(steps)))
    winding = (steps.sum() + np.angle(values[0] / values[-1])) / (2 * math.pi)
    count = None if on_axis or largest > max_step else int(round(winding))
    return ArgumentCount(count=count, radius=radius, samples=int(t.size), max_step=largest, on_axis=on_axis)
