import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tdsuspension import ParameterError, frequency_response
from tdsuspension.paper.vehicle import DelayedFeedback, VehicleModel
from tdsuspension.paper.parameters import VehicleParameters
from tdsuspension.frequency import harmonic_steady_state, transfer_function
from tdsuspension.frequency import default_omega

PAPER_OPTIMUM = dict(g=18815.1534673518, tau=0.868044394480619)


def test_passive_peaks_are_the_papers():
    """Figure 2 text: |H1| 15.9 near 6; |H2| 12.46 near 5.9 and 8.17 near 64.9 (rad/s)."""
    fr = frequency_response(VehicleModel())
    (h1,) = fr.peaks("H1")
    assert h1.magnitude == pytest.approx(15.9, abs=0.05)
    assert h1.omega_rad_s == pytest.approx(6.0, abs=0.1)
    low, high = fr.peaks("H2")
    assert round(low.magnitude, 2) == 12.46 and low.omega_rad_s == pytest.approx(5.9, abs=0.05)
    assert round(high.magnitude, 2) == 8.17 and high.omega_rad_s == pytest.approx(64.9, abs=0.05)


def test_peaks_are_stationary_points_of_the_exact_curve():
    fr = frequency_response(VehicleModel(), default_omega(points=300))
    for name in ("H1", "H2"):
        for peak in fr.peaks(name):
            w = peak.omega_rad_s
            h = 1e-5 * w
            near = frequency_response(VehicleModel(), [w - h, w, w + h]).magnitude(name)
            assert near[1] >= near[0] and near[1] >= near[2]
            assert peak.magnitude >= near[1] - 1e-12


def test_a_window_that_cuts_a_resonance_flank_keeps_the_peak():
    """A peak is judged on the curve beyond the window: with the grid ending at 6 rad/s,
    just above |H2|'s first resonance (5.89 rad/s), the peak is still found, at the
    full-range value; |H1|'s maximum at 6.04 rad/s lies outside and is not reported."""
    full = frequency_response(VehicleModel())
    cut = frequency_response(VehicleModel(), default_omega(0.1, 6.0, 2000))
    (low,) = cut.peaks("H2")
    assert low.omega_rad_s == pytest.approx(full.peaks("H2")[0].omega_rad_s, rel=1e-8)
    assert low.magnitude == pytest.approx(full.peaks("H2")[0].magnitude, rel=1e-12)
    assert cut.peaks("H1") == []
    # a window starting just below the wheel-hop resonance (64.9 rad/s) keeps it too
    (high,) = frequency_response(VehicleModel(), default_omega(64.0, 300.0, 2000)).peaks("H2")
    assert high.omega_rad_s == pytest.approx(full.peaks("H2")[1].omega_rad_s, rel=1e-8)


def test_low_frequency_limit():
    """omega -> 0: every mass follows the road; accelerations and deflections vanish."""
    for fb in (DelayedFeedback(), DelayedFeedback(g=-20000.0, tau=0.4)):
        h = transfer_function(VehicleModel(feedback=fb), [1e-6])
        names = ["passenger_acceleration", "body_acceleration", "tire_deflection",
                 "tire_dynamic_load", "seat_deflection"]
        if not fb.is_active:
            names.append("suspension_deflection")
        for name in names:
            assert abs(h[name][0]) < 1e-4


@pytest.mark.parametrize("g", [0.0, -20000.0, 9000.0])
def test_static_transmissibility(g):
    """omega -> 0: X_u/X_r -> 1; the static force g x_u shifts the body: X_s/X_r -> 1 - g/k2.

    Passive (g = 0) transmissibility is 1 for every mass. Statics by hand: the wheel row
    gives k3 (x_u - x_r) = 0, the body row k2 (x_s - x_u) + g x_u = 0, the seat x_p = x_s.
    """
    p = VehicleParameters()
    model = VehicleModel(p, DelayedFeedback(g=g, tau=0.4))
    w = np.array([1e-8])
    h = transfer_function(model, w)
    # acceleration = -w^2 X  =>  X / X_r = -H / w^2
    np.testing.assert_allclose(-h["passenger_acceleration"] / w**2, 1 - g / p.k2, rtol=1e-6)
    np.testing.assert_allclose(-h["body_acceleration"] / w**2, 1 - g / p.k2, rtol=1e-6)
    np.testing.assert_allclose(-h["wheel_acceleration"] / w**2, 1.0, rtol=1e-6)
    np.testing.assert_allclose(h["suspension_deflection"], -g / p.k2, atol=1e-6)


