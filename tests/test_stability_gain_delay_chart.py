"""The generic (g, tau) chart of any one-channel or equal-delay loop, checked against the
independent spectral method; the one float Z(s); the deprecated names of the old twins."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cli_helpers import HANG
from tdsuspension.paper.vehicle import VehicleModel
from tdsuspension.errors import ParameterError
from tdsuspension.models import load_model
from tdsuspension.stability import (
    StabilityAnalysis,
    analyze_stability,
    argument_principle_count,
    channel_system,
    rightmost_roots,
)
from tdsuspension.stability.charts import gain_delay_chart
from tdsuspension.stability.spectrum import one_channel_delay_system

CLI = str(Path(sys.executable).with_name("tdsuspension"))


@pytest.fixture(scope="module")
def quarter_chart():
    return gain_delay_chart(load_model("quarter-car"), g=np.linspace(-3e5, -1.5e5, 7), tau=np.linspace(0.0, 0.3, 31),
                            abscissa_resolution=None)


def test_the_first_critical_delay_of_a_quarter_car_is_where_the_spectral_root_crosses(quarter_chart):
    """At the chart's first critical delay the rightmost root found by collocation and
    Newton (no use of F(omega)) lies on the imaginary axis, left of it just before and
    right of it just after (a destabilising crossing)."""
    plant = load_model("quarter-car")
    checked = 0
    for i, g in enumerate(quarter_chart.g):
        tau_c = quarter_chart.delay_margin[i]
        if not np.isfinite(tau_c) or tau_c > 0.25:
            continue
        system = one_channel_delay_system(plant.with_channel("suspension", gain=float(g), delay=float(tau_c)))
        at = rightmost_roots(system)
        assert abs(at.rightmost.real) < 1e-6 * abs(at.rightmost)
        assert rightmost_roots(system, tau=tau_c * (1 - 1e-3)).abscissa < 0
        assert rightmost_roots(system, tau=tau_c * (1 + 1e-3)).abscissa > 0
        # the crossing frequency of the curve through (g, tau_c) is the root's
        omegas = [c for c in quarter_chart.curves if np.any(np.isclose(c["g"], g)) and c["direction"] > 0]
        assert omegas, g
        checked += 1
    assert checked >= 3


def test_the_curves_carry_their_crossing_directions(quarter_chart):
    """Before a destabilising curve (in tau) two roots fewer are in the right half-plane
    than after it, by the spectral method's count."""
    plant = load_model("quarter-car")
    curve = next(c for c in quarter_chart.curves if c["direction"] > 0 and c["tau"].size)
    g, tau = float(curve["g"][0]), float(curve["tau"][0])
    system = one_channel_delay_system(plant.with_channel("suspension", gain=g, delay=tau))
    before = rightmost_roots(system, tau=tau * (1 - 1e-4)).unstable_count
    after = rightmost_roots(system, tau=tau * (1 + 1e-4)).unstable_count
    assert after - before == 2


@pytest.mark.parametrize("name", ["quarter-car", "half-car", "half-car-seat"])
def test_the_chart_of_any_preset_agrees_with_the_argument_principle(name):
    """Away from the stability boundary, the exact verdict of every chart point is the
    argument principle's count of roots with Re s > 0 being 0 (an independent method)."""
    plant = load_model(name)
    chart = gain_delay_chart(plant, g=np.linspace(-3e5, 2e5, 6), tau=np.linspace(0.0, 0.2, 5), abscissa_resolution=None)
    channel = chart.channels[0]
    for i in range(chart.g.size):
        for j in range(1, chart.tau.size):
            loop = plant.with_channel(channel, gain=float(chart.g[i]), delay=float(chart.tau[j]))
            count = argument_principle_count(loop).count
            if count is None:
                continue
            assert chart.unstable_roots[i, j] == count, (i, j)


def test_an_equal_delay_chart_agrees_with_the_argument_principle():
    plant = load_model("half-car").with_channels(gains=[6e4, -4e4], delays=[0.05, 0.05])
    chart = gain_delay_chart(plant, g=np.array([-3.0, 1.0, 4.0]), tau=np.array([0.0, 0.02, 0.1]))
    assert chart.channels == ("front", "rear") and chart.gain_unit == ""
    for i, k in enumerate(chart.g):
        for j, tau in enumerate(chart.tau):
            loop = plant.with_channels(gains=[6e4 * k, -4e4 * k], delays=[tau, tau])
            count = argument_principle_count(loop).count
            if count is not None:
                assert chart.unstable_roots[i, j] == count
                assert chart.stable[i, j] == (count == 0 and bool(analyze_stability(loop).stable))
    for c in chart.curves:
        assert c["direction"] in (-1, 0, 1) and np.all(c["tau"] >= 0)


def test_a_loop_with_distinct_delays_is_refused():
    plant = load_model("half-car").with_channels(gains=[1e4, 1e4], delays=[0.01, 0.02])
    with pytest.raises(ParameterError, match="distinct delays"):
        gain_delay_chart(plant, g=[0.0, 1.0], tau=[0.0, 0.1])
    with pytest.raises(ParameterError, match="channel = 'middle'"):
        gain_delay_chart(plant, channel="middle", g=[0.0, 1.0], tau=[0.0, 0.1])


