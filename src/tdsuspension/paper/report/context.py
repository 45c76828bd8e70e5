"""State shared by the report stages while a reproduction runs."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from pathlib import Path

from ..vehicle import VehicleModel
from ..parameters import VehicleParameters
from .document import Figure

__all__ = ["ReportContext", "RunSettings"]


@dataclass(frozen=True)
class RunSettings:
    """The sizes of a reproduction run: the paper's (default) or reduced (``--quick``).

    Attributes
    ----------
    particles, iterations : int
        Swarm size and iterations of the adaptive PSO (paper: 40 and 100).
    spectral_seeds : int
        Number of seeds of the spectral cross-check search (landscape survey).
    quick : bool
        True for the reduced run.
    """

    particles: int = 40
    iterations: int = 100
    spectral_seeds: int = 10
    quick: bool = False

    @classmethod
    def for_run(cls, quick: bool) -> "RunSettings":
        if quick:
            return cls(particles=12, iterations=8, spectral_seeds=3, quick=True)
        return cls()

    def to_dict(self) -> dict[str, object]:
        return asdict(self)


@dataclass
class ReportContext:
    """Where a stage writes and what it may read.

    Attributes
    ----------
    workdir : Path
        The (temporary) report directory; figures go to ``workdir / "figures"``.
    quick : bool
        Reduced settings (fewer iterations, shorter simulations) for tests.
    seed : int
        Seed of every random choice (road phases, optimiser).
    results : dict
        Every number the report shows, by stage key; written to results.json.
    parameters : VehicleParameters
        The vehicle (default the paper's Table 1).
    shared : dict
        Objects one stage computes for later ones (e.g. ``"our_optima"``, a list of
        ``(label, {"g": .., "tau": ..})`` the stability stage marks and classifies; the
        ``"comparisons"`` the comfort stage evaluates).
    """

    workdir: Path
    quick: bool
    seed: int
    results: dict = field(default_factory=dict)
    shared: dict = field(default_factory=dict)
    parameters: VehicleParameters = field(default_factory=VehicleParameters)

    @property
    def plant(self):
        """The vehicle of this run as a :class:`~tdsuspension.plant.Plant`: the
        ``seat-quarter-car`` preset with :attr:`parameters`, passive."""
        return self.parameters.to_plant()

    @property
    def model(self) -> VehicleModel:
        """The vehicle of this run (Table 1 unless the user gave others), passive: the
        paper's adapter on :attr:`plant`."""
        return VehicleModel(parameters=self.parameters)

    @property
    def is_table1(self) -> bool:
        return self.parameters == VehicleParameters()

    @property
    def settings(self) -> RunSettings:
        return RunSettings.for_run(self.quick)

    @property
    def figures_dir(self) -> Path:
        path = self.workdir / "figures"
        path.mkdir(parents=True, exist_ok=True)
        return path

    def scenario(self, name: str):
        """The named scenario with this run's seed (random roads draw their phases from it);
        every scenario used is recorded for the run metadata."""
        from ...scenarios import get_scenario

        used = self.shared.setdefault("scenarios", {})
        if name not in used:
            used[name] = get_scenario(name, seed=self.seed)
        return used[name]

    def figure(self, fig, name: str, caption: str) -> Figure:
        """Save a matplotlib figure as ``figures/<name>.png`` (150 dpi; 72 in a quick run) and
        return its block."""
        from ...plotting import save_figure

        save_figure(fig, self.figures_dir / f"{name}.png", dpi=72 if self.quick else 150)
        return Figure(path=f"figures/{name}.png", caption=caption)
