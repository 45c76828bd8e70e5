"""Delay and gain margins of a plant's delayed loop, two-sided.

The delay margin is the interval of the factor ``s`` (every delay times s, or one delay
alone) that contains ``s = 1`` and keeps the loop asymptotically stable; the gain margin is
the same for a factor on the gains. A bound is where a root reaches the imaginary axis, so
every bound is a point where ``det Z(i w) = 0`` for some ``w >= 0``:

- one factor on one channel j (its gain or its delay): ``Z(s) = Z_j(s) - k g_j e^{-s tau_j}
  b_j c_j(s)^T`` with ``Z_j`` the rest of the loop, so on the axis ``k e^{-i w tau_j} h_j(i w) = 1``
  with ``h_j = g_j c_j^T Z_j^{-1} b_j``: the gain bounds are the real values ``1 / (e^{-i w tau_j}
  h_j)``, the delay bounds ``tau = (arg h_j + 2 pi l) / w`` where ``|h_j(i w)| = 1``;
- a factor on every gain: ``1 / mu`` for the real eigenvalues mu of the m x m matrix
  ``H(i w) = [g_j e^{-i w tau_j} c_i^T Z_0^{-1} b_j]``;
- a factor on every delay: exact for one delay or one common delay (the crossing
  analyses); for two channels delay independence decided exactly and the crossings along
  the ray from the torus's zeros; otherwise the spectral verdict followed along s and
  bisected.

Frequencies are swept on a fine grid up to the bound on the roots of ``Re s >= 0`` and every
sign change is refined (docs/stability.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._deprecation import module_getattr
from ..errors import ParameterError
from ..limits import MAX_DELAY, MAX_GAIN
from .delays import ChannelSystem, argument_principle_count, channel_system

__all__ = ["Margin", "StabilityMargins", "delay_margin", "gain_margin", "delay_independent"]


@dataclass(frozen=True)
class Margin:
    """An interval of a factor on the delays or gains containing 1 with the loop stable.

    Attributes
    ----------
    quantity : {"delay", "gain"}
    scope : str
        ``"all"`` (every active channel scaled) or a channel's name.
    lower, upper : float or None
        The factor's bounds; None where the loop is proven stable without bound. On a side
        named in `unproven` the value is where the search stopped (a limit of
        :mod:`tdsuspension.limits` or the evaluation budget), not a bound: the loop is
        stable up to there and nothing beyond was decided.
    complete : bool
        False if the search stopped on some side before finding the bound.
    method : str
    unproven : tuple of {"lower", "upper"}
        The sides whose value is the end of the search, not a bound (default: the upper
        side where `complete` is False).
    """

    quantity: str
    scope: str
    lower: float | None
    upper: float | None
    complete: bool = True
    method: str = ""
    unproven: tuple = ()

    def __post_init__(self) -> None:
        if not self.complete and not self.unproven:
            object.__setattr__(self, "unproven", ("upper",))
        if self.unproven:
            object.__setattr__(self, "complete", False)

    @property
    def unbounded(self) -> bool:
        """Proven stable without bound on one side."""
        return self.lower is None or self.upper is None

    def to_dict(self) -> dict[str, object]:
        out = {"lower": None if "lower" in self.unproven else self.lower,
               "upper": None if "upper" in self.unproven else self.upper,
               "unbounded": self.unbounded, "complete": self.complete, "method": self.method}
        if self.unproven:
            # stable up to here, undecided beyond: a search limit, not a bound
            out["searched_to"] = {side: getattr(self, side) for side in self.unproven}
        return out

    def show(self) -> str:
        """``[lower, upper]`` for a summary, an unproven side as ``(stable up to X, not searched further)``."""
        def side(name, value, infinite):
            if name in self.unproven:
                return f"(stable up to {value:.6g}, not searched further)"
            return infinite if value is None else f"{value:.6g}"
        return f"[{side('lower', self.lower, '-inf')}, {side('upper', self.upper, 'inf')}]"


@dataclass(frozen=True)
class StabilityMargins:
    """Common and per-channel delay and gain margins (None where the loop is unstable)."""

    delay: Margin | None
    gain: Margin | None
    delay_per_channel: dict
    gain_per_channel: dict

    def to_dict(self) -> dict[str, dict]:
        def one(common, per):
            if common is None:
                return {"lower": None, "upper": None, "unbounded": False, "stable": False}
            out = common.to_dict()
            out["stable"] = True
            out["per_channel"] = {k: v.to_dict() for k, v in per.items()}
            return out
        return {"delay_margin": one(self.delay, self.delay_per_channel),
                "gain_margin": one(self.gain, self.gain_per_channel)}

    def summary(self) -> str:
        if self.delay is None:
            return "  margins: none (the loop is not stable)"

        def show(m):
            return m.show()
        lines = [f"  delay margin (all delays times s): s in {show(self.delay)}",
                 f"  gain margin (all gains times k): k in {show(self.gain)}"]
        for name, m in self.delay_per_channel.items():
            lines.append(f"    {name}: delay factor in {show(m)}, gain factor in {show(self.gain_per_channel[name])}")
        return "\n".join(lines)


# ---------------------------------------------------------------------- frequency data
def _omega_grid(system: ChannelSystem, top: float, points: int = 6000, max_points: int = 200_000) -> np.ndarray:
    """0, a geometric grid up to `top` (rad/s), and a linear one fine enough for the
    delays' phases ``w tau`` (steps of at most 0.2 rad, up to `max_points`)."""
    return _frequency_grid(system.natural_scale(), top, system.tau_max, points=points, max_points=max_points)


