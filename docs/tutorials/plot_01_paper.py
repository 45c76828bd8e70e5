"""
The paper, step by step
=======================

The paper's chain -- model, frequency response (Figure 2), delay-dependent stability
(Section 3), the choice of ``(g, tau)`` (Section 4) and the time histories (Figure 6) --
through the Python API. ``tdsuspension reproduce`` runs the same chain at the paper's
full sizes and writes the report; here every step uses small, fast settings.
"""

# %%
# The vehicle: Table 1
# --------------------
# :class:`~tdsuspension.paper.parameters.VehicleParameters` holds Table 1 (SI units);
# :class:`~tdsuspension.paper.vehicle.VehicleModel` adds the delayed feedback
# ``f = g x_u(t - tau)`` between body and wheel.
from tdsuspension.paper import VehicleModel, VehicleParameters

parameters = VehicleParameters()
print(parameters)
passive = VehicleModel(parameters)
print(passive.state_space.A.shape, "state matrix (velocities first, then positions)")

# %%
# Figure 2: the passive frequency response
# ----------------------------------------
# ``H1`` is the passenger's and ``H2`` the body's acceleration per unit road velocity,
# against angular frequency in rad/s (the paper's axis is rad/s, not Hz: see the errata).
from tdsuspension import frequency_response
from tdsuspension.plotting import plot_frequency_response

harmonic_optimum = passive.with_feedback(g=18815.1535, tau=0.868044)
responses = [("passive", frequency_response(passive)),
             ("delayed feedback", frequency_response(harmonic_optimum))]
for name in ("H1", "H2"):
    for peak in responses[0][1].peaks(name):
        print(f"passive |{name}| peak {peak.magnitude:.2f} at {peak.omega_rad_s:.2f} rad/s")
fig, axes = plot_frequency_response(responses, mark_peaks=[0])

# %%
# Section 3: is the delayed loop stable?
# --------------------------------------
# The exact analysis counts the real roots of ``F(w) = |P(iw)|^2 - |Q(iw)|^2`` (Eq. 11)
# twice (Yang's sign list, as the paper's Maple ``DISCR``, and a Sturm sequence) and
# applies Theorem 1. Both of the paper's optima are delay-independent stable.
from tdsuspension import analyze_stability

for g, tau in ((18815.1535, 0.868044), (-33108.8, 0.992)):
    analysis = analyze_stability(passive.with_feedback(g=g, tau=tau))
    print(f"g = {g:9.1f} N/m: {analysis.classification}; "
          f"sign list {analysis.sign_list}")

# %%
# Section 4: choosing ``(g, tau)``
# --------------------------------
# The paper's adaptive PSO on the objective of Eq. (15) under the constraints of
# Eq. (19). The exact spectral evaluator (the steady state of the harmonic road from the
# transfer function) and a small swarm keep this fast; ``tdsuspension reproduce`` runs
# the paper's 40 particles and 100 iterations with the time-domain evaluator.
from tdsuspension.models import load_model
from tdsuspension.optimize import optimize
from tdsuspension.scenarios import get_scenario

harmonic = get_scenario("paper-harmonic")
result = optimize(load_model("seat-quarter-car"), road=harmonic, particles=20, iterations=30, seed=1,
                  reference=harmonic.paper_optimum)
print(f"ours:    g = {result.g:10.2f} N/m, tau = {result.tau:.4f} s, J = {result.objective:.6f}")
paper_g, paper_tau = harmonic.paper_optimum
print(f"paper's: g = {paper_g:10.2f} N/m, tau = {paper_tau:.4f} s, "
      f"J = {float(result.reference.objective[0]):.6f}")

# %%
# Both are delayed resonators, ``g e^{-i w tau} = k2 + i c2 w`` at the road's
# ``w = 6.6`` rad/s: the same steady state, hence the same J (see
# :doc:`/paper-differences`).
#
# Figure 6: the time histories
# ----------------------------
# The comparison simulates every controller on the scenario's road (after checking that
# its loop is stable) and gives the RMS values of Table 3.
from tdsuspension.paper.comparison import compare_scenario

comparison = compare_scenario("paper-harmonic", controllers=("passive", "delay"))
print(comparison.table())
fig, axes = comparison.plot(t_range=(0.0, 10.0))
