"""Controller design from a vehicle's matrices: the Riccati (LQR) solution."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .._deprecation import module_getattr, moved
from ..errors import ParameterError
from ..metrics import RIDE_QUANTITIES
from ..plant import as_plant

__all__ = ["LQRDesign", "LQR_OUTPUTS", "lqr_design", "objective_output_weights", "riccati_gain"]


def riccati_gain(a: np.ndarray, b: np.ndarray, q: np.ndarray, n: np.ndarray, r: np.ndarray):
    """``(K, P)`` of the LQR ``min int (X^T Q X + 2 X^T N f + f^T R f) dt``, ``f = -K X``.

    P solves ``A^T P + P A - (P B + N) R^-1 (B^T P + N^T) + Q = 0`` (scipy's
    :func:`~scipy.linalg.solve_continuous_are`); ``K = R^-1 (B^T P + N^T)``.

    Raises
    ------
    ParameterError
        If the Riccati equation has no stabilising solution the solver can find.
    """
    from scipy.linalg import solve_continuous_are

    try:
        p = solve_continuous_are(a, b, q, r, s=n)
    except (ValueError, np.linalg.LinAlgError) as exc:
        raise ParameterError(f"the LQR design is not possible: the Riccati equation has no "
                             f"stabilising solution the solver can find ({exc})") from None
    p = 0.5 * (p + p.T)
    return np.linalg.solve(r, b.T @ p + n.T), p


#: The paper's four objective terms (Eq. 15), the outputs an LQR weights.
LQR_OUTPUTS = RIDE_QUANTITIES


@dataclass(frozen=True, eq=False)
class LQRDesign:
    """The Riccati solution of an LQR: ``f = -K X``.

    Cost ``J = int (z^T W z + f^T R_f f) dt`` with the regulated outputs ``z = C_z X + D_z f``;
    with ``Q = C_z^T W C_z``, ``N = C_z^T W D_z``, ``R = D_z^T W D_z + R_f`` the gain is
    ``K = R^-1 (B^T P + N^T)`` where P solves
    ``A^T P + P A - (P B + N) R^-1 (B^T P + N^T) + Q = 0``.

    Attributes
    ----------
    K : ndarray, shape (n_actuators, n_states), or (n_states,) for one scalar force
        N per state unit (the paper's design, :class:`~tdsuspension.controllers.LQR`: one
        force on the relative state ``X_rel`` of its 6 states).
    P : ndarray, shape (n_states, n_states)
    Q, N, R : ndarray
        The cost's matrices (N has one column per actuator, R is square).
    A : ndarray, shape (n_states, n_states)
    B : ndarray, shape (n_states, n_actuators), or (n_states,) with a 1-D K
    closed_loop_eigenvalues : ndarray of complex
    outputs : tuple of str
        The weighted outputs (default the paper's four, :data:`LQR_OUTPUTS`).
    """

    K: np.ndarray
    P: np.ndarray
    Q: np.ndarray
    N: np.ndarray
    R: np.ndarray
    A: np.ndarray
    B: np.ndarray
    closed_loop_eigenvalues: np.ndarray
    outputs: tuple = LQR_OUTPUTS

    def _pbn(self) -> np.ndarray:
        b = self.B if self.B.ndim == 2 else self.B[:, None]
        return self.P @ b + self.N

    def riccati_residual(self) -> np.ndarray:
        """``A^T P + P A - (P B + N) R^-1 (B^T P + N^T) + Q`` (zero for the exact solution)."""
        pbn = self._pbn()
        return self.A.T @ self.P + self.P @ self.A - pbn @ np.linalg.solve(self.R, pbn.T) + self.Q

    def relative_residual(self) -> float:
        """``||residual|| / (||A^T P|| + ||P A|| + ||Q|| + ||(PB + N) R^-1 (PB + N)^T||)``."""
        pbn = self._pbn()
        scale = (np.linalg.norm(self.A.T @ self.P) + np.linalg.norm(self.P @ self.A)
                 + np.linalg.norm(self.Q) + np.linalg.norm(pbn @ np.linalg.solve(self.R, pbn.T)))
        return float(np.linalg.norm(self.riccati_residual()) / max(scale, np.finfo(float).tiny))

    def to_dict(self) -> dict[str, object]:
        return {"K": self.K.tolist(), "outputs": list(self.outputs),
                "closed_loop_eigenvalues": [complex(v) for v in self.closed_loop_eigenvalues],
                "relative_residual": self.relative_residual()}


def lqr_design(plant, *, output_weights, force_weight, actuators: Sequence[str] | None = None) -> LQRDesign:
    """The LQR of a plant from its matrices: :class:`LQRDesign`, ``f = -K X`` with ``K`` of
    shape (n_actuators, 2 n_dof) on the state ``X = [q'; q]``.

    Parameters
    ----------
    plant : Plant or adapter
        The vehicle (:func:`tdsuspension.plant.as_plant`; the paper's ``VehicleModel`` is its
        preset ``seat-quarter-car``).
    output_weights : mapping of output name -> weight
        ``W``, 1/(output unit)^2 (>= 0).
    force_weight : float or array_like, shape (n_driven,)
        ``R_f`` per driven actuator, 1/N^2 (>= 0; R must be positive definite overall).
    actuators : sequence of str, optional
        The actuators the design drives (default all; the others are held at zero force).
        ``K`` has one row per driven actuator, in this order.

    Raises
    ------
    ParameterError
        For an unknown output or actuator, a negative weight, R not positive definite, or no
        stabilising solution.
    """
    from .._validation import check_array, check_names

    plant = as_plant(plant)
    weights = dict(output_weights)
    names = check_names("output_weights", list(weights), plant.output_names)
    w = np.array([float(weights[k]) for k in names])
    if np.any(~np.isfinite(w)) or np.any(w < 0):
        raise ParameterError(f"output_weights = {weights!r} is not allowed: every weight must be finite and >= 0")
    driven = list(plant.actuator_names) if actuators is None else check_names("actuators", list(actuators),
                                                                              plant.actuator_names)
    columns = [plant.actuator_names.index(a) for a in driven]
    r_f = np.broadcast_to(check_array("force_weight", force_weight, ndim=None), (len(driven),)).astype(float)
    if np.any(r_f < 0):
        raise ParameterError(f"force_weight = {r_f.tolist()!r} is not allowed: must be >= 0")
    m = plant.matrices
    rows = [plant.output_names.index(k) for k in names]
    b = np.array(m.B_x)[:, columns]
    cz, dz = np.array(m.C_y)[rows], np.array(m.D_y)[rows][:, columns]
    q = cz.T @ (w[:, None] * cz)
    n = cz.T @ (w[:, None] * dz)
    r = dz.T @ (w[:, None] * dz) + np.diag(r_f)
    if np.any(np.linalg.eigvalsh(0.5 * (r + r.T)) <= 0):
        raise ParameterError(f"force_weight = {r_f.tolist()!r} with output_weights = {w.tolist()!r} is not "
                             "allowed: every actuator's force must be penalised (R > 0)")
    a = np.array(m.A)
    k, p = riccati_gain(a, b, q, n, r)
    lam = np.linalg.eigvals(a - b @ k)
    return LQRDesign(K=k, P=p, Q=q, N=n, R=r, A=a, B=b, outputs=tuple(names), closed_loop_eigenvalues=lam)


def plant_lqr_design(plant, *, output_weights, force_weight) -> LQRDesign:
    """Deprecated: :func:`lqr_design`."""
    moved("tdsuspension.controllers.plant_lqr_design", "tdsuspension.controllers.lqr_design")
    return lqr_design(plant, output_weights=output_weights, force_weight=force_weight)


def objective_output_weights(plant, road, *, speed: float | None = None) -> dict[str, float]:
    """LQR weights from the plant's objective on a road: ``w_i = mu_i / sigma_i,passive^2``
    (the quadratic analogue of Eq. 15; ``sigma`` the passive steady-state RMS on `road`,
    a sum of sinusoids; 0 for an output the road leaves at rest)."""
    from ..frequency import line_statistics, transfer_function

    plant = as_plant(plant)
    if not getattr(road, "has_spectrum", False):
        raise ParameterError(f"road = {road!r} is not allowed here: the exact steady state needs a sum of "
                             "sinusoids (harmonic, multisine or random road)")
    lines = road.sinusoids()
    names = [k for k, _ in plant.objective.weights]
    passive = transfer_function(plant, lines.omega, outputs=names, gains=np.zeros(len(plant.channels)),
                                delays=np.zeros(len(plant.channels)), speed=speed)
    sigma, _ = line_statistics(passive, lines.amplitude, lines.phase, lines.omega)
    # an output the road leaves at rest by symmetry (the roll of a car on identical tracks)
    # gets no weight: judged against its response to each track alone
    scale = {k: 0.0 for k in names}
    for track in sorted({c.track for c in plant.contacts}):
        alone = transfer_function(plant, lines.omega, outputs=names, gains=np.zeros(len(plant.channels)),
                                  delays=np.zeros(len(plant.channels)), speed=speed, track=track)
        part, _ = line_statistics(alone, lines.amplitude, lines.phase, lines.omega)
        for k in names:
            scale[k] += float(part[k]) ** 2
    return {k: (mu / float(sigma[k]) ** 2 if float(sigma[k]) > 1e-9 * math.sqrt(scale[k]) else 0.0)
            for k, mu in plant.objective.weights}


__getattr__ = module_getattr(__name__, {"PlantLQRDesign": "tdsuspension.controllers.design:LQRDesign"})
