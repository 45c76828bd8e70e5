"""
Stability of a delayed loop
===========================

A delay can stabilise a loop, destabilise it, and stabilise it again. This tutorial
follows one loop of the paper's model with stability switches: the crossing frequencies
where roots reach the imaginary axis, the critical delays, the number of unstable roots
for every delay, the independent spectral check, and the ``(g, tau)`` chart. The method
is explained in :doc:`/root-counting`.
"""

# %%
# The exact analysis
# ------------------
# A strong negative gain on the wheel displacement: the delay-free loop is stable, but
# ``F(w) = |P(iw)|^2 - |Q(iw)|^2`` has positive roots, so roots cross the axis as the
# delay grows (Theorem 1, second case). At ``tau = 0.06`` s the loop is stable again.
from tdsuspension import VehicleModel, analyze_stability

model = VehicleModel().with_feedback(g=-1.1e5, tau=0.06)
analysis = analyze_stability(model)
print(analysis.summary())

# %%
# Crossing frequencies and critical delays
# ----------------------------------------
# Each positive root ``w_k`` of F gives the critical delays
# ``tau_{k,j} = (theta_k + 2 pi j) / w_k``; at each, a pair of roots crosses in the
# direction ``sign F'(w_k)`` (+1: into the right half-plane).
for crossing in analysis.crossings:
    delays = ", ".join(f"{crossing.critical_delay(j):.4f}" for j in range(3))
    print(f"w = {crossing.omega:8.3f} rad/s, direction {crossing.direction:+d}: "
          f"tau = {delays}, ... s")
print("stable delay intervals (s):", analysis.stable_delay_intervals)
print("stability switches (s):", analysis.switch_delays)

# %%
# The number of unstable roots against the delay
# -----------------------------------------------
# ``N(tau) = N(0) + 2 sum_k dir_k #{j : tau_{k,j} < tau}``, drawn from the exact count.
# Beneath it, the spectral abscissa (the real part of the rightmost root) from the
# independent spectral method, which changes sign exactly where N leaves 0.
import numpy as np

from tdsuspension import rightmost_roots
from tdsuspension.plotting import plot_stability_analysis

tau = np.linspace(0.0, 0.32, 81)
abscissa = [rightmost_roots(model, tau=t, count=1).rightmost.real for t in tau]
fig, axes = plot_stability_analysis(analysis, tau=tau, abscissa=abscissa)

# %%
# The spectral check at one delay
# -------------------------------
# At the model's own delay, the rightmost roots from Chebyshev collocation of the
# delay equation's generator, refined by Newton's method on the characteristic matrix.
spectrum = rightmost_roots(model, count=3)
for root, residual in zip(spectrum.roots, spectrum.residuals):
    print(f"s = {root.real:+.5f} {root.imag:+.5f}i   backward error {residual:.1e}")
print("unstable roots:", spectrum.unstable_count,
      "exact count:", int(analysis.unstable_root_count(0.06)))

# %%
# The ``(g, tau)`` chart
# ----------------------
# Every gain at once: the stable region, the critical-delay curves and the
# delay-independent band ``|g| < 102 306`` N/m of Table 1 (a coarse grid here; the
# report draws a finer one).
from tdsuspension import gain_delay_chart

chart = gain_delay_chart(g=np.linspace(-3e5, 3e5, 121), tau=np.linspace(0.0, 0.6, 121),
                         abscissa_resolution=None,
                         points=[("this loop", -1.1e5, 0.06), ("paper, harmonic", 18815.15, 0.868)])
print(f"stable fraction of the chart: {chart.stable_fraction:.2f}")
fig, ax = chart.plot()

# %%
# Margins
# -------
# Gain and delay margins of a stable loop are being added to the stability analysis.
# That API has not landed yet, so this section has no example. The stable delay
# intervals above already bound the delay margin: this loop stays stable while its
# delay stays inside [0.0409, 0.1078) s.
