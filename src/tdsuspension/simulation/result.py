"""The result of a batched run."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validation import check_choice, check_real
from ..errors import ParameterError
from ..paper.vehicle import VehicleModel
from ..road import Road
from .inputs import ForceLaw

__all__ = ["SimulationResult"]

@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Time histories of a batch of simulations sharing one time grid.

    Attributes
    ----------
    time : ndarray, shape (n,)
        Sample times, s.
    g, tau : ndarray, shape (p,)
        Feedback gain (N/m for the paper's sensor) and delay (s) of each particle.
    states : ndarray, shape (p, n, 6), or None
        State in the order of :data:`~tdsuspension.model.STATE_NAMES` (None if the run
        was made with ``keep_states=False``).
    actuator_force : ndarray, shape (p, n)
        Total actuator force f, N.
    road : ndarray, shape (n,)
        Road displacement x_r, m.
    outputs : dict of str -> ndarray, shape (p, n)
        The requested outputs of :data:`~tdsuspension.model.OUTPUTS`.
    diverged : ndarray of bool, shape (p,)
        True where the run was stopped by the numerical safety net (the state left
        ``divergence_limit``); False for particles that were not simulated.
    diverged_at : ndarray, shape (p,)
        Time of divergence, s (``inf`` where the run completed or was not simulated).
    valid_samples : ndarray of int, shape (p,)
        Number of leading samples that were computed (the rest are zero).
    dt : float
        Integration step, s.
    hold : str
        Input hold of the run (``"linear"`` or ``"cubic"``).
    simulated : ndarray of bool, shape (p,)
        False where the stability analysis refused the particle (never simulated).
    stability_checked : ndarray of bool, shape (p,)
        True where the analysis applied (see the module docstring).
    asymptotically_stable : ndarray of bool, shape (p,)
        The analysis's verdict (False where it did not apply).
    unstable_roots : ndarray of int, shape (p,)
        Characteristic roots in the right half-plane by the analysis (-1: not checked).
    divergence_limit : float
        The safety net's bound on every state component, m or m/s.
    """

    time: np.ndarray
    g: np.ndarray
    tau: np.ndarray
    states: np.ndarray | None
    actuator_force: np.ndarray
    road: np.ndarray
    outputs: dict[str, np.ndarray]
    diverged: np.ndarray
    diverged_at: np.ndarray
    valid_samples: np.ndarray
    dt: float
    save_every: int = 1
    model: VehicleModel | None = None
    road_input: Road | None = None
    force_law: ForceLaw | None = None
    hold: str = "linear"
    simulated: np.ndarray | None = None
    stability_checked: np.ndarray | None = None
    asymptotically_stable: np.ndarray | None = None
    unstable_roots: np.ndarray | None = None
    divergence_limit: float = math.inf

    def __post_init__(self) -> None:
        p = self.g.size
        defaults = {"simulated": np.ones(p, dtype=bool), "stability_checked": np.zeros(p, dtype=bool),
                    "asymptotically_stable": np.zeros(p, dtype=bool),
                    "unstable_roots": np.full(p, -1, dtype=np.int64)}
        for name, value in defaults.items():
            if getattr(self, name) is None:
                object.__setattr__(self, name, value)

    @property
    def bounded(self) -> np.ndarray:
        """True where the particle was simulated and stayed within the safety net's bound."""
        return self.simulated & ~self.diverged

    @property
    def stable(self) -> np.ndarray:
        """True where nothing says the loop is unstable.

        Where the analysis applied (:attr:`stability_checked`) this is its exact verdict
        (and the run stayed bounded, which a stable loop always does); where it did not
        (a limiter, or a delayed channel with a state feedback) it is only the numerical
        :attr:`bounded`.
        """
        verdict = np.where(self.stability_checked, self.asymptotically_stable, True)
        return verdict & self.bounded

    @property
    def n_particles(self) -> int:
        return int(self.g.size)

    @property
    def duration(self) -> float:
        return float(self.time[-1])

    def __getitem__(self, name: str) -> np.ndarray:
        check_choice("output", name, self.outputs)
        return self.outputs[name]

    def output(self, name: str, particle: int = 0) -> np.ndarray:
        """One output of one particle, shape (n,)."""
        return self[name][particle]

    def window(self, *, settle: float = 0.0, until: float | None = None) -> np.ndarray:
        """Boolean mask of the samples with ``settle <= t <= until`` (s; default the whole run)."""
        settle = check_real("settle", settle, nonnegative=True)
        end = self.duration if until is None else check_real("until", until)
        if settle > self.duration:
            raise ParameterError(
                f"settle = {settle!r} is not allowed: must be <= the duration {self.duration!r} s"
            )
        tol = 1e-9 * self.dt
        return (self.time >= settle - tol) & (self.time <= end + tol)

    def to_dict(self, *, series: bool = False) -> dict[str, object]:
        out: dict[str, object] = {
            "n_particles": self.n_particles,
            "dt": self.dt,
            "hold": self.hold,
            "duration": self.duration,
            "samples": int(self.time.size),
            "g": self.g.tolist(),
            "tau": self.tau.tolist(),
            "stable": self.stable.tolist(),
            "stability_checked": self.stability_checked.tolist(),
            "unstable_roots": [None if n < 0 else int(n) for n in self.unstable_roots],
            "simulated": self.simulated.tolist(),
            "bounded": self.bounded.tolist(),
            "diverged_at": [None if not d else float(t) for d, t in zip(self.diverged, self.diverged_at)],
            "divergence_limit": self.divergence_limit,
        }
        if self.model is not None:
            out["model"] = self.model.to_dict()
        if self.road_input is not None:
            out["road"] = self.road_input.to_dict()
        if series:
            out["time"] = self.time.tolist()
            out["road_displacement"] = self.road.tolist()
            out["outputs"] = {k: v.tolist() for k, v in self.outputs.items()}
        return out


