"""Closed-loop transfer functions of a plant from the road to its outputs and nodes, and
the gain- and delay-free parts of one channel's loop."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._validation import check_choice, check_names
from ..errors import ParameterError
from ..plant import as_plant
from .inputs import _check_omega, response_points
from .loop import _closed_loop, _Loop, _Readings, _unit_force
from .quasistatic import _DeferredRows, _QuasiStatic, _rows

__all__ = ["transfer_function", "point_accelerations", "ChannelResponses", "channel_responses"]


def _plant_outputs(plant, names, loop: _Loop, qs: _QuasiStatic) -> dict[str, np.ndarray]:
    """The named outputs of the plant from a solved loop (complex amplitudes at ``s = i omega``)."""
    m = plant.matrices
    n = plant.n_dof
    rows = [plant.output_names.index(name) for name in names]
    acceleration = np.array([plant.outputs[i].quantity == "acceleration" for i in rows])
    # s^2 T Q for an acceleration: no cancellation of nearly equal spring and damper forces
    position = np.array([plant._node_row(plant.outputs[i].of, float) if a else m.C_y[i][n:]
                         for i, a in zip(rows, acceleration)]).reshape(len(rows), n)
    velocity = np.where(acceleration[:, None], 0.0, m.C_y[rows][:, :n])
    readings = _Readings(position=position, velocity=velocity,
                         force=np.where(acceleration[:, None], 0.0, m.D_y[rows]),
                         exact=_DeferredRows(qs, "outputs", rows),
                         road=np.where(acceleration[:, None], 0.0, m.F_y[rows]),
                         road_rate=np.where(acceleration[:, None], 0.0, m.G_y[rows]))
    values = loop.read(readings)
    return {name: values[..., k] * (loop.s**2 if acceleration[k] else 1.0) for k, name in enumerate(names)}



def transfer_function(plant, omega, *, outputs=None, gains=None, delays=None, speed: float | None = None,
                      track: str | None = None, state_gain=None, road_gain=None) -> dict[str, np.ndarray]:
    """Closed-loop transfer functions of a plant from the road to its outputs.

    With every delayed channel ``f_j = g_j e^{-s tau_j} (d_j + s v_j) . Q`` and the
    instantaneous feedback ``f = K_x X + K_r r`` the second-order form gives
    ``Z(s) Q = (K_road + s C_road + B K_r) u``,
    ``Z(s) = M s^2 + C s + K - B (K_v s + K_d) - sum_j g_j e^{-s tau_j} B_{a_j} (d_j + s v_j)^T``,
    where ``u_c = e^{-s delta_c}`` is the road under contact c with its wheelbase delay
    ``delta_c`` and ``K_x = [K_v, K_d]`` in the state order ``X = [q'; q]``. Accelerations
    are ``s^2 T Q``, the other outputs follow from the output matrices; an output whose
    terms nearly cancel at a low frequency (a deflection, a tyre load: a small difference
    of two displacements of the road's size) is read from the exact static response
    instead (``docs/frequency.md``), to about 1e-13 relative from 1e-3 to 1e3 rad/s.

    Parameters
    ----------
    plant : Plant
        Or an adapter carrying one (the paper's ``VehicleModel``).
    omega : float or array_like, shape (n,)
        Angular frequencies, rad/s (>= 0).
    outputs : sequence of str, optional
        Output names (default all of the plant's).
    gains, delays : array_like, shape (..., n_channels), optional
        The channels' gains and delays (default the plant's own); leading axes give a batch.
    speed : float, optional
        m/s, for the wheelbase delays (default :data:`DEFAULT_SPEED`; irrelevant with one
        contact position).
    track : str, optional
        Excite only this track (``"left"``, ``"right"``); default every track with the
        same profile.
    state_gain : array_like, shape (n_actuators, 2 n_dof), optional
        ``K_x``, N per m/s and N per m (default none).
    road_gain : array_like, shape (n_actuators, n_contacts), optional
        ``K_r``, N/m, on the road displacement under each contact (default none).

    Returns
    -------
    dict of str -> complex ndarray, shape (..., n)
        Output per unit road displacement.
    """
    plant = as_plant(plant)
    omega = _check_omega(omega)
    names = _output_names(plant, outputs)
    loop, qs = _closed_loop(plant, omega, gains=gains, delays=delays, speed=speed, track=track,
                            state_gain=state_gain, road_gain=road_gain)
    return _plant_outputs(plant, names, loop, qs)


def _output_names(plant, outputs) -> tuple[str, ...]:
    return plant.output_names if outputs is None else tuple(check_names("outputs", outputs, plant.output_names))


def _point_names(plant, points) -> tuple[str, ...]:
    allowed = response_points(plant)
    return allowed if points is None else tuple(check_names("points", points, allowed))


def _node_accelerations(plant, names, loop: _Loop, qs) -> dict[str, np.ndarray]:
    """``s^2 T_P Q`` of the named nodes from a solved loop."""
    allowed = response_points(plant)
    rows = np.array([plant._node_row(name, float) for name in names]).reshape(-1, plant.n_dof)
    readings = _Readings(position=rows, velocity=np.zeros_like(rows),
                         force=np.zeros((len(names), len(plant.actuators))),
                         exact=_rows(qs.nodes, [allowed.index(name) for name in names]))
    values = loop.read(readings)
    return {name: loop.s**2 * values[..., k] for k, name in enumerate(names)}


def closed_loop_responses(plant, omega, *, outputs=None, points=None, speed: float | None = None,
                          track: str | None = None) -> tuple[dict, dict]:
    """The named outputs (:func:`transfer_function`) and node accelerations
    (:func:`point_accelerations`) from one solve of the closed loop, per unit road
    displacement; ``outputs`` or ``points`` may be ``()``."""
    plant = as_plant(plant)
    omega = _check_omega(omega)
    out_names, point_names = _output_names(plant, outputs), _point_names(plant, points)
    loop, qs = _closed_loop(plant, omega, gains=None, delays=None, speed=speed, track=track,
                            state_gain=None, road_gain=None)
    return (_plant_outputs(plant, out_names, loop, qs) if out_names else {},
            _node_accelerations(plant, point_names, loop, qs) if point_names else {})


@dataclass(frozen=True)
class ChannelResponses:
    """The parts of the closed loop of one delayed channel that do not depend on its
    gain and delay, at a set of frequencies.

    With ``gamma = g e^{-i omega tau}`` the channel's force per unit road displacement is
    ``f = gamma alpha / (1 - gamma beta)`` (Sherman-Morrison on
    ``(Z_0 - gamma b sigma^T) Q = r``: ``alpha = sigma . Z_0^-1 r``,
    ``beta = sigma . Z_0^-1 b``), and every output is ``H = passive + forced f``.

    Attributes
    ----------
    omega : ndarray, shape (n,)
        rad/s.
    passive, forced : dict of str -> complex ndarray, shape (n,)
        Output per unit road displacement with no force, and per unit actuator force
        with no road.
    alpha, beta : complex ndarray, shape (n,)
        ``alpha`` per unit road displacement (the sensor's units per m), ``beta`` per N.
    """

    omega: np.ndarray
    passive: dict = field(repr=False)
    forced: dict = field(repr=False)
    alpha: np.ndarray = field(repr=False)
    beta: np.ndarray = field(repr=False)

    def closed_loop(self, g, tau) -> dict[str, np.ndarray]:
        """H for a batch of ``(g, tau)`` (broadcast arrays, shape (...)), shape (..., n)."""
        g = np.asarray(g, dtype=float)[..., None]
        tau = np.asarray(tau, dtype=float)[..., None]
        gamma = g * np.exp(-1j * tau * self.omega)
        force = gamma * self.alpha / (1.0 - gamma * self.beta)
        return {k: self.passive[k] + self.forced[k] * force for k in self.passive}


def channel_responses(plant, omega, *, channel: str | None = None, outputs=None, speed: float | None = None,
                      track: str | None = None) -> ChannelResponses:
    """The gain- and delay-free parts of one delayed channel's loop (:class:`ChannelResponses`).

    Parameters
    ----------
    plant : Plant
        The plant; its other channels are left open (their gains do not enter).
    omega : array_like, shape (n,)
        Angular frequencies, rad/s (> 0).
    channel : str, optional
        The channel's name (default the plant's only channel).
    outputs, speed, track
        As in :func:`transfer_function`.

    Returns
    -------
    ChannelResponses
        ``closed_loop(g, tau)`` equals :func:`transfer_function` with the channel's
        gain and delay (tested).
    """
    plant = as_plant(plant)
    omega = _check_omega(omega, positive=True)
    names = _output_names(plant, outputs)
    if channel is None:
        if len(plant.channels) != 1:
            raise ParameterError(f"channel = None is not allowed for a plant with {len(plant.channels)} "
                                 f"delayed channels: name one of {', '.join(plant.channel_names) or '(none)'}",
                                 parameter="channel")
        channel = plant.channel_names[0]
    check_choice("channel", channel, plant.channel_names)
    j = plant.channel_names.index(channel)
    ch = plant.channels[j]
    m = plant.matrices
    n = plant.n_dof
    s = 1j * omega
    a = plant.actuator_names.index(ch.actuator)
    passive_loop, qs = _closed_loop(plant, omega, gains=np.zeros(len(plant.channels)),
                                    delays=np.zeros(len(plant.channels)), speed=speed, track=track,
                                    state_gain=None, road_gain=None)
    forced_loop = _unit_force(plant, s, a, qs)
    sensor = _Readings(position=m.sensors[j:j + 1, n:], velocity=m.sensors[j:j + 1, :n],
                       force=np.zeros((1, len(plant.actuators))), exact=_rows(qs.sensors, [j]))
    alpha, beta = passive_loop.read(sensor)[..., 0], forced_loop.read(sensor)[..., 0]
    passive = _plant_outputs(plant, names, passive_loop, qs)
    forced = _plant_outputs(plant, names, forced_loop, qs)
    return ChannelResponses(omega=omega, passive=passive, forced=forced, alpha=alpha, beta=beta)


def point_accelerations(plant, omega, *, points=None, gains=None, delays=None, speed: float | None = None,
                        track: str | None = None) -> dict[str, np.ndarray]:
    """Vertical acceleration of masses and body points per unit road displacement.

    ``s^2 T_P Q`` with the closed loop of :func:`transfer_function` (the same solve)
    and ``T_P`` the point's row (``z_P = z - (x_P - x_B) theta + (y_P - y_B) phi``).

    Parameters
    ----------
    plant : Plant
    omega : array_like, shape (n,)
        rad/s (>= 0).
    points : sequence of str, optional
        Mass, body or point names (default :func:`response_points`).
    gains, delays, speed, track
        As in :func:`transfer_function`.

    Returns
    -------
    dict of str -> complex ndarray, shape (..., n)
        (m/s^2) per m of road.
    """
    plant = as_plant(plant)
    omega = _check_omega(omega)
    names = _point_names(plant, points)
    loop, qs = _closed_loop(plant, omega, gains=gains, delays=delays, speed=speed, track=track,
                            state_gain=None, road_gain=None)
    return _node_accelerations(plant, names, loop, qs)

