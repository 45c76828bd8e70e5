"""RMS and peaks of ride quantities over a window, and the constraints of Eq. (16)-(18).

Signals of shape ``(p, n)`` (particles x samples) give results of shape ``(p,)``; a
diverged particle has every metric ``inf`` and fails every constraint.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .._validation import check_choice, check_real
from ..errors import ParameterError

__all__ = ["RIDE_QUANTITIES", "DEFAULT_Z_MAX", "rms", "peak", "RideMetrics", "ride_metrics", "ConstraintCheck", "check_constraints"]


#: The four quantities of the paper's objective (Eq. 15), sigma_1 .. sigma_4.
RIDE_QUANTITIES = ("passenger_acceleration", "body_acceleration", "suspension_deflection",
                   "tire_dynamic_load")


#: Suspension working space z_max of Eq. (16), m. The paper gives no value; 0.1 m is a
#: typical passenger-car rattle space (and above the passive harmonic case's 0.0875 m).
DEFAULT_Z_MAX = 0.1


# ---------------------------------------------------------------------------------------
# RMS and peaks
# ---------------------------------------------------------------------------------------
def rms(x, axis: int = -1) -> np.ndarray:
    """Root mean square over `axis`: ``sqrt(sum x_k^2 / n)`` (the paper's sigma).

    Each series is summed on its own, so a run's value does not depend on the batch it was
    simulated in (numpy sums a 2-D array's rows in another order than a single row)."""
    x = np.moveaxis(_samples("x", x), axis, -1)
    if x.ndim == 1:
        return np.sqrt(np.mean(x * x))
    rows = x.reshape(-1, x.shape[-1])
    return np.sqrt(np.array([np.mean(row * row) for row in rows])).reshape(x.shape[:-1])


def peak(x, axis: int = -1) -> np.ndarray:
    """Largest absolute value over `axis`."""
    return np.max(np.abs(_samples("x", x)), axis=axis)


def _samples(name: str, x) -> np.ndarray:
    """`x` as a float array with at least one sample (a ParameterError naming `name` otherwise;
    NaN and inf are kept: a diverged run's samples)."""
    if x is None or isinstance(x, (str, bytes)):
        raise ParameterError(f"{name} = {x!r} is not allowed: must be an array of samples", parameter=name,
                             value=x)
    try:
        array = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} is not allowed: must be an array of real numbers", parameter=name,
                             value=x) from None
    if array.ndim == 0 or array.size == 0:
        raise ParameterError(f"{name} with shape {array.shape} is not allowed: must hold at least one sample "
                             "along the axis", parameter=name, value=x)
    return array


def _check_result(result) -> None:
    if not (hasattr(result, "outputs") and hasattr(result, "time")):
        raise ParameterError(f"result = {result!r:.60} is not allowed: must be a simulation result "
                             "(SimulationResult)", parameter="result", value=result)


def _window(result, settle: float, until: float | None) -> np.ndarray:
    mask = result.window(settle=settle, until=until)
    if mask.sum() < 2:
        raise ParameterError(
            f"settle = {settle!r} is not allowed: the window [{settle}, "
            f"{result.duration if until is None else until}] s holds fewer than 2 samples"
        )
    return mask


def _mark_unstable(values: np.ndarray, stable: np.ndarray) -> np.ndarray:
    return np.where(stable, values, np.inf)


@dataclass(frozen=True, eq=False)
class RideMetrics:
    """RMS and peak of the ride quantities over a window, per particle.

    Attributes
    ----------
    rms, peak : dict of str -> ndarray, shape (p,)
        Units of the quantities (m/s^2, m, N); ``inf`` for diverged particles.
    stable : ndarray of bool, shape (p,)
    settle, until : float
        The window, s.
    samples : int
        Number of samples in the window.
    """

    rms: dict[str, np.ndarray]
    peak: dict[str, np.ndarray]
    stable: np.ndarray
    settle: float
    until: float
    samples: int

    def to_dict(self, particle: int | None = None) -> dict[str, object]:
        """JSON-ready values; a single particle gives scalars (default: the only one)."""
        if particle is None and self.stable.size == 1:
            particle = 0
        pick = (lambda v: v.tolist()) if particle is None else (lambda v: float(v[particle]))
        return {"rms": {k: pick(v) for k, v in self.rms.items()},
                "peak": {k: pick(v) for k, v in self.peak.items()},
                "window": {"settle": self.settle, "until": self.until, "samples": self.samples}}


