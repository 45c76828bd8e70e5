"""All plotting of tdsuspension: the only package that imports matplotlib.

Each topic has its own module; every function takes result objects, draws on a new
:class:`matplotlib.figure.Figure` (no pyplot state, no display needed), optionally saves it
(``path=``) and returns ``(figure, axes)``. Import this package only when a plot is asked for.
"""

from ._base import COLORS, PAPER_STYLE, new_figure, save_figure
from .comparison import plot_comparison, plot_improvements
from .frequency import plot_frequency_response
from .optimize import plot_convergence
from .report import (plot_comfort, plot_controller_histories, plot_improvement_bars,
                     plot_search_convergence, plot_window_rms)
from .simulation import plot_plant_time_histories, plot_time_histories  # noqa: F401  (the first deprecated)
from .stability import plot_damping_gain_map, plot_gain_delay_chart, plot_stability_analysis

__all__ = ["PAPER_STYLE", "COLORS", "new_figure", "save_figure", "plot_frequency_response",
           "plot_time_histories", "plot_gain_delay_chart", "plot_damping_gain_map",
           "plot_stability_analysis", "plot_comparison", "plot_improvements", "plot_convergence",
           "plot_controller_histories", "plot_window_rms", "plot_comfort",
           "plot_search_convergence", "plot_improvement_bars"]
