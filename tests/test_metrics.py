import math

import numpy as np
import pytest
from scipy import integrate, signal

from tdsuspension import ParameterError
from tdsuspension.paper.vehicle import VehicleModel
from tdsuspension.frequency import harmonic_steady_state
from tdsuspension.metrics import (DEFAULT_Z_MAX, check_constraints, comfort_reaction,
                                  iso2631, paper_weighting, peak, ride_metrics, ride_report, rms,
                                  weighted_rms_paper, weighted_rms_spectral, wk_filter,
                                  wk_response, wk_sos)
from tdsuspension.road import HarmonicRoad, RandomRoad
from tdsuspension.simulation import simulate

MODEL = VehicleModel()


@pytest.fixture(scope="module")
def harmonic_batch():
    """Passive, a stable delayed loop and an unstable one on the paper's harmonic road."""
    return simulate(MODEL, HarmonicRoad(), duration=30.0, dt=1e-3, gains=[[0.0], [3000.0], [5e5]],
                    delays=[[0.0], [0.5], [0.05]])


def test_rms_and_peak_closed_forms():
    t = np.arange(0, 2.0, 1e-4)
    x = 3.0 * np.sin(2 * np.pi * 5 * t) + 1.0
    assert rms(x) == pytest.approx(math.sqrt(9 / 2 + 1), rel=1e-9)
    assert peak(x) == pytest.approx(4.0, rel=1e-6)
    assert rms(np.stack([x, 2 * x])).tolist() == pytest.approx([rms(x), 2 * rms(x)])


def test_ride_metrics_match_the_steady_state_amplitudes(harmonic_batch):
    """Over whole periods after the transient, RMS = amplitude / sqrt(2), peak = amplitude."""
    period = 2 * math.pi / 6.6
    settle = 30.0 - 13 * period
    m = ride_metrics(harmonic_batch, settle=settle)
    for i, (g, tau) in enumerate([(0.0, 0.0), (3000.0, 0.5)]):
        ss = harmonic_steady_state(MODEL.with_feedback(g=g, tau=tau), 6.6, 0.05)
        for name in m.rms:
            amp = ss.amplitudes[name]
            assert m.rms[name][i] == pytest.approx(amp / math.sqrt(2), rel=2e-4), name
            assert m.peak[name][i] == pytest.approx(amp, rel=2e-4), name
    assert m.stable.tolist() == [True, True, False]
    assert all(np.isinf(v[2]) for v in m.rms.values())
    assert m.samples == np.count_nonzero(harmonic_batch.time >= settle - 1e-12)
    with pytest.raises(ParameterError, match="settle = 40.0"):
        ride_metrics(harmonic_batch, settle=40.0)


def test_paper_weighting_eq23():
    f = np.array([0.4, 0.5, 1.0, 2.0, 3.0, 4.0, 8.0, 12.5, 25.0, 80.0, 81.0])
    np.testing.assert_allclose(paper_weighting(f), [0, 0, 0.5, 0.5, 0.75, 1, 1, 1, 0.5, 12.5 / 80, 0])


#: ISO 2631-1:1997 Table 3 (principal weightings), W_k x 1000 at the nominal one-third-
#: octave centre frequencies of bands -10 .. 26 (0.1 - 400 Hz), transcribed. The table
#: prints three significant figures.
ISO_2631_TABLE_3_WK = {
    0.1: 31.2, 0.125: 48.6, 0.16: 79.0, 0.2: 121, 0.25: 182, 0.315: 263, 0.4: 352, 0.5: 418,
    0.63: 459, 0.8: 477, 1.0: 482, 1.25: 484, 1.6: 494, 2.0: 531, 2.5: 631, 3.15: 804,
    4.0: 967, 5.0: 1039, 6.3: 1054, 8.0: 1036, 10.0: 988, 12.5: 902, 16.0: 768, 20.0: 636,
    25.0: 513, 31.5: 405, 40.0: 314, 50.0: 246, 63.0: 186, 80.0: 132, 100.0: 88.7,
    125.0: 54.0, 160.0: 28.5, 200.0: 15.2, 250.0: 7.90, 315.0: 3.98, 400.0: 1.95,
}


