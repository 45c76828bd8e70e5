"""Stability figures: the (g, tau) chart, the paper's Figure 3 map, N(tau) of one loop."""

from __future__ import annotations

import numpy as np

from ..limits import MAX_DELAY

from ._base import COLORS, new_figure, save_figure, styled

__all__ = ["plot_gain_delay_chart", "plot_damping_gain_map", "plot_stability_analysis", "plot_channel_chart"]

_DESTABILISING = "#b91c1c"
_STABILISING = "#2563eb"


@styled
def plot_gain_delay_chart(chart, *, path=None, curves: bool = True, abscissa: bool = True,
                          gain_scale: float = 1e3):
    """The (g, tau) chart: stable region, critical-delay curves, spectral abscissa.

    Parameters
    ----------
    chart : GainDelayChart
        From :func:`tdsuspension.stability.charts.gain_delay_chart` (any one-channel or
        equal-delay loop) or the paper's :func:`tdsuspension.paper.charts.gain_delay_chart`.
    path : str or Path, optional
        Where to save the figure.
    curves : bool
        Draw the critical-delay curves ``tau_{k,j}(g)`` (red: a root pair enters the right
        half-plane as tau grows; blue: it leaves).
    abscissa : bool
        Draw contours of the spectral abscissa (1/s) if the chart has it.
    gain_scale : float
        The g axis is shown in units of this many N/m (default kN/m).

    Returns
    -------
    (Figure, Axes)
    """
    from matplotlib.colors import BoundaryNorm, ListedColormap

    fig = new_figure(6.4, 5.2)
    ax = fig.subplots()
    if not chart.gain_unit:          # a factor on several channels' gains
        gain_scale = 1.0
    g = chart.g / gain_scale
    counts = np.clip(chart.unstable_roots, 0, None)
    top = int(max(2, counts.max()))
    levels = np.arange(-0.5, top + 1.5, 1.0)
    shades = ["#dcfce7"] + [f"#{v:02x}{v:02x}{v:02x}" for v in
                            np.linspace(225, 120, max(top, 1)).astype(int)]
    cmap = ListedColormap(shades[: len(levels) - 1])
    mesh = ax.pcolormesh(g, chart.tau, counts.T, cmap=cmap,
                         norm=BoundaryNorm(levels, cmap.N), shading="nearest", rasterized=True)
    cbar = fig.colorbar(mesh, ax=ax, pad=0.01)
    cbar.set_label("roots with Re s > 0 (green: stable)")
    step = max(1, int(np.ceil((top + 1) / 10)))
    cbar.set_ticks(np.arange(0, top + 1, step))
    if curves:
        for c in chart.curves:
            color = _DESTABILISING if c["direction"] > 0 else _STABILISING
            ax.plot(c["g"] / gain_scale, c["tau"], color=color, lw=0.8,
                    ls="-" if c["direction"] else ":")
        ax.plot([], [], color=_DESTABILISING, lw=0.8, label="critical delay, destabilising")
        ax.plot([], [], color=_STABILISING, lw=0.8, label="critical delay, stabilising")
    if abscissa and chart.abscissa is not None:
        cs = ax.contour(chart.abscissa_g / gain_scale, chart.abscissa_tau, chart.abscissa.T,
                        levels=[-1.0, -0.5, 0.0, 1.0, 5.0], colors=COLORS[0], linewidths=0.6,
                        linestyles=["--", "--", "-", ":", ":"])
        ax.clabel(cs, fontsize=6, fmt="%g")
        ax.plot([], [], color=COLORS[0], lw=0.6, label="spectral abscissa (1/s), spectral method")
    markers = [("*", 12), ("*", 12), ("P", 8), ("X", 8), ("D", 6), ("s", 6)]
    for k, p in enumerate(chart.points):
        marker, size = markers[k % len(markers)]   # later (smaller) markers stay visible on top
        ax.plot(p["g"] / gain_scale, p["tau_s"], marker=marker, ms=size, ls="none",
                color=COLORS[(k + 3) % len(COLORS)], mec="k", mew=0.5, clip_on=False, zorder=5 + k,
                label=f"{p['label']} ({'stable' if p['stable'] else 'unstable'})")
    ax.set_xlim(g[0], g[-1])
    ax.set_ylim(chart.tau[0], chart.tau[-1])
    if chart.gain_unit:
        unit = f"k{chart.gain_unit}" if gain_scale == 1e3 else f"{gain_scale:g} {chart.gain_unit}"
        ax.set_xlabel(f"feedback gain g ({unit})")
    else:
        ax.set_xlabel("factor on the channels' gains (1: the model's loop)")
    ax.set_ylabel(r"delay $\tau$ (s)")
    who = f"{chart.model}: " if chart.model else ""
    ax.set_title(f"{who}delayed {chart.sensor.replace('_', ' ')} feedback: stability chart", fontsize=9)
    handles, labels = ax.get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncols=2, fontsize=7)
    if path is not None:
        save_figure(fig, path)
    return fig, ax


