import math

import numpy as np
import pytest

from tdsuspension import ParameterError
from tdsuspension.road import (ISO8608_CLASSES, BumpRoad, HarmonicRoad, MultisineRoad,
                               ProfileRoad, RandomRoad, Sinusoids, iso8608_level)
from tdsuspension.scenarios import SCENARIOS, get_scenario


def test_harmonic_is_the_papers_input_and_its_own_spectrum():
    road = HarmonicRoad()
    t = np.linspace(0, 3, 301)
    np.testing.assert_allclose(road.displacement(t), 0.05 * np.sin(6.6 * t), rtol=0, atol=1e-15)
    lines = road.sinusoids()
    assert lines.omega.tolist() == [6.6] and lines.amplitude.tolist() == [0.05]
    np.testing.assert_allclose(lines.evaluate(t), road.displacement(t), rtol=0, atol=1e-15)
    np.testing.assert_allclose(road.velocity(t), 0.05 * 6.6 * np.cos(6.6 * t), rtol=0, atol=1e-14)


def test_iso8608_class_levels():
    """G_d(n0) = 16, 64, 256, ... 262144 x 1e-6 m^3 for A..H (geometric means of ISO 8608)."""
    assert [ISO8608_CLASSES[c] * 1e6 for c in "ABCDEFGH"] == pytest.approx(
        [16, 64, 256, 1024, 4096, 16384, 65536, 262144])
    # temporal level G_d(n0) n0^2 v for w = 2
    assert iso8608_level("C", 20.0) == pytest.approx(256e-6 * 0.01 * 20.0)


@pytest.mark.parametrize("waviness", [1.0, 1.5, 2.0, 3.0])
def test_iso8608_temporal_psd_is_the_spatial_one_by_change_of_variables(waviness):
    """ISO 8608: G_d(n) = G_d(n0) (n/n0)^-w. Driven at v, f = n v and G(f) df = G_d(n) dn:
    the variance in a temporal band is the spatial integral over [f1/v, f2/v] (quad),
    for any waviness (w = 1 has its own closed form, the log)."""
    from scipy.integrate import quad

    v, f1, f2 = 17.0, 0.7, 23.0
    road = RandomRoad.iso8608("D", v, f_min=f1, f_max=f2, n_intervals=4000, waviness=waviness)

    def spatial(n):
        return ISO8608_CLASSES["D"] * (n / 0.1) ** -waviness

    by_distance = quad(spatial, f1 / v, f2 / v, limit=200)[0]
    by_time = quad(lambda f: float(road.psd(f)), f1, f2, limit=200)[0]
    assert road.band_variance == pytest.approx(by_distance, rel=1e-9)
    assert by_time == pytest.approx(by_distance, rel=1e-9)
    # pointwise: G(f) = G_d(f / v) / v
    f = np.array([1.0, 4.2, 19.0])
    np.testing.assert_allclose(road.psd(f), spatial(f / v) / v, rtol=1e-12)
    # the lines carry the band's variance: the midpoint rule on 4000 intervals, whose
    # relative error ~ (df^2 / 24) int G'' / int G = w (w - 1) / 24 (df / f_min)^2 for w > 1
    # (1.6e-5 for w = 3); bounded here by w (w + 1) / 24 (df / f_min)^2, which covers w = 1
    df = (f2 - f1) / 4000
    assert road.sinusoids().variance == pytest.approx(by_distance, rel=waviness * (waviness + 1) / 24 * (df / f1) ** 2)


def test_random_road_spectrum_reconstructs_the_displacement():
    road = RandomRoad.paper(seed=4, n_intervals=37)
    lines = road.sinusoids()
    t = np.linspace(0, 5, 777)
    by_hand = sum(a * np.sin(w * t + p) for w, a, p in zip(lines.omega, lines.amplitude, lines.phase))
    np.testing.assert_allclose(road.displacement(t), by_hand, rtol=0, atol=1e-15)
    np.testing.assert_allclose(lines.frequency_hz, 1 + 7 / 37 * (np.arange(37) + 0.5))
    assert np.all((lines.phase >= 0) & (lines.phase < 2 * math.pi))


def test_random_road_variance_is_the_band_integral():
    """sum a_i^2/2 = sum G(f_i) df -> int G df = L (1/f1 - 1/f2) (midpoint rule)."""
    road = RandomRoad.paper(seed=0, n_intervals=4000)
    assert road.band_variance == pytest.approx(7.3e-6 * (1 - 1 / 8))
    assert road.sinusoids().variance == pytest.approx(road.band_variance, rel=1e-6)
    # the sample variance of one realisation over a full period 1/df (the lines are
    # harmonics of df there, so the cross terms vanish exactly)
    coarse = RandomRoad(level=7.3e-6, f_min=1.0, f_max=8.0, n_intervals=70, seed=3)
    period = 70 / 7.0 * 2        # 1/df = 10 s; half-integer centres -> period 2/df
    t = np.arange(0, period, 1e-3)
    assert np.mean(coarse.displacement(t) ** 2) == pytest.approx(coarse.sinusoids().variance, rel=1e-9)


