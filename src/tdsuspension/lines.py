"""The steady state of a linear loop driven by a sum of sinusoids (road lines), from its
transfer functions at the lines: the signal, its stationary RMS and its peak bound.

No plant here: the transfer functions come from :func:`tdsuspension.frequency.transfer_function`
(re-exported as ``tdsuspension.frequency.line_statistics`` and ``line_steady_state``).
"""

from __future__ import annotations

import numpy as np

__all__ = ["line_statistics", "line_steady_state"]


def line_statistics(responses: dict, amplitude, phase, omega) -> tuple[dict, dict]:
    """Stationary RMS and peak bound of the steady state to a sum of sinusoids.

    For a road ``x_r = sum_i a_i sin(omega_i t + phi_i)`` and transfer functions ``H`` at
    its lines, the steady-state output is ``y = sum_i a_i |H_i| sin(omega_i t + phi_i +
    arg H_i)``: its long-time mean square is ``sum_i a_i^2 |H_i|^2 / 2`` for distinct
    frequencies (lines of one frequency are first added as phasors), and ``max_t |y| <=
    sum_i a_i |H_i|`` -- exact for one line, an upper bound for several (attained for
    rationally independent frequencies).

    Parameters
    ----------
    responses : dict of str -> complex ndarray, shape (..., n_lines)
        H at the lines (any leading axes, e.g. particles).
    amplitude, phase, omega : array_like, shape (n_lines,)
        The lines (m, rad, rad/s).

    Returns
    -------
    (rms, peak_bound) : dicts of str -> ndarray, shape (...)
    """
    amplitude = np.asarray(amplitude, dtype=float)
    omega = np.asarray(omega, dtype=float)
    unique, inverse = np.unique(omega, return_inverse=True)
    rms, peak = {}, {}
    for name, h in responses.items():
        amp = np.abs(h) * amplitude
        peak[name] = np.sum(amp, axis=-1)
        if unique.size == omega.size:          # distinct frequencies: the cross terms average out
            rms[name] = np.sqrt(np.sum(amp * amp, axis=-1) / 2.0)
        else:                                  # lines of one frequency add as phasors first
            groups = (inverse[:, None] == np.arange(unique.size)[None, :]).astype(complex)
            phasor = amplitude * np.exp(1j * np.asarray(phase, dtype=float))
            rms[name] = np.sqrt(np.sum(np.abs((h * phasor) @ groups) ** 2, axis=-1) / 2.0)
    return rms, peak


def line_steady_state(responses: dict, amplitude, phase, omega, t) -> dict[str, np.ndarray]:
    """The exact steady state of a linear loop driven by a sum of sinusoids, at times `t`.

    For a road ``x_r = sum_i a_i sin(omega_i t + phi_i)`` and transfer functions ``H`` at
    its lines, ``y(t) = sum_i a_i |H_i| sin(omega_i t + phi_i + arg H_i)
    = Im(sum_i a_i H_i e^{i (omega_i t + phi_i)})``.

    Parameters
    ----------
    responses : dict of str -> complex ndarray, shape (..., n_lines)
        H at the lines (any leading axes, e.g. particles).
    amplitude, phase, omega : array_like, shape (n_lines,)
        The lines (m, rad, rad/s).
    t : array_like, shape (n,)
        Times, s.

    Returns
    -------
    dict of str -> ndarray, shape (..., n)
    """
    amplitude = np.asarray(amplitude, dtype=float)
    phase = np.asarray(phase, dtype=float)
    omega = np.asarray(omega, dtype=float)
    t = np.asarray(t, dtype=float)
    rotation = np.exp(1j * (np.multiply.outer(omega, t) + phase[:, None]))          # (L, n)
    return {name: ((h * amplitude) @ rotation).imag for name, h in responses.items()}
