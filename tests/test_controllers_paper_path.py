"""The controllers on the paper's model without reading tdsuspension.paper: the VehicleModel
through its plant, Table 1 as the preset built generically, and the deprecated paths to the
paper's closed-loop VehicleModel and simulator (tdsuspension.paper.controllers)."""

import dataclasses

import numpy as np
import pytest

from tdsuspension.controllers import ChannelFeedback, DelayedFeedbackController, Passive, Skyhook
from tdsuspension.controllers.vehicle import ChannelSetting
from tdsuspension.errors import ParameterError
from tdsuspension.models import load_model
from tdsuspension.paper.parameters import VehicleParameters
from tdsuspension.paper.vehicle import DelayedFeedback, VehicleModel
from tdsuspension.road import HarmonicRoad

DELAY = DelayedFeedbackController(g=18815.1535, tau=0.868044)


def test_the_closed_loop_vehicle_model_moved_to_the_paper_and_the_old_method_warns():
    from tdsuspension.paper.controllers import closed_loop_model

    expected = VehicleModel(feedback=DelayedFeedback(g=18815.1535, tau=0.868044))
    assert closed_loop_model(DELAY) == expected
    with pytest.warns(DeprecationWarning, match="tdsuspension.paper.controllers.closed_loop_model"):
        assert DELAY.closed_loop_model(VehicleParameters(m_s=300.0)) == dataclasses.replace(
            expected, parameters=VehicleParameters(m_s=300.0))
    with pytest.warns(DeprecationWarning, match="tdsuspension.paper.controllers._vehicle"):
        from tdsuspension.controllers import _vehicle
    assert _vehicle(None) == VehicleModel()


def test_the_table_1_default_of_simulate_warns_and_runs_the_paper_simulator():
    road = HarmonicRoad()
    on_model = DELAY.simulate(VehicleModel(), road, duration=2.0)
    with pytest.warns(DeprecationWarning, match="tdsuspension.paper.controllers.simulate"):
        default = DELAY.simulate(None, road, duration=2.0)
    np.testing.assert_array_equal(default.states, on_model.states)
    with pytest.warns(DeprecationWarning, match="tdsuspension.paper.controllers.simulator"):
        assert DELAY.simulator(VehicleParameters(), road, duration=1.0).model == VehicleModel(
            feedback=DelayedFeedback(g=18815.1535, tau=0.868044))


@pytest.mark.parametrize("controller", [DELAY, Skyhook(c_sky=3000.0, force_limit=300.0),
                                        Skyhook(c_sky=2000.0, semi_active=True), Passive()])
def test_simulate_on_the_preset_plant_agrees_with_the_paper_simulator(controller):
    """Two engines: the generic lane kernel on the preset's plant and the one-channel
    simulator on the paper's VehicleModel."""
    road = HarmonicRoad()
    paper = controller.simulate(VehicleModel(), road, duration=3.0)
    plant = controller.simulate(load_model("seat-quarter-car"), road, duration=3.0)
    scale = np.max(np.abs(paper.states))
    np.testing.assert_allclose(plant.states, paper.states, rtol=0, atol=1e-12 * scale)
    for name, values in paper.outputs.items():
        np.testing.assert_allclose(plant.outputs[name], values, rtol=0, atol=1e-12 * np.max(np.abs(values)))


def test_simulate_runs_on_any_plant_and_refuses_an_unstable_loop():
    half = load_model("half-car")
    result = Skyhook(c_sky=2500.0).simulate(half, HarmonicRoad(), duration=1.0)
    assert bool(result.stable[0]) and result.states.shape[-1] == 2 * half.n_dof
    from tdsuspension.errors import StabilityError

    with pytest.raises(StabilityError, match="not asymptotically stable"):
        DelayedFeedbackController(g=1.5e5, tau=0.046).simulate(load_model("seat-quarter-car"), HarmonicRoad(),
                                                                duration=1.0)


def test_the_stability_on_the_paper_model_is_the_same_for_every_way_of_naming_it():
    reference = DELAY.stability(None).to_dict()
    assert DELAY.stability(VehicleModel()).to_dict() == reference
    assert DELAY.stability(VehicleParameters()).to_dict() == reference
    assert reference["stable"] and reference["classification"] == "delay-independent stable"


def test_a_law_without_a_channel_on_the_paper_model_and_a_bad_channel_are_refused_in_one_line():
    law = ChannelFeedback(channels=(("suspension", 1e3, 0.1),))
    for call in (lambda: law.stability(VehicleModel()), lambda: law.simulate(VehicleModel(), HarmonicRoad(),
                                                                             duration=1.0)):
        with pytest.raises(ParameterError, match="with channels is not allowed on the paper's VehicleModel"):
            call()
    with pytest.raises(ParameterError, match="sensor = 'knee'") as info:
        ChannelSetting(sensor="knee")
    assert "\n" not in str(info.value)
    with pytest.raises(ParameterError, match="model 'half-car' is not allowed here"):
        DELAY.stable_swarm([1e3], [0.1], model=load_model("half-car"))
