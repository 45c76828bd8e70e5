"""The generic kernel's lane operations (numba intrinsics, ``LANES`` particles side by
side) and its force step where a force depends on the new state."""

from __future__ import annotations

import math

import numpy as np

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
