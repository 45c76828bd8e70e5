import json
import math

import numpy as np
import pytest

from tdsuspension import ParameterError
from tdsuspension.paper.vehicle import VehicleModel
from tdsuspension._json import dumps
from tdsuspension.comparison import DEFAULT_CONTROLLERS, compare, improvement_percent
from tdsuspension.paper.comparison import compare_scenario
from tdsuspension.controllers import DelayedFeedbackController, LQR, Passive, Skyhook
from tdsuspension.paper.backstepping import Backstepping
from tdsuspension.paper.report.comparisons import with_paper_table
from tdsuspension.paper.tables import PAPER_TABLES
from tdsuspension.metrics import RIDE_QUANTITIES, ride_metrics
from tdsuspension.road import HarmonicRoad, RandomRoad
from tdsuspension.tuning import steady_state_rms

MODEL = VehicleModel()


@pytest.fixture(scope="module")
def harmonic():
    return compare_scenario("paper-harmonic")


def test_improvement_percent():
    assert improvement_percent(0.5, 2.0) == pytest.approx(75.0)
    assert improvement_percent(3.0, 2.0) == pytest.approx(-50.0)
    assert improvement_percent(math.inf, 2.0) is None
    assert improvement_percent(1.0, 0.0) is None


def test_harmonic_comparison_layout_and_windows(harmonic):
    c = harmonic
    assert list(c.runs) == list(DEFAULT_CONTROLLERS) and c.stable
    d = c.to_dict()
    json.loads(dumps(d))
    assert set(d["controllers"]) == set(DEFAULT_CONTROLLERS)
    for name, entry in d["controllers"].items():
        assert set(entry["rms"]) == set(RIDE_QUANTITIES) and set(entry["peak"]) == set(RIDE_QUANTITIES)
        assert set(entry["with_transient"]["rms"]) == set(RIDE_QUANTITIES)
    assert set(d["improvement_vs_passive_percent"]) == set(DEFAULT_CONTROLLERS) - {"passive"}
    assert set(d["improvement_vs_backstepping_percent"]) == set(DEFAULT_CONTROLLERS) - {"backstepping"}
    assert d["window"] == {"steady_state": [10.0, 20.0], "with_transient": [0.0, 20.0]}
    # the paper's layer puts its printed table beside a comparison of its model on its road
    assert "paper_table" not in d and c.paper_table is None
    assert with_paper_table(c).to_dict()["paper_table"] == PAPER_TABLES["paper-harmonic"]
    assert {k: v for k, v in with_paper_table(c).to_dict().items() if k != "paper_table"} == d
    # the two windows are the metrics of the same run over [settle, T] and [0, T]
    run = c.runs["delay"]
    for window, settle in (("steady_state", 10.0), ("with_transient", 0.0)):
        direct = ride_metrics(run.result, settle=settle)
        for q in RIDE_QUANTITIES:
            assert run.rms(window)[q] == pytest.approx(float(direct.rms[q][0]), rel=1e-12)
    # improvements follow from the tabulated RMS values
    for ref in ("passive", "backstepping"):
        imp = c.improvement(ref)
        for name, values in imp.items():
            for q in RIDE_QUANTITIES:
                r0, r1 = c.runs[ref].rms()[q], c.runs[name].rms()[q]
                assert values[q] == pytest.approx(100 * (r0 - r1) / r0, rel=1e-12)
    table = c.table()
    assert "improvement vs passive (%)" in table and "improvement vs backstepping (%)" in table
    assert "start-up transient included" in c.table("with_transient")


def test_steady_state_window_converges_to_the_exact_frequency_domain_values(harmonic):
    """Simulation (time domain) against the transfer function (frequency domain)."""
    for name, run in harmonic.runs.items():
        exact = run.exact_steady_state_rms
        assert exact is not None
        for q in RIDE_QUANTITIES:
            if exact[q] < 1e-6 * harmonic.runs["passive"].rms()[q]:
                continue            # the delayed resonator: the body is at rest
            # 10 s window: 10.5 periods, so the window mean square differs slightly
            assert run.rms()[q] == pytest.approx(exact[q], rel=5e-3), (name, q)


