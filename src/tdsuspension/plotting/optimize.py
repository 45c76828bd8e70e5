"""Convergence figure of the optimiser (the paper's Figure 5)."""

from __future__ import annotations

import numpy as np

from ._base import COLORS, new_figure, save_figure, styled

__all__ = ["plot_convergence"]


def _runs(results) -> list[tuple[str, object]]:
    if hasattr(results, "search") or hasattr(results, "history_best"):
        results = [results]
    runs = []
    for entry in results:
        if isinstance(entry, tuple):
            runs.append((str(entry[0]), entry[1]))
        else:
            name = getattr(entry, "scenario", None) or getattr(entry, "method", "run")
            runs.append((str(name), entry))
    return runs


@styled
def plot_convergence(results, *, path=None, gain_scale: float = 1e3, mean: bool = True,
                     paper: bool = True):
    """Fitness, gain and delay of the global best against the iteration (Figure 5).

    Parameters
    ----------
    results : Optimization (of a one-channel (g, tau) design), OptimizationResult, or a sequence of them or of
        ``(label, result)`` pairs
        One line per run (e.g. the harmonic and the random road, or the adaptive PSO
        beside its baselines). An :class:`~tdsuspension.optimize.OptimizationResult`
        must be two-dimensional with columns (g, tau).
    path : str or Path, optional
        Where to save the figure.
    gain_scale : float
        The gain axis is in units of this many N/m (default kN/m).
    mean : bool
        Also draw the swarm's mean feasible fitness per iteration (dashed). A run whose
        local polish improved on the swarm gets an open marker past the last iteration
        with the polished J, g and tau.
    paper : bool
        Mark the paper's reported (g, tau) of each run, when known (dotted).

    Returns
    -------
    (Figure, ndarray of Axes)
        Panels: (a) fitness J, (b) gain g, (c) delay tau of the best particle.
    """
    runs = _runs(results)
    fig = new_figure(7.2, 6.2)
    axes = fig.subplots(3, 1, sharex=True)
    unit = "kN/m" if gain_scale == 1e3 else f"{gain_scale:g} N/m"
    for k, (label, res) in enumerate(runs):
        search = getattr(res, "search", res)
        color = COLORS[(k + 1) % len(COLORS)]
        it = np.arange(1, search.history_best.size + 1)
        best = np.where(np.isfinite(search.history_best), search.history_best, np.nan)
        axes[0].plot(it, best, color=color, lw=1.4, label=f"{label}: best")
        if mean:
            avg = np.where(np.isfinite(search.history_mean), search.history_mean, np.nan)
            axes[0].plot(it, avg, color=color, lw=0.8, ls="--", alpha=0.8, label=f"{label}: swarm mean")
        axes[1].plot(it, search.history_x[:, 0] / gain_scale, color=color, lw=1.2, label=label)
        axes[2].plot(it, search.history_x[:, 1], color=color, lw=1.2, label=label)
        polish = getattr(res, "polish", None)
        if polish is not None and polish.improved:
            # the local polish after the swarm: one marker past the last iteration
            x = it[-1] + 0.03 * it[-1] + 1
            j = float(res.evaluation.objective[0])
            axes[0].plot([it[-1], x], [best[-1], j], color=color, lw=0.8, ls=":")
            axes[0].plot(x, j, marker="o", mfc="white", color=color, ls="none",
                         label=f"{label}: after polish ({polish.evaluations} evaluations)")
            axes[1].plot(x, res.g / gain_scale, marker="o", mfc="white", color=color, ls="none")
            axes[2].plot(x, res.tau, marker="o", mfc="white", color=color, ls="none")
        optimum = getattr(res, "paper_optimum", None)
        if paper and optimum is not None:
            axes[1].axhline(optimum[0] / gain_scale, color=color, lw=0.8, ls=":")
            axes[2].axhline(optimum[1], color=color, lw=0.8, ls=":")
            pj = getattr(res, "paper", None)
            if pj is not None and np.isfinite(pj.objective[0]):
                axes[0].axhline(float(pj.objective[0]), color=color, lw=0.8, ls=":")
    axes[0].set_ylabel("fitness J (Eq. 15)")
    axes[0].set_title("(a) fitness of the best particle", fontsize=9, loc="left")
    axes[1].set_ylabel(f"g ({unit})")
    axes[1].set_title("(b) feedback gain of the best particle", fontsize=9, loc="left")
    axes[2].set_ylabel(r"$\tau$ (s)")
    axes[2].set_title("(c) delay of the best particle", fontsize=9, loc="left")
    axes[2].set_xlabel("iteration")
    handles, labels = axes[0].get_legend_handles_labels()
    if any(getattr(r, "paper_optimum", None) is not None for _, r in runs) and paper:
        axes[0].plot([], [], color=COLORS[0], lw=0.8, ls=":", label="paper's optimum")
        handles, labels = axes[0].get_legend_handles_labels()
    if labels:
        fig.legend(handles, labels, loc="outside lower center", ncols=min(len(labels), 2), fontsize=8)
    if path is not None:
        save_figure(fig, path)
    return fig, axes
