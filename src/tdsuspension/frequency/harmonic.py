"""The steady state of a plant on a harmonic road."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validation import check_real
from ..plant import as_plant
from .transfer import transfer_function

__all__ = ["HarmonicSteadyState", "harmonic_steady_state"]


@dataclass(frozen=True)
class HarmonicSteadyState:
    """Steady-state response to ``x_r(t) = amplitude * sin(omega t)``.

    Each output is ``y(t) = amplitudes[name] * sin(omega t + phases[name])``.
    """

    omega: float
    amplitude: float
    amplitudes: dict[str, float]
    phases: dict[str, float]

    def rms(self, name: str) -> float:
        """RMS over a whole period, ``amplitude / sqrt(2)``."""
        return self.amplitudes[name] / math.sqrt(2.0)

    def to_dict(self) -> dict[str, object]:
        return {"omega_rad_s": self.omega, "road_amplitude_m": self.amplitude,
                "amplitudes": dict(self.amplitudes), "phases_rad": dict(self.phases)}


def harmonic_steady_state(plant, omega: float, amplitude: float, *, outputs=None, speed: float | None = None,
                          track: str | None = None) -> HarmonicSteadyState:
    """Steady-state amplitudes and phases for a sinusoidal road (see :class:`HarmonicSteadyState`).

    Parameters
    ----------
    plant : Plant
        Or an adapter carrying one (the paper's ``VehicleModel``), with its channels' gains
        and delays; the steady state exists only where the closed loop is stable.
    omega : float
        rad/s (> 0).
    amplitude : float
        Road amplitude, m (>= 0).
    outputs : sequence of str, optional
        Output names (default all of the plant's).
    speed, track
        As in :func:`~tdsuspension.frequency.transfer_function`.

    Examples
    --------
    The paper's harmonic case, ``x_r = 0.05 sin(6.6 t)`` m, passive suspension:

    >>> from tdsuspension.models import load_model
    >>> ss = harmonic_steady_state(load_model("seat-quarter-car"), 6.6, 0.05)
    >>> round(ss.amplitudes["tire_dynamic_load"])
    1671
    """
    plant = as_plant(plant)
    omega = check_real("omega", omega, positive=True)
    amplitude = check_real("amplitude", amplitude, nonnegative=True)
    h = transfer_function(plant, [omega], outputs=outputs, speed=speed, track=track)
    return HarmonicSteadyState(
        omega=omega, amplitude=amplitude,
        amplitudes={k: float(abs(v[0]) * amplitude) for k, v in h.items()},
        phases={k: float(np.angle(v[0])) for k, v in h.items()},
    )
