"""The exact stationary covariance of a delay-free loop under white road velocity: the
loop in road-relative coordinates solves a Lyapunov equation."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .checks import _check_stable
from .road_spectrum import RoadSpectrum


def _lyapunov_applies(plant, spectrum: RoadSpectrum) -> str | None:
    """Why the Lyapunov method does not apply (None when it does)."""
    if not spectrum.white_velocity:
        return "the road velocity is not white on the whole axis"
    if any(c.delay > 0 and c.gain != 0 for c in plant.channels):
        return "the loop has a delay"
    if len({c.x for c in plant.contacts}) > 1:
        return "the contacts see the road at different times (wheelbase delays)"
    n, one = plant.n_dof, _heave_vector(plant)
    for j, ch in enumerate(plant.channels):
        if ch.gain != 0 and abs(plant.matrices.sensors[j][n:] @ one) > 0:
            return (f"channel {ch.name!r} measures an absolute displacement (the road's random walk "
                    "enters through the feedback)")
    return None


def _heave_vector(plant) -> np.ndarray:
    """The rigid vertical translation: every heave coordinate 1, rotations 0."""
    one = np.zeros(plant.n_dof)
    i = 0
    for part in (*plant.masses, *plant.bodies):
        one[i] = 1.0
        i += len(part.dof_names)
    return one


@dataclass(frozen=True, eq=False)
class _RelativeLoop:
    """The delay-free loop in road-relative coordinates ``X = [q'; q - 1 r]`` driven by the
    white road velocity: ``X' = a X + b_w r'``, outputs ``rows X``, covariance ``p``."""

    a: np.ndarray
    rows: np.ndarray
    b_w: np.ndarray
    p: np.ndarray
    unbounded: np.ndarray
    feedthrough: np.ndarray
    offset: np.ndarray


def _relative_loop(plant, spectrum: RoadSpectrum) -> _RelativeLoop:
    import scipy.linalg

    m = plant.matrices
    n = plant.n_dof
    one = _heave_vector(plant)
    # X = [q'; q - 1 r] with white w = r': K 1 = K_road 1 and C 1 = C_road 1 cancel the
    # road displacement, leaving the input [M^-1 C_road 1; -1] w
    a = np.array(m.A)
    rows = np.array(m.C_y)
    for j, ch in enumerate(plant.channels):
        if ch.gain == 0:
            continue
        column = m.B_x[:, plant.actuator_names.index(ch.actuator)]
        a = a + ch.gain * np.outer(column, m.sensors[j])
        rows = rows + ch.gain * np.outer(m.D_y[:, plant.actuator_names.index(ch.actuator)], m.sensors[j])
    # the one verdict of the stability package (a root on the axis up to rounding is not
    # stable), on this matrix: the delay-free loop in other coordinates
    _check_stable(plant)
    b_w = np.concatenate([np.linalg.solve(m.M, m.C_road @ np.ones(len(plant.contacts))), -one])
    offset = rows[:, n:] @ one + m.F_y @ np.ones(len(plant.contacts))   # response to a static offset
    feedthrough = m.G_y @ np.ones(len(plant.contacts))                   # white noise straight through
    q = 2.0 * math.pi**2 * spectrum.level      # two-sided intensity of r' (one-sided G_v / 2)
    p = scipy.linalg.solve_continuous_lyapunov(a, -q * np.outer(b_w, b_w))
    scale = np.abs(rows).max(axis=1) + np.abs(m.F_y).max(axis=1, initial=0.0) + 1e-300
    unbounded = (np.abs(offset) > 1e-9 * scale) | (feedthrough != 0)
    return _RelativeLoop(a=a, rows=rows, b_w=b_w, p=p, unbounded=unbounded, feedthrough=feedthrough,
                         offset=offset)


def _lyapunov(plant, spectrum: RoadSpectrum, names) -> dict[str, float]:
    loop = _relative_loop(plant, spectrum)
    out = {}
    for name in names:
        i = plant.output_names.index(name)
        if loop.unbounded[i]:
            out[name] = math.inf
        else:
            out[name] = float(math.sqrt(max(loop.rows[i] @ loop.p @ loop.rows[i], 0.0)))
    return out

