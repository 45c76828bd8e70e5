"""Time-history figures (the paper's Figure 6)."""

from __future__ import annotations

from collections.abc import Sequence

from ._base import COLORS, new_figure, save_figure

__all__ = ["plot_time_histories"]

_PANELS = {
    "passenger_acceleration": ("(a) passenger vertical acceleration", "m/s$^2$"),
    "body_acceleration": ("(b) body vertical acceleration", "m/s$^2$"),
    "suspension_deflection": ("(c) suspension dynamic deflection", "m"),
    "tire_dynamic_load": ("(d) tyre dynamic load", "N"),
}


def plot_time_histories(curves: Sequence[tuple], *, path=None,
                        quantities: Sequence[str] = tuple(_PANELS), t_range=None):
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
        Time axis limits, s.

    Returns
    -------
    (Figure, ndarray of Axes)
    """
    n = len(quantities)
    cols = 2 if n > 1 else 1
    rows = (n + cols - 1) // cols
    fig = new_figure(7.2, 2.3 * rows + 0.5)
    axes = fig.subplots(rows, cols, sharex=True, squeeze=False).ravel()
    for ax, name in zip(axes, quantities):
        title, unit = _PANELS.get(name, (name.replace("_", " "), ""))
        for k, entry in enumerate(curves):
            label, result = entry[0], entry[1]
            particle = entry[2] if len(entry) > 2 else 0
            valid = int(result.valid_samples[particle])
            ax.plot(result.time[:valid], result.outputs[name][particle, :valid],
                    color=COLORS[k % len(COLORS)], lw=1.0, label=label)
        ax.set_title(title, fontsize=9, loc="left")
        ax.set_ylabel(unit)
        if t_range is not None:
            ax.set_xlim(*t_range)
    for ax in axes[n:]:
        ax.set_visible(False)
    for ax in axes[max(0, n - cols):n]:
        ax.set_xlabel("time (s)")
    handles, labels = axes[0].get_legend_handles_labels()
    if labels:
        fig.legend(handles, labels, loc="outside lower center", ncols=min(len(labels), 3))
    if path is not None:
        save_figure(fig, path)
    return fig, axes[:n]