def test_wk_matches_the_iso_2631_table():
    """|W_k| at every row of ISO 2631-1 Table 3, 0.1 - 400 Hz, so the band limits (f1, Q1,
    f2, Q2) are checked as well as the transition and the step.

    Tolerance: one unit in the table's last (third significant) digit. Rounding alone
    allows half a unit; the realisable filter of Annex A (Table A.1 parameters) differs
    from the printed values by up to 0.7 of a unit (16 Hz: 768.7 against 768), which
    the standard's own rounding of the table does not explain.
    """
    f = np.array(list(ISO_2631_TABLE_3_WK))
    printed = np.array(list(ISO_2631_TABLE_3_WK.values()))
    unit = np.where(printed >= 1000, 1.0, 10.0 ** (np.floor(np.log10(printed)) - 2))
    computed = 1000 * np.abs(wk_response(f))
    assert np.all(np.abs(computed - printed) <= unit), np.round((computed - printed) / unit, 2)
    # the digital filter at 1 ms (bilinear, warped) stays within the table up to 12.5 Hz
    fs = 1e3
    low = f <= 12.5
    _, h = signal.sosfreqz(wk_sos(1 / fs), worN=f[low], fs=fs)
    np.testing.assert_allclose(1000 * np.abs(h), printed[low], rtol=2e-3)


def test_digital_wk_is_the_bilinear_transform_of_the_analog_filter():
    dt = 1e-3
    fs = 1 / dt
    f = np.array([0.3, 1.0, 5.0, 20.0, 80.0, 200.0])
    _, h = signal.sosfreqz(wk_sos(dt), worN=f, fs=fs)
    warped = fs / math.pi * np.tan(math.pi * f / fs)
    np.testing.assert_allclose(h, wk_response(warped), rtol=1e-8)
    # the documented accuracy against the analog W_k itself (wk_sos, wk_filter): the
    # largest magnitude error up to 12.5, 20, 50 and 80 Hz at 1 kHz, and up to 80 Hz at 4 kHz
    for rate, top, bound in [(1e3, 12.5, 3e-4), (1e3, 20.0, 1.3e-3), (1e3, 50.0, 1e-2),
                             (1e3, 80.0, 3.5e-2), (4e3, 80.0, 2.2e-3)]:
        band = np.linspace(0.1, top, 400)
        _, h = signal.sosfreqz(wk_sos(1 / rate), worN=band, fs=rate)
        assert np.max(np.abs(np.abs(h) / np.abs(wk_response(band)) - 1)) < bound, (rate, top)
    with pytest.raises(ParameterError, match="dt = 0.01"):
        wk_sos(0.01)


def test_weighted_rms_of_a_sinusoid():
    dt, f0, a = 1e-3, 5.0, 2.0
    t = np.arange(0, 40.0, dt)
    x = a * np.sin(2 * np.pi * f0 * t)
    settled = t >= 20.0
    fs = 1 / dt
    warped = fs / math.pi * math.tan(math.pi * f0 / fs)
    assert rms(wk_filter(x, dt)[settled]) == pytest.approx(abs(wk_response(warped)) * a / math.sqrt(2), rel=1e-5)
    # f0 is a DFT bin of the window; the Hann taper spreads the line over the bins +-1/T
    # (0.05 Hz), where the piecewise Eq. (23) is constant and the smooth |W_k| varies by ~1e-5
    assert weighted_rms_paper(x[settled], dt) == pytest.approx(a / math.sqrt(2), rel=1e-10)
    assert weighted_rms_spectral(x[settled], dt) == pytest.approx(abs(wk_response(f0)) * a / math.sqrt(2), rel=1e-4)
    y = 0.5 * np.sin(2 * np.pi * 3.0 * t[settled])
    assert weighted_rms_paper(y, dt) == pytest.approx(0.75 * 0.5 / math.sqrt(2), rel=1e-4)  # f/4 ramp


def test_paper_weighting_of_a_non_integer_number_of_periods():
    """The paper's harmonic road, 10 s window = 10.5 periods of 6.6 rad/s: without the
    taper the line leaks into bins of other Eq. (23) weights (1.7997 instead of 1.7705)."""
    dt = 1e-3
    t = np.arange(10.0, 20.0, dt)
    x = 5.0 * np.sin(6.6 * t + 0.3)
    assert 6.6 * 10.0 / (2 * math.pi) % 1 > 0.4                       # not whole periods
    assert weighted_rms_paper(x, dt) == pytest.approx(0.5 * 5.0 / math.sqrt(2), rel=2e-4)


