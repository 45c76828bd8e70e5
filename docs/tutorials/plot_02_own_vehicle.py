"""
Your own vehicle from a model file
==================================

A vehicle is a TOML model file (:doc:`/model-files`): masses, springs, dampers, an
actuator and a delayed feedback channel. Here a quarter car with a softer suspension than
the paper's is written to a file, read back, and analysed: its modes, its frequency
response from the road and its stationary RMS on an ISO 8608 road.
"""

# %%
# The model file
# --------------
# The chain form: masses on one vertical line, the body above the wheel, the tyre a
# spring to the road. The feedback channel measures the wheel's displacement and drives
# the actuator between body and wheel, ``f = g x_u(t - tau)`` (the paper's law).
import tempfile
from pathlib import Path

MODEL = """
format = 1
name = "soft-quarter-car"
[[mass]]
name = "body"
mass = 345.0                     # kg
[[mass]]
name = "wheel"
mass = 40.5
[[spring]]
name = "k2"
between = ["body", "wheel"]
stiffness = 12000.0              # N/m
[[damper]]
name = "c2"
between = ["body", "wheel"]
damping = 1200.0                 # N s/m
[[spring]]
name = "k3"
between = ["wheel", "road"]
stiffness = 190000.0
[[actuator]]
name = "suspension"
on = "wheel"
reaction = "body"
[[feedback]]
actuator = "suspension"
sensor = "wheel.displacement"
gain = 0.0                       # N/m: start passive
delay = 0.02                     # s
"""

folder = Path(tempfile.mkdtemp())
path = folder / "soft-quarter-car.toml"
path.write_text(MODEL)

# %%
# Reading it
# ----------
# :func:`~tdsuspension.models.load_model` takes a preset's name or a ``.toml`` path and
# returns a frozen :class:`~tdsuspension.plant.Plant`. Bad files are refused with one
# line naming the entry (try a spring ``between = ["body", "wheels"]``).
from tdsuspension.models import load_model

car = load_model(path)
print(car.name, "degrees of freedom:", car.dof_names)
print("outputs:", ", ".join(car.output_names))
print("channels:", car.channel_names)

# %%
# Modes
# -----
# Undamped natural frequencies with their shapes, and the damped eigenvalues.
from tdsuspension.plant import modes

analysis = modes(car)
for mode in analysis.undamped:
    shape = {name: round(value, 3) for name, value in mode.shape.items()}
    print(f"{mode.frequency_hz:6.2f} Hz  mostly {mode.dominant:5s}  shape {shape}")
for mode in analysis.damped:
    print(f"{mode.frequency_hz:6.2f} Hz  damping ratio {mode.damping_ratio:.3f}")

# %%
# Frequency response
# ------------------
# :func:`~tdsuspension.frequency.transfer_function` gives every output per unit
# road displacement; gains and delays may be batched (here three gains at once, one
# channel, hence the trailing axis of length 1).
import matplotlib.pyplot as plt
import numpy as np

from tdsuspension.frequency import transfer_function

omega = np.linspace(0.5, 100.0, 1500)                       # rad/s
gains = np.array([[0.0], [-3000.0], [3000.0]])               # N/m
delays = np.full_like(gains, 0.02)                           # s
h = transfer_function(car, omega, outputs=["body_acceleration"], gains=gains,
                      delays=delays)["body_acceleration"]
fig, ax = plt.subplots(figsize=(6.4, 3.6))
for gain, curve in zip(gains[:, 0], h):
    # per unit road velocity, the paper's Figure 2 normalisation
    ax.semilogy(omega, np.abs(curve) / omega, label=f"g = {gain:+.0f} N/m")
ax.set_xlabel("angular frequency (rad/s)")
ax.set_ylabel("|body acceleration / road velocity| (1/s)")
ax.legend()
fig.tight_layout()

# %%
# Stationary RMS on a road spectrum
# ---------------------------------
# :func:`~tdsuspension.stationary.stationary_rms` is exact: a Lyapunov equation for a
# delay-free loop, quadrature of ``|H|^2 G`` for a delayed one (:doc:`/stationary`).
from tdsuspension.stationary import RoadSpectrum, stationary_rms

road = RoadSpectrum.iso8608("C", 20.0, f_min=0.5, f_max=30.0)      # class C at 20 m/s
for gain in (0.0, -3000.0):
    response = stationary_rms(car.with_channel(car.channel_names[0], gain=gain), road)
    rms = response.rms
    print(f"g = {gain:+7.0f} N/m ({response.method}): body acceleration "
          f"{rms['body_acceleration']:.3f} m/s^2, tyre load {rms['wheel_dynamic_load']:.0f} N")
