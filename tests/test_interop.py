"""python-control interoperability, tested against python-control itself."""

from __future__ import annotations

import sys

import control  # the test extra installs it: these tests must not skip
import numpy as np
import pytest

from tdsuspension.errors import ParameterError
from tdsuspension.frequency import transfer_function
from tdsuspension.interop import frequency_response_data, from_statespace, to_statespace
from tdsuspension.models import half_car, paper_channel, seat_quarter_car


def _road_response(export, omega, outputs):
    """control's frequency response from the contacts' road inputs, each delayed by its
    contact delay (the same profile on every track)."""
    sys_ = export.system
    resp = control.frequency_response(sys_, np.asarray(omega))
    h = resp.complex                                  # (outputs, inputs, w)
    total = np.zeros((len(outputs), len(omega)), dtype=complex)
    for node, delay in export.contact_delays.items():
        j = sys_.input_labels.index(f"road:{node}")
        factor = np.exp(-1j * np.asarray(omega) * delay)
        for k, name in enumerate(outputs):
            total[k] += h[sys_.output_labels.index(name), j] * factor
    return total


def test_passive_response_equals_control_frequency_response():
    plant = half_car()
    omega = np.geomspace(0.5, 300.0, 40)
    export = to_statespace(plant, speed=15.0)
    assert export.system.state_labels == list(plant.state_names)
    assert "force:front" in export.system.input_labels and "sensor:rear" in export.system.output_labels
    names = ["body_acceleration", "body_pitch_acceleration", "front_suspension_deflection", "rear_tire_dynamic_load"]
    theirs = _road_response(export, omega, names)
    ours = transfer_function(plant, omega, outputs=names, speed=15.0)
    for k, name in enumerate(names):
        np.testing.assert_allclose(ours[name], theirs[k], rtol=1e-9, atol=1e-12 * np.abs(theirs[k]).max())


def _pade_closed_loop(export, order: int, sections: int):
    """The delayed channel closed with a cascade of `sections` Pade approximants of
    e^{-s tau / sections}, each of `order`."""
    (ch,) = export.channels
    num, den = control.pade(ch.delay / sections, order)
    delay = control.tf(num, den)
    for _ in range(sections - 1):
        delay = delay * control.tf(num, den)
    k = control.ss(ch.gain * delay, inputs=[ch.sensor_output], outputs=[ch.actuator_input])
    return control.interconnect([export.system, k], inplist=["road:wheel"],
                                outlist=["passenger_acceleration", "body_acceleration"])


@pytest.mark.filterwarnings("ignore:Unused")
def test_pade_approximation_converges_to_the_exact_delayed_response():
    g, tau = 18815.1535, 0.868044
    plant = seat_quarter_car(channel=paper_channel(gain=g, delay=tau))
    export = to_statespace(plant)
    omega = np.array([2.0, 5.0, 12.0])
    exact = transfer_function(plant, omega, outputs=["passenger_acceleration"])["passenger_acceleration"]
    errors = []
    for sections in (2, 4, 8, 16):
        closed = _pade_closed_loop(export, 3, sections)
        approx = control.frequency_response(closed, omega).complex[0, 0]
        errors.append(float(np.max(np.abs(approx - exact) / np.abs(exact))))
    assert errors[0] > errors[1] > errors[2] > errors[3]
    assert errors[-1] < 1e-5                  # omega tau / sections well below the order
    short = seat_quarter_car(channel=paper_channel(gain=-2.0e4, delay=0.02))
    closed = _pade_closed_loop(to_statespace(short), 4, 1)
    h = transfer_function(short, omega, outputs=["body_acceleration"])["body_acceleration"]
    np.testing.assert_allclose(control.frequency_response(closed, omega).complex[1, 0], h, rtol=1e-8)


def test_frequency_response_data_holds_our_exact_response():
    plant = seat_quarter_car(channel=paper_channel(gain=18815.1535, delay=0.868044))
    omega = np.array([1.0, 6.6, 30.0])
    frd = frequency_response_data(plant, omega, outputs=["body_acceleration", "tire_dynamic_load"])
    assert isinstance(frd, control.FrequencyResponseData)
    assert frd.output_labels == ["body_acceleration", "tire_dynamic_load"]
    h = transfer_function(plant, omega, outputs=["tire_dynamic_load"])["tire_dynamic_load"]
    np.testing.assert_allclose(frd.complex[1, 0], h, rtol=1e-14)


@pytest.mark.filterwarnings("ignore:Unused")
def test_a_half_car_with_two_delayed_channels_through_pade_approximants():
    """Any plant through the same path: the half car's two delayed channels, each closed
    around the exported state space with a cascade of Pade approximants, and the road under
    the rear contact delayed by its exact factor, against frequency_response."""
    from tdsuspension import frequency_response

    plant = half_car().with_channel("front", gain=3000.0, delay=0.02).with_channel("rear", gain=-2000.0,
                                                                                     delay=0.05)
    export = to_statespace(plant, speed=15.0)
    omega = np.array([1.5, 8.0, 40.0])
    blocks = []
    for ch in export.channels:
        num, den = control.pade(ch.delay / 4, 5)
        delay = control.tf(num, den) ** 4
        blocks.append(control.ss(ch.gain * delay, inputs=[ch.sensor_output], outputs=[ch.actuator_input],
                                 name=f"delay_{ch.name}"))
    outputs = ["body_acceleration", "body_pitch_acceleration", "rear_tire_dynamic_load"]
    closed = control.interconnect([export.system, *blocks], inplist=["road:front_wheel", "road:rear_wheel"],
                                  outlist=outputs)
    h = control.frequency_response(closed, omega).complex
    fr = frequency_response(plant, omega, speed=15.0)
    for k, name in enumerate(outputs):
        approx = sum(h[k, j] * np.exp(-1j * omega * export.contact_delays[node])
                     for j, node in enumerate(["front_wheel", "rear_wheel"]))
        np.testing.assert_allclose(approx, fr.responses[name], rtol=1e-8)


def test_the_papers_model_is_exported_through_its_plant():
    from tdsuspension.paper.vehicle import VehicleModel

    model = VehicleModel().with_feedback(g=18815.1535, tau=0.868044)
    export = to_statespace(model)
    assert export.to_dict() == to_statespace(model.plant).to_dict()
    omega = np.array([1.0, 6.6])
    frd = frequency_response_data(model, omega, outputs=["body_acceleration"])
    h = transfer_function(model.plant, omega, outputs=["body_acceleration"])["body_acceleration"]
    np.testing.assert_array_equal(np.squeeze(frd.complex), h)


def test_import_says_why_not():
    sys_ = control.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]])
    with pytest.raises(ParameterError, match="does not determine the masses"):
        from_statespace(sys_)


def test_without_python_control_the_export_says_how_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "control", None)
    with pytest.raises(ParameterError, match=r"pip install 'tdsuspension\[control\]'"):
        to_statespace(half_car())
