"""The stability record of a controller's closed loop, :class:`ClosedLoopStability`, and
the verdict on a plant's linear loop, :func:`plant_loop_stability`."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import StabilityError
from ..plant import as_plant
from ..stability.analysis import METHODS

__all__ = ["ClosedLoopStability", "plant_loop_stability"]


@dataclass(frozen=True, eq=False)
class ClosedLoopStability:
    """The stability check of a controller's closed loop (done before any simulation).

    Attributes
    ----------
    controller : str
        The controller's name.
    stable : bool
        True if the loop is asymptotically stable (every root in the open left half-plane;
        for the semi-active device: by passivity).
    method : str
        How it was decided (eigenvalues, the delay stability-switch analysis, passivity).
    spectral_abscissa : float
        Largest real part of the (linear part's) characteristic roots, 1/s.
    rightmost_roots : ndarray of complex
        The rightmost roots (Im >= 0), 1/s.
    classification : str or None
        Theorem 1 class of a loop with one delay (or one common delay); None otherwise.
    note : str
        What the check does not cover (e.g. saturation).
    delayed : bool
        The loop has a delay (its roots come from the spectral method).
    """

    controller: str
    stable: bool
    method: str
    spectral_abscissa: float
    rightmost_roots: np.ndarray
    classification: str | None = None
    note: str = ""
    delayed: bool = False

    def root_text(self, digits: int = 6) -> str:
        """``"rightmost root a+bi 1/s"``, or for an unstable loop whose computed roots are
        all stable (the spectral method missed the unstable ones), which root that is."""
        if not self.rightmost_roots.size:
            return "no root computed"
        root = complex(self.rightmost_roots[0])
        text = f"{root.real:.{digits}g}{root.imag:+.{digits}g}i 1/s"
        if not self.stable and root.real < 0:
            return ("its unstable roots were not located by the spectral method, whose "
                    f"rightmost root is {text}")
        return f"rightmost root {text}"

    def raise_if_unstable(self, description: str = "") -> None:
        """Raise :class:`StabilityError` if the loop is not asymptotically stable."""
        if not self.stable:
            raise StabilityError(
                f"controller {self.controller!r}{' (' + description + ')' if description else ''} "
                f"is not allowed here: its closed loop is not asymptotically stable "
                f"({self.root_text()}, by {self.method}); "
                "change its gains"
            )

    def resolution_note(self, dt: float, hold: str | None = None) -> str:
        """A warning if the step `dt` does not resolve the delayed loop's slow roots, else "".

        The hold integrates the delay-free dynamics exactly, but the delayed feedback is
        interpolated between steps, so a delayed loop's own oscillations need the step the
        road's do (``|s| dt <= 1``, :data:`tdsuspension.simulation.RESOLUTION`). Checked
        for the rightmost roots that persist in a ride simulation (``Re s > -10`` 1/s); a
        loop close to its stability boundary has such a root at a high frequency. With
        ``hold="linear"`` the note also suggests the cubic hold.
        """
        from ..simulation import RESOLUTION

        if not self.delayed or not self.stable:
            return ""
        roots = np.asarray(self.rightmost_roots, dtype=complex)
        slow = roots[(roots.real > -10.0) & (np.abs(roots) * dt > RESOLUTION)]
        if slow.size == 0:
            return ""
        worst = slow[np.argmax(np.abs(slow))]
        return (f"dt = {dt:g} s under-resolves the delayed loop: its root {worst.real:.4g}"
                f"{worst.imag:+.4g}i 1/s has |s| dt = {abs(worst) * dt:.3g} > {RESOLUTION:g} (the "
                f"delayed feedback is interpolated between steps); use dt <= "
                f"{RESOLUTION / abs(worst):.3g} s" + (" or the cubic hold" if hold == "linear" else ""))

    def to_dict(self) -> dict[str, object]:
        return {"controller": self.controller, "stable": self.stable, "method": self.method,
                "spectral_abscissa": self.spectral_abscissa,
                "rightmost_roots": [complex(r) for r in self.rightmost_roots],
                "classification": self.classification, "note": self.note}


def _upper_half(roots: np.ndarray) -> np.ndarray:
    roots = np.asarray(roots, dtype=complex)
    roots = roots[roots.imag >= -1e-12 * np.maximum(1.0, np.abs(roots))]
    return roots[np.argsort(-roots.real, kind="stable")]


def _eigen_stability(name: str, a: np.ndarray, method: str, note: str = "") -> ClosedLoopStability:
    # the same test (and tolerance) as the simulator's check before a run
    from ..stability import eigenvalue_stability

    test = eigenvalue_stability(a)
    return ClosedLoopStability(controller=name, stable=test.stable, method=method,
                               spectral_abscissa=test.abscissa, rightmost_roots=_upper_half(test.eigenvalues),
                               note=note)


def plant_loop_stability(plant, *, state_gain=None, controller: str = "loop") -> ClosedLoopStability:
    """The verdict on a plant's linear loop at its channels' gains and delays, with its roots.

    A delayed loop: one call of :func:`tdsuspension.stability.analyze_stability`
    (`state_gain` folded into the loop), the method chosen by the loop's delays (one delay,
    equal delays, several delays, spectral), its verdict, rightmost roots, spectral
    abscissa, Theorem 1's class where an exact analysis decides, and its note where the
    methods disagree. A loop without an active delayed channel: the eigenvalues of ``A +
    B_x K_x + sum_j g_j B_x e_j c_j^T`` (the float verdict the screen, the modes and the
    stationary response share).

    Parameters
    ----------
    plant : Plant
        With its channels' gains (N/m, N s/m for a velocity sensor) and delays (s).
    state_gain : array_like, shape (n_actuators, 2 n_dof), optional
        ``K_x`` of an instantaneous feedback ``f = K_x X`` (N s/m, N/m; default none).
    controller : str
        The name the result carries.

    Returns
    -------
    ClosedLoopStability
    """
    from ..stability import analyze_stability
    from ..stability.state_feedback import fold_state_feedback

    plant = as_plant(plant)
    k_x = None if state_gain is None or not np.any(state_gain) else np.asarray(state_gain, dtype=float)
    if not any(c.gain != 0.0 and c.delay > 0.0 for c in plant.channels):
        folded = plant if k_x is None else fold_state_feedback(plant, k_x)
        a = np.array(folded.matrices.A) + sum(np.array(a_j) for a_j in folded.delayed_matrices())
        return _eigen_stability(controller, a, "eigenvalues of A + B_x K_x")
    analysis = analyze_stability(plant, state_gain=k_x)
    return ClosedLoopStability(
        controller=controller, stable=bool(analysis.stable),
        method=f"{analysis.method}: {METHODS[analysis.method]} (tdsuspension.stability) with spectral roots",
        spectral_abscissa=float(analysis.spectral_abscissa), rightmost_roots=_upper_half(analysis.rightmost_roots),
        classification=analysis.classification, delayed=True, note=analysis.note)
