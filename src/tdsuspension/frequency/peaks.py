"""Peaks of a magnitude curve, judged beyond the window and refined on the exact curve."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..limits import OMEGA_RANGE

__all__ = ["Peak", "PEAK_CONTEXT", "peak_search"]

#: Peaks are judged on the curve continued this factor beyond each end of the grid.
PEAK_CONTEXT = 10.0


@dataclass(frozen=True)
class Peak:
    """A local maximum of a magnitude curve."""

    omega_rad_s: float
    magnitude: float

    @property
    def frequency_hz(self) -> float:
        return self.omega_rad_s / (2.0 * math.pi)

    def to_dict(self) -> dict[str, float]:
        return {"omega_rad_s": self.omega_rad_s, "frequency_hz": self.frequency_hz,
                "magnitude": self.magnitude}


def peak_search(curve, omega, magnitude, min_prominence: float) -> list[Peak]:
    """Interior local maxima of a sampled curve ``magnitude`` on the grid ``omega`` (rad/s),
    refined on the exact magnitude function ``curve(omega) -> |H|``.

    The prominence (at least `min_prominence` times the largest sampled value) is measured
    on the curve continued (exactly, 200 log-spaced points each side) a factor
    :data:`PEAK_CONTEXT` beyond both ends of the grid, so that a resonance just inside the
    window is not lost because the window cuts its flank; only maxima inside the grid are
    returned. Each grid maximum ``i`` is refined on ``[omega[i-1], omega[i+1]]`` with
    Brent's bounded method on `curve`.
    """
    from scipy import signal  # slow imports (~1 s together), needed only here
    from scipy.optimize import minimize_scalar

    omega = np.asarray(omega, dtype=float)
    mag = np.asarray(magnitude, dtype=float)
    low = max(OMEGA_RANGE[0], omega[0] / PEAK_CONTEXT)
    high = min(OMEGA_RANGE[1], omega[-1] * PEAK_CONTEXT)
    before = np.geomspace(low, omega[0], 201)[:-1] if low < omega[0] else np.empty(0)
    after = np.geomspace(omega[-1], high, 201)[1:] if high > omega[-1] else np.empty(0)
    curve_context = np.concatenate([curve(before), mag, curve(after)])
    found, _ = signal.find_peaks(curve_context, prominence=min_prominence * float(np.max(mag)))
    found = found - before.size
    interior = found[(found >= 1) & (found <= mag.size - 2)]
    peaks = []
    for i in interior:
        lo, hi = float(omega[i - 1]), float(omega[i + 1])
        res = minimize_scalar(lambda w: -float(curve(np.array([w]))[0]), bounds=(lo, hi),
                              method="bounded", options={"xatol": 1e-10 * max(1.0, hi)})
        w_best = float(res.x) if -res.fun >= mag[i] else float(omega[i])
        peaks.append(Peak(omega_rad_s=w_best, magnitude=float(curve(np.array([w_best]))[0])))
    return peaks