@styled
def plot_damping_gain_map(result, *, path=None):
    """The paper's Figure 3: the (g1, zeta2) plane by class and by sign list of F.

    Coloured by what Theorem 1 needs: stable at tau = 0 or not, and how many real roots F
    has. With ``result.boundaries`` (the default of
    :func:`tdsuspension.stability.damping_gain_map`) the figure has two panels: the exact
    class boundaries at fine resolution on top, and below the grid of exact sign lists
    (the paper's Table 2 regions), cell by cell, with thin lines between sign lists and
    the larger regions numbered as in the region table. Without, only the second.

    Parameters
    ----------
    result : DampingGainMap
        From :func:`tdsuspension.stability.damping_gain_map`.
    path : str or Path, optional
        Where to save the figure.

    Returns
    -------
    (Figure, ndarray of Axes)
    """
    from matplotlib.patches import Patch

    both = result.boundaries is not None
    fig = new_figure(6.8, 8.6 if both else 4.8)
    axes = np.atleast_1d(fig.subplots(2 if both else 1, 1, sharex=True))
    present: set = set()
    if both:
        present |= _draw_exact_classes(axes[0], result)
    present |= _draw_sign_list_grid(axes[-1], result)
    handles = [Patch(color=_MAP_COLOURS[k], label=name) for k, name in enumerate(result.class_names)
               if k in present]
    markers = [("*", 12), ("*", 12), ("P", 8), ("X", 8), ("D", 6), ("s", 6)]
    for ax in axes:
        for k, p in enumerate(result.points):
            marker, size = markers[k % len(markers)]
            # named in the legend: nearby points would make annotations collide
            line = ax.plot(p["g1"], p["zeta2"], marker=marker, ms=size, ls="none",
                           color=COLORS[(k + 1) % len(COLORS)], mec="k", mew=0.5, zorder=5 + k,
                           label=f"{p['label']} (g1 = {p['g1']:.3g})")
            if ax is axes[0]:
                handles += line
        ax.set_ylabel(r"$\zeta_2 = c_2 / \sqrt{m_p k_2}$")
    axes[-1].set_xlabel(r"$g_1 = g / k_1$")
    fig.legend(handles=handles, loc="outside lower center", ncols=2, fontsize=7)
    if path is not None:
        save_figure(fig, path)
    return fig, axes


_MAP_COLOURS = ["#86efac", "#bfdbfe", "#fde68a", "#e9d5ff", "#fecaca"]


def _map_colours():
    from matplotlib.colors import BoundaryNorm, ListedColormap

    cmap = ListedColormap(_MAP_COLOURS)
    return cmap, BoundaryNorm(np.arange(-0.5, len(_MAP_COLOURS) + 0.5), cmap.N)


