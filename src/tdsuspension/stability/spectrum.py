"""Rightmost characteristic roots of the delayed loop by spectral discretisation.

This is the numerical path, independent of the exact analysis in
:mod:`~tdsuspension.stability.switching`: it uses only the state-space matrices, never
the polynomials P and Q. The infinitesimal generator of ``x'(t) = A x(t) + B C^T x(t - tau)``
is discretised by Chebyshev collocation on ``[-tau, 0]`` (Breda, Maset & Vermiglio, SIAM
J. Sci. Comput. 27, 2005), by default on the history of the delayed signal only
(``reduced=True``); each eigenvalue is refined by Newton's method on the determinant of
the characteristic matrix and reported with its backward error (:func:`backward_error`).
N is raised until the refined rightmost roots of two successive discretisations agree.

The method and its reduced form: ``docs/root-counting.md`` (the documentation's page
"Exact root counting", section "The independent check").
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .._validation import check_array, check_flag, check_instance, check_real
from ..errors import ParameterError
from ..plant import as_plant
from .._characteristic import ChannelSystem, channel_system

__all__ = [
    "BACKWARD_ERROR_TOLERANCE",
    "DelaySystem",
    "SpectrumResult",
    "backward_error",
    "chebyshev_differentiation",
    "generator_matrix",
    "rightmost_roots",
    "spectral_abscissa_grid",
]

#: A Newton iterate is accepted as a root when its backward error
#: (:func:`backward_error`) is below this and its last step is below ``1e-6 |s|`` (or
#: Newton's step fell to rounding level): exact roots come out near 1e-16.
BACKWARD_ERROR_TOLERANCE = 1e-13


def chebyshev_differentiation(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Chebyshev points ``t_j = cos(j pi / n)`` and the differentiation matrix D.

    ``(D @ f(t))_j ~ f'(t_j)`` exactly for polynomials of degree <= n (Trefethen,
    *Spectral Methods in MATLAB*, 2000, ch. 6; diagonal by the negative-sum trick).
    """
    if n < 1:
        raise ParameterError(f"n = {n!r} is not allowed: must be >= 1")
    j = np.arange(n + 1)
    t = np.cos(np.pi * j / n)
    c = np.where((j == 0) | (j == n), 2.0, 1.0) * (-1.0) ** j
    dt = t[:, None] - t[None, :]
    d = np.outer(c, 1.0 / c) / (dt + np.eye(n + 1))
    d -= np.diag(d.sum(axis=1))
    return t, d


