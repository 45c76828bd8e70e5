"""Time-history figures (the paper's Figure 6)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from ._base import COLORS, new_figure, save_figure, styled

__all__ = ["plot_time_histories"]

_PANELS = {
    "passenger_acceleration": ("(a) passenger vertical acceleration", "m/s$^2$"),
    "body_acceleration": ("(b) body vertical acceleration", "m/s$^2$"),
    "suspension_deflection": ("(c) suspension dynamic deflection", "m"),
    "tire_dynamic_load": ("(d) tyre dynamic load", "N"),
}


@styled
def plot_time_histories(curves: Sequence[tuple], *, path=None,
                        quantities: Sequence[str] = tuple(_PANELS), t_range=None, title: str = "",
                        styles: Sequence[tuple] | None = None, legend_columns: int = 3,
                        units: Mapping[str, str] | None = None, titles: Mapping[str, str] | None = None,
                        panel_height: float = 2.4):
    """Time histories of named outputs, one panel each (the paper's Figure 6 by default).

    Parameters
    ----------
    curves : sequence of (label, SimulationResult) or (label, SimulationResult, particle)
        One line per entry (e.g. passive and delayed feedback); `particle` selects a
        member of a batch (default 0). A run stopped by the safety net is drawn up to it.
    path : str or Path, optional
        Where to save the figure.
    quantities : sequence of str
        Outputs to plot (default the paper's four ride quantities, laid out 2 x 2).
    t_range : (float, float), optional
        Time axis limits, s (the data are cropped to them).
    title : str
        Figure title.
    styles : sequence of (linestyle, linewidth), optional
        Cycled over the curves together with the colours (default: solid lines), so that
        overlapping curves stay distinguishable in print.
    legend_columns : int
        Columns of the legend below the panels.
    units : mapping of str to str, optional
        Unit of each output for its axis label (default the paper's units of its four).
    titles : mapping of str to str, optional
        Panel titles; default the paper's for its four quantities. Given (even empty), an
        output without a title is titled by its name.
    panel_height : float
        Height of one row of panels, inches.

    Returns
    -------
    (Figure, ndarray of Axes)
    """
    styles = list(styles) if styles else [("-", 1.0)]
    units = dict(units or {})
    paper = titles is None
    titles = dict(titles or {})
    n = len(quantities)
    cols = 2 if n > 1 else 1
    rows = (n + cols - 1) // cols
    fig = new_figure(7.4, panel_height * rows + (0.9 if title else 0.5))
    axes = fig.subplots(rows, cols, sharex=True, squeeze=False).ravel()
    for ax, name in zip(axes, quantities):
        plain = (titles.get(name, name.replace("_", " ")), "")
        panel, unit = _PANELS.get(name, plain) if paper else plain
        unit = units[name].replace("^2", "$^2$") if name in units else unit
        for k, entry in enumerate(curves):
            label, result = entry[0], entry[1]
            particle = entry[2] if len(entry) > 2 else 0
            valid = int(result.valid_samples[particle])
            t = result.time[:valid]
            y = np.asarray(result.outputs[name][particle])[:valid]
            if t_range is not None:
                keep = (t >= t_range[0]) & (t <= t_range[1])
                t, y = t[keep], y[keep]
            ls, lw = styles[k % len(styles)]
            ax.plot(t, y, color=COLORS[k % len(COLORS)], ls=ls, lw=lw, label=label)
        ax.set_title(panel, fontsize=9, loc="left")
        ax.set_ylabel(unit)
        if t_range is not None:
            ax.set_xlim(*t_range)
    return _finish_panels(fig, axes, n, cols, title=title, legend_columns=legend_columns, path=path)


@styled
def plot_plant_time_histories(curves: Sequence[tuple], *, outputs: Sequence[str], path=None,
                              units: Mapping[str, str] | None = None, title: str = "", legend_columns: int = 3):
    """Deprecated: :func:`plot_time_histories` with ``quantities=outputs``."""
    from .._deprecation import moved

    moved("tdsuspension.plotting.plot_plant_time_histories", "tdsuspension.plotting.plot_time_histories")
    return plot_time_histories(curves, quantities=outputs, path=path, units=units, titles={}, title=title,
                               legend_columns=legend_columns, panel_height=1.9)


def _finish_panels(fig, axes, n: int, cols: int, *, title: str, legend_columns: int, path):
    """Hide the unused panels, label the bottom row's time axis, add the title and one
    legend below the panels, save; returns ``(fig, axes[:n])``."""
    for ax in axes[n:]:
        ax.set_visible(False)
    for ax in axes[max(0, n - cols):n]:
        ax.set_xlabel("time t (s)")
    if title:
        fig.suptitle(title, fontsize=9)
    handles, labels = axes[0].get_legend_handles_labels()
    if labels:
        fig.legend(handles, labels, loc="outside lower center", ncols=min(len(labels), legend_columns), fontsize=8)
    if path is not None:
        save_figure(fig, path)
    return fig, axes[:n]
