"""The compiled inner loops (numba), compiled on first use and cached on disk."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

_KERNELS: dict[str, Callable] = {}

# rows of the packed coefficient matrix handed to the kernel (shape (_N_ROWS, 6))
_ROW_G0, _ROW_G1, _ROW_D0, _ROW_D1 = 6, 7, 8, 9   # force columns of Gamma0/1, Gamma0/1_dot
_ROW_C, _ROW_CA, _ROW_K, _ROW_KA, _ROW_V, _ROW_FOLD, _ROW_CAA = 10, 11, 12, 13, 14, 15, 16
_N_ROWS = 17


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
    has_k, limited, dissipative, cubic, offset, save_every, keep_states, outputs wanted;
    ``scalars``: see :class:`_KernelData`.
    """
    has_k = flags[0] != 0
    limited = flags[1] != 0
    dissipative = flags[2] != 0
    cubic = flags[3] != 0
    offset = flags[4]
    save_every = flags[5]
    keep_states = flags[6] != 0
    for_outputs = flags[7] != 0             # the outputs pass needs the states in `scratch`
    cb, ce, kb, ke, f_lo, f_hi, limit, cab, cae = (scalars[0], scalars[1], scalars[2], scalars[3],
                                                   scalars[4], scalars[5], scalars[6], scalars[7],
                                                   scalars[8])
    road_gain = scalars[9]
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
    save_every = flags[5]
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


def _road_term_loop(r, rd, g0, g1, d0, d1, cubic, out):
    """The road's contribution to every step, ``Gamma0 r_k + Gamma1 r_k+1 (+ rate terms)``."""
    for k in range(out.shape[0]):
        ra = r[k]
        rb = r[k + 1]
        for i in range(out.shape[1]):
            out[k, i] = g0[i] * ra + g1[i] * rb
        if cubic:
            ra = rd[k]
            rb = rd[k + 1]
            for i in range(out.shape[1]):
                out[k, i] += d0[i] * ra + d1[i] * rb


def _sinusoid_loop(omega, amplitude, phase, dt, block, values, rates):
    """``x(k dt)`` and ``xdot(k dt)`` of a sum of sinusoids by complex rotation.

    Each line's phasor ``a_i e^{i (w_i t + phi_i)}`` is computed directly at the start of
    every block of `block` samples and rotated by ``e^{i w_i dt}`` within it (rounding
    grows with the block length only; 256 keeps it below 1e-13 of the amplitude sum).
    Four samples per pass over the lines keep the phasors in registers.
    """
    m = omega.shape[0]
    n = values.shape[0]
    re = np.empty(m)
    im = np.empty(m)
    rot_re = np.empty(m)
    rot_im = np.empty(m)
    for i in range(m):
        rot_re[i] = math.cos(omega[i] * dt)
        rot_im[i] = math.sin(omega[i] * dt)
    for start in range(0, n, block):
        t = start * dt
        for i in range(m):
            arg = omega[i] * t + phase[i]
            re[i] = amplitude[i] * math.cos(arg)
            im[i] = amplitude[i] * math.sin(arg)
        stop = min(start + block, n)
        k = start
        while k < stop:
            s0 = s1 = s2 = s3 = 0.0
            r0 = r1 = r2 = r3 = 0.0
            for i in range(m):
                a = re[i]
                b = im[i]
                c = rot_re[i]
                d = rot_im[i]
                w = omega[i]
                s0 += b
                r0 += w * a
                a, b = a * c - b * d, a * d + b * c
                s1 += b
                r1 += w * a
                a, b = a * c - b * d, a * d + b * c
                s2 += b
                r2 += w * a
                a, b = a * c - b * d, a * d + b * c
                s3 += b
                r3 += w * a
                a, b = a * c - b * d, a * d + b * c
                re[i] = a
                im[i] = b
            values[k] = s0
            rates[k] = r0
            if k + 1 < stop:
                values[k + 1] = s1
                rates[k + 1] = r1
            if k + 2 < stop:
                values[k + 2] = s2
                rates[k + 2] = r2
            if k + 3 < stop:
                values[k + 3] = s3
                rates[k + 3] = r3
            k += 4


def _expm_loop(m, out):
    """``e^M`` of one small matrix: Taylor series to order 12 after scaling to |M/2^s|_1 <= 1/4.

    The relative truncation error is below ``0.25^13 / 13! < 1e-17``. Used instead of
    :func:`scipy.linalg.expm` inside :meth:`Simulator.run`: that calls a multi-threaded
    BLAS, whose thread hand-off costs milliseconds on a loaded 2-core machine even for a
    9 x 9 matrix (checked against it in the tests).
    """
    n = m.shape[0]
    norm = 0.0
    for j in range(n):
        col = 0.0
        for i in range(n):
            col += abs(m[i, j])
        norm = max(norm, col)
    squarings = 0
    while norm > 0.25:
        norm *= 0.5
        squarings += 1
    x = m / 2.0**squarings
    e = np.eye(n) + x / 12.0
    for k in range(11, 0, -1):     # Horner: I + x/1 (I + x/2 (I + ... (I + x/12)))
        e = np.eye(n) + (x @ e) / k
    for _ in range(squarings):
        e = e @ e
    out[:, :] = e


