"""The closed-loop transfer function of any plant, against a first-order state-space
solution and against decoupled quarter cars."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from plant_helpers import axle_quarter_car, with_unit_dynamic_index

from tdsuspension.errors import ParameterError
from tdsuspension.frequency import transfer_function
from tdsuspension.models import full_car, half_car
from tdsuspension.plant import Damper


def _state_space_response(plant, omega, speed):
    """(s I - A - sum_j A_j e^{-s tau_j}) X = (E + s E_dot) u, outputs C_y X + D_y f + F_y u."""
    m = plant.matrices
    delays = plant.contact_delays(speed)
    out = []
    for w in omega:
        s = 1j * w
        u = np.exp(-s * delays)
        a = m.A + sum(a_j * np.exp(-s * ch.delay) for a_j, ch in zip(plant.delayed_matrices(), plant.channels))
        x = np.linalg.solve(s * np.eye(len(m.A)) - a, (m.E + s * m.E_dot) @ u)
        f = np.zeros(len(plant.actuators), dtype=complex)
        for j, ch in enumerate(plant.channels):
            f[plant.actuator_names.index(ch.actuator)] += ch.gain * np.exp(-s * ch.delay) * (m.sensors[j] @ x)
        out.append(m.C_y @ x + m.D_y @ f + (m.F_y + s * m.G_y) @ u)
    return np.array(out).T


@pytest.mark.parametrize("make", [half_car, full_car])
def test_second_order_response_equals_the_state_space_solution(make):
    plant = make()
    for j, name in enumerate(plant.channel_names):
        plant = plant.with_channel(name, gain=3000.0 * (-1) ** j, delay=0.02 * (j + 1))
    tyre = Damper(name="ct", between=(plant.contacts[0].node, "road"), damping=150.0)
    plant = dataclasses.replace(plant, dampers=plant.dampers + (tyre,), outputs=None, objective=None)
    omega = np.array([0.5, 3.0, 9.0, 40.0, 200.0])
    ours = transfer_function(plant, omega, speed=15.0)
    theirs = _state_space_response(plant, omega, 15.0)
    for i, name in enumerate(plant.output_names):
        np.testing.assert_allclose(ours[name], theirs[i], rtol=1e-9, atol=1e-12 * np.abs(theirs[i]).max())


def test_half_car_with_unit_dynamic_index_responds_as_its_front_quarter_car():
    hc = with_unit_dynamic_index(half_car())
    qc = axle_quarter_car(hc, "front")
    omega = np.geomspace(0.3, 300, 50)
    ours = transfer_function(hc, omega, outputs=["front_corner_acceleration"], speed=12.0)
    theirs = transfer_function(qc, omega, outputs=["body_acceleration"])
    np.testing.assert_allclose(ours["front_corner_acceleration"], theirs["body_acceleration"], rtol=1e-9)


def test_a_batch_of_gains_equals_one_call_per_gain():
    hc = half_car()
    omega = np.array([1.0, 7.0, 70.0])
    gains = np.array([[1000.0, -2000.0], [5000.0, 0.0]])
    delays = np.array([[0.05, 0.1], [0.2, 0.0]])
    batch = transfer_function(hc, omega, gains=gains, delays=delays, outputs=["body_acceleration"])
    for k in range(2):
        one = hc.with_channel("front", gain=gains[k, 0], delay=delays[k, 0]).with_channel(
            "rear", gain=gains[k, 1], delay=delays[k, 1])
        np.testing.assert_allclose(batch["body_acceleration"][k],
                                   transfer_function(one, omega, outputs=["body_acceleration"])[
                                       "body_acceleration"], rtol=1e-13)


def test_bad_arguments():
    with pytest.raises(ParameterError, match="plant = None is not allowed"):
        transfer_function(None, [1.0])
    with pytest.raises(ParameterError, match="last axis"):
        transfer_function(half_car(), [1.0], gains=[1.0])
    with pytest.raises(ParameterError, match="track = 'left'"):
        transfer_function(half_car(), [1.0], track="left")


def _with_delays(plant):
    for j, name in enumerate(plant.channel_names):
        plant = plant.with_channel(name, gain=2500.0 * (-1) ** j, delay=0.03 * (j + 1))
    return plant


def test_instantaneous_state_feedback_equals_the_closed_state_space_solution():
    # first-order form with f = K_x X + K_r r: (s I - A - B_x K_x) X = (E + s E_dot + B_x K_r) u
    plant = _with_delays(half_car())
    m = plant.matrices
    rng = np.random.default_rng(12)
    k_x = rng.normal(scale=[[300.0] * 4 + [3000.0] * 4], size=(2, 8))
    k_r = rng.normal(scale=500.0, size=(2, 2))
    omega = np.geomspace(0.5, 150.0, 23)
    h = transfer_function(plant, omega, state_gain=k_x, road_gain=k_r, speed=15.0)
    delays = plant.contact_delays(15.0)
    for i, w in enumerate(omega):
        s = 1j * w
        u = np.exp(-s * delays)
        a = m.A + m.B_x @ k_x + sum(a_j * np.exp(-s * ch.delay)
                                     for a_j, ch in zip(plant.delayed_matrices(), plant.channels))
        x = np.linalg.solve(s * np.eye(8) - a, (m.E + s * m.E_dot + m.B_x @ k_r) @ u)
        f = k_x @ x + k_r @ u
        for j, ch in enumerate(plant.channels):
            f[plant.actuator_names.index(ch.actuator)] += ch.gain * np.exp(-s * ch.delay) * (m.sensors[j] @ x)
        y = m.C_y @ x + m.D_y @ f + (m.F_y + s * m.G_y) @ u
        got = np.array([h[name][i] for name in plant.output_names])
        np.testing.assert_allclose(got, y, rtol=1e-9, atol=1e-12 * np.max(np.abs(y)))


def test_state_feedback_of_the_wrong_shape_is_refused():
    with pytest.raises(ParameterError, match=r"state_gain has shape \(3,\).*\(2, 8\)"):
        transfer_function(half_car(), [1.0], state_gain=[1.0, 2.0, 3.0])
    with pytest.raises(ParameterError, match=r"road_gain has shape \(3,\).*\(2, 2\)"):
        transfer_function(half_car(), [1.0], road_gain=[1.0, 2.0, 3.0])


@pytest.mark.parametrize("channel", ["front", "rear"])
def test_channel_responses_give_the_direct_solve_for_any_gain_and_delay(channel):
    # Sherman-Morrison on one channel (the other open) against the full solve per (g, tau)
    from tdsuspension.frequency import channel_responses

    plant = half_car()
    other = next(n for n in plant.channel_names if n != channel)
    plant = plant.with_channel(other, gain=0.0, delay=0.0)
    omega = np.geomspace(0.3, 120.0, 31)
    parts = channel_responses(plant, omega, channel=channel, speed=12.0)
    g = np.array([-4000.0, 1500.0, 9000.0])
    tau = np.array([0.01, 0.2, 0.05])
    closed = parts.closed_loop(g, tau)
    j = plant.channel_names.index(channel)
    gains = np.zeros((3, 2))
    gains[:, j] = g
    delays = np.zeros((3, 2))
    delays[:, j] = tau
    direct = transfer_function(plant, omega, gains=gains, delays=delays, speed=12.0)
    for name in plant.output_names:
        np.testing.assert_allclose(closed[name], direct[name], rtol=1e-9,
                                   atol=1e-12 * np.max(np.abs(direct[name])))


def test_channel_responses_need_a_named_channel_when_there_are_several():
    from tdsuspension.frequency import channel_responses

    with pytest.raises(ParameterError, match="channel = None .* 2 delayed channels: name one of front, rear"):
        channel_responses(half_car(), [1.0])
    with pytest.raises(ParameterError, match="channel = 'middle'"):
        channel_responses(half_car(), [1.0], channel="middle")


def test_line_steady_state_equals_a_time_integration_of_the_passive_quarter_car():
    # scipy's lsim of the first-order system, after the transient, against the phasor sum
    from scipy.signal import StateSpace, lsim

    from tdsuspension.frequency import line_steady_state
    from tdsuspension.models import load_model

    plant = load_model("quarter-car")
    m = plant.matrices
    amplitude, phase, omega = np.array([0.01, 0.004]), np.array([0.3, -1.1]), np.array([7.0, 55.0])
    t = np.arange(0.0, 25.0, 2.5e-4)
    road = np.sum(amplitude[:, None] * np.sin(np.multiply.outer(omega, t) + phase[:, None]), axis=0)
    i = plant.output_names.index("suspension_deflection")
    system = StateSpace(m.A, m.E, m.C_y[i:i + 1], m.F_y[i:i + 1])
    _, y, _ = lsim(system, road, t)
    h = transfer_function(plant, omega, outputs=["suspension_deflection"])
    late = t > 15.0
    exact = line_steady_state(h, amplitude, phase, omega, t[late])["suspension_deflection"]
    # the first-order hold's error is about (omega dt)^2 / 12 of the signal
    np.testing.assert_allclose(exact, y[late], atol=5e-5 * np.max(np.abs(y[late])))