def test_random_road_periodogram_follows_the_psd():
    road = RandomRoad.iso8608("D", 15.0, f_min=0.5, f_max=30.0, n_intervals=600, seed=9)
    dt, n = 2e-3, 2**16
    x = road.displacement(np.arange(n) * dt)
    f = np.fft.rfftfreq(n, dt)
    power = 2 * np.abs(np.fft.rfft(x)) ** 2 * dt / n        # one-sided PSD estimate
    for lo, hi in [(1, 2), (4, 8), (10, 20)]:
        band = (f >= lo) & (f < hi)
        measured = np.sum(power[band]) * (f[1] - f[0])
        expected = road.level * (1 / lo - 1 / hi)
        assert measured == pytest.approx(expected, rel=0.05)


def test_seeds():
    a, b, c = RandomRoad.paper(seed=1), RandomRoad.paper(seed=1), RandomRoad.paper(seed=2)
    t = np.linspace(0, 4, 100)
    np.testing.assert_array_equal(a.displacement(t), b.displacement(t))
    assert not np.allclose(a.displacement(t), c.displacement(t))
    assert get_scenario("paper-random", seed=5).road.seed == 5


def test_bump_shape():
    bump = BumpRoad(height=0.08, length=3.0, speed=12.0, start=0.4)
    assert bump.duration == pytest.approx(0.25)
    t = np.array([0.0, 0.399, 0.4, 0.4 + 0.125, 0.65, 0.7])
    z = bump.displacement(t)
    assert z[0] == 0 and z[1] == 0 and z[2] == pytest.approx(0) and z[5] == 0
    assert z[3] == pytest.approx(0.08)
    # velocity is the derivative (central differences)
    s = np.linspace(0.41, 0.64, 20)
    h = 1e-6
    np.testing.assert_allclose(bump.velocity(s), (bump.displacement(s + h) - bump.displacement(s - h)) / (2 * h),
                               rtol=1e-6, atol=1e-9)
    hole = BumpRoad.pothole(0.03)
    assert hole.displacement(hole.start + hole.duration / 2) == pytest.approx(-0.03)
    with pytest.raises(ParameterError, match="has no exact|only sums of sinusoids"):
        bump.sinusoids()
    assert not bump.has_spectrum and HarmonicRoad().has_spectrum


def test_profile_from_time_and_distance_csv(tmp_path):
    f = tmp_path / "time.csv"
    f.write_text("# measured\ntime,displacement\n0,0\n1,0.01\n2,-0.01\n")
    road = ProfileRoad.from_csv(f)
    np.testing.assert_allclose(road.displacement([0.5, 1.5, 3.0, -1.0]), [0.005, 0.0, -0.01, 0.0])
    g = tmp_path / "distance.csv"
    g.write_text("distance,height\n0,0\n10,0.02\n20,0\n")
    road = ProfileRoad.from_csv(g, speed=5.0)
    assert road.duration == 4.0 and road.displacement(2.0) == pytest.approx(0.02)
    plain = tmp_path / "plain.csv"
    plain.write_text("0,0\n10,0.02\n")
    assert ProfileRoad.from_csv(plain, speed=10.0).duration == 1.0
    assert ProfileRoad.from_csv(plain).duration == 10.0


@pytest.mark.parametrize("text, speed, match", [
    ("distance,displacement\n0,0\n1,1\n", None, "--speed"),
    ("time,displacement\n0,0\n0,1\n", None, "strictly increasing"),
    ("time,displacement\n0,0\n1,abc\n", None, "real numbers"),
    ("time,displacement,extra\n0,0,0\n", None, "two columns"),
    ("when,displacement\n0,0\n1,0\n", None, "'when'"),
    ("time,displacement\n0,0\n", None, "at least 2"),
    # line numbers count the comment and blank lines before the data
    ("# measured 2024\n\n# sensor A\ntime,displacement\n0,0\n0.5,abc\n", None, "line 6 = '0.5,abc'"),
    ("\n# x\n0,0\n1,2,3\n", None, "line 4 has 3 column"),
    # a speed converts distances; with a time column it would be silently ignored
    ("time,displacement\n0,0\n1,0.01\n", 10.0, "--speed = 10.0 is not allowed with the time profile"),
])
def test_bad_profiles(tmp_path, text, speed, match):
    f = tmp_path / "bad.csv"
    f.write_text(text)
    with pytest.raises(ParameterError, match=match):
        ProfileRoad.from_csv(f, speed=speed)


