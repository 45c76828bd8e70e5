"""The stationary analyses take any plant (or an adapter carrying one, the paper's
VehicleModel) and a road given as its spectrum or as the random road that samples it."""

from __future__ import annotations

import numpy as np
import pytest

from tdsuspension.paper.vehicle import VehicleModel
from tdsuspension.errors import ParameterError
from tdsuspension.frequency import line_statistics, transfer_function
from tdsuspension.models import load_model
from tdsuspension.road import RandomRoad
from tdsuspension.stationary import RoadSpectrum, as_spectrum, spectral_moments, stationary_rms


def test_the_papers_model_and_its_road_go_through_the_plant_path():
    model = VehicleModel().with_feedback(g=18815.1535, tau=0.868044)
    road = RandomRoad.paper()
    names = ["passenger_acceleration", "tire_dynamic_load"]
    via_model = stationary_rms(model, road, outputs=names)
    via_plant = stationary_rms(model.plant, RoadSpectrum.of_road(road), outputs=names)
    assert via_model.rms == via_plant.rms and via_model.method == via_plant.method == "quadrature"
    moments = spectral_moments(model, road, outputs=names)
    plant_moments = spectral_moments(model.plant, RoadSpectrum.of_road(road), outputs=names)
    for name in names:
        np.testing.assert_array_equal(moments.lambda_0[name], plant_moments.lambda_0[name])


def test_a_half_car_with_delayed_channels_against_the_line_sum_of_its_road():
    """The continuous integral against the RMS of 6000 midpoint lines of the same road
    through the exact transfer functions (O(df^2) apart), wheelbase delay included."""
    plant = load_model("half-car").with_channel("front", gain=3000.0, delay=0.02).with_channel(
        "rear", gain=-2000.0, delay=0.05)
    road = RandomRoad.paper(n_intervals=6000)
    names = ["body_acceleration", "body_pitch_acceleration", "rear_tire_dynamic_load"]
    ours = stationary_rms(plant, road, outputs=names, speed=15.0)
    assert ours.method == "quadrature"
    lines = road.sinusoids()
    h = transfer_function(plant, lines.omega, outputs=names, speed=15.0)
    rms, _ = line_statistics(h, lines.amplitude, lines.phase, lines.omega)
    for name in names:
        assert ours.rms[name] == pytest.approx(float(rms[name]), rel=2e-5), name


def test_a_road_that_is_neither_is_refused_by_name():
    with pytest.raises(ParameterError, match="road = 'C' is not allowed: must be a RoadSpectrum or a RandomRoad"):
        stationary_rms(load_model("half-car"), "C")
    with pytest.raises(ParameterError, match="plant = None is not allowed"):
        stationary_rms(None, RoadSpectrum(level=1e-6))
    assert as_spectrum(RoadSpectrum(level=1e-6)) == RoadSpectrum(level=1e-6)


def test_one_entry_point_for_a_loop_and_a_batch():
    """stationary_rms with gains and delays is the batch; the old batch name warns, gives the
    same numbers and says where to go; a batch refuses a method other than the panels."""
    import tdsuspension.stationary as stationary

    plant = load_model("half-car")
    spectrum = RandomRoad.paper()
    gains, delays = np.array([[0.0, 0.0], [3000.0, -2000.0]]), np.array([[0.0, 0.0], [0.02, 0.05]])
    batch = stationary_rms(plant, spectrum, gains=gains, delays=delays, outputs=["body_acceleration"], speed=15.0)
    with pytest.warns(DeprecationWarning, match=r"stationary_rms_batch .*stationary_rms\(plant, road, gains"):
        old = stationary.stationary_rms_batch(plant, spectrum, gains=gains, delays=delays,
                                              outputs=["body_acceleration"], speed=15.0)
    np.testing.assert_array_equal(old.rms["body_acceleration"], batch.rms["body_acceleration"])
    # the first loop of the batch is the passive plant: the one-loop quadrature agrees
    alone = stationary_rms(plant, spectrum, outputs=["body_acceleration"], speed=15.0, method="quadrature")
    assert batch.rms["body_acceleration"][0] == pytest.approx(alone.rms["body_acceleration"], rel=1e-8)
    with pytest.raises(ParameterError, match="method = 'lyapunov' is not allowed with gains and delays"):
        stationary_rms(plant, spectrum, gains=gains, delays=delays, method="lyapunov")


def test_a_road_with_a_speed_sets_the_wheelbase_delay_as_in_the_simulator():
    from tdsuspension.models import load_model
    from tdsuspension.road import RandomRoad
    from tdsuspension.stationary import stationary_rms

    plant = load_model("half-car")
    slow = RandomRoad.iso8608("C", speed=5.0)
    own = stationary_rms(plant, slow).rms
    given = stationary_rms(plant, slow, speed=5.0).rms
    default = stationary_rms(plant, slow, speed=20.0).rms
    assert own == given
    assert abs(own["body_acceleration"] / default["body_acceleration"] - 1.0) > 0.05
