"""The eigenvalue test of asymptotic stability of ``Xdot = a X``, below every layer that
decides a delay-free loop (the plant's modal analysis, the stability package)."""

from __future__ import annotations

import numpy as np

__all__ = ["EIGENVALUE_TOLERANCE", "balanced_eigenvalues"]

#: An eigenvalue counts as in the open left half-plane if
#: ``Re < -EIGENVALUE_TOLERANCE * eps * max(1, ||a||_1)``: a multiple of the rounding error
#: of the computed eigenvalues (a root on the imaginary axis comes out within about
#: ``eps ||a||`` of it), so that stiff vehicles (a 1 g seat on a 1e10 N/m spring) are
#: judged by their slow modes correctly.
EIGENVALUE_TOLERANCE = 100.0


def balanced_eigenvalues(a: np.ndarray) -> tuple[np.ndarray, float]:
    """The eigenvalues of the balanced `a` (:func:`scipy.linalg.matrix_balance`, a diagonal
    similarity) and the threshold their real parts must stay below, 1/s.

    Balancing matters for stiff vehicles, whose raw ``||a||`` can exceed the slowest decay
    rate by 15 orders of magnitude; a root on the axis up to rounding is not below the
    threshold.
    """
    from scipy.linalg import matrix_balance

    balanced, _ = matrix_balance(a, permute=False)
    lam = np.linalg.eigvals(balanced)
    threshold = -EIGENVALUE_TOLERANCE * np.finfo(float).eps * max(float(np.linalg.norm(balanced, 1)), 1.0)
    return lam, threshold
