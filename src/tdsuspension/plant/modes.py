"""Modal analysis of a plant: undamped and damped natural frequencies, damping ratios and
mode shapes, of the passive vehicle and of the delay-free closed loop."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .._eigenvalues import balanced_eigenvalues
from .plant import Plant

__all__ = ["Mode", "ModalAnalysis", "modes"]


@dataclass(frozen=True)
class Mode:
    """One mode: undamped natural frequency (rad/s and Hz) and its shape, or for the
    damped system the eigenvalue, its natural frequency ``|lambda|`` and damping ratio
    ``-Re(lambda) / |lambda|``; the shape is normalised to a largest entry of 1, keyed by
    the degrees of freedom."""

    omega_rad_s: float
    damping_ratio: float
    eigenvalue: complex | None
    shape: dict[str, float]

    @property
    def frequency_hz(self) -> float:
        return self.omega_rad_s / (2 * np.pi)

    @property
    def dominant(self) -> str:
        """The degree of freedom with the largest amplitude in the mode."""
        return max(self.shape, key=lambda k: abs(self.shape[k]))

    def to_dict(self) -> dict[str, object]:
        out = {"omega_rad_s": self.omega_rad_s, "frequency_hz": self.frequency_hz,
               "damping_ratio": self.damping_ratio, "dominant": self.dominant, "shape": dict(self.shape)}
        if self.eigenvalue is not None:
            out["eigenvalue"] = {"real": self.eigenvalue.real, "imag": self.eigenvalue.imag}
        return out


@dataclass(frozen=True)
class ModalAnalysis:
    """Undamped modes (``K v = omega^2 M v``) and damped modes (eigenvalues of the state
    matrix; with ``closed_loop`` the delay-free loop ``A + sum_j A_j``), slowest first.

    Attributes
    ----------
    stable : bool
        Asymptotically stable: every eigenvalue left of the rounding tolerance of the
        balanced state matrix (the test of
        :func:`tdsuspension.stability.eigenvalue_stability` and of the stability screen's
        delay-free loops; a root on the axis up to rounding is not stable).
    """

    undamped: tuple[Mode, ...]
    damped: tuple[Mode, ...]
    closed_loop: bool
    stable: bool

    @property
    def rightmost(self) -> complex:
        """The eigenvalue with the largest real part, 1/s."""
        return max((m.eigenvalue for m in self.damped), key=lambda lam: lam.real)

    def to_dict(self) -> dict[str, object]:
        lam = self.rightmost
        return {"closed_loop": self.closed_loop, "stable": self.stable,
                "rightmost_root": {"real": lam.real, "imag": lam.imag},
                "undamped": [m.to_dict() for m in self.undamped],
                "damped": [m.to_dict() for m in self.damped]}


def _normalised(vector: np.ndarray, names) -> dict[str, float]:
    v = np.asarray(vector)
    k = int(np.argmax(np.abs(v)))
    if np.iscomplexobj(v):
        v = (v / v[k]).real
    else:
        v = v / v[k]
    return dict(zip(names, map(float, v)))


def modes(plant: Plant, *, closed_loop: bool = False) -> ModalAnalysis:
    """Natural frequencies, damping ratios and mode shapes of `plant`.

    Parameters
    ----------
    plant : Plant
    closed_loop : bool
        Damped modes of the loop with every channel's delay set to zero (``A + sum A_j``)
        instead of the passive vehicle.
    """
    from ..errors import ParameterError

    if not isinstance(plant, Plant):
        raise ParameterError(f"plant = {plant!r} is not allowed: must be a Plant")
    m = plant.matrices
    names = plant.dof_names
    n = plant.n_dof
    values, vectors = scipy.linalg.eigh(m.K, m.M)
    undamped = tuple(Mode(omega_rad_s=float(np.sqrt(max(w2, 0.0))), damping_ratio=0.0, eigenvalue=None,
                          shape=_normalised(vectors[:, i], names)) for i, w2 in enumerate(values))
    a = np.array(m.A)
    if closed_loop:
        for a_j in plant.delayed_matrices():
            a = a + a_j
    eigenvalues, eigenvectors = np.linalg.eig(a)
    order = np.lexsort((-eigenvalues.imag, np.abs(eigenvalues)))
    damped = []
    for i in order:
        lam = complex(eigenvalues[i])
        if lam.imag < 0:  # one of each conjugate pair
            continue
        magnitude = abs(lam)
        ratio = -lam.real / magnitude if magnitude > 0 else 1.0
        damped.append(Mode(omega_rad_s=magnitude, damping_ratio=float(ratio), eigenvalue=lam,
                           shape=_normalised(eigenvectors[n:, i], names)))
    balanced, threshold = balanced_eigenvalues(a)
    return ModalAnalysis(undamped=undamped, damped=tuple(damped), closed_loop=closed_loop,
                         stable=bool(np.all(balanced.real < threshold)))