def test_zero_gain_is_passive_for_any_delay():
    w = default_omega(points=50)
    passive = transfer_function(VehicleModel(), w)
    for tau in (0.0, 0.3, 2.0):
        other = transfer_function(VehicleModel(feedback=DelayedFeedback(g=0.0, tau=tau)), w)
        for name in passive:
            np.testing.assert_array_equal(other[name], passive[name])


def test_zero_delay_is_a_stiffness_change():
    """tau = 0, f = g x_u: K' = K with +g in the body row and -g in the wheel row (x_u column)."""
    p = VehicleParameters()
    g = 12000.0
    w = default_omega(points=60)
    model = VehicleModel(p, DelayedFeedback(g=g, tau=0.0))
    h = transfer_function(model, w)
    M = np.diag([p.m_p, p.m_s, p.m_u])
    C = np.array([[p.c1, -p.c1, 0], [-p.c1, p.c1 + p.c2, -p.c2], [0, -p.c2, p.c2]])
    K = np.array([[p.k1, -p.k1, 0], [-p.k1, p.k1 + p.k2, -p.k2 + g], [0, -p.k2, p.k2 + p.k3 - g]])
    for i, omega in enumerate(w):
        x = np.linalg.solve(-omega**2 * M + 1j * omega * C + K, [0, 0, p.k3])
        assert h["passenger_acceleration"][i] == pytest.approx(-omega**2 * x[0], rel=1e-10)
        assert h["body_acceleration"][i] == pytest.approx(-omega**2 * x[1], rel=1e-10)
        assert h["suspension_deflection"][i] == pytest.approx(x[1] - x[2], rel=1e-10)
        assert h["tire_dynamic_load"][i] == pytest.approx(p.k3 * (x[2] - 1), rel=1e-10)
        assert h["actuator_force"][i] == pytest.approx(g * x[2], rel=1e-10)


def _fit_sinusoid(t, y, omega):
    basis = np.column_stack([np.sin(omega * t), np.cos(omega * t)])
    (a, b), *_ = np.linalg.lstsq(basis, y, rcond=None)
    return complex(a, b)  # y = Im((a + i b) e^{i w t}) = a sin + b cos


