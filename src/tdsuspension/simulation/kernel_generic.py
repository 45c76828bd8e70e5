"""The generic kernel: any number of states and delayed channels, particles innermost
(chunks of :data:`~.kernel_lanes.LANES` particles)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .kernel_lanes import (GENERIC_BLOCK, LANES, SMALL_LANES, _coupled_forces, _coupling_work,  # noqa: F401
                           _lane_intrinsics, _lanes_copy, _lanes_dot, _lanes_dot_onto, _lanes_fill, _lanes_gather,
                           _lanes_hermite, _lanes_outside, _lanes_spread)

class LoopArrays(NamedTuple):
    """The loop's matrices (n states, K channels, O outputs).

    ``phi`` (n, n); ``g0, g1, d0, d1`` (n, K): the channels' force columns of Gamma0,
    Gamma1, Gamma0_dot, Gamma1_dot; ``sens, sens_a, sens_aa`` (K, n): ``c_j``, ``A^T c_j``, ``(A^T)^2 c_j``; ``cb, cab`` (K, K):
    ``c_j . b_l``, ``(A^T c_j) . b_l``; ``out_c`` (O, n), ``out_d`` (O, K)."""

    phi: np.ndarray
    g0: np.ndarray
    g1: np.ndarray
    d0: np.ndarray
    d1: np.ndarray
    sens: np.ndarray
    sens_a: np.ndarray
    sens_aa: np.ndarray
    cb: np.ndarray
    cab: np.ndarray
    out_c: np.ndarray
    out_d: np.ndarray


class RoadParts(NamedTuple):
    """The road's part of the run (N steps).

    ``road_term`` (N, n) of every step; ``y_road,
    yd_road, ydd_road`` (N + 1, K) of ``y_j`` and its rates at the nodes; ``out_road``
    (N + 1, O) of the outputs."""

    road_term: np.ndarray
    y_road: np.ndarray
    yd_road: np.ndarray
    ydd_road: np.ndarray
    out_road: np.ndarray


class Particles(NamedTuple):
    """The particles (P).

    ``gains``, ``lags`` (K, P); ``w, v`` (K, 6, P): interpolation
    weights; ``jumps`` (K, 3, n, P)."""

    gains: np.ndarray
    lags: np.ndarray
    w: np.ndarray
    v: np.ndarray
    jumps: np.ndarray


class RunSetting(NamedTuple):
    """The rest of a run.

    Force limits ``f_lo, f_hi`` (K,), N; ``y_hist`` (K, 3, offset + 1);
    ``x_init`` (n,); the safety net's ``limit``; the hold; ``save_every``; the ring length."""

    f_lo: np.ndarray
    f_hi: np.ndarray
    y_hist: np.ndarray
    x_init: np.ndarray
    limit: float
    cubic: bool
    save_every: int
    ring_length: int


#: ``range`` when interpreted; :func:`~.kernels._kernel` sets it to ``numba.prange``.
_prange = range


