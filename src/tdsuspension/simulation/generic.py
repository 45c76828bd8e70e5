"""The generic batched kernel's driver: any linear system with several delayed channels.

``X' = A X + sum_j b_j f_j + E_in u(t)``,
``f_j = device_j(limit_j(g_j y_j(t - tau_j) + k_j . X + kr_j . u))``, ``y_j = c_j . X``;
outputs ``Y = C X + D f + F_in u``. The road input ``u`` (its value and
rates at the nodes) is known in advance, so its contribution to every step and to the
measured signals' rates is formed once, outside the compiled loop (see
``docs/simulation.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from .discretisation import _HERMITE_BASES, discretise
from .kernel_generic import LoopArrays, Particles, RoadParts, RunSetting
from .kernels import PARALLEL_PARTICLES, _kernel

__all__ = ["LinearLoop", "GenericRun", "run_loop"]

@dataclass(frozen=True, eq=False)
class LinearLoop:
    """A linear system with delayed channels, discretised for one step and hold.

    Parameters
    ----------
    A : ndarray, shape (n, n)
    B : ndarray, shape (n, K)
        Force column of each channel (its actuator's column).
    E : ndarray, shape (n, m)
        Road input columns (a column per contact's displacement, then per contact's rate
        where the plant has a damper to the road).
    sensors : ndarray, shape (K, n)
        ``y_j = sensors[j] . X``.
    out_c : ndarray, shape (O, n)
    out_d : ndarray, shape (O, K)
    out_e : ndarray, shape (O, m)
        Output rows: ``Y = out_c X + out_d f + out_e u``.
    dt : float
        Step, s.
    hold : {"linear", "cubic"}
    feedback : ndarray, shape (K, n), optional
        Instantaneous state feedback ``k_j`` inside channel j's limiter (default none; a
        feedback outside any limiter belongs folded into `A`).
    road_feedback : ndarray, shape (K, m), optional
        Instantaneous road feedback ``kr_j`` inside channel j's limiter.
    device_velocity : ndarray, shape (K, n), optional
        Rows ``u_j``: the power channel j's force puts into the system is ``f_j (u_j . X)``
        (read only for a dissipative-only channel, see :func:`run_loop`).
    """

    A: np.ndarray
    B: np.ndarray
    E: np.ndarray
    sensors: np.ndarray
    out_c: np.ndarray
    out_d: np.ndarray
    out_e: np.ndarray
    dt: float
    hold: str = "linear"
    feedback: np.ndarray | None = None
    road_feedback: np.ndarray | None = None
    device_velocity: np.ndarray | None = None

    def __post_init__(self) -> None:
        for name in ("A", "B", "E", "sensors", "out_c", "out_d", "out_e"):
            object.__setattr__(self, name, np.ascontiguousarray(getattr(self, name), dtype=float))
        k, n, m = self.B.shape[1], self.A.shape[0], self.E.shape[1]
        for name, shape in (("feedback", (k, n)), ("road_feedback", (k, m)), ("device_velocity", (k, n))):
            value = getattr(self, name)
            object.__setattr__(self, name, np.zeros(shape) if value is None
                               else np.ascontiguousarray(np.broadcast_to(value, shape), dtype=float))
        d = discretise(self.A, self.B, self.E, self.dt, hold=self.hold)
        k = self.B.shape[1]
        object.__setattr__(self, "discretisation", d)
        cols = lambda m, sl: np.ascontiguousarray(m[:, sl])  # noqa: E731
        force, road = slice(0, k), slice(k, None)
        object.__setattr__(self, "_force", tuple(cols(m, force) for m in (d.Gamma0, d.Gamma1, d.Gamma0_dot,
                                                                          d.Gamma1_dot)))
        object.__setattr__(self, "_road", tuple(cols(m, road) for m in (d.Gamma0, d.Gamma1, d.Gamma0_dot,
                                                                         d.Gamma1_dot)))
        c = self.sensors
        ca = c @ self.A
        object.__setattr__(self, "_sens", (np.ascontiguousarray(c), np.ascontiguousarray(ca),
                                           np.ascontiguousarray(ca @ self.A)))
        object.__setattr__(self, "_cb", (np.ascontiguousarray(c @ self.B), np.ascontiguousarray(ca @ self.B)))
        object.__setattr__(self, "_coupling", self._coupling_rows())

    def _coupling_rows(self):
        """``rows`` (K, 6, n) and ``dep`` (2, 6, K, K, 2) of :func:`~.kernels._coupled_forces`.

        A row ``r`` of channel j takes the value ``rows[j, r] . X_new`` plus a direct term in
        the new forces (``ydot = c A X + c B f + ...``, ``yddot = c A^2 X + c A B f + c B fdot
        + ...``, ``kdot = k A X + k B f + ...``); with ``X_new = q + Gamma1 f + Gamma1_dot
        fdot`` its derivatives by ``f_l`` (last index 0) and ``fdot_l`` (1) are ``dep[1]``,
        and at node 0 (``X(0)`` given) the direct terms alone, ``dep[0]``.
        """
        k = self.B.shape[1]
        c, ca, caa = self._sens
        kx = self.feedback
        rows = np.ascontiguousarray(np.stack([c, ca, caa, kx, kx @ self.A, self.device_velocity], axis=1))
        direct = np.zeros((6, k, k, 2))
        cb, cab = self._cb
        direct[1, :, :, 0] = cb
        direct[2, :, :, 0] = cab
        direct[2, :, :, 1] = cb
        direct[4, :, :, 0] = kx @ self.B
        _, g1, _, d1 = self._force
        dep = np.empty((2, 6, k, k, 2))
        dep[0] = direct
        dep[1] = direct
        dep[1, :, :, :, 0] += np.einsum("jri,il->rjl", rows, g1)
        dep[1, :, :, :, 1] += np.einsum("jri,il->rjl", rows, d1)
        return rows, np.ascontiguousarray(dep)

    @property
    def has_channel_feedback(self) -> bool:
        """True if some channel has an instantaneous feedback inside its limiter."""
        return bool(np.any(self.feedback) or np.any(self.road_feedback))

    @property
    def n_states(self) -> int:
        return self.A.shape[0]

    @property
    def n_channels(self) -> int:
        return self.B.shape[1]

    def road_term(self, u: np.ndarray, u_rate: np.ndarray | None) -> np.ndarray:
        """``Gamma0 u_k + Gamma1 u_k+1 (+ rate terms)`` for every step, shape (N, n)."""
        g0, g1, d0, d1 = self._road
        term = u[:-1] @ g0.T + u[1:] @ g1.T
        if self.hold == "cubic":
            term += u_rate[:-1] @ d0.T + u_rate[1:] @ d1.T
        return np.ascontiguousarray(term)

    def signal_road_parts(self, u, u_rate, u_rate2):
        """The road's part of ``y_j``, ``ydot_j``, ``yddot_j`` at the nodes, each (N + 1, K):
        ``0``, ``c E u``, ``c A E u + c E udot``."""
        c, ca, _ = self._sens
        ce, cae = c @ self.E, ca @ self.E
        n = u.shape[0]
        y = np.zeros((n, self.n_channels))
        yd = np.ascontiguousarray(u @ ce.T)
        ydd = np.zeros((n, self.n_channels))
        if self.hold == "cubic":
            ydd = np.ascontiguousarray(u @ cae.T + u_rate @ ce.T)
        return y, yd, ydd

    def feedback_road_parts(self, u, u_rate):
        """The road's part of each channel's instantaneous feedback and of its rate at the
        nodes, shape (N + 1, 2, K): ``kr_j . u`` and ``k_j . E u + kr_j . udot`` (the rate
        only with `u_rate`, which the cubic hold needs)."""
        out = np.zeros((u.shape[0], 2, self.n_channels))
        out[:, 0] = u @ self.road_feedback.T
        if u_rate is not None:
            out[:, 1] = u @ (self.feedback @ self.E).T + u_rate @ self.road_feedback.T
        return out


@dataclass(frozen=True, eq=False)
class GenericRun:
    """What the generic kernel gives: states (P, n_save, n) or None, outputs (P, O, n_save),
    the node where each particle diverged (-1: never)."""

    states: np.ndarray | None
    outputs: np.ndarray
    diverged: np.ndarray


def _prepare_channels(loop: LinearLoop, gains: np.ndarray, delays: np.ndarray):
    """Lags (K, P), weights (K, 6, P) and jump corrections (K, 3, n, P), channel by channel."""
    k, p = gains.shape
    n = loop.n_states
    d = loop.discretisation
    lags = np.empty((k, p), dtype=np.int64)
    w = np.empty((k, 6, p))
    v = np.empty((k, 6, p))
    jumps = np.empty((k, 3, n, p))
    prepare = _kernel("prepare")
    for j in range(k):
        lj = np.empty(p, dtype=np.int64)
        wj, vj, jj = np.empty((p, 6)), np.empty((p, 6)), np.empty((p, 3, n))
        b = np.ascontiguousarray(loop.B[:, j])
        prepare(np.ascontiguousarray(delays[j]), np.ascontiguousarray(gains[j]), float(loop.dt),
                _HERMITE_BASES[loop.hold], np.ascontiguousarray(d.A), b,
                np.ascontiguousarray(d.Gamma1[:, j]), np.ascontiguousarray(d.Gamma1_dot[:, j]), True,
                lj, wj, vj, jj)
        lags[j], w[j], v[j], jumps[j] = lj, wj.T, vj.T, jj.transpose(1, 2, 0)
    return lags, w, v, jumps


def run_loop(loop: LinearLoop, *, gains, delays, road_term, signal_road, out_road, limit: float,
             force_limits=None, dissipative=None, feedback_road=None, history=None, x_init=None,
             save_every: int = 1, keep_states: bool = True) -> GenericRun:
    """Run the generic kernel for a batch of particles.

    Parameters
    ----------
    loop : LinearLoop
    gains, delays : ndarray, shape (K, P)
        Each channel's gain and delay (s) per particle, any ``tau >= 0`` (a delay shorter
        than the step makes the step implicit, solved exactly: see ``docs/simulation.md``).
    road_term : ndarray, shape (N, n)
        :meth:`LinearLoop.road_term`.
    signal_road : tuple of three ndarray, shape (N + 1, K)
        :meth:`LinearLoop.signal_road_parts`.
    out_road : ndarray, shape (N + 1, O)
        The road's part of every output at the nodes.
    limit : float
        The safety net's bound on every state component.
    force_limits : ndarray, shape (K,), optional
        Saturation ``|f_j| <= force_limits[j]`` of the delayed force and the channel's
        instantaneous feedback together (default none).
    dissipative : ndarray of bool, shape (K,), optional
        Channels whose device may only dissipate: its force is zero at a node where it
        would put power in, ``f_j (u_j . X) > 0`` (``LinearLoop.device_velocity``).
    feedback_road : ndarray, shape (N + 1, 2, K), optional
        :meth:`LinearLoop.feedback_road_parts`; needed with a channel feedback.
    history : ndarray, shape (K, 3, offset + 1), optional
        Each channel's ``(y, ydot, yddot)`` at the history nodes ``-offset .. 0`` (the last
        column: the left limits at t = 0); default rest.
    x_init : ndarray, shape (n,), optional
        ``X(0)`` (default zero).
    save_every : int
    keep_states : bool

    Returns
    -------
    GenericRun
    """
    gains = np.ascontiguousarray(gains, dtype=float)
    delays = np.ascontiguousarray(delays, dtype=float)
    k, p = gains.shape
    n = loop.n_states
    lags, w, v, jumps = _prepare_channels(loop, gains, delays)
    offset = int(lags.max()) + 1 if p else 1
    if history is None:
        history = np.zeros((k, 3, offset + 1))
    elif history.shape[2] != offset + 1:
        raise ParameterError(f"history has {history.shape[2]} nodes, which is not allowed: must have {offset + 1}")
    x_init = np.zeros(n) if x_init is None else np.ascontiguousarray(x_init, dtype=float)
    limits = np.full(k, math.inf) if force_limits is None else np.asarray(force_limits, dtype=float)
    device = np.zeros(k, dtype=bool) if dissipative is None else np.asarray(dissipative, dtype=bool)
    inst = np.any(loop.feedback != 0.0, axis=1) | np.any(loop.road_feedback != 0.0, axis=1)
    if inst.any() and feedback_road is None:
        raise ParameterError("feedback_road is not allowed to be missing: the loop has a channel feedback "
                             "(pass LinearLoop.feedback_road_parts)")
    rows, dep = loop._coupling
    coupling = (bool(inst.any() or device.any() or np.any((lags == 0) & (gains != 0.0))), inst, device, rows, dep,
                np.ascontiguousarray(feedback_road if inst.any() else np.zeros((1, 2, k)), dtype=float))
    n_steps = road_term.shape[0]
    n_save = n_steps // save_every + 1
    n_out = loop.out_c.shape[0]
    states = np.zeros((p, n_save if keep_states else 0, n))
    outputs = np.zeros((p, n_out, n_save))
    diverged = np.full(p, -1, dtype=np.int64)
    ring_length = 1 << int(offset + 1).bit_length()
    g0, g1, d0, d1 = loop._force
    sens, sens_a, sens_aa = loop._sens
    cb, cab = loop._cb
    y_road, yd_road, ydd_road = signal_road
    if p:
        parallel = p >= PARALLEL_PARTICLES
        kernel = _kernel("parallel_generic" if parallel else "generic")
        arrays = LoopArrays(np.ascontiguousarray(loop.discretisation.Phi), g0, g1, d0, d1, sens, sens_a, sens_aa,
                            cb, cab, loop.out_c, np.ascontiguousarray(loop.out_d))
        road = RoadParts(np.ascontiguousarray(road_term), np.ascontiguousarray(y_road),
                         np.ascontiguousarray(yd_road), np.ascontiguousarray(ydd_road),
                         np.ascontiguousarray(out_road))
        setting = RunSetting(-limits, limits, np.ascontiguousarray(history, dtype=float), x_init, float(limit),
                             loop.hold == "cubic", int(save_every), int(ring_length))
        kernel(arrays, road, Particles(gains, lags, w, v, jumps), setting, states, outputs, diverged, coupling)
    for i in np.flatnonzero(diverged >= 0):     # samples from the divergence on are zero
        first = -(-int(diverged[i]) // save_every)
        outputs[i, :, first:] = 0.0
        if keep_states:
            states[i, first:] = 0.0
    return GenericRun(states=states if keep_states else None, outputs=outputs, diverged=diverged)