@pytest.mark.parametrize("dt, f0", [(0.004, 5.0), (0.01, 5.0), (0.02, 2.0), (0.01, 12.0)])
def test_wk_filter_works_at_coarse_steps(dt, f0):
    """A cubic-hold simulation at 10 ms is valid; its a_w must not be refused. The record
    is resampled to 1 ms for the filter: a sine comes out with the analog |W_k(f0)|."""
    a = 1.5
    t = np.arange(0, 40.0, dt)
    x = a * np.sin(2 * np.pi * f0 * t + 0.3)
    settled = (t >= 20.0) & (t <= 39.0)        # away from the resampler's end padding
    expected = abs(wk_response(f0)) * a / math.sqrt(2)
    assert rms(wk_filter(x, dt)[settled]) == pytest.approx(expected, rel=5e-4)
    # the batch axis is kept
    both = wk_filter(np.stack([x, 2 * x]), dt)
    assert both.shape == (2, t.size) and rms(both[1, settled]) == pytest.approx(2 * expected, rel=5e-4)


def test_time_domain_and_spectral_wk_agree_on_a_broadband_signal(rng):
    dt = 1e-3
    x = rng.standard_normal(2**17)
    x = signal.sosfilt(signal.butter(4, 30, fs=1 / dt, output="sos"), x)
    filtered = wk_filter(x, dt)[5000:]
    assert rms(filtered) == pytest.approx(weighted_rms_spectral(x[5000:], dt), rel=0.01)


def test_iso2631_on_the_harmonic_case(harmonic_batch):
    """a_w, VDV and crest factor of the steady passenger acceleration, by hand."""
    period = 2 * math.pi / 6.6
    settle = 30.0 - 13 * period
    c = iso2631(harmonic_batch, settle=settle)
    f = 6.6 / (2 * math.pi)
    for i, (g, tau) in enumerate([(0.0, 0.0), (3000.0, 0.5)]):
        amp = harmonic_steady_state(MODEL.with_feedback(g=g, tau=tau), 6.6, 0.05).amplitudes["passenger_acceleration"]
        weighted = abs(wk_response(f)) * amp
        assert c.a_w[i] == pytest.approx(weighted / math.sqrt(2), rel=1e-3)
        assert c.crest_factor[i] == pytest.approx(math.sqrt(2), rel=1e-3)
        assert c.vdv[i] == pytest.approx(weighted * (3 / 8 * 13 * period) ** 0.25, rel=2e-3)
        assert c.a_w_paper[i] == pytest.approx(0.5 * amp / math.sqrt(2), rel=1e-3)   # 1.05 Hz: w = 0.5
    assert np.isinf(c.a_w[2]) and c.comfort[2] == ["extremely uncomfortable"]
    assert c.basic_method_valid.tolist() == [True, True, False]
    # passive a_w = 0.483 x 5.05 / sqrt 2 = 1.72 m/s^2: Annex C's "very uncomfortable" band
    # only (1.25 - 2.5); the delayed loop's a_w gets its bands from the transcription
    assert 1.6 < c.a_w[0] < 2.0 and c.comfort[0] == ["very uncomfortable"]
    assert c.comfort[1] == [label for label, lo, hi in ISO_2631_ANNEX_C if lo <= c.a_w[1] < hi]


