"""The convergence figure (the paper's Figure 5)."""

import numpy as np

from tdsuspension.optimize import optimize, particle_swarm
from tdsuspension.optimize.evaluation import paper_objective
from tdsuspension.paper.vehicle import VehicleModel
from tdsuspension.scenarios import get_scenario


def optimize_feedback(scenario, **options):
    """:func:`optimize` on the ``(g, tau)`` of the paper's model, its objective, its optimum beside."""
    model = VehicleModel()
    return optimize(model, road=scenario, objective=paper_objective(model), reference=scenario.paper_optimum,
                    reference_label="paper", **options)


def test_convergence_figure_from_runs_and_raw_results(tmp_path):
    from tdsuspension.plotting import plot_convergence

    harmonic = optimize_feedback(get_scenario("paper-harmonic"), evaluator="spectral", seed=0,
                                 particles=10, iterations=12)
    raw = particle_swarm(lambda x: np.sum(x**2, axis=1), [[-1, 1], [0, 2]], seed=1, iterations=9,
                         particles=6)
    fig, axes = plot_convergence([harmonic, ("sphere", raw)], path=tmp_path / "fig5.png")
    assert len(axes) == 3 and (tmp_path / "fig5.png").stat().st_size > 0
    best, mean = axes[0].lines[0], axes[0].lines[1]
    np.testing.assert_allclose(best.get_ydata(), harmonic.search.history_best)
    finite = np.where(np.isfinite(harmonic.search.history_mean), harmonic.search.history_mean, np.nan)
    np.testing.assert_allclose(mean.get_ydata(), finite)       # no feasible particle: a gap
    # g in kN/m, tau in s, of the best particle per iteration; the paper's optimum dotted
    np.testing.assert_allclose(axes[1].lines[0].get_ydata(), harmonic.search.history_x[:, 0] / 1e3)
    np.testing.assert_allclose(axes[2].lines[0].get_ydata(), harmonic.search.history_x[:, 1])
    assert any(line.get_linestyle() == ":" and np.allclose(line.get_ydata(), 0.868044394480619)
               for line in axes[2].lines)
    assert axes[0].lines[-2].get_xdata()[-1] == 9          # the raw run: 9 iterations
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "paper-harmonic: best" in labels and "sphere: swarm mean" in labels


def test_convergence_figure_marks_the_polished_point():
    """The local polish after the swarm: an open marker past the last iteration at the
    run's final J, g and tau (only when the polish improved on the swarm)."""
    from tdsuspension.plotting import plot_convergence

    run = optimize_feedback(get_scenario("paper-random"), evaluator="spectral", seed=0)
    assert run.polish is not None and run.polish.improved
    fig, axes = plot_convergence([run])
    marker = [line for line in axes[0].lines if "after polish" in str(line.get_label())]
    assert len(marker) == 1
    assert marker[0].get_xdata()[0] > run.search.iterations
    assert marker[0].get_ydata()[0] == float(run.evaluation.objective[0]) < run.search.history_best[-1]
    assert any(np.allclose(line.get_ydata(), run.tau) and line.get_marker() == "o" for line in axes[2].lines)
    plain = optimize_feedback(get_scenario("paper-random"), evaluator="spectral", seed=0, polish=False)
    _, axes = plot_convergence([plain])
    assert not any("after polish" in str(line.get_label()) for line in axes[0].lines)
