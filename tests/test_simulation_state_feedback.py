"""The plant simulator with an instantaneous state feedback ``f = K_x X + K_r r`` on the
plant's actuators (what skyhook and LQR are on any plant), against the same vehicle with
the feedback built into its elements, and against the frequency-domain steady state."""

import math

import numpy as np
import pytest

from tdsuspension import ParameterError
from tdsuspension.frequency import plant_transfer_function
from tdsuspension.models import quarter_car
from tdsuspension.road import HarmonicRoad
from tdsuspension.simulation import PlantForceLaw, simulate

ROAD = HarmonicRoad(amplitude=0.05, omega=6.6)


def _gain(plant, *, damping=0.0, stiffness=0.0):
    """``f = c (v_body - v_wheel) + k (x_body - x_wheel)`` on the actuator between body and
    wheel (+f on the wheel, -f on the body): a damper c and a spring k beside the suspension."""
    n = plant.n_dof
    k_x = np.zeros((len(plant.actuators), 2 * n))
    body, wheel = plant.dof_names.index("body"), plant.dof_names.index("wheel")
    k_x[0, [body, wheel]] = damping, -damping
    k_x[0, [n + body, n + wheel]] = stiffness, -stiffness
    return k_x


@pytest.mark.parametrize("hold", ["linear", "cubic"])
def test_a_state_feedback_equal_to_a_damper_and_a_spring_gives_the_stiffer_vehicle(hold):
    plant = quarter_car()
    k_x = _gain(plant, damping=700.0, stiffness=3000.0)
    with_feedback = simulate(plant, ROAD, duration=3.0, dt=2e-3, hold=hold,
                                   force_law=PlantForceLaw.from_gains(plant, state_gain=k_x))
    values = plant.parameters()
    built = plant.with_values({"c2": values["c2"] + 700.0, "k2": values["k2"] + 3000.0})
    reference = simulate(built, ROAD, duration=3.0, dt=2e-3, hold=hold)
    assert bool(with_feedback.stable[0]) and bool(with_feedback.simulated[0])
    for name in ("body_acceleration", "suspension_deflection", "tire_dynamic_load"):
        scale = np.max(np.abs(reference.outputs[name]))
        np.testing.assert_allclose(with_feedback.outputs[name], reference.outputs[name], rtol=0, atol=1e-11 * scale)
    # the actuator force is the feedback's: c (v_b - v_w) + k (x_b - x_w) from the states
    force = np.einsum("j,pnj->pn", k_x[0], with_feedback.states)
    np.testing.assert_allclose(with_feedback.outputs["actuator_force"], force, rtol=0,
                               atol=1e-12 * np.max(np.abs(force)))
    assert np.all(reference.outputs["actuator_force"] == 0.0)


def test_a_road_feed_forward_reaches_the_frequency_domain_steady_state():
    plant = quarter_car()
    k_x = _gain(plant, damping=2000.0)
    k_r = np.array([[-5000.0]] + [[0.0]] * (len(plant.actuators) - 1))
    period = 2 * math.pi / ROAD.omega
    result = simulate(plant, ROAD, duration=12.0, dt=1e-3,
                            force_law=PlantForceLaw.from_gains(plant, state_gain=k_x, road_gain=k_r))
    settle = 12.0 - 8 * period
    window = result.time >= settle
    h = plant_transfer_function(plant, [ROAD.omega], outputs=["body_acceleration", "actuator_force"],
                                state_gain=k_x, road_gain=k_r)
    for name in ("body_acceleration", "actuator_force"):
        simulated = np.sqrt(np.mean(result.outputs[name][0, window] ** 2))
        exact = ROAD.amplitude * abs(h[name][0]) / math.sqrt(2)
        assert simulated == pytest.approx(exact, rel=2e-4), name


def test_an_unstable_state_feedback_is_reported_and_not_simulated():
    plant = quarter_car()
    k_x = _gain(plant, damping=-5000.0)      # a negative damper: the body-wheel mode grows
    result = simulate(plant, ROAD, duration=1.0, dt=1e-3,
                            force_law=PlantForceLaw.from_gains(plant, state_gain=k_x))
    assert not bool(result.stable[0]) and not bool(result.simulated[0])
    assert result.stability_method == ("delay-free",)
    assert np.all(result.outputs["body_acceleration"] == 0.0)


@pytest.mark.parametrize("options, fragment", [
    ({"state_gain": np.zeros((1, 3))}, "state_gain of shape (1, 3) is not allowed"),
    ({"road_gain": np.zeros((1, 2))}, "road_gain of shape (1, 2) is not allowed"),
    ({"state_gain": "x"}, "state_gain"),
])
def test_bad_state_feedback_is_refused(options, fragment):
    plant = quarter_car()
    if isinstance(options.get("state_gain"), str) and options["state_gain"] == "K":
        options = {**options, "state_gain": _gain(plant, damping=100.0)}
    run = {k: options.pop(k) for k in ("gains", "delays") if k in options}
    with pytest.raises(ParameterError) as err:
        law = PlantForceLaw.from_gains(plant, **options)
        simulate(plant, ROAD, duration=0.5, dt=1e-3, force_law=law, **run)
    assert fragment in str(err.value)


def test_zero_feedback_is_the_plain_run():
    plant = quarter_car()
    plain = simulate(plant, ROAD, duration=1.0, dt=1e-3)
    zero = simulate(plant, ROAD, duration=1.0, dt=1e-3, force_law=PlantForceLaw.from_gains(
        plant, state_gain=np.zeros((1, 4)), road_gain=np.zeros((1, 1)), force_limits={"suspension": 50.0}))
    for name, y in plain.outputs.items():
        np.testing.assert_array_equal(zero.outputs[name], y)


def test_a_delayed_channel_beside_a_state_feedback_is_screened_and_run_as_the_stiffer_vehicle():
    """The screen decides the loop with both (the exact one-delay analysis of the loop with
    the feedback folded in): the stiffer vehicle's verdict and run, stable and unstable."""
    plant = quarter_car()
    k_x = _gain(plant, damping=700.0, stiffness=3000.0)
    values = plant.parameters()
    built = plant.with_values({"c2": values["c2"] + 700.0, "k2": values["k2"] + 3000.0})
    gains, delays = [[-2e5], [-2e5], [3000.0]], [[0.005], [0.05], [0.4]]
    law = PlantForceLaw.from_gains(plant, state_gain=k_x)
    with_feedback = simulate(plant, ROAD, duration=2.0, dt=1e-3, gains=gains, delays=delays, force_law=law)
    reference = simulate(built, ROAD, duration=2.0, dt=1e-3, gains=gains, delays=delays)
    assert with_feedback.stable.tolist() == reference.stable.tolist() == [True, False, True]
    assert with_feedback.stability_method == reference.stability_method == ("one delay",) * 3
    for name in ("body_acceleration", "suspension_deflection"):
        scale = np.max(np.abs(reference.outputs[name]))
        np.testing.assert_allclose(with_feedback.outputs[name], reference.outputs[name], rtol=0, atol=1e-10 * scale)