@pytest.mark.parametrize("save_every", [1, 4])
def test_iso2631_on_a_multi_line_road_equals_the_line_sum(save_every):
    """Time-domain a_w (simulation + digital W_k) against the exact stationary value
    ``sqrt(sum_i a_i^2 |H(w_i)|^2 |W(f_i)|^2 / 2)`` of a 35-line random road, for W_k and
    for the paper's Eq. (23), with the transfer function and the analog weightings.

    The lines lie at 1.1, 1.3, .. 7.9 Hz, harmonics of 0.1 Hz: over the 20 s window the
    cross terms vanish, so the window's mean square is the line sum (up to the one extra
    end sample, 5e-5). With ``save_every = 4`` the record has a 4 ms step (W_k resampled).
    """
    from tdsuspension.frequency import transfer_function

    road = RandomRoad(level=7.3e-6, f_min=1.0, f_max=8.0, n_intervals=35, seed=3)
    res = simulate(MODEL, road, duration=40.0, dt=1e-3, save_every=save_every)
    c = iso2631(res, settle=20.0)
    lines = road.sinusoids()
    f = lines.frequency_hz
    assert np.allclose(f * 10, np.round(f * 10))
    h = np.abs(transfer_function(MODEL, lines.omega, outputs=["passenger_acceleration"])["passenger_acceleration"])
    response = lines.amplitude * h
    a_w = math.sqrt(np.sum((response * np.abs(wk_response(f))) ** 2) / 2)
    a_w_paper = math.sqrt(np.sum((response * paper_weighting(f)) ** 2) / 2)
    assert c.a_w[0] == pytest.approx(a_w, rel=1e-3)
    assert c.a_w_paper[0] == pytest.approx(a_w_paper, rel=1e-3)
    # the weightings matter here: unweighted, the RMS is 1.6x the W_k value
    assert math.sqrt(np.sum(response**2) / 2) > 1.5 * a_w
    # VDV: the 4th-power integral of the weighted record, by the trapezoid rule on it
    dt = 1e-3 * save_every
    weighted = wk_filter(res.outputs["passenger_acceleration"][0], dt)[res.window(settle=20.0)]
    assert c.vdv[0] == pytest.approx(integrate.trapezoid(weighted**4, dx=dt) ** 0.25, rel=1e-4)
    assert c.vdv[0] ** 4 == pytest.approx(np.mean(weighted**4) * 20.0, rel=1e-3)


#: ISO 2631-1:1997 Annex C (C.2.3), transcribed: "less than 0.315 m/s^2: not uncomfortable;
#: 0.315 m/s^2 to 0.63 m/s^2: a little uncomfortable; 0.5 m/s^2 to 1 m/s^2: fairly
#: uncomfortable; 0.8 m/s^2 to 1.6 m/s^2: uncomfortable; 1.25 m/s^2 to 2.5 m/s^2: very
#: uncomfortable; greater than 2 m/s^2: extremely uncomfortable".
ISO_2631_ANNEX_C = [("not uncomfortable", 0.0, 0.315), ("a little uncomfortable", 0.315, 0.63),
                    ("fairly uncomfortable", 0.5, 1.0), ("uncomfortable", 0.8, 1.6),
                    ("very uncomfortable", 1.25, 2.5), ("extremely uncomfortable", 2.0, math.inf)]


def test_comfort_bands_are_the_standards():
    """Just below and above every value the standard names, the reactions are those of
    the transcribed Annex C (its ranges overlap: all that apply are reported)."""
    edges = sorted({v for _, lo, hi in ISO_2631_ANNEX_C for v in (lo, hi) if 0 < v < math.inf})
    for a in [0.01] + [e * f for e in edges for f in (1 - 1e-9, 1 + 1e-9)] + [40.0]:
        expected = [label for label, lo, hi in ISO_2631_ANNEX_C if lo <= a < hi]
        assert comfort_reaction(a) == expected, a
    assert comfort_reaction(0.9) == ["fairly uncomfortable", "uncomfortable"]
    assert comfort_reaction(math.inf) == ["extremely uncomfortable"]


def test_constraints(harmonic_batch):
    """Passive: |x_s - x_u| reaches 0.0875 m, tyre load 1671 N < (m_p+m_s+m_u) 9.81."""
    check = check_constraints(harmonic_batch, settle=10.0)
    assert check.static_load == pytest.approx(455.5 * 9.81)
    assert check.max_suspension_deflection[0] == pytest.approx(0.08752, rel=1e-3)
    assert check.max_tire_dynamic_load[0] == pytest.approx(1671, rel=1e-3)
    assert check.satisfied.tolist() == [True, True, False]
    tight = check_constraints(harmonic_batch, settle=10.0, z_max=0.08)
    amp = harmonic_steady_state(MODEL.with_feedback(g=3000.0, tau=0.5), 6.6, 0.05).amplitudes
    assert tight.suspension_travel_ok.tolist() == [False, bool(amp["suspension_deflection"] <= 0.08), False]
    assert tight.tire_load_ok.tolist() == [True, True, False]
    # the default working space accepts the paper's passive harmonic travel (as documented)
    assert check.z_max == DEFAULT_Z_MAX and check.max_suspension_deflection[0] < check.z_max


def test_tyre_load_constraint_can_fail():
    """A 10 cm road at the wheel-hop frequency lifts the tyre: |k3 (x_u - x_r)| > static load."""
    road = HarmonicRoad(amplitude=0.1, omega=70.0)
    res = simulate(MODEL, road, duration=4.0, dt=2e-4)
    check = check_constraints(res, settle=2.0)
    assert check.max_tire_dynamic_load[0] > check.static_load
    assert not check.tire_load_ok[0]


