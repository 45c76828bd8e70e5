"""Time-history figures (the paper's Figure 6)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from ._base import COLORS, new_figure, save_figure, styled

__all__ = ["plot_time_histories", "plot_plant_time_histories"]

_PANELS = {
    "passenger_acceleration": ("(a) passenger vertical acceleration", "m/s$^2$"),
    "body_acceleration": ("(b) body vertical acceleration", "m/s$^2$"),
    "suspension_deflection": ("(c) suspension dynamic deflection", "m"),
    "tire_dynamic_load": ("(d) tyre dynamic load", "N"),
}


@styled
def plot_time_histories(curves: Sequence[tuple], *, path=None,
                        quantities: Sequence[str] = tuple(_PANELS), t_range=None, title: str = "",
                        styles: Sequence[tuple] | None = None, legend_columns: int = 3):
    """The paper's Figure 6: time histories of the four ride quantities, one panel each.

    Parameters
    ----------
    curves : sequence of (label, SimulationResult) or (label, SimulationResult, particle)
        One line per entry (e.g. passive and delayed feedback); `particle` selects a
        member of a batch (default 0).
    path : str or Path, optional
        Where to save the figure.
    quantities : sequence of str
        Outputs to plot (default the paper's four, laid out 2 x 2).
    t_range : (float, float), optional
        Time axis limits, s (the data are cropped to them).
    title : str
        Figure title.
    styles : sequence of (linestyle, linewidth), optional
        Cycled over the curves together with the colours (default: solid lines), so that
        overlapping curves stay distinguishable in print.
    legend_columns : int
        Columns of the legend below the panels.

    Returns
    -------
    (Figure, ndarray of Axes)
    """
    styles = list(styles) if styles else [("-", 1.0)]
    n = len(quantities)
    cols = 2 if n > 1 else 1
    rows = (n + cols - 1) // cols
    fig = new_figure(7.4, 2.4 * rows + (0.9 if title else 0.5))
    axes = fig.subplots(rows, cols, sharex=True, squeeze=False).ravel()
    for ax, name in zip(axes, quantities):
        panel, unit = _PANELS.get(name, (name.replace("_", " "), ""))
        for k, entry in enumerate(curves):
            label, result = entry[0], entry[1]
            particle = entry[2] if len(entry) > 2 else 0
            valid = int(result.valid_samples[particle])
            t = result.time[:valid]
            y = result.outputs[name][particle, :valid]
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
    """Time histories of a plant's named outputs, one panel each (two columns).

    Parameters
    ----------
    curves : sequence of (label, PlantSimulationResult) or (label, result, particle)
        One line per entry (e.g. passive and the controller); a diverged run is drawn up
        to its divergence.
    outputs : sequence of str
        Output names of the plant (each present in every result).
    path : str or Path, optional
        Where to save the figure.
    units : mapping of str to str, optional
        Unit of each output for its axis label.
    title : str
        Figure title.
    legend_columns : int
        Columns of the legend below the panels.

    Returns
    -------
    (Figure, ndarray of Axes)
    """
    units = dict(units or {})
    n = len(outputs)
    cols = 2 if n > 1 else 1
    rows = (n + cols - 1) // cols
    fig = new_figure(7.4, 1.9 * rows + (0.9 if title else 0.5))
    axes = fig.subplots(rows, cols, sharex=True, squeeze=False).ravel()
    for ax, name in zip(axes, outputs):
        for k, entry in enumerate(curves):
            label, result = entry[0], entry[1]
            particle = entry[2] if len(entry) > 2 else 0
            keep = result.time <= result.diverged_at[particle]
            ax.plot(result.time[keep], np.asarray(result.outputs[name][particle])[keep], color=COLORS[k % len(COLORS)],
                    lw=1.0, label=label)
        ax.set_title(name.replace("_", " "), fontsize=9, loc="left")
        ax.set_ylabel(units.get(name, "").replace("^2", "$^2$"))
    return _finish_panels(fig, axes, n, cols, title=title, legend_columns=legend_columns, path=path)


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