def _generic_chunk(p0, p1, loop, road, particles, setting, states, outputs, diverged, coupling):
    """Particles ``p0 .. p1 - 1`` (at most :data:`LANES`) over the whole run; see
    :func:`_generic_batch`."""
    phi, g0, g1, d0, d1, sens, sens_a, sens_aa, cb, cab, out_c, out_d = loop
    road_term, y_road, yd_road, ydd_road, out_road = road
    gains, lags, w, v, jumps = particles
    f_lo, f_hi, y_hist, x_init, limit, cubic, save_every, ring_length = setting
    n = phi.shape[0]
    n_ch = g0.shape[1]
    n_out = out_c.shape[0]
    pc = p1 - p0
    n_steps = road_term.shape[0]
    offset = y_hist.shape[2] - 1
    mask = ring_length - 1
    keep_states = states.shape[1] > 0
    x = np.empty((n, LANES))
    q = np.empty((n, LANES))
    f = np.zeros((n_ch, LANES))
    fd = np.zeros((n_ch, LANES))
    g = np.zeros((n_ch, LANES))
    wl = np.zeros((n_ch, 6, LANES))
    vl = np.zeros((n_ch, 6, LANES))
    jmp = np.zeros((n_ch, 3, n, LANES))
    jump0 = np.zeros((n_ch, 3, LANES))
    passed = np.ones((n_ch, LANES), dtype=np.bool_)
    lag = np.empty((n_ch, LANES), dtype=np.int64)
    ring = np.zeros((n_ch, 3, ring_length, LANES))
    bad = np.empty(LANES)
    div = np.full(LANES, -1, dtype=np.int64)
    at_a = np.empty(LANES, dtype=np.intp)     # flat ring index of each lane's delayed step ends
    at_b = np.empty(LANES, dtype=np.intp)
    ends = np.empty((6, LANES))               # (y, ydot, yddot) at both ends, lanes last
    f_delayed = np.zeros((n_ch, LANES))       # g_j y_j(t - tau_j) and its rate, before the limiter
    fd_delayed = np.zeros((n_ch, LANES))
    rate_stride = ring_length * LANES
    block_y = np.empty((n_out, GENERIC_BLOCK, LANES))
    block_x = np.empty((n if keep_states else 0, GENERIC_BLOCK, LANES))
    work = _coupling_work_(n_ch)
    first_lag = 1 << 62
    last_lag = -1
    for p in range(LANES):
        src = p0 + min(p, pc - 1)        # an inert lane copies the chunk's last lag
        for i in range(n):
            x[i, p] = x_init[i]
        for j in range(n_ch):
            lag[j, p] = lags[j, src]
            first_lag = min(first_lag, lag[j, p])
            last_lag = max(last_lag, lag[j, p])
            if p < pc:
                g[j, p] = gains[j, src]
                for k in range(6):
                    wl[j, k, p] = w[j, k, src]
                    vl[j, k, p] = v[j, k, src]
                for k in range(3):
                    for i in range(n):
                        jmp[j, k, i, p] = jumps[j, k, i, src]
    for j in range(n_ch):                     # history nodes -offset .. -1
        for s in range(offset):
            slot = (s - offset) & mask
            for k in range(3):
                value = y_hist[j, k, s]
                for p in range(LANES):
                    ring[j, k, slot, p] = value
    saved = 0
    block_fill = 0
    save_count = 0
    for node in range(n_steps + 1):
        if node > 0:
            # q = Phi X + Gamma0 f_old (+ Gamma0_dot fdot_old) + road: X_new without f_new
            for i in range(n):
                row = i * LANES
                _lanes_dot(q, row, road_term[node - 1, i], g0, i * n_ch, f, 0, n_ch)
                if cubic:
                    _lanes_dot_onto(q, row, q, row, d0, i * n_ch, fd, 0, n_ch)
                _lanes_dot_onto(q, row, q, row, phi, i * n, x, 0, n)
            if first_lag + 1 <= node <= last_lag + 1:
                # the step over t = tau_j: the force follows the break at t = 0
                for j in range(n_ch):
                    for p in range(LANES):
                        if lag[j, p] + 1 == node and passed[j, p]:
                            for i in range(n):
                                q[i, p] += (jump0[j, 0, p] * jmp[j, 0, i, p] + jump0[j, 1, p] * jmp[j, 1, i, p]
                                            + jump0[j, 2, p] * jmp[j, 2, i, p])
        # the delayed measurements at t_node - tau_j (Hermite on the stored history)
        # (a gather of each lane's step ends into lanes-last rows, then the sums in lanes)
        for j in range(n_ch):
            for p in range(LANES):
                jj = node - lag[j, p] - 1
                base = j * 3 * rate_stride + p
                at_a[p] = base + (jj & mask) * LANES
                at_b[p] = base + ((jj + 1) & mask) * LANES
            for k in range(3):
                _lanes_gather(ends, k * LANES, ring, at_a, 0, k * rate_stride)
                _lanes_gather(ends, (k + 3) * LANES, ring, at_b, 0, k * rate_stride)
            if first_lag <= node <= last_lag:
                for p in range(LANES):
                    if node == lag[j, p]:    # t_node - tau <= 0: the history side of a break at t = 0
                        for k in range(3):
                            ends[k + 3, p] = y_hist[j, k, offset]
            _lanes_hermite(f_delayed, j * LANES, g, j * LANES, wl, j * 6 * LANES, ends, 0)
            if cubic:
                _lanes_hermite(fd_delayed, j * LANES, g, j * LANES, vl, j * 6 * LANES, ends, 0)
        for j in range(n_ch):
            lo = f_lo[j]
            hi = f_hi[j]
            for p in range(LANES):
                fv = f_delayed[j, p]
                fdv = fd_delayed[j, p]
                ok = True
                if fv > hi:           # a saturated force is constant: its rate is zero
                    fv = hi
                    fdv = 0.0
                    ok = False
                elif fv < lo:
                    fv = lo
                    fdv = 0.0
                    ok = False
                f[j, p] = fv
                fd[j, p] = fdv
                passed[j, p] = ok
        if coupling[0]:
            _coupled_forces_(node, pc, x, q, ring, lag, g, wl, vl, y_hist, y_road, yd_road, ydd_road, f_lo, f_hi,
                             cubic, coupling, work, f, fd, passed)
        if node > 0:
            for i in range(n):
                row = i * LANES
                _lanes_dot_onto(x, row, q, row, g1, i * n_ch, f, 0, n_ch)
                if cubic:
                    _lanes_dot_onto(x, row, x, row, d1, i * n_ch, fd, 0, n_ch)
        # the safety net: a particle that leaves the bound is stopped (state and gains zeroed)
        if _lanes_outside(bad, x, n, limit):
            for p in range(LANES):
                if bad[p] == 0.0:
                    continue
                if div[p] < 0:
                    div[p] = node
                for i in range(n):
                    x[i, p] = 0.0
                for j in range(n_ch):
                    g[j, p] = 0.0
                    f[j, p] = 0.0
                    fd[j, p] = 0.0
                    for k in range(3):
                        for i in range(n):
                            jmp[j, k, i, p] = 0.0
        # the measured signals and their rates at the new node, into the ring
        slot = node & mask
        for j in range(n_ch):
            r0 = ((j * 3 + 0) * ring_length + slot) * LANES     # ring[j, k, slot, :]
            r1 = ((j * 3 + 1) * ring_length + slot) * LANES
            r2 = ((j * 3 + 2) * ring_length + slot) * LANES
            _lanes_dot(ring, r0, y_road[node, j], sens, j * n, x, 0, n)
            _lanes_dot(ring, r1, yd_road[node, j], sens_a, j * n, x, 0, n)
            _lanes_dot_onto(ring, r1, ring, r1, cb, j * n_ch, f, 0, n_ch)
            if cubic:
                _lanes_dot(ring, r2, ydd_road[node, j], sens_aa, j * n, x, 0, n)
                _lanes_dot_onto(ring, r2, ring, r2, cab, j * n_ch, f, 0, n_ch)
                _lanes_dot_onto(ring, r2, ring, r2, cb, j * n_ch, fd, 0, n_ch)
            else:
                _lanes_fill(ring, r2, ydd_road[node, j])
        if node == 0:
            for j in range(n_ch):
                for k in range(3):
                    for p in range(LANES):
                        jump0[j, k, p] = ring[j, k, 0, p] - y_hist[j, k, offset]
                if not cubic:
                    for p in range(LANES):
                        jump0[j, 2, p] = 0.0
        if save_count == 0:
            for o in range(n_out):
                row = (o * GENERIC_BLOCK + block_fill) * LANES      # block_y[o, block_fill, :]
                _lanes_dot(block_y, row, out_road[node, o], out_c, o * n, x, 0, n)
                _lanes_dot_onto(block_y, row, block_y, row, out_d, o * n_ch, f, 0, n_ch)
            if keep_states:
                for i in range(n):
                    _lanes_copy(block_x, (i * GENERIC_BLOCK + block_fill) * LANES, x, i * LANES)
            block_fill += 1
            if block_fill == GENERIC_BLOCK or node + save_every > n_steps:
                # one lane vector in, one scalar store per particle: left to itself, LLVM
                # vectorises this transpose into gathers (and scatters), which cost more than
                # all the stepping where the gather-data-sampling mitigation is active
                n_save = outputs.shape[2]
                for o in range(n_out):
                    base = (p0 * n_out + o) * n_save + saved
                    for s in range(block_fill):
                        _lanes_spread(outputs, base + s, n_out * n_save, block_y,
                                      (o * GENERIC_BLOCK + s) * LANES, pc)
                if keep_states:
                    n_kept = states.shape[1]
                    for s in range(block_fill):
                        for i in range(n):
                            _lanes_spread(states, (p0 * n_kept + saved + s) * n + i, n_kept * n, block_x,
                                          (i * GENERIC_BLOCK + s) * LANES, pc)
                saved += block_fill
                block_fill = 0
        save_count += 1
        if save_count == save_every:
            save_count = 0
    for p in range(pc):
        diverged[p0 + p] = div[p]