def test_ride_report_to_dict_keys():
    res = simulate(MODEL, RandomRoad.paper(seed=1, n_intervals=30), duration=4.0)
    d = ride_report(res, settle=1.0).to_dict()
    assert set(d) >= {"stable", "rms", "peak", "iso2631", "constraints"}
    keys = {"passenger_acceleration", "body_acceleration", "suspension_deflection", "tire_dynamic_load"}
    assert set(d["rms"]) == keys and set(d["peak"]) == keys
    assert d["stable"] is True and isinstance(d["rms"]["body_acceleration"], float)


def test_paper_objective_and_constraints_by_hand():
    """Eq. (15) and the ride constraints of Eq. (19), the one definition both the optimiser
    and the controller tuning use."""
    from tdsuspension.metrics import OBJECTIVE_WEIGHTS, objective_constraints, paper_objective

    passive = {"passenger_acceleration": 2.0, "body_acceleration": 4.0, "suspension_deflection": 0.01,
               "tire_dynamic_load": 100.0}
    rms = {"passenger_acceleration": 1.0, "body_acceleration": 5.0, "suspension_deflection": 0.02,
           "tire_dynamic_load": 50.0}
    value, ratios = paper_objective(rms, passive)
    assert ratios == {"passenger_acceleration": 0.5, "body_acceleration": 1.25,
                      "suspension_deflection": 2.0, "tire_dynamic_load": 0.5}
    assert value == pytest.approx(0.3 * 0.5 + 0.3 * 1.25 + 0.2 * 2.0 + 0.2 * 0.5) and OBJECTIVE_WEIGHTS == (0.3, 0.3, 0.2, 0.2)
    batch = {k: np.array([v, np.inf]) for k, v in rms.items()}
    values, _ = paper_objective(batch, passive, weights=(1, 0, 0, 0))
    assert values.tolist() == [0.5, np.inf]
    c = objective_constraints(rms, passive, max_suspension_deflection=0.05, max_tire_dynamic_load=200.0,
                              z_max=0.04, static_load=4468.5)
    assert c == {"passenger_acceleration_below_passive": True, "body_acceleration_below_passive": False,
                 "suspension_travel": False, "tire_load": True}
    with pytest.raises(ParameterError, match="weights"):
        paper_objective(rms, passive, weights=(0, 0, 0, 0))


def test_weighted_rms_of_road_lines_equals_the_time_domain_wk_filter():
    # the phasor sum with |W_k| against the bilinear W_k filter applied to the sampled
    # steady state (independent: time domain, digital filter, sample RMS)
    from tdsuspension.frequency import line_steady_state, transfer_function
    from tdsuspension.metrics import weighted_rms_lines, wk_filter
    from tdsuspension.models import load_model

    plant = load_model("half-car-seat")
    amplitude, phase, omega = np.array([0.01, 0.003, 0.002]), np.array([0.2, 1.0, -0.5]), np.array([6.6, 25.0, 60.0])
    h = transfer_function(plant, omega, outputs=["passenger_acceleration"])["passenger_acceleration"]
    exact = weighted_rms_lines(h, amplitude, phase, omega)
    dt = 5e-4
    t = np.arange(0.0, 80.0, dt)
    y = line_steady_state({"a": h}, amplitude, phase, omega, t)["a"]
    weighted = wk_filter(y, dt)[t > 20.0]
    assert float(np.sqrt(np.mean(weighted**2))) == pytest.approx(float(exact), rel=2e-3)


def test_comfort_is_judged_at_the_passenger_or_else_the_most_weighted_acceleration():
    from tdsuspension.metrics import comfort_output
    from tdsuspension.models import load_model

    assert comfort_output(load_model("seat-quarter-car")) == "passenger_acceleration"
    assert comfort_output(load_model("full-car-seat")) == "passenger_acceleration"
    assert comfort_output(load_model("quarter-car")) == "body_acceleration"