def test_the_papers_harmonic_optimum_cancels_the_body(harmonic):
    """Facts of the paper reproduced: body at rest, +-0.0504 m and +-89.8 N (Section 5.1)."""
    delay, passive = harmonic.runs["delay"], harmonic.runs["passive"]
    assert delay.rms()["body_acceleration"] < 1e-4 * passive.rms()["body_acceleration"]
    assert delay.peak()["suspension_deflection"] == pytest.approx(0.05043, rel=2e-3)
    assert delay.peak()["tire_dynamic_load"] == pytest.approx(89.77, rel=1e-2)      # ours 89.0 N
    exact = delay.exact_steady_state_rms["tire_dynamic_load"] * math.sqrt(2.0)
    assert delay.peak()["tire_dynamic_load"] == pytest.approx(exact, rel=2e-3)
    assert passive.peak()["suspension_deflection"] == pytest.approx(0.08752, rel=1e-3)
    assert passive.peak()["tire_dynamic_load"] == pytest.approx(1671, rel=1e-3)
    # the start-up transient raises the delayed loop's acceleration RMS far above zero
    assert delay.rms("with_transient")["passenger_acceleration"] > 0.1


def test_unstable_controller_is_reported_not_simulated():
    c = compare(MODEL, controllers=[DelayedFeedbackController(g=5e5, tau=0.05), Skyhook(c_sky=2000.0)],
                road=HarmonicRoad(), duration=4.0, settle=2.0)
    assert list(c.runs) == ["passive", "delay", "skyhook"]      # the reference is added
    bad = c.runs["delay"]
    assert not bad.stable and bad.result is None and not bad.stability.stable
    assert c.improvement("passive")["delay"] is None
    assert c.improvement("passive")["skyhook"] is not None
    assert c.improvement("backstepping") is None
    assert not c.stable
    d = c.to_dict()
    assert d["controllers"]["delay"]["rms"] is None and d["controllers"]["delay"]["stable"] is False
    assert d["improvement_vs_backstepping_percent"] is None
    assert "unstable" in c.table()


def test_random_comparison_and_nonlinear_controllers():
    road = RandomRoad.paper(seed=5, n_intervals=60)
    c = compare(MODEL, controllers={"bs": Backstepping(), "semi": Skyhook(semi_active=True), "lqr": LQR(),
                                    "sat": LQR(force_limit=20.0)},
                road=road, duration=8.0, settle=2.0)
    assert c.runs["semi"].exact_steady_state_rms is None and c.runs["sat"].exact_steady_state_rms is None
    exact = steady_state_rms(LQR(), MODEL, road)
    assert c.runs["lqr"].exact_steady_state_rms == pytest.approx(exact)
    f = c.runs["sat"].result.actuator_force
    assert np.max(np.abs(f)) <= 20.0 * (1 + 1e-12)
    assert c.to_dict()["controllers"]["sat"]["actuator_force"]["peak"] == pytest.approx(20.0, rel=1e-9)


def test_comparison_input_errors():
    with pytest.raises(ParameterError, match="settle = 5.0"):
        compare(MODEL, controllers=[Passive()], road=HarmonicRoad(), duration=5.0, settle=5.0)
    with pytest.raises(ParameterError, match="g and tau are not allowed"):
        compare_scenario("paper-harmonic", controllers=["lqr"], g=1.0)
    with pytest.raises(ParameterError, match="controller = 'nope'"):
        compare_scenario("paper-harmonic", controllers=["nope"])
    with pytest.raises(ParameterError, match="must be a Controller"):
        compare(MODEL, controllers=["passive"], road=HarmonicRoad(), duration=1.0, settle=0.5)


def test_comparison_plot(harmonic, tmp_path):
    path = tmp_path / "fig6.png"
    fig, axes = harmonic.plot(path, t_range=(0, 10))
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(axes) == 4 and len(axes[0].lines) == len(DEFAULT_CONTROLLERS)
    from tdsuspension.plotting import plot_improvements

    fig, ax = plot_improvements(harmonic, path=tmp_path / "bars.png")
    assert len(ax.patches) == 4 * (len(DEFAULT_CONTROLLERS) - 1)


