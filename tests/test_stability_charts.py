"""Parameter-plane charts and their figures."""

import json

import numpy as np
import pytest

from tdsuspension import ParameterError
from tdsuspension.paper.vehicle import VehicleModel
from tdsuspension.paper.parameters import VehicleParameters
from tdsuspension._json import dumps
from tdsuspension.paper.charts import PAPER_OPTIMA, damping_gain_map, gain_delay_chart
from tdsuspension.stability import (
    analyze_quasi_polynomial,
    f_polynomial,
    feedback_characteristic,
    rightmost_roots,
    sign_list,
)
from tdsuspension.stability import _exact as ex


@pytest.fixture(scope="module")
def chart():
    return gain_delay_chart(g=np.linspace(-3e5, 2.5e5, 56), tau=np.linspace(0.0, 0.5, 41),
                            abscissa_resolution=(12, 11),
                            points=[("harmonic", *PAPER_OPTIMA["harmonic optimum"])])


def test_chart_agrees_with_the_spectral_roots_away_from_boundaries(chart):
    """An independent route: the rightmost roots by spectral collocation + Newton at a
    sample of grid points whose neighbours have the same verdict (away from the
    stability boundaries); the chart's exact verdict and root count must match."""
    same = np.ones(chart.stable.shape, dtype=bool)
    for axis in (0, 1):
        for shift in (1, -1):
            same &= np.roll(chart.stable, shift, axis=axis) == chart.stable
    same[[0, -1], :] = same[:, [0, -1]] = False
    rng = np.random.default_rng(7)
    picked = {True: [], False: []}
    for i, j in rng.permutation(np.argwhere(same)):
        verdict = bool(chart.stable[i, j])
        if len(picked[verdict]) < 6:
            picked[verdict].append((i, j))
    assert len(picked[True]) == len(picked[False]) == 6
    for i, j in picked[True] + picked[False]:
        model = VehicleModel().with_feedback(g=float(chart.g[i]), tau=float(chart.tau[j]))
        spectrum = rightmost_roots(model, count=2)
        assert abs(spectrum.abscissa) > 1e-4, (chart.g[i], chart.tau[j])
        assert chart.stable[i, j] == (spectrum.abscissa < 0), (chart.g[i], chart.tau[j])
        assert chart.unstable_roots[i, j] == spectrum.unstable_count, (chart.g[i], chart.tau[j])


def test_chart_curves_are_critical_delays_of_the_analysis(chart):
    fc = feedback_characteristic()
    checked = 0
    for curve in chart.curves[::3]:
        i = len(curve["g"]) // 2
        g, t = float(curve["g"][i]), float(curve["tau"][i])
        r = analyze_quasi_polynomial(fc.at_gain(g))
        match = [c for c in r.crossings
                 if np.any(np.abs(c.critical_delays(1.0) - t) < 1e-9 * t)]
        assert len(match) == 1 and match[0].direction == curve["direction"]
        checked += 1
    assert checked >= 5


def test_chart_delay_independence_and_margin(chart):
    for g, di, margin, st0 in zip(chart.g, chart.delay_independent, chart.delay_margin,
                                  chart.stable_at_zero_delay):
        r = analyze_quasi_polynomial(feedback_characteristic().at_gain(g))
        assert di == r.delay_independent and st0 == r.stable_at_zero_delay
        if st0 and not di:
            assert margin == pytest.approx(r.stable_delay_intervals[0][1], rel=1e-12)
        elif di:
            assert margin == np.inf


def test_spectral_abscissa_sign_matches_the_exact_stability_away_from_boundaries(chart):
    agree = total = 0
    for i, g in enumerate(chart.abscissa_g):
        r = analyze_quasi_polynomial(feedback_characteristic().at_gain(g))
        delays = np.concatenate([c.critical_delays(1.0) for c in r.crossings] or [np.zeros(0)])
        for j, t in enumerate(chart.abscissa_tau):
            if delays.size and np.min(np.abs(delays - t)) < 5e-3:
                continue
            total += 1
            agree += (chart.abscissa[i, j] < 0) == bool(r.is_stable(t))
    assert total > 80 and agree == total


def test_chart_to_dict_and_points(chart):
    out = json.loads(dumps(chart.to_dict(grids=True)))
    assert out["plane"] == "g-tau" and out["resolution"] == [56, 41]
    assert out["points"][0]["stable"] is True
    assert len(out["unstable_roots"]) == 56 and len(out["spectral_abscissa"]) == 12
    lo, hi = out["delay_independent_g_ranges"][0]
    assert lo < 0 < hi


