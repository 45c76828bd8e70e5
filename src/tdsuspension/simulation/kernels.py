"""The compiled loops (numba), compiled on first use and cached on disk: :func:`_kernel`
returns one by name. The loops live by role: :mod:`.kernel_unrolled` (one channel on six
states, hand-unrolled), :mod:`.kernel_lanes` and :mod:`.kernel_generic` (any plant, particles
in SIMD lanes); here the small loops every engine shares (the road's samples and its part of
each step, the exponential of a small matrix, the per-particle preparation)."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from . import kernel_generic, kernel_lanes, kernel_unrolled
from .kernel_lanes import GENERIC_BLOCK, LANES, SMALL_LANES  # noqa: F401
from .kernel_unrolled import (_N_ROWS, _ROW_C, _ROW_CA, _ROW_CAA, _ROW_D0, _ROW_D1, _ROW_FOLD,  # noqa: F401
                              _ROW_G0, _ROW_G1, _ROW_K, _ROW_KA, _ROW_V, PARALLEL_PARTICLES)

_KERNELS: dict[str, Callable] = {}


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


_expm = _expm_loop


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
    global _expm
    if name in _KERNELS:
        return _KERNELS[name]
    import numba

    if name == "batch":
        # contract: fused multiply-adds (no reassociation: the sums keep their order)
        u = kernel_unrolled
        u._particle = numba.njit(cache=True, fastmath={"contract"})(u._particle_loop)
        u._outputs = numba.njit(cache=True, fastmath={"contract"})(u._outputs_pass)
        u._one_particle = numba.njit(cache=True)(u._one_particle_step)
        _KERNELS[name] = numba.njit(cache=True)(u._batch_loop)
    elif name == "parallel_batch":
        _kernel("batch")
        kernel_unrolled._prange = numba.prange
        _KERNELS[name] = numba.njit(cache=True, parallel=True)(kernel_unrolled._parallel_batch_loop)
    elif name == "generic":
        # compiled before the chunk builds, which copy the module's globals
        k = kernel_generic
        k._coupling_work_ = numba.njit(cache=True)(kernel_lanes._coupling_work)
        k._coupled_forces_ = numba.njit(cache=True, fastmath={"contract"}, error_model="numpy",
                                        boundscheck=False)(kernel_lanes._coupled_forces)
        k._generic_chunk_ = k._chunk_build(LANES, numba)
        k._generic_chunk_small_ = k._chunk_build(SMALL_LANES, numba)
        _KERNELS[name] = numba.njit(cache=True)(k._generic_batch)
    elif name == "parallel_generic":
        _kernel("generic")
        kernel_generic._prange = numba.prange
        compiled = numba.njit(cache=True, parallel=True)(kernel_generic._parallel_generic_batch)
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
