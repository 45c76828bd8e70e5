"""Frequency response of the seat-body-wheel model, with or without delayed feedback.

For a road input ``x_r(t) = Re(X_r e^{i w t})`` the steady state of the (stable) closed
loop is ``q(t) = Re(Q e^{i w t})`` with

``Z(i w) Q = k3 e_u X_r``,  ``Z(s) = M s^2 + C s + K - g e^{-s tau} b (d + s v)^T``

(see :mod:`tdsuspension.model`), and every output follows from the state-space output
matrices with ``f = g e^{-i w tau} (d + i w v) . Q``.

The paper's Figure 2 plots ``|H1| = w |X_p / X_r|`` and ``|H2| = w |X_s / X_r|``, i.e.
passenger and body acceleration per unit road *velocity*. Its horizontal axis is in
rad/s, although labelled Hz; with Table 1 the passive peaks are ``|H1| = 15.92`` at 6.04 rad/s,
``|H2| = 12.46`` at 5.89 rad/s and 8.17 at 64.9 rad/s, as the paper's text states.
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np

from ._validation import check_array, check_choice, check_instance, check_names, check_real
from .errors import ParameterError
from .limits import MAX_FREQUENCY_POINTS, OMEGA_RANGE
from .models.paper import OUTPUTS
from .paper.vehicle import VehicleModel

__all__ = [
    "FrequencyResponse",
    "Peak",
    "HarmonicSteadyState",
    "frequency_response",
    "transfer_function",
    "plant_transfer_function",
    "ChannelResponses",
    "channel_responses",
    "line_steady_state",
    "PlantFrequencyResponse",
    "plant_frequency_response",
    "point_accelerations",
    "response_points",
    "DEFAULT_SPEED",
    "harmonic_steady_state",
    "find_peaks",
    "default_omega",
    "line_statistics",
    "PAPER_RESPONSES",
]

#: The paper's Figure 2 quantities: name -> (output, description).
PAPER_RESPONSES = {
    "H1": ("passenger_acceleration", "passenger acceleration per unit road velocity"),
    "H2": ("body_acceleration", "body acceleration per unit road velocity"),
}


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


def _check_plant_omega(plant, omega, *, positive: bool = False) -> np.ndarray:
    from .plant import Plant

    if not isinstance(plant, Plant):
        raise ParameterError(f"plant = {plant!r} is not allowed: must be a Plant")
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


# ---------------------------------------------------------------------------------------
# the quasi-static split Q = (S_0 + s S_1) u + (W_0 + s W_1) f + P, exact (docs/frequency.md)
# ---------------------------------------------------------------------------------------
#: Powers of s in the exact quasi-static terms of Q (0 and 1) and of a reading of Q (0 to 2).
_ORDERS = 2


@dataclass(frozen=True)
class _Exact:
    """An exact linear map of the road under the contacts (`road`) and of the actuator
    forces (`force`), as coefficients of powers of s: ``sum_k s^k (R_k u + F_k f)``.

    ``road[k]`` is ``(matrix, at_mask)``: ``R_k u = at_mask + du @ matrix.T`` for
    ``u = mask + du``, the product with the mask of the excited contacts summed exactly.
    Shapes (rows, c) and (rows,); ``force[k]`` (rows, a).
    """

    road: tuple
    force: tuple

    def value(self, s, du, f) -> tuple[np.ndarray, np.ndarray]:
        """The map's value and the size of its terms, (..., w, rows)."""
        value, size = 0.0, 0.0
        for k, ((matrix, at_mask), forces) in enumerate(zip(self.road, self.force)):
            sk = (s**k)[:, None]
            part, bound = 0.0, 0.0
            if du is not None:
                part = at_mask + du @ matrix.T
                bound = np.abs(at_mask) + np.abs(du) @ np.abs(matrix).T
            if f is not None:
                part = part + f @ forces.T
                bound = bound + np.abs(f) @ np.abs(forces).T
            value = value + sk * part
            size = size + np.abs(sk) * bound
        return value, size


def _exact_solve(a: list, b: list) -> list:
    """``a^-1 b`` in rational arithmetic (Gauss-Jordan), lists of rows."""
    n = len(a)
    rows = [list(a[r]) + list(b[r]) for r in range(n)]
    for col in range(n):
        pivot = next(r for r in range(col, n) if rows[r][col] != 0)
        rows[col], rows[pivot] = rows[pivot], rows[col]
        inverse = Fraction(1) / rows[col][col]
        rows[col] = [v * inverse for v in rows[col]]
        for r in range(n):
            factor = rows[r][col]
            if r != col and factor != 0:
                rows[r] = [v - factor * h for v, h in zip(rows[r], rows[col])]
    return [row[n:] for row in rows]


def _exact_product(a: list, b: list) -> list:
    width = len(b[0]) if b else 0
    return [[sum((row[k] * b[k][c] for k in range(len(row))), Fraction(0)) for c in range(width)] for row in a]


def _exact_add(a: list, b: list) -> list:
    return [[x + y for x, y in zip(ra, rb)] for ra, rb in zip(a, b)]


@dataclass(frozen=True)
class _QuasiStatic:
    """The quasi-static response of the open plant in exact arithmetic, and readers of it.

    ``S_0 = K^-1 K_road``, ``S_1 = K^-1 (C_road - C S_0)``, ``W_0 = K^-1 B``,
    ``W_1 = -K^-1 C W_0`` make ``Z_0 (S_0 + s S_1) u = (K_road + s C_road) u + O(s^2)`` and
    ``Z_0 (W_0 + s W_1) f = B f + O(s^2)``, so the rest ``P`` of the closed loop is
    ``O(s^2)``; every reading (an output, a sensor, a node) of the quasi-static terms is
    an exact :class:`_Exact`, so that a reading whose large parts cancel (a deflection, a
    tyre load at a low frequency) is formed without the cancellation.
    """

    q: _Exact                 # the quasi-static Q itself, (n, ...)
    outputs: _Exact           # the plant's outputs (an acceleration: T Q, without its s^2)
    sensors: _Exact           # each channel's (d_j + s v_j) . Q, (J, ...)
    nodes: _Exact             # T Q of each of response_points(plant)


