"""The closed loop at ``s = i omega``: one solve per frequency for a batch of gains and
delays (a low-rank update per batch point), and its readings with the exact quasi-static
split where the direct form would cancel."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._validation import check_array
from ..errors import ParameterError
from .inputs import _road_input, _state_gain
from .quasistatic import _DeferredQuasiStatic, _Exact, _QuasiStatic

#: A reading whose terms are this many times larger than its value is taken from the split
#: form (the direct one would lose more than log2 of it in bits; the split costs a second
#: solve, at those frequencies only).
_CANCELLATION = 64.0


@dataclass(frozen=True)
class _Readings:
    """Linear readings of the loop, one per row: ``position . Q + s velocity . Q + force . f
    (+ road . u + s road_rate . u)``, and their exact quasi-static map (:class:`_Exact`)."""

    position: np.ndarray        # (R, n)
    velocity: np.ndarray        # (R, n)
    force: np.ndarray           # (R, n_actuators)
    exact: _Exact
    road: np.ndarray | None = None        # (R, c)
    road_rate: np.ndarray | None = None


@dataclass(frozen=True)
class _Loop:
    """The closed loop at ``s = i omega``, direct: ``Q`` and the actuator forces ``f``; and,
    on demand at some frequencies, split: ``Q = quasi-static + P`` (:class:`_QuasiStatic`).

    :meth:`read` takes each reading from the direct form, and from the split form at the
    frequencies where the direct form's terms are :data:`_CANCELLATION` times larger than
    the reading and the split form's are smaller (low frequencies, where ``Q`` is nearly
    quasi-static; at high ones the quasi-static terms and ``P`` nearly cancel). A linear
    solve's error is normwise, so the terms on ``Q`` and ``P`` are sized by their largest
    entry.
    """

    s: np.ndarray               # (w,)
    q: np.ndarray               # (..., w, n)
    force: np.ndarray           # (..., w, n_actuators)
    du: np.ndarray | None       # (w, c); None: no road (the response to a unit force)
    u: np.ndarray | None        # mask + du
    split: object = field(repr=False)     # frequency indices -> (P, f), (..., k, n), (..., k, n_a)
    quasi_static: _QuasiStatic = field(repr=False)

    def quasi_static_share(self, idx: np.ndarray) -> np.ndarray:
        """``1 - |Q - Q_qs| / |Q|`` (largest entries) at the frequencies `idx`, with the
        quasi-static part ``Q_qs`` of the direct solution's forces, (..., k): near 1 where the
        split form's rest is small."""
        q = self.q[..., idx, :]
        value, _ = self.quasi_static.q_estimate.value(self.s[idx], None if self.du is None else self.du[idx],
                                                      self.force[..., idx, :])
        big = np.max(np.abs(q), axis=-1)
        rest = np.max(np.abs(q - value), axis=-1)
        return 1.0 - rest / np.maximum(big, np.finfo(float).tiny)

    @staticmethod
    def _terms(s, q, f, u, du, r: _Readings, exact: bool):
        """Values and the size of their terms, (..., w, R)."""
        sv = s[:, None]
        big = np.max(np.abs(q), axis=-1, keepdims=True)
        weight = np.sum(np.abs(r.position), axis=1) + np.abs(sv) * np.sum(np.abs(r.velocity), axis=1)
        value = q @ r.position.T + sv * (q @ r.velocity.T) + f @ r.force.T
        size = weight * big + np.abs(f) @ np.abs(r.force).T
        if exact:
            part, bound = r.exact.value(s, du, f)
            value, size = value + part, size + bound
        elif u is not None and r.road is not None:
            value = value + u @ r.road.T + sv * (u @ r.road_rate.T)
            size = size + np.abs(u) @ np.abs(r.road).T + np.abs(sv) * (np.abs(u) @ np.abs(r.road_rate).T)
        return value, size

    def read(self, readings: _Readings) -> np.ndarray:
        """The values of `readings`, shape (..., w, R)."""
        value, size = self._terms(self.s, self.q, self.force, self.u, self.du, readings, False)
        worse = np.any(size > _CANCELLATION * np.maximum(np.abs(value), np.finfo(float).tiny), axis=-1)
        idx = np.flatnonzero(worse.reshape(-1, self.s.size).any(axis=0))
        if idx.size:          # the split form can only help where Q is nearly its quasi-static part
            worse = worse[..., idx] & (self.quasi_static_share(idx) > 0.75)
            idx = idx[worse.reshape(-1, idx.size).any(axis=0)]
        if not idx.size:
            return value
        p, f = self.split(idx)
        du = None if self.du is None else self.du[idx]
        split, split_size = self._terms(self.s[idx], p, f, None, du, readings, True)
        value[..., idx, :] = np.where(split_size < size[..., idx, :], split, value[..., idx, :])
        return value