def _draw_exact_classes(ax, result) -> set:
    """The classes from the exact boundaries, at 1201 gains per row."""
    b = result.boundaries
    cmap, norm = _map_colours()
    g1 = np.linspace(b.g1_range[0], b.g1_range[1], 1201)
    grid_class = b.classify(g1)
    ax.pcolormesh(g1, b.zeta2, grid_class, cmap=cmap, norm=norm, shading="nearest", rasterized=True)
    for k in np.unique(grid_class):
        if k != 0:
            ax.contour(g1, b.zeta2, (grid_class == k).astype(float), levels=[0.5],
                       colors="#6b7280", linewidths=0.5)
    ax.contour(g1, b.zeta2, (grid_class == 0).astype(float), levels=[0.5],
               colors="#166534", linewidths=1.6)
    ax.set_title(f"(a) classes, exact boundaries on {b.zeta2.size} rows of zeta2; thick line: "
                 "delay-independent boundary", fontsize=8, loc="left")
    return set(np.unique(grid_class).tolist())


def _draw_sign_list_grid(ax, result) -> set:
    """The exact sign list of F at every grid point, coloured by class."""
    cmap, norm = _map_colours()
    grid_class = result.grid_class
    ax.pcolormesh(result.g1, result.zeta2, grid_class, cmap=cmap, norm=norm,
                  shading="nearest", rasterized=True)
    _sign_list_lines(ax, result)
    ax.contour(result.g1, result.zeta2, result.delay_independent.astype(float), levels=[0.5],
               colors="#166534", linewidths=1.6)
    ax.set_title(f"({'b' if result.boundaries is not None else 'a'}) {len(result.regions)} sign lists "
                 f"of F on the {result.g1.size} x {result.zeta2.size} grid (thin lines; the larger "
                 "regions numbered)", fontsize=8, loc="left")
    return set(np.unique(grid_class).tolist())


def _sign_list_lines(ax, result) -> None:
    """Thin lines between grid cells of different sign lists, and the regions numbered."""
    from scipy import ndimage

    gx = 0.5 * (result.g1[1:] + result.g1[:-1])
    zy = 0.5 * (result.zeta2[1:] + result.zeta2[:-1])
    dz, dg = np.diff(result.zeta2)[0], np.diff(result.g1)[0]
    for i, j in zip(*np.nonzero(np.diff(result.region, axis=1) != 0)):
        ax.plot([gx[j], gx[j]], [result.zeta2[i] - dz / 2, result.zeta2[i] + dz / 2],
                color="#6b7280", lw=0.3)
    for i, j in zip(*np.nonzero(np.diff(result.region, axis=0) != 0)):
        ax.plot([result.g1[j] - dg / 2, result.g1[j] + dg / 2], [zy[i], zy[i]],
                color="#6b7280", lw=0.3)
    for k, reg in enumerate(result.regions):
        # a region may fall apart into pieces (e.g. both sides of g1 = 0): label its largest
        # piece at the piece's grid point nearest to the piece's centre, so the number sits
        # inside the region it names
        pieces, count = ndimage.label(result.region == k)
        if count == 0:
            continue
        sizes = np.bincount(pieces.ravel())[1:]
        biggest = int(np.argmax(sizes)) + 1
        zi, gj = np.nonzero(pieces == biggest)
        if zi.size >= max(4, 0.02 * result.region.size):
            i = int(np.argmin((zi - zi.mean()) ** 2 + (gj - gj.mean()) ** 2))
            ax.text(result.g1[gj[i]], result.zeta2[zi[i]], str(reg["id"]),
                    ha="center", va="center", fontsize=7, color="#374151")