_particle = _particle_loop
_outputs = _outputs_pass
_expm = _expm_loop
_one_particle = _one_particle_step


def _kernel(name: str = "batch") -> Callable:
    """Compile (once, cached on disk) and return one of the compiled loops.

    ``"batch"``: the batched stepping loop, single-threaded on purpose (on a 2-core
    machine numba's thread pool competes with the BLAS threads of the surrounding numpy
    code and costs milliseconds per call, more than a whole 40-particle run);
    ``"road_term"``: the road's contribution per step; ``"expm"``: the exponential of
    one small matrix (:func:`_expm_loop`); ``"sinusoids"``: uniform samples
    of a sum of sinusoids (no BLAS: the thread hand-off of a multi-threaded BLAS costs
    more than the whole product on a loaded 2-core machine).
    """
    global _particle, _outputs, _expm, _one_particle, _prange
    global _generic_chunk_, _generic_chunk_small_, _coupled_forces_, _coupling_work_
    if name in _KERNELS:
        return _KERNELS[name]
    import numba

    if name == "batch":
        # contract: fused multiply-adds (no reassociation: the sums keep their order)
        _particle = numba.njit(cache=True, fastmath={"contract"})(_particle_loop)
        _outputs = numba.njit(cache=True, fastmath={"contract"})(_outputs_pass)
        _one_particle = numba.njit(cache=True)(_one_particle_step)
        _KERNELS[name] = numba.njit(cache=True)(_batch_loop)
    elif name == "parallel_batch":
        _kernel("batch")
        _prange = numba.prange
        _KERNELS[name] = numba.njit(cache=True, parallel=True)(_parallel_batch_loop)
    elif name == "generic":
        # compiled before the chunk builds, which copy the module's globals
        _coupling_work_ = numba.njit(cache=True)(_coupling_work)
        _coupled_forces_ = numba.njit(cache=True, fastmath={"contract"}, error_model="numpy",
                                      boundscheck=False)(_coupled_forces)
        _generic_chunk_ = _chunk_build(LANES, numba)
        _generic_chunk_small_ = _chunk_build(SMALL_LANES, numba)
        _KERNELS[name] = numba.njit(cache=True)(_generic_batch)
    elif name == "parallel_generic":
        _kernel("generic")
        _prange = numba.prange
        compiled = numba.njit(cache=True, parallel=True)(_parallel_generic_batch)
        _KERNELS[name] = lambda *args: compiled(numba.get_num_threads(), *args)
    elif name == "road_term":
        _KERNELS[name] = numba.njit(cache=True)(_road_term_loop)
    elif name == "expm":
        _KERNELS[name] = numba.njit(cache=True)(_expm_loop)
    elif name == "prepare":
        _expm = _kernel("expm")
        _KERNELS[name] = numba.njit(cache=True)(_prepare_loop)
    else:
        # reassociating the sum over the lines lets it run in SIMD lanes
        _KERNELS[name] = numba.njit(cache=True, fastmath={"reassoc", "contract"})(_sinusoid_loop)
    return _KERNELS[name]


def _prepare_loop(tau, gains, dt, basis, a, b, g1, g1d, correct, lags, w, v, jumps):
    """Per particle: lag, interpolation weights and the jump correction (see the wrappers).

    ``tau/dt = m + frac`` (snapped to an integer within 1e-9); the delayed point lies at
    ``s = 1 - frac`` of its history step. ``w``/``v``: weights of ``(y, ydot, yddot)`` at
    both ends of that step for the value and its time derivative (Horner in ``s``).
    ``jumps``: ``g`` times :func:`_jump_correction` when `correct`, else zero. Every
    particle is computed on its own, so a batch gives bit for bit the numbers of single runs.
    """
    n = a.shape[0]
    big = np.zeros((n + 3, n + 3))
    big[:n, :n] = a
    for i in range(n):
        big[i, n] = b[i]
    big[n, n + 1] = 1.0
    big[n + 1, n + 2] = 1.0
    e = np.empty((n + 3, n + 3))
    for p in range(tau.shape[0]):
        ratio = tau[p] / dt
        nearest = math.floor(ratio + 0.5)
        if abs(ratio - nearest) <= 1e-9 * max(1.0, ratio):
            ratio = nearest
        m = math.floor(ratio)
        frac = ratio - m
        lags[p] = int(m)
        s = 1.0 - frac
        for j in range(6):
            value = 0.0
            rate = 0.0
            for k in range(5, -1, -1):
                value = value * s + basis[j, k]
                if k > 0:
                    rate = rate * s + k * basis[j, k]
            scale = dt ** (j % 3)     # the data y, ydot, yddot carry h^0, h^1, h^2
            w[p, j] = value * scale
            v[p, j] = rate * (scale / dt)
        if correct and gains[p] != 0.0:
            hp = (1.0 - frac) * dt
            _expm(big * hp, e)
            g = gains[p]
            for i in range(n):
                jumps[p, 0, i] = g * (e[i, n] - g1[i])
                jumps[p, 1, i] = g * (e[i, n + 1] - g1[i] * hp - g1d[i])
                jumps[p, 2, i] = g * (e[i, n + 2] - g1[i] * hp**2 / 2 - g1d[i] * hp)
        else:
            for k in range(3):
                for i in range(n):
                    jumps[p, k, i] = 0.0




