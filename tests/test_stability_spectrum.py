"""The numerical path (spectral collocation + Newton) and its cross-checks with the analytic one."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq
from scipy.special import lambertw

from tdsuspension import ParameterError
from tdsuspension.paper.vehicle import VehicleModel
from tdsuspension.paper.parameters import VehicleParameters
from tdsuspension.stability import (
    CharacteristicQuasiPolynomial,
    DelaySystem,
    analyze_quasi_polynomial,
    analyze_stability,
    characteristic_quasi_polynomial,
    feedback_characteristic,
    generator_matrix,
    rightmost_roots,
    unstable_root_count,
)
from tdsuspension.stability.spectrum import chebyshev_differentiation, spectral_abscissa_grid


def test_chebyshev_differentiation_is_exact_for_polynomials():
    t, d = chebyshev_differentiation(9)
    for k in range(10):
        np.testing.assert_allclose(d @ t**k, k * t ** max(k - 1, 0) * (k > 0), atol=1e-11)


def _lambert_roots(a: float, tau: float, branches=range(-6, 7)) -> np.ndarray:
    """Roots of s + a e^{-s tau} = 0: s = W_k(-a tau) / tau."""
    return np.array([lambertw(-a * tau, k) / tau for k in branches])


@pytest.mark.parametrize("a, tau", [(1.0, 0.5), (1.0, 2.0), (2.5, 1.3), (0.2, 1.0), (3.0, 4.0)])
def test_scalar_equation_against_lambert_w(a, tau):
    system = DelaySystem(A=[[0.0]], B=[[-a]], C=[[1.0]], tau=tau)
    result = rightmost_roots(system, count=5)
    assert result.converged
    exact = _lambert_roots(a, tau)
    exact = exact[exact.imag >= -1e-12]
    exact = exact[np.argsort(-exact.real)]
    for s in result.roots:
        assert np.min(np.abs(exact - s)) <= 1e-11 * max(1.0, abs(s))
    # the rightmost root is the principal branch W_0
    assert abs(result.rightmost - lambertw(-a * tau, 0) / tau) <= 1e-11 * abs(result.rightmost)
    assert result.residuals.max() < 1e-12
    # unstable counts: Lambert W, the spectral method and the analytic theory agree
    lam = _lambert_roots(a, tau, range(-40, 41))
    n_lambert = int(np.sum(lam.real > 0))
    analytic = analyze_quasi_polynomial(CharacteristicQuasiPolynomial(p=(0, 1), q=(a,)))
    assert result.unstable_count == n_lambert == int(analytic.unstable_root_count(tau))
    assert (tau < np.pi / (2 * a)) == result.stable


def test_zero_delay_roots_are_the_roots_of_p_plus_q():
    model = VehicleModel().with_feedback(g=-5e4, tau=0.0)
    d = characteristic_quasi_polynomial(model)
    exact = np.roots(np.polyadd(d.p_float, d.q_float))
    result = rightmost_roots(model, count=6)
    assert result.discretisation == 0
    for s in result.roots:
        assert np.min(np.abs(exact - s)) < 1e-9 * abs(s)


def test_reduced_and_full_generators_give_the_same_rightmost_roots():
    model = VehicleModel().with_feedback(g=-1.5e5, tau=0.25)
    system = DelaySystem.from_model(model)
    assert generator_matrix(system, 20).shape == (26, 26)
    assert generator_matrix(system, 20, reduced=False).shape == (126, 126)
    reduced = rightmost_roots(model, count=6)
    full = rightmost_roots(model, count=6, reduced=False)
    np.testing.assert_allclose(reduced.roots, full.roots, rtol=1e-10)
    assert reduced.unstable_count == full.unstable_count


def test_collocation_converges_spectrally_to_the_newton_roots():
    model = VehicleModel().with_feedback(g=-1.1e5, tau=0.3)
    system = DelaySystem.from_model(model)
    reference = rightmost_roots(model, count=3).roots
    errors = []
    for n in (12, 24, 48):
        lam = np.linalg.eigvals(generator_matrix(system, n))
        errors.append(max(np.min(np.abs(lam - r)) for r in reference))
    assert errors[0] > errors[1] > errors[2] and errors[2] < 1e-9


def test_newton_residuals_are_tiny_and_roots_satisfy_the_quasi_polynomial():
    model = VehicleModel().with_feedback(g=1.2e5, tau=0.2)
    result = rightmost_roots(model, count=6)
    d = characteristic_quasi_polynomial(model)
    assert result.converged and result.residuals.max() < 1e-13
    for s in result.roots:
        assert abs(d(s, 0.2)) <= 1e-10 * (abs(d.P(s)) + abs(d.Q(s) * np.exp(-s * 0.2)))


def _abscissa(model, tau):
    return rightmost_roots(model, tau=tau, count=3).abscissa


@pytest.mark.slow
@pytest.mark.parametrize("g", [-1.1e5, 1.2e5, -3e5])
def test_stability_switches_are_where_the_spectral_abscissa_crosses_zero(g):
    """The analytic switch delays = zeros of the spectral abscissa, to relative 1e-8."""
    model = VehicleModel().with_feedback(g=g)
    analysis = analyze_quasi_polynomial(characteristic_quasi_polynomial(model))
    assert analysis.switch_delays
    for t in analysis.switch_delays:
        lo, hi = t * (1 - 1e-4), t * (1 + 1e-4)
        a_lo, a_hi = _abscissa(model, lo), _abscissa(model, hi)
        assert a_lo * a_hi < 0
        spectral = brentq(lambda x: _abscissa(model, x), lo, hi, xtol=1e-15, rtol=1e-14)
        assert spectral == pytest.approx(t, rel=1e-8)


@pytest.mark.slow
def test_every_critical_delay_is_a_spectral_crossing_in_the_predicted_direction():
    model = VehicleModel().with_feedback(g=-1.1e5)
    analysis = analyze_quasi_polynomial(characteristic_quasi_polynomial(model))
    system = DelaySystem.from_model(model)
    checked = 0
    for c in analysis.crossings:
        for t in c.critical_delays(0.35)[:3]:
            def real_part(x, omega=c.omega):
                roots = rightmost_roots(system, tau=x, count=40).roots
                return roots[np.argmin(np.abs(roots - 1j * omega))].real

            lo, hi = t * (1 - 1e-5), t * (1 + 1e-5)
            r_lo, r_hi = real_part(lo), real_part(hi)
            assert np.sign(r_hi - r_lo) == c.direction
            spectral = brentq(real_part, lo, hi, xtol=1e-15, rtol=1e-14)
            assert spectral == pytest.approx(t, rel=1e-8)
            checked += 1
    assert checked >= 6


@pytest.mark.slow
def test_unstable_root_counts_agree_at_random_points(rng):
    params = VehicleParameters()
    g = rng.uniform(-4e5, 3e5, 60)
    tau = rng.uniform(0.0, 0.8, 60)
    analytic = unstable_root_count(params, g, tau)
    compared = 0
    for gi, ti, ni in zip(g, tau, analytic):
        r = analyze_quasi_polynomial(feedback_characteristic(params).at_gain(gi))
        delays = np.concatenate([c.critical_delays(1.0) for c in r.crossings] or [np.zeros(0)])
        if delays.size and np.min(np.abs(delays - ti)) < 1e-3 * ti:
            continue  # too close to a boundary for a fair comparison
        spectral = rightmost_roots(VehicleModel().with_feedback(g=gi, tau=ti), count=4)
        assert spectral.converged
        assert spectral.unstable_count == ni, (gi, ti)
        compared += 1
    assert compared >= 50 and np.any(analytic > 0) and np.any(analytic == 0)


def test_spectral_abscissa_grid_matches_the_single_point_method():
    model = VehicleModel()
    g = np.array([-2e5, 1e4, 1.5e5])
    tau = np.array([0.0, 0.1, 0.6])
    grid = spectral_abscissa_grid(model, g, tau)
    for i, gi in enumerate(g):
        for j, tj in enumerate(tau):
            ref = rightmost_roots(model.with_feedback(g=gi, tau=tj), count=3).abscissa
            assert grid[i, j] == pytest.approx(ref, abs=1e-8)


def test_analysis_reports_the_spectral_rightmost_root():
    r = analyze_stability(VehicleModel().with_feedback(g=-1.1e5, tau=0.03))
    assert r.tau == 0.03 and r.spectrum.converged
    assert (r.rightmost_root.real > 0) == (not bool(r.is_stable(0.03)))
    assert r.spectrum.unstable_count == int(r.unstable_root_count(0.03))


def test_delay_system_validation():
    with pytest.raises(ParameterError, match="n x n"):
        DelaySystem(A=[[0.0, 1.0]], B=[[1.0]], C=[[1.0]], tau=1.0)
    with pytest.raises(ParameterError, match="tau = -1.0"):
        DelaySystem(A=[[0.0]], B=[[1.0]], C=[[1.0]], tau=-1.0)
    with pytest.raises(ParameterError, match="finite"):
        DelaySystem(A=[[np.inf]], B=[[1.0]], C=[[1.0]], tau=1.0)
    with pytest.raises(ParameterError, match="tau > 0"):
        generator_matrix(DelaySystem(A=[[0.0]], B=[[1.0]], C=[[1.0]], tau=0.0), 8)


def test_without_feedback_the_delay_is_irrelevant():
    model = VehicleModel().with_feedback(g=0.0, tau=50.0)
    result = rightmost_roots(model, count=3)
    passive = np.linalg.eigvals(model.state_space.A)
    assert result.converged and result.tau == 50.0
    for s in result.roots:
        assert np.min(np.abs(passive - s)) < 1e-10 * abs(s)


def test_too_small_a_discretisation_is_reported_not_hidden():
    model = VehicleModel().with_feedback(g=-2e5, tau=3.0)
    result = rightmost_roots(model, n_initial=8, n_max=10)
    assert not result.converged and result.roots.size >= 1
    assert result.discretisation == 10


def test_negligible_delay_starts_newton_from_the_undelayed_roots():
    """tau -> 0 (rho tau << 1): collocation would need N ~ 1/(rho tau); Newton on the full
    delayed equation from eig(A + A_tau) instead. Continuous with the collocation path."""
    import numpy as np

    from tdsuspension.paper.vehicle import VehicleModel
    from tdsuspension.stability import rightmost_roots

    model = VehicleModel().with_feedback(g=13588.0, tau=1.55e-10)
    tiny = rightmost_roots(model)
    undelayed = np.linalg.eigvals(model.state_space.A + model.state_space.A_delay)
    assert tiny.converged and tiny.residuals[0] < 1e-12
    assert np.min(np.abs(undelayed - tiny.rightmost)) < 1e-6
    small = rightmost_roots(model.with_feedback(tau=1e-4))      # collocation path
    assert small.converged and small.discretisation > 0
    assert abs(small.rightmost - tiny.rightmost) < 1e-3 * abs(tiny.rightmost)


def test_a_short_delay_on_a_large_loop_is_not_negligible():
    """x' = 1000 x - 1000.5 x(t - 0.0011): rho(A + A_tau) tau = 5.5e-4, yet two roots are
    unstable (Lambert W: s = a + W_k(b tau e^{-a tau}) / tau)."""
    a, b, tau = 1000.0, -1000.5, 0.0011
    result = rightmost_roots(DelaySystem(A=[[a]], B=[[b]], C=[[1.0]], tau=tau), count=4)
    exact = np.array([a + lambertw(b * tau * np.exp(-a * tau), k) / tau for k in range(-30, 31)])
    assert int(np.sum(exact.real > 0)) == 2
    assert result.unstable_count == 2 and not result.stable
    assert abs(result.rightmost - 171.6091) < 1e-3
    for s in result.roots:
        assert np.min(np.abs(exact - s)) <= 1e-10 * max(1.0, abs(s))
    assert result.parity_consistent


@pytest.mark.parametrize("a, b, tau", [(1000.0, -1000.5, 0.0011), (-2.0, 1.0, 1e-9), (3.0, -5.0, 1e-7)])
def test_no_empty_root_set_is_ever_called_converged(a, b, tau):
    result = rightmost_roots(DelaySystem(A=[[a]], B=[[b]], C=[[1.0]], tau=tau))
    exact = a + lambertw(b * tau * np.exp(-a * tau), 0) / tau
    assert result.roots.size >= 1
    assert abs(result.rightmost - exact) <= 1e-9 * max(1.0, abs(exact))
    assert result.stable == (exact.real < 0)


def test_roots_where_newton_stalls_at_rounding_level_are_kept():
    """A large positive gain with a short delay: the real root near +800 1/s is where
    Newton's step stalls above 4e-16 |s|; its backward error is at rounding level."""
    params = VehicleParameters()
    for g, tau in [(3e7, 1e-3), (3e7, 1e-4), (1e8, 1e-3), (1e7, 1e-2)]:
        result = rightmost_roots(VehicleModel().with_feedback(g=g, tau=tau))
        assert result.unstable_count == int(unstable_root_count(params, g, tau)), (g, tau)
        assert result.residuals[0] < 1e-13


