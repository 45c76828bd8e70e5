"""One frequency response for every plant: the half car against a hand-assembled
``(M s^2 + C s + K)^-1`` solve, the paper's model through the same path, the old names
as deprecated aliases."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from tdsuspension import frequency_response
from tdsuspension.paper.vehicle import VehicleModel
from tdsuspension.frequency import harmonic_steady_state, transfer_function
from tdsuspension.errors import ParameterError
from tdsuspension.frequency import FrequencyResponse, find_peaks, point_accelerations
from tdsuspension.models import load_model

# Chen and Guo (2005), written out here from the paper's numbers, not read from the preset
A, B = 1.3, 1.5                       # m, front axle ahead of and rear axle behind the centre of mass
M_BODY, I_PITCH = 690.0, 1222.0
CORNERS = {"front": dict(x=A, m=40.0, k=18000.0, c=1000.0, kt=200000.0),
           "rear": dict(x=-B, m=45.0, k=22000.0, c=1000.0, kt=200000.0)}
GAINS = {"front": 3000.0, "rear": -2000.0}          # N/m on each wheel's displacement
DELAYS = {"front": 0.02, "rear": 0.05}             # s
SPEED = 15.0                                        # m/s


def _hand_solve(omega, *, gains=None, delays=None):
    """q = (z_front_wheel, z_rear_wheel, z_body, theta) per unit road at the front wheel,
    from Newton's law written by hand: corner height z_P = z - x_P theta, actuator +f on
    the wheel and -f on the corner, f = g e^{-s tau} z_wheel, the rear road ``(a + b) / V``
    behind the front one."""
    gains = gains or {"front": 0.0, "rear": 0.0}
    delays = delays or {"front": 0.0, "rear": 0.0}
    out = []
    for w in omega:
        s = 1j * w
        z = np.zeros((4, 4), dtype=complex)
        rhs = np.zeros(4, dtype=complex)
        z[2, 2] += M_BODY * s**2
        z[3, 3] += I_PITCH * s**2
        for i, (name, c) in enumerate(CORNERS.items()):
            road = np.exp(-s * (A + B) / SPEED) if name == "rear" else 1.0
            corner = np.array([0.0, 0.0, 1.0, -c["x"]])       # z_P as a row on q
            wheel = np.eye(4)[i]
            susp = (c["k"] + c["c"] * s) * np.outer(corner - wheel, corner - wheel)
            z += susp
            z[i, i] += c["m"] * s**2 + c["kt"]
            rhs[i] += c["kt"] * road
            force = gains[name] * np.exp(-s * delays[name])   # times z_wheel
            z -= force * np.outer(wheel - corner, wheel)      # generalized force (wheel - corner) f
        out.append(np.linalg.solve(z, rhs))
    return np.array(out)


def _half_car(gains=None, delays=None):
    plant = load_model("half-car")
    for name in (gains or {}):
        plant = plant.with_channel(name, gain=gains[name], delay=delays[name])
    return plant


@pytest.mark.parametrize("controlled", [False, True])
def test_half_car_frequency_response_equals_a_hand_assembled_solve(controlled):
    gains, delays = (GAINS, DELAYS) if controlled else (None, None)
    omega = np.geomspace(0.5, 200.0, 40)
    fr = frequency_response(_half_car(gains, delays), omega, speed=SPEED)
    assert isinstance(fr, FrequencyResponse)
    q = _hand_solve(omega, gains=gains, delays=delays)
    s2 = -(omega**2)
    accel = {"front_wheel": s2 * q[:, 0], "rear_wheel": s2 * q[:, 1], "body": s2 * q[:, 2],
             "front_corner": s2 * (q[:, 2] - A * q[:, 3]), "rear_corner": s2 * (q[:, 2] + B * q[:, 3])}
    for name, h in accel.items():
        np.testing.assert_allclose(fr.accelerations[name], h, rtol=1e-10)
        np.testing.assert_allclose(fr.magnitude(name), np.abs(h) / omega, rtol=1e-10)
    np.testing.assert_allclose(fr.responses["body_acceleration"], accel["body"], rtol=1e-10)
    np.testing.assert_allclose(fr.responses["body_pitch_acceleration"], s2 * q[:, 3], rtol=1e-10)
    np.testing.assert_allclose(fr.responses["front_suspension_deflection"], q[:, 2] - A * q[:, 3] - q[:, 0],
                               rtol=1e-10)
    road_rear = np.exp(-1j * omega * (A + B) / SPEED)
    np.testing.assert_allclose(np.abs(fr.responses["rear_tire_dynamic_load"]),
                               200000.0 * np.abs(q[:, 1] - road_rear), rtol=1e-10)
    if controlled:
        force = GAINS["front"] * np.exp(-1j * omega * DELAYS["front"]) * q[:, 0]
        np.testing.assert_allclose(fr.responses["front_force"], force, rtol=1e-10)


def test_half_car_transfer_function_and_harmonic_steady_state_take_the_plant():
    plant = _half_car(GAINS, DELAYS)
    omega = np.array([2.0, 9.0, 60.0])
    q = _hand_solve(omega, gains=GAINS, delays=DELAYS)
    h = transfer_function(plant, omega, outputs=["body_acceleration"], speed=SPEED)
    np.testing.assert_allclose(h["body_acceleration"], -(omega**2) * q[:, 2], rtol=1e-10)
    ss = harmonic_steady_state(plant, 9.0, 0.02, speed=SPEED)
    body = -(81.0) * q[1, 2]
    assert ss.amplitudes["body_acceleration"] == pytest.approx(0.02 * abs(body), rel=1e-10)
    assert ss.phases["body_acceleration"] == pytest.approx(np.angle(body), abs=1e-10)


def test_half_car_peaks_are_maxima_of_the_hand_solved_curve():
    fr = frequency_response(_half_car(), default_grid := np.geomspace(0.5, 200.0, 800), speed=SPEED)
    peaks = fr.peaks("body")
    assert peaks, "the half car's body has a resonance in 0.5 to 200 rad/s"
    for peak in peaks:
        w = peak.omega_rad_s
        near = np.array([w * (1 - 1e-5), w, w * (1 + 1e-5)])
        mag = np.abs(-(near**2) * _hand_solve(near)[:, 2]) / near
        assert mag[1] >= mag[0] and mag[1] >= mag[2]
        assert peak.magnitude == pytest.approx(mag[1], rel=1e-10)
    assert [p.to_dict() for p in find_peaks(_half_car(), "body", default_grid, fr.magnitude("body"),
                                            speed=SPEED)] == [p.to_dict() for p in peaks]


def test_a_vehicle_model_goes_through_the_plant_path():
    """The paper's model as an adapter: the same numbers as its plant, bit for bit, and the
    paper's H1 and H2 as aliases of its outputs."""
    model = VehicleModel().with_feedback(g=18815.1534673518, tau=0.868044394480619)
    omega = np.geomspace(0.5, 100.0, 200)
    via_model = frequency_response(model, omega)
    via_plant = frequency_response(model.plant, omega)
    for name in via_plant.responses:
        np.testing.assert_array_equal(via_model.responses[name], via_plant.responses[name])
    for name in via_plant.accelerations:
        np.testing.assert_array_equal(via_model.accelerations[name], via_plant.accelerations[name])
    assert via_model.aliases == {"H1": "passenger_acceleration", "H2": "body_acceleration"}
    np.testing.assert_allclose(via_model.magnitude("H1"), via_model.magnitude("passenger"), rtol=1e-12)
    np.testing.assert_allclose(via_model.magnitude("H2"), np.abs(via_model.responses["body_acceleration"]) / omega,
                               rtol=1e-12)
    d = via_model.to_dict()
    assert d["model"] == "seat-quarter-car" and set(d["peaks"]) == {"H1", "H2"}
    assert set(frequency_response(load_model("half-car"), omega).to_dict()["peaks"]) == {
        "front_wheel", "rear_wheel", "body", "front_corner", "rear_corner"}


