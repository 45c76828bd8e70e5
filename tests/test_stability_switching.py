"""The analytic path: F(omega), sign lists, Sturm counts, crossings, Theorem 1."""

import json
import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize_scalar

from tdsuspension import ParameterError
from tdsuspension.paper.vehicle import VehicleModel
from tdsuspension.paper.parameters import VehicleParameters
from tdsuspension._json import dumps
from tdsuspension.limits import DAMPING_RANGE, MASS_RANGE, MAX_DELAY, MAX_GAIN, STIFFNESS_RANGE
from tdsuspension.stability import (
    CharacteristicQuasiPolynomial,
    analyze_quasi_polynomial,
    analyze_stability,
    characteristic_quasi_polynomial,
    discriminant_sequence,
    f_polynomial,
    feedback_characteristic,
    revised_sign_list,
    sign_list,
    sign_list_root_counts,
    stable_mask,
    sturm_real_root_count,
    unstable_root_count,
)
from tdsuspension.stability import _exact as ex

# The Appendix's example polynomial (descending, printed to 32 digits) and its sign list.
APPENDIX_DESCENDING = [
    "1", "0", "-90.185564604585295001015765592456", "0", "2084.1321706820326653541997075081",
    "0", "-2356.1332613408549150335602462292", "0", "3633.1200705426599597558379173279", "0",
    "-935.63462822078770386724499985576", "0", "65.559240578599891171603949785337",
]
APPENDIX_SIGN_LIST = (1, 1, 1, 1, -1, 1, 1, -1, 1, 1, -1, 1)


def _ascending(descending):
    return tuple(Fraction(c) for c in reversed(descending))


def _numeric_real_roots(poly, tol=1e-7):
    roots = np.roots([float(c) for c in reversed(poly)])
    real = np.sort(roots[np.abs(roots.imag) < tol * np.maximum(1, np.abs(roots))].real)
    return np.unique(np.round(real, 6))


@pytest.mark.parametrize("method", ["yang", "bezout"])
def test_appendix_example_sign_list(method):
    poly = _ascending(APPENDIX_DESCENDING)
    assert sign_list(poly, method=method) == APPENDIX_SIGN_LIST
    counts = sign_list_root_counts(APPENDIX_SIGN_LIST)
    assert counts == {"distinct_real": 0, "distinct": 12, "complex_pairs": 6}
    assert sturm_real_root_count(poly) == 0


def test_yang_and_bezout_agree_and_count_roots_like_numpy(rng):
    for _ in range(60):
        n = int(rng.integers(2, 9))
        roots_real = rng.integers(-6, 7, size=int(rng.integers(0, n + 1)))
        pairs = (n - roots_real.size) // 2
        poly = (1,)
        for r in roots_real:
            poly = ex.mul(poly, (-int(r), 1))
        for _ in range(pairs):
            a, b = int(rng.integers(-4, 5)), int(rng.integers(1, 5))
            poly = ex.mul(poly, (a * a + b * b, -2 * a, 1))        # (x - a)^2 + b^2
        poly = ex.scale(poly, int(rng.choice([-3, -1, 2, 5])))
        yang = sign_list(poly, method="yang")
        assert sign_list(poly, method="bezout") == yang
        distinct_real = len(set(int(r) for r in roots_real))
        assert sign_list_root_counts(yang)["distinct_real"] == distinct_real
        assert sturm_real_root_count(poly) == distinct_real


def test_revised_sign_list_handles_zeros_and_multiple_roots():
    # (x - 1)^2 (x + 2) (x^2 + 1): 4 distinct roots, 2 of them real
    poly = ex.mul(ex.mul(ex.mul((-1, 1), (-1, 1)), (2, 1)), (1, 0, 1))
    signs = sign_list(poly)
    assert signs[-1] == 0                      # a multiple root: D_n = discriminant = 0
    assert sign_list_root_counts(signs) == {"distinct_real": 2, "distinct": 4, "complex_pairs": 1}
    assert revised_sign_list([1, -1, 0, 0, 1, 0]) == (1, -1, 1, 1, 1, 0)
    assert revised_sign_list([1, 0, 0, 0, -1]) == (1, -1, -1, 1, -1)