# ---------------------------------------------------------------------------------------
# the generic kernel: any number of states and delayed channels, particles innermost
# ---------------------------------------------------------------------------------------
#: Saved samples per block: the outputs of a block are formed with the particles in SIMD
#: lanes and then written particle by particle (a transpose that stays in the cache).
GENERIC_BLOCK = 64

#: Particles per chunk of the generic kernel (its lanes). A compile-time constant: every
#: loop over the lanes has a known trip count, so LLVM unrolls it into straight code
#: without a remainder loop or runtime alias checks (numba turns LLVM's SLP vectoriser
#: off, so the lanes are independent scalar chains that fill the FMA pipelines). A short
#: chunk is padded with inert lanes (gain zero, outputs never written).
LANES = 8

#: Lanes of the second build of the chunk, run only for a batch's (or a thread's share's)
#: last few particles: 4 lanes where 8 would leave half of them inert.
SMALL_LANES = 4


def _lane_intrinsics(lanes: int = LANES) -> dict:
    """The whole-lane operations of the generic kernel as numba intrinsics, `lanes` wide.

    numba runs LLVM without its SLP vectoriser, and the lane loops (a constant trip count)
    are unrolled before the loop vectoriser sees them, so they would stay scalar; each of
    these writes ``<lanes x double>`` operations. Flat indices into C-contiguous float64
    arrays, no bounds checks: the kernel passes row starts of arrays whose last axis is
    the lanes. A lane vector ``V[i]`` is ``a.flat[i:i + lanes]``.

    ``fill(dst, i, c)``: ``V[i] = c``; ``copy(dst, i, src, k)``: ``V[i] = src V[k]``;
    ``dot(dst, i, c, coef, ci, src, k, count)``: ``V[i] = c + sum_m coef.flat[ci + m] *
    src V[k + m lanes]``, and ``dot_onto(dst, i, start, si, coef, ci, src, k, count)`` the
    same from the lane vector ``start V[si]`` (the sum in order, in a register, one fused
    multiply-add per term: the scalar code's rounding with ``fastmath={"contract"}``);
    ``gather(dst, i, src, index, ii, shift)``: lane ``p`` of ``V[i]`` is ``src.flat[index.flat[ii
    + p] + shift]`` (scalar loads: the AVX-512 gather instructions LLVM would emit are slow
    where the gather-data-sampling mitigation is active); ``hermite(dst, i, gain, gi, wts, wi,
    ys, yi)``: ``V[i] = gain V[gi] * (((w0 y0 + w1 y1) + w2 y2) + ((w3 y3 + w4 y4) + w5
    y5))`` with ``wk = wts V[wi + k lanes]``, ``yk = ys V[yi + k lanes]``; ``outside(flags,
    x, count, limit)``: per lane, whether any of the `count` lane vectors of `x` has ``not
    |x| <= limit`` (NaN included), into ``flags`` (1.0 or 0.0), and whether any lane has;
    ``spread(dst, i, stride, src, k, count)``: ``dst.flat[i + p * stride] = src.flat[k + p]``
    for the first `count` lanes (one vector load, scalar stores: the transpose into
    per-particle rows).
    """
    from llvmlite import ir
    from numba import types
    from numba.core import cgutils
    from numba.extending import intrinsic

    double = ir.DoubleType()
    vector = ir.VectorType(double, lanes)

    def data(context, builder, array_type, array):
        return context.make_array(array_type)(context, builder, array).data

    def at(context, builder, array_type, array, index):
        return builder.bitcast(builder.gep(data(context, builder, array_type, array), [index]),
                               vector.as_pointer())

    def splat(builder, value):
        one = builder.insert_element(ir.Constant(vector, ir.Undefined), value, ir.Constant(ir.IntType(32), 0))
        return builder.shuffle_vector(one, ir.Constant(vector, ir.Undefined),
                                      ir.Constant(ir.VectorType(ir.IntType(32), lanes), [0] * lanes))

    def madd(builder, acc, c, x):     # acc + c x, fused
        return builder.fadd(acc, builder.fmul(c, x, flags=("contract",)), flags=("contract",))

    def mul(builder, a, b):
        return builder.fmul(a, b, flags=("contract",))

    def add(builder, a, b):
        return builder.fadd(a, b, flags=("contract",))

    def dot_loop(context, builder, sig, start, dst, di, coef, ci, src, si, count):
        acc = cgutils.alloca_once_value(builder, start)     # promoted to a register
        coef_data = data(context, builder, sig.args[3 if len(sig.args) == 8 else 4], coef)
        src_type = sig.args[5 if len(sig.args) == 8 else 6]
        with cgutils.for_range(builder, count) as loop:
            m = loop.index
            c = builder.load(builder.gep(coef_data, [builder.add(ci, m)]))
            x = builder.load(at(context, builder, src_type, src,
                                builder.add(si, builder.mul(m, ir.Constant(m.type, lanes)))), align=8)
            builder.store(madd(builder, builder.load(acc), splat(builder, c), x), acc)
        builder.store(builder.load(acc), at(context, builder, sig.args[0], dst, di), align=8)

    def fill_impl(context, builder, sig, args):
        dst, di, value = args
        builder.store(splat(builder, value), at(context, builder, sig.args[0], dst, di), align=8)
        return context.get_dummy_value()

    def copy_impl(context, builder, sig, args):
        dst, di, src, si = args
        value = builder.load(at(context, builder, sig.args[2], src, si), align=8)
        builder.store(value, at(context, builder, sig.args[0], dst, di), align=8)
        return context.get_dummy_value()

    def dot_impl(context, builder, sig, args):
        dst, di, c0, coef, ci, src, si, count = args
        dot_loop(context, builder, sig, splat(builder, c0), dst, di, coef, ci, src, si, count)
        return context.get_dummy_value()

    def dot_onto_impl(context, builder, sig, args):
        dst, di, start, sti, coef, ci, src, si, count = args
        first = builder.load(at(context, builder, sig.args[2], start, sti), align=8)
        dot_loop(context, builder, sig, first, dst, di, coef, ci, src, si, count)
        return context.get_dummy_value()

    def gather_impl(context, builder, sig, args):
        dst, di, src, index, ii, shift = args
        src_data = data(context, builder, sig.args[2], src)
        index_data = data(context, builder, sig.args[3], index)
        value = ir.Constant(vector, ir.Undefined)
        for p in range(lanes):
            k = builder.load(builder.gep(index_data, [builder.add(ii, ir.Constant(ii.type, p))]))
            element = builder.load(builder.gep(src_data, [builder.add(k, shift)]))
            value = builder.insert_element(value, element, ir.Constant(ir.IntType(32), p))
        builder.store(value, at(context, builder, sig.args[0], dst, di), align=8)
        return context.get_dummy_value()

    def hermite_impl(context, builder, sig, args):
        dst, di, gain, gi, wts, wi, ys, yi = args

        def term(k):
            step = ir.Constant(wi.type, k * lanes)
            w = builder.load(at(context, builder, sig.args[4], wts, builder.add(wi, step)), align=8)
            y = builder.load(at(context, builder, sig.args[6], ys, builder.add(yi, step)), align=8)
            return w, y

        (w0, y0), (w1, y1), (w2, y2), (w3, y3), (w4, y4), (w5, y5) = (term(k) for k in range(6))
        left = add(builder, add(builder, mul(builder, w0, y0), mul(builder, w1, y1)), mul(builder, w2, y2))
        right = add(builder, add(builder, mul(builder, w3, y3), mul(builder, w4, y4)), mul(builder, w5, y5))
        g = builder.load(at(context, builder, sig.args[2], gain, gi), align=8)
        builder.store(mul(builder, g, add(builder, left, right)), at(context, builder, sig.args[0], dst, di),
                      align=8)
        return context.get_dummy_value()

    def outside_impl(context, builder, sig, args):
        flags, x, count, limit = args
        mask_type = ir.VectorType(ir.IntType(1), lanes)
        bad = cgutils.alloca_once_value(builder, ir.Constant(mask_type, [0] * lanes))
        upper = splat(builder, limit)
        lower = splat(builder, builder.fneg(limit))
        with cgutils.for_range(builder, count) as loop:
            row = builder.mul(loop.index, ir.Constant(loop.index.type, lanes))
            value = builder.load(at(context, builder, sig.args[1], x, row), align=8)
            # unordered comparisons: a NaN lane is outside
            out = builder.or_(builder.fcmp_unordered(">", value, upper), builder.fcmp_unordered("<", value, lower))
            builder.store(builder.or_(builder.load(bad), out), bad)
        mask = builder.load(bad)
        builder.store(builder.uitofp(mask, vector), at(context, builder, sig.args[0], flags, ir.Constant(
            ir.IntType(64), 0)), align=8)
        any_bad = builder.extract_element(mask, ir.Constant(ir.IntType(32), 0))
        for p in range(1, lanes):
            any_bad = builder.or_(any_bad, builder.extract_element(mask, ir.Constant(ir.IntType(32), p)))
        return any_bad

    def spread_impl(context, builder, sig, args):
        dst, di, stride, src, si, count = args
        values = builder.load(at(context, builder, sig.args[3], src, si), align=8)
        dst_data = data(context, builder, sig.args[0], dst)
        for p in range(lanes):
            live = builder.icmp_signed(">", count, ir.Constant(count.type, p))
            with builder.if_then(live, likely=True):
                index = builder.add(di, builder.mul(stride, ir.Constant(stride.type, p)))
                builder.store(builder.extract_element(values, ir.Constant(ir.IntType(32), p)),
                              builder.gep(dst_data, [index]), align=8)
        return context.get_dummy_value()

    i, f = types.intp, types.float64

    def fill(typingctx, dst, di, value):
        return types.none(dst, i, f), fill_impl

    def copy(typingctx, dst, di, src, si):
        return types.none(dst, i, src, i), copy_impl

    def dot(typingctx, dst, di, c0, coef, ci, src, si, count):
        return types.none(dst, i, f, coef, i, src, i, i), dot_impl

    def dot_onto(typingctx, dst, di, start, sti, coef, ci, src, si, count):
        return types.none(dst, i, start, i, coef, i, src, i, i), dot_onto_impl

    def gather(typingctx, dst, di, src, index, ii, shift):
        return types.none(dst, i, src, index, i, i), gather_impl

    def hermite(typingctx, dst, di, gain, gi, wts, wi, ys, yi):
        return types.none(dst, i, gain, i, wts, i, ys, i), hermite_impl

    def outside(typingctx, flags, x, count, limit):
        return types.boolean(flags, x, i, f), outside_impl

    def spread(typingctx, dst, di, stride, src, si, count):
        return types.none(dst, i, i, src, i, i), spread_impl

    ops = dict(fill=fill, copy=copy, dot=dot, dot_onto=dot_onto, gather=gather, hermite=hermite,
               outside=outside, spread=spread)
    return {f"_lanes_{name}": intrinsic(op) for name, op in ops.items()}