def _method_of_steps(model, omega, amplitude, t_end):
    """Independent DDE integration: scipy's DOP853 on each delay interval, chained."""
    ss = model.state_space
    tau = model.feedback.tau
    segments = []

    def history(t):
        if t <= 0.0:
            return np.zeros(6)
        return segments[min(int(t // tau), len(segments) - 1)](t)

    x0, t0 = np.zeros(6), 0.0
    while t0 < t_end - 1e-12:
        t1 = min(t0 + tau, t_end)
        sol = solve_ivp(lambda t, x: ss.A @ x + ss.A_delay @ history(t - tau)
                        + ss.E * amplitude * np.sin(omega * t), (t0, t1), x0,
                        method="DOP853", rtol=1e-10, atol=1e-13, dense_output=True)
        segments.append(sol.sol)
        x0, t0 = sol.y[:, -1], t1
    return history


@pytest.mark.slow
@pytest.mark.parametrize("omega", [3.0, 6.6, 20.0])
def test_passive_transfer_function_equals_time_integration_steady_state(omega):
    model = VehicleModel()
    ss = model.state_space
    amp = 0.05
    t = np.linspace(30.0, 34.0, 400)
    sol = solve_ivp(lambda tt, x: ss.A @ x + ss.E * amp * np.sin(omega * tt), (0, 34.0),
                    np.zeros(6), method="DOP853", rtol=1e-11, atol=1e-14, t_eval=t)
    h = transfer_function(model, [omega])
    for name in ("passenger_acceleration", "body_acceleration", "suspension_deflection",
                 "tire_dynamic_load"):
        i = ss.output_index(name)
        y = ss.C[i] @ sol.y + ss.F[i] * amp * np.sin(omega * t)
        # y = Im(amp H e^{i w t}) = amp |H| sin(w t + arg H)
        fitted = _fit_sinusoid(t, y, omega)
        expected = amp * h[name][0]
        assert abs(fitted - complex(expected.real, expected.imag)) < 1e-7 * abs(expected)


@pytest.mark.slow
@pytest.mark.parametrize("omega", [4.0, 9.0])
def test_delayed_transfer_function_equals_method_of_steps_steady_state(omega):
    model = VehicleModel(feedback=DelayedFeedback(g=3000.0, tau=0.5))
    ss = model.state_space
    amp = 0.05
    history = _method_of_steps(model, omega, amp, 32.0)
    t = np.linspace(29.0, 32.0, 300)
    x = np.array([history(tt) for tt in t]).T
    h = transfer_function(model, [omega])
    force = ss.A_delay[1] / ss.B[1]  # row g*c
    x_delayed = np.array([history(tt - model.feedback.tau) for tt in t]).T
    for name in ("passenger_acceleration", "body_acceleration", "suspension_deflection",
                 "tire_dynamic_load", "actuator_force"):
        i = ss.output_index(name)
        y = ss.C[i] @ x + ss.D[i] * (force @ x_delayed) + ss.F[i] * amp * np.sin(omega * t)
        fitted = _fit_sinusoid(t, y, omega)
        expected = amp * h[name][0]
        assert abs(fitted - expected) < 1e-6 * abs(expected), name


def test_paper_harmonic_case_passive_amplitudes():
    """x_r = 0.05 sin(6.6 t): the paper's +-0.0875 m, +-1671 N, 3.8 and 5.0 m/s^2."""
    s = harmonic_steady_state(VehicleModel(), 6.6, 0.05)
    assert s.amplitudes["suspension_deflection"] == pytest.approx(0.08752, abs=5e-5)
    assert s.amplitudes["tire_dynamic_load"] == pytest.approx(1671, abs=0.5)
    # the paper swaps the labels: its "passenger" 3.815 is the body, its "body" 5.046 the passenger
    assert s.amplitudes["body_acceleration"] == pytest.approx(3.78, abs=0.05)
    assert s.amplitudes["passenger_acceleration"] == pytest.approx(5.0, abs=0.05)


def test_paper_harmonic_optimum_is_a_delayed_resonator():
    """g e^{-i w tau} = k2 + i c2 w at w = 6.6: body and passenger motion vanish."""
    p = VehicleParameters()
    w = 6.6
    g, tau = PAPER_OPTIMUM["g"], PAPER_OPTIMUM["tau"]
    assert g * np.exp(-1j * w * tau) == pytest.approx(p.k2 + 1j * p.c2 * w, rel=1e-6)
    model = VehicleModel(p, DelayedFeedback(g=g, tau=tau))
    active = harmonic_steady_state(model, w, 0.05)
    passive = harmonic_steady_state(model.passive(), w, 0.05)
    assert active.amplitudes["body_acceleration"] < 1e-5 * passive.amplitudes["body_acceleration"]
    assert active.amplitudes["passenger_acceleration"] < 1e-5 * passive.amplitudes["passenger_acceleration"]
    # With the body at rest the wheel obeys m_u x_u'' + k3 (x_u - x_r) = 0 (closed form);
    # the paper prints 0.05043 m and 89.77 N, read off a finite time window.
    wheel = p.k3 / (p.k3 - p.m_u * w**2) * 0.05
    assert active.amplitudes["suspension_deflection"] == pytest.approx(wheel, rel=1e-6)
    assert active.amplitudes["tire_dynamic_load"] == pytest.approx(p.k3 * (wheel - 0.05), rel=1e-6)
    assert active.amplitudes["suspension_deflection"] == pytest.approx(0.05043, rel=0.002)
    assert active.amplitudes["tire_dynamic_load"] == pytest.approx(89.77, rel=0.01)


def test_rms_of_steady_state():
    """HarmonicSteadyState.rms against the mean square of the signal it describes, sampled
    over one period (equally spaced samples: exact for a sinusoid), and its phase against
    the time of the signal's maximum."""
    s = harmonic_steady_state(VehicleModel(), 6.6, 0.05)
    amp, phase = s.amplitudes["tire_dynamic_load"], s.phases["tire_dynamic_load"]
    t = np.arange(1000) * (2 * np.pi / 6.6 / 1000)
    y = amp * np.sin(6.6 * t + phase)
    assert s.rms("tire_dynamic_load") == pytest.approx(np.sqrt(np.mean(y * y)), rel=1e-12)
    h = transfer_function(VehicleModel(), [6.6], outputs=["tire_dynamic_load"])["tire_dynamic_load"][0]
    assert y[np.argmax(y)] == pytest.approx(0.05 * abs(h), rel=1e-4)
    peak_time = (np.pi / 2 - np.angle(h)) % (2 * np.pi) / 6.6
    assert t[np.argmax(y)] == pytest.approx(peak_time, abs=2 * np.pi / 6.6 / 1000)


@pytest.mark.parametrize("omega", [[-1.0, 2.0, 3.0], [np.nan, 1.0, 2.0]])
def test_bad_frequencies(omega):
    with pytest.raises(ParameterError, match="omega"):
        frequency_response(VehicleModel(), omega)


def test_bad_grid():
    with pytest.raises(ParameterError, match=r"omega_max = 1.0 is not allowed: must be > omega_min"):
        default_omega(2.0, 1.0)
    with pytest.raises(ParameterError, match="unknown|not allowed"):
        transfer_function(VehicleModel(), [1.0], outputs=["bogus"])


def test_to_dict_keys():
    d = frequency_response(VehicleModel(), default_omega(points=500)).to_dict()
    assert set(d["peaks"]) == {"H1", "H2"}
    assert set(d["peaks"]["H1"][0]) == {"omega_rad_s", "frequency_hz", "magnitude"}


def test_line_statistics_against_a_long_time_average():
    """Stationary RMS and peak bound of a sum of sinusoids; two lines at one frequency add
    as phasors (a sine plus a cosine of amplitude 1 each: amplitude sqrt(2), RMS 1)."""
    from tdsuspension.frequency import line_statistics

    amplitude = np.array([1.0, 1.0, 0.5])
    phase = np.array([0.0, np.pi / 2, 0.3])
    omega = np.array([2.0, 2.0, 2.0 * np.sqrt(2.0)])
    h = {"y": np.array([[1.0, 1.0, 2.0j]])}                   # |H| = 1, 1, 2
    rms, bound = line_statistics(h, amplitude, phase, omega)
    t = np.linspace(0.0, 4000.0, 2_000_001)
    y = (np.sin(2 * t) + np.cos(2 * t) + 0.5 * 2 * np.sin(2 * np.sqrt(2) * t + 0.3 + np.pi / 2))
    assert rms["y"][0] == pytest.approx(np.sqrt(np.mean(y * y)), rel=1e-3)
    assert rms["y"][0] == pytest.approx(np.sqrt(1.0 + 0.5), rel=1e-12)        # (sqrt 2)^2/2 + 1^2/2
    assert bound["y"][0] == pytest.approx(1 + 1 + 1.0) and np.max(np.abs(y)) <= bound["y"][0]