def test_near_double_roots_are_counted_exactly_where_floats_cannot_tell():
    """Two degree-12 polynomials whose float coefficients are identical, yet one has four
    real roots (a near-double pair) and the other none: only exact arithmetic separates them."""
    rest = (1,)
    for k in (1, 4, 9, 16):
        rest = ex.mul(rest, (k, 0, 1))                    # w^2 + k, no real root
    eps = Fraction(1, 2**60)
    two_real_pairs = ex.mul(ex.mul((-1, 0, 1), (-(1 + eps), 0, 1)), rest)
    no_real = ex.mul(ex.add(ex.mul((-1, 0, 1), (-1, 0, 1)), (Fraction(1, 2**130),)), rest)
    assert [float(c) for c in two_real_pairs] == [float(c) for c in no_real]
    for method in ("yang", "bezout"):
        assert sign_list_root_counts(sign_list(two_real_pairs, method=method))["distinct_real"] == 4
        assert sign_list_root_counts(sign_list(no_real, method=method))["distinct_real"] == 0
    assert sturm_real_root_count(two_real_pairs) == 4
    assert sturm_real_root_count(no_real) == 0
    assert sturm_real_root_count(two_real_pairs, low=0) == 2


def test_exact_right_half_plane_count_matches_numpy(rng):
    for _ in range(80):
        n = int(rng.integers(1, 8))
        coeffs = tuple(int(c) for c in rng.integers(-9, 10, size=n + 1))
        if coeffs[-1] == 0:
            coeffs = coeffs[:-1] + (1,)
        roots = np.roots(coeffs[::-1])
        if np.min(np.abs(roots.real)) < 1e-6:
            continue
        assert ex.rhp_root_count(coeffs) == (int(np.sum(roots.real > 0)), 0)


def test_exact_count_with_roots_on_the_axis_and_mirror_pairs():
    # (s^2 + 4)(s + 1)(s - 2)(s + 2): one RHP root, two on the axis
    p = ex.mul(ex.mul(ex.mul((4, 0, 1), (1, 1)), (-2, 1)), (2, 1))
    assert ex.rhp_root_count(p) == (1, 2)
    # s (s^2 + 1)^2 (s - 3): 5 axis roots with multiplicity, one RHP root
    p = ex.mul(ex.mul(ex.mul((0, 1), (1, 0, 1)), (1, 0, 1)), (-3, 1))
    assert ex.rhp_root_count(p) == (1, 5)


def test_f_polynomial_of_the_paper_loop():
    fc = feedback_characteristic()
    g = 18815.1535
    f = f_polynomial(fc.at_gain(g))
    assert len(f) - 1 == 12 and f[-1] == 1 and all(f[k] == 0 for k in range(1, 13, 2))
    w = np.array([0.7, 6.6, 65.0])
    d = fc.at_gain(g)
    direct = np.abs(d.P(1j * w)) ** 2 - np.abs(d.Q(1j * w)) ** 2
    np.testing.assert_allclose(np.polyval([float(c) for c in reversed(f)], w), direct, rtol=1e-10)
    assert f[0] == fc.p[0] ** 2                           # F(0) = P(0)^2: w = 0 is no root


def _delay_independence_threshold(params=VehicleParameters()):
    """min over w of |P(iw)| / |Q1(iw)|: F has a real root iff |g| >= this (independent)."""
    fc = feedback_characteristic(params)
    d1 = fc.at_gain(1.0)
    ratio = lambda w: abs(d1.P(1j * w)) / abs(d1.Q(1j * w))  # noqa: E731
    grid = np.linspace(0.5, 400, 40000)
    w0 = grid[np.argmin([ratio(w) for w in grid])]
    res = minimize_scalar(ratio, bracket=(w0 - 0.02, w0, w0 + 0.02), tol=1e-12)
    return res.fun