#: A batch point whose low-rank solution is formed from terms this many times larger than
#: the solution itself is solved again directly (the update would lose log2 of it in bits).
_UPDATE_CANCELLATION = 4.0


def _low_rank_solve(base, rhs, columns, rows, offset, gamma) -> tuple[np.ndarray, np.ndarray]:
    """Solve ``(base - U diag(gamma) V) x = rhs + U diag(gamma) t`` for a batch of `gamma`.

    The batch shares ``base`` (w, N, N), ``rhs`` (w, N), the columns ``U`` (N, J), the rows
    ``V`` (w, J, N) and ``t`` (w, J) or None; only ``gamma`` (..., w, J) varies. With
    ``c = diag(gamma) (V x + t)`` (the channels' forces), ``x = x_0 + Y c`` for
    ``base [x_0, Y] = [rhs, U]``, solved once per frequency, and ``(I - diag(gamma) V Y) c
    = diag(gamma) (V x_0 + t)``, J x J per batch point (Woodbury). Where ``x_0`` and ``Y c``
    are :data:`_UPDATE_CANCELLATION` times larger than ``x`` the update has cancelled and
    that point is solved directly. Returns ``x`` (..., w, N) and ``c`` (..., w, J).
    """
    w, size = rhs.shape
    j = gamma.shape[-1]
    batch = gamma.shape[:-2]
    if j == 0:
        x = np.linalg.solve(base, rhs[..., None])[..., 0]
        return np.broadcast_to(x, (*batch, w, size)).copy(), np.zeros((*batch, w, 0), dtype=complex)
    right = np.concatenate([rhs[..., None], np.broadcast_to(columns, (w, size, j))], axis=-1)
    solution = np.linalg.solve(base, right)
    x0, y = solution[..., 0], solution[..., 1:]                           # (w, N), (w, N, J)
    alpha = np.einsum("wjn,wn->wj", rows, x0)
    if offset is not None:
        alpha = alpha + offset
    beta = rows @ y                                                        # (w, J, J)
    if j == 1:
        c = gamma * alpha / (1.0 - gamma * beta[:, 0])
        yc = y[..., 0] * c
    else:
        system = np.eye(j) - gamma[..., :, None] * beta
        c = np.linalg.solve(system, (gamma * alpha)[..., None])[..., 0]
        yc = (y @ c[..., None])[..., 0]
    x = x0 + yc
    terms = np.max(np.abs(x0), axis=-1) + np.max(np.abs(y) @ np.abs(c)[..., None], axis=(-2, -1)) \
        if j > 1 else np.max(np.abs(x0), axis=-1) + np.max(np.abs(y[..., 0]), axis=-1) * np.abs(c[..., 0])
    bad = terms > _UPDATE_CANCELLATION * np.max(np.abs(x), axis=-1)
    if np.any(bad):
        where = np.nonzero(bad)
        freq = where[-1]
        g = np.broadcast_to(gamma, (*bad.shape, j))[where]                 # (k, J)
        u = np.broadcast_to(columns, (w, size, j))[freq]
        matrix = base[freq] - (u * g[:, None, :]) @ rows[freq]
        vector = rhs[freq] + ((u * g[:, None, :]) @ offset[freq][..., None])[..., 0] if offset is not None \
            else rhs[freq]
        fixed = np.linalg.solve(matrix, vector[..., None])[..., 0]
        x = np.broadcast_to(x, (*bad.shape, size)).copy()
        c = np.broadcast_to(c, (*bad.shape, j)).copy()
        x[where] = fixed
        c[where] = g * (np.einsum("kjn,kn->kj", rows[freq], fixed) + (0.0 if offset is None else offset[freq]))
    return x, c