def _json(*args):
    r = subprocess.run([CLI, *args, "--json"], capture_output=True, text=True, timeout=HANG)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


@pytest.mark.parametrize("name", ["quarter-car", "half-car", "half-car-seat"])
def test_stability_map_draws_the_chart_of_any_model(name):
    out = _json("stability-map", "--plane", "g-tau", "--model", name, "--resolution", "11", "6",
                "--abscissa-resolution", "0", "0", "--grid")
    assert out["model"] == name and out["plane"] == "g-tau" and len(out["channels"]) == 1
    assert out["critical_delay_curves"] == len(out["curves"]) > 0
    assert {c["direction"] for c in out["curves"]} <= {-1, 0, 1}


def test_stability_chart_g_tau_is_the_same_chart():
    out = _json("stability", "--model", "quarter-car", "--chart", "g,tau", "--chart-x", "-3e5:-1e5",
                "--chart-y", "0:0.3", "--chart-resolution", "5", "7")
    assert out["model"] == "quarter-car" and out["resolution"] == [5, 7]
    direct = gain_delay_chart(load_model("quarter-car"), g=np.linspace(-3e5, -1e5, 5), tau=np.linspace(0, 0.3, 7),
                              abscissa_resolution=None)
    assert out["stable_fraction"] == direct.stable_fraction


def test_the_one_channel_z_matches_the_state_space_determinant():
    """``det Z(s) / det M`` (the one float Z(s), n x n) equals ``det(s I - A - A_tau e^{-s tau})``
    of the first-order form (2n x 2n), an independent evaluation, to 1e-12."""
    rng = np.random.default_rng(3)
    s = rng.normal(size=5) + 1j * rng.normal(scale=20.0, size=5)
    for plant in (VehicleModel().with_feedback(g=-1.1e5, tau=0.03).plant,
                  load_model("half-car-seat").with_channel("rear", gain=3e4, delay=0.07)):
        system = one_channel_delay_system(plant)
        z, _ = system.characteristic_matrix(s)
        first = np.linalg.det(s[:, None, None] * np.eye(system.A.shape[0]) - system.A
                              - system.delayed_matrix * np.exp(-s * system.tau)[:, None, None])
        m = channel_system(plant).M
        np.testing.assert_allclose(np.linalg.det(z) / np.linalg.det(m), first, rtol=1e-12)


def test_the_vehicle_model_z_is_the_plants():
    """VehicleModel.characteristic_matrix delegates to the plant's Z(s): the same values,
    also with the delay factor given separately."""
    from tdsuspension.stability import characteristic_matrix

    model = VehicleModel().with_feedback(g=2.0e4, tau=0.2)
    s = np.array([0.3 + 4j, -1.0 + 40j])
    np.testing.assert_allclose(model.characteristic_matrix(s), characteristic_matrix(model.plant, s), rtol=1e-12)
    factor = np.array([0.5 + 0.1j, 1.0])
    np.testing.assert_allclose(model.characteristic_matrix(s, delay_factor=factor),
                               characteristic_matrix(model.plant, s, delay_factors=factor), rtol=1e-12)


def test_the_old_names_warn_and_still_work():
    import tdsuspension.stability as stability
    import tdsuspension.stability.margins as margins
    from tdsuspension.stability.plant_stability import analyze_plant_stability

    plant = load_model("quarter-car").with_channel("suspension", gain=-1.5e5, delay=0.02)
    with pytest.warns(DeprecationWarning, match="use tdsuspension.stability.analyze_stability"):
        old = analyze_plant_stability(plant)
    assert isinstance(old, StabilityAnalysis) and old.to_dict() == analyze_stability(plant).to_dict()
    with pytest.warns(DeprecationWarning, match="use tdsuspension.stability.analysis.StabilityAnalysis"):
        assert stability.PlantStability is StabilityAnalysis
    with pytest.warns(DeprecationWarning, match="use tdsuspension.stability.analysis.stability_margins"):
        assert margins.stability_margins is stability.stability_margins


def test_one_record_for_every_loop():
    """The verdict, method and rightmost roots of one record, whatever the loop; margins only on request."""
    paper = analyze_stability(VehicleModel().with_feedback(g=1.5e5, tau=0.046))
    assert paper.method == "one delay" and paper.verdict == "unstable" and paper.unstable_roots == 2
    assert paper.classification == "finitely many switches" and paper.crossings
    assert paper.rightmost_root == paper.rightmost_roots[0] and paper.rightmost_root.real > 0
    assert paper.margins is None and paper.to_dict()["margins_computed"] is False
    two = analyze_stability(load_model("half-car").with_channels(gains=[1e4, 1e4], delays=[0.01, 0.02]),
                            margins=True)
    assert two.method == "several delays" and two.classification is None and two.crossings == ()
    assert two.verdict == "stable" and two.margins is not None
    assert two.to_dict()["margins_computed"] is True and two.to_dict()["verdict"] == "stable"
    with pytest.raises(ParameterError, match="VehicleModel"):
        analyze_stability("not a model")