def test_delay_independent_gain_range_matches_the_min_of_abs_p_over_abs_q():
    g_star = _delay_independence_threshold()
    assert 1.0e5 < g_star < 1.05e5
    for g in (0.999 * g_star, -0.999 * g_star, 0.5 * g_star):
        r = analyze_quasi_polynomial(feedback_characteristic().at_gain(g))
        assert r.classification == "delay-independent stable" and r.real_roots_of_F == 0
    for g in (1.001 * g_star, -1.001 * g_star):
        r = analyze_quasi_polynomial(feedback_characteristic().at_gain(g))
        assert r.classification != "delay-independent stable"
        assert r.real_roots_of_F == r.real_roots_of_F_sturm == 4
        assert r.positive_roots_of_F == 2


@pytest.mark.parametrize("label, g, tau", [("harmonic", 18815.1534673518, 0.868044394480619),
                                           ("random", -33108.79988701554, 0.992053286298810)])
def test_both_paper_optima_are_delay_independent_stable(label, g, tau):
    r = analyze_stability(VehicleModel().with_feedback(g=g, tau=tau))
    assert r.delay_independent and r.stable_at_zero_delay
    assert r.real_roots_of_F == r.real_roots_of_F_sturm == 0
    assert r.crossings == () and r.stable_delay_intervals == ((0.0, None),)
    assert r.spectrum.abscissa < 0 and bool(r.is_stable(tau))


def test_theorem_1_classifications():
    fc = feedback_characteristic()
    assert analyze_quasi_polynomial(fc.at_gain(0.0)).classification == "delay-independent stable"
    switching = analyze_quasi_polynomial(fc.at_gain(-1.1e5))
    assert switching.classification == "finitely many switches"
    assert len(switching.stable_delay_intervals) >= 2           # it re-stabilises
    assert switching.stable_delay_intervals[-1][1] is not None  # eventually unstable
    assert len(switching.switch_delays) == 2 * len(switching.stable_delay_intervals) - 1
    unstable = analyze_quasi_polynomial(fc.at_gain(3e5))
    assert not unstable.stable_at_zero_delay
    assert unstable.classification == "unstable for all delays"
    assert unstable.stable_delay_intervals == ()


def test_directions_alternate_and_the_largest_crossing_destabilises():
    r = analyze_quasi_polynomial(feedback_characteristic().at_gain(1.2e5))
    dirs = [c.direction for c in r.crossings]
    assert dirs == [(-1) ** (len(dirs) - 1 - i) for i in range(len(dirs))]
    # crossing direction = sign F'(omega) (Cooke & van den Driessche)
    f = [float(c) for c in reversed(r.f_polynomial)]
    for c in r.crossings:
        assert np.sign(np.polyval(np.polyder(f), c.omega)) == c.direction
        d = r.quasi_polynomial
        s = 1j * c.omega
        assert abs(np.exp(-1j * c.theta) + d.P(s) / d.Q(s)) < 1e-9
        assert abs(d(s, c.critical_delay(0))) < 1e-8 * abs(d.P(s))


def test_unstable_count_is_a_staircase_of_the_critical_delays():
    r = analyze_quasi_polynomial(feedback_characteristic().at_gain(-1.1e5))
    events = sorted((t, c.direction) for c in r.crossings for t in c.critical_delays(r.switch_horizon))
    for (t0, _), (t1, d1) in zip(events, events[1:]):
        before, after = r.unstable_root_count([0.5 * (t0 + t1), t1 + 1e-9])
        assert after - before == 2 * d1
        assert bool(r.is_stable(0.5 * (t0 + t1))) == (before == 0)
    assert np.all(r.unstable_root_count(np.linspace(r.switch_horizon, 5 * r.switch_horizon, 50)) > 0)