def _closed_loop(plant, omega, *, gains, delays, speed, track, state_gain, road_gain) -> tuple[_Loop, _QuasiStatic]:
    """The closed loop per unit road displacement (:class:`_Loop`; see
    :func:`~tdsuspension.frequency.transfer_function`) and the plant's :class:`_QuasiStatic`.

    Only the delayed channels' factors ``gamma_j = g_j e^{-s tau_j}`` differ across a batch:
    each form is solved once per frequency and updated per batch point by
    :func:`_low_rank_solve`."""
    k_x, k_r = _state_gain(plant, state_gain, road_gain)
    n_ch = len(plant.channels)
    gains = np.array([c.gain for c in plant.channels]) if gains is None else check_array("gains", gains)
    delays = np.array([c.delay for c in plant.channels]) if delays is None else check_array("delays", delays)
    if gains.shape[-1:] != (n_ch,) or delays.shape[-1:] != (n_ch,):
        raise ParameterError(f"gains and delays are not allowed with shapes {gains.shape} and {delays.shape}: "
                             f"the last axis must be the {n_ch} channel(s)")
    batch = np.broadcast_shapes(gains.shape[:-1], delays.shape[:-1])
    # a channel whose gain is zero across the batch adds nothing: the update is over the others
    on = np.flatnonzero(np.any(np.reshape(gains != 0, (-1, n_ch)), axis=0)) if gains.size else np.arange(0)
    gains, delays, n_ch = gains[..., on], delays[..., on], on.size
    m = plant.matrices
    n, n_a = plant.n_dof, len(plant.actuators)
    s = 1j * omega
    sv, ss = s[:, None], s[:, None, None]
    where = [plant.actuator_names.index(plant.channels[j].actuator) for j in on]
    gamma = (gains[..., None, :] * np.exp(-np.multiply.outer(s, np.ones(n_ch))
                                            * delays[..., None, :]))  # (..., w, J)
    gamma = np.broadcast_to(gamma, (*batch, omega.size, n_ch))
    mask, du = _road_input(plant, omega, speed=speed, track=track)
    u = mask + du                                                     # (w, c)
    qs = _DeferredQuasiStatic(plant, track)
    # each channel's sensor row d_j + s v_j, (w, J, n)
    sensors = m.sensors[on]
    sigma = sensors[:, n:][None] + ss * sensors[:, :n][None] if n_ch else np.zeros((omega.size, 0, n))
    to_actuator = np.zeros((n_ch, n_a))
    to_actuator[np.arange(n_ch), where] = 1.0

    # direct: (M s^2 + C s + K - B (K_d + s K_v) - sum_j gamma_j B_{a_j} sigma_j^T) Q = (K_road + s C_road + B K_r) u
    z0 = m.M * ss**2 + m.C * ss + m.K                                  # (w, n, n)
    kx_s = k_x[:, n:] + ss * k_x[:, :n]                                # (w, a, n)
    rhs = u @ m.K_road.T + sv * (u @ m.C_road.T)
    base = z0
    instantaneous = bool(np.any(k_x) or np.any(k_r))     # its terms are zero otherwise
    if instantaneous:
        rhs = rhs + u @ (m.B @ k_r).T
        base = z0 - m.B @ kx_s
    q, channel_force = _low_rank_solve(base, rhs, m.B[:, where], sigma, None, gamma)
    force = channel_force @ to_actuator
    if instantaneous:
        force = q @ k_x[:, n:].T + sv * (q @ k_x[:, :n].T) + u @ k_r.T + force

    def split(idx):
        """Q = (S_0 + s S_1) u + (W_0 + s W_1) f + P with the quasi-static terms taken out
        exactly: Z_0 P = -s^2 (C S_1 + M S_0) u - s^3 M S_1 u - (s^2 (C W_1 + M W_0) + s^3 M W_1) f."""
        s_k, du_k, u_k = s[idx], du[idx], u[idx]
        sv, sk = s_k[:, None], s_k[:, None, None]
        active = sorted(set(where) | {a for a in range(n_a) if np.any(k_x[a]) or np.any(k_r[a])})
        (s0, s0m), (s1, s1m) = qs.q.road[0], qs.q.road[1]
        static0, static1 = s0m + du_k @ s0.T, s1m + du_k @ s1.T        # S_0 u, S_1 u, (k, n)
        w0, w1 = qs.q.force[0][:, active], qs.q.force[1][:, active]    # (n, a)
        top = -(sv**2) * (static1 @ m.C.T + static0 @ m.M.T) - sv**3 * (static1 @ m.M.T)
        k_a = k_x[active]
        kx_a = kx_s[idx][:, active]                                     # (k, a, n)
        quasi_u = static0 + sv * static1
        sensed_u, _ = qs.sensors.value(s_k, du_k, None)                # (d_j + s v_j) . (S_0 + s S_1) u
        sensed_u = sensed_u[:, on]
        sensed_w = sum(sk**k * f[on][:, active] for k, f in enumerate(qs.sensors.force))   # (k, J, a)
        size = n + len(active)
        # the part without the delayed channels; channel j adds to the row of its actuator
        system = np.zeros((idx.size, size, size), dtype=complex)
        system[:, :n, :n] = z0[idx]
        system[:, :n, n:] = sk**2 * (m.C @ w1 + m.M @ w0) + sk**3 * (m.M @ w1)
        system[:, n:, :n] = -kx_a
        system[:, n:, n:] = np.eye(len(active)) - kx_a @ (w0 + sk * w1)
        right = np.zeros((idx.size, size), dtype=complex)
        right[:, :n] = top
        right[:, n:] = quasi_u @ k_a[:, n:].T + sv * (quasi_u @ k_a[:, :n].T) + u_k @ k_r[active].T
        columns = np.zeros((size, n_ch))
        columns[[n + active.index(a) for a in where], np.arange(n_ch)] = 1.0
        rows = np.concatenate([sigma[idx], sensed_w], axis=-1)         # (k, J, size)
        solution, _ = _low_rank_solve(system, right, columns, rows, sensed_u, gamma[..., idx, :])
        f = np.zeros((*solution.shape[:-1], n_a), dtype=complex)
        f[..., active] = solution[..., n:]
        return solution[..., :n], f

    return _Loop(s=s, q=q, force=force, du=du, u=u, split=split, quasi_static=qs), qs


def _unit_force(plant, s: np.ndarray, actuator: int, qs: _QuasiStatic) -> _Loop:
    """The open plant's response to a unit force of one actuator and no road
    (split: ``Q = (W_0 + s W_1) e_a + P``, ``Z_0 P = -(s^2 (C W_1 + M W_0) + s^3 M W_1) e_a``)."""
    m = plant.matrices
    ss = s[:, None, None]
    z0 = m.M * ss**2 + m.C * ss + m.K
    unit = np.zeros((s.size, len(plant.actuators)), dtype=complex)
    unit[:, actuator] = 1.0
    q = np.linalg.solve(z0, np.broadcast_to(m.B[:, actuator], (s.size, plant.n_dof))[..., None])[..., 0]

    def split(idx):
        w0, w1 = qs.q.force[0][:, actuator], qs.q.force[1][:, actuator]
        sv = s[idx][:, None]
        rest = -(sv**2 * (m.C @ w1 + m.M @ w0) + sv**3 * (m.M @ w1))
        return np.linalg.solve(z0[idx], rest[..., None])[..., 0], unit[idx]

    return _Loop(s=s, q=q, force=unit, du=None, u=None, split=split, quasi_static=qs)