def test_node_aliases_and_node_peaks_agree_with_the_output_aliases():
    """H1 read from the passenger node and from the passenger_acceleration output: two
    readings of one solve, equal to rounding; their peaks agree."""
    omega = np.geomspace(0.1, 200.0, 1500)
    by_output = frequency_response(VehicleModel(), omega)
    by_node = frequency_response(VehicleModel(), omega, outputs=(), aliases={"H1": "passenger"})
    assert by_node.responses == {}
    np.testing.assert_allclose(by_node.magnitude("H1"), by_output.magnitude("H1"), rtol=1e-13)
    (a,), (b,) = by_output.peaks("H1"), by_node.peaks("H1")
    assert a.magnitude == pytest.approx(b.magnitude, rel=1e-12)
    assert a.omega_rad_s == pytest.approx(b.omega_rad_s, rel=1e-7)


def test_point_accelerations_of_a_model_equal_those_of_its_plant():
    omega = np.array([1.0, 6.0, 30.0])
    model = VehicleModel()
    got = point_accelerations(model, omega)
    want = point_accelerations(model.plant, omega)
    assert list(got) == list(want)
    for name in got:
        np.testing.assert_array_equal(got[name], want[name])


def test_bad_names_and_grids_are_refused():
    plant = load_model("half-car")
    with pytest.raises(ParameterError, match="response = 'H1'"):
        frequency_response(plant, np.geomspace(1, 10, 5)).magnitude("H1")
    with pytest.raises(ParameterError, match="alias H3"):
        frequency_response(plant, np.geomspace(1, 10, 5), aliases={"H3": "nowhere"})
    with pytest.raises(ParameterError, match="omega has 2 values"):
        frequency_response(plant, [1.0, 2.0])
    with pytest.raises(ParameterError, match="plant = None is not allowed"):
        frequency_response(None)


