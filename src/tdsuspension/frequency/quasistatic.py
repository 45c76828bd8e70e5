"""The quasi-static split of the closed loop's response, in exact arithmetic.

``Q = (S_0 + s S_1) u + (W_0 + s W_1) f + P`` with the quasi-static terms formed exactly
(``docs/frequency.md``): a reading whose large parts cancel at a low frequency (a
deflection, a tyre load) is taken from it without the cancellation.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from .._rational import exact
from .inputs import response_points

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



def _rows(exact: _Exact, rows) -> _Exact:
    """Some rows of an exact map."""
    return _Exact(road=tuple((m[rows], a[rows]) for m, a in exact.road), force=tuple(f[rows] for f in exact.force))