@pytest.mark.parametrize("make, match", [
    (lambda: HarmonicRoad(amplitude=-1), "amplitude = -1"),
    (lambda: HarmonicRoad(omega=0), "omega = 0"),
    (lambda: RandomRoad(level=1e-6, f_min=5, f_max=2), "f_max = 2"),
    (lambda: RandomRoad(level=1e-6, n_intervals=0), "n_intervals = 0"),
    (lambda: RandomRoad.iso8608("Z", 10.0), "road_class = 'Z'"),
    (lambda: RandomRoad.iso8608("C", -10.0), "speed = -10.0"),
    (lambda: BumpRoad(length=0), "length = 0"),
    (lambda: Sinusoids(omega=[1, 2], amplitude=[1], phase=[0]), "same size"),
    (lambda: ProfileRoad.from_csv("/nonexistent.csv"), "cannot read"),
])
def test_bad_roads(make, match):
    with pytest.raises(ParameterError, match=match):
        make()


def test_multisine_and_scenarios():
    lines = Sinusoids(omega=[2.0, 5.0], amplitude=[0.01, 0.02], phase=[0.0, 1.0])
    road = MultisineRoad(lines)
    assert road.sinusoids() is lines
    assert road.displacement(0.0) == pytest.approx(0.02 * math.sin(1.0))
    for name, sc in SCENARIOS.items():
        assert sc.name == name and 0 <= sc.settle < sc.duration and sc.dt > 0
        assert sc.to_dict()["road"]["kind"] == sc.road.kind
    assert get_scenario("iso8608-E-12.5mps").road.speed == 12.5
    with pytest.raises(ParameterError, match="scenario = 'nowhere'"):
        get_scenario("nowhere")


def test_uniform_sampling_equals_direct_evaluation():
    lines = RandomRoad.paper(seed=8).sinusoids()
    dt, n = 1e-3, 5003
    t = np.arange(n) * dt
    np.testing.assert_allclose(lines.sample_uniform(n, dt), lines.evaluate(t), rtol=0, atol=1e-14)
    np.testing.assert_allclose(lines.sample_uniform(7, 0.3, block=3), lines.evaluate(np.arange(7) * 0.3),
                               rtol=0, atol=1e-14)


def test_paper_random_road_against_table_4_with_the_honest_tolerance():
    """The exact (spectral) passive RMS of the 'paper' road against the paper's Table 4.

    Two routes: the 200-line steady state (the spectral evaluator) and, independently, the
    integral of the continuous PSD times |H|^2 (scipy quad on the transfer function).
    They agree to 0.05 %; against Table 4 the deviations are -0.7, -5.0, +3.1, +2.2 %:
    all within 5.01 %, the body acceleration (0.2671 vs 0.2812 m/s^2) just outside 5 %.
    """
    from scipy.integrate import quad

    from tdsuspension.paper.vehicle import VehicleModel
    from tdsuspension.paper.tables import PAPER_TABLES
    from tdsuspension.frequency import transfer_function
    from tdsuspension.models import load_model
    from tdsuspension.optimize import make_evaluator

    scenario = get_scenario("paper-random")
    road = scenario.road
    lines = make_evaluator(load_model("seat-quarter-car"), scenario, spectrum="lines").passive_rms
    table = PAPER_TABLES["paper-random"]["passive"]
    deviation = {}
    for name, printed in table.items():
        def integrand(f, name=name):
            return road.psd(f) * abs(transfer_function(VehicleModel(), [2 * math.pi * f], outputs=(name,))[name][0]) ** 2
        continuous = math.sqrt(quad(integrand, road.f_min, road.f_max, limit=200)[0])
        assert lines[name] == pytest.approx(continuous, rel=5e-4), name
        deviation[name] = 100.0 * (lines[name] / printed - 1.0)
    assert max(abs(d) for d in deviation.values()) < 5.01
    assert deviation["body_acceleration"] == pytest.approx(-5.0008, abs=1e-3)     # the worst, -5.0008 %
    assert abs(deviation["passenger_acceleration"]) < 1.0
    assert 0 < deviation["suspension_deflection"] < 3.2 and 0 < deviation["tire_dynamic_load"] < 2.3


def _sine_profile(duration=20.0, spacing=1e-3, omega=6.6, amplitude=0.05):
    t = np.arange(0.0, duration + spacing / 2, spacing)
    return ProfileRoad(time=t, displacement_samples=amplitude * np.sin(omega * t))


