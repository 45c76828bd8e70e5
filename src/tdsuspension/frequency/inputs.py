"""What every frequency analysis of a plant starts from: the frequencies, the road under
the contacts, the instantaneous feedback and the nodes whose motion can be read."""

from __future__ import annotations

import numpy as np

from .._validation import check_array, check_choice
from ..errors import ParameterError
from ..plant import as_plant

__all__ = ["DEFAULT_SPEED", "response_points"]

#: Speed at which a model with contacts at several x positions meets a road given in
#: time (the paper's roads), m/s.
DEFAULT_SPEED = 20.0


def _road_input(plant, omega: np.ndarray, *, speed: float | None, track: str | None) -> tuple[np.ndarray, np.ndarray]:
    """The road under each contact per unit road at the front contact, ``u = mask + du``:
    the 0/1 mask of the excited contacts, (n_contacts,), and ``du = mask (e^{-i omega delta_c} - 1)``,
    (n, n_contacts), what the wheelbase delays add (``expm1``: accurate where it is small)."""
    if track is not None:
        check_choice("track", track, sorted({c.track for c in plant.contacts}))
    delays = plant.contact_delays(DEFAULT_SPEED if speed is None else speed)
    mask = np.array([track is None or c.track == track for c in plant.contacts], dtype=float)
    return mask, np.expm1(-1j * np.multiply.outer(omega, delays)) * mask


def _check_omega(omega, *, positive: bool = False) -> np.ndarray:
    """`omega` as a 1-D float array of frequencies, rad/s (> 0 with `positive`, else >= 0)."""
    omega = np.atleast_1d(check_array("omega", omega)).astype(float)
    if omega.size == 0:
        raise ParameterError("omega = [] is not allowed: give at least one frequency, rad/s", parameter="omega",
                             value=omega)
    if omega.ndim != 1:
        raise ParameterError(f"omega has {omega.ndim} dimensions, which is not allowed: must be 1-D",
                             parameter="omega", value=omega)
    bad = omega <= 0 if positive else omega < 0
    if np.any(bad):
        value = float(omega[bad][0])
        bound = "> 0" if positive else ">= 0"
        raise ParameterError(f"omega = {value!r} is not allowed: frequencies must be {bound} rad/s",
                             parameter="omega", value=value)
    return omega


def _state_gain(plant, state_gain, road_gain) -> tuple[np.ndarray, np.ndarray]:
    """The instantaneous feedback ``f = K_x X + K_r r`` as arrays (n_actuators, 2 n) and
    (n_actuators, n_contacts) (zeros when not given)."""
    n_a, n_x, n_c = len(plant.actuators), 2 * plant.n_dof, len(plant.contacts)
    k = np.zeros((n_a, n_x)) if state_gain is None else check_array("state_gain", state_gain, ndim=None)
    r = np.zeros((n_a, n_c)) if road_gain is None else check_array("road_gain", road_gain, ndim=None)
    try:
        k = np.broadcast_to(k, (n_a, n_x))
    except ValueError:
        raise ParameterError(f"state_gain has shape {k.shape}, which is not allowed: must be "
                             f"(actuators, states) = ({n_a}, {n_x})", parameter="state_gain") from None
    try:
        r = np.broadcast_to(r, (n_a, n_c))
    except ValueError:
        raise ParameterError(f"road_gain has shape {r.shape}, which is not allowed: must be "
                             f"(actuators, contacts) = ({n_a}, {n_c})", parameter="road_gain") from None
    return k, r



def response_points(plant) -> tuple[str, ...]:
    """The nodes whose acceleration :func:`point_accelerations` gives by default: every
    point mass, every rigid body's centre of mass and every point on a body."""
    plant = as_plant(plant)
    return tuple([m.name for m in plant.masses] + [b.name for b in plant.bodies] + [p.name for p in plant.points])

