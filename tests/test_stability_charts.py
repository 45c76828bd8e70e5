"""Parameter-plane charts and their figures."""

import json

import numpy as np
import pytest

from tdsuspension import ParameterError, VehicleModel, VehicleParameters
from tdsuspension._json import dumps
from tdsuspension.stability import (
    PAPER_OPTIMA,
    analyze_quasi_polynomial,
    damping_gain_map,
    f_polynomial,
    feedback_characteristic,
    gain_delay_chart,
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