def test_a_heavy_wheel_on_a_soft_tyre_has_its_slow_unstable_roots_found():
    """m_u = 1e5 kg on k3 = 1 N/m: the wheel mode at 0.0037 rad/s is unstable; Z(s) there is
    a cancellation of terms 1e9 times larger, so Newton only reaches a backward error of
    1e-17, never a step below 4e-16 |s|."""
    params = VehicleParameters(k3=1.0, m_u=1e5)
    for g, tau in [(1e6, 10.0), (1e7, 10.0), (1e7, 1.0)]:
        r = analyze_stability(VehicleModel(parameters=params).with_feedback(g=g, tau=tau))
        exact = int(r.unstable_root_count(tau))
        assert exact == int(unstable_root_count(params, g, tau)) and exact > 0
        assert r.spectrum.unstable_count == exact and r.spectral_agrees, (g, tau)
        assert r.rightmost_root.real > 0 and r.spectral_note == ""


def test_roots_near_the_axis_are_found_from_the_crossing_bands():
    """Thirty-six roots with Re s > 0 lie just right of the axis up to 5.5 rad/s; a coarse
    collocation resolves only some of them, the fixed point s = (Log h(s) + 2 pi i j)/tau
    started in the bands where |Q| > |P| finds them all."""
    params = VehicleParameters(k3=1.0, m_u=1e5)
    model = VehicleModel(parameters=params).with_feedback(g=1e7, tau=10.0)
    analysis = analyze_stability(model)
    exact = int(analysis.unstable_root_count(10.0))
    assert exact == 36
    coarse = rightmost_roots(model, n_initial=20, n_max=20)
    assert coarse.unstable_count < exact and not coarse.converged
    seeded = rightmost_roots(model, n_initial=20, n_max=20, bands=analysis.gain_above_one)
    assert seeded.unstable_count == exact and seeded.axis_seeds > 0
    assert seeded.residuals.max() < 1e-13