def _generic_batch(loop, road, particles, setting, states, outputs, diverged, coupling):
    """Every particle, :data:`LANES` at a time (a chunk's particles run side by side), and
    the last :data:`SMALL_LANES` or fewer in one chunk of the small build.

    The typed records :class:`LoopArrays` (`loop`), :class:`RoadParts` (`road`),
    :class:`Particles` (`particles`) and :class:`RunSetting` (`setting`) give the run's data
    (n states, K channels, P particles, N steps, O outputs); ``states`` (P, n_save, n) or
    (P, 0, n); ``outputs`` (P, O, n_save); ``diverged`` (P,): the node where a particle left
    ``limit``, or -1;
    ``coupling``: ``(active, inst (K,), dissipative (K,), rows (K, 6, n), dep (2, 6, K, K, 2),
    inst_road (N + 1, 2, K))`` of :func:`_coupled_forces` (``active`` False: every force is
    explicit and the tuple is not read further).
    """
    start, stop = 0, particles.gains.shape[1]
    while stop - start > SMALL_LANES:
        end = min(start + LANES, stop)
        _generic_chunk_(start, end, loop, road, particles, setting, states, outputs, diverged, coupling)
        start = end
    if start < stop:
        _generic_chunk_small_(start, stop, loop, road, particles, setting, states, outputs, diverged, coupling)
    return 0