def test_plot_delegates_to_the_plotting_module():
    import matplotlib

    matplotlib.use("Agg")
    fr = frequency_response(load_model("half-car"), np.geomspace(1.0, 100.0, 60))
    fig, axes = fr.plot(["body", "front_corner"])
    assert len(axes) == 2
    assert axes[0].lines[0].get_ydata() == pytest.approx(fr.magnitude("body"))
    _, default = fr.plot()
    assert len(default) == len(fr.accelerations)          # the headline: every node of the half car
    _, paper = frequency_response(VehicleModel(), np.geomspace(1.0, 100.0, 60)).plot()
    assert len(paper) == 2 and paper[1].lines[0].get_ydata() == pytest.approx(
        frequency_response(VehicleModel(), np.geomspace(1.0, 100.0, 60)).magnitude("H2"))


def test_the_old_names_warn_and_still_work():
    import tdsuspension.frequency as frequency

    plant = load_model("half-car")
    omega = np.geomspace(1.0, 100.0, 30)
    new = frequency_response(plant, omega, aliases={})
    with pytest.warns(DeprecationWarning, match="tdsuspension.frequency.frequency_response"):
        old = frequency.plant_frequency_response(plant, omega)
    assert isinstance(old, FrequencyResponse) and old.aliases == {}
    for name in new.accelerations:
        np.testing.assert_array_equal(old.accelerations[name], new.accelerations[name])
    with pytest.warns(DeprecationWarning, match="tdsuspension.frequency.transfer_function"):
        h = frequency.plant_transfer_function(plant, omega, outputs=["body_acceleration"])
    np.testing.assert_array_equal(h["body_acceleration"], new.responses["body_acceleration"])
    with pytest.warns(DeprecationWarning, match="tdsuspension.frequency.response.FrequencyResponse"):
        cls = frequency.PlantFrequencyResponse
    assert cls is FrequencyResponse
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        from tdsuspension.frequency import frequency_response as again  # noqa: F401 - no warning