def test_comparison_refuses_meaningless_windows_and_notes_transients():
    from tdsuspension.road import BumpRoad, ProfileRoad

    with pytest.raises(ParameterError, match=r"duration = 0.6 s is not allowed with the bump .* whole passage"):
        compare(MODEL, controllers=[Passive()], road=BumpRoad(), duration=0.6, settle=0.0)
    t = np.arange(0.0, 20.0005, 1e-3)
    profile = ProfileRoad(time=t, displacement_samples=0.05 * np.sin(6.6 * t))
    with pytest.raises(ParameterError, match=r"dt = 0.5 s is not allowed .* dt <= 0.151 s"):
        compare(MODEL, controllers=[Passive()], road=profile, duration=20.0, settle=10.0, dt=0.5)
    with pytest.raises(ParameterError, match=r"--settle = 12.0 s is not allowed with --duration = 12.0 s"):
        compare(MODEL, controllers=[Passive()], road=HarmonicRoad(), duration=12.0, settle=12.0,
                option_names={"settle": "--settle", "duration": "--duration"})
    early = compare(MODEL, controllers=[Passive()], road=HarmonicRoad(), duration=12.0, settle=1.0)
    assert early.unsettled == ("passive",) and "settle = 1 s" in early.notes["passive"][0]
    assert early.to_dict()["notes"] == {"passive": list(early.notes["passive"])}
    late = compare(MODEL, controllers=[Passive()], road=HarmonicRoad(), duration=12.0, settle=5.0)
    assert late.notes == {} and late.unsettled == ()


def test_the_scenario_comparisons_moved_to_the_paper_layer_and_warn_at_their_old_path():
    import tdsuspension.comparison as comparison
    import tdsuspension.paper.comparison as paper_comparison

    for name in ("compare_scenario", "compare_controllers"):
        with pytest.warns(DeprecationWarning, match=f"use tdsuspension.paper.comparison.{name}"):
            assert getattr(comparison, name) is getattr(paper_comparison, name)
        assert name not in comparison.__all__


def test_old_comparison_names_warn_and_give_the_same_comparison():
    from tdsuspension.comparison import compare_plant_controllers
    from tdsuspension.paper.comparison import compare_controllers
    from tdsuspension.models import load_model

    one = compare(MODEL, controllers=[Skyhook(c_sky=2000.0)], road=HarmonicRoad(), duration=4.0, settle=2.0)
    with pytest.warns(DeprecationWarning, match=r"compare_controllers is deprecated.*comparison\.compare"):
        old = compare_controllers([Skyhook(c_sky=2000.0)], road=HarmonicRoad(), duration=4.0, settle=2.0)
    assert old.to_dict() == one.to_dict()
    plant = load_model("quarter-car")
    new = compare(plant, controllers=[Skyhook(c_sky=2000.0)], road=HarmonicRoad(), duration=4.0, settle=2.0)
    with pytest.warns(DeprecationWarning, match=r"compare_plant_controllers is deprecated.*comparison\.compare"):
        old = compare_plant_controllers(plant, [Skyhook(c_sky=2000.0)], road=HarmonicRoad(), duration=4.0,
                                        settle=2.0)
    assert old.to_dict() == new.to_dict()


def test_compare_takes_a_plant_and_refuses_anything_else():
    from tdsuspension.models import load_model

    plant = load_model("half-car-seat")
    c = compare(plant, controllers=[Passive()], road=HarmonicRoad(), duration=4.0, settle=2.0)
    assert c.model is plant and c.to_dict()["model"] == "half-car-seat"
    assert c.quantities == tuple(plant.objective.to_dict())
    with pytest.raises(ParameterError, match="plant = 'half-car' is not allowed: must be a Plant; for the preset, "
                                             "tdsuspension.load_model"):
        compare("half-car", controllers=[Passive()], road=HarmonicRoad(), duration=4.0, settle=2.0)