def _parallel_generic_batch(threads, loop, road, particles, setting, states, outputs, diverged, coupling):
    """:func:`_generic_batch` with the particles shared among numba's threads.

    One share per thread, in units of :data:`SMALL_LANES` particles as equal as they go (40
    particles on 2 threads: 8 + 8 + 4 lanes each, not 3 and 2 chunks of 8). Each lane's
    arithmetic is its own, so the numbers do not depend on the shares or the chunk widths.
    `threads`: numba's thread count (an argument: a compiled ``numba.get_num_threads`` would
    keep the function out of the on-disk cache). The chunk loop is written out here as in
    :func:`_generic_batch`, not shared through a compiled helper: numba optimises a linked
    callee again inside each caller, and the helper doubled the cold compile time.
    """
    p_total = particles.gains.shape[1]
    units = (p_total + SMALL_LANES - 1) // SMALL_LANES
    shares = max(1, min(threads, units))
    for t in _prange(shares):
        start = min(t * units // shares * SMALL_LANES, p_total)
        stop = min((t + 1) * units // shares * SMALL_LANES, p_total)
        while stop - start > SMALL_LANES:
            end = min(start + LANES, stop)
            _generic_chunk_(start, end, loop, road, particles, setting, states, outputs, diverged, coupling)
            start = end
        if start < stop:
            _generic_chunk_small_(start, stop, loop, road, particles, setting, states, outputs, diverged, coupling)
    return 0


#: the interpreted forms; :func:`_kernel` puts the compiled ones in their place before
#: compiling the drivers
_generic_chunk_ = _generic_chunk_small_ = _generic_chunk
_coupled_forces_ = _coupled_forces
_coupling_work_ = _coupling_work


def _chunk_build(lanes: int, numba):
    """:func:`_generic_chunk` compiled for `lanes` lanes, with its own on-disk cache entry.

    A copy of the function with its own globals (the lane count and the intrinsics of that
    width) and its own qualified name: numba names a cache file after the qualified name
    and the line, so two builds of one function under one name would load each other's code.
    """
    import types

    space = dict(_generic_chunk.__globals__)
    space.update(_lane_intrinsics(lanes), LANES=lanes)
    build = types.FunctionType(_generic_chunk.__code__, space, f"_generic_chunk_{lanes}",
                               _generic_chunk.__defaults__, _generic_chunk.__closure__)
    build.__qualname__ = build.__name__
    build.__doc__ = _generic_chunk.__doc__
    # no bounds checks, no ZeroDivisionError branches: the lane loops stay straight code
    return numba.njit(cache=True, fastmath={"contract"}, error_model="numpy", boundscheck=False)(build)
