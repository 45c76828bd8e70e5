"""An instantaneous state feedback folded into a plant's loop, exactly.

``f = K_x X`` on the actuators, with ``X = [q'; q]`` and ``K_x = [K_v, K_d]``, turns
``M q'' + C q' + K q = B f`` into ``M q'' + (C - B K_v) q' + (K - B K_d) q = 0``: a
non-symmetric damping and stiffness. The folded plant keeps every part, channel and output
of the plant and gives the closed loop's matrices, float and exact (the float gains are
binary rationals and are read as such), so that every analysis of the stability package
(eigenvalues, the exact one-delay and common-delay analyses, the spectral method and the
argument principle) covers the loop with the feedback. ``docs/stability.md``.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np

from ..errors import ParameterError
from ..plant import Plant, PlantMatrices

__all__ = ["fold_state_feedback", "check_state_gain"]


def check_state_gain(plant, state_gain, *, name: str = "state_gain") -> np.ndarray:
    """`state_gain` as a float array of shape ``(n_actuators, 2 n_dof)`` for `plant`.

    Raises
    ------
    ParameterError
        Naming `name`, for another shape or a value that is not finite.
    """
    shape = (len(plant.actuators), 2 * plant.n_dof)
    try:
        k = np.array(state_gain, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} = {state_gain!r} is not allowed: must be an array of shape (actuators, "
                             f"states) = {shape}", parameter=name, value=state_gain) from None
    if k.shape != shape:
        raise ParameterError(f"{name} of shape {k.shape} is not allowed on model {plant.name!r}: must be (actuators, "
                             f"states) = {shape}", parameter=name, value=state_gain)
    if not np.all(np.isfinite(k)):
        raise ParameterError(f"{name} = {k.tolist()!r} is not allowed: every entry must be finite",
                             parameter=name, value=state_gain)
    return k


#: What a folded plant holds beside the plant's own fields.
_EXTRA = ("_float_gain", "_exact_gain", "_gain_key", "_open_matrices")


class _FoldedPlant(Plant):
    """A plant whose matrices include ``f = K_x X`` (built by :func:`fold_state_feedback`
    only; its parts are the plant's, already validated)."""

    def exact_matrices(self, *, outputs: bool = True) -> PlantMatrices:
        return _fold(super().exact_matrices(outputs=outputs), self._exact_gain, self.n_dof, outputs=outputs)

    # Two folded plants are one loop only with the same gain (the analyses' caches key on
    # plants); a folded plant is never equal to a plant without feedback.
    def __eq__(self, other) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return self._gain_key == other._gain_key and Plant.__eq__(self, other)

    def __hash__(self) -> int:
        return hash((Plant.__hash__(self), self._gain_key))


def _unfolded(plant) -> Plant:
    """The plant without its folded feedback (same parts and channels)."""
    if not isinstance(plant, _FoldedPlant):
        return plant
    base = object.__new__(Plant)
    base.__dict__.update({key: v for key, v in plant.__dict__.items() if key not in _EXTRA and key != "matrices"})
    base.__dict__["matrices"] = plant._open_matrices
    return base


def fold_state_feedback(plant, state_gain) -> Plant:
    """`plant` with the instantaneous feedback ``f = K_x X`` folded into its loop.

    Parameters
    ----------
    plant : Plant
        A folded plant gets the sum of both feedbacks.
    state_gain : array_like, shape (n_actuators, 2 n_dof)
        ``K_x`` in the state order ``X = [q'; q]`` (N s/m on velocities, N/m on
        displacements); a zero gain gives the plant without feedback.

    Returns
    -------
    Plant
        Its ``matrices`` and ``exact_matrices()`` are the closed loop's: ``C - B K_v``,
        ``K - B K_d``, ``A + B_x K_x`` and output rows ``C_y + D_y K_x``; its channels are
        the plant's (:meth:`~tdsuspension.plant.Plant.with_channels` keeps the feedback).
        The road terms are the plant's (a road feed-forward moves no root).

    Raises
    ------
    ParameterError
        If `plant` is not a Plant or `state_gain` is not a finite array of that shape.

    Examples
    --------
    A velocity feedback across the suspension is a damper: ``f = -500 (zdot_wheel -
    zdot_body)`` on the quarter car adds 500 N s/m to ``c2``.

    >>> import numpy as np
    >>> from tdsuspension.models import load_model
    >>> plant = load_model("quarter-car")
    >>> k = np.zeros((1, 4)); k[0, :2] = [500.0, -500.0]
    >>> folded = fold_state_feedback(plant, k)
    >>> bool(np.allclose(folded.matrices.C, plant.with_values({"c2": plant.parameters()["c2"] + 500}).matrices.C))
    True
    """
    if not isinstance(plant, Plant):
        raise ParameterError(f"plant = {plant!r} is not allowed: must be a Plant", parameter="plant", value=plant)
    k = check_state_gain(plant, state_gain)
    if isinstance(plant, _FoldedPlant):
        k = k + plant._float_gain
    base = _unfolded(plant)
    if not np.any(k):
        return base
    k = k.copy()
    k.setflags(write=False)
    n = base.n_dof
    m = base.matrices
    arrays = {f: getattr(m, f) for f in PlantMatrices.__dataclass_fields__}
    arrays["C"] = m.C - m.B @ k[:, :n]
    arrays["K"] = m.K - m.B @ k[:, n:]
    arrays["A"] = m.A + m.B_x @ k
    arrays["C_y"] = m.C_y + m.D_y @ k
    for key in ("C", "K", "A", "C_y"):
        arrays[key].setflags(write=False)
    folded = object.__new__(_FoldedPlant)
    folded.__dict__.update({key: v for key, v in base.__dict__.items() if key != "matrices"})
    folded.__dict__.update({"_float_gain": k, "_gain_key": k.tobytes(), "_open_matrices": m,
                            "_exact_gain": [[Fraction(float(x)) for x in row] for row in k],
                            "matrices": PlantMatrices(**arrays)})
    return folded


def _fold(m: PlantMatrices, gain: list, n: int, *, outputs: bool) -> PlantMatrices:
    """The exact matrices with ``f = K_x X`` folded in (`gain` rows of Fractions)."""
    n_act = len(gain)

    def times_gain(left, rows: int, offset: int, width: int):
        # left (rows x n_act) @ gain[:, offset:offset + width]
        return [[sum((left[r][a] * gain[a][offset + c] for a in range(n_act) if left[r][a]), Fraction(0))
                 for c in range(width)] for r in range(rows)]

    bv, bd = times_gain(m.B, n, 0, n), times_gain(m.B, n, n, n)
    damping = [[m.C[r][c] - bv[r][c] for c in range(n)] for r in range(n)]
    stiffness = [[m.K[r][c] - bd[r][c] for c in range(n)] for r in range(n)]
    bk = times_gain(m.B_x, 2 * n, 0, 2 * n)
    a_matrix = [[m.A[r][c] + bk[r][c] for c in range(2 * n)] for r in range(2 * n)]
    c_y = m.C_y
    if outputs and m.C_y:
        dk = times_gain(m.D_y, len(m.C_y), 0, 2 * n)
        c_y = [[m.C_y[r][c] + dk[r][c] for c in range(2 * n)] for r in range(len(m.C_y))]
    return PlantMatrices(M=m.M, C=damping, K=stiffness, B=m.B, K_road=m.K_road, C_road=m.C_road, A=a_matrix,
                         B_x=m.B_x, E=m.E, E_dot=m.E_dot, C_y=c_y, D_y=m.D_y, F_y=m.F_y, G_y=m.G_y,
                         sensors=m.sensors)