@styled
def plot_stability_analysis(analysis, *, path=None, tau=None, abscissa=None):
    """Unstable-root count N(tau) of one loop, with the spectral abscissa beneath.

    Parameters
    ----------
    analysis : StabilityAnalysis
    path : str or Path, optional
    tau : array_like, optional
        Delays for the horizontal axis, s (default up to 1.2 x the switch horizon).
    abscissa : array_like, optional
        Spectral abscissa at `tau` (1/s), drawn in a second panel.

    Returns
    -------
    (Figure, ndarray of Axes)
    """
    if tau is None:
        # the axis never reaches past the delay limit, however far the last switch lies
        top = min(max(analysis.tau_max, analysis.switch_horizon, 0.1) * 1.2, MAX_DELAY)
        tau = np.linspace(0.0, top, 2000)
    tau = np.asarray(tau, dtype=float)
    rows = 2 if abscissa is not None else 1
    fig = new_figure(6.4, 2.2 * rows + 0.6)
    axes = fig.subplots(rows, 1, sharex=True, squeeze=False)[:, 0]
    ax = axes[0]
    ax.step(tau, analysis.unstable_root_count(tau), where="post", color=COLORS[0], lw=1.2)
    for lo, hi in analysis.stable_delay_intervals:
        if lo < tau[-1]:
            # an interval reaching past the axis is drawn to its end, not stretched beyond it
            ax.axvspan(lo, tau[-1] if hi is None else min(hi, tau[-1]), color="#bbf7d0", alpha=0.6, lw=0)
    for c in analysis.crossings:
        for t in c.critical_delays(tau[-1]):
            ax.axvline(t, color=_DESTABILISING if c.direction > 0 else _STABILISING, lw=0.5,
                       alpha=0.6)
    ax.set_ylabel("roots with Re s > 0")
    ax.set_title(f"{analysis.classification} (green: stable delays; lines: critical delays)",
                 fontsize=8)
    if abscissa is not None:
        axes[1].plot(tau, abscissa, color=COLORS[1], lw=1.0)
        axes[1].axhline(0.0, color="k", lw=0.6)
        axes[1].set_ylabel("spectral abscissa (1/s)")
    axes[-1].set_xlabel(r"delay $\tau$ (s)")
    if path is not None:
        save_figure(fig, path)
    return fig, axes


@styled
def plot_channel_chart(chart, *, path=None):
    """Spectral abscissa over two channel parameters, the stability boundary traced.

    Parameters
    ----------
    chart : ChannelChart
        From :func:`tdsuspension.stability.channel_chart.channel_chart`.
    path : str or Path, optional

    Returns
    -------
    (Figure, Axes)
    """
    from matplotlib.colors import TwoSlopeNorm

    fig = new_figure(6.0, 4.8)
    ax = fig.subplots()
    a = np.asarray(chart.abscissa, dtype=float)
    span = max(float(np.nanmax(np.abs(a))), 1e-9)
    lo, hi = min(float(np.nanmin(a)), -1e-9 * span), max(float(np.nanmax(a)), 1e-9 * span)
    mesh = ax.pcolormesh(chart.x, chart.y, a.T, cmap="RdBu_r", norm=TwoSlopeNorm(0.0, lo, hi),
                         shading="nearest", rasterized=True)
    fig.colorbar(mesh, ax=ax, pad=0.01).set_label("spectral abscissa max Re s, 1/s (blue: stable)")
    if a.shape[0] > 1 and a.shape[1] > 1 and lo < 0 < hi:
        ax.contour(chart.x, chart.y, a.T, levels=[0.0], colors="k", linewidths=1.2)
    ax.plot([chart.point["x"]], [chart.point["y"]], marker="o", color="k", ms=5, ls="none",
            label="the model's values")
    unit = lambda name: "s" if name.startswith("tau_") else "N/m"  # noqa: E731
    ax.set_xlabel(f"{chart.x_name}, {unit(chart.x_name)}")
    ax.set_ylabel(f"{chart.y_name}, {unit(chart.y_name)}")
    ax.set_title(f"{chart.model}: stability chart (boundary in black)")
    ax.legend(loc="best")
    if path is not None:
        save_figure(fig, path)
    return fig, ax
