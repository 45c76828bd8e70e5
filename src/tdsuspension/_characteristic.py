"""The one float characteristic matrix of a plant's loop, ``Z(s)``.

``M q'' + C q' + K q = sum_j g_j b_j y_j(t - tau_j)``, ``y_j = d_j . q + v_j . q'``, has

``Z(s) = M s^2 + C s + K - sum_j g_j e^{-s tau_j} b_j (d_j + s v_j)^T``

(:meth:`ChannelSystem.characteristic_matrix`); the exact P and Q of one channel are
:func:`tdsuspension.stability.characteristic.plant_characteristic`. Every float evaluation of ``Z(s)`` (the
spectral method's Newton steps, the argument principle, the margins, the charts, the
paper's ``VehicleModel.characteristic_matrix``) goes through this one.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import ParameterError
from .plant import as_plant

__all__ = ["ChannelSystem", "channel_system", "characteristic_matrix", "MAX_STABILITY_DOF"]


def _root_bound(system) -> float:
    """R with every root of ``Re s >= 0`` in ``|s| <= R`` (1/s).

    Such a root is an eigenvalue of ``A + sum_j A_j e^{-s tau_j}`` with ``|e^{-s tau_j}| <= 1``;
    the norms are taken in one balanced basis, where they are close to the spectral radius.
    """
    from scipy.linalg import matrix_balance

    a = system.state_matrices[0]
    ads = system.delayed_matrices()
    total = np.abs(a) + sum(np.abs(x) for x in ads)
    _, (scale, _) = matrix_balance(total, permute=False, separate=True)
    t = lambda x: x * scale[None, :] / scale[:, None]  # noqa: E731
    return float(np.linalg.norm(t(a), 2) + sum(np.linalg.norm(t(x), 2) for x in ads))


@dataclass(frozen=True, eq=False)
class ChannelSystem:
    """The loop ``M q'' + C q' + K q = sum_j g_j b_j y_j(t - tau_j)`` (float, SI units).

    Attributes
    ----------
    M, C, K : ndarray, shape (n, n)
    b : ndarray, shape (m, n)
        Actuator column of each channel (generalised forces per N).
    d, v : ndarray, shape (m, n)
        Sensor rows on displacements and velocities.
    gains : ndarray, shape (m,)
        N/m (N s/m for velocity sensors).
    delays : ndarray, shape (m,)
        s.
    names : tuple of str
    """

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    b: np.ndarray
    d: np.ndarray
    v: np.ndarray
    gains: np.ndarray
    delays: np.ndarray
    names: tuple = ()
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def n_dof(self) -> int:
        return self.M.shape[0]

    @property
    def tau_max(self) -> float:
        return float(self.delays.max()) if self.delays.size else 0.0

    def with_values(self, *, gains=None, delays=None) -> "ChannelSystem":
        """A copy with other gains and/or delays (arrays of shape (m,))."""
        g = self.gains if gains is None else np.asarray(gains, dtype=float).reshape(self.gains.shape)
        t = self.delays if delays is None else np.asarray(delays, dtype=float).reshape(self.delays.shape)
        return ChannelSystem(M=self.M, C=self.C, K=self.K, b=self.b, d=self.d, v=self.v, gains=g,
                             delays=t, names=self.names)

    # ------------------------------------------------------------------ state space
    @property
    def state_matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(A, B, Cs)``: ``X' = A X + sum_j g_j B[:, j] Cs[j] @ X(t - tau_j)``, ``X = [q'; q]``."""
        if "ss" not in self._cache:
            n = self.n_dof
            minv = np.linalg.inv(self.M)
            a = np.zeros((2 * n, 2 * n))
            a[:n, :n] = -minv @ self.C
            a[:n, n:] = -minv @ self.K
            a[n:, :n] = np.eye(n)
            bx = np.zeros((2 * n, self.b.shape[0]))
            bx[:n] = minv @ self.b.T
            cs = np.hstack([self.v, self.d])
            self._cache["ss"] = (a, bx, cs)
        return self._cache["ss"]

    def delayed_matrices(self) -> list[np.ndarray]:
        a, bx, cs = self.state_matrices
        return [g * np.outer(bx[:, j], cs[j]) for j, g in enumerate(self.gains)]

    # ------------------------------------------------------------------ Z(s)
    def characteristic_matrix(self, s, *, delay_factors=None, gains=None) -> tuple[np.ndarray, np.ndarray]:
        """``Z(s)`` and ``Z'(s)``; `s` of shape (k,) gives shape (k, n, n).

        `delay_factors`, shape (..., m) broadcast against `s`, stand for ``e^{-s tau_j}``
        (default computed from the delays; ``Z'`` is then the derivative at fixed factors
        plus the factors' own derivative ``-tau_j e^{-s tau_j}``). `gains`, shape (..., m)
        broadcast against `s`, evaluate many gains at once (default the system's).
        """
        s = np.asarray(s, dtype=complex)[..., None, None]
        z = self.M * s**2 + self.C * s + self.K
        dz = 2.0 * self.M * s + self.C
        for j, g in enumerate(self.gains):
            if gains is not None:
                g = np.asarray(gains, dtype=float)[..., j][..., None, None]
            elif g == 0.0:
                continue
            if delay_factors is None:
                e = g * np.exp(-s * self.delays[j])
            else:
                e = g * np.asarray(delay_factors, dtype=complex)[..., j][..., None, None]
            bd, bv = np.outer(self.b[j], self.d[j]), np.outer(self.b[j], self.v[j])
            z = z - e * (bd + s * bv)
            dz = dz - e * (bv - self.delays[j] * (bd + s * bv))
        return z, dz

    def residual_scale(self, s) -> np.ndarray:
        """The size of the terms of ``Z(s)`` (for the backward error)."""
        s = np.asarray(s, dtype=complex)
        norm = lambda x: np.linalg.norm(x, 2)  # noqa: E731
        out = norm(self.M) * np.abs(s) ** 2 + norm(self.C) * np.abs(s) + norm(self.K)
        for j, g in enumerate(self.gains):
            out = out + (abs(g) * norm(self.b[j]) * np.hypot(norm(self.d[j]), np.abs(s) * norm(self.v[j]))
                         * np.abs(np.exp(-s * self.delays[j])))
        return out

    def determinant(self, s) -> np.ndarray:
        """``det Z(s) / det M`` (vectorised): the characteristic function, monic in s."""
        z, _ = self.characteristic_matrix(s)
        return np.linalg.det(z) / np.linalg.det(self.M)

    def root_bound(self) -> float:
        return _root_bound(self)

    def normalised_determinant(self, s, w0: float):
        """``det Z(s) / (det M (s + w0)^{2n})``."""
        z, _ = self.characteristic_matrix(s)
        return np.linalg.det(z / (np.asarray(s)[..., None, None] + w0) ** 2) / np.linalg.det(self.M)

    def static_matrix(self) -> np.ndarray:
        """``Z(0)`` (det M > 0, so the sign of its determinant gives the parity)."""
        return self.K - sum(g * np.outer(self.b[j], self.d[j]) for j, g in enumerate(self.gains))

    def natural_scale(self) -> float:
        return max(float(np.sqrt(np.max(np.abs(np.linalg.eigvals(np.linalg.solve(self.M, self.K)))))), 1e-3)