# the interpreted forms (the same operations on numpy views); :func:`_kernel` compiles the
# chunk with the intrinsics in their place
def _lanes_fill(dst, di, value):
    dst.reshape(-1)[di:di + LANES] = value


def _lanes_copy(dst, di, src, si):
    dst.reshape(-1)[di:di + LANES] = src.reshape(-1)[si:si + LANES]


def _lanes_dot(dst, di, c0, coef, ci, src, si, count):
    acc = np.full(LANES, c0)
    for m in range(count):
        acc += coef.reshape(-1)[ci + m] * src.reshape(-1)[si + m * LANES:si + (m + 1) * LANES]
    dst.reshape(-1)[di:di + LANES] = acc


def _lanes_dot_onto(dst, di, start, sti, coef, ci, src, si, count):
    acc = start.reshape(-1)[sti:sti + LANES].copy()
    for m in range(count):
        acc += coef.reshape(-1)[ci + m] * src.reshape(-1)[si + m * LANES:si + (m + 1) * LANES]
    dst.reshape(-1)[di:di + LANES] = acc


def _lanes_gather(dst, di, src, index, ii, shift):
    dst.reshape(-1)[di:di + LANES] = src.reshape(-1)[index.reshape(-1)[ii:ii + LANES] + shift]


def _lanes_hermite(dst, di, gain, gi, wts, wi, ys, yi):
    w = [wts.reshape(-1)[wi + k * LANES:wi + (k + 1) * LANES] for k in range(6)]
    y = [ys.reshape(-1)[yi + k * LANES:yi + (k + 1) * LANES] for k in range(6)]
    dst.reshape(-1)[di:di + LANES] = gain.reshape(-1)[gi:gi + LANES] * (
        ((w[0] * y[0] + w[1] * y[1]) + w[2] * y[2]) + ((w[3] * y[3] + w[4] * y[4]) + w[5] * y[5]))