def test_iso2631_on_a_plant_run_of_a_sine_is_the_iso_table_value():
    """A plant run's record (no ``window``, ``stable`` None, its own time axis): a pure sine of
    amplitude A at a Table 3 frequency has the weighted RMS ``A |W_k(f)| / sqrt 2`` with the
    table's printed W_k (one unit in its last digit, plus the 1 ms filter's warping), and
    VDV = A |W_k| (3 T / 8)^(1/4) over T seconds."""
    from types import SimpleNamespace

    from tdsuspension.metrics import iso2631

    dt, amplitude = 1e-3, 2.0
    t = np.arange(0.0, 30.0 + dt / 2, dt)
    for f in (1.0, 2.0, 4.0, 8.0):
        a = amplitude * np.sin(2 * np.pi * f * t)
        run = SimpleNamespace(time=t, dt=dt, outputs={"passenger_acceleration": a[None, :]}, stable=None,
                              bounded=np.array([True]))
        c = iso2631(run, signal="passenger_acceleration", settle=10.0)
        table = ISO_2631_TABLE_3_WK[f] / 1000     # three significant digits: one unit is 1e-3
        assert c.a_w[0] == pytest.approx(amplitude * table / math.sqrt(2), abs=amplitude * (1e-3 + 3e-3 * table))
        assert c.vdv[0] == pytest.approx(amplitude * table * (3 * 20.0 / 8) ** 0.25, rel=4e-3)
        assert c.crest_factor[0] == pytest.approx(math.sqrt(2), rel=2e-3)
    diverged = SimpleNamespace(time=t, dt=dt, outputs={"passenger_acceleration": a[None, :]}, stable=None,
                               bounded=np.array([False]))
    assert np.isinf(iso2631(diverged, settle=10.0).a_w[0])


def test_iso2631_of_a_plant_simulation_is_the_frequency_domain_steady_state():
    """The half car with a seat on the paper's harmonic road, LQR: the W_k-weighted RMS of the
    simulated seat acceleration after the transient against |H(omega)| A |W_k| / sqrt 2 of
    the closed loop's transfer function (no simulation)."""
    from tdsuspension.metrics import comfort_output, iso2631, weighted_rms_lines
    from tdsuspension.models import load_model
    from tdsuspension.road import HarmonicRoad
    from tdsuspension.simulation import simulate
    from tdsuspension.tuning import tuned_controller

    plant = load_model("half-car-seat")
    road = HarmonicRoad()
    ctrl = tuned_controller("lqr", scenario="paper-harmonic", plant=plant, road=road)
    signal_name = comfort_output(plant)
    assert signal_name == "passenger_acceleration"
    loop = ctrl.closed_loop_plant(plant)
    result = simulate(loop, road, duration=30.0, dt=1e-3, force_law=ctrl.plant_force_law(plant),
                      keep_states=False, check_stability=False)
    period = 2 * math.pi / road.omega
    c = iso2631(result, signal=signal_name, settle=30.0 - 20 * period)
    lines = road.sinusoids()
    h = ctrl.plant_transfer_function(plant, lines.omega, outputs=[signal_name], speed=getattr(road, "speed", None))
    exact = float(weighted_rms_lines(h[signal_name], lines.amplitude, lines.phase, lines.omega))
    assert c.a_w[0] == pytest.approx(exact, rel=2e-3)


def test_comfort_point_is_the_seat_or_a_vertical_acceleration_never_a_rotation():
    from tdsuspension.metrics import comfort_output, seat_output
    from tdsuspension.models import load_model

    assert seat_output(load_model("half-car-seat")) == "passenger_acceleration"
    assert seat_output(load_model("half-car")) is None
    for name in ("half-car", "full-car"):
        plant = load_model(name)
        chosen = next(o for o in plant.outputs if o.name == comfort_output(plant))
        assert chosen.quantity == "acceleration" and chosen.of == "body"     # heave, not pitch or roll


def test_rms_of_a_batch_is_each_series_alone_bit_for_bit():
    from tdsuspension.metrics import rms

    rng = np.random.default_rng(1)
    x = rng.standard_normal((3, 20001))[:, 5000:]
    batch = rms(x)
    assert [float(v) for v in batch] == [float(rms(row)) for row in x]
    assert [float(v) for v in batch] == [float(rms(x[i:i + 1])[0]) for i in range(3)]
    assert np.allclose(batch, np.sqrt(np.mean(x * x, axis=-1)), rtol=1e-14, atol=0.0)
    stacked = rms(np.stack([x, 2.0 * x]), axis=-1)
    assert stacked.shape == (2, 3) and np.array_equal(stacked[0], batch)
    assert np.array_equal(rms(x.T, axis=0), batch)
