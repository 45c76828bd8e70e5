"""Spectral moments and the peaks of a stationary Gaussian response: lambda_0 and lambda_2
against the integral table and Lyapunov, the panel rule against a fine line sum on a delayed
loop, and Rice's crossing rate, the Poisson exceedance probability and Davenport's peak
against Monte Carlo simulations of a random road of many lines."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_stationary import i4

from tdsuspension.errors import ParameterError
from tdsuspension.frequency import transfer_function
from tdsuspension.models import paper_channel, quarter_car, seat_quarter_car
from tdsuspension.paper.parameters import VehicleParameters
from tdsuspension.road import RandomRoad, iso8608_level
from tdsuspension.stationary import (RoadSpectrum, exceedance_level, exceedance_probability, expected_peak,
                                     line_spectral_moments, spectral_moments, spectral_moments_batch,
                                     upcrossing_rate)


def quarter_car_moments(p: VehicleParameters, level: float) -> dict[str, tuple[float, float]]:
    """(lambda_0, lambda_2) under white road velocity from the integral table: the rate's
    transfer function per road velocity is s B(s) / A(s), of degree <= 3 for these outputs."""
    ms, mu, k, c, kt = p.m_s, p.m_u, p.k2, p.c2, p.k3
    a = (k * kt, c * kt, k * (ms + mu) + kt * ms, c * (ms + mu), ms * mu)
    per_velocity = {"body_acceleration": (0.0, k * kt, c * kt, 0.0),
                    "suspension_deflection": (0.0, -kt * ms, 0.0, 0.0)}
    scale = 2 * math.pi**2 * level
    return {name: (scale * i4(b, a), scale * i4((0.0, *b[:3]), a)) for name, b in per_velocity.items()}


@pytest.mark.parametrize("method", ["lyapunov", "panels"])
def test_quarter_car_moments_against_the_integral_table(method):
    p = VehicleParameters()
    spectrum = RoadSpectrum.iso8608("C", 20.0)
    moments = spectral_moments(quarter_car(p), spectrum, method=method)
    assert moments.method == method
    for name, (lambda_0, lambda_2) in quarter_car_moments(p, spectrum.level).items():
        assert moments.lambda_0[name][0] == pytest.approx(lambda_0, rel=1e-9), name
        assert moments.lambda_2[name][0] == pytest.approx(lambda_2, rel=1e-9), name
    # the tyre spring passes the white road velocity into the tyre load's rate: unbounded
    assert math.isfinite(moments.lambda_0["tire_dynamic_load"][0])
    assert math.isinf(moments.lambda_2["tire_dynamic_load"][0])
    assert moments.upcrossing_rate("tire_dynamic_load", 1000.0)[0] == math.inf
    assert moments.exceedance_probability("tire_dynamic_load", 1e9, 1.0)[0] == 1.0


def test_an_absolute_displacement_is_unbounded_but_its_rate_is_the_velocity():
    import dataclasses

    from tdsuspension.plant import Output

    qc = quarter_car()
    plant = dataclasses.replace(qc, outputs=qc.outputs + (
        Output(name="body_z", quantity="displacement", of="body"),
        Output(name="body_v", quantity="velocity", of="body")))
    spectrum = RoadSpectrum.iso8608("B", 15.0)
    for method in ("lyapunov", "panels"):
        moments = spectral_moments(plant, spectrum, method=method, outputs=["body_z", "body_v"])
        assert math.isinf(moments.lambda_0["body_z"][0])
        assert moments.lambda_2["body_z"][0] == pytest.approx(moments.lambda_0["body_v"][0], rel=1e-9), method
        assert moments.exceedance_probability("body_z", 1.0, 1.0)[0] == 1.0


def test_panels_against_lyapunov_with_a_delay_free_channel_and_a_fine_line_sum_with_a_delay():
    spectrum = RoadSpectrum(level=7.3e-6)
    plant = seat_quarter_car(channel=paper_channel(gain=-800.0, delay=0.0, sensor="suspension_velocity"))
    lyap = spectral_moments(plant, spectrum, method="lyapunov")
    panels = spectral_moments_batch(plant, spectrum)
    assert panels.converged
    for name in plant.output_names:
        for which in ("lambda_0", "lambda_2"):
            exact, ours = getattr(lyap, which)[name][0], getattr(panels, which)[name][0]
            assert (math.isinf(exact) and math.isinf(ours)) or ours == pytest.approx(exact, rel=1e-9), (name, which)
    # a delayed loop on the paper's band against 6000 midpoint lines (error O(df^2))
    road = RandomRoad.paper(n_intervals=6000)
    names = ["passenger_acceleration", "suspension_deflection", "tire_dynamic_load"]
    gains, delays = np.array([[18815.1535], [0.0]]), np.array([[0.868044], [0.0]])
    batch = spectral_moments_batch(seat_quarter_car(), RoadSpectrum.of_road(road), gains=gains, delays=delays,
                                   outputs=names)
    lines = road.sinusoids()
    h = transfer_function(seat_quarter_car(), lines.omega, outputs=names, gains=gains, delays=delays)
    lambda_0, lambda_2 = line_spectral_moments(h, lines.amplitude, lines.omega)
    for name in names:
        np.testing.assert_allclose(batch.lambda_0[name], lambda_0[name], rtol=4e-5, err_msg=name)
        np.testing.assert_allclose(batch.lambda_2[name], lambda_2[name], rtol=4e-5, err_msg=name)
    # the delayed loop is not the passive one
    assert abs(batch.lambda_2["passenger_acceleration"][0] / batch.lambda_2["passenger_acceleration"][1] - 1) > 0.05


def test_the_exceedance_level_inverts_the_probability_and_the_limits():
    lambda_0, lambda_2 = np.array([1e-4, 4e-4]), np.array([0.05, 0.3])
    level = exceedance_level(lambda_0, lambda_2, 1e-3, 18.0)
    np.testing.assert_allclose(exceedance_probability(lambda_0, lambda_2, level, 18.0), 1e-3, rtol=1e-10)
    assert np.all(exceedance_probability(lambda_0, lambda_2, 1.01 * level, 18.0) < 1e-3)
    # rarer zero crossings than the probability asks for: every level holds
    assert exceedance_level(1e-4, 1e-12, 0.5, 1.0) == 0.0
    assert upcrossing_rate(0.0, 0.0, 0.1) == 0.0 and exceedance_probability(0.0, 0.0, 0.1, 10.0) == 0.0
    assert exceedance_probability(math.inf, 1.0, 0.1, 10.0) == 1.0
    assert exceedance_level(math.inf, 1.0, 1e-3, 10.0) == math.inf
    assert math.isnan(expected_peak(1e-4, 1e-6, 1.0))      # fewer than e zero crossings: no asymptotic form
    with pytest.raises(ParameterError, match="probability = 1.5 is not allowed"):
        exceedance_level(1e-4, 0.05, 1.5, 18.0)
    with pytest.raises(ParameterError, match="duration"):
        exceedance_probability(1e-4, 0.05, 0.01, -1.0)
    with pytest.raises(ParameterError, match="lambda_0 and lambda_2 are not allowed"):
        upcrossing_rate(-1.0, 0.05, 0.01)


# ---------------------------------------------------------------------------------------
# Monte Carlo: simulated runs of a random road of many lines with random phases
# ---------------------------------------------------------------------------------------
RUNS, LINES, SETTLE, DT = 30, 1000, 5.0, 2e-3
BAND = {"level": iso8608_level("C", 20.0), "f_min": 0.5, "f_max": 15.0}
OUTPUT = "suspension_deflection"


@pytest.fixture(scope="module")
def runs():
    """One period of the steady state per seed (a sum of lines repeats after 1 / df)."""
    from tdsuspension.simulation import simulate

    plant = quarter_car()
    out = []
    for seed in range(RUNS):
        road = RandomRoad(n_intervals=LINES, seed=seed, **BAND)
        period = LINES / (road.f_max - road.f_min)
        result = simulate(plant, road, duration=SETTLE + period, dt=DT, outputs=[OUTPUT], keep_states=False)
        out.append(result.outputs[OUTPUT][0][result.time >= SETTLE])
    moments = spectral_moments_batch(plant, RoadSpectrum(**BAND), outputs=[OUTPUT])
    return out, float(moments.lambda_0[OUTPUT][0]), float(moments.lambda_2[OUTPUT][0])


def test_rice_crossing_rates_against_counted_crossings(runs):
    """Crossings of +-b counted in each run against 2 nu(b) T, within four standard errors
    of the mean count estimated from the independent runs themselves."""
    ys, lambda_0, lambda_2 = runs
    sigma = math.sqrt(lambda_0)
    period = LINES / (BAND["f_max"] - BAND["f_min"])
    for k in (0.0, 1.0, 2.0, 2.5):
        b = k * sigma
        counts = np.array([np.sum((y[:-1] <= b) & (y[1:] > b)) + np.sum((y[:-1] >= -b) & (y[1:] < -b)) for y in ys])
        expected = 2 * upcrossing_rate(lambda_0, lambda_2, b) * period
        error = counts.std(ddof=1) / math.sqrt(RUNS)
        assert abs(counts.mean() - expected) < 4 * error, (k, counts.mean(), expected, error)
        assert error < 0.05 * expected        # the check has teeth: a 5 % error in nu would show
    assert upcrossing_rate(lambda_0, lambda_2, 0.0) == pytest.approx(math.sqrt(lambda_2 / lambda_0) / (2 * math.pi))


def test_poisson_exceedance_and_davenport_peak_against_windows_of_the_runs(runs):
    """The share of windows of length T where max |x| > b against 1 - exp(-2 nu(b) T): within
    four binomial standard errors on the conservative side; crossings in clumps (a
    narrowband response) make the simulated share lower, by at most 15 % here. Davenport's
    expected peak within 8 % (an asymptotic form; 2 nu(0) T = 34 crossings in 5 s)."""
    ys, lambda_0, lambda_2 = runs
    sigma = math.sqrt(lambda_0)
    for window in (1.0, 2.0, 5.0):
        n = int(round(window / DT))
        peaks = np.concatenate([np.abs(y[: y.size // n * n]).reshape(-1, n).max(axis=1) for y in ys])
        for k in (2.5, 3.0, 3.5):
            p = float(exceedance_probability(lambda_0, lambda_2, k * sigma, window))
            share = float(np.mean(peaks > k * sigma))
            error = math.sqrt(p * (1 - p) / peaks.size)
            assert share <= p + 4 * error, (window, k, share, p)
            assert share >= 0.85 * p - 4 * error, (window, k, share, p)
        if window == 5.0:
            assert float(np.mean(peaks)) == pytest.approx(float(expected_peak(lambda_0, lambda_2, window)), rel=0.08)
