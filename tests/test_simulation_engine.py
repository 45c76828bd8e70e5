"""The one entry point: engines chosen by structure, one result with one flag family, the
old names as deprecated aliases, and the guards that every engine applies."""

import dataclasses
import tracemalloc

import numpy as np
import pytest

from tdsuspension import ParameterError, VehicleModel
from tdsuspension.models import half_car, seat_quarter_car
from tdsuspension.road import HarmonicRoad, MultisineRoad, Sinusoids
from tdsuspension.simulation import (ENGINES, STATUS, LoopStructure, SimulationResult, engine_for, simulate)

ROAD = MultisineRoad(Sinusoids(omega=[7.0, 19.0, 41.0], amplitude=[0.02, 0.006, 0.002], phase=[0.3, 1.1, 2.0]))
SPEED = 15.0


def test_the_engine_is_chosen_by_the_loops_structure_never_by_a_name():
    assert [e.name for e in ENGINES] == ["one-channel", "generic"]
    assert engine_for(LoopStructure(6, 1, 1, True)).name == "one-channel"
    assert engine_for(LoopStructure(6, 1, 1, False)).name == "generic"      # options by the plant's names
    assert engine_for(LoopStructure(8, 2, 2, True)).name == "generic"       # two channels
    assert engine_for(LoopStructure(6, 1, 1, True, batch_of_plants=True)).name == "generic"
    plant = half_car()
    renamed = dataclasses.replace(plant, name="seat-quarter-car")
    a = simulate(plant, ROAD, duration=0.3, dt=2e-3, speed=SPEED)
    b = simulate(renamed, ROAD, duration=0.3, dt=2e-3, speed=SPEED)
    for name in a.outputs:
        np.testing.assert_array_equal(a.outputs[name], b.outputs[name])


def test_a_vehicle_model_and_its_plant_give_the_same_run_by_two_engines():
    """The hand-unrolled one-channel engine (the adapter) and the generic engine (its plant)
    are independent kernels; they agree to rounding."""
    model = VehicleModel().with_feedback(g=3000.0, tau=0.05)
    fast = simulate(model, ROAD, duration=1.0, dt=2e-3)
    generic = simulate(model.plant, ROAD, duration=1.0, dt=2e-3, engine="generic")
    assert fast.actuator_force is not None and generic.actuator_force is None
    assert fast.channels == generic.channels == ("suspension",)
    for name in generic.outputs:
        scale = np.max(np.abs(generic.outputs[name]))
        np.testing.assert_allclose(fast.outputs[name], generic.outputs[name], rtol=0, atol=1e-10 * scale)
    np.testing.assert_array_equal(fast.gains, generic.gains)


def test_the_one_channel_engine_is_chosen_for_a_plain_plant_of_its_structure():
    """The structure chooses, not the adapter: the plain plant of one channel on six states
    and one contact runs the one-channel engine from its own matrices (the adapter's numbers,
    bit for bit); options by the plant's names the engine does not take go to the generic one."""
    from tdsuspension.simulation import PlantForceLaw

    model = VehicleModel().with_feedback(g=3000.0, tau=0.05)
    adapter = simulate(model, ROAD, duration=1.0, dt=2e-3, gains=[0.0, 3000.0])
    plain = simulate(model.plant, ROAD, duration=1.0, dt=2e-3, gains=[[0.0], [3000.0]])
    assert plain.actuator_force is not None
    np.testing.assert_array_equal(plain.states, adapter.states)
    for name in adapter.outputs:
        np.testing.assert_array_equal(plain.outputs[name], adapter.outputs[name])
    limited = simulate(model.plant, ROAD, duration=0.2, dt=2e-3,
                       force_law=PlantForceLaw(force_limits={"suspension": 500.0}))
    assert limited.actuator_force is None                                      # the generic engine
    with pytest.raises(ParameterError, match="engine = 'one-channel' is not allowed"):
        simulate(half_car(), ROAD, duration=0.1, engine="one-channel")


def test_one_flag_family_on_every_engine():
    """status 0 completed, 1 stopped by the safety net, 2 refused as unstable; success is 0."""
    model = VehicleModel()
    res = simulate(model, HarmonicRoad(), duration=1.0, gains=[0.0, 1.5e5], delays=[0.5, 0.046])
    assert res.status.tolist() == [0, 2] and res.success.tolist() == [True, False]
    assert res.message == f"1 of 2 {STATUS[0]}; 1 of 2 {STATUS[2]}"
    tiny = simulate(model, HarmonicRoad(), duration=1.0, divergence_limit=1e-6)
    assert tiny.status.tolist() == [1] and not tiny.success[0] and tiny.diverged[0]
    plant = half_car()
    gains = [[40000.0, -30000.0], [3e5, 3e5]]
    both = simulate(plant, ROAD, duration=0.3, dt=2e-3, speed=SPEED, gains=gains, delays=[[0.12, 0.0731]] * 2)
    assert both.status.tolist() == [0, 2] and both.success.tolist() == [True, False]
    record = both.to_dict()
    assert record["status"] == [0, 2] and record["success"] == [True, False] and record["message"] == both.message
    assert isinstance(both, SimulationResult) and isinstance(res, SimulationResult)
    with pytest.raises(ParameterError, match="result.g is not allowed for 2 channels"):
        both.g