#: Largest number of degrees of freedom the floating stability methods accept: the argument
#: principle evaluates ``det Z`` (cost ~ n^3) at up to hundreds of thousands of points, so
#: 100 degrees of freedom take about a minute and the cost grows eightfold per doubling.
MAX_STABILITY_DOF = 150


def channel_system(plant) -> ChannelSystem:
    """The :class:`ChannelSystem` of a :class:`~tdsuspension.plant.Plant` (its channels'
    gains and delays).

    Raises
    ------
    ParameterError
        For a plant with more than :data:`MAX_STABILITY_DOF` degrees of freedom (refused
        before any work).
    """
    plant = as_plant(plant)
    if plant.n_dof > MAX_STABILITY_DOF:
        minutes = (plant.n_dof / 100.0) ** 3
        raise ParameterError(
            f"model {plant.name!r} with {plant.n_dof} degrees of freedom is not allowed for the stability "
            f"analysis: at most {MAX_STABILITY_DOF} (tdsuspension.stability.delays.MAX_STABILITY_DOF); its "
            f"argument-principle count would take about {minutes:.0f} minutes or more")
    m = plant.matrices
    n = plant.n_dof
    cols = [plant.actuator_names.index(c.actuator) for c in plant.channels]
    sensors = np.asarray(m.sensors, dtype=float).reshape(len(plant.channels), 2 * n)
    return ChannelSystem(
        M=np.asarray(m.M, float), C=np.asarray(m.C, float), K=np.asarray(m.K, float),
        b=np.asarray(m.B, float)[:, cols].T.reshape(len(cols), n),
        d=sensors[:, n:], v=sensors[:, :n],
        gains=np.array([c.gain for c in plant.channels], dtype=float),
        delays=np.array([c.delay for c in plant.channels], dtype=float),
        names=plant.channel_names)




def characteristic_matrix(plant, s, *, delay_factors=None) -> np.ndarray:
    """``Z(s) = M s^2 + C s + K - sum_j g_j E_j b_j (d_j + s v_j)^T`` of a plant's loop.

    Parameters
    ----------
    plant : Plant or an adapter carrying one
        With its channels' gains (N/m, N s/m for velocity sensors) and delays (s).
    s : complex or array of complex, shape (k,)
        Laplace variable(s), 1/s.
    delay_factors : complex or array, optional
        The values standing for ``E_j = e^{-s tau_j}``, broadcast against `s` (shape (k,) or
        (k, m)); default computed from the channels' delays. Passing them lets an analysis
        treat the delay factor as a variable.

    Returns
    -------
    ndarray, shape (..., n, n), complex
    """
    system = channel_system(plant)
    s = np.asarray(s, dtype=complex)
    if delay_factors is None:
        return system.characteristic_matrix(s)[0]
    factors = np.asarray(delay_factors, dtype=complex)
    if factors.ndim == s.ndim:
        factors = np.repeat(factors[..., None], system.gains.size, axis=-1)
    return system.characteristic_matrix(s, delay_factors=factors)[0]