def test_scalar_delay_equation_closed_form():
    """x' = -a x(t - tau): one crossing at omega = a, tau_j = (pi/2 + 2 pi j)/a, destabilising."""
    a = 2.5
    r = analyze_quasi_polynomial(CharacteristicQuasiPolynomial(p=(0, 1), q=(a,)), tau_max=10.0)
    assert r.stable_at_zero_delay and r.positive_roots_of_F == 1
    (c,) = r.crossings
    assert c.omega == pytest.approx(a, rel=1e-15) and c.direction == 1
    np.testing.assert_allclose(c.critical_delays(10.0),
                               (np.pi / 2 + 2 * np.pi * np.arange(4)) / a, rtol=1e-14)
    assert r.stable_delay_intervals == ((0.0, pytest.approx(np.pi / (2 * a), rel=1e-14)),)
    assert r.unstable_root_count(np.pi / (2 * a) + 2 * np.pi / a + 0.01) == 4


def test_omega_zero_is_never_a_crossing():
    # P = s + 1, Q = 1: F = w^2 has its only (double) root at w = 0; stable for every tau
    r = analyze_quasi_polynomial(CharacteristicQuasiPolynomial(p=(1, 1), q=(1,)))
    assert r.crossings == () and r.positive_roots_of_F == 0 and r.real_roots_of_F == 1
    assert r.classification == "delay-independent stable"
    # P = s + 1, Q = -1: s = 0 is a root for every delay
    r = analyze_quasi_polynomial(CharacteristicQuasiPolynomial(p=(1, 1), q=(-1,)))
    assert r.classification == "unstable for all delays" and not r.stable_at_zero_delay
    assert r.crossings == ()


def test_roots_common_to_p_and_q_are_fixed_for_every_delay():
    # (s + 3)(s + 2) + (s + 3) e^{-s tau}: reduced s + 2 + e^{-s tau}, delay-independent
    r = analyze_quasi_polynomial(CharacteristicQuasiPolynomial(p=(6, 5, 1), q=(3, 1)))
    assert r.classification == "delay-independent stable" and r.fixed_unstable_roots == 0
    # (s - 1)(s + 2) + (s - 1) e^{-s tau}: the root s = 1 never leaves
    r = analyze_quasi_polynomial(CharacteristicQuasiPolynomial(p=(-2, 1, 1), q=(-1, 1)))
    assert r.fixed_unstable_roots == 1 and r.classification == "unstable for all delays"
    # (s^2 + 1)(s + 2) + (s^2 + 1)/2 e^{-s tau}: +-i are roots for every delay
    r = analyze_quasi_polynomial(CharacteristicQuasiPolynomial(p=(2, 1, 2, 1), q=(0.5, 0, 0.5)))
    assert r.fixed_axis_roots == 2 and r.classification == "unstable for all delays"


def test_sign_list_is_invariant_under_the_normalisation():
    params = VehicleParameters(m_p=80.0, k1=8000.0)       # T = 0.1 s, normalised form rational
    fc = feedback_characteristic(params)
    d = fc.at_gain(-1.2e5)
    p_star, q_star = d.normalized(fc.time_scale())
    conv = lambda poly: tuple(Fraction(int(c.p), int(c.q)) for c in reversed(poly.all_coeffs()))  # noqa: E731
    star = CharacteristicQuasiPolynomial(p=conv(p_star), q=conv(q_star), variable="s*")
    a, b = analyze_quasi_polynomial(d), analyze_quasi_polynomial(star)
    assert a.sign_list == b.sign_list and a.real_roots_of_F == b.real_roots_of_F
    for ca, cb in zip(a.crossings, b.crossings):
        assert cb.omega == pytest.approx(ca.omega * 0.1, rel=1e-12)
        assert cb.critical_delay(0) == pytest.approx(ca.critical_delay(0) / 0.1, rel=1e-10)


