"""Plotting keeps its style per figure and never changes the user's matplotlib settings."""

import ast
from pathlib import Path

import matplotlib
import numpy as np
import pytest

import tdsuspension.plotting as plotting
from tdsuspension import frequency_response
from tdsuspension.paper.vehicle import VehicleModel
from tdsuspension.plotting._base import PAPER_STYLE
from tdsuspension.stability import analyze_stability

PLOTTING = Path(plotting.__file__).parent
#: A user's own style, unlike the package's in every setting the package uses.
USER_STYLE = {"font.size": 13.0, "axes.grid": False, "grid.alpha": 0.9, "axes.spines.top": True,
              "axes.spines.right": True, "legend.frameon": True}


def _public_plot_functions():
    for path in sorted(PLOTTING.glob("*.py")):
        for node in ast.parse(path.read_text(encoding="utf-8")).body:
            if isinstance(node, ast.FunctionDef) and node.name.startswith("plot_"):
                yield path.name, node


@pytest.mark.parametrize("module, node", list(_public_plot_functions()), ids=lambda v: getattr(v, "name", v))
def test_every_plotting_function_runs_in_the_style_context(module, node):
    assert any(isinstance(d, ast.Name) and d.id == "styled" for d in node.decorator_list), (module, node.name)


def test_new_figure_changes_no_setting():
    with matplotlib.rc_context(USER_STYLE):
        before = dict(matplotlib.rcParams)
        plotting.new_figure(3.0, 2.0)
        assert dict(matplotlib.rcParams) == before


def _frequency():
    fr = frequency_response(VehicleModel(), omega=np.geomspace(1.0, 100.0, 60))
    return plotting.plot_frequency_response([("passive", fr)])


def _stability():
    result = analyze_stability(VehicleModel().with_feedback(g=18815.1535, tau=0.868044), tau_max=2.0)
    return plotting.plot_stability_analysis(result)


def _bars():
    return plotting.plot_improvement_bars({"delay": {"passenger_acceleration": 12.0, "body_acceleration": -3.0,
                                                     "suspension_deflection": 5.0, "tire_dynamic_load": None}},
                                          title="improvements")


@pytest.mark.parametrize("draw", [_frequency, _stability, _bars], ids=["frequency", "stability", "bars"])
def test_a_figure_has_the_style_and_the_settings_are_left_as_they_were(draw, tmp_path):
    with matplotlib.rc_context(USER_STYLE):
        before = dict(matplotlib.rcParams)
        fig, axes = draw()
        assert dict(matplotlib.rcParams) == before
        # the style is the figure's, even when it is drawn and saved afterwards
        fig.savefig(tmp_path / "figure.png")
        ax = np.atleast_1d(axes).ravel()[0]
        assert not ax.spines["top"].get_visible() and not ax.spines["right"].get_visible()
        grid = ax.xaxis.get_gridlines()
        assert grid and grid[0].get_visible() and grid[0].get_alpha() == PAPER_STYLE["grid.alpha"]
        assert ax.xaxis.label.get_fontsize() == pytest.approx(PAPER_STYLE["font.size"])
        assert dict(matplotlib.rcParams) == before
