"""
Choosing ``(g, tau)`` and checking it in the time domain
========================================================

The paper's Section 4 chooses the gain and the delay with an adaptive-inertia particle
swarm on the objective of Eq. (15), ``J = sum_i mu_i sigma_i / sigma_i,passive``, under
the constraints of Eq. (19) (a stable loop, better ride than passive, suspension travel
and tyre load within limits). Here the swarm runs on the paper's random road with the
exact spectral evaluator, and the optimum is then checked by time simulation.
"""

# %%
# The search
# ----------
# A scenario is a road with its time window. The spectral evaluator gives the exact
# stationary response from the transfer function, on this random road that of its
# continuous spectrum (the PSD integrated; ``spectrum="lines"`` takes the realisation's
# sum of sinusoids instead, see docs/objective.md); a particle whose loop is unstable is
# rejected before anything is computed.
from tdsuspension.models import load_model
from tdsuspension.optimize import optimize
from tdsuspension.plotting import plot_convergence
from tdsuspension.scenarios import get_scenario

scenario = get_scenario("paper-random")
print(scenario.description)
plant = load_model("seat-quarter-car")
result = optimize(plant, road=scenario, particles=20, iterations=40, seed=3, reference=scenario.paper_optimum)
print(f"best: g = {result.g:.1f} N/m, tau = {result.tau:.4f} s, J = {result.objective:.4f}, "
      f"feasible: {result.feasible}")
print(f"the paper's point {scenario.paper_optimum}: J = {float(result.reference.objective[0]):.4f}, "
      f"feasible: {bool(result.reference.feasible[0])}")
fig, axes = plot_convergence(result)

# %%
# The same point in the time domain
# ---------------------------------
# The paper's own evaluator simulates the loop and measures RMS values after the
# scenario's settle time. It includes what the steady state leaves out: the part of the
# start-up transient still alive in the window, the finite window over the road's
# sinusoids (the spectral value is the long-time RMS of the spectrum they sample) and the
# step error of the simulator.
from tdsuspension.optimize import make_evaluator

spectral = make_evaluator(plant, scenario, evaluator="spectral").evaluate(result.g, result.tau)
time_domain = make_evaluator(plant, scenario, evaluator="time").evaluate(result.g, result.tau)
print(f"J spectral {float(spectral.objective[0]):.4f}, time domain {float(time_domain.objective[0]):.4f}")

# %%
# Time histories
# --------------
# Every controller checks its closed loop before it simulates; the delayed feedback uses
# the exact stability-switch analysis.
from tdsuspension.controllers import DelayedFeedbackController, Passive
from tdsuspension.plotting import plot_time_histories

runs = [(name, controller.simulate(road=scenario.road, duration=scenario.duration, dt=scenario.dt))
        for name, controller in (("passive", Passive()),
                                 ("optimum", DelayedFeedbackController(g=result.g, tau=result.tau)))]
fig, axes = plot_time_histories(runs, t_range=(scenario.settle, scenario.settle + 4.0))

# %%
# An unstable choice is refused
# -----------------------------
# A point the swarm would reject is not simulated either: the loop of
# ``g = -110 kN/m`` is unstable at ``tau = 0.03`` s (see the previous tutorial).
from tdsuspension.errors import StabilityError

try:
    DelayedFeedbackController(g=-1.1e5, tau=0.03).simulate(road=scenario.road, duration=5.0)
except StabilityError as error:
    print("refused:", error)