def test_a_profile_is_judged_by_its_content_not_its_sample_spacing():
    """A 1 ms profile of 0.05 sin(6.6 t) holds nothing faster than 6.6 rad/s (not the
    3142 rad/s its spacing could carry); a sampled paper random road has a flat velocity
    spectrum on 1-8 Hz, so 99 % of its velocity's variance lies below 1 + 0.99 * 7 Hz."""
    assert _sine_profile().bandwidth() == pytest.approx(6.6, rel=0.02)
    road = RandomRoad.paper(seed=3)
    t = np.arange(0.0, 40.0, 1e-3)
    sampled = ProfileRoad(time=t, displacement_samples=road.displacement(t))
    assert sampled.bandwidth() == pytest.approx(2 * math.pi * (1 + 0.99 * 7), rel=0.02)
    # only the simulated part counts: a quiet first second, then a fast sine
    quiet_then_fast = np.where(t < 1.0, 0.0, 0.01 * np.sin(60.0 * (t - 1.0)))
    late = ProfileRoad(time=t, displacement_samples=quiet_then_fast)
    assert late.bandwidth(duration=0.9) == 0.0 and late.bandwidth() == pytest.approx(60.0, rel=0.02)
    # no velocity, or a constant one (a ramp, followed exactly by any step): no content
    assert ProfileRoad(time=t, displacement_samples=0.1 + 0 * t).bandwidth() == 0.0
    assert ProfileRoad(time=t, displacement_samples=0.01 * t).bandwidth() == 0.0


def test_a_bumps_band_is_that_of_its_velocity_pulse():
    """Against the continuous Fourier transform of the pulse
    v(t) = sin(w0 t) on [0, T], w0 = 2 pi / T: |V(w)|^2 = 4 w0^2 sin^2(w T / 2) / (w0^2 - w^2)^2,
    whose integral (1/pi) int_0^W |V|^2 dw reaches 99 % of T/2 (Parseval) at W."""
    from scipy.integrate import quad
    from scipy.optimize import brentq

    bump = BumpRoad(height=0.05, length=3.0, speed=12.0, start=0.4)
    period = bump.duration
    w0 = 2 * math.pi / period

    def energy(w):
        if abs(w - w0) < 1e-9 * w0:
            return period**2 / 4
        return 4 * w0**2 * math.sin(w * period / 2) ** 2 / (w0**2 - w**2) ** 2

    def share(band):
        return quad(energy, 0.0, band, points=[w0], limit=400)[0] / math.pi / (period / 2)

    exact = brentq(lambda band: share(band) - 0.99, w0, 20 * w0)
    assert bump.bandwidth() == pytest.approx(exact, rel=0.01)
    assert exact > 2 * w0          # a pulse is broader than its fundamental
    assert BumpRoad(height=0.0).bandwidth() == 0.0


def test_profile_csv_with_a_byte_order_mark_is_read(tmp_path):
    text = "time,displacement\n0,0\n1,0.01\n2,-0.01\n"
    plain, marked = tmp_path / "plain.csv", tmp_path / "marked.csv"
    plain.write_text(text)
    marked.write_bytes(b"\xef\xbb\xbf" + text.encode())
    np.testing.assert_array_equal(ProfileRoad.from_csv(marked).displacement_samples,
                                  ProfileRoad.from_csv(plain).displacement_samples)
    headless = tmp_path / "headless.csv"
    headless.write_bytes(b"\xef\xbb\xbf0,0\n1,0.01\n")
    assert ProfileRoad.from_csv(headless).duration == 1.0


@pytest.mark.parametrize("text, fragments", [
    ("time;displacement\n0;0\n1;0.01\n", ["line 1", "semicolons", "comma-separated"]),
    ("time;displacement\n0,0;0,0\n0,5;0,01\n", ["semicolons", "decimal commas"]),
    ("0,0;0,0\n0,5;0,01\n", ["semicolons", "decimal commas"]),
    ("time\tdisplacement\n0\t0\n1\t0.01\n", ["tabs", "comma-separated"]),
    ("time,displacement\n0,0\n0,5,0,01\n", ["line 3 has 4 column", "decimal comma"]),
])
def test_other_csv_dialects_are_named(tmp_path, text, fragments):
    f = tmp_path / "dialect.csv"
    f.write_text(text)
    with pytest.raises(ParameterError) as info:
        ProfileRoad.from_csv(f)
    for fragment in fragments:
        assert fragment in str(info.value), (fragment, str(info.value))


def test_profiles_that_are_not_regular_or_too_large_are_refused_before_reading(tmp_path):
    from tdsuspension.road import MAX_PROFILE_BYTES

    with pytest.raises(ParameterError, match="--file = .* is a directory"):
        ProfileRoad.from_csv(tmp_path)
    with pytest.raises(ParameterError, match="not a regular file"):
        ProfileRoad.from_csv("/dev/null")
    huge = tmp_path / "huge.csv"
    with open(huge, "wb") as f:          # sparse: no disk space, no memory
        f.truncate(MAX_PROFILE_BYTES + 1)
    with pytest.raises(ParameterError, match=r"--file = .*huge.csv' is not allowed: 64.0 MiB, more than"):
        ProfileRoad.from_csv(huge)