_QUASI_STATIC: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def _quasi_static(plant, track: str | None) -> _QuasiStatic:
    """:class:`_QuasiStatic` of a plant for the excited `track` (None: every track), cached."""
    cached = _QUASI_STATIC.setdefault(plant, {})
    if track in cached:
        return cached[track]
    from ._rational import exact

    def convert(v):
        return Fraction(exact(v))

    e = plant.exact_matrices()
    n, n_c, n_a = plant.n_dof, len(plant.contacts), len(plant.actuators)
    mask = [int(track is None or c.track == track) for c in plant.contacts]
    zero_c, zero_a = [[0] * n_c for _ in range(n)], [[0] * n_a for _ in range(n)]
    sol = _exact_solve(e.K, [list(r) + list(b) for r, b in zip(e.K_road, e.B)])
    s0, w0 = [r[:n_c] for r in sol], [r[n_c:] for r in sol]
    damping = _exact_add(e.C_road, [[-v for v in row] for row in _exact_product(e.C, s0)])
    sol = _exact_solve(e.K, [list(r) + [-v for v in b] for r, b in zip(damping, _exact_product(e.C, w0))])
    s1, w1 = [r[:n_c] for r in sol], [r[n_c:] for r in sol]
    q_road, q_force = [s0, s1, zero_c], [w0, w1, zero_a]      # powers 0, 1, 2 of s

    def make(road_terms, force_terms, rows):
        road = []
        for term in road_terms:
            matrix = np.array([[float(v) for v in row] for row in term], dtype=float).reshape(rows, n_c)
            at_mask = np.array([float(sum((v for v, m in zip(row, mask) if m), Fraction(0))) for row in term])
            road.append((matrix, at_mask))
        force = tuple(np.array([[float(v) for v in row] for row in term], dtype=float).reshape(rows, n_a)
                      for term in force_terms)
        return _Exact(road=tuple(road), force=force)

    def reader(position, velocity, road=None, road_rate=None):
        """Exact coefficients of ``position . Q + s velocity . Q (+ road u + s road_rate u)``."""
        rows = len(position)
        road_terms, force_terms = [], []
        for k in range(_ORDERS + 1):
            r = _exact_product(position, q_road[k])
            f = _exact_product(position, q_force[k])
            if k >= 1:
                r = _exact_add(r, _exact_product(velocity, q_road[k - 1]))
                f = _exact_add(f, _exact_product(velocity, q_force[k - 1]))
            if k == 0 and road is not None:
                r = _exact_add(r, road)
            if k == 1 and road_rate is not None:
                r = _exact_add(r, road_rate)
            road_terms.append(r)
            force_terms.append(f)
        return make(road_terms, force_terms, rows)

    zero_n = [[0] * n for _ in range(n)]
    identity = [[int(r == c) for c in range(n)] for r in range(n)]
    position, velocity, road, road_rate = [], [], [], []
    for i, output in enumerate(plant.outputs):
        if output.quantity == "acceleration":
            position.append(plant._node_row(output.of, convert))
            velocity.append([0] * n)
            road.append([0] * n_c)
            road_rate.append([0] * n_c)
        else:
            position.append(e.C_y[i][n:])
            velocity.append(e.C_y[i][:n])
            road.append(e.F_y[i])
            road_rate.append(e.G_y[i])
    record = _QuasiStatic(
        q=reader(identity, zero_n),
        outputs=reader(position, velocity, road, road_rate),
        sensors=reader([r[n:] for r in e.sensors], [r[:n] for r in e.sensors]),
        nodes=reader([plant._node_row(node, convert) for node in response_points(plant)],
                     [[0] * n for _ in response_points(plant)]))
    cached[track] = record
    return record


class _DeferredQuasiStatic:
    """The plant's :class:`_QuasiStatic`, formed on the first reading of it: the exact solve
    costs more than most loops, whose readings never need the split form."""

    def __init__(self, plant, track: str | None) -> None:
        self._plant, self._track = plant, track

    def __getattr__(self, name: str):
        return getattr(_quasi_static(self._plant, self._track), name)

    @property
    def q_estimate(self) -> _Exact:
        """The map of the quasi-static Q in floating point (the exact one where already
        formed): enough to tell where Q is nearly quasi-static."""
        cached = _QUASI_STATIC.get(self._plant, {})
        if self._track in cached:
            return cached[self._track].q
        return _float_quasi_static(self._plant, self._track)


_FLOAT_QUASI_STATIC: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def _float_quasi_static(plant, track: str | None) -> _Exact:
    """The map ``(S_0 + s S_1) u + (W_0 + s W_1) f`` of :class:`_QuasiStatic` by floating-point
    solves, cached."""
    cached = _FLOAT_QUASI_STATIC.setdefault(plant, {})
    if track not in cached:
        m = plant.matrices
        mask = np.array([float(track is None or c.track == track) for c in plant.contacts])
        s0 = np.linalg.solve(m.K, m.K_road)
        w0 = np.linalg.solve(m.K, m.B)
        s1 = np.linalg.solve(m.K, m.C_road - m.C @ s0)
        w1 = -np.linalg.solve(m.K, m.C @ w0)
        road = tuple((r, r @ mask) for r in (s0, s1, np.zeros_like(s0)))
        cached[track] = _Exact(road=road, force=(w0, w1, np.zeros_like(w0)))
    return cached[track]


