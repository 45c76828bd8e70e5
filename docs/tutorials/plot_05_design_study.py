"""
A design study
==============

One design, many vehicles: how does the delayed feedback hold up when the passenger's
mass and the suspension damper vary? A design study (:doc:`/studies`) draws a population
of vehicles, evaluates every controller on every member and returns one table row per
case. This one is small -- 8 passengers at 3 dampers, 2 controllers, 48 cases of the exact
spectral evaluator, computed in this process -- the command ``tdsuspension study run``
runs the same file on a Dask cluster and writes the table as Parquet.
"""

# %%
# The study file
# --------------
# A TOML text: the model, the road (the paper's random road), the evaluator, the seeded
# sampling of the distributed factors, the grid factors, the controllers. Here the
# passenger's mass is drawn uniformly between 50 and 120 kg (a Sobol' sequence), the
# damper ``c2`` takes three values, and the controllers are the passive car and one
# delayed feedback on the wheel's displacement (picked from a coarse ``(g, tau)`` sweep
# on the nominal car, itself a study with ``delay.g`` and ``delay.tau`` as grid factors).
from tdsuspension.studies import case_count, parse_study

STUDY = """
format = 1
name = "passenger-and-damper"
model = "seat-quarter-car"
road = "random"
evaluator = "spectral"
seed = 7
samples = 8
sampling = "sobol"

[factors]
m_p = { distribution = "uniform", low = 50.0, high = 120.0 }    # kg
c2 = { values = [1000.0, 1500.0, 2000.0] }                      # N s/m

[[controller]]
name = "passive"

[[controller]]
name = "delay"
g = -8000.0       # N/m
tau = 0.2         # s
"""

study = parse_study(STUDY, label="passenger-and-damper")
print(study.name, "--", case_count(study), "cases")

# %%
# Running it
# ----------
# :func:`~tdsuspension.studies.run_study` returns a ``pandas.DataFrame``;
# ``workers=0`` computes in this process (a local Dask cluster pays seconds of start-up
# that a study this small does not repay). Each controller's loop is checked for
# stability before it is evaluated; ``objective`` is the model's weighted RMS ratio to
# the same member's passive car (1 for the passive rows).
from tdsuspension.studies import run_study

frame = run_study(study, workers=0)
columns = ["member", "controller", "m_p", "c2", "status", "passenger_acceleration",
           "tire_dynamic_load", "objective"]
print(frame[columns].head(6).to_string(index=False))
print()
print("status of the cases:", frame["status"].value_counts().to_dict())

# %%
# What the table says
# -------------------
# The delayed feedback against the passive car, damper by damper: the mean objective and
# the share of members it improves (objective below 1).
delay = frame[frame["controller"] == "delay"]
summary = delay.groupby("c2")["objective"].agg(["mean", "min", "max"])
summary["improved"] = delay.groupby("c2")["objective"].apply(lambda j: (j < 1).mean())
print(summary.round(3).to_string())

# %%
# One row checked in the time domain
# ----------------------------------
# The spectral evaluator gives the exact stationary RMS on the road's continuous
# spectrum. Independently, the first delayed row's vehicle simulated for 200 s on one
# realisation of that road (:func:`~tdsuspension.simulation.simulate`, the road a
# sum of 200 sinusoids with random phases; the cubic hold, whose 5 ms steps are as
# accurate as 1 ms ones of the linear hold), its RMS taken after the start-up: the two
# agree to within the scatter of a finite window, a few tenths of a percent.
import numpy as np

from tdsuspension.models import load_model
from tdsuspension.road import RandomRoad
from tdsuspension.simulation import simulate

row = delay.iloc[0]
vehicle = load_model("seat-quarter-car").with_values({"m_p": row["m_p"], "c2": row["c2"]})
vehicle = vehicle.with_channel("suspension", gain=row["g"], delay=row["tau"])
names = ["passenger_acceleration", "tire_dynamic_load"]
run = simulate(vehicle, RandomRoad(level=7.3e-6, seed=7), duration=200.0, dt=5e-3,
               hold="cubic", outputs=names, keep_states=False)
window = run.time >= 10.0
for name in names:
    simulated = float(np.sqrt(np.mean(run.outputs[name][0, window] ** 2)))
    print(f"{name:24s} table {row[name]:.5g}   simulated {simulated:.5g}   "
          f"difference {simulated / row[name] - 1:+.2%}")

# %%
# The conflict diagram
# --------------------
# Comfort (passenger acceleration) against road holding (tyre load), one point per case,
# coloured by the suspension travel: the passive points (circles) and the delayed designs
# (triangles). :mod:`tdsuspension.plotting.studies` draws it from the table, as
# ``tdsuspension study report`` does.
from tdsuspension.plotting.studies import plot_conflict, plot_response_surface

fig, ax = plot_conflict(frame)

# %%
# The response surface
# --------------------
# The delayed feedback's objective over the two factors (the passive rows are 1 by
# definition): where in the population it pays most.
fig, axes = plot_response_surface(delay, ["m_p", "c2"])
