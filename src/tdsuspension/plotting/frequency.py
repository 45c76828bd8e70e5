"""Frequency-response figures (the paper's Figure 2)."""

from __future__ import annotations

import math
from collections.abc import Sequence

from ._base import COLORS, log_scale, new_figure, save_figure, styled

__all__ = ["plot_frequency_response"]


@styled
def plot_frequency_response(curves: Sequence[tuple[str, object]], *, path=None,
                            names: Sequence[str] | None = None, mark_peaks=True):
    """Magnitudes of frequency responses against angular frequency (for the paper's model
    its Figure 2: ``|H1|`` and ``|H2|``).

    Parameters
    ----------
    curves : sequence of (label, FrequencyResponse)
        One curve per label (e.g. passive and delayed feedback).
    path : str or Path, optional
        Where to save the figure (PNG, PDF, SVG...).
    names : sequence of str, optional
        Magnitudes to plot, one panel each (an alias such as ``"H1"``, an output or a node;
        default the first curve's ``headline``: the paper's ``H1`` and ``H2`` for its model).
    mark_peaks : bool or sequence of int
        Mark and label the local maxima (of every curve, or of the curves with these
        indices only: labels of close peaks of several curves would collide).

    Returns
    -------
    (Figure, ndarray of Axes)
    """
    titles = {
        "H1": r"$|H_1| = \omega\,|X_p/X_r|$ (passenger acceleration / road velocity)",
        "H2": r"$|H_2| = \omega\,|X_s/X_r|$ (body acceleration / road velocity)",
    }
    if names is None:
        names = curves[0][1].headline
    fig = new_figure(6.4, 2.4 * len(names) + 0.4)
    axes = fig.subplots(len(names), 1, sharex=True, squeeze=False)[:, 0]
    for ax, name in zip(axes, names):
        for k, (label, fr) in enumerate(curves):
            color = COLORS[k % len(COLORS)]
            ax.plot(fr.omega, fr.magnitude(name), color=color, lw=1.4, label=label)
            if mark_peaks is True or (not isinstance(mark_peaks, bool) and k in mark_peaks):
                largest = sorted(fr.peaks(name), key=lambda pk: -pk.magnitude)[:3]
                for peak in largest:
                    ax.plot(peak.omega_rad_s, peak.magnitude, "o", ms=3.5, color=color)
                    ax.annotate(f"{peak.magnitude:.2f} @ {peak.omega_rad_s:.1f} rad/s",
                                (peak.omega_rad_s, peak.magnitude), textcoords="offset points",
                                xytext=(4, 4), fontsize=7, color=color)
        log_scale(ax, "x")
        ax.set_ylabel(f"|{name}| (s$^{{-1}}$)" if name in titles else f"|{name}|")
        ax.text(0.01, 0.97, titles.get(name, name), transform=ax.transAxes, va="top",
                fontsize=8)
        ax.set_ylim(bottom=0, top=ax.get_ylim()[1] * 1.15)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncols=min(len(labels), 3))
    axes[-1].set_xlabel(r"angular frequency $\omega$ (rad/s)")
    top = axes[0].secondary_xaxis("top", functions=(lambda w: w / (2 * math.pi),
                                                    lambda f: f * 2 * math.pi))
    top.set_xlabel("frequency (Hz)")
    if path is not None:
        save_figure(fig, path)
    return fig, axes