def ride_metrics(result, *, settle: float = 0.0, until: float | None = None,
                 quantities: Sequence[str] = RIDE_QUANTITIES) -> RideMetrics:
    """RMS and peak of `quantities` of a :class:`~tdsuspension.simulation.SimulationResult`.

    Parameters
    ----------
    result : SimulationResult
    settle : float
        Start of the window, s (skips the start-up transient).
    until : float, optional
        End of the window, s (default: the end of the run).
    quantities : sequence of str
        Output names (default: the paper's four, Eq. 15).

    Returns
    -------
    RideMetrics
    """
    _check_result(result)
    mask = _window(result, settle, until)
    stable = result.stable
    out_rms, out_peak = {}, {}
    for name in quantities:
        check_choice("quantity", name, result.outputs)
        x = result.outputs[name][:, mask]
        out_rms[name] = _mark_unstable(rms(x), stable)
        out_peak[name] = _mark_unstable(peak(x), stable)
    end = result.duration if until is None else float(until)
    return RideMetrics(rms=out_rms, peak=out_peak, stable=stable.copy(), settle=float(settle),
                       until=end, samples=int(mask.sum()))


# ---------------------------------------------------------------------------------------
# constraints of Eq. (16)-(18)
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class ConstraintCheck:
    """The constraints of Eq. (16)-(18) over a window, per particle.

    ``|x_s - x_u| <= z_max`` (Eq. 16) and ``|k3 (x_u - x_r)| <= F`` with the static tyre
    load ``F = (m_p + m_s + m_u) 9.81`` (Eq. 17-18; the paper prints k2, the tyre
    stiffness k3 is meant).
    """

    z_max: float
    static_load: float
    max_suspension_deflection: np.ndarray
    max_tire_dynamic_load: np.ndarray
    stable: np.ndarray

    @property
    def suspension_travel_ok(self) -> np.ndarray:
        return self.stable & (self.max_suspension_deflection <= self.z_max)

    @property
    def tire_load_ok(self) -> np.ndarray:
        return self.stable & (self.max_tire_dynamic_load <= self.static_load)

    @property
    def satisfied(self) -> np.ndarray:
        return self.suspension_travel_ok & self.tire_load_ok

    def to_dict(self, particle: int | None = None) -> dict[str, object]:
        if particle is None and self.stable.size == 1:
            particle = 0
        pick = (lambda v: v.tolist()) if particle is None else (lambda v: v[particle].item())
        return {"z_max": self.z_max, "static_load": self.static_load,
                "max_suspension_deflection": pick(self.max_suspension_deflection),
                "max_tire_dynamic_load": pick(self.max_tire_dynamic_load),
                "suspension_travel_ok": pick(self.suspension_travel_ok),
                "tire_load_ok": pick(self.tire_load_ok), "satisfied": pick(self.satisfied)}


def check_constraints(result, *, z_max: float = DEFAULT_Z_MAX, settle: float = 0.0,
                      until: float | None = None) -> ConstraintCheck:
    """Check Eq. (16)-(18) on a simulation (see :class:`ConstraintCheck`).

    Parameters
    ----------
    result : SimulationResult
        Must hold the outputs ``suspension_deflection`` and ``tire_dynamic_load``.
    z_max : float
        Suspension working space, m (default :data:`DEFAULT_Z_MAX`).
    settle, until : float
        The window, s.
    """
    _check_result(result)
    z_max = check_real("z_max", z_max, positive=True)
    for name in ("suspension_deflection", "tire_dynamic_load"):
        if name not in result.outputs:
            raise ParameterError(f"output {name!r} is missing from the result, which is not allowed here")
    mask = _window(result, settle, until)
    stable = result.stable
    deflection = _mark_unstable(peak(result.outputs["suspension_deflection"][:, mask]), stable)
    load = _mark_unstable(peak(result.outputs["tire_dynamic_load"][:, mask]), stable)
    return ConstraintCheck(z_max=float(z_max), static_load=result.model.parameters.static_tire_load,
                           max_suspension_deflection=deflection, max_tire_dynamic_load=load,
                           stable=stable.copy())
