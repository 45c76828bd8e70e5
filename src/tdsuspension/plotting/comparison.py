"""Controller-comparison figures: time histories like the paper's Figure 6, improvements."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ._base import COLORS, new_figure, save_figure, styled
from .simulation import _PANELS, plot_time_histories

__all__ = ["plot_comparison", "plot_improvements"]


@styled
def plot_comparison(comparison, *, path=None, quantities: Sequence[str] = tuple(_PANELS), t_range=None):
    """Time histories of every stable controller of a comparison (the paper's Figure 6).

    Parameters
    ----------
    comparison : tdsuspension.comparison.Comparison
    path : str or Path, optional
        Where to save the figure.
    quantities : sequence of str
        Outputs to plot (default the four of Eq. 15, one panel each).
    t_range : (float, float), optional
        Time axis limits, s.

    Returns
    -------
    (Figure, ndarray of Axes)
        Unstable controllers are left out and named in the figure title.
    """
    curves = []
    skipped = []
    for name, run in comparison.runs.items():
        if run.stable:
            curves.append((name, run.result))
        else:
            skipped.append(name)
    fig, axes = plot_time_histories(curves, quantities=quantities, t_range=t_range)
    title = f"{comparison.scenario or 'road'}: controllers compared"
    if skipped:
        title += f" (unstable, not simulated: {', '.join(skipped)})"
    fig.suptitle(title, fontsize=9)
    if path is not None:
        save_figure(fig, path)
    return fig, axes


@styled
def plot_improvements(comparison, *, reference: str = "passive", window: str = "steady_state", path=None):
    """Bar chart of the RMS improvements against `reference`, percent (Tables 3 and 4).

    Returns
    -------
    (Figure, Axes)
    """
    from ..metrics import RIDE_QUANTITIES

    imp = comparison.improvement(reference, window=window) or {}
    names = [n for n, v in imp.items() if v is not None]
    fig = new_figure(7.2, 3.2)
    ax = fig.subplots()
    x = np.arange(len(RIDE_QUANTITIES))
    width = 0.8 / max(len(names), 1)
    for k, name in enumerate(names):
        values = [imp[name][q] if imp[name][q] is not None else np.nan for q in RIDE_QUANTITIES]
        ax.bar(x + (k - (len(names) - 1) / 2) * width, values, width, label=name,
               color=COLORS[(k + 1) % len(COLORS)])
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xticks(x, [q.replace("_", " ") for q in RIDE_QUANTITIES], fontsize=8)
    ax.set_ylabel(f"improvement vs {reference} (%)")
    ax.set_title(f"RMS improvement, {window.replace('_', ' ')} window", fontsize=9, loc="left")
    if names:
        ax.legend(fontsize=8)
    if path is not None:
        save_figure(fig, path)
    return fig, ax