def test_vectorised_crossings_equal_the_exact_ones(rng):
    params = VehicleParameters()
    gains = np.concatenate([rng.uniform(-4e5, 4e5, 12), [-1.1e5, 1.2e5]])
    from tdsuspension.stability.gain_engine import _engine

    eng = _engine(params, "wheel_displacement", "body_wheel")
    base, axis0, omega, theta, direction, first = eng.crossing_arrays(gains)
    for i, g in enumerate(gains):
        r = analyze_quasi_polynomial(feedback_characteristic(params).at_gain(g))
        k = len(r.crossings)
        assert np.sum(np.isfinite(omega[i])) == k and base[i] == r.unstable_roots_at_zero_delay
        np.testing.assert_allclose(omega[i, :k], [c.omega for c in r.crossings], rtol=1e-11)
        np.testing.assert_allclose(theta[i, :k], [c.theta for c in r.crossings], rtol=1e-9, atol=1e-12)
        assert list(direction[i, :k]) == [c.direction for c in r.crossings]


def test_stable_mask_agrees_with_the_single_point_analysis(rng):
    params = VehicleParameters()
    g = np.repeat(rng.uniform(-3e5, 2.5e5, 15), 20)
    tau = np.tile(np.linspace(0.0, 0.6, 20), 15)
    mask = stable_mask(params, g, tau)
    counts = unstable_root_count(params, g, tau)
    for gi in np.unique(g):
        r = analyze_quasi_polynomial(feedback_characteristic(params).at_gain(gi))
        sel = g == gi
        np.testing.assert_array_equal(mask[sel], r.is_stable(tau[sel]))
        np.testing.assert_array_equal(counts[sel], r.unstable_root_count(tau[sel]))
    assert mask.shape == g.shape and mask.dtype == bool


def test_stable_mask_broadcasts_and_validates():
    params = VehicleParameters()
    out = stable_mask(params, np.array([[0.0], [1e4], [3e5]]), np.array([0.0, 0.5]))
    assert out.shape == (3, 2) and out[:2].all() and not out[2].any()
    with pytest.raises(ParameterError, match="tau = -0.1"):
        stable_mask(params, [1.0], [-0.1])
    with pytest.raises(ParameterError, match="finite"):
        stable_mask(params, [np.nan], [0.1])
    with pytest.raises(ParameterError, match="sensor"):
        stable_mask(params, [1.0], [0.1], sensor="bogus")


def test_velocity_feedback_is_analysed_like_any_other_channel():
    model = VehicleModel().with_feedback(g=3000.0, tau=0.05, sensor="body_velocity",
                                         actuator="body_wheel")
    r = analyze_stability(model)
    assert r.quasi_polynomial.degree_q == 5
    assert r.real_roots_of_F == r.real_roots_of_F_sturm
    assert bool(r.is_stable(0.05)) == (r.spectrum.abscissa < 0)
    mask = stable_mask(model.parameters, 3000.0, 0.05, sensor="body_velocity")
    assert bool(mask) == bool(r.is_stable(0.05))


def test_result_to_dict_has_the_cli_keys_and_is_json():
    r = analyze_stability(VehicleModel().with_feedback(g=-1.1e5, tau=0.03))
    out = json.loads(dumps(r))
    for key in ("stable_at_zero_delay", "delay_independent", "real_roots_of_F", "sign_list",
                "crossings", "stable_delay_intervals_s", "rightmost_root"):
        assert key in out
    assert set(out["rightmost_root"]) == {"real", "imag"}
    assert all(c["direction"] in (1, -1) for c in out["crossings"])
    assert all(len(c["critical_delays_s"]) >= 1 for c in out["crossings"])
    assert out["stable_delay_intervals_s"][0][0] == 0.0
    assert "classification (Theorem 1)" in r.summary()


def test_bad_inputs_raise_parameter_errors():
    with pytest.raises(ParameterError, match="method = 'maple'"):
        sign_list((1, 0, 1), method="maple")
    with pytest.raises(ParameterError, match="degree must be >= 1"):
        sign_list((3,))
    with pytest.raises(ParameterError, match="tau_max = -1.0"):
        analyze_quasi_polynomial(CharacteristicQuasiPolynomial(p=(0, 1), q=(1,)), tau_max=-1.0)
    with pytest.raises(ParameterError, match="VehicleModel"):
        analyze_stability("not a model")