def _lanes_outside(flags, x, count, limit):
    rows = x.reshape(-1)[:count * LANES].reshape(count, LANES)
    bad = ~(np.abs(rows) <= limit).all(axis=0)
    flags.reshape(-1)[:LANES] = bad
    return bool(bad.any())


def _lanes_spread(dst, di, stride, src, si, count):
    dst.reshape(-1)[di:di + count * stride:stride] = src.reshape(-1)[si:si + count]


# ---------------------------------------------------------------------------------------
# the generic kernel's forces where they depend on the new state
# ---------------------------------------------------------------------------------------
#: Rows of the coupled force computation (``LinearLoop`` builds them per channel): the
#: sensor ``c``, ``A^T c``, ``(A^T)^2 c``, the instantaneous feedback ``k``, ``A^T k`` and the
#: device's velocity row (its power is ``f * (row . X)``).
_CO_Y, _CO_YD, _CO_YDD, _CO_K, _CO_KD, _CO_POWER = 0, 1, 2, 3, 4, 5


def _coupling_work(n_ch):
    """A chunk's scratch for :func:`_coupled_forces` (allocated once per chunk)."""
    return (np.zeros(n_ch), np.zeros(n_ch), np.zeros(n_ch, dtype=np.bool_), np.zeros(n_ch, dtype=np.bool_),
            np.zeros(n_ch, dtype=np.bool_), np.zeros(n_ch), np.zeros(n_ch), np.zeros((4, n_ch, n_ch)),
            np.zeros((6, n_ch)), np.zeros((2 * n_ch, 2 * n_ch + 1)), np.zeros(n_ch, dtype=np.int64))