class _DeferredRows:
    """Some rows of a map of the deferred quasi-static response, formed on first use."""

    def __init__(self, quasi_static, part: str, rows) -> None:
        self._source, self._part, self._rows, self._map = quasi_static, part, rows, None

    def value(self, s, du, f) -> tuple[np.ndarray, np.ndarray]:
        if self._map is None:
            self._map = _rows(getattr(self._source, self._part), self._rows)
        return self._map.value(s, du, f)


#: A reading whose terms are this many times larger than its value is taken from the split
#: form (the direct one would lose more than log2 of it in bits; the split costs a second
#: solve, at those frequencies only).
_CANCELLATION = 64.0


@dataclass(frozen=True)
class _Readings:
    """Linear readings of the loop, one per row: ``position . Q + s velocity . Q + force . f
    (+ road . u + s road_rate . u)``, and their exact quasi-static map (:class:`_Exact`)."""

    position: np.ndarray        # (R, n)
    velocity: np.ndarray        # (R, n)
    force: np.ndarray           # (R, n_actuators)
    exact: _Exact
    road: np.ndarray | None = None        # (R, c)
    road_rate: np.ndarray | None = None


@dataclass(frozen=True)
class _Loop:
    """The closed loop at ``s = i omega``, direct: ``Q`` and the actuator forces ``f``; and,
    on demand at some frequencies, split: ``Q = quasi-static + P`` (:class:`_QuasiStatic`).

    :meth:`read` takes each reading from the direct form, and from the split form at the
    frequencies where the direct form's terms are :data:`_CANCELLATION` times larger than
    the reading and the split form's are smaller (low frequencies, where ``Q`` is nearly
    quasi-static; at high ones the quasi-static terms and ``P`` nearly cancel). A linear
    solve's error is normwise, so the terms on ``Q`` and ``P`` are sized by their largest
    entry.
    """

    s: np.ndarray               # (w,)
    q: np.ndarray               # (..., w, n)
    force: np.ndarray           # (..., w, n_actuators)
    du: np.ndarray | None       # (w, c); None: no road (the response to a unit force)
    u: np.ndarray | None        # mask + du
    split: object = field(repr=False)     # frequency indices -> (P, f), (..., k, n), (..., k, n_a)
    quasi_static: _QuasiStatic = field(repr=False)

    def quasi_static_share(self, idx: np.ndarray) -> np.ndarray:
        """``1 - |Q - Q_qs| / |Q|`` (largest entries) at the frequencies `idx`, with the
        quasi-static part ``Q_qs`` of the direct solution's forces, (..., k): near 1 where the
        split form's rest is small."""
        q = self.q[..., idx, :]
        value, _ = self.quasi_static.q_estimate.value(self.s[idx], None if self.du is None else self.du[idx],
                                                      self.force[..., idx, :])
        big = np.max(np.abs(q), axis=-1)
        rest = np.max(np.abs(q - value), axis=-1)
        return 1.0 - rest / np.maximum(big, np.finfo(float).tiny)

    @staticmethod
    def _terms(s, q, f, u, du, r: _Readings, exact: bool):
        """Values and the size of their terms, (..., w, R)."""
        sv = s[:, None]
        big = np.max(np.abs(q), axis=-1, keepdims=True)
        weight = np.sum(np.abs(r.position), axis=1) + np.abs(sv) * np.sum(np.abs(r.velocity), axis=1)
        value = q @ r.position.T + sv * (q @ r.velocity.T) + f @ r.force.T
        size = weight * big + np.abs(f) @ np.abs(r.force).T
        if exact:
            part, bound = r.exact.value(s, du, f)
            value, size = value + part, size + bound
        elif u is not None and r.road is not None:
            value = value + u @ r.road.T + sv * (u @ r.road_rate.T)
            size = size + np.abs(u) @ np.abs(r.road).T + np.abs(sv) * (np.abs(u) @ np.abs(r.road_rate).T)
        return value, size

    def read(self, readings: _Readings) -> np.ndarray:
        """The values of `readings`, shape (..., w, R)."""
        value, size = self._terms(self.s, self.q, self.force, self.u, self.du, readings, False)
        worse = np.any(size > _CANCELLATION * np.maximum(np.abs(value), np.finfo(float).tiny), axis=-1)
        idx = np.flatnonzero(worse.reshape(-1, self.s.size).any(axis=0))
        if idx.size:          # the split form can only help where Q is nearly its quasi-static part
            worse = worse[..., idx] & (self.quasi_static_share(idx) > 0.75)
            idx = idx[worse.reshape(-1, idx.size).any(axis=0)]
        if not idx.size:
            return value
        p, f = self.split(idx)
        du = None if self.du is None else self.du[idx]
        split, split_size = self._terms(self.s[idx], p, f, None, du, readings, True)
        value[..., idx, :] = np.where(split_size < size[..., idx, :], split, value[..., idx, :])
        return value


def _rows(exact: _Exact, rows) -> _Exact:
    """Some rows of an exact map."""
    return _Exact(road=tuple((m[rows], a[rows]) for m, a in exact.road), force=tuple(f[rows] for f in exact.force))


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


#: A batch point whose low-rank solution is formed from terms this many times larger than
#: the solution itself is solved again directly (the update would lose log2 of it in bits).
_UPDATE_CANCELLATION = 4.0