def test_discriminant_sequence_small_closed_forms():
    # a x^2 + b x + c: D1 = 2 a^2 (Yang: n a0^2), D2 = -a (b^2 - 4 a c) up to a positive factor
    a, b, c = 3, 5, 1
    d = discriminant_sequence((c, b, a))
    assert d[0] == 2 * a * a
    assert math.copysign(1, d[1]) == math.copysign(1, b * b - 4 * a * c)


def test_breakpoint_tables_give_the_exact_counts_also_next_to_the_breakpoints(rng):
    from tdsuspension.stability.gain_engine import _GainEngine

    fc = feedback_characteristic(VehicleParameters(c2=1400.0))
    eng = _GainEngine(fc.p, fc.q_per_gain)
    eng._build_tables()
    assert eng._tables and eng._gamma_table.lo.size >= 2 and eng._gain_table.lo.size >= 1
    edges = np.concatenate([np.sqrt(eng._gamma_table.lo), -np.sqrt(eng._gamma_table.hi),
                            eng._gain_table.lo, eng._gain_table.hi])
    near = (edges[:, None] * (1 + np.array([-1e-7, -1e-10, -1e-14, 1e-14, 1e-10, 1e-7]))).ravel()
    g = np.concatenate([rng.uniform(-5e5, 5e5, 400), near, [0.0]])
    fast = eng.batch_counts(g)
    eng._cache.clear()
    exact = np.array([eng.exact_counts(float(x)) for x in g])
    np.testing.assert_array_equal(fast, exact)
    # the first breakpoint in g^2 is the delay-independence threshold min |P|/|Q1|
    threshold = _delay_independence_threshold(VehicleParameters(c2=1400.0))
    assert np.sqrt(eng._gamma_table.lo[0]) == pytest.approx(threshold, rel=1e-8)


def test_exact_root_isolation_matches_numpy(rng):
    for _ in range(30):
        roots = np.sort(rng.choice(np.arange(-20, 21), size=int(rng.integers(1, 7)), replace=False))
        poly = (1,)
        for r in roots:
            poly = ex.mul(poly, (-int(r) * 7, 3))      # roots 7 r / 3
        poly = ex.mul(poly, (5, 1, 1))                # plus a complex pair
        intervals = ex.isolate_real_roots(poly, rel=1e-12)
        assert len(intervals) == roots.size
        for (lo, hi), r in zip(intervals, roots):
            assert lo <= Fraction(7 * int(r), 3) <= hi


def _log_uniform(low, high):
    return st.floats(math.log10(low), math.log10(high)).map(lambda x: 10.0 ** x)


@settings(max_examples=30, deadline=None, derandomize=True)
@given(masses=st.lists(_log_uniform(*MASS_RANGE), min_size=3, max_size=3),
       springs=st.lists(_log_uniform(*STIFFNESS_RANGE), min_size=3, max_size=3),
       dampers=st.lists(_log_uniform(1e-2, DAMPING_RANGE[1]), min_size=2, max_size=2),
       g=st.one_of(st.just(0.0), _log_uniform(1.0, MAX_GAIN), _log_uniform(1.0, MAX_GAIN).map(lambda x: -x)),
       tau=st.floats(0.0, MAX_DELAY))
