"""Stationary RMS on continuous road spectra: the Lyapunov solution and the quadrature
against closed forms (integral tables) and against each other."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from plant_helpers import axle_quarter_car, with_unit_dynamic_index

from tdsuspension.paper.vehicle import VehicleModel
from tdsuspension.errors import ParameterError, StabilityError
from tdsuspension.frequency import line_statistics, transfer_function
from tdsuspension.models import half_car, paper_channel, quarter_car, seat_quarter_car
from tdsuspension.paper.parameters import VehicleParameters
from tdsuspension.plant import Output
from tdsuspension.road import RandomRoad
from tdsuspension.stationary import RoadSpectrum, stationary_rms


def i4(b, a) -> float:
    """(1/2pi) int |B(iw)/A(iw)|^2 dw for deg A = 4, deg B <= 3 (ascending coefficients):
    the fourth entry of the classical table of such integrals (James, Nichols and Phillips)."""
    b0, b1, b2, b3 = b
    a0, a1, a2, a3, a4 = a
    num = (b3**2 * (-a0**2 * a3 + a0 * a1 * a2) + (b2**2 - 2 * b1 * b3) * a0 * a1 * a4
           + (b1**2 - 2 * b0 * b2) * a0 * a3 * a4 + b0**2 * (-a1 * a4**2 + a2 * a3 * a4))
    return num / (2 * a0 * a4 * (-a0 * a3**2 - a1**2 * a4 + a1 * a2 * a3))


def quarter_car_closed_forms(p: VehicleParameters, level: float) -> dict[str, float]:
    """Variances under white road velocity with one-sided displacement PSD level / f^2."""
    ms, mu, k, c, kt = p.m_s, p.m_u, p.k2, p.c2, p.k3
    m = ms + mu
    a = (k * kt, c * kt, k * m + kt * ms, c * m, ms * mu)        # the quarter car's characteristic
    per_velocity = {                                               # numerators per road velocity
        "body_acceleration": (0.0, k * kt, c * kt, 0.0),
        "suspension_deflection": (0.0, -kt * ms, 0.0, 0.0),
        "tire_dynamic_load": (0.0, -kt * k * m, -kt * c * m, -kt * ms * mu),
    }
    # sigma^2 = int_0^inf |H_v(2 pi f)|^2 4 pi^2 level df = 2 pi^2 level * I
    return {name: 2 * math.pi**2 * level * i4(b, a) for name, b in per_velocity.items()}


@pytest.mark.parametrize("method", ["lyapunov", "quadrature", "panels"])
def test_quarter_car_white_velocity_against_closed_forms(method):
    p = VehicleParameters()
    spectrum = RoadSpectrum.iso8608("C", 20.0)
    expected = quarter_car_closed_forms(p, spectrum.level)
    result = stationary_rms(quarter_car(p), spectrum, method=method, outputs=list(expected))
    assert result.method == method
    for name, variance in expected.items():
        assert result.rms[name] == pytest.approx(math.sqrt(variance), rel=1e-9), name
    # the one-line form of the travel: sigma^2 = pi^2 level (m_s + m_u) / c2
    travel = math.pi**2 * spectrum.level * (p.m_s + p.m_u) / p.c2
    assert result.rms["suspension_deflection"] == pytest.approx(math.sqrt(travel), rel=1e-9)


def test_seat_model_lyapunov_equals_quadrature():
    spectrum = RoadSpectrum(level=7.3e-6)
    plant = seat_quarter_car(channel=paper_channel(gain=-800.0, delay=0.0, sensor="suspension_velocity"))
    lyap = stationary_rms(plant, spectrum, method="lyapunov")
    quad = stationary_rms(plant, spectrum, method="quadrature")
    for name in plant.output_names:
        if math.isinf(lyap.rms[name]):
            assert math.isinf(quad.rms[name]), name
        else:
            assert quad.rms[name] == pytest.approx(lyap.rms[name], rel=1e-8), name


def test_delayed_loop_quadrature_against_a_fine_line_sum():
    # the paper's random-road band; the line sum of 6000 midpoint lines converges to the
    # integral at O(df^2)
    g, tau = 18815.1535, 0.868044
    road = RandomRoad.paper(n_intervals=6000)
    plant = seat_quarter_car(channel=paper_channel(gain=g, delay=tau))
    names = ["passenger_acceleration", "body_acceleration", "suspension_deflection", "tire_dynamic_load"]
    ours = stationary_rms(plant, RoadSpectrum.of_road(road), outputs=names)
    assert ours.method == "quadrature"
    lines = road.sinusoids()
    h = transfer_function(VehicleModel().with_feedback(g=g, tau=tau), lines.omega, outputs=names)
    rms, _ = line_statistics(h, lines.amplitude, lines.phase, lines.omega)
    for name in names:
        assert ours.rms[name] == pytest.approx(float(rms[name]), rel=2e-5), name


def test_half_car_with_wheelbase_delay_front_corner_is_the_front_quarter_car():
    hc = with_unit_dynamic_index(half_car())
    qc = axle_quarter_car(hc, "front")
    spectrum = RoadSpectrum.iso8608("B", 15.0)
    ours = stationary_rms(hc, spectrum, outputs=["front_corner_acceleration"], speed=15.0)
    assert ours.method == "quadrature"
    theirs = stationary_rms(qc, spectrum, outputs=["body_acceleration"], method="lyapunov")
    assert ours.rms["front_corner_acceleration"] == pytest.approx(theirs.rms["body_acceleration"], rel=1e-8)


def test_absolute_displacements_are_unbounded_under_white_velocity():
    qc = quarter_car()
    plant = dataclasses.replace(qc, outputs=qc.outputs + (Output(name="body_z", quantity="displacement", of="body"),))
    for method in ("lyapunov", "quadrature"):
        result = stationary_rms(plant, RoadSpectrum(level=1e-5), method=method)
        assert math.isinf(result.rms["body_z"])
        assert math.isfinite(result.rms["body_acceleration"])
        assert "body_z" in result.to_dict()["unbounded"]
    band = stationary_rms(plant, RoadSpectrum(level=1e-5, f_min=0.5, f_max=30.0))
    assert math.isfinite(band.rms["body_z"])


def test_methods_that_do_not_apply_and_unstable_loops_are_refused():
    delayed = seat_quarter_car(channel=paper_channel(gain=15000.0, delay=0.1))
    with pytest.raises(ParameterError, match="the loop has a delay"):
        stationary_rms(delayed, RoadSpectrum(level=1e-5), method="lyapunov")
    absolute = seat_quarter_car(channel=paper_channel(gain=15000.0, delay=0.0))
    with pytest.raises(ParameterError, match="absolute displacement"):
        stationary_rms(absolute, RoadSpectrum(level=1e-5), method="lyapunov")
    assert stationary_rms(absolute, RoadSpectrum(level=1e-5), outputs=["body_acceleration"]).method == "quadrature"
    with pytest.raises(ParameterError, match="wheelbase"):
        stationary_rms(half_car(), RoadSpectrum(level=1e-5), method="lyapunov")
    unstable = seat_quarter_car(channel=paper_channel(gain=-1.5e5, delay=0.046))
    with pytest.raises(StabilityError):
        stationary_rms(unstable, RoadSpectrum(level=1e-5))
    with pytest.raises(ParameterError, match="f_max"):
        RoadSpectrum(level=1e-5, f_min=3.0, f_max=2.0)


def test_panels_on_the_whole_axis_against_lyapunov():
    """White road velocity from 0 to infinity (the tail mapped onto a finite interval)
    against the exact Lyapunov covariance, unbounded outputs reported alike."""
    spectrum = RoadSpectrum(level=7.3e-6)
    plant = seat_quarter_car(channel=paper_channel(gain=-800.0, delay=0.0, sensor="suspension_velocity"))
    lyap = stationary_rms(plant, spectrum, method="lyapunov")
    panels = stationary_rms(plant, spectrum, gains=[[c.gain for c in plant.channels]],
                            delays=[[c.delay for c in plant.channels]])
    assert panels.converged and panels.change < 1e-9
    for name in plant.output_names:
        if math.isinf(lyap.rms[name]):
            assert math.isinf(panels.rms[name][0]), name
        else:
            assert panels.rms[name][0] == pytest.approx(lyap.rms[name], rel=1e-9), name


def test_one_batch_of_delayed_loops_against_the_adaptive_quadrature_loop_by_loop():
    """One panel rule for a batch of (g, tau) of the paper's model on its random-road band,
    and the half car with wheelbase delays, against quad_vec loop by loop."""
    names = ["passenger_acceleration", "tire_dynamic_load", "suspension_deflection"]
    plant = seat_quarter_car()
    spectrum = RoadSpectrum.of_road(RandomRoad.paper())
    gains = np.array([[0.0], [-33108.8], [18815.1535]])
    delays = np.array([[0.0], [0.992], [0.868044]])
    batch = stationary_rms(plant, spectrum, gains=gains, delays=delays, outputs=names)
    assert batch.rms["passenger_acceleration"].shape == (3,) and batch.converged
    for k in range(3):
        loop = plant.with_channel("suspension", gain=float(gains[k, 0]), delay=float(delays[k, 0]))
        exact = stationary_rms(loop, spectrum, outputs=names, method="quadrature").rms
        for name in names:
            assert batch.rms[name][k] == pytest.approx(exact[name], rel=1e-8), (k, name)
    # the delayed loops differ from the passive one, so the batch did not repeat one loop
    assert abs(batch.rms["passenger_acceleration"][2] / batch.rms["passenger_acceleration"][0] - 1) > 0.05
    hc = with_unit_dynamic_index(half_car())
    band = RoadSpectrum.iso8608("B", 15.0, f_min=0.5, f_max=30.0)
    ours = stationary_rms(hc, band, outputs=["front_corner_acceleration", "body_pitch_acceleration"], speed=15.0,
                          method="panels")
    theirs = stationary_rms(hc, band, outputs=["front_corner_acceleration", "body_pitch_acceleration"], speed=15.0,
                            method="quadrature")
    for name, value in theirs.rms.items():
        assert ours.rms[name] == pytest.approx(value, rel=1e-8), name


def test_a_batch_with_an_unstable_loop_is_refused_naming_it():
    plant = seat_quarter_car()
    spectrum = RoadSpectrum.of_road(RandomRoad.paper())
    with pytest.raises(StabilityError, match="loop 1 .*unstable"):
        stationary_rms(plant, spectrum, gains=[[18815.15], [-1.5e5]], delays=[[0.868], [0.046]])
    with pytest.raises(ParameterError, match=r"gains of shape \(2, 2\)"):
        stationary_rms(plant, spectrum, gains=np.zeros((2, 2)), delays=np.zeros((2, 2)))
    with pytest.raises(ParameterError, match="stable of shape"):
        stationary_rms(plant, spectrum, gains=[[0.0]], delays=[[0.0]], stable=[True, True])


def test_the_panel_batch_says_which_loops_settled():
    plant = seat_quarter_car()
    spectrum = RoadSpectrum.of_road(RandomRoad.paper())
    gains, delays = [[0.0], [18815.1535]], [[0.0], [0.868044]]
    loose = stationary_rms(plant, spectrum, gains=gains, delays=delays)
    assert loose.converged and loose.settled.tolist() == [True, True]
    strict = stationary_rms(plant, spectrum, gains=gains, delays=delays, rtol=1e-17)
    assert not strict.converged and not strict.settled.all() and strict.change >= 1e-17
    with pytest.raises(ParameterError, match="method = 'panels' is not allowed here: it did not settle"):
        stationary_rms(plant.with_channel("suspension", gain=18815.1535, delay=0.868044), spectrum,
                       method="panels", rtol=1e-17)


def test_two_delayed_channels_quadrature_against_a_fine_line_sum_and_the_several_delay_verdict():
    # both axles' actuators active with distinct delays: the verdict is the several-delay
    # analysis (spectral roots checked by the argument principle), the RMS the same
    # quadrature as for one channel, checked against the midpoint line sum of 6000 lines
    from tdsuspension.frequency import transfer_function
    from tdsuspension.stability import analyze_stability

    plant = half_car().with_channel("front", gain=4000.0, delay=0.1).with_channel("rear", gain=-3000.0, delay=0.07)
    assert analyze_stability(plant).stable
    road = RandomRoad.paper(n_intervals=6000)
    names = ["front_corner_acceleration", "rear_corner_acceleration"]
    ours = stationary_rms(plant, RoadSpectrum.of_road(road), outputs=names, speed=15.0)
    lines = road.sinusoids()
    h = transfer_function(plant, lines.omega, outputs=names, speed=15.0)
    rms, _ = line_statistics(h, lines.amplitude, lines.phase, lines.omega)
    for name in names:
        assert ours.rms[name] == pytest.approx(float(rms[name]), rel=2e-5), name
    unstable = plant.with_channel("rear", gain=-2e5, delay=0.3)
    assert not analyze_stability(unstable).stable
    with pytest.raises(StabilityError):
        stationary_rms(unstable, RoadSpectrum.of_road(road), outputs=names, speed=15.0)
    with pytest.raises(StabilityError, match="loop 1 "):
        stationary_rms(plant, RoadSpectrum.of_road(road), gains=[[4000.0, -3000.0], [4000.0, -2e5]],
                       delays=[[0.1, 0.07], [0.1, 0.3]], outputs=names, speed=15.0)


def test_an_output_zero_by_symmetry_does_not_keep_the_panels_from_settling():
    """The full car on the paper's road (one profile for both tracks): the passive body roll
    is roundoff, and the other outputs settle and agree with a fine midpoint line sum."""
    from tdsuspension.frequency import transfer_function
    from tdsuspension.models import full_car

    plant = full_car()
    road = RandomRoad.paper(n_intervals=6000)
    k = len(plant.channels)
    batch = stationary_rms(plant, RoadSpectrum.of_road(road), gains=np.zeros(k), delays=np.zeros(k))
    assert batch.converged and batch.settled.tolist() == [True]
    rms = {name: float(value[0]) for name, value in batch.rms.items()}
    assert rms["body_roll_acceleration"] < 1e-12 * rms["body_acceleration"]
    lines = road.sinusoids()
    names = [n for n in rms if n != "body_roll_acceleration"]
    h = transfer_function(plant, lines.omega, outputs=names, gains=np.zeros(k), delays=np.zeros(k))
    reference, _ = line_statistics(h, lines.amplitude, lines.phase, lines.omega)
    for name in names:
        assert rms[name] == pytest.approx(float(np.squeeze(reference[name])), rel=2e-5), name