def _low_rank_solve(base, rhs, columns, rows, offset, gamma) -> tuple[np.ndarray, np.ndarray]:
    """Solve ``(base - U diag(gamma) V) x = rhs + U diag(gamma) t`` for a batch of `gamma`.

    The batch shares ``base`` (w, N, N), ``rhs`` (w, N), the columns ``U`` (N, J), the rows
    ``V`` (w, J, N) and ``t`` (w, J) or None; only ``gamma`` (..., w, J) varies. With
    ``c = diag(gamma) (V x + t)`` (the channels' forces), ``x = x_0 + Y c`` for
    ``base [x_0, Y] = [rhs, U]``, solved once per frequency, and ``(I - diag(gamma) V Y) c
    = diag(gamma) (V x_0 + t)``, J x J per batch point (Woodbury). Where ``x_0`` and ``Y c``
    are :data:`_UPDATE_CANCELLATION` times larger than ``x`` the update has cancelled and
    that point is solved directly. Returns ``x`` (..., w, N) and ``c`` (..., w, J).
    """
    w, size = rhs.shape
    j = gamma.shape[-1]
    batch = gamma.shape[:-2]
    if j == 0:
        x = np.linalg.solve(base, rhs[..., None])[..., 0]
        return np.broadcast_to(x, (*batch, w, size)).copy(), np.zeros((*batch, w, 0), dtype=complex)
    right = np.concatenate([rhs[..., None], np.broadcast_to(columns, (w, size, j))], axis=-1)
    solution = np.linalg.solve(base, right)
    x0, y = solution[..., 0], solution[..., 1:]                           # (w, N), (w, N, J)
    alpha = np.einsum("wjn,wn->wj", rows, x0)
    if offset is not None:
        alpha = alpha + offset
    beta = rows @ y                                                        # (w, J, J)
    if j == 1:
        c = gamma * alpha / (1.0 - gamma * beta[:, 0])
        yc = y[..., 0] * c
    else:
        system = np.eye(j) - gamma[..., :, None] * beta
        c = np.linalg.solve(system, (gamma * alpha)[..., None])[..., 0]
        yc = (y @ c[..., None])[..., 0]
    x = x0 + yc
    terms = np.max(np.abs(x0), axis=-1) + np.max(np.abs(y) @ np.abs(c)[..., None], axis=(-2, -1)) \
        if j > 1 else np.max(np.abs(x0), axis=-1) + np.max(np.abs(y[..., 0]), axis=-1) * np.abs(c[..., 0])
    bad = terms > _UPDATE_CANCELLATION * np.max(np.abs(x), axis=-1)
    if np.any(bad):
        where = np.nonzero(bad)
        freq = where[-1]
        g = np.broadcast_to(gamma, (*bad.shape, j))[where]                 # (k, J)
        u = np.broadcast_to(columns, (w, size, j))[freq]
        matrix = base[freq] - (u * g[:, None, :]) @ rows[freq]
        vector = rhs[freq] + ((u * g[:, None, :]) @ offset[freq][..., None])[..., 0] if offset is not None \
            else rhs[freq]
        fixed = np.linalg.solve(matrix, vector[..., None])[..., 0]
        x = np.broadcast_to(x, (*bad.shape, size)).copy()
        c = np.broadcast_to(c, (*bad.shape, j)).copy()
        x[where] = fixed
        c[where] = g * (np.einsum("kjn,kn->kj", rows[freq], fixed) + (0.0 if offset is None else offset[freq]))
    return x, c


