"""The hand-unrolled kernel of a loop of one channel on six states (the fast path of the
one-channel engine): one particle at a time, its state in registers."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

# rows of the packed coefficient matrix handed to the kernel (shape (_N_ROWS, 6))
_ROW_G0, _ROW_G1, _ROW_D0, _ROW_D1 = 6, 7, 8, 9   # force columns of Gamma0/1, Gamma0/1_dot
_ROW_C, _ROW_CA, _ROW_K, _ROW_KA, _ROW_V, _ROW_FOLD, _ROW_CAA = 10, 11, 12, 13, 14, 15, 16
_N_ROWS = 17


class RunFlags(NamedTuple):
    """The switches of one run of the unrolled kernel (a numba named tuple: typed fields)."""

    has_k: bool          # an instantaneous state feedback inside the limiter
    limited: bool        # a force limit
    dissipative: bool    # a dissipative-only device
    cubic: bool          # the cubic hold
    offset: int          # history nodes before t = 0
    save_every: int
    keep_states: bool
    for_outputs: bool    # outputs wanted: the outputs pass needs the states in `scratch`


class LoopScalars(NamedTuple):
    """The scalar coefficients of the loop (a numba named tuple; see ``_KernelData``)."""

    cb: float            # c . B: the sensor on the force column
    ce: float            # c . E
    kb: float            # k . B: the state feedback on the force column
    ke: float            # k . E
    f_lo: float          # -force limit, N
    f_hi: float          # +force limit, N
    limit: float         # the safety net's bound (set per run)
    cab: float           # (A^T c) . B
    cae: float           # (A^T c) . E
    road_gain: float     # feed-forward of the road displacement, N/m


def _particle_loop(rows, scalars, flags, road_term, road, road_rate, g, m, w, v, jump,
                   y_hist, ring, x_init, states, scratch, forces):
    """One particle over the whole run; returns the diverging node or -1.

    Written with scalars (unrolled 6-vectors) so that the state stays in registers: with
    small arrays the compiler must assume they alias the history buffers, which halves
    the speed. The new state is ``X_new = q + b f_new + e fdot_new`` (``b``, ``e``: force
    columns of Gamma1 and Gamma1_dot; ``e = 0`` for the linear hold). The measured signal
    ``y_m`` and its first two rates live in a ring buffer ``ring`` (3, L) (L a power of
    two, at least the longest lag + 2 nodes), so the history costs no memory traffic.
    ``w``/``v``: weights of ``(y, ydot, yddot)`` at both ends of the history step for the
    delayed value and its rate. ``y_hist`` (3, offset + 1): the history's ``(y, ydot,
    yddot)`` at the nodes -offset .. 0 (the last column: the left limits at t = 0).
    ``jump`` (3, 6): what the step from node m to m + 1 (it contains t = tau) adds per unit
    jump of ``y``, ``ydot``, ``yddot`` at t = 0 (see :func:`_jump_correction`); applied if
    the force at node m passed the limiter (a saturated force carries no jump). ``flags``:
    a :class:`RunFlags`; ``scalars``: a :class:`LoopScalars`.
    """
    has_k = flags.has_k
    limited = flags.limited
    dissipative = flags.dissipative
    cubic = flags.cubic
    offset = flags.offset
    save_every = flags.save_every
    keep_states = flags.keep_states
    for_outputs = flags.for_outputs
    cb, ce, kb, ke, f_lo, f_hi, limit, cab, cae = (scalars.cb, scalars.ce, scalars.kb, scalars.ke,
                                                   scalars.f_lo, scalars.f_hi, scalars.limit, scalars.cab,
                                                   scalars.cae)
    road_gain = scalars.road_gain
    phi00, phi01, phi02, phi03, phi04, phi05 = rows[0, 0], rows[0, 1], rows[0, 2], rows[0, 3], rows[0, 4], rows[0, 5]
    phi10, phi11, phi12, phi13, phi14, phi15 = rows[1, 0], rows[1, 1], rows[1, 2], rows[1, 3], rows[1, 4], rows[1, 5]
    phi20, phi21, phi22, phi23, phi24, phi25 = rows[2, 0], rows[2, 1], rows[2, 2], rows[2, 3], rows[2, 4], rows[2, 5]
    phi30, phi31, phi32, phi33, phi34, phi35 = rows[3, 0], rows[3, 1], rows[3, 2], rows[3, 3], rows[3, 4], rows[3, 5]
    phi40, phi41, phi42, phi43, phi44, phi45 = rows[4, 0], rows[4, 1], rows[4, 2], rows[4, 3], rows[4, 4], rows[4, 5]
    phi50, phi51, phi52, phi53, phi54, phi55 = rows[5, 0], rows[5, 1], rows[5, 2], rows[5, 3], rows[5, 4], rows[5, 5]
    a0, a1, a2, a3, a4, a5 = rows[6, 0], rows[6, 1], rows[6, 2], rows[6, 3], rows[6, 4], rows[6, 5]
    b0, b1, b2, b3, b4, b5 = rows[7, 0], rows[7, 1], rows[7, 2], rows[7, 3], rows[7, 4], rows[7, 5]
    p0, p1, p2, p3, p4, p5 = rows[8, 0], rows[8, 1], rows[8, 2], rows[8, 3], rows[8, 4], rows[8, 5]
    e0, e1, e2, e3, e4, e5 = rows[9, 0], rows[9, 1], rows[9, 2], rows[9, 3], rows[9, 4], rows[9, 5]
    c0, c1, c2, c3, c4, c5 = rows[10, 0], rows[10, 1], rows[10, 2], rows[10, 3], rows[10, 4], rows[10, 5]
    d0, d1, d2, d3, d4, d5 = rows[11, 0], rows[11, 1], rows[11, 2], rows[11, 3], rows[11, 4], rows[11, 5]
    k0, k1, k2, k3, k4, k5 = rows[12, 0], rows[12, 1], rows[12, 2], rows[12, 3], rows[12, 4], rows[12, 5]
    ka0, ka1, ka2, ka3, ka4, ka5 = rows[13, 0], rows[13, 1], rows[13, 2], rows[13, 3], rows[13, 4], rows[13, 5]
    u0, u1, u2, u3, u4, u5 = rows[14, 0], rows[14, 1], rows[14, 2], rows[14, 3], rows[14, 4], rows[14, 5]
    fold0, fold1, fold2, fold3, fold4, fold5 = (rows[15, 0], rows[15, 1], rows[15, 2], rows[15, 3],
                                                rows[15, 4], rows[15, 5])
    h0, h1, h2, h3, h4, h5 = rows[16, 0], rows[16, 1], rows[16, 2], rows[16, 3], rows[16, 4], rows[16, 5]
    w0, w1, w2, w3, w4, w5 = w[0], w[1], w[2], w[3], w[4], w[5]
    v0, v1, v2, v3, v4, v5 = v[0], v[1], v[2], v[3], v[4], v[5]
    # derivatives of y, ydot, yddot, k.X, k.Xdot and the actuator's power rate with
    # respect to f_new (suffix _b) and fdot_new (suffix _e) on a step (n > 0)
    c_b = c0 * b0 + c1 * b1 + c2 * b2 + c3 * b3 + c4 * b4 + c5 * b5
    c_e = c0 * e0 + c1 * e1 + c2 * e2 + c3 * e3 + c4 * e4 + c5 * e5
    d_b = d0 * b0 + d1 * b1 + d2 * b2 + d3 * b3 + d4 * b4 + d5 * b5 + cb
    d_e = d0 * e0 + d1 * e1 + d2 * e2 + d3 * e3 + d4 * e4 + d5 * e5
    h_b = h0 * b0 + h1 * b1 + h2 * b2 + h3 * b3 + h4 * b4 + h5 * b5 + cab
    h_e = h0 * e0 + h1 * e1 + h2 * e2 + h3 * e3 + h4 * e4 + h5 * e5 + cb
    k_b = k0 * b0 + k1 * b1 + k2 * b2 + k3 * b3 + k4 * b4 + k5 * b5
    k_e = k0 * e0 + k1 * e1 + k2 * e2 + k3 * e3 + k4 * e4 + k5 * e5
    ka_b = ka0 * b0 + ka1 * b1 + ka2 * b2 + ka3 * b3 + ka4 * b4 + ka5 * b5 + kb
    ka_e = ka0 * e0 + ka1 * e1 + ka2 * e2 + ka3 * e3 + ka4 * e4 + ka5 * e5
    u_b = u0 * b0 + u1 * b1 + u2 * b2 + u3 * b3 + u4 * b4 + u5 * b5
    u_e = u0 * e0 + u1 * e1 + u2 * e2 + u3 * e3 + u4 * e4 + u5 * e5
    ring_y = ring[0]
    ring_yd = ring[1]
    ring_ydd = ring[2]
    mask = ring_y.shape[0] - 1
    for i in range(offset):                      # history nodes -offset .. -1
        j = (i - offset) & mask
        ring_y[j] = y_hist[0, i]
        ring_yd[j] = y_hist[1, i]
        ring_ydd[j] = y_hist[2, i]
    y_left, yd_left, ydd_left = y_hist[0, offset], y_hist[1, offset], y_hist[2, offset]
    jump_y, jump_yd, jump_ydd = 0.0, 0.0, 0.0
    x0, x1, x2, x3, x4, x5 = x_init[0], x_init[1], x_init[2], x_init[3], x_init[4], x_init[5]
    f = 0.0
    fd = 0.0
    n_steps = road_term.shape[0]
    save_count = 0
    explicit = m >= 1 and not has_k
    passed = True          # the last node's force passed the limiter (is g y_m(t - tau) + k.X)
    for n in range(n_steps + 1):
        if n == 0:   # X(0) is given: only the rates of y and k.X depend on f(0), fdot(0)
            q0, q1, q2, q3, q4, q5 = x0, x1, x2, x3, x4, x5
            cgy, cge, cag, cae_, chg, che = 0.0, 0.0, cb, 0.0, cab, cb
            kg, kge, kag, kae = 0.0, 0.0, kb, 0.0
            ug, uge = 0.0, 0.0
        else:
            q0 = (((phi00 * x0 + phi01 * x1) + (phi02 * x2 + phi03 * x3))
                  + ((phi04 * x4 + phi05 * x5) + (a0 * f + road_term[n - 1, 0])))
            q1 = (((phi10 * x0 + phi11 * x1) + (phi12 * x2 + phi13 * x3))
                  + ((phi14 * x4 + phi15 * x5) + (a1 * f + road_term[n - 1, 1])))
            q2 = (((phi20 * x0 + phi21 * x1) + (phi22 * x2 + phi23 * x3))
                  + ((phi24 * x4 + phi25 * x5) + (a2 * f + road_term[n - 1, 2])))
            q3 = (((phi30 * x0 + phi31 * x1) + (phi32 * x2 + phi33 * x3))
                  + ((phi34 * x4 + phi35 * x5) + (a3 * f + road_term[n - 1, 3])))
            q4 = (((phi40 * x0 + phi41 * x1) + (phi42 * x2 + phi43 * x3))
                  + ((phi44 * x4 + phi45 * x5) + (a4 * f + road_term[n - 1, 4])))
            q5 = (((phi50 * x0 + phi51 * x1) + (phi52 * x2 + phi53 * x3))
                  + ((phi54 * x4 + phi55 * x5) + (a5 * f + road_term[n - 1, 5])))
            if cubic:
                q0 += p0 * fd
                q1 += p1 * fd
                q2 += p2 * fd
                q3 += p3 * fd
                q4 += p4 * fd
                q5 += p5 * fd
            if n == m + 1 and passed:   # the step over t = tau: the force follows the break at t = 0
                q0 += jump_y * jump[0, 0] + jump_yd * jump[1, 0] + jump_ydd * jump[2, 0]
                q1 += jump_y * jump[0, 1] + jump_yd * jump[1, 1] + jump_ydd * jump[2, 1]
                q2 += jump_y * jump[0, 2] + jump_yd * jump[1, 2] + jump_ydd * jump[2, 2]
                q3 += jump_y * jump[0, 3] + jump_yd * jump[1, 3] + jump_ydd * jump[2, 3]
                q4 += jump_y * jump[0, 4] + jump_yd * jump[1, 4] + jump_ydd * jump[2, 4]
                q5 += jump_y * jump[0, 5] + jump_yd * jump[1, 5] + jump_ydd * jump[2, 5]
            cgy, cge, cag, cae_, chg, che = c_b, c_e, d_b, d_e, h_b, h_e
            kg, kge, kag, kae = k_b, k_e, ka_b, ka_e
            ug, uge = u_b, u_e
        cy = ((c0 * q0 + c1 * q1) + (c2 * q2 + c3 * q3)) + (c4 * q4 + c5 * q5)
        cay = (((d0 * q0 + d1 * q1) + (d2 * q2 + d3 * q3)) + ((d4 * q4 + d5 * q5) + ce * road[n]))
        if cubic:
            chy = ((((h0 * q0 + h1 * q1) + (h2 * q2 + h3 * q3)) + (h4 * q4 + h5 * q5))
                   + (cae * road[n] + ce * road_rate[n]))
        else:
            chy = 0.0
        # the delayed measurement (and its rate) at t_n - tau: Hermite interpolation on
        # the step [jj, jj + 1] of the stored history
        jj = n - m - 1
        ya = ring_y[jj & mask]
        yda = ring_yd[jj & mask]
        if cubic:
            ydda = ring_ydd[jj & mask]
        else:
            ydda = 0.0
        if m >= 1 or n == 0:
            if jj == -1:    # t_n - tau <= 0: the history side of a break at t = 0
                yb, ydb, yddb = y_left, yd_left, ydd_left
            else:
                yb = ring_y[(jj + 1) & mask]
                ydb = ring_yd[(jj + 1) & mask]
                yddb = ring_ydd[(jj + 1) & mask]
            if cubic:
                alpha = g * (((w0 * ya + w1 * yda) + w2 * ydda) + ((w3 * yb + w4 * ydb) + w5 * yddb))
                beta = g * (((v0 * ya + v1 * yda) + v2 * ydda) + ((v3 * yb + v4 * ydb) + v5 * yddb))
            else:
                alpha = g * ((w0 * ya + w1 * yda) + (w3 * yb + w4 * ydb))
                beta = 0.0
            af, ae, bf, be = 0.0, 0.0, 0.0, 0.0
        else:  # tau < dt: the step's right end is the new node, linear in f_new, fdot_new
            alpha = g * (((w0 * ya + w1 * yda) + w2 * ydda) + ((w3 * cy + w4 * cay) + w5 * chy))
            af = g * (w3 * cgy + w4 * cag + w5 * chg)
            ae = g * (w3 * cge + w4 * cae_ + w5 * che)
            beta = g * (((v0 * ya + v1 * yda) + v2 * ydda) + ((v3 * cy + v4 * cay) + v5 * chy))
            bf = g * (v3 * cgy + v4 * cag + v5 * chg)
            be = g * (v3 * cge + v4 * cae_ + v5 * che)
        # ---- force and rate: f = limit(alpha + af f + ae fdot), fdot = beta + bf f + be fdot
        if road_gain != 0.0:
            alpha += road_gain * road[n]
            beta += road_gain * road_rate[n]
        if explicit:
            f = alpha
            fd = beta
        else:
            if has_k:
                alpha += k0 * q0 + k1 * q1 + k2 * q2 + k3 * q3 + k4 * q4 + k5 * q5
                af += kg
                ae += kge
                beta += (ka0 * q0 + ka1 * q1 + ka2 * q2 + ka3 * q3 + ka4 * q4 + ka5 * q5
                         + ke * road[n])
                bf += kag
                be += kae
            if cubic:
                det = (1.0 - af) * (1.0 - be) - ae * bf
                if not det > 0.0:
                    return n
                f = (alpha * (1.0 - be) + ae * beta) / det
                fd = ((1.0 - af) * beta + bf * alpha) / det
            else:
                den = 1.0 - af
                if not den > 0.0:
                    return n
                f = alpha / den
        passed = True
        if limited:   # a saturated force is constant: its rate is zero
            if f > f_hi:
                f = f_hi
                fd = 0.0
                passed = False
            elif f < f_lo:
                f = f_lo
                fd = 0.0
                passed = False
        if dissipative:
            rate = u0 * q0 + u1 * q1 + u2 * q2 + u3 * q3 + u4 * q4 + u5 * q5 + ug * f + uge * fd
            if f * rate > 0.0:
                f = 0.0
                fd = 0.0
                passed = False
        if not cubic:
            fd = 0.0
        if n > 0:
            x0 = q0 + b0 * f + e0 * fd
            x1 = q1 + b1 * f + e1 * fd
            x2 = q2 + b2 * f + e2 * fd
            x3 = q3 + b3 * f + e3 * fd
            x4 = q4 + b4 * f + e4 * fd
            x5 = q5 + b5 * f + e5 * fd
        if not (abs(x0) <= limit and abs(x1) <= limit and abs(x2) <= limit
                and abs(x3) <= limit and abs(x4) <= limit and abs(x5) <= limit):
            return n
        j = n & mask
        ring_y[j] = cy + cgy * f + cge * fd
        ring_yd[j] = cay + cag * f + cae_ * fd
        if cubic:
            ring_ydd[j] = chy + chg * f + che * fd
        if n == 0:
            jump_y = ring_y[j] - y_left
            jump_yd = ring_yd[j] - yd_left
            jump_ydd = ring_ydd[j] - ydd_left if cubic else 0.0
        if save_count == 0:
            s = n // save_every
            if keep_states:
                states[s, 0] = x0
                states[s, 1] = x1
                states[s, 2] = x2
                states[s, 3] = x3
                states[s, 4] = x4
                states[s, 5] = x5
            if for_outputs:
                scratch[0, s] = x0
                scratch[1, s] = x1
                scratch[2, s] = x2
                scratch[3, s] = x3
                scratch[4, s] = x4
                scratch[5, s] = x5
            # total actuator force (with the state feedback folded into A)
            forces[s] = f + (fold0 * x0 + fold1 * x1 + fold2 * x2 + fold3 * x3 + fold4 * x4
                             + fold5 * x5)
        save_count += 1
        if save_count == save_every:
            save_count = 0
    return -1


def _outputs_pass(xs, forces, road, save_every, n_valid, out_c, out_d, out_f, outputs):
    """``Y = C X + D f + F x_r`` for the first `n_valid` samples of one particle.

    A separate pass over the samples just written (`xs`: the states component by
    component, shape (6, n), still in cache): with the output coefficients in registers
    and contiguous rows the loop runs in SIMD lanes, which forming the outputs inside the
    stepping loop (coefficients reloaded every step, since the arrays may alias) does not.
    """
    x0, x1, x2, x3, x4, x5 = xs[0], xs[1], xs[2], xs[3], xs[4], xs[5]
    for o in range(out_c.shape[0]):
        c0, c1, c2, c3, c4, c5 = out_c[o, 0], out_c[o, 1], out_c[o, 2], out_c[o, 3], out_c[o, 4], out_c[o, 5]
        d = out_d[o]
        e = out_f[o]
        row = outputs[o]
        for s in range(n_valid):
            row[s] = (((c0 * x0[s] + c1 * x1[s]) + (c2 * x2[s] + c3 * x3[s]))
                      + ((c4 * x4[s] + c5 * x5[s]) + (d * forces[s] + e * road[s * save_every])))


def _batch_loop(rows, scalars, flags, road_term, road, road_rate, gains, lags, w, v, jumps,
                y_hist, ring, x_init, states, scratch, forces, diverged, out_c, out_d, out_f,
                outputs):
    """All particles, one after the other; `scratch` (6, n) holds a particle's states for
    the outputs pass."""
    for p in range(gains.shape[0]):
        _one_particle(p, rows, scalars, flags, road_term, road, road_rate, gains, lags, w, v, jumps,
                      y_hist, ring, x_init, states, scratch, forces, diverged, out_c, out_d, out_f,
                      outputs)
    return 0


def _parallel_batch_loop(rows, scalars, flags, road_term, road, road_rate, gains, lags, w, v, jumps,
                         y_hist, ring, x_init, states, scratch, forces, diverged, out_c, out_d, out_f,
                         outputs):
    """:func:`_batch_loop` with the particles shared among threads (numba ``prange``); each
    particle gets its own ring buffer and scratch, so the results are bit-identical to
    the serial loop whatever the number of threads."""
    for p in _prange(gains.shape[0]):
        _one_particle(p, rows, scalars, flags, road_term, road, road_rate, gains, lags, w, v, jumps,
                      y_hist, np.empty_like(ring), x_init, states, np.empty_like(scratch), forces,
                      diverged, out_c, out_d, out_f, outputs)
    return 0


def _one_particle_step(p, rows, scalars, flags, road_term, road, road_rate, gains, lags, w, v, jumps,
                       y_hist, ring, x_init, states, scratch, forces, diverged, out_c, out_d, out_f,
                       outputs):
    """Particle `p` of a batch: its run, its divergence node and its outputs."""
    save_every = flags.save_every
    n_save = forces.shape[1]
    node = _particle(rows, scalars, flags, road_term, road, road_rate, gains[p], lags[p],
                     w[p], v[p], jumps[p], y_hist, ring, x_init, states[p], scratch, forces[p])
    diverged[p] = node
    n_valid = n_save if node < 0 else (node + save_every - 1) // save_every
    if out_c.shape[0]:
        _outputs(scratch, forces[p], road, save_every, n_valid, out_c, out_d, out_f, outputs[p])


#: Batches of at least this many particles share them among numba's threads
#: (:func:`_parallel_batch_loop`; bit-identical results). Set the environment variable
#: ``NUMBA_NUM_THREADS=1`` to keep every run on one core.
PARALLEL_PARTICLES = 4

#: ``range`` when interpreted; :func:`_kernel` sets it to ``numba.prange`` before compiling
#: :func:`_parallel_batch_loop`.
_prange = range


_particle = _particle_loop
_outputs = _outputs_pass
_one_particle = _one_particle_step