@pytest.fixture(scope="module")
def small_map():
    zeta2 = VehicleParameters().nondimensional().zeta2
    return damping_gain_map(g1=np.linspace(-24, 24, 13), zeta2=np.linspace(0.2, 2.6, 7),
                            points=[("table 1, harmonic optimum", 18815.15 / 8000, zeta2)])


def test_map_regions_are_the_exact_sign_lists(small_map):
    params = VehicleParameters()
    for i, z2 in enumerate(small_map.zeta2[::3]):
        c2 = z2 * np.sqrt(params.m_p * params.k2)
        fc = feedback_characteristic(VehicleParameters(c2=c2))
        for j, g1 in enumerate(small_map.g1[::4]):
            reg = small_map.regions[small_map.region[3 * i, 4 * j]]
            f = f_polynomial(fc.at_gain(g1 * params.k1))
            assert tuple(reg["sign_list"]) == sign_list(f, method="yang")
            assert reg["real_roots_of_F"] == ex.count_real_roots(f)


def test_map_delay_independent_region_is_theorem_1(small_map):
    params = VehicleParameters()
    for i, z2 in enumerate(small_map.zeta2):
        fc = feedback_characteristic(VehicleParameters(c2=z2 * np.sqrt(params.m_p * params.k2)))
        for j, g1 in enumerate(small_map.g1):
            r = analyze_quasi_polynomial(fc.at_gain(g1 * params.k1))
            assert small_map.delay_independent[i, j] == r.delay_independent
    # F depends on g only through g^2: the real-root count is symmetric in g1
    np.testing.assert_array_equal(small_map.real_roots, small_map.real_roots[:, ::-1])
    assert small_map.points[0]["delay_independent"] is True
    assert 0 < small_map.delay_independent_fraction < 1


def test_map_to_dict(small_map):
    out = json.loads(dumps(small_map.to_dict(grids=True)))
    assert out["plane"] == "g1-zeta2"
    assert sum(r["points"] for r in out["regions"]) == 13 * 7
    assert any(r["delay_independent"] for r in out["regions"])
    assert np.array(out["region"]).shape == (7, 13)
    cb = out["class_boundaries"]
    assert len(cb["zeta2"]) == len(cb["breakpoints_g1"]) == len(cb["delay_independent_g1"]) == 201
    assert [len(c) for c in cb["interval_classes"]] == [len(b) + 1 for b in cb["breakpoints_g1"]]


def test_class_boundaries_agree_with_the_sign_lists(small_map):
    """Two exact routes to the same classes: the grid's discriminant sign lists and the
    breakpoints of the class boundaries (stationary values of |P|^2/|Q/g|^2 and the
    imaginary-axis crossings of the delay-free loop), on the grid's own rows."""
    check = small_map.cross_check()
    assert check["agree"] == check["points"] == 13 * 7
    b = small_map.boundaries
    assert b.zeta2.size == 201 and b.zeta2[0] == small_map.zeta2[0] and b.zeta2[-1] == small_map.zeta2[-1]
    # each row: increasing breakpoints inside the range, one class per interval
    for breaks, classes in zip(b.breakpoints, b.classes):
        assert np.all(np.diff(breaks) > 0) and classes.size == breaks.size + 1
        assert np.all((breaks > -24) & (breaks < 24))


@pytest.mark.parametrize("sensor, changes", [("wheel_velocity", {"c1": 300.0, "k3": 250000.0}),
                                             ("suspension_deflection", {"m_s": 420.0})])
def test_class_boundaries_other_vehicles_and_sensors(sensor, changes):
    dmap = damping_gain_map(VehicleParameters(**changes), g1=np.linspace(-20, 20, 11),
                            zeta2=np.linspace(0.3, 2.5, 4), sensor=sensor, boundary_rows=5)
    check = dmap.cross_check()
    assert check["agree"] == check["points"]