def _frequency_grid(scale: float, top: float, tau: float, *, points: int = 6000,
                    max_points: int = 200_000) -> np.ndarray:
    """0, a geometric grid from ``1e-4 scale`` (scale: the plant's natural frequency scale,
    rad/s, at least 1e-2) up to `top`, and a linear one in steps of at most 0.2 rad of the
    delay `tau`'s phase (s), up to `max_points`."""
    low = np.geomspace(max(scale, 1e-2) * 1e-4, top, points)
    parts = [[0.0], low]
    if tau > 0:
        step = max(0.2 / tau, top / max_points)
        parts.append(np.arange(step, top, step))
    return np.unique(np.concatenate(parts))


#: Largest number of matrix entries formed at once by a batch over frequencies (memory).
_BATCH_ENTRIES = 2_000_000


def _loop_matrix(system: ChannelSystem, omega: np.ndarray, *, exclude: int | str | None = None) -> np.ndarray:
    """``H0[k, i, j] = c_i(i w_k)^T Z_rest(i w_k)^{-1} b_j`` (no gains), shape (k, m, m):
    ``Z_rest`` the loop without channel `exclude` (None: the whole loop; ``"all"``: the
    passive vehicle).

    Where the rest is the passive vehicle, from its modes once (``Z^{-1} b = [0 I] (sI -
    A)^{-1} B_x`` with ``A = V diag(lambda) V^{-1}``: O(n m) per frequency), if V is well
    conditioned; otherwise one solve per frequency, in blocks of at most ``_BATCH_ENTRIES``
    matrix entries."""
    omega = np.asarray(omega, dtype=float)
    s = 1j * omega
    keep = np.zeros_like(system.gains) if isinstance(exclude, str) else system.gains.copy()
    if exclude is not None and not isinstance(exclude, str):
        keep[exclude] = 0.0
    if not np.any(keep):
        modal = _modes(system)
        if modal is not None:
            lam, left_d, left_v, right = modal
            out = np.empty((s.size, right.shape[1], right.shape[1]), dtype=complex)
            block = max(1, _BATCH_ENTRIES // lam.size)
            for start in range(0, s.size, block):
                part = s[start:start + block]
                resolvent = 1.0 / (part[:, None] - lam[None, :])                           # (k, 2n)
                out[start:start + block] = (np.einsum("in,kn,nj->kij", left_d, resolvent, right)
                                            + part[:, None, None] * np.einsum("in,kn,nj->kij", left_v, resolvent,
                                                                              right))
            return out
    rest = system.with_values(gains=keep)
    n, m = system.n_dof, system.b.shape[0]
    out = np.empty((s.size, m, m), dtype=complex)
    block = max(1, _BATCH_ENTRIES // (n * n))
    for start in range(0, s.size, block):
        part = s[start:start + block]
        z, _ = rest.characteristic_matrix(part)
        x = np.linalg.solve(z, np.broadcast_to(system.b.T, (part.size,) + system.b.T.shape))   # (k, n, m)
        c = system.d[None, :, :] + part[:, None, None] * system.v[None, :, :]                # (k, m, n)
        out[start:start + block] = np.einsum("kin,knj->kij", c, x)
    return out


def _modes(system: ChannelSystem):
    """The passive vehicle's eigenvalues and the sensor rows and actuator columns in its
    modal basis (cached on `system`), or None where the eigenvector basis is ill conditioned
    or an eigenvalue is 0."""
    if "modes" not in system._cache:
        a, bx, _ = system.with_values(gains=np.zeros_like(system.gains)).state_matrices
        n = system.n_dof
        lam, vec = np.linalg.eig(a)
        result = None
        if np.linalg.cond(vec) < 1e6 and np.min(np.abs(lam)) > 1e-9 * np.max(np.abs(lam)):
            right = np.linalg.solve(vec, bx.astype(complex))                                 # (2n, m)
            positions = vec[n:]                                                              # q = [0 I] X
            result = (lam, system.d @ positions, system.v @ positions, right)
        system._cache["modes"] = result
    return system._cache["modes"]


def _refine(fun, a: float, b: float, fa: float) -> float:
    """The root of `fun` in ``[a, b]`` where it changes sign (Brent's method)."""
    from scipy.optimize import brentq

    fb = fun(b)
    if fa == 0 or fb == 0:
        return a if fa == 0 else b
    if (fa > 0) == (fb > 0):
        return 0.5 * (a + b)
    return float(brentq(fun, a, b, xtol=1e-15 * max(abs(b), 1e-300), rtol=1e-15, maxiter=200))


def _single_channel_h(system: ChannelSystem, j: int, omega: np.ndarray) -> np.ndarray:
    """``h_j(i w) = g_j c_j^T Z_rest^{-1} b_j`` (without the channel's own delay factor)."""
    return system.gains[j] * _loop_matrix(system, np.atleast_1d(omega), exclude=j)[:, j, j]


def _frequency_top(system: ChannelSystem, factor: float) -> float:
    scaled = system.with_values(gains=system.gains * max(factor, 1.0))
    return 1.05 * scaled.root_bound() + 1.0


def _bracket_bounds(values: np.ndarray) -> tuple[float | None, float | None]:
    below = values[values < 1.0]
    above = values[values > 1.0]
    return (float(below.max()) if below.size else None, float(above.min()) if above.size else None)


# ---------------------------------------------------------------------- gain margins
def _bisect_all(fun, a: np.ndarray, b: np.ndarray, iterations: int = 100) -> np.ndarray:
    """Roots of the vectorised real `fun` in the brackets ``[a, b]`` (one sign change each),
    all refined at once to the last bits of w by the Illinois variant of regula falsi
    (a bisection step wherever the secant leaves the bracket or is not finite); ``fun(x,
    index)`` is evaluated only on the brackets `index` not yet converged."""
    a, b = np.array(a, dtype=float), np.array(b, dtype=float)
    if not a.size:
        return a
    every = np.arange(a.size)
    fa, fb = fun(a, every), fun(b, every)
    for _ in range(iterations):
        todo = np.flatnonzero((b - a > 4e-16 * np.abs(b)) & (fa != 0) & (fb != 0))
        if not todo.size:
            break
        at, bt, fat, fbt = a[todo], b[todo], fa[todo], fb[todo]
        with np.errstate(divide="ignore", invalid="ignore"):
            c = bt - fbt * (bt - at) / (fbt - fat)
        c = np.where(~np.isfinite(c) | (c <= at) | (c >= bt), 0.5 * (at + bt), c)
        fc = fun(c, todo)
        # keep the sign change inside [a, b]; halve the value at the end that stays (Illinois)
        same_a = np.sign(fc) == np.sign(fat)
        a[todo] = np.where(same_a, c, at)
        fa[todo] = np.where(same_a, fc, 0.5 * fat)
        b[todo] = np.where(same_a, bt, c)
        fb[todo] = np.where(same_a, 0.5 * fbt, fc)
    return np.where(fa == 0, a, np.where(fb == 0, b, 0.5 * (a + b)))


def _gain_candidates_single(system: ChannelSystem, j: int, k_max: float) -> np.ndarray:
    top = _frequency_top(system, k_max)
    omega = _omega_grid(system, top)

    def k_of(w):
        w = np.atleast_1d(w)
        h = _single_channel_h(system, j, w) * np.exp(-1j * w * system.delays[j])
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            return 1.0 / h

    k = k_of(omega)
    out = [float(k[0].real)] if np.isfinite(k[0]) else []
    im = k.imag
    with np.errstate(divide="ignore", invalid="ignore"):
        # a sign change of Im k through a pole of k (h = 0) is no real gain
        near = np.abs(np.log(np.abs(k[2:]) / np.abs(k[1:-1]))) < np.log(10.0)
    i = np.flatnonzero((np.sign(im[1:-1]) * np.sign(im[2:]) < 0) & near) + 1
    w = _bisect_all(lambda x, _: k_of(x).imag, omega[i], omega[i + 1])
    value = k_of(w) if w.size else np.zeros(0, complex)
    real = np.abs(value.imag) <= 1e-6 * np.abs(value)
    return np.concatenate([out, value.real[real]])


def _gain_candidates_common(system: ChannelSystem, k_max: float) -> np.ndarray:
    active = np.flatnonzero(system.gains != 0)
    top = _frequency_top(system, k_max)
    omega = _omega_grid(system, top)
    def mus(w):
        w = np.atleast_1d(w)
        e = system.gains[None, :] * np.exp(-1j * w[:, None] * system.delays[None, :])
        h = _loop_matrix(system, w, exclude="all")[:, active][:, :, active] * e[:, None, active]
        return np.linalg.eigvals(h)

    mu = mus(omega)
    out = [float(1.0 / m.real) for m in mu[0] if m != 0]
    # follow each eigenvalue branch by nearest neighbour, from omega[1] on
    prev, cur = mu[1:-1], mu[2:]
    order = np.argmin(np.abs(cur[:, None, :] - prev[:, :, None]), axis=2)          # (k, m): branch a -> index
    matched = np.take_along_axis(cur, order, axis=1)
    i, branch = np.nonzero((prev != 0) & (np.sign(prev.imag) * np.sign(matched.imag) < 0))
    if not i.size:
        return np.array(out)
    reference = prev[i, branch]

    def nearest(w, ref):
        vals = mus(w)
        return vals[np.arange(vals.shape[0]), np.argmin(np.abs(vals - ref[:, None]), axis=1)]

    w = _bisect_all(lambda x, index: nearest(x, reference[index]).imag, omega[1:-1][i], omega[2:][i])
    m = nearest(w, 0.5 * (reference + matched[i, branch]))
    keep = (m != 0) & (np.abs(m.imag) <= 1e-6 * np.abs(m))
    return np.concatenate([out, 1.0 / m.real[keep]])


def gain_margin(plant_or_system, *, channel: str | None = None) -> Margin:
    """The interval of the gain factor k (every active gain times k, or `channel`'s alone)
    that contains 1 and keeps the loop stable.

    The gains accepted are ``|k g_j| <= MAX_GAIN``; where the loop is stable up to that
    limit the bound is the limit and ``complete`` is False.
    """
    system = _as_system(plant_or_system)
    gains = np.abs(system.gains[system.gains != 0]) if channel is None else \
        np.abs(system.gains[[_index(system, channel)]])
    if not gains.size or not np.all(gains > 0):
        raise ParameterError(f"channel = {channel!r} is not allowed for a gain margin: its gain is 0"
                             if channel is not None else "a gain margin needs a channel with a nonzero gain")
    k_max = MAX_GAIN / float(gains.max())
    if channel is None and np.count_nonzero(system.gains) > 1:
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            candidates = _gain_candidates_common(system, k_max)
        method = "real eigenvalues of the loop matrix on the imaginary axis"
    else:
        j = _index(system, channel) if channel is not None else int(np.flatnonzero(system.gains)[0])
        candidates = _gain_candidates_single(system, j, k_max)
        method = "real gains putting a root on the imaginary axis"
    candidates = candidates[np.isfinite(candidates)]
    lower, upper, unproven = _within_gain_limit(candidates, k_max)
    return Margin("gain", channel or "all", lower, upper, not unproven, method, unproven)


def _within_gain_limit(candidates: np.ndarray, k_max: float) -> tuple[float, float, tuple]:
    """The bracketing bounds among `candidates`, a side beyond ``+-k_max`` (the gain limit)
    replaced by the limit and named unproven."""
    lower, upper = _bracket_bounds(candidates)
    unproven = []
    if lower is None or lower < -k_max:
        lower = -k_max
        unproven.append("lower")
    if upper is None or upper > k_max:
        upper = k_max
        unproven.append("upper")
    return lower, upper, tuple(unproven)


# ---------------------------------------------------------------------- delay margins
def _delay_bounds_single(system: ChannelSystem, j: int) -> Margin:
    """One channel's delay alone (the others fixed): ``|h_j(i w)| = 1``."""
    tau0 = float(system.delays[j])
    name = system.names[j] if system.names else str(j)
    top = _frequency_top(system, 1.0)
    omega = _omega_grid(system, top)[1:]
    h = _single_channel_h(system, j, omega)
    f = np.abs(h) - 1.0
    crossings = []
    for i in np.flatnonzero(np.sign(f[:-1]) * np.sign(f[1:]) < 0):
        w = _refine(lambda x: float(abs(_single_channel_h(system, j, np.array([x]))[0]) - 1.0),
                    omega[i], omega[i + 1], f[i])
        crossings.append((w, float(np.angle(_single_channel_h(system, j, np.array([w]))[0]))))
    # e^{-i w tau} h = 1  <=>  w tau = arg h (mod 2 pi)
    limit = MAX_DELAY
    critical = []
    for w, phase in crossings:
        theta = phase % (2 * math.pi)
        count = int(math.floor((limit * w - theta) / (2 * math.pi))) + 1
        if count > 0:
            critical.append((theta + 2 * math.pi * np.arange(min(count, 1_000_000))) / w)
    taus = np.concatenate(critical) if critical else np.zeros(0)
    method = "delays putting a root on the imaginary axis (|h(i w)| = 1)"
    if tau0 == 0:
        # no factor moves a zero delay: the margin is the whole half-line
        return Margin("delay", name, 0.0, None, True, method + "; the delay is 0")
    below = taus[taus < tau0 * (1 - 1e-12)]
    above = taus[taus > tau0 * (1 + 1e-12)]
    lower = float(below.max()) / tau0 if below.size else 0.0
    if not crossings:
        return Margin("delay", name, lower, None, True, method)
    if not above.size:
        return Margin("delay", name, lower, MAX_DELAY / tau0, False, method + "; no switch below the delay limit",
                      ("upper",))
    return Margin("delay", name, lower, float(above.min()) / tau0, True, method)


def _argument_stable(system: ChannelSystem) -> bool:
    count = argument_principle_count(system)
    return count.count == 0 and not count.on_axis


def delay_independent(system: ChannelSystem, *, points: int = 4000) -> bool:
    """True if no delays put a root of the loop on the imaginary axis (then a loop stable
    at its delays is stable at every set of delays >= 0).

    Decided exactly by :func:`~tdsuspension.stability.torus.torus_test` for one or two active
    channels; otherwise a sufficient condition (False: not shown): the passive loop is
    stable and ``||H(i w)||_2 < 1`` at every frequency up to the root bound, with
    ``H = [g_j c_i^T Z_0^{-1} b_j]`` (then ``det(I - H diag(e^{-i w tau_j})) != 0`` for all
    delays, since that diagonal is unitary)."""
    from .torus import torus_test

    exact = torus_test(system).independent
    if exact is not None:
        return exact
    return _small_gain(system, points=points)


def _small_gain(system: ChannelSystem, *, points: int = 4000) -> bool:
    active = np.flatnonzero(system.gains != 0)
    passive = system.with_values(gains=np.zeros_like(system.gains))
    if not _argument_stable(passive):
        return False
    omega = np.concatenate([np.linspace(0.0, _frequency_top(system, 1.0), points), _omega_grid(system, 1.0)])
    h = _loop_matrix(system, omega, exclude="all")[:, active][:, :, active] * system.gains[None, None, active]
    return bool(np.max(np.linalg.norm(h, ord=2, axis=(1, 2))) < 1.0 - 1e-9)


def _delay_bounds_common_scan(system: ChannelSystem, *, max_evaluations: int = 200, plant=None,
                              ray: bool = True) -> Margin:
    """Every delay times s: delay independence first (exact for two channels); for two
    channels the torus's zeros followed along the ray (`ray`); else the argument-principle
    count followed along s (it changes only where a root crosses the axis), bisected at the
    first change either side of 1; a side whose search stops at the delay limit or the
    evaluation budget is unproven (stable up to there)."""
    from .torus import torus_test

    tau0 = system.delays.copy()
    s_max = MAX_DELAY / float(tau0.max())
    method = "argument-principle count along s, bisected at each change"
    if not _argument_stable(system):
        raise ParameterError("the loop is not stable at its delays: it has no delay margin")
    loop = system if plant is None else plant
    torus = torus_test(loop)
    if torus.independent:
        return Margin("delay", "all", 0.0, None, True,
                      "delay-independent: exact torus test (no delays put a root on the imaginary axis)")
    if torus.independent is None and _small_gain(system):
        return Margin("delay", "all", 0.0, None, True, "delay-independent (small-gain bound on the loop matrix)")
    if ray and torus.independent is False and len(torus.channels) == 2 and np.all(tau0[system.gains != 0] > 0):
        def counted(s):
            count = argument_principle_count(system.with_values(delays=tau0 * s))
            return count.count == 0 and not count.on_axis
        on_ray = _delay_bounds_on_ray(system, loop, s_max, counted)
        if on_ray is not None:
            return on_ray
    top = _frequency_top(system, 1.0)
    # two switches in s are at least 2 pi / (w tau_max) apart for a crossing at w <= top
    step = math.pi / (2.0 * top * float(tau0.max()))

    last = {}

    def stable(s):
        count = argument_principle_count(system.with_values(delays=tau0 * s))
        if count.count is None and not count.on_axis:
            # the contour could not be resolved: nothing is decided at s (nor beyond)
            raise _Undecided(s)
        ok = count.count == 0 and not count.on_axis
        if ok:
            last[direction_of(s)] = s
        return ok

    def direction_of(s):
        return "lower" if s < 1.0 else "upper"

    def search(direction):
        s, evaluations = 1.0, 0
        try:
            while evaluations < max_evaluations:
                nxt = s + direction * step
                if direction < 0 and nxt <= 0:
                    return (0.0, True) if stable(0.0) else (_bisect(stable, 0.0, s), True)
                if direction > 0 and nxt >= s_max:
                    return (s_max, False) if stable(s_max) else (_bisect(stable, s_max, s), True)
                evaluations += 1
                if not stable(nxt):
                    return _bisect(stable, nxt, s), True
                s = nxt
        except _Undecided:
            return last.get("lower" if direction < 0 else "upper", 1.0), False
        return s, False

    lower, ok_lo = search(-1)
    upper, ok_up = search(+1)
    unproven = tuple(side for side, ok in (("lower", ok_lo), ("upper", ok_up)) if not ok)
    if unproven:
        method += (f"; stopped before a switch ({max_evaluations} steps of {step:.3g}, the delay limit, or a "
                   "count the argument principle could not resolve)")
    return Margin("delay", "all", lower, upper, not unproven, method, unproven)


def _ray_crossings(system: ChannelSystem, loop, s_max: float, *, points: int = 600) -> np.ndarray:
    """The delay factors ``s in (0, s_max]`` at which two channels' delays ``s tau_j`` put a
    root on the imaginary axis, from the zeros of the torus (docs/stability.md).

    In each frequency interval of :func:`~.torus.torus_frequencies` the zeros ``(z_1, z_2)``
    on the torus form one closed curve (the two roots ``z_2`` of ``c + 2 Re(u z_2) = 0``,
    joined at the interval's ends, and ``z_1 = -A / B``); a crossing on the ray needs
    ``w s tau_1 = theta_1 + 2 pi k`` and ``w s tau_2 = theta_2 (mod 2 pi)``, ``theta_j = -arg
    z_j``: for each k the sign changes of ``wrap(r (theta_1 + 2 pi k) - theta_2)``, ``r =
    tau_2 / tau_1``, along the curve, interpolated."""
    from .torus import torus_frequencies

    active = [int(j) for j in np.flatnonzero(system.gains != 0)]
    t1, t2 = (float(system.delays[j]) for j in active)
    found = []
    for wa, wb in torus_frequencies(loop, active):
        # points clustered at the ends, where the two branches meet like a square root
        w = wa + (wb - wa) * 0.5 * (1.0 - np.cos(np.linspace(0.0, math.pi, points)))
        w = w[w > 0]
        h = _loop_matrix(system, w, exclude="all")[:, active][:, :, active] * system.gains[None, None, active]
        h11, h12, h21, h22 = h[:, 0, 0], h[:, 0, 1], h[:, 1, 0], h[:, 1, 1]
        delta = h11 * h22 - h12 * h21
        c = 1.0 + np.abs(h22) ** 2 - np.abs(h11) ** 2 - np.abs(delta) ** 2
        u = -h22 + np.conj(h11) * delta
        loop_of = lambda x: np.concatenate([x, x[::-1]])  # noqa: E731 - the + branch, then the - branch back
        with np.errstate(divide="ignore", invalid="ignore"):
            spread = np.arccos(np.clip(-c / (2.0 * np.abs(u)), -1.0, 1.0))
            branches = [np.exp(1j * (-np.angle(u) + sign * spread)) for sign in (1.0, -1.0)]
            z2 = np.concatenate([branches[0], branches[1][::-1]])
            z1 = -(1.0 - loop_of(h22) * z2) / (-loop_of(h11) + loop_of(delta) * z2)
        ww = loop_of(w)
        keep = np.isfinite(z1) & np.isfinite(z2)
        ww, z1, z2 = ww[keep], z1[keep], z2[keep]
        if ww.size < 2:
            continue
        th1, th2 = np.unwrap(-np.angle(z1)), np.unwrap(-np.angle(z2))
        ks = np.arange(math.ceil(-th1.max() / (2 * math.pi)),
                       math.floor((s_max * ww.max() * t1 - th1.min()) / (2 * math.pi)) + 1)
        for start in range(0, ks.size, max(1, _BATCH_ENTRIES // ww.size)):
            phase = th1[None, :] + 2 * math.pi * ks[start:start + max(1, _BATCH_ENTRIES // ww.size), None]
            s = phase / (ww[None, :] * t1)
            e = (t2 / t1 * phase - th2[None, :] + math.pi) % (2 * math.pi) - math.pi
            # a sign change, not the wrap's jump
            row, i = np.nonzero((np.sign(e[:, :-1]) != np.sign(e[:, 1:])) & (np.abs(e[:, :-1]) < 1.0)
                                & (np.abs(e[:, 1:]) < 1.0))
            f = e[row, i] / (e[row, i] - e[row, i + 1])
            found.append(s[row, i] + f * (s[row, i + 1] - s[row, i]))
    values = np.concatenate(found) if found else np.zeros(0)
    return np.sort(values[(values > 0) & (values <= s_max)])


def _delay_bounds_on_ray(system: ChannelSystem, loop, s_max: float, stable) -> Margin | None:
    """Two channels: the crossings of :func:`_ray_crossings` nearest 1 either side, each
    checked by the argument principle just inside (stable) and, where the count changes,
    bisected on it; None if a check fails (the caller then scans)."""
    crossings = _ray_crossings(system, loop, s_max)
    method = "crossings of the torus's zeros along the delays' ray, checked by the argument principle"
    below, above = crossings[crossings < 1.0], crossings[crossings > 1.0]
    bounds = {}
    for side, values in (("lower", below[::-1]), ("upper", above)):
        if not values.size:
            continue
        bound = float(values[0])
        inside, outside = 1.0 + (bound - 1.0) * (1.0 - 1e-6), 1.0 + (bound - 1.0) * (1.0 + 1e-6)
        if not stable(inside):
            return None
        bounds[side] = _bisect(stable, outside, inside) if not stable(outside) else bound
    lower = bounds.get("lower", 0.0)
    if "upper" in bounds:
        return Margin("delay", "all", lower, bounds["upper"], True, method)
    return Margin("delay", "all", lower, s_max, False, method + "; no crossing below the delay limit", ("upper",))


class _Undecided(Exception):
    """The argument principle could not count the roots at this delay factor."""


def _bisect(stable, unstable_at: float, stable_at: float, rtol: float = 1e-9) -> float:
    a, b = stable_at, unstable_at
    while abs(b - a) > rtol * max(abs(a), abs(b), 1e-12):
        mid = 0.5 * (a + b)
        if stable(mid):
            a = mid
        else:
            b = mid
    return 0.5 * (a + b)


def delay_margin(plant, *, channel: str | None = None) -> Margin:
    """The interval of the delay factor s (every delay times s, or `channel`'s alone) that
    contains 1 and keeps the loop stable (lower >= 0; upper None where stable for every
    larger delay)."""
    from .equal_delays import analyze_equal_delays

    system = _as_system(plant)
    if channel is not None:
        return _delay_bounds_single(system, _index(system, channel))
    active = np.flatnonzero(system.gains != 0)
    if active.size == 1:
        margin = _delay_bounds_single(system, int(active[0]))
        return Margin("delay", "all", margin.lower, margin.upper, margin.complete, margin.method)
    delays = {float(system.delays[j]) for j in active}
    from .characteristic import exact_characteristic_allowed

    if len(delays) == 1 and not isinstance(plant, ChannelSystem) and exact_characteristic_allowed(plant):
        tau0 = delays.pop()
        exact = analyze_equal_delays(plant, channels=[c.name for c in plant.channels if c.gain != 0])
        for lo, hi in exact.stable_delay_intervals:
            inside = (lo <= tau0 if lo == 0 and exact.stable_at_zero_delay else lo < tau0) and \
                (hi is None or tau0 < hi)
            if inside:
                if tau0 == 0:
                    return Margin("delay", "all", 0.0, None, True, "exact, one common delay")
                return Margin("delay", "all", lo / tau0, None if hi is None else hi / tau0, True,
                              "exact, one common delay")
        raise ParameterError("the loop is not stable at its delays: it has no delay margin")
    return _delay_bounds_common_scan(system, plant=None if isinstance(plant, ChannelSystem) else plant)


def _as_system(plant) -> ChannelSystem:
    return plant if isinstance(plant, ChannelSystem) else channel_system(plant)


def _index(system: ChannelSystem, channel: str) -> int:
    if channel not in system.names:
        raise ParameterError(f"channel = {channel!r} is not allowed: must be one of {', '.join(system.names)}")
    return system.names.index(channel)


__getattr__ = module_getattr(__name__, {"stability_margins": "tdsuspension.stability.analysis:stability_margins"})