def test_a_missed_unstable_root_is_flagged_not_presented_as_the_rightmost():
    from dataclasses import replace

    params = VehicleParameters(k3=1.0, m_u=1e5)
    model = VehicleModel(parameters=params).with_feedback(g=1e7, tau=10.0)
    analysis = analyze_stability(model)
    coarse = replace(analysis, spectrum=rightmost_roots(model, n_initial=12, n_max=12))
    assert coarse.spectrum.unstable_count < 36
    out = coarse.to_dict()
    assert out["spectral_agrees"] is False and out["unstable_roots_at_tau"] == 36
    assert f"found {coarse.spectrum.unstable_count} of the 36 roots" in out["spectral_note"]
    text = coarse.summary()
    assert "rightmost root found by the spectral method" in text and "warning: the spectral" in text


# within half a decade of Table 1 and with delays below 0.5 s, so that every draw
# converges at a small N (the test stays fast); the long delays and extreme vehicles are
# the cases above
_moderate = dict(
    scale=st.lists(st.floats(-0.5, 0.5), min_size=8, max_size=8),
    # gains of at least 1 N/m: a gain of 1e-250 N/m is exact-analysed with 800-bit rationals
    g=st.one_of(st.just(0.0), st.floats(1.0, 2e5), st.floats(-2e5, -1.0)),
    tau=st.floats(0.0, 0.5),
    sensor=st.sampled_from(["wheel_displacement", "body_displacement"]),
)


@settings(max_examples=30, deadline=None, derandomize=True)
@given(**_moderate)
def test_spectral_count_agrees_with_the_exact_count_or_says_it_does_not(scale, g, tau, sensor):
    """Vehicles near Table 1, two channels: the spectral method confirms the
    exact verdict, or the result says it did not; a confirmed unstable loop has an
    unstable rightmost root; both counts have the parity of the sign of D(0)."""
    base = VehicleParameters()
    names = ("m_p", "m_s", "m_u", "k1", "k2", "k3", "c1", "c2")
    params = VehicleParameters(**{n: getattr(base, n) * 10.0 ** x for n, x in zip(names, scale)})
    model = VehicleModel(parameters=params).with_feedback(g=g, tau=tau, sensor=sensor)
    r = analyze_stability(model)
    exact = int(r.unstable_root_count(tau))
    out = r.to_dict()
    if r.spectral_agrees:
        assert r.spectrum.unstable_count == exact
        assert (r.rightmost_root.real > 0) == (exact > 0)
    else:
        assert out["spectral_agrees"] is False and out["spectral_note"]
    assert r.parity_consistent(tau) in (True, None)
    if r.spectrum.parity_consistent is False:
        assert not r.spectrum.converged