def _coupled_forces(node, pc, x, q, ring, lag, g, wl, vl, y_hist, y_road, yd_road, ydd_road, f_lo, f_hi,
                    cubic, coupling, work, f, fd, passed):
    """Every channel's force and rate at `node` for the lanes ``0 .. pc - 1``, where a force
    depends on the new state: a delay shorter than the step (lag 0: the delayed point lies
    on the current step, whose right end is the new node), an instantaneous feedback
    ``k_j . X + kr_j . u`` inside the channel's limiter, or a dissipative-only device.

    The new state is ``q + sum_l (Gamma1_l f_l + Gamma1_dot_l fdot_l)`` (``X(0)`` itself at
    node 0), so every channel's unlimited force and rate are affine in the new forces and
    rates: the channels with a lag-0 point or a feedback solve one linear system
    (Gaussian elimination, partial pivoting; its determinant must be positive, else the
    lane is stopped as diverged, as the paper's kernel does), the others are explicit.
    Then an active set: channels beyond their limit are fixed there (rate zero), a
    dissipative channel whose force would put power in (``f * (u . X_new) > 0``, with the
    other channels' current forces) is fixed at zero, and the free ones are solved again
    until no channel changes (a set that only grows, at most K + 1 solves).
    """
    _, inst, dissipative, rows, dep, inst_road = coupling
    vals, rates, known, ok, zeroed, alpha, beta, d, vq, mat, unknown = work
    n = q.shape[0]
    n_ch = f.shape[0]
    offset = y_hist.shape[2] - 1
    mask = ring.shape[2] - 1
    s = 1 if node > 0 else 0                    # at node 0 the state is given: only rates depend on f(0)
    for p in range(pc):
        implicit = False
        for j in range(n_ch):
            gj = g[j, p]
            lag0 = node > 0 and lag[j, p] == 0 and gj != 0.0
            for r in range(6):
                vq[r, j] = 0.0
            for r in range(6):
                wanted = ((r <= _CO_YDD and lag0 and (r < _CO_YDD or cubic))
                          or ((r == _CO_K or (r == _CO_KD and cubic)) and inst[j])
                          or (r == _CO_POWER and dissipative[j]))
                if wanted:
                    acc = 0.0
                    for i in range(n):
                        acc += rows[j, r, i] * (q[i, p] if node > 0 else x[i, p])
                    vq[r, j] = acc
            vq[_CO_Y, j] += y_road[node, j]
            vq[_CO_YD, j] += yd_road[node, j]
            if cubic:
                vq[_CO_YDD, j] += ydd_road[node, j]
            if inst[j]:
                vq[_CO_K, j] += inst_road[node, 0, j]
                vq[_CO_KD, j] += inst_road[node, 1, j]
            # the delayed value and rate (Hermite on the step of the delayed point)
            jj = node - lag[j, p] - 1
            a = jj & mask
            ya, yda, ydda = ring[j, 0, a, p], ring[j, 1, a, p], ring[j, 2, a, p]
            if lag0:
                yb, ydb, yddb = vq[_CO_Y, j], vq[_CO_YD, j], vq[_CO_YDD, j]
            elif jj == -1:
                yb, ydb, yddb = y_hist[j, 0, offset], y_hist[j, 1, offset], y_hist[j, 2, offset]
            else:
                b = (jj + 1) & mask
                yb, ydb, yddb = ring[j, 0, b, p], ring[j, 1, b, p], ring[j, 2, b, p]
            if not cubic:
                ydda = 0.0
                yddb = 0.0
            al = gj * (((wl[j, 0, p] * ya + wl[j, 1, p] * yda) + wl[j, 2, p] * ydda)
                       + ((wl[j, 3, p] * yb + wl[j, 4, p] * ydb) + wl[j, 5, p] * yddb))
            bt = 0.0
            if cubic:
                bt = gj * (((vl[j, 0, p] * ya + vl[j, 1, p] * yda) + vl[j, 2, p] * ydda)
                           + ((vl[j, 3, p] * yb + vl[j, 4, p] * ydb) + vl[j, 5, p] * yddb))
            # d[0..3, j, l]: derivatives of the force and its rate by f_l and fdot_l
            for l in range(n_ch):
                for c in range(4):
                    d[c, j, l] = 0.0
                if lag0:
                    for c in range(2):
                        d[c, j, l] = gj * ((wl[j, 3, p] * dep[1, _CO_Y, j, l, c] + wl[j, 4, p] * dep[1, _CO_YD, j, l, c])
                                           + wl[j, 5, p] * dep[1, _CO_YDD, j, l, c])
                        if cubic:
                            d[2 + c, j, l] = gj * ((vl[j, 3, p] * dep[1, _CO_Y, j, l, c]
                                                    + vl[j, 4, p] * dep[1, _CO_YD, j, l, c])
                                                   + vl[j, 5, p] * dep[1, _CO_YDD, j, l, c])
                if inst[j]:
                    for c in range(2):
                        d[c, j, l] += dep[s, _CO_K, j, l, c]
                        d[2 + c, j, l] += dep[s, _CO_KD, j, l, c]
            if inst[j]:
                al += vq[_CO_K, j]
                bt += vq[_CO_KD, j]
            alpha[j] = al
            beta[j] = bt if cubic else 0.0
            zeroed[j] = False
            ok[j] = True
            if lag0 or inst[j]:
                known[j] = False
                implicit = True
            else:
                known[j] = True
                vals[j] = al
                rates[j] = beta[j]
                if al > f_hi[j]:
                    vals[j], rates[j], ok[j] = f_hi[j], 0.0, False
                elif al < f_lo[j]:
                    vals[j], rates[j], ok[j] = f_lo[j], 0.0, False
        failed = False
        for _ in range(n_ch + 1):
            if implicit:
                m = 0
                for j in range(n_ch):
                    if not known[j]:
                        unknown[m] = j
                        m += 1
                size = 2 * m if cubic else m
                for ia in range(m):
                    j = unknown[ia]
                    for half in range(2 if cubic else 1):
                        row = ia + half * m
                        rhs = alpha[j] if half == 0 else beta[j]
                        for l in range(n_ch):
                            if known[l]:
                                rhs += d[2 * half, j, l] * vals[l] + d[2 * half + 1, j, l] * rates[l]
                        mat[row, size] = rhs
                        for ib in range(m):
                            l = unknown[ib]
                            mat[row, ib] = (1.0 if (half == 0 and ib == ia) else 0.0) - d[2 * half, j, l]
                            if cubic:
                                mat[row, m + ib] = (1.0 if (half == 1 and ib == ia) else 0.0) - d[2 * half + 1, j, l]
                det = 1.0
                for c in range(size):          # forward elimination, partial pivoting
                    pivot = c
                    for r in range(c + 1, size):
                        if abs(mat[r, c]) > abs(mat[pivot, c]):
                            pivot = r
                    if pivot != c:
                        det = -det
                        for k in range(c, size + 1):
                            mat[c, k], mat[pivot, k] = mat[pivot, k], mat[c, k]
                    det *= mat[c, c]
                    if mat[c, c] == 0.0:
                        break
                    for r in range(c + 1, size):
                        factor = mat[r, c] / mat[c, c]
                        for k in range(c, size + 1):
                            mat[r, k] -= factor * mat[c, k]
                if not det > 0.0:
                    failed = True
                    break
                for c in range(size - 1, -1, -1):     # back substitution
                    acc = mat[c, size]
                    for k in range(c + 1, size):
                        acc -= mat[c, k] * mat[k, size]
                    mat[c, size] = acc / mat[c, c]
                for ia in range(m):
                    j = unknown[ia]
                    vals[j] = mat[ia, size]
                    rates[j] = mat[m + ia, size] if cubic else 0.0
            changed = False
            for j in range(n_ch):                  # saturation (a saturated force is constant)
                if not known[j]:
                    if vals[j] > f_hi[j]:
                        vals[j], rates[j], ok[j], known[j], changed = f_hi[j], 0.0, False, True, True
                    elif vals[j] < f_lo[j]:
                        vals[j], rates[j], ok[j], known[j], changed = f_lo[j], 0.0, False, True, True
            for j in range(n_ch):                  # a dissipative device never puts power in
                if dissipative[j] and not zeroed[j]:
                    rate = vq[_CO_POWER, j]
                    for l in range(n_ch):
                        rate += dep[s, _CO_POWER, j, l, 0] * vals[l] + dep[s, _CO_POWER, j, l, 1] * rates[l]
                    if vals[j] * rate > 0.0:
                        vals[j], rates[j], ok[j], known[j], zeroed[j], changed = 0.0, 0.0, False, True, True, True
            if not changed:
                break
            implicit = False
            for j in range(n_ch):
                implicit = implicit or not known[j]
        if failed:           # no solution of the implicit step: stopped by the safety net
            for i in range(n):
                if node > 0:
                    q[i, p] = math.inf
                else:
                    x[i, p] = math.inf
            for j in range(n_ch):
                f[j, p] = 0.0
                fd[j, p] = 0.0
            continue
        for j in range(n_ch):
            f[j, p] = vals[j]
            fd[j, p] = rates[j] if cubic else 0.0
            passed[j, p] = ok[j]


