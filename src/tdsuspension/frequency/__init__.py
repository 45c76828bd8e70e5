"""Frequency responses of a plant, with or without delayed feedback.

For a road input ``x_r(t) = Re(X_r e^{i w t})`` the steady state of the (stable) closed
loop is ``q(t) = Re(Q e^{i w t})`` with

``Z(i w) Q = (K_road + i w C_road) u``,
``Z(s) = M s^2 + C s + K - sum_j g_j e^{-s tau_j} B_{a_j} (d_j + s v_j)^T``

from the plant's generic matrices (:class:`~tdsuspension.plant.PlantMatrices`), ``u`` the
road under each contact with its wheelbase delay; every output follows from the output
matrices (:func:`transfer_function`). :func:`frequency_response` gives one
:class:`FrequencyResponse` for any plant, with its peaks.

The paper's Figure 2 plots ``|H1| = w |X_p / X_r|`` and ``|H2| = w |X_s / X_r|``, i.e.
passenger and body acceleration per unit road *velocity*. Its horizontal axis is in
rad/s, although labelled Hz; with Table 1 the passive peaks are ``|H1| = 15.92`` at 6.04 rad/s,
``|H2| = 12.46`` at 5.89 rad/s and 8.17 at 64.9 rad/s, as the paper's text states.

Modules: :mod:`.inputs` (frequencies, road under the contacts), :mod:`.quasistatic` (the
exact quasi-static split), :mod:`.loop` (the closed-loop solve), :mod:`.transfer`
(transfer functions), :mod:`.peaks`, :mod:`.response` (:class:`FrequencyResponse`) and
:mod:`.harmonic` (the steady state on a harmonic road; road lines in :mod:`tdsuspension.lines`).
"""

from __future__ import annotations

from .._deprecation import module_getattr, moved
from ..lines import line_statistics, line_steady_state
from .harmonic import HarmonicSteadyState, harmonic_steady_state
from .inputs import DEFAULT_SPEED, response_points
from .loop import _low_rank_solve
from .peaks import PEAK_CONTEXT, Peak
from .response import PAPER_RESPONSES, FrequencyResponse, default_omega, find_peaks, frequency_response
from .transfer import ChannelResponses, channel_responses, point_accelerations, transfer_function

__all__ = [
    "FrequencyResponse",
    "Peak",
    "HarmonicSteadyState",
    "frequency_response",
    "transfer_function",
    "ChannelResponses",
    "channel_responses",
    "line_steady_state",
    "point_accelerations",
    "response_points",
    "DEFAULT_SPEED",
    "harmonic_steady_state",
    "find_peaks",
    "default_omega",
    "line_statistics",
    "PAPER_RESPONSES",
    "PEAK_CONTEXT",
]


def plant_transfer_function(plant, omega, **options):
    """Deprecated: :func:`transfer_function` (the same arguments)."""
    moved("tdsuspension.frequency.plant_transfer_function", "tdsuspension.frequency.transfer_function")
    return transfer_function(plant, omega, **options)


def plant_frequency_response(plant, omega=None, *, track: str | None = None, speed: float | None = None,
                             aliases=None) -> FrequencyResponse:
    """Deprecated: :func:`frequency_response` (its node accelerations; no aliases unless given)."""
    moved("tdsuspension.frequency.plant_frequency_response", "tdsuspension.frequency.frequency_response")
    return frequency_response(plant, omega, track=track, speed=speed, aliases=dict(aliases or {}))


__getattr__ = module_getattr(__name__, {
    "PlantFrequencyResponse": "tdsuspension.frequency.response:FrequencyResponse",
})