def test_the_exact_count_has_the_parity_of_the_static_determinant(masses, springs, dampers, g, tau):
    """Over accepted vehicles, gains and delays: the number of roots with Re s > 0 is odd
    exactly when D(0) = P(0) + Q(0) has the sign opposite to D's for large real s (D is
    real on the real axis and complex roots come in pairs) -- for every delay."""
    params = VehicleParameters(m_p=masses[0], m_s=masses[1], m_u=masses[2], k1=springs[0],
                               k2=springs[1], k3=springs[2], c1=dampers[0], c2=dampers[1])
    model = VehicleModel(parameters=params).with_feedback(g=g, tau=tau)
    try:
        r = analyze_quasi_polynomial(characteristic_quasi_polynomial(model))
    except ParameterError:
        assume(False)     # too many critical delays to walk (documented limit)
    qp = characteristic_quasi_polynomial(model)
    d0 = np.polyadd(qp.p_float, qp.q_float)[-1] * np.sign(qp.p_float[0])   # descending powers
    assert r.static_sign == int(np.sign(d0))
    for t in (0.0, tau, tau / 3):
        n = int(r.unstable_root_count(t))
        assert (n % 2 == 1) == (r.static_sign < 0), (t, n)
        assert r.parity_consistent(t) is True


def test_stable_delay_intervals_are_cut_at_the_delay_limit():
    """x' = -0.01 x(t - tau) is stable for tau < 50 pi = 157 s: listed up to 100 s only."""
    r = analyze_quasi_polynomial(CharacteristicQuasiPolynomial(p=(0, 1), q=(0.01,)))
    assert r.stable_delay_intervals == ((0.0, pytest.approx(50 * np.pi)),)   # the analysis itself
    out = r.to_dict()
    assert out["stable_delay_intervals_s"] == [[0.0, MAX_DELAY]]
    assert out["stable_beyond_delay_limit"] is True and out["delay_limit_s"] == MAX_DELAY
    assert out["stability_switches_s"] == [] and out["tau_max_s"] <= MAX_DELAY
    assert out["crossings"][0]["critical_delays_s"] == []
    assert "[0, 100) (continues beyond the 100 s delay limit)" in r.summary()
    assert bool(r.is_stable(MAX_DELAY))


def test_a_heavy_wheel_lists_nothing_beyond_the_delay_limit():
    """Its only stable delays are thousands of seconds long: none within the limit."""
    model = VehicleModel(parameters=VehicleParameters(k3=1.0, m_u=1e5)).with_feedback(g=1e6)
    r = analyze_quasi_polynomial(characteristic_quasi_polynomial(model))
    assert r.stable_delay_intervals and min(lo for lo, _ in r.stable_delay_intervals) > MAX_DELAY
    out = r.to_dict()
    assert out["stable_delay_intervals_s"] == [] and out["stable_beyond_delay_limit"] is True
    assert all(t <= MAX_DELAY for c in out["crossings"] for t in c["critical_delays_s"])
    assert "none up to the 100 s delay limit" in r.summary()


@pytest.mark.parametrize("g", [1e-60, -1e-30, 1e-12, 3e5, -1.1e5, 18815.15])
def test_analysis_sign_list_is_yangs(g):
    from tdsuspension.stability.characteristic import characteristic_quasi_polynomial
    from tdsuspension.stability.switching import f_polynomial, sign_list

    model = VehicleModel().with_feedback(g=g, tau=0.1)
    f = f_polynomial(characteristic_quasi_polynomial(model))
    assert analyze_stability(model).sign_list == sign_list(f, method="yang")


def test_tiny_gain_analysis_never_takes_a_double_size_determinant(monkeypatch):
    # work is counted, not timed: the 2n x 2n discrimination matrix of a degree-12 F with
    # 2000-bit coefficients (g = 1e-300 held exactly) is what made this slow
    from tdsuspension.stability import _exact

    sizes = []
    original = _exact.leading_principal_minors

    def counting(matrix):
        sizes.append(len(matrix))
        return original(matrix)

    monkeypatch.setattr(_exact, "leading_principal_minors", counting)
    result = analyze_stability(VehicleModel().with_feedback(g=1e-300, tau=0.1))
    assert result.classification == "delay-independent stable"
    assert result.real_roots_of_F == 0 and result.to_dict()["stable_at_tau"] is True
    assert sizes and max(sizes) <= 12
