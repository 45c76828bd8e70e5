"""Shared figure set-up: style, colours, saving."""

from __future__ import annotations

from pathlib import Path

from matplotlib.figure import Figure

__all__ = ["PAPER_STYLE", "COLORS", "new_figure", "save_figure"]

#: rcParams applied to every figure.
PAPER_STYLE = {
    "font.size": 9,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "legend.frameon": False,
}

#: Line colours, in order of use (passive first).
COLORS = ["#1f2937", "#c2410c", "#2563eb", "#15803d", "#7c3aed", "#b91c1c"]


def new_figure(width: float, height: float) -> Figure:
    """A constrained-layout figure that needs no display (no pyplot state)."""
    import matplotlib

    matplotlib.rcParams.update(PAPER_STYLE)
    return Figure(figsize=(width, height), layout="constrained")


def save_figure(fig: Figure, path: str | Path, *, dpi: int = 150) -> Path:
    """Save `fig` to `path` (format from the suffix) and return the path."""
    path = Path(path)
    if not path.parent.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    return path