def _generic_chunk(p0, p1, phi, g0, g1, d0, d1, road_term, sens, sens_a, sens_aa, cb, cab,
                   y_road, yd_road, ydd_road, out_c, out_d, out_road, gains, lags, w, v, jumps,
                   f_lo, f_hi, y_hist, x_init, limit, cubic, save_every, ring_length,
                   states, outputs, diverged, coupling):
    """Particles ``p0 .. p1 - 1`` (at most :data:`LANES`) over the whole run; see
    :func:`_generic_batch`."""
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


def _generic_batch(phi, g0, g1, d0, d1, road_term, sens, sens_a, sens_aa, cb, cab, y_road, yd_road,
                   ydd_road, out_c, out_d, out_road, gains, lags, w, v, jumps, f_lo, f_hi, y_hist, x_init, limit, cubic,
                   save_every, ring_length, states, outputs, diverged, coupling):
    """Every particle, :data:`LANES` at a time (a chunk's particles run side by side), and
    the last :data:`SMALL_LANES` or fewer in one chunk of the small build.

    Shapes (n states, K channels, P particles, N steps, O outputs): ``phi`` (n, n);
    ``g0, g1, d0, d1`` (n, K): the channels' force columns of Gamma0, Gamma1, Gamma0_dot,
    Gamma1_dot; ``road_term`` (N, n); ``sens, sens_a, sens_aa`` (K, n): ``c_j``,
    ``A^T c_j``, ``(A^T)^2 c_j``; ``cb, cab`` (K, K): ``c_j . b_l``, ``(A^T c_j) . b_l``;
    ``y_road, yd_road, ydd_road`` (N + 1, K): the road's part of ``y_j`` and its rates at the
    nodes; ``out_c`` (O, n), ``out_d`` (O, K), ``out_road`` (N + 1, O); ``gains``, ``lags``
    (K, P); ``w, v`` (K, 6, P): interpolation weights; ``jumps`` (K, 3, n, P); ``f_lo, f_hi``
    (K,); ``y_hist`` (K, 3, offset + 1); ``states`` (P, n_save, n) or (P, 0, n); ``outputs``
    (P, O, n_save); ``diverged`` (P,): the node where a particle left ``limit``, or -1;
    ``coupling``: ``(active, inst (K,), dissipative (K,), rows (K, 6, n), dep (2, 6, K, K, 2),
    inst_road (N + 1, 2, K))`` of :func:`_coupled_forces` (``active`` False: every force is
    explicit and the tuple is not read further).
    """
    start, stop = 0, gains.shape[1]
    while stop - start > SMALL_LANES:
        end = min(start + LANES, stop)
        _generic_chunk_(start, end, phi, g0, g1, d0, d1, road_term, sens, sens_a, sens_aa, cb, cab,
            y_road, yd_road, ydd_road, out_c, out_d, out_road, gains, lags, w, v, jumps, f_lo,
            f_hi, y_hist, x_init, limit, cubic, save_every, ring_length, states, outputs,
            diverged, coupling)
        start = end
    if start < stop:
        _generic_chunk_small_(start, stop, phi, g0, g1, d0, d1, road_term, sens, sens_a, sens_aa, cb, cab,
            y_road, yd_road, ydd_road, out_c, out_d, out_road, gains, lags, w, v, jumps, f_lo,
            f_hi, y_hist, x_init, limit, cubic, save_every, ring_length, states, outputs,
            diverged, coupling)
    return 0


