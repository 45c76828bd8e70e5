"""The passive half car on the paper's harmonic road exceeds its 0.1 m travel limit, and
that is the vehicle's response, not an error of the check (docs/objective.md, "The paper's
harmonic road on other vehicles")."""

import numpy as np
import pytest

from cli_helpers import run_json
from tdsuspension.frequency import transfer_function
from tdsuspension.models import load_model
from tdsuspension.plant.modes import modes

PASSIVE = ("--channel", "front:g=0,tau=0.01", "--channel", "rear:g=0,tau=0.01")


def test_the_road_is_just_below_the_half_cars_body_mode():
    plant = load_model("half-car")
    first = min(m.omega_rad_s for m in modes(plant).undamped)
    assert first == pytest.approx(6.81, abs=0.01)           # 6.6 rad/s is 3 % below it
    omega = np.linspace(3.0, 12.0, 901)
    h = np.abs(transfer_function(plant, omega, outputs=["front_suspension_deflection"],
                                 gains=np.zeros(2), delays=np.zeros(2))["front_suspension_deflection"])
    assert 6.8 < omega[np.argmax(h)] < 7.2 and h.max() > 2.6     # m of travel per m of road


def test_the_travel_check_is_the_simulated_peak():
    spectral = run_json("evaluate", "--model", "half-car", "--road", "harmonic", *PASSIVE)
    simulated = run_json("simulate", "--model", "half-car", "--road", "harmonic", "--controller", "passive")
    front = spectral["peaks"]["front_suspension_deflection"]
    limit = spectral["limits"]["front_suspension_deflection_travel"]
    assert front == pytest.approx(0.1290, abs=1e-4) and front > limit == 0.1
    # the exact steady-state amplitude and the simulation's peak after 10 s agree
    assert simulated["peak"]["front_suspension_deflection"] == pytest.approx(front, rel=1e-4)
    assert "front_suspension_deflection_travel" in spectral["violated"]
    assert "rear_suspension_deflection_travel" not in spectral["violated"]
