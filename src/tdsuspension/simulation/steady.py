"""The exact steady state of a stable loop on a road of sinusoids (the check of a run)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..errors import ParameterError
from ..plant import as_plant

__all__ = ["steady_state_response"]


def steady_state_response(plant, road, t, *, outputs: Sequence[str] | None = None,
                          speed: float | None = None) -> dict[str, np.ndarray]:
    """Exact steady-state outputs for a road that is a sum of sinusoids.

    ``y(t) = sum_i a_i |H(w_i)| sin(w_i t + phi_i + arg H(w_i))`` with ``H`` the plant's
    closed-loop transfer function at the road's lines
    (:func:`tdsuspension.frequency.transfer_function`, delay factors
    ``e^{-i w tau}``), summed by :func:`tdsuspension.frequency.line_steady_state`, the one
    implementation of this sum. Meaningful only for a stable closed loop.

    Parameters
    ----------
    plant : Plant or adapter carrying one (a ``VehicleModel``)
    road : Road
        A road with ``has_spectrum`` (harmonic, multisine, random).
    t : array_like, shape (n,)
        Times, s.
    outputs : sequence of str, optional
        The plant's output names (default all).
    speed : float, optional
        m/s, for the wheelbase delays of a plant with several contacts.

    Returns
    -------
    dict of str -> ndarray, shape (n,)
    """
    from ..frequency import line_steady_state, transfer_function

    plant = as_plant(plant)
    if not getattr(road, "has_spectrum", False):
        raise ParameterError(f"road = {type(road).__name__} is not allowed: must be a sum of sinusoids "
                             "(harmonic, multisine, random)", parameter="road")
    lines = road.sinusoids()
    names = plant.output_names if outputs is None else ((outputs,) if isinstance(outputs, str) else tuple(outputs))
    h = transfer_function(plant, lines.omega, outputs=names, speed=speed)
    return line_steady_state(h, lines.amplitude, lines.phase, lines.omega, t)