def test_old_names_warn_and_give_the_same_numbers():
    import tdsuspension.simulation as simulation

    plant = half_car()
    new = simulate(plant, ROAD, duration=0.3, dt=2e-3, speed=SPEED)
    with pytest.warns(DeprecationWarning, match="use tdsuspension.simulation.simulate"):
        old = simulation.simulate_plant(plant, ROAD, duration=0.3, dt=2e-3, speed=SPEED)
    for name in new.outputs:
        np.testing.assert_array_equal(old.outputs[name], new.outputs[name])
    with pytest.warns(DeprecationWarning, match="tdsuspension.simulation.result.SimulationResult"):
        assert simulation.PlantSimulationResult is SimulationResult
    model = VehicleModel()
    new = simulate(model, HarmonicRoad(), duration=0.5, gains=[0.0, 3000.0], delays=0.5)
    with pytest.warns(DeprecationWarning, match=r"gains=\.\.\."):
        old = simulate(model, HarmonicRoad(), duration=0.5, g=[0.0, 3000.0], tau=0.5)
    np.testing.assert_array_equal(old.states, new.states)
    np.testing.assert_array_equal(old.actuator_force, new.actuator_force)


def test_options_of_the_other_form_are_refused_in_one_line():
    from tdsuspension.simulation import ForceLaw, PlantHistory

    with pytest.raises(ParameterError, match="force_law = .* must be a PlantForceLaw"):
        simulate(half_car(), ROAD, duration=0.1, force_law=ForceLaw())
    with pytest.raises(ParameterError, match="history = .*"):
        simulate(VehicleModel(), ROAD, duration=0.1, force_law=ForceLaw(), history=PlantHistory.rest())
    with pytest.raises(ParameterError, match="kernel = 'paper' is not allowed"):
        simulate(half_car(), ROAD, duration=0.1, kernel="paper")
    with pytest.raises(ParameterError, match="plant = 'half-car' is not allowed: must be a Plant"):
        simulate("half-car", ROAD, duration=0.1)


@pytest.mark.parametrize("check", [False, True], ids=["unscreened", "screened"])
@pytest.mark.parametrize("make", [half_car, seat_quarter_car, VehicleModel], ids=["plant", "seat", "adapter"])
def test_a_run_too_large_is_refused_before_it_allocates(make, check):
    """500 particles for 100 s at 1 ms would need several GiB: every engine refuses it, naming
    the particles and the samples, before any large array exists (and before the stability
    analysis of its particles)."""
    plant = make()
    k = 1 if isinstance(plant, VehicleModel) else len(plant.channels)
    gains = np.zeros((500, k))
    tracemalloc.start()
    try:
        with pytest.raises(ParameterError, match=r"500 particle\(s\) x 100001 samples \(duration = 100.0 s") as info:
            simulate(plant, HarmonicRoad(), duration=100.0, dt=1e-3, gains=gains, delays=gains,
                     check_stability=check)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert "GiB" in str(info.value) and "save_every" in str(info.value)
    assert peak < 64 * 2**20


def test_the_plant_figure_is_the_one_time_history_figure():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from tdsuspension.plotting import plot_plant_time_histories, plot_time_histories

    res = simulate(half_car(), ROAD, duration=0.3, dt=2e-3, speed=SPEED)
    shown = ["body_acceleration", "front_force"]
    with pytest.warns(DeprecationWarning, match="use tdsuspension.plotting.plot_time_histories"):
        old, old_axes = plot_plant_time_histories([("passive", res)], outputs=shown)
    new, axes = plot_time_histories([("passive", res)], quantities=shown, titles={}, panel_height=1.9)
    assert [a.get_title(loc="left") for a in old_axes] == [a.get_title(loc="left") for a in axes] \
        == ["body acceleration", "front force"]
    np.testing.assert_array_equal(axes[0].lines[0].get_ydata(), res.outputs["body_acceleration"][0])
    paper, paper_axes = plot_time_histories([("passive", simulate(VehicleModel(), HarmonicRoad(), duration=0.3))])
    assert paper_axes[0].get_title(loc="left") == "(a) passenger vertical acceleration"
    for fig in (old, new, paper):
        plt.close(fig)


def test_a_plant_of_the_one_channel_structure_that_is_not_the_papers_runs_the_fast_engine():
    """Another six-state, one-channel, one-contact plant (a sensor the paper never uses) runs
    the one-channel engine from its matrices, screened by the generic stability screen, and
    agrees with the independent generic engine to rounding; an unstable loop is refused by both."""
    from tdsuspension.plant import Channel

    seat = seat_quarter_car()
    plant = dataclasses.replace(seat, channels=(Channel(name="suspension", actuator="suspension",
                                                        sensor="passenger.velocity - 0.5 * body.displacement"),))
    gains, delays = [[0.0], [800.0], [3e6]], [[0.0], [0.03], [0.2]]
    fast = simulate(plant, ROAD, duration=1.0, dt=2e-3, gains=gains, delays=delays)
    generic = simulate(plant, ROAD, duration=1.0, dt=2e-3, gains=gains, delays=delays, engine="generic")
    assert fast.actuator_force is not None and generic.actuator_force is None
    np.testing.assert_array_equal(fast.simulated, generic.simulated)
    assert fast.simulated.tolist() == [True, True, False]
    for name in generic.outputs:
        scale = np.max(np.abs(generic.outputs[name]))
        np.testing.assert_allclose(fast.outputs[name], generic.outputs[name], rtol=0, atol=1e-10 * scale)