def _closed_loop(plant, omega, *, gains, delays, speed, track, state_gain, road_gain) -> tuple[_Loop, _QuasiStatic]:
    """The closed loop per unit road displacement (:class:`_Loop`; see
    :func:`plant_transfer_function`) and the plant's :class:`_QuasiStatic`.

    Only the delayed channels' factors ``gamma_j = g_j e^{-s tau_j}`` differ across a batch:
    each form is solved once per frequency and updated per batch point by
    :func:`_low_rank_solve`."""
    k_x, k_r = _state_gain(plant, state_gain, road_gain)
    n_ch = len(plant.channels)
    gains = np.array([c.gain for c in plant.channels]) if gains is None else check_array("gains", gains)
    delays = np.array([c.delay for c in plant.channels]) if delays is None else check_array("delays", delays)
    if gains.shape[-1:] != (n_ch,) or delays.shape[-1:] != (n_ch,):
        raise ParameterError(f"gains and delays are not allowed with shapes {gains.shape} and {delays.shape}: "
                             f"the last axis must be the {n_ch} channel(s)")
    batch = np.broadcast_shapes(gains.shape[:-1], delays.shape[:-1])
    # a channel whose gain is zero across the batch adds nothing: the update is over the others
    on = np.flatnonzero(np.any(np.reshape(gains != 0, (-1, n_ch)), axis=0)) if gains.size else np.arange(0)
    gains, delays, n_ch = gains[..., on], delays[..., on], on.size
    m = plant.matrices
    n, n_a = plant.n_dof, len(plant.actuators)
    s = 1j * omega
    sv, ss = s[:, None], s[:, None, None]
    where = [plant.actuator_names.index(plant.channels[j].actuator) for j in on]
    gamma = (gains[..., None, :] * np.exp(-np.multiply.outer(s, np.ones(n_ch))
                                            * delays[..., None, :]))  # (..., w, J)
    gamma = np.broadcast_to(gamma, (*batch, omega.size, n_ch))
    mask, du = _road_input(plant, omega, speed=speed, track=track)
    u = mask + du                                                     # (w, c)
    qs = _DeferredQuasiStatic(plant, track)
    # each channel's sensor row d_j + s v_j, (w, J, n)
    sensors = m.sensors[on]
    sigma = sensors[:, n:][None] + ss * sensors[:, :n][None] if n_ch else np.zeros((omega.size, 0, n))
    to_actuator = np.zeros((n_ch, n_a))
    to_actuator[np.arange(n_ch), where] = 1.0

    # direct: (M s^2 + C s + K - B (K_d + s K_v) - sum_j gamma_j B_{a_j} sigma_j^T) Q = (K_road + s C_road + B K_r) u
    z0 = m.M * ss**2 + m.C * ss + m.K                                  # (w, n, n)
    kx_s = k_x[:, n:] + ss * k_x[:, :n]                                # (w, a, n)
    rhs = u @ m.K_road.T + sv * (u @ m.C_road.T)
    base = z0
    instantaneous = bool(np.any(k_x) or np.any(k_r))     # its terms are zero otherwise
    if instantaneous:
        rhs = rhs + u @ (m.B @ k_r).T
        base = z0 - m.B @ kx_s
    q, channel_force = _low_rank_solve(base, rhs, m.B[:, where], sigma, None, gamma)
    force = channel_force @ to_actuator
    if instantaneous:
        force = q @ k_x[:, n:].T + sv * (q @ k_x[:, :n].T) + u @ k_r.T + force

    def split(idx):
        """Q = (S_0 + s S_1) u + (W_0 + s W_1) f + P with the quasi-static terms taken out
        exactly: Z_0 P = -s^2 (C S_1 + M S_0) u - s^3 M S_1 u - (s^2 (C W_1 + M W_0) + s^3 M W_1) f."""
        s_k, du_k, u_k = s[idx], du[idx], u[idx]
        sv, sk = s_k[:, None], s_k[:, None, None]
        active = sorted(set(where) | {a for a in range(n_a) if np.any(k_x[a]) or np.any(k_r[a])})
        (s0, s0m), (s1, s1m) = qs.q.road[0], qs.q.road[1]
        static0, static1 = s0m + du_k @ s0.T, s1m + du_k @ s1.T        # S_0 u, S_1 u, (k, n)
        w0, w1 = qs.q.force[0][:, active], qs.q.force[1][:, active]    # (n, a)
        top = -(sv**2) * (static1 @ m.C.T + static0 @ m.M.T) - sv**3 * (static1 @ m.M.T)
        k_a = k_x[active]
        kx_a = kx_s[idx][:, active]                                     # (k, a, n)
        quasi_u = static0 + sv * static1
        sensed_u, _ = qs.sensors.value(s_k, du_k, None)                # (d_j + s v_j) . (S_0 + s S_1) u
        sensed_u = sensed_u[:, on]
        sensed_w = sum(sk**k * f[on][:, active] for k, f in enumerate(qs.sensors.force))   # (k, J, a)
        size = n + len(active)
        # the part without the delayed channels; channel j adds to the row of its actuator
        system = np.zeros((idx.size, size, size), dtype=complex)
        system[:, :n, :n] = z0[idx]
        system[:, :n, n:] = sk**2 * (m.C @ w1 + m.M @ w0) + sk**3 * (m.M @ w1)
        system[:, n:, :n] = -kx_a
        system[:, n:, n:] = np.eye(len(active)) - kx_a @ (w0 + sk * w1)
        right = np.zeros((idx.size, size), dtype=complex)
        right[:, :n] = top
        right[:, n:] = quasi_u @ k_a[:, n:].T + sv * (quasi_u @ k_a[:, :n].T) + u_k @ k_r[active].T
        columns = np.zeros((size, n_ch))
        columns[[n + active.index(a) for a in where], np.arange(n_ch)] = 1.0
        rows = np.concatenate([sigma[idx], sensed_w], axis=-1)         # (k, J, size)
        solution, _ = _low_rank_solve(system, right, columns, rows, sensed_u, gamma[..., idx, :])
        f = np.zeros((*solution.shape[:-1], n_a), dtype=complex)
        f[..., active] = solution[..., n:]
        return solution[..., :n], f

    return _Loop(s=s, q=q, force=force, du=du, u=u, split=split, quasi_static=qs), qs


def _unit_force(plant, s: np.ndarray, actuator: int, qs: _QuasiStatic) -> _Loop:
    """The open plant's response to a unit force of one actuator and no road
    (split: ``Q = (W_0 + s W_1) e_a + P``, ``Z_0 P = -(s^2 (C W_1 + M W_0) + s^3 M W_1) e_a``)."""
    m = plant.matrices
    ss = s[:, None, None]
    z0 = m.M * ss**2 + m.C * ss + m.K
    unit = np.zeros((s.size, len(plant.actuators)), dtype=complex)
    unit[:, actuator] = 1.0
    q = np.linalg.solve(z0, np.broadcast_to(m.B[:, actuator], (s.size, plant.n_dof))[..., None])[..., 0]

    def split(idx):
        w0, w1 = qs.q.force[0][:, actuator], qs.q.force[1][:, actuator]
        sv = s[idx][:, None]
        rest = -(sv**2 * (m.C @ w1 + m.M @ w0) + sv**3 * (m.M @ w1))
        return np.linalg.solve(z0[idx], rest[..., None])[..., 0], unit[idx]

    return _Loop(s=s, q=q, force=unit, du=None, u=None, split=split, quasi_static=qs)