@dataclass(frozen=True)
class DelaySystem:
    """Linear system with one delay, ``x'(t) = A x(t) + B C^T x(t - tau)``.

    Parameters
    ----------
    A : ndarray, shape (n, n)
        Undelayed state matrix, 1/s.
    B, C : ndarray, shape (n, r)
        Factors of the delayed matrix ``A_tau = B C^T`` (rank r <= n).
    tau : float
        Delay, s (>= 0).

    Examples
    --------
    The scalar equation ``x' = -a x(t - tau)``:

    >>> sys = DelaySystem(A=[[0.0]], B=[[-1.0]], C=[[1.0]], tau=1.0)
    >>> sys.delayed_matrix
    array([[-1.]])
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    tau: float

    def __post_init__(self) -> None:
        a = np.atleast_2d(np.asarray(self.A, dtype=float))
        b = np.asarray(self.B, dtype=float)
        c = np.asarray(self.C, dtype=float)
        b = b.reshape(a.shape[0], -1) if b.ndim < 2 else b
        c = c.reshape(a.shape[0], -1) if c.ndim < 2 else c
        if a.shape[0] != a.shape[1] or b.shape != c.shape or b.shape[0] != a.shape[0]:
            raise ParameterError(
                f"A {a.shape}, B {b.shape}, C {c.shape} are not allowed: A must be n x n "
                "and B, C both n x r")
        for name, m in (("A", a), ("B", b), ("C", c)):
            if not np.all(np.isfinite(m)):
                raise ParameterError(f"{name} is not allowed: all entries must be finite")
        object.__setattr__(self, "A", a)
        object.__setattr__(self, "B", b)
        object.__setattr__(self, "C", c)
        object.__setattr__(self, "tau", check_real("tau", self.tau, nonnegative=True))

    @classmethod
    def from_model(cls, model, *, tau: float | None = None) -> "ChannelDelaySystem":
        """The closed loop of a plant with one active channel, or of an adapter carrying one
        (the paper's ``VehicleModel``, Eq. 5)."""
        system = one_channel_delay_system(model)
        return system if tau is None else system.with_delay(tau)

    @property
    def delayed_matrix(self) -> np.ndarray:
        """``A_tau = B C^T``."""
        return self.B @ self.C.T

    def with_delay(self, tau: float) -> "DelaySystem":
        from dataclasses import replace

        return replace(self, tau=tau)

    def characteristic_matrix(self, s) -> tuple[np.ndarray, np.ndarray]:
        """``Delta(s) = s I - A - B C^T e^{-s tau}`` and its derivative in s.

        `s` may be an array (shape (k,)); the result then has shape (k, n, n).
        """
        s = np.asarray(s, dtype=complex)[..., None, None]
        e = np.exp(-s * self.tau)
        eye = np.eye(self.A.shape[0])
        ad = self.delayed_matrix
        return s * eye - self.A - ad * e, eye + self.tau * ad * e

    def residual_scale(self, s) -> np.ndarray:
        """``|s| + ||A|| + ||A_tau|| |e^{-s tau}|``: the size of the terms of Delta(s)."""
        s = np.asarray(s, dtype=complex)
        return (np.abs(s) + np.linalg.norm(self.A, 2)
                + np.linalg.norm(self.delayed_matrix, 2) * np.abs(np.exp(-s * self.tau)))


@dataclass(frozen=True)
class ChannelDelaySystem(DelaySystem):
    """:class:`DelaySystem` of one delayed channel of a plant; Newton works on the plant's
    ``n x n`` characteristic matrix ``Z(s)`` (:meth:`.delays.ChannelSystem.characteristic_matrix`,
    the one float ``Z(s)``), not on the ``2n x 2n`` state-space ``Delta(s)``."""

    channels: ChannelSystem = field(default=None, repr=False)

    def _second_order(self) -> ChannelSystem:
        return self.channels.with_values(delays=[self.tau])

    def characteristic_matrix(self, s) -> tuple[np.ndarray, np.ndarray]:
        """``Z(s) = M s^2 + C s + K - g e^{-s tau} b (d + s v)^T`` and ``Z'(s)`` (vectorised)."""
        return self._second_order().characteristic_matrix(s)

    def residual_scale(self, s) -> np.ndarray:
        """``||M|| |s|^2 + ||C|| |s| + ||K|| + |g| ||b (d + s v)^T|| |e^{-s tau}|``."""
        return self._second_order().residual_scale(s)


def one_channel_delay_system(plant) -> ChannelDelaySystem:
    """The :class:`ChannelDelaySystem` of a plant whose loop has at most one active channel
    (the active one, else the first), at that channel's gain and delay.

    Parameters
    ----------
    plant : Plant or an adapter carrying one (a ``VehicleModel``)

    Raises
    ------
    ParameterError
        For a plant without a delayed channel or with several active channels.
    """
    plant, channel, column, sensor = _one_channel(plant)
    j = plant.channel_names.index(channel.name)
    full = channel_system(plant)
    one = ChannelSystem(M=full.M, C=full.C, K=full.K, b=full.b[j:j + 1], d=full.d[j:j + 1], v=full.v[j:j + 1],
                        gains=full.gains[j:j + 1], delays=full.delays[j:j + 1], names=(channel.name,))
    return ChannelDelaySystem(A=plant.matrices.A, B=channel.gain * column[:, None], C=sensor[:, None],
                              tau=channel.delay, channels=one)


def _one_channel(plant):
    """(plant, its active channel, the channel's state-space actuator column, its sensor row)."""
    plant = as_plant(plant)
    if not plant.channels:
        raise ParameterError(f"model {plant.name!r} is not allowed: it has no delayed feedback channel")
    active = [c for c in plant.channels if c.gain != 0]
    if len(active) > 1:
        raise ParameterError(f"model {plant.name!r} with {len(active)} active delayed channels is not allowed "
                             "here: the one-delay system takes one (set the other gains to 0)")
    channel = active[0] if active else plant.channels[0]
    m = plant.matrices
    column = np.asarray(m.B_x[:, plant.actuator_names.index(channel.actuator)])
    sensor = np.asarray(m.sensors[plant.channel_names.index(channel.name)])
    return plant, channel, column, sensor


def generator_matrix(system: DelaySystem, n: int, *, reduced: bool = True) -> np.ndarray:
    """Chebyshev collocation ``A_N`` of the infinitesimal generator (see the module doc).

    Parameters
    ----------
    system : DelaySystem
        With ``tau > 0``.
    n : int
        Number of Chebyshev intervals N (N + 1 points on ``[-tau, 0]``).
    reduced : bool
        Discretise only the delayed output ``C^T x`` (size n + N r) instead of the whole
        state history (size n (N + 1)).

    Returns
    -------
    ndarray, shape (m, m)
    """
    check_instance("system", system, DelaySystem)
    n = check_real("n", n, integer=True, low=2)
    reduced = check_flag("reduced", reduced)
    if system.tau <= 0:
        raise ParameterError(f"tau = {system.tau!r} is not allowed here: the generator needs tau > 0")
    _, d = chebyshev_differentiation(n)
    d = d * (2.0 / system.tau)
    a, b, c = system.A, system.B, system.C
    ns, r = b.shape
    if reduced:
        size = ns + n * r
        g = np.zeros((size, size))
        g[:ns, :ns] = a
        g[:ns, ns + (n - 1) * r:] = b
        g[ns:, :ns] = np.kron(d[1:, :1], c.T)
        g[ns:, ns:] = np.kron(d[1:, 1:], np.eye(r))
        return g
    size = ns * (n + 1)
    g = np.zeros((size, size))
    g[:ns, :ns] = a
    g[:ns, n * ns:] = system.delayed_matrix
    g[ns:, :] = np.kron(d[1:, :], np.eye(ns))
    return g


def _single_step(z: np.ndarray, dz: np.ndarray) -> complex:
    try:
        return 1.0 / np.trace(np.linalg.solve(z, dz))
    except np.linalg.LinAlgError:
        return 0.0


def _newton(system: DelaySystem, s0, *, max_iter: int = 30):
    """Refine roots of det Delta(s) from the starting points `s0` (array).

    Returns ``(roots, relative residuals, accepted flags)``; Newton's step for the
    determinant is ``1 / tr(Delta^{-1} Delta')``. A point is accepted on its backward
    error (:data:`BACKWARD_ERROR_TOLERANCE`), not on the size of the last step: an
    ill-conditioned root (a slow mode of a stiff loop) stalls at steps far above
    ``eps |s|`` although the iterate is as exact as floating point allows.
    """
    s = np.array(s0, dtype=complex, ndmin=1)
    active = np.ones(s.shape, dtype=bool)
    last = np.full(s.shape, np.inf)
    for _ in range(max_iter):
        if not active.any():
            break
        with np.errstate(all="ignore"):
            z, dz = system.characteristic_matrix(s[active])
            try:
                step = 1.0 / np.trace(np.linalg.solve(z, dz), axis1=-2, axis2=-1)
            except np.linalg.LinAlgError:  # an exactly singular Z: a root already
                step = np.array([_single_step(zi, dzi) for zi, dzi in zip(z, dz)])
        step = np.where(np.isfinite(step), step, 0.0)
        idx = np.flatnonzero(active)
        s[idx] -= step
        last[idx] = np.abs(step)
        done = np.abs(step) <= 4e-16 * np.maximum(np.abs(s[idx]), 1.0)
        active[idx[done]] = False
    residual = backward_error(system, s)
    # a small backward error alone is not enough where Delta(s) is nearly singular over a
    # whole region (a loop gain 1e8 times its static stiffness, near s = 0); there Newton
    # keeps moving, at a true root it only wobbles at rounding level
    settled = last <= 1e-6 * np.abs(s)
    return s, residual, (residual <= BACKWARD_ERROR_TOLERANCE) & (settled | ~active)


def backward_error(system: DelaySystem, s) -> np.ndarray:
    """``sigma_min(Delta(s))`` relative to the size of the terms of ``Delta(s)``.

    0 at an exact root; about 1e-16 is the best floating point can do. Infinite where
    ``Delta(s)`` overflows.
    """
    s = np.array(s, dtype=complex, ndmin=1)
    residual = np.full(s.shape, np.inf)
    with np.errstate(all="ignore"):
        z, _ = system.characteristic_matrix(s)
        finite = np.all(np.isfinite(z), axis=(-2, -1))
        if finite.any():
            sv = np.linalg.svd(z[finite], compute_uv=False)
            residual[finite] = sv[:, -1] / system.residual_scale(s[finite])
    return residual


@dataclass(frozen=True)
class SpectrumResult:
    """Rightmost characteristic roots of a delay system.

    Attributes
    ----------
    roots : ndarray of complex, shape (k,)
        Newton-refined roots, distinct, rightmost first (only Im >= 0 of each conjugate
        pair is listed), 1/s.
    residuals : ndarray, shape (k,)
        Backward error ``sigma_min(Z(s)) / (size of the terms of Z(s))`` at each root
        (0 = exact; about 1e-16 is the best floating point can do; a root is accepted
        below :data:`BACKWARD_ERROR_TOLERANCE`).
    unstable_count : int
        Number of roots found with Re s > 0, conjugates included (with multiplicity one
        each): a lower bound on the true number.
    discretisation : int
        The N (Chebyshev intervals) of the accepted discretisation; 0 for ``tau = 0`` or
        a negligible delay.
    converged : bool
        True if two successive discretisations gave the same refined rightmost roots and
        unstable count, and that count has the parity of :attr:`static_sign`.
        (N grows like the delay times the largest natural frequency; for delays of many
        seconds `n_max` may be reached -- then this is False and the roots are the best
        available.)
    raw_eigenvalues : ndarray of complex
        Eigenvalues of the accepted generator matrix, rightmost first.
    tau : float
        The delay, s.
    static_sign : int
        Sign of the characteristic function at s = 0, ``det(-(A + A_tau))`` (+1 for
        large real s): the number of roots in the open right half-plane is even iff it
        is +1, for every delay. 0 if the floating determinant cannot tell.
    axis_seeds : int
        Starting points placed near the imaginary axis (see `bands` of
        :func:`rightmost_roots`).
    """

    roots: np.ndarray
    residuals: np.ndarray
    unstable_count: int
    discretisation: int
    converged: bool
    raw_eigenvalues: np.ndarray = field(repr=False)
    tau: float = 0.0
    static_sign: int = 0
    axis_seeds: int = 0

    @property
    def rightmost(self) -> complex:
        """The rightmost root (with Im >= 0)."""
        return complex(self.roots[0])

    @property
    def abscissa(self) -> float:
        """Spectral abscissa ``max Re s``, 1/s."""
        return float(self.roots[0].real)

    @property
    def stable(self) -> bool:
        return self.abscissa < 0

    @property
    def parity_consistent(self) -> bool | None:
        """Whether :attr:`unstable_count` has the parity the static sign requires
        (None if the sign is undecided)."""
        if self.static_sign == 0:
            return None
        return (self.unstable_count % 2 == 1) == (self.static_sign < 0)

    def to_dict(self) -> dict[str, object]:
        return {
            "tau_s": self.tau,
            "rightmost_root": complex(self.roots[0]),
            "spectral_abscissa": self.abscissa,
            "roots": [complex(r) for r in self.roots],
            "residuals": self.residuals.tolist(),
            "unstable_count": self.unstable_count,
            "discretisation": self.discretisation,
            "converged": self.converged,
            "static_determinant_sign": self.static_sign,
            "parity_consistent": self.parity_consistent,
        }


def _balanced(system: DelaySystem) -> tuple[np.ndarray, np.ndarray]:
    """``T^{-1} A T`` and ``T^{-1} A_tau T`` for one diagonal T (the same roots).

    A vehicle's state matrix has entries from 1e-13 to 1e13 1/s^2 within the limits; its
    raw norm then says nothing about the size of its roots.
    """
    from scipy.linalg import matrix_balance

    a, ad = system.A, system.delayed_matrix
    _, (scale, _) = matrix_balance(np.abs(a) + np.abs(ad), permute=False, separate=True)
    return a * scale[None, :] / scale[:, None], ad * scale[None, :] / scale[:, None]


def _initial_n(system: DelaySystem) -> int:
    # Collocation resolves e^{s theta} on [-tau, 0] once N exceeds about |s| tau / 2; the
    # rightmost roots have |s| up to about the largest natural frequency of the loop.
    rho = max(float(np.max(np.abs(np.linalg.eigvals(system.A)))),
              float(np.max(np.abs(np.linalg.eigvals(system.A + system.delayed_matrix)))))
    return int(min(max(12, math.ceil(0.6 * rho * system.tau) + 12), 600))


def _negligible_delay(system: DelaySystem) -> bool:
    # Every root with Re s >= -1/tau lies in |s| <= R = ||A|| + e ||A_tau|| (s is an
    # eigenvalue of A + A_tau e^{-s tau}). If R tau << 1, e^{-s tau} = 1 - s tau + ...
    # there, so these roots are continuations of the eigenvalues of A + A_tau, and the
    # other roots have Re s < -ln(1 / (||A_tau|| tau)) / tau, far to the left. The
    # spectral radius of A + A_tau alone cannot tell: x' = 1000 x - 1000.5 x(t - 0.0011)
    # has rho(A + A_tau) tau = 5.5e-4 and two roots in the right half-plane.
    # A delayed term below the rounding of A (a gain of 1e-300 N/m) moves no root of
    # Re s >= 0 by more than rounding either (|e^{-s tau}| <= 1 there), and with
    # ||A_tau|| tau < 1e-3 its extra roots lie left of Re s = -6.9 / tau: the matrix
    # path decides stability, whereas collocation would chase the delay line's
    # spurious eigenvalues.
    a, ad = _balanced(system)
    norm_a, norm_ad = np.linalg.norm(a, 2), np.linalg.norm(ad, 2)
    if norm_ad <= 1e-15 * norm_a and norm_ad * system.tau < 1e-3:
        return True
    return (norm_a + math.e * norm_ad) * system.tau < 1e-3


def _static_sign(system: DelaySystem) -> int:
    """Sign of ``det(-(A + A_tau))``, 0 if rounding could flip it."""
    a, ad = _balanced(system)
    m = -(a + ad)
    sign, _ = np.linalg.slogdet(m)
    if sign == 0 or np.linalg.cond(m) > 1e12:
        return 0
    return int(np.sign(sign.real))


def _axis_seeds(system: DelaySystem, bands, *, max_seeds: int, iterations: int = 8):
    """Starting points for the roots near the imaginary axis with Im s in `bands`.

    With a rank-one delayed term, ``det Delta(s) = det(sI - A) (1 - e^{-s tau} h(s))``,
    ``h(s) = C^T (sI - A)^{-1} B``, so a root satisfies
    ``s = (Log h(s) + 2 pi i j) / tau`` for some integer j: a fixed point that contracts
    when ``|h'/h| < tau``, i.e. for the many roots of a long delay that collocation would
    need N ~ |s| tau to resolve. Returns ``(seeds, complete)``.
    """
    if system.B.shape[1] != 1 or system.tau <= 0:
        return np.zeros(0, dtype=complex), True
    tau = system.tau
    js = []
    for lo, hi in bands:
        first = max(int(math.floor(lo * tau / (2 * math.pi))) - 2, 0)
        last = int(math.ceil(hi * tau / (2 * math.pi))) + 2
        js.append(np.arange(first, last + 1))
    if not js:
        return np.zeros(0, dtype=complex), True
    j = np.unique(np.concatenate(js))
    complete = j.size <= max_seeds
    j = j[:max_seeds]
    b, c = system.B[:, 0], system.C[:, 0]
    eye = np.eye(system.A.shape[0])
    s = 2j * math.pi * j / tau
    with np.errstate(all="ignore"):
        for _ in range(iterations):
            x = np.linalg.solve(s[:, None, None] * eye - system.A, np.broadcast_to(b, (s.size, b.size))[..., None])
            h = x[..., 0] @ c
            s = (np.log(h) + 2j * math.pi * j) / tau
            s = np.where(np.isfinite(s), s, 2j * math.pi * j / tau)
    return s, complete


def _merge(roots, resid, extra, extra_resid, tol):
    """Add the roots of `extra` not already in `roots` nor earlier in `extra` (a root q is
    already there when ``|q - p| <= tol max(1, |p|)``), sorted by decreasing real part.

    The candidates near each root come from a k-d tree (a long delay has tens of thousands
    of roots: comparing every pair is quadratic); the test itself is the one above.
    """
    from scipy.spatial import cKDTree

    roots, extra = np.asarray(roots, dtype=complex), np.asarray(extra, dtype=complex)
    resid, extra_resid = np.asarray(resid, dtype=float), np.asarray(extra_resid, dtype=float)

    def points(z):
        return np.column_stack([z.real, z.imag])

    def present(q, p) -> bool:
        return bool(np.any(np.abs(q - p) <= tol * np.maximum(1.0, np.abs(p))))

    keep = np.ones(extra.size, dtype=bool)
    # p within the radius of q whenever |q - p| <= tol max(1, |p|), since tol < 1
    radius = tol * np.maximum(1.0, np.abs(extra)) / (1.0 - tol)
    if extra.size and roots.size:
        near = cKDTree(points(roots)).query_ball_point(points(extra), radius)
        for i, found in enumerate(near):
            if found and present(extra[i], roots[found]):
                keep[i] = False
    index = np.flatnonzero(keep)
    if index.size > 1:
        candidates = extra[index]
        near = cKDTree(points(candidates)).query_ball_point(points(candidates), radius[index])
        accepted = np.zeros(index.size, dtype=bool)
        for k, found in enumerate(near):
            earlier = [m for m in found if m < k and accepted[m]]
            accepted[k] = not (earlier and present(candidates[k], candidates[earlier]))
        keep[index[~accepted]] = False
    roots = np.concatenate([roots, extra[keep]])
    resid = np.concatenate([resid, extra_resid[keep]])
    order = np.argsort(-roots.real, kind="stable")
    return roots[order], resid[order]


def _refined_set(system, eigenvalues, window, tol, *, want: int = 0):
    """Newton-refine the eigenvalues (rightmost first, Im >= 0); distinct roots.

    Every eigenvalue with Re >= window is refined; if fewer than `want` roots are
    accepted, further eigenvalues are refined in chunks (spurious eigenvalues of the
    discretisation, e.g. of a delay line without feedback, are rejected by Newton).
    """
    lam = eigenvalues[eigenvalues.imag >= -1e-9 * np.maximum(1.0, np.abs(eigenvalues))]
    lam = lam[np.argsort(-lam.real, kind="stable")]
    roots, resid = np.zeros(0, dtype=complex), np.zeros(0)
    start = 0
    stop = int(np.sum(lam.real >= window))
    while start < lam.size:
        chunk = lam[start:max(stop, start + 1)]
        s, res, ok = _newton(system, chunk)
        # an eigenvalue whose Newton iterate wanders off was poorly resolved: not trusted
        ok &= np.abs(s - chunk) <= 1e-3 * np.maximum(1.0, np.abs(chunk))
        roots, resid = _merge(roots, resid, _real_if_close(s[ok]), res[ok], tol)
        start = max(stop, start + 1)
        if len(roots) >= want:
            break
        stop = start + max(2 * want, 8)
    return roots, resid


def _real_if_close(s: np.ndarray) -> np.ndarray:
    return np.where(np.abs(s.imag) <= 1e-12 * np.maximum(1.0, np.abs(s)), s.real + 0j, s)


def _settled(roots: np.ndarray, previous, *, count: int, tol: float, static: int) -> bool:
    """Two successive discretisations agree: the same `count` rightmost refined roots (to
    `tol`), the same unstable count, and that count has the parity the sign of the
    characteristic function at s = 0 requires (`static`, 0 if unknown)."""
    if previous is None or min(roots.size, previous.size) < count:
        return False
    same = np.allclose(roots[:count], previous[:count], rtol=tol, atol=tol)
    unstable = _unstable(roots)
    parity = static == 0 or (unstable % 2 == 1) == (static < 0)
    return bool(same and unstable == _unstable(previous) and parity)


def _unstable(roots: np.ndarray) -> int:
    return int(sum(1 if r.imag == 0 else 2 for r in roots if r.real > 0))


def rightmost_roots(system, *, tau: float | None = None,
                    count: int = 6, n_initial: int | None = None, n_max: int = 800,
                    tol: float = 1e-9, reduced: bool = True, bands=(),
                    max_axis_seeds: int = 50_000) -> SpectrumResult:
    """Rightmost characteristic roots by spectral collocation plus Newton refinement.

    Parameters
    ----------
    system : DelaySystem, Plant or an adapter carrying one (a ``VehicleModel``)
        The delay system (a plant with one active channel is converted with
        :func:`one_channel_delay_system`).
    tau : float, optional
        Delay, s (default: the system's own).
    count : int
        How many of the rightmost distinct roots to return (at least every root with
        Re s >= 0 is always kept).
    n_initial : int, optional
        First N (default from the largest natural frequency and tau).
    n_max : int
        Largest N tried.
    tol : float
        Relative agreement of the refined roots between two successive N.
    reduced : bool
        Discretise only the delayed output (see :func:`generator_matrix`).
    bands : sequence of (float, float)
        Frequency bands (rad/s) in which to look also for roots near the imaginary axis,
        from the fixed point ``s = (Log h(s) + 2 pi i j) / tau`` (rank-one delayed term
        only): where the loop gain exceeds one, a long delay puts about
        ``band width * tau / pi`` roots just right of the axis, more than collocation
        with `n_max` intervals resolves.
    max_axis_seeds : int
        Largest number of such starting points; if the bands need more, the result is
        not `converged`.

    Returns
    -------
    SpectrumResult

    Raises
    ------
    ParameterError
        For a negative delay or bad options.

    Examples
    --------
    >>> from tdsuspension.paper import VehicleModel
    >>> r = rightmost_roots(VehicleModel().with_feedback(g=18815.15, tau=0.868))
    >>> r.stable, r.converged
    (True, True)
    """
    if not isinstance(system, DelaySystem):
        system = one_channel_delay_system(as_plant(system, argument="system"))
    if tau is not None:
        system = system.with_delay(check_real("tau", tau, nonnegative=True))
    count = check_real("count", count, integer=True, low=1)
    n_max = check_real("n_max", n_max, integer=True, low=4)
    if n_initial is not None:
        n_initial = check_real("n_initial", n_initial, integer=True, low=2)
    tol = check_real("tol", tol, positive=True)
    reduced = check_flag("reduced", reduced)
    max_axis_seeds = check_real("max_axis_seeds", max_axis_seeds, integer=True, low=0)
    bands = [(check_real("bands", lo, nonnegative=True), check_real("bands", hi, nonnegative=True))
             for lo, hi in bands]
    static = _static_sign(system)
    result = None
    if system.tau == 0.0 or not np.any(system.delayed_matrix) or _negligible_delay(system):
        # no delay, or no delayed term (g = 0), or a delay far shorter than every time
        # scale of the loop (see _negligible_delay): Newton on the full delayed equation
        # from the eigenvalues of A + A_tau (collocation would need N ~ 1/(R tau))
        lam = np.linalg.eigvals(system.A + system.delayed_matrix)
        lam = lam[np.argsort(-lam.real, kind="stable")]
        roots, res = _refined_set(system, lam, -np.inf, tol, want=count)
        if roots.size:
            unstable = _unstable(roots)
            result = (roots, res, unstable, 0, True, lam)
    if result is None:
        result = _collocation(system, lambda n: generator_matrix(system, n, reduced=reduced), count=count,
                              n_start=n_initial or _initial_n(system), n_max=n_max, tol=tol, static=static)
    roots, res, unstable, n, converged, lam = result
    seeds = np.zeros(0, dtype=complex)
    if bands and system.tau > 0 and np.any(system.delayed_matrix):
        seeds, complete = _axis_seeds(system, bands, max_seeds=max_axis_seeds)
        if seeds.size:
            s, r, ok = _newton(system, seeds)
            s = _real_if_close(s[ok])
            keep = s.imag >= 0
            roots, res = _merge(roots, res, s[keep], r[ok][keep], tol)
            more = _unstable(roots)
            # roots found only from the seeds: the collocation had not resolved them
            converged = converged and complete and more == unstable
            unstable = more
    keep = max(count, int(np.sum(roots.real >= 0)))
    if static and ((unstable % 2 == 1) != (static < 0)):
        converged = False
    return SpectrumResult(roots=roots[:keep], residuals=res[:keep], unstable_count=unstable,
                          discretisation=n, converged=converged, raw_eigenvalues=lam,
                          tau=system.tau, static_sign=static, axis_seeds=int(seeds.size))


def _collocation(system, generator, *, count, n_start, n_max, tol, static):
    """Grow N from `n_start` until two refined root sets agree (or `n_max`); `generator(N)`
    is the discretised infinitesimal generator."""
    n = n_start
    previous = None
    while True:
        lam = np.linalg.eigvals(generator(n))
        lam = lam[np.argsort(-lam.real, kind="stable")]
        # refine a window somewhat wider than the `count` rightmost eigenvalues
        k = min(len(lam) - 1, 3 * count + 4)
        window = min(lam[k].real, 0.0)
        roots, res = _refined_set(system, lam, window, tol, want=count)
        # converged: both discretisations resolve at least `count` roots (a retarded loop
        # has infinitely many), agree on them and on the unstable count, and that count
        # has the parity the sign of det(-(A + A_tau)) requires
        if _settled(roots, previous, count=count, tol=tol, static=static):
            converged = True
            break
        if n >= n_max:
            converged = False
            break
        previous = roots
        n = min(n_max, int(math.ceil(1.5 * n)))
    if roots.size == 0:
        # nothing survived Newton (N too small for this delay): report the raw
        # eigenvalues, unrefined, and say so
        roots = lam[lam.imag >= 0][:count]
        res, converged = backward_error(system, roots), False
    return roots, res, _unstable(roots), n, converged, lam


def spectral_abscissa_grid(plant, g, tau) -> np.ndarray:
    """Spectral abscissa of a one-channel loop on a (g, tau) grid, batched (for charts).

    Parameters
    ----------
    plant : Plant or an adapter carrying one (a ``VehicleModel``)
        Vehicle and its one active delayed channel (that channel's own gain and delay are
        ignored).
    g : array_like, shape (ng,)
        Gains of the channel (N/m, N s/m for a velocity sensor).
    tau : array_like, shape (nt,)
        Delays, s (>= 0).

    Returns
    -------
    ndarray, shape (ng, nt)
        ``max Re s`` of the Newton-refined rightmost eigenvalues, 1/s.

    Notes
    -----
    One discretisation per gain and delay (the first N of :func:`rightmost_roots`, rounded
    up to a multiple of 8 so that gains share stacked eigenvalue calls; no convergence loop)
    and four Newton steps on ``det Z(s)`` for the three rightmost eigenvalues: a display
    quantity; use :func:`rightmost_roots` for a checked value.
    """
    g = np.atleast_1d(check_array("g", g)).ravel()
    tau = np.atleast_1d(check_array("tau", tau)).ravel()
    if np.any(tau < 0):
        raise ParameterError(f"tau = {float(tau[tau < 0][0])!r} is not allowed: delays must be >= 0")
    system = one_channel_delay_system(plant)
    _, _, column, sensor = _one_channel(plant)
    out = np.empty((g.size, tau.size))
    base_b = column[:, None]
    c = sensor[:, None]
    for j, t in enumerate(tau):
        mats = []
        for gi in g:
            sys = DelaySystem(A=system.A, B=gi * base_b, C=c, tau=float(t))
            if t == 0.0:
                mats.append(sys.A + sys.delayed_matrix)
            else:
                mats.append((sys, _initial_n(sys)))
        if t == 0.0:
            lam = np.linalg.eigvals(np.stack(mats))
        else:
            # gains grouped by their first N rounded up to a multiple of 8: one stacked
            # eigenvalue call per group (the cost grows as N^3, so the small-|g| majority
            # is not computed at the largest N)
            sizes = np.array([-(-m[1] // 8) * 8 for m in mats])
            parts = {}
            for n in np.unique(sizes):
                idx = np.flatnonzero(sizes == n)
                parts[int(n)] = (idx, np.linalg.eigvals(
                    np.stack([generator_matrix(mats[i][0], int(n)) for i in idx])))
            width = max(part.shape[1] for _, part in parts.values())
            lam = np.full((len(mats), width), complex(-np.inf, 0.0))   # padding sorts last
            for idx, part in parts.values():
                lam[idx, :part.shape[1]] = part
        # Newton-refine the three rightmost eigenvalues of each matrix on det Z
        order = np.argsort(-lam.real, axis=1)[:, :3]
        cand = np.take_along_axis(lam, order, axis=1)
        refined = _newton_batch(system.channels, g, float(t), cand)
        out[:, j] = np.max(refined.real, axis=1)
    return out


def _newton_batch(channel: ChannelSystem, g: np.ndarray, tau: float, s: np.ndarray,
                  iterations: int = 4) -> np.ndarray:
    """A few Newton steps on det Z(s) of a one-channel loop for arrays of gains (rows) and roots."""
    at_delay = channel.with_values(delays=[tau])
    gains = g[:, None, None]
    s = s.copy()
    for _ in range(iterations):
        z, dz = at_delay.characteristic_matrix(s, gains=gains)
        try:
            step = 1.0 / np.trace(np.linalg.solve(z, dz), axis1=-2, axis2=-1)
        except np.linalg.LinAlgError:
            break
        step = np.where(np.isfinite(step), step, 0.0)
        s = s - step
    return s
