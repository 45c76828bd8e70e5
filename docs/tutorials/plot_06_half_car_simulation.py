"""
Simulating a half car: the wheelbase delay
==========================================

The generic simulator (:doc:`/simulation`) runs any vehicle's delayed loop,
``f_j = g_j y_j(t - tau_j)`` for each channel, with every contact seeing the road at its
own time: on a half car the rear wheel meets the profile ``wheelbase / speed`` after the
front one. Here a half car drives over a bump, passive and with delayed feedback at both
axles in one batch (an unstable design among them is reported, not simulated), and the
simulator is checked against the transfer function on a harmonic road.
"""

# %%
# The vehicle and its wheelbase delay
# -----------------------------------
# The half-car preset: body heave and pitch, two wheels, an actuator and a delayed channel
# at each axle (both passive until given a gain). ``contact_delays`` gives each contact's
# delay behind the front one at a speed.
import numpy as np

from tdsuspension.models import load_model

car = load_model("half-car")
speed = 10.0                                                  # m/s
print("channels:", car.channel_names, " degrees of freedom:", car.dof_names)
print("contact delays at 10 m/s (s):", car.contact_delays(speed))

# %%
# Over a bump, a batch of designs
# -------------------------------
# :func:`~tdsuspension.simulation.simulate` takes one row of channel gains and delays
# per particle: the passive car, the same feedback at both axles with equal and with
# unequal delays, and a fourth design whose rear delay is too short for its gain. Every
# particle's loop is decided before it is run (here, with two delays, by
# :func:`~tdsuspension.stability.analyze_stability`): an unstable one is reported
# and never simulated, its samples left at zero.
from tdsuspension.road import BumpRoad
from tdsuspension.simulation import simulate

gains = np.array([[0.0, 0.0], [-2e4, -2e4], [-2e4, -2e4], [-2e4, -82967.4]])   # N/m, (front, rear)
delays = np.array([[0.02, 0.02], [0.02, 0.02], [0.02, 0.04], [0.03, 0.03]])     # s
labels = ["passive", "g = -2e4 N/m, tau = 20/20 ms", "g = -2e4 N/m, tau = 20/40 ms",
          "rear g = -83e3 N/m, tau = 30 ms"]
bump = BumpRoad(height=0.05, length=2.0, speed=speed, start=0.2)
outputs = ["front_tire_dynamic_load", "rear_tire_dynamic_load", "body_acceleration",
           "body_pitch_acceleration"]
run = simulate(car, bump, duration=3.0, dt=1e-3, gains=gains, delays=delays,
               outputs=outputs, keep_states=False)
for label, stable, simulated, method in zip(labels, run.stable, run.simulated, run.stability_method):
    print(f"{label:32s} stable {stable!s:5s} simulated {simulated!s:5s} ({method})")

# %%
# The rear tyre load peaks about ``0.28`` s after the front one: the wheelbase delay.
import matplotlib.pyplot as plt

fig, axes = plt.subplots(3, 1, figsize=(6.4, 6.4), sharex=True)
for i in np.flatnonzero(run.simulated):
    label = labels[i]
    axes[0].plot(run.time, run.outputs["front_tire_dynamic_load"][i], label=label)
    axes[1].plot(run.time, run.outputs["rear_tire_dynamic_load"][i])
    axes[2].plot(run.time, run.outputs["body_pitch_acceleration"][i])
axes[0].set_ylabel("front tyre load (N)")
axes[1].set_ylabel("rear tyre load (N)")
axes[2].set_ylabel("pitch acc. (rad/s$^2$)")
axes[2].set_xlabel("time (s)")
axes[0].legend(fontsize=8)
fig.tight_layout()

front_peak = run.time[np.argmax(np.abs(run.outputs["front_tire_dynamic_load"][0]))]
rear_peak = run.time[np.argmax(np.abs(run.outputs["rear_tire_dynamic_load"][0]))]
print(f"passive: front peak at {front_peak:.3f} s, rear peak at {rear_peak:.3f} s, "
      f"{rear_peak - front_peak:.3f} s apart")

# %%
# Checked against the transfer function
# -------------------------------------
# On a harmonic road the steady state is the transfer function at the road's frequency,
# wheelbase delay included (:func:`~tdsuspension.frequency.transfer_function`, a
# frequency-domain computation independent of the time stepping). The simulated
# amplitude after the start-up transient, beside ``|H(i omega)|`` times the road's
# amplitude:
from tdsuspension.frequency import transfer_function
from tdsuspension.road import HarmonicRoad

road = HarmonicRoad(amplitude=0.01, omega=8.0)                    # m, rad/s
gains, delays, labels = gains[:3], delays[:3], labels[:3]                # the stable designs
steady = simulate(car, road, duration=20.0, dt=2e-3, gains=gains, delays=delays,
                  speed=speed, outputs=["rear_tire_dynamic_load"], keep_states=False)
late = steady.time >= 15.0
simulated = np.abs(steady.outputs["rear_tire_dynamic_load"][:, late]).max(axis=1)
h = transfer_function(car, road.omega, outputs=["rear_tire_dynamic_load"], gains=gains,
                      delays=delays, speed=speed)["rear_tire_dynamic_load"]
for label, sim, exact in zip(labels, simulated, road.amplitude * np.abs(h).ravel()):
    print(f"{label:30s} simulated {sim:8.3f} N   |H| x amplitude {exact:8.3f} N   "
          f"relative difference {abs(sim / exact - 1):.1e}")