def test_delay_independent_boundary_is_min_of_the_gain_ratio():
    """At Table 1's zeta2 the delay-independent interval ends where g^2 first reaches
    min_w |P(iw)|^2 / |Q(iw)/g|^2 -- computed here in floating point by minimising the
    ratio over w -- and F has no real root just inside and real roots just outside."""
    from scipy.optimize import minimize_scalar

    params = VehicleParameters()
    zeta2 = params.nondimensional().zeta2
    dmap = damping_gain_map(params, g1=np.linspace(-30, 30, 5), zeta2=[zeta2, zeta2 + 0.1],
                            boundary_rows=2)
    low, high = dmap.boundaries.delay_independent_interval()[0]
    fc = feedback_characteristic(params)
    p = np.array([float(c) for c in fc.p[::-1]])
    q = np.array([float(c) for c in fc.q_per_gain[::-1]])

    def ratio(w):
        return abs(np.polyval(p, 1j * w) / np.polyval(q, 1j * w))

    w = np.linspace(0.5, 200.0, 20000)
    w0 = w[np.argmin(ratio(w))]
    best = minimize_scalar(ratio, bracket=(0.99 * w0, w0, 1.01 * w0), tol=1e-12)
    g_star = best.fun
    assert high * params.k1 == pytest.approx(g_star, rel=1e-9)
    assert low == pytest.approx(-high, rel=1e-12)   # F depends on g^2 only
    for factor, real_roots in ((1 - 1e-8, 0), (1 + 1e-8, 4)):
        f = f_polynomial(fc.at_gain(high * params.k1 * factor))
        assert ex.count_real_roots(f) == real_roots
    # and it is the chart's delay-independent range (grid resolution) at Table 1
    chart = gain_delay_chart(g=np.linspace(-1.5e5, 1.5e5, 301), tau=[0.0, 0.5],
                             abscissa_resolution=None)
    lo_g, hi_g = chart.to_dict()["delay_independent_g_ranges"][0]
    assert hi_g <= g_star < hi_g + 1000.0 and -g_star < lo_g <= -g_star + 1000.0


def test_stability_breakpoint_is_an_imaginary_axis_crossing():
    """The right-hand breakpoint where the delay-free loop turns unstable: the roots of
    P + g Q (numpy, floating point) move into the right half-plane there."""
    params = VehicleParameters()
    zeta2 = params.nondimensional().zeta2
    dmap = damping_gain_map(params, g1=np.linspace(-30, 30, 5), zeta2=[zeta2, zeta2 + 0.1],
                            boundary_rows=2)
    breaks, classes = dmap.boundaries.breakpoints[0], dmap.boundaries.classes[0]
    k = int(np.argmax(classes == 4))            # first unstable interval
    g_cross = breaks[k - 1] * params.k1
    fc = feedback_characteristic(params)
    p = np.array([float(c) for c in fc.p[::-1]])
    q = np.array([0.0, 0.0] + [float(c) for c in fc.q_per_gain[::-1]])

    def abscissa(g):
        return np.max(np.roots(p + g * q).real)

    assert abscissa(g_cross * (1 - 1e-7)) < 0 < abscissa(g_cross * (1 + 1e-7))


def test_boundary_rows_is_checked():
    for bad in (1, -3, 2.5, True, 10**6):
        with pytest.raises(ParameterError, match=r"^boundary_rows = .* is not allowed: must be 0 or an integer"):
            damping_gain_map(g1=[0.0, 1.0], zeta2=[0.5, 1.0], boundary_rows=bad)
    assert damping_gain_map(g1=[0.0, 1.0], zeta2=[0.5, 1.0], boundary_rows=0).boundaries is None


def test_chart_input_checks():
    with pytest.raises(ParameterError, match="strictly increasing"):
        gain_delay_chart(g=[1.0, 0.0], tau=[0.0, 1.0], abscissa_resolution=None)
    with pytest.raises(ParameterError, match=r"^tau\[0\] = -1.0 is not allowed: must be >= 0$"):
        gain_delay_chart(g=[0.0, 1.0], tau=np.array([-1.0, 1.0]), abscissa_resolution=None)
    with pytest.raises(ParameterError, match="must be > 0"):
        damping_gain_map(g1=[0.0, 1.0], zeta2=[0.0, 1.0])


def test_figures_are_written(tmp_path, chart, small_map):
    pytest.importorskip("matplotlib")
    from tdsuspension.plotting import (
        plot_damping_gain_map,
        plot_gain_delay_chart,
        plot_stability_analysis,
    )

    for name, draw in (("chart.png", lambda p: plot_gain_delay_chart(chart, path=p)),
                       ("map.png", lambda p: plot_damping_gain_map(small_map, path=p)),
                       ("n_tau.png", lambda p: plot_stability_analysis(
                           analyze_quasi_polynomial(feedback_characteristic().at_gain(-1.1e5)),
                           path=p, tau=np.linspace(0, 0.4, 50), abscissa=np.zeros(50)))):
        path = tmp_path / name
        fig, _ = draw(path)
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 10_000