def plant_transfer_function(plant, omega, *, outputs=None, gains=None, delays=None, speed: float | None = None,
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
    omega = _check_plant_omega(plant, omega)
    names = plant.output_names if outputs is None else check_names("outputs", outputs, plant.output_names)
    loop, qs = _closed_loop(plant, omega, gains=gains, delays=delays, speed=speed, track=track,
                            state_gain=state_gain, road_gain=road_gain)
    return _plant_outputs(plant, names, loop, qs)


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
        As in :func:`plant_transfer_function`.

    Returns
    -------
    ChannelResponses
        ``closed_loop(g, tau)`` equals :func:`plant_transfer_function` with the channel's
        gain and delay (tested).
    """
    omega = _check_plant_omega(plant, omega, positive=True)
    names = plant.output_names if outputs is None else check_names("outputs", outputs, plant.output_names)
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


def response_points(plant) -> tuple[str, ...]:
    """The nodes whose acceleration :func:`point_accelerations` gives by default: every
    point mass, every rigid body's centre of mass and every point on a body."""
    from .plant import Plant

    if not isinstance(plant, Plant):
        raise ParameterError(f"plant = {plant!r:.60} is not allowed: must be a Plant", parameter="plant", value=plant)
    return tuple([m.name for m in plant.masses] + [b.name for b in plant.bodies] + [p.name for p in plant.points])


def point_accelerations(plant, omega, *, points=None, gains=None, delays=None, speed: float | None = None,
                        track: str | None = None) -> dict[str, np.ndarray]:
    """Vertical acceleration of masses and body points per unit road displacement.

    ``s^2 T_P Q`` with the closed loop of :func:`plant_transfer_function` (the same solve)
    and ``T_P`` the point's row (``z_P = z - (x_P - x_B) theta + (y_P - y_B) phi``).

    Parameters
    ----------
    plant : Plant
    omega : array_like, shape (n,)
        rad/s (>= 0).
    points : sequence of str, optional
        Mass, body or point names (default :func:`response_points`).
    gains, delays, speed, track
        As in :func:`plant_transfer_function`.

    Returns
    -------
    dict of str -> complex ndarray, shape (..., n)
        (m/s^2) per m of road.
    """
    omega = _check_plant_omega(plant, omega)
    allowed = response_points(plant)
    names = allowed if points is None else check_names("points", points, allowed)
    loop, qs = _closed_loop(plant, omega, gains=gains, delays=delays, speed=speed, track=track,
                            state_gain=None, road_gain=None)
    rows = np.array([plant._node_row(name, float) for name in names]).reshape(-1, plant.n_dof)
    readings = _Readings(position=rows, velocity=np.zeros_like(rows),
                         force=np.zeros((len(names), len(plant.actuators))), exact=_rows(qs.nodes, [allowed.index(name) for name in names]))
    values = loop.read(readings)
    return {name: loop.s**2 * values[..., k] for k, name in enumerate(names)}


@dataclass(frozen=True)
class PlantFrequencyResponse:
    """Accelerations of a plant's masses and body points per unit road velocity.

    Attributes
    ----------
    plant : Plant
    omega : ndarray, shape (n,)
        rad/s.
    accelerations : dict of str -> complex ndarray, shape (n,)
        Per unit road displacement, by mass or point name.
    track : str or None
        The excited track (None: every track with the same profile).
    speed : float or None
        m/s, for the wheelbase delays.
    aliases : dict of str -> str
        Other names of some points (the paper's ``H1`` -> ``passenger``, ``H2`` -> ``body``).
    """

    plant: object
    omega: np.ndarray
    accelerations: dict = field(repr=False)
    track: str | None = None
    speed: float | None = None
    aliases: dict = field(default_factory=dict)

    def _point(self, name: str) -> str:
        point = self.aliases.get(name, name)
        check_choice("response", point, list(self.accelerations) + list(self.aliases))
        return point

    def _curve(self, point: str, omega) -> np.ndarray:
        omega = np.asarray(omega, dtype=float)
        if omega.size == 0:
            return np.empty(0)
        h = point_accelerations(self.plant, omega, points=[point], speed=self.speed, track=self.track)[point]
        return np.abs(h) / omega

    def magnitude(self, name: str) -> np.ndarray:
        """|acceleration / road velocity| of a mass or point (or an alias), 1/s."""
        return np.abs(self.accelerations[self._point(name)]) / self.omega

    def peaks(self, name: str, *, min_prominence: float = 0.02) -> list[Peak]:
        """Interior local maxima of :meth:`magnitude`, refined on the exact response
        (as :func:`find_peaks`)."""
        point = self._point(name)
        min_prominence = check_real("min_prominence", min_prominence, nonnegative=True)
        return _find_peaks(lambda w: self._curve(point, w), self.omega, self.magnitude(point), min_prominence)

    def to_dict(self) -> dict[str, object]:
        peaks = {name: [p.to_dict() for p in self.peaks(name)] for name in self.accelerations}
        peaks.update({alias: peaks[point] for alias, point in self.aliases.items()})
        return {"model": self.plant.name, "omega_range_rad_s": [float(self.omega[0]), float(self.omega[-1])],
                "points": int(self.omega.size), "track": self.track or "all", "peaks": peaks}


def plant_frequency_response(plant, omega=None, *, track: str | None = None, speed: float | None = None,
                             aliases=None) -> PlantFrequencyResponse:
    """Frequency response of every mass and body point of a plant (:class:`PlantFrequencyResponse`).

    Parameters
    ----------
    plant : Plant
    omega : array_like, optional
        rad/s (> 0, at least 3; default :func:`default_omega`).
    track : str, optional
        Excite only this track (default every track with the same profile).
    speed : float, optional
        m/s (default :data:`DEFAULT_SPEED`).
    aliases : mapping of str -> str, optional
        Other names of points.

    Examples
    --------
    >>> from tdsuspension.models import load_model
    >>> fr = plant_frequency_response(load_model("seat-quarter-car"))
    >>> [round(p.magnitude, 2) for p in fr.peaks("body")]
    [12.46, 8.17]
    """
    omega = default_omega() if omega is None else _check_plant_omega(plant, omega, positive=True)
    if omega.size < 3:
        raise ParameterError(f"omega has {omega.size} values, which is not allowed: at least 3",
                             parameter="omega", value=omega)
    omega = np.sort(omega)
    accelerations = point_accelerations(plant, omega, speed=speed, track=track)
    aliases = dict(aliases or {})
    for alias, point in aliases.items():
        check_choice(f"alias {alias}", point, list(accelerations))
    return PlantFrequencyResponse(plant=plant, omega=omega, accelerations=accelerations, track=track,
                                  speed=speed, aliases=aliases)


def transfer_function(model: VehicleModel, omega, *, outputs=OUTPUTS) -> dict[str, np.ndarray]:
    """Complex transfer functions from road displacement to the outputs.

    Parameters
    ----------
    model : VehicleModel
        Vehicle and feedback (``g``, ``tau`` enter through ``e^{-i omega tau}``).
    omega : float or array_like, shape (n,)
        Angular frequencies, rad/s (>= 0).
    outputs : sequence of str, keyword-only
        Names from :data:`tdsuspension.model.OUTPUTS`.

    Returns
    -------
    dict of str -> complex ndarray, shape (n,)
        Output per unit road displacement (e.g. (m/s^2)/m for accelerations, N/m for the
        tyre dynamic load); :func:`plant_transfer_function` of the model's plant.

    Raises
    ------
    ParameterError
        For an unknown output name or a negative / non-finite frequency.
    """
    check_instance("model", model, VehicleModel)
    omega = np.atleast_1d(check_array("omega", omega))
    if omega.size == 0:
        raise ParameterError("omega = [] is not allowed: give at least one frequency, rad/s", parameter="omega",
                             value=omega)
    if omega.ndim != 1:
        raise ParameterError(f"omega has {omega.ndim} dimensions, which is not allowed: must be one "
                             "frequency or a 1-D array of them", parameter="omega", value=omega)
    if np.any(omega < 0):
        bad = float(omega[omega < 0][0])
        raise ParameterError(f"omega = {bad!r} is not allowed: frequencies must be >= 0 rad/s",
                             parameter="omega", value=bad)
    outputs = check_names("outputs", outputs, OUTPUTS)
    return plant_transfer_function(model.plant, omega, outputs=outputs)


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


@dataclass(frozen=True)
class FrequencyResponse:
    """Transfer functions of a model on a frequency grid.

    Attributes
    ----------
    model : VehicleModel
    omega : ndarray, shape (n,)
        Angular frequencies, rad/s.
    responses : dict of str -> complex ndarray, shape (n,)
        Output per unit road displacement.
    """

    model: VehicleModel
    omega: np.ndarray
    responses: dict[str, np.ndarray] = field(repr=False)

    @property
    def H1(self) -> np.ndarray:
        """Passenger acceleration per unit road velocity (complex), the paper's H1."""
        return self.responses["passenger_acceleration"] / (1j * self.omega)

    @property
    def H2(self) -> np.ndarray:
        """Body acceleration per unit road velocity (complex), the paper's H2."""
        return self.responses["body_acceleration"] / (1j * self.omega)

    def magnitude(self, name: str) -> np.ndarray:
        """``|H|`` of an output name or of ``"H1"`` / ``"H2"``."""
        if name in PAPER_RESPONSES:
            return np.abs(getattr(self, name))
        check_choice("response", name, list(self.responses) + list(PAPER_RESPONSES))
        return np.abs(self.responses[name])

    def peaks(self, name: str, *, min_prominence: float = 0.02) -> list[Peak]:
        """Interior local maxima of ``|name|``, refined on the exact transfer function.

        See :func:`find_peaks` for `min_prominence` (a fraction of the largest value).
        """
        return find_peaks(self.model, name, self.omega, self.magnitude(name),
                          min_prominence=min_prominence)

    def to_dict(self, *, curves: bool = False) -> dict[str, object]:
        out: dict[str, object] = {
            "model": self.model.to_dict(),
            "omega_range_rad_s": [float(self.omega[0]), float(self.omega[-1])],
            "points": int(self.omega.size),
            "peaks": {name: [p.to_dict() for p in self.peaks(name)] for name in PAPER_RESPONSES},
        }
        if curves:
            out["omega_rad_s"] = self.omega.tolist()
            out["magnitude"] = {name: self.magnitude(name).tolist()
                                for name in list(PAPER_RESPONSES) + list(self.responses)}
        return out


def default_omega(omega_min: float = 0.1, omega_max: float = 200.0, points: int = 4000) -> np.ndarray:
    """A logarithmic grid of `points` angular frequencies from `omega_min` to `omega_max`, rad/s.

    The three numbers are the grid itself, so they stay positional. Frequencies must lie
    in [1e-6, 1e7] rad/s and there are at most 200 000 points
    (:data:`~tdsuspension.limits.OMEGA_RANGE`, :data:`~tdsuspension.limits.MAX_FREQUENCY_POINTS`).
    """
    low, high = OMEGA_RANGE
    omega_min = check_real("omega_min", omega_min, positive=True)
    omega_max = check_real("omega_max", omega_max, positive=True)
    for name, value in (("omega_min", omega_min), ("omega_max", omega_max)):
        if not low <= value <= high:
            raise ParameterError(f"{name} = {value!r} is not allowed: must be within [{low:g}, {high:g}] "
                                 "rad/s (see tdsuspension.limits)", parameter=name, value=value)
    points = check_real("points", points, integer=True, low=3, high=MAX_FREQUENCY_POINTS)
    if omega_max <= omega_min:
        raise ParameterError(
            f"omega_max = {omega_max!r} is not allowed: must be > omega_min = {omega_min!r}",
            parameter="omega_max", value=omega_max)
    return np.geomspace(omega_min, omega_max, points)


def frequency_response(model: VehicleModel, omega=None, *, outputs=OUTPUTS) -> FrequencyResponse:
    """Frequency response of `model` (see :func:`transfer_function`).

    Parameters
    ----------
    model : VehicleModel
    omega : array_like, optional
        Angular frequencies in rad/s, > 0 (default :func:`default_omega`).
    outputs : sequence of str
        Outputs to compute (default: all of :data:`~tdsuspension.model.OUTPUTS`).

    Returns
    -------
    FrequencyResponse

    Notes
    -----
    The transfer function is the steady state only if the closed loop is stable; check
    with :mod:`tdsuspension.stability` for ``g != 0``.

    Examples
    --------
    >>> from tdsuspension.paper import VehicleModel
    >>> fr = frequency_response(VehicleModel())
    >>> [round(p.magnitude, 2) for p in fr.peaks("H2")]
    [12.46, 8.17]
    """
    check_instance("model", model, VehicleModel)
    outputs = check_names("outputs", outputs, OUTPUTS)
    omega = default_omega() if omega is None else np.atleast_1d(check_array("omega", omega, ndim=None))
    if omega.ndim != 1 or omega.size < 3 or np.any(omega <= 0):
        raise ParameterError(
            "omega is not allowed: must be a 1-D array of at least 3 frequencies > 0 rad/s",
            parameter="omega", value=omega)
    if omega.size > MAX_FREQUENCY_POINTS or np.any((omega < OMEGA_RANGE[0]) | (omega > OMEGA_RANGE[1])):
        raise ParameterError(
            f"omega is not allowed: at most {MAX_FREQUENCY_POINTS} frequencies within "
            f"[{OMEGA_RANGE[0]:g}, {OMEGA_RANGE[1]:g}] rad/s (see tdsuspension.limits)",
            parameter="omega", value=omega)
    omega = np.sort(omega)
    return FrequencyResponse(model=model, omega=omega, responses=transfer_function(model, omega, outputs=outputs))


def _magnitudes(model: VehicleModel, name: str, omega) -> np.ndarray:
    omega = np.asarray(omega, dtype=float)
    if name in PAPER_RESPONSES:
        output = PAPER_RESPONSES[name][0]
        return np.abs(transfer_function(model, omega, outputs=[output])[output]) / omega
    return np.abs(transfer_function(model, omega, outputs=[name])[name])


def _magnitude_at(model: VehicleModel, name: str, omega: float) -> float:
    return float(_magnitudes(model, name, [omega])[0])


#: Peaks are judged on the curve continued this factor beyond each end of the grid.
PEAK_CONTEXT = 10.0


def find_peaks(model: VehicleModel, name: str, omega: np.ndarray, magnitude: np.ndarray,
               *, min_prominence: float = 0.02) -> list[Peak]:
    """Interior local maxima of a sampled magnitude curve, refined by bounded search.

    Parameters
    ----------
    model : VehicleModel
        The model whose exact transfer function refines the peaks.
    name : str
        ``"H1"``, ``"H2"`` or an output name.
    omega, magnitude : ndarray, shape (n,)
        The sampled curve (rad/s, ``|H|``).
    min_prominence : float
        Keep maxima whose topographic prominence is at least this fraction of the curve's
        largest value (drops the small ripples a delay adds at high frequency).

    Notes
    -----
    A peak is a property of the transfer function, not of the window: the prominence is
    measured on the curve continued (exactly, 200 log-spaced points each side) a factor
    :data:`PEAK_CONTEXT` beyond both ends of the grid, so that a resonance just inside
    the window is not lost because the window cuts its flank; only maxima inside the
    grid are returned. Each grid maximum ``i`` is refined on ``[omega[i-1], omega[i+1]]``
    with Brent's bounded method on the exact transfer function, not on the sampled curve.
    """
    min_prominence = check_real("min_prominence", min_prominence, nonnegative=True)
    return _find_peaks(lambda w: _magnitudes(model, name, w), omega, magnitude, min_prominence)


def _find_peaks(curve, omega, magnitude, min_prominence: float) -> list[Peak]:
    """:func:`find_peaks` for any exact magnitude function ``curve(omega) -> |H|``."""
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


def harmonic_steady_state(model: VehicleModel, omega: float, amplitude: float, *,
                          outputs=OUTPUTS) -> HarmonicSteadyState:
    """Steady-state amplitudes and phases for a sinusoidal road (see :class:`HarmonicSteadyState`).

    Examples
    --------
    The paper's harmonic case, ``x_r = 0.05 sin(6.6 t)`` m, passive suspension:

    >>> from tdsuspension.paper import VehicleModel
    >>> ss = harmonic_steady_state(VehicleModel(), 6.6, 0.05)
    >>> round(ss.amplitudes["tire_dynamic_load"])
    1671
    """
    check_instance("model", model, VehicleModel)
    omega = check_real("omega", omega, positive=True)
    amplitude = check_real("amplitude", amplitude, nonnegative=True)
    h = transfer_function(model, [omega], outputs=outputs)
    return HarmonicSteadyState(
        omega=omega, amplitude=amplitude,
        amplitudes={k: float(abs(v[0]) * amplitude) for k, v in h.items()},
        phases={k: float(np.angle(v[0])) for k, v in h.items()},
    )
