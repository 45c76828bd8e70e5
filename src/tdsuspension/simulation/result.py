"""The one result of a batched run (:class:`SimulationResult`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validation import check_choice, check_real
from ..errors import ParameterError

__all__ = ["SimulationResult", "STATUS"]

#: What :attr:`SimulationResult.status` means, code -> message (``success`` is code 0).
STATUS = {
    0: "completed",
    1: "stopped by the safety net (a state left divergence_limit)",
    2: "not simulated: the stability analysis found the loop unstable",
}


@dataclass(frozen=True, eq=False, kw_only=True)
class SimulationResult:
    """Time histories of a batch of simulations sharing one time grid.

    Attributes
    ----------
    time : ndarray, shape (n,)
        Sample times, s.
    gains, delays : ndarray, shape (p, K)
        Each particle's channel gains and delays (s), in the order of :attr:`channels`.
    outputs : dict of str -> ndarray, shape (p, n)
        The requested outputs, by the plant's output names.
    channels : tuple of str
        The plant's channel names.
    states : ndarray, shape (p, n, n_states), or None
        State in the order of :attr:`state_names` (None if the run was made with
        ``keep_states=False``).
    state_names : tuple of str
    diverged_at : ndarray, shape (p,)
        Time the safety net stopped a particle, s (``inf`` where the run completed or was
        not simulated).
    valid_samples : ndarray of int, shape (p,)
        Number of leading samples that were computed (the rest are zero).
    dt : float
        Integration step, s.
    hold : str
        Input hold of the run (``"linear"`` or ``"cubic"``).
    save_every : int
        Every `save_every`-th node was kept.
    simulated : ndarray of bool, shape (p,)
        False where the stability analysis refused the particle (never simulated).
    stability_checked : ndarray of bool, shape (p,)
        True where the analysis applied.
    asymptotically_stable : ndarray of bool, shape (p,)
        The analysis's verdict (False where it did not apply).
    unstable_roots : ndarray of int, shape (p,)
        Characteristic roots in the right half-plane by the analysis (-1: not counted).
    stability_method : tuple of str
        Each particle's deciding method (empty where not recorded).
    divergence_limit : float
        The safety net's bound on every state component, m or m/s.
    actuator_force : ndarray, shape (p, n), or None
        Total actuator force of a one-channel loop, N.
    road : ndarray, shape (n,), or None
        Road displacement under a one-contact vehicle, m.
    contact_delays : ndarray, shape (n_contacts,)
        Each contact's road delay behind the front of its track, s.
    model, road_input, force_law : optional
        What was simulated (recorded in :meth:`to_dict`).
    """

    time: np.ndarray
    gains: np.ndarray
    delays: np.ndarray
    outputs: dict
    diverged_at: np.ndarray
    dt: float
    channels: tuple = ()
    states: np.ndarray | None = None
    state_names: tuple = ()
    valid_samples: np.ndarray | None = None
    hold: str = "linear"
    save_every: int = 1
    simulated: np.ndarray | None = None
    stability_checked: np.ndarray | None = None
    asymptotically_stable: np.ndarray | None = None
    unstable_roots: np.ndarray | None = None
    stability_method: tuple = ()
    divergence_limit: float = math.inf
    actuator_force: np.ndarray | None = None
    road: np.ndarray | None = None
    contact_delays: np.ndarray | None = None
    model: object | None = None
    road_input: object | None = None
    force_law: object | None = None

    def __post_init__(self) -> None:
        p = self.gains.shape[0]
        defaults = {"simulated": np.ones(p, dtype=bool), "stability_checked": np.zeros(p, dtype=bool),
                    "asymptotically_stable": np.zeros(p, dtype=bool),
                    "unstable_roots": np.full(p, -1, dtype=np.int64),
                    "contact_delays": np.zeros(0)}
        for name, value in defaults.items():
            if getattr(self, name) is None:
                object.__setattr__(self, name, value)
        if self.valid_samples is None:
            n = self.time.size
            node = np.arange(n) * self.save_every
            stop = np.where(np.isfinite(self.diverged_at), np.round(self.diverged_at / self.dt), 0).astype(np.int64)
            valid = np.where(np.isfinite(self.diverged_at), np.searchsorted(node, stop), n)
            object.__setattr__(self, "valid_samples", np.where(self.simulated, valid, 0).astype(np.int64))

    # ----------------------------------------------------------------- one channel
    @property
    def g(self) -> np.ndarray:
        """The gains of a one-channel loop, shape (p,)."""
        return self._one_channel("g", self.gains)

    @property
    def tau(self) -> np.ndarray:
        """The delays of a one-channel loop, s, shape (p,)."""
        return self._one_channel("tau", self.delays)

    def _one_channel(self, name: str, values: np.ndarray) -> np.ndarray:
        if values.shape[1] != 1:
            raise ParameterError(f"result.{name} is not allowed for {values.shape[1]} channels: "
                                 f"use result.{'gains' if name == 'g' else 'delays'} (one column per channel)")
        return values[:, 0]

    # ----------------------------------------------------------------- the flags
    @property
    def diverged(self) -> np.ndarray:
        """True where the safety net stopped the particle."""
        return np.isfinite(self.diverged_at)

    @property
    def bounded(self) -> np.ndarray:
        """True where the particle was simulated and stayed within the safety net's bound."""
        return self.simulated & ~self.diverged

    @property
    def stable(self) -> np.ndarray:
        """True where nothing says the loop is unstable.

        Where the analysis applied (:attr:`stability_checked`) this is its exact verdict
        (and the run stayed bounded, which a stable loop always does); where it did not
        (a limiter, or ``check_stability=False``) it is only the numerical :attr:`bounded`.
        """
        verdict = np.where(self.stability_checked, self.asymptotically_stable, True)
        return verdict & self.bounded

    @property
    def status(self) -> np.ndarray:
        """Each particle's outcome, a key of :data:`STATUS` (0 completed, 1 diverged, 2 refused)."""
        return np.where(~self.simulated, 2, np.where(self.diverged, 1, 0)).astype(np.int64)

    @property
    def success(self) -> np.ndarray:
        """True where the particle was simulated to the end (:attr:`status` 0)."""
        return self.status == 0

    @property
    def message(self) -> str:
        """One line: how many particles ended in each :data:`STATUS`."""
        counts = np.bincount(self.status, minlength=len(STATUS))
        return "; ".join(f"{int(n)} of {self.n_particles} {STATUS[code]}" for code, n in enumerate(counts) if n)

    # ----------------------------------------------------------------- access
    @property
    def n_particles(self) -> int:
        return int(self.gains.shape[0])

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
        """The run as plain data (``series``: with the time histories)."""
        out: dict[str, object] = {
            "n_particles": self.n_particles,
            "dt": self.dt,
            "hold": self.hold,
            "duration": self.duration,
            "samples": int(self.time.size),
            "channels": list(self.channels),
            "gains": self.gains.tolist(),
            "delays": self.delays.tolist(),
            "success": self.success.tolist(),
            "status": self.status.tolist(),
            "message": self.message,
            "stable": self.stable.tolist(),
            "stability_checked": self.stability_checked.tolist(),
            "stability_method": list(self.stability_method),
            "unstable_roots": [None if n < 0 else int(n) for n in self.unstable_roots],
            "simulated": self.simulated.tolist(),
            "bounded": self.bounded.tolist(),
            "diverged_at": [None if not d else float(t) for d, t in zip(self.diverged, self.diverged_at)],
            "divergence_limit": self.divergence_limit,
            "contact_delays_s": self.contact_delays.tolist(),
        }
        if self.gains.shape[1] == 1:
            out["g"] = self.g.tolist()
            out["tau"] = self.tau.tolist()
        if self.model is not None and hasattr(self.model, "to_dict"):
            out["model"] = self.model.to_dict()
        if self.road_input is not None and hasattr(self.road_input, "to_dict"):
            out["road"] = self.road_input.to_dict()
        if series:
            out["time"] = self.time.tolist()
            if self.road is not None:
                out["road_displacement"] = self.road.tolist()
            out["outputs"] = {k: v.tolist() for k, v in self.outputs.items()}
        return out
