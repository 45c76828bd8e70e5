"""State shared by the report stages while a reproduction runs."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from .document import Figure

__all__ = ["ReportContext"]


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
        Seed of every random choice (roads, optimiser).
    results : dict
        Every number the report shows, by stage key; written to results.json.
    shared : dict
        Objects one stage computes for later ones (e.g. the optima).
    """

    workdir: Path
    quick: bool
    seed: int
    results: dict = field(default_factory=dict)
    shared: dict = field(default_factory=dict)

    @property
    def figures_dir(self) -> Path:
        path = self.workdir / "figures"
        path.mkdir(parents=True, exist_ok=True)
        return path

    def figure(self, fig, name: str, caption: str) -> Figure:
        """Save a matplotlib figure as ``figures/<name>.png`` and return its block."""
        from ..plotting import save_figure

        save_figure(fig, self.figures_dir / f"{name}.png")
        return Figure(path=f"figures/{name}.png", caption=caption)