def _parallel_generic_batch(threads, phi, g0, g1, d0, d1, road_term, sens, sens_a, sens_aa, cb, cab, y_road, yd_road, ydd_road, out_c,
                   out_d, out_road, gains, lags, w, v, jumps, f_lo, f_hi, y_hist, x_init, limit, cubic,
                   save_every, ring_length, states, outputs, diverged, coupling):
    """:func:`_generic_batch` with the particles shared among numba's threads.

    One share per thread, in units of :data:`SMALL_LANES` particles as equal as they go (40
    particles on 2 threads: 8 + 8 + 4 lanes each, not 3 and 2 chunks of 8). Each lane's
    arithmetic is its own, so the numbers do not depend on the shares or the chunk widths.
    `threads`: numba's thread count (an argument: a compiled ``numba.get_num_threads`` would
    keep the function out of the on-disk cache). The chunk loop is written out here as in
    :func:`_generic_batch`, not shared through a compiled helper: numba optimises a linked
    callee again inside each caller, and the helper doubled the cold compile time.
    """
    p_total = gains.shape[1]
    units = (p_total + SMALL_LANES - 1) // SMALL_LANES
    shares = max(1, min(threads, units))
    for t in _prange(shares):
        start = min(t * units // shares * SMALL_LANES, p_total)
        stop = min((t + 1) * units // shares * SMALL_LANES, p_total)
        while stop - start > SMALL_LANES:
            end = min(start + LANES, stop)
            _generic_chunk_(start, end, phi, g0, g1, d0, d1, road_term, sens, sens_a, sens_aa, cb, cab,
                y_road, yd_road, ydd_road, out_c, out_d, out_road, gains, lags, w, v, jumps, f_lo,
                f_hi, y_hist, x_init, limit, cubic, save_every, ring_length, states, outputs,
                diverged, coupling)
            start = end
        if start < stop:
            _generic_chunk_small_(start, stop, phi, g0, g1, d0, d1, road_term, sens, sens_a, sens_aa, cb, cab,
                y_road, yd_road, ydd_road, out_c, out_d, out_road, gains, lags, w, v, jumps, f_lo,
                f_hi, y_hist, x_init, limit, cubic, save_every, ring_length, states, outputs,
                diverged, coupling)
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
