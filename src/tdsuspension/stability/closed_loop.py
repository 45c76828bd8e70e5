"""The eigenvalue test of an undelayed linear loop, and the record of a swarm's verdicts.

:func:`eigenvalue_stability`: asymptotic stability of ``X' = a X`` from the balanced
eigenvalues of ``a`` (LQR, skyhook, backstepping without delay). :class:`LoopStability`:
per particle of a swarm, whether a test applied, its verdict and its method; the paper's
swarm test that fills it, ``loop_stability``, lives in :mod:`tdsuspension.paper.stability`
(any plant: :func:`tdsuspension.stability.screen_loops`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._eigenvalues import EIGENVALUE_TOLERANCE, balanced_eigenvalues
from .._validation import check_array
from ..errors import ParameterError

__all__ = ["LoopStability", "EigenvalueStability", "eigenvalue_stability",
           "EIGENVALUE_TOLERANCE", "LOOP_METHODS"]

#: The tests, by name (the ``method`` of :class:`LoopStability`).
LOOP_METHODS = {
    "exact": "delay stability switches (exact crossing-delay analysis, tdsuspension.stability)",
    "eigenvalues": "eigenvalues of A + B k^T + g B c^T (no delay in the loop)",
    "none": "not checked: a delayed channel with an instantaneous state feedback is not "
            "covered by the analysis",
}


@dataclass(frozen=True, eq=False)
class EigenvalueStability:
    """Eigenvalue test of an undelayed linear loop.

    Attributes
    ----------
    stable : bool
        Every eigenvalue has ``Re < -tol`` with ``tol = EIGENVALUE_TOLERANCE * eps *
        max(1, ||a_b||_1)`` (:data:`EIGENVALUE_TOLERANCE`), ``a_b`` the balanced matrix
        (:func:`scipy.linalg.matrix_balance`, a diagonal similarity, so the eigenvalues are
        the same): a root on the imaginary axis is not asymptotically stable. Balancing
        matters for stiff vehicles, whose raw ``||a||`` can exceed the slowest decay rate
        by 15 orders of magnitude.
    abscissa : float
        Largest real part, 1/s.
    unstable_roots : int
        Eigenvalues with ``Re >= -tol`` (right half-plane or on the axis).
    eigenvalues : ndarray of complex
    """

    stable: bool
    abscissa: float
    unstable_roots: int
    eigenvalues: np.ndarray


def eigenvalue_stability(a) -> EigenvalueStability:
    """Asymptotic stability of ``Xdot = a X`` from the eigenvalues of `a` (square matrix)."""
    a = check_array("a", a, ndim=2)
    if a.shape[0] != a.shape[1]:
        raise ParameterError(f"a has shape {a.shape}, which is not allowed: must be square")
    lam, threshold = balanced_eigenvalues(a)
    bad = int(np.count_nonzero(lam.real >= threshold))
    return EigenvalueStability(stable=bad == 0, abscissa=float(np.max(lam.real)),
                               unstable_roots=bad, eigenvalues=lam)


@dataclass(frozen=True, eq=False)
class LoopStability:
    """The stability of a swarm of linear loops, and how it was decided.

    Attributes
    ----------
    g, tau : ndarray, shape (p,)
        Gains of the delayed channel (N/m, N s/m for velocity sensors) and delays (s).
    checked : ndarray of bool, shape (p,)
        True where a test applies (see the module docstring).
    stable : ndarray of bool, shape (p,)
        Asymptotically stable (every root in ``Re s < 0``); False where not checked.
    unstable_roots : ndarray of int, shape (p,)
        Roots with ``Re s > 0`` (exact count; for the eigenvalue test those with
        ``Re s >= 0`` within its tolerance); -1 where not checked.
    method : tuple of str
        Per particle, a key of :data:`LOOP_METHODS`.
    """

    g: np.ndarray
    tau: np.ndarray
    checked: np.ndarray
    stable: np.ndarray
    unstable_roots: np.ndarray
    method: tuple

    @property
    def refused(self) -> np.ndarray:
        """True where the loop was checked and is not asymptotically stable."""
        return self.checked & ~self.stable

    def to_dict(self) -> dict[str, object]:
        return {"g": self.g.tolist(), "tau": self.tau.tolist(), "checked": self.checked.tolist(),
                "stable": self.stable.tolist(), "unstable_roots": self.unstable_roots.tolist(),
                "method": list(self.method)}

from .._deprecation import module_getattr  # noqa: E402

__getattr__ = module_getattr(__name__, {
    "loop_stability": "tdsuspension.paper.stability:loop_stability",
})
