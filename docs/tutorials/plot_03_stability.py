"""
Stability of a delayed loop
===========================

A delay can stabilise a loop, destabilise it, and stabilise it again. This tutorial
follows one loop of the paper's model with stability switches: the crossing frequencies
where roots reach the imaginary axis, the critical delays, the number of unstable roots
for every delay, the independent spectral check, the ``(g, tau)`` chart, and its delay and
gain margins; then a half car with two delayed channels, its margins and its chart over
both delays. The methods are explained in :doc:`/root-counting` and :doc:`/stability`.
"""

# %%
# The exact analysis
# ------------------
# A strong negative gain on the wheel displacement: the delay-free loop is stable, but
# ``F(w) = |P(iw)|^2 - |Q(iw)|^2`` has positive roots, so roots cross the axis as the
# delay grows (Theorem 1, second case). At ``tau = 0.06`` s the loop is stable again.
from tdsuspension import analyze_stability
from tdsuspension.paper import VehicleModel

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

from tdsuspension.stability import rightmost_roots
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
from tdsuspension.paper import gain_delay_chart

chart = gain_delay_chart(g=np.linspace(-3e5, 3e5, 121), tau=np.linspace(0.0, 0.6, 121),
                         abscissa_resolution=None,
                         points=[("this loop", -1.1e5, 0.06), ("paper, harmonic", 18815.15, 0.868)])
print(f"stable fraction of the chart: {chart.stable_fraction:.2f}")
fig, ax = chart.plot()

# %%
# Margins
# -------
# How far the loop is from losing stability: the delay margin is the interval of a factor
# ``s`` on the delay (every delay times ``s``) that contains 1 and keeps the loop stable,
# the gain margin the same for a factor ``k`` on the gain. Margins belong to a
# :class:`~tdsuspension.plant.Plant` (the same loop, from the model presets); with one
# channel their bounds are the exact stability switches, so the delay margin times the
# delay is the stable interval found above.
from tdsuspension.models import load_model
from tdsuspension.stability import channel_chart, delay_margin, gain_margin, stability_margins

paper = load_model("seat-quarter-car").with_channel("suspension", gain=-1.1e5, delay=0.06)
margin = delay_margin(paper)
print(f"delay margin: s in [{margin.lower:.4f}, {margin.upper:.4f}] ({margin.method})")
print(f"  times tau = 0.06 s: [{0.06 * margin.lower:.4f}, {0.06 * margin.upper:.4f}) s")
lo, hi = next((lo, hi) for lo, hi in analysis.stable_delay_intervals if lo <= 0.06 < hi)
print(f"  the exact stable interval:   [{lo:.4f}, {hi:.4f}) s")
gains = gain_margin(paper)
g_low, g_high = sorted((gains.lower * -1.1e5, gains.upper * -1.1e5))
print(f"gain margin: k in [{gains.lower:.4f}, {gains.upper:.4f}], "
      f"so g between {g_low:.0f} and {g_high:.0f} N/m")

# %%
# Two delayed channels: a half car
# --------------------------------
# The half car has an actuator at each axle and a channel for each,
# ``f_j = g_j y_j(t - tau_j)``. With two distinct delays there are no exact switches:
# the verdict comes from the rightmost roots (Chebyshev collocation of the generator,
# refined by Newton on ``det Z(s)``), checked by the argument principle, which counts the
# roots with ``Re s > 0`` from the winding of ``det Z`` round a half-disc
# (:doc:`/stability`).
from tdsuspension.stability import analyze_stability, argument_principle_count, channel_roots

car = load_model("half-car")
for name, gain, delay in zip(car.channel_names, (-21657.8, -82967.4), (0.03, 0.05)):
    car = car.with_channel(name, gain=gain, delay=delay)
verdict = analyze_stability(car)
print(verdict.summary())
roots = channel_roots(car, count=4)
for root in roots.roots:
    print(f"s = {root.real:+9.4f} {root.imag:+9.4f}i")
print("unstable roots, spectral:", roots.unstable_count,
      " argument principle:", argument_principle_count(car).count)

# %%
# The margins of the two-channel loop: common to both channels (every delay or every
# gain scaled together) and per channel (one scaled alone). The rear channel decides:
# shortening its delay by about a fifth destabilises the loop, the front one can take any delay.
half_car_margins = stability_margins(car)
print(half_car_margins.summary())

# %%
# The channel chart
# -----------------
# What ``tdsuspension stability --model half-car --channel ... --chart tau_front,tau_rear``
# draws: the spectral abscissa over the two delays, its zero line the stability boundary.
# Scaling both delays together moves the design along a ray through the origin; the
# common delay margin is the stable stretch of that ray (drawn in white), whose ends lie
# on the boundary. Beyond the upper end, both methods count the same unstable roots.
chart = channel_chart(car, x="tau_front", y="tau_rear", x_values=np.linspace(0.0, 0.1, 15),
                      y_values=np.linspace(0.0, 0.12, 17))
print(f"stable fraction of the chart: {chart.stable_fraction:.2f}")
fig, ax = chart.plot()
common = half_car_margins.delay
ax.plot([0.03 * common.lower, 0.03 * common.upper], [0.05 * common.lower, 0.05 * common.upper],
        color="white", lw=2.5, label="delay margin")
ax.legend(loc="lower right")

beyond = car
for name, delay in zip(car.channel_names, (0.03, 0.05)):
    beyond = beyond.with_channel(name, delay=1.1 * common.upper * delay)
print("delays x", round(1.1 * common.upper, 3), ": unstable roots, spectral",
      channel_roots(beyond).unstable_count, " argument principle", argument_principle_count(beyond).count)
