"""Controllers on any vehicle: the plant API against the paper's controllers and independent
solutions (closed forms, the Lyapunov cost of the LQR loop)."""

from __future__ import annotations

import numpy as np
import pytest

from tdsuspension.controllers import (LQR, DelayedFeedbackController, Passive, Skyhook, StateFeedback,
                                      lqr_design)
from tdsuspension.errors import ParameterError
from tdsuspension.model import VehicleModel
from tdsuspension.models import load_model
from tdsuspension.paper.backstepping import Backstepping

OMEGA = np.geomspace(0.5, 150.0, 19)


@pytest.mark.parametrize("controller", [
    Passive(), Skyhook(c_sky=2500.0), LQR(), Backstepping(),
    StateFeedback(gain=(10.0, -300.0, 20.0, 400.0, 500.0, -600.0), road_feedforward=30.0),
    DelayedFeedbackController(g=18815.15, tau=0.868), DelayedFeedbackController(g=900.0, tau=0.05, sensor="body_velocity"),
], ids=lambda c: c.name)
def test_on_the_paper_preset_every_controller_is_the_paper_one(controller):
    plant = load_model("seat-quarter-car")
    paper = controller.transfer_function(VehicleModel(), OMEGA)
    generic = controller.plant_transfer_function(plant, OMEGA, outputs=list(paper))
    for name, h in paper.items():
        np.testing.assert_allclose(generic[name], h, rtol=1e-9, atol=1e-12 * np.max(np.abs(h)))
    assert controller.plant_stability(plant).stable == controller.stability().stable


def test_skyhook_on_the_quarter_car_equals_the_closed_form():
    # body: m_s s^2 X_s + (c2 s + k2)(X_s - X_u) = -c s X_s; wheel: ... + k3 (X_u - X_r) = +c s X_s
    plant = load_model("quarter-car")
    v = plant.parameters()
    m_s, m_u, k2, c2, k3, c = v["body"], v["wheel"], v["k2"], v["c2"], v["k3"], 3000.0
    s = 1j * OMEGA
    z2 = c2 * s + k2
    a11, a12 = m_s * s**2 + z2 + c * s, -z2
    a21, a22 = -z2 - c * s, m_u * s**2 + z2 + k3
    det = a11 * a22 - a12 * a21
    x_s, x_u = -a12 * k3 / det, a11 * k3 / det
    h = Skyhook(c_sky=c).plant_transfer_function(plant, OMEGA, outputs=["body_acceleration",
                                                                         "suspension_deflection"])
    np.testing.assert_allclose(h["body_acceleration"], s**2 * x_s, rtol=1e-10)
    np.testing.assert_allclose(h["suspension_deflection"], x_s - x_u, rtol=1e-9)


@pytest.mark.parametrize("model", ["quarter-car", "half-car", "full-car"])
def test_lqr_of_any_plant_has_the_riccati_matrix_as_its_closed_loop_cost(model):
    # the cost of the loop f = -K X from X0 is X0^T X X0 with X the closed-loop Lyapunov
    # solution; for the optimal K it equals P, and any other gain costs more
    from scipy.linalg import solve_continuous_lyapunov

    plant = load_model(model)
    weights = {name: 1.0 / (i + 1) for i, name in enumerate(plant.output_names) if "force" not in name}
    design = lqr_design(plant, output_weights=weights, force_weight=1e-6)
    a, b, q, n, r = design.A, design.B, design.Q, design.N, design.R

    def cost(k):
        closed = a - b @ k
        weight = q - n @ k - k.T @ n.T + k.T @ r @ k
        return solve_continuous_lyapunov(closed.T, -weight)

    np.testing.assert_allclose(cost(design.K), design.P, rtol=1e-7, atol=1e-9 * np.max(np.abs(design.P)))
    assert design.relative_residual() < 1e-10
    assert np.all(design.closed_loop_eigenvalues.real < 0)
    rng = np.random.default_rng(4)
    for _ in range(3):
        other = design.K * (1 + 0.01 * rng.standard_normal(design.K.shape))
        assert np.all(np.linalg.eigvals(a - b @ other).real < 0)
        excess = np.linalg.eigvalsh(cost(other) - design.P)
        assert excess.min() > -1e-8 * np.linalg.norm(design.P) and excess.max() > 0


def test_lqr_on_the_full_car_ignores_the_roll_a_symmetric_road_leaves_at_rest():
    design, actuated = LQR().plant_design(load_model("full-car"))
    assert len(actuated) == 4 and design.K.shape == (4, 14)
    assert LQR().plant_stability(load_model("full-car")).stable


def test_skyhook_acts_on_each_active_actuator_of_the_half_car():
    plant = load_model("half-car")
    k_x, k_r = Skyhook(c_sky=1000.0).plant_gains(plant)
    velocity = k_x[:, :plant.n_dof]
    body = plant.dof_names.index("body")
    assert velocity[:, body].tolist() == [1000.0, 1000.0] and not np.any(k_r)
    assert np.all(velocity[:, [plant.dof_names.index("front_wheel"), plant.dof_names.index("rear_wheel")]] == 0)


@pytest.mark.parametrize("controller, model, fragment", [
    (Backstepping(), "half-car", "controller 'backstepping' is not allowed on model 'half-car': it is derived "
                                 "for the paper's seat-quarter-car model only"),
    (DelayedFeedbackController(g=1.0, tau=0.1), "half-car", "it has 2 delayed channels"),
    (StateFeedback(gain=(0.0,) * 6), "quarter-car",
     "gain has 6 entries, which is not allowed on model 'quarter-car': must have 4"),
    (StateFeedback(gain=[[1.0, 2.0]]), "quarter-car", "gain has shape (1, 2)"),
    (StateFeedback(gain={"passenger_velocity": 1.0}), "quarter-car", "gain state 'passenger_velocity' is not allowed"),
    (StateFeedback(gain=(1.0,) * 8), "half-car", "its channels drive 2 actuators"),
])
def test_laws_not_defined_on_a_model_are_refused_in_one_line(controller, model, fragment):
    with pytest.raises(ParameterError) as info:
        controller.plant_transfer_function(load_model(model), OMEGA)
    assert fragment in str(info.value) and "\n" not in str(info.value)


def test_a_given_plant_state_feedback_equals_the_transfer_function_with_that_gain():
    from tdsuspension.frequency import plant_transfer_function

    plant = load_model("quarter-car")
    gain = [[50.0, -20.0, 3000.0, -1000.0]]
    h = StateFeedback(gain=gain).plant_transfer_function(plant, OMEGA)
    direct = plant_transfer_function(plant, OMEGA, state_gain=gain)
    for name in h:
        np.testing.assert_array_equal(h[name], direct[name])


def test_one_lqr_record_for_the_paper_and_any_plant():
    from tdsuspension.controllers import LQR, LQRDesign
    paper = LQR().design()
    plant = LQR().plant_design(load_model("half-car"))[0]
    assert isinstance(paper, LQRDesign) and isinstance(plant, LQRDesign)
    # the paper's one scalar force (1-D K and B) and a plant's actuators (2-D) both give the
    # Riccati residual, and both describe themselves
    for design in (paper, plant):
        assert design.relative_residual() < 1e-10
        d = design.to_dict()
        assert np.asarray(d["K"]).shape == design.K.shape and d["outputs"] == list(design.outputs)
    assert paper.outputs == ("passenger_acceleration", "body_acceleration", "suspension_deflection",
                             "tire_dynamic_load")


def test_the_stability_method_is_public_and_names_the_analysis():
    from tdsuspension.stability.plant_stability import METHODS, stability_method

    assert stability_method(load_model("seat-quarter-car")) == "one delay"
    half = load_model("half-car").with_channel("front", gain=-2e4, delay=0.02).with_channel(
        "rear", gain=-2e4, delay=0.04)
    assert stability_method(half) == "several delays"
    assert stability_method(half.with_channel("rear", delay=0.02)) == "equal delays"
    assert set(METHODS) == {"one delay", "equal delays", "several delays", "spectral"}


def test_plant_stability_decides_a_state_feedback_beside_every_delayed_channel():
    """A law with a skyhook per actuator and both delayed channels of the half car (equal
    and distinct delays, and a row where only the second channel is delayed): the verdict
    against the argument principle on the loop written out here."""
    import dataclasses

    from tdsuspension.stability import ChannelSystem, argument_principle_count

    @dataclasses.dataclass(frozen=True, kw_only=True)
    class SkyhookBesideChannels(StateFeedback):
        channel_gains: tuple = ()
        channel_delays: tuple = ()

        def closed_loop_plant(self, plant):
            return plant.with_channels(gains=self.channel_gains, delays=self.channel_delays)

    plant = load_model("half-car")
    k_x, _ = Skyhook(c_sky=2500.0).plant_gains(plant)
    m = plant.matrices
    n = plant.n_dof
    sensors = np.asarray(m.sensors)
    verdicts = []
    for gains, delays in (([3e4, -2e4], [0.05, 0.05]), ([-1e5, -1e5], [0.06, 0.06]), ([2e4, 1e4], [0.03, 0.07]),
                          ([-1.5e5, 4e4], [0.1, 0.02]), ([0.0, -2e5], [0.0, 0.02]), ([0.0, 1e5], [0.0, 0.12])):
        law = SkyhookBesideChannels(gain=k_x, channel_gains=tuple(gains), channel_delays=tuple(delays))
        verdict = law.plant_stability(plant)
        system = ChannelSystem(M=np.asarray(m.M), C=m.C - m.B @ k_x[:, :n], K=m.K - m.B @ k_x[:, n:],
                               b=m.B.T.copy(), d=sensors[:, n:], v=sensors[:, :n], gains=np.array(gains),
                               delays=np.array(delays), names=plant.channel_names)
        count = argument_principle_count(system).count
        assert count is not None and verdict.stable == (count == 0), (gains, delays, count, verdict.method)
        assert "delays" in verdict.method or "one delay" in verdict.method
        verdicts.append(verdict.stable)
    assert any(verdicts) and not all(verdicts)


def test_the_plant_force_law_puts_the_limit_and_the_device_around_each_actuators_whole_force():
    half = load_model("half-car")
    semi = Skyhook(c_sky=2000.0, semi_active=True, force_limit=150.0).plant_force_law(half)
    assert set(semi.dissipative_only) == {"front", "rear"}
    assert semi.force_limits == {"front": 150.0, "rear": 150.0}
    k_x, _ = Skyhook(c_sky=2000.0).plant_gains(half)
    for i, actuator in enumerate(half.actuator_names):
        row = {n: v for n, v in zip(half.state_names, k_x[i]) if v != 0.0}
        assert dict(semi.state_feedback[actuator]) == row and row
    assert LQR().plant_force_law(half).is_linear
    delay = DelayedFeedbackController(g=1000.0, tau=0.05, force_limit=80.0).plant_force_law(load_model("quarter-car"))
    assert delay.force_limits == {"suspension": 80.0} and not delay.has_feedback


def test_the_plant_force_law_refuses_a_limited_feedback_on_an_actuator_without_a_channel():
    import dataclasses

    half = load_model("half-car")
    front_only = dataclasses.replace(half, channels=tuple(c for c in half.channels if c.name == "front"))

    class BothAxles(Skyhook):
        def plant_gains(self, plant):
            k_x, k_r = Skyhook(c_sky=self.c_sky).plant_gains(half)
            return k_x, k_r

    with pytest.raises(ParameterError, match="actuator 'rear' drives no delayed channel"):
        BothAxles(c_sky=2000.0, force_limit=100.0).plant_force_law(front_only)
    assert BothAxles(c_sky=2000.0).plant_force_law(front_only).has_feedback


def test_lqr_on_a_plant_is_made_for_the_road_it_is_given():
    """The road an LQR is made for decides its weights on any plant, as on the paper's
    model: the half car's gains on the harmonic and on the random road differ, each is the
    design on that road, and without a road it is the paper-random one."""
    from tdsuspension.controllers import controller_for
    from tdsuspension.road import HarmonicRoad
    from tdsuspension.scenarios import get_scenario

    half = load_model("half-car")
    random_road, harmonic = get_scenario("paper-random").road, HarmonicRoad()
    on_random = controller_for("lqr", scenario="paper-random", road=random_road)
    on_harmonic = controller_for("lqr", scenario="paper-harmonic", road=harmonic)
    k_random, k_harmonic = on_random.plant_gains(half)[0], on_harmonic.plant_gains(half)[0]
    assert np.max(np.abs(k_harmonic - k_random)) > 0.1 * np.max(np.abs(k_random))
    for road, k in ((harmonic, k_harmonic), (random_road, k_random)):
        design, actuated = LQR().plant_design(half, road=road)
        np.testing.assert_array_equal(k[actuated], -design.K)
    np.testing.assert_array_equal(LQR().plant_gains(half)[0], k_random)
    assert on_harmonic.parameters()["design_road"] == harmonic.to_dict()


@pytest.mark.parametrize("scenario", ["paper-harmonic", "paper-random"])
def test_lqr_on_the_paper_preset_is_the_paper_path_for_each_road(scenario):
    from tdsuspension.controllers import controller_for
    from tdsuspension.scenarios import get_scenario

    plant, model = load_model("seat-quarter-car"), VehicleModel()
    lqr = controller_for("lqr", scenario=scenario, model=model, road=get_scenario(scenario).road)
    k_x, k_r = lqr.plant_gains(plant)
    a = plant.actuator_names.index(plant.channels[0].actuator)
    paper = lqr.state_gain(model)
    np.testing.assert_allclose(k_x[a], paper, rtol=1e-12, atol=1e-12 * np.max(np.abs(paper)))
    assert k_r[a, 0] == pytest.approx(lqr.road_gain(model), rel=1e-12)
    assert not np.any(np.delete(k_x, a, axis=0))


def test_the_lqr_record_on_another_plant_holds_the_weights_its_gain_is_made_of():
    """On the quarter car the LQR weighs the plant's own objective outputs, not the paper's
    four: the record (JSON and the one-line description) names those weights, and the gain
    it records is the Riccati solution of a quarter car written by hand with them."""
    from scipy.linalg import solve_continuous_are

    plant = load_model("quarter-car")
    lqr = LQR()
    record = lqr.plant_to_dict(plant)
    weights, force = record["parameters"]["output_weights"], record["parameters"]["force_weight"]
    assert set(weights) == {k for k, _ in plant.objective.weights} and set(force) == {"suspension"}
    assert "body_acceleration: " in lqr.describe(plant) and "passenger" not in lqr.describe(plant)
    assert lqr.plant_parameters(load_model("seat-quarter-car")) == lqr.parameters()
    v = plant.parameters()
    m_s, m_u, k2, c2, k3 = v["body"], v["wheel"], v["k2"], v["c2"], v["k3"]
    # X = [xdot_s, xdot_u, x_s, x_u]; the actuator pushes the wheel with +f and the body with -f
    a = np.array([[-c2 / m_s, c2 / m_s, -k2 / m_s, k2 / m_s],
                  [c2 / m_u, -c2 / m_u, k2 / m_u, -(k2 + k3) / m_u],
                  [1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]])
    b = np.array([[-1.0 / m_s], [1.0 / m_u], [0.0], [0.0]])
    cz = np.array([a[0], [0.0, 0.0, 1.0, -1.0], [0.0, 0.0, 0.0, k3]])
    dz = np.array([b[0, 0], 0.0, 0.0])
    w = np.diag([weights["body_acceleration"], weights["suspension_deflection"], weights["tire_dynamic_load"]])
    r = np.array([[dz @ w @ dz + force["suspension"]]])
    n = cz.T @ w @ dz[:, None]
    p = solve_continuous_are(a, b, cz.T @ w @ cz, r, s=n)
    k = np.linalg.solve(r, b.T @ p + n.T)
    gain = np.asarray(record["state_gain"])
    np.testing.assert_allclose(gain, -k, rtol=1e-7)     # f = -K X


def test_every_controller_describes_itself_on_a_plant():
    """describe(plant) is what compare and simulate --model print: every law takes the plant."""
    from tdsuspension.controllers import ChannelFeedback

    half = load_model("half-car")
    for controller in (Passive(), Skyhook(c_sky=2500.0), LQR(), ChannelFeedback(channels=(("front", 100.0, 0.01),)),
                       DelayedFeedbackController(g=900.0, tau=0.05)):
        assert controller.describe(half) == controller.describe(half).strip()
    assert "front_suspension_deflection: " in LQR().describe(half)


def test_the_old_names_of_the_one_state_feedback_and_lqr_design_warn_and_still_work():
    import tdsuspension.controllers as controllers
    from tdsuspension.controllers import LQRDesign

    with pytest.warns(DeprecationWarning, match="tdsuspension.controllers.PlantStateFeedback is deprecated.*StateFeedback"):
        old = controllers.PlantStateFeedback
    assert old is StateFeedback
    with pytest.warns(DeprecationWarning, match="PlantLQRDesign is deprecated"):
        assert controllers.PlantLQRDesign is LQRDesign
    plant = load_model("quarter-car")
    weights = {"body_acceleration": 1.0, "suspension_deflection": 1e4}
    with pytest.warns(DeprecationWarning, match="plant_lqr_design is deprecated.*lqr_design"):
        design = controllers.plant_lqr_design(plant, output_weights=weights, force_weight=1e-6)
    np.testing.assert_array_equal(design.K, lqr_design(plant, output_weights=weights, force_weight=1e-6).K)


def test_one_state_feedback_record_by_row_by_matrix_and_by_state_name_is_the_same_law():
    """The paper's 6-entry row, the same row as a (2, 6) matrix on the preset's actuators and
    the same gains by state name give one transfer function, that of the plant with the gain
    written into it (tdsuspension.frequency), and the paper's VehicleModel path agrees."""
    from tdsuspension.frequency import plant_transfer_function

    plant = load_model("seat-quarter-car")
    row = (10.0, -300.0, 20.0, 400.0, 500.0, -600.0)
    a = plant.actuator_names.index(plant.channels[0].actuator)
    matrix = np.zeros((len(plant.actuators), 6))
    matrix[a] = row
    r = np.zeros((len(plant.actuators), len(plant.contacts)))
    r[a] = 30.0
    laws = (StateFeedback(gain=row, road_feedforward=30.0), StateFeedback(gain=matrix, road_feedforward=r),
            StateFeedback(gain=dict(zip(plant.state_names, row)), road_feedforward=30.0))
    direct = plant_transfer_function(plant, OMEGA, state_gain=matrix, road_gain=r)
    for law in laws:
        h = law.plant_transfer_function(plant, OMEGA)
        for name in direct:
            np.testing.assert_allclose(h[name], direct[name], rtol=1e-12, atol=1e-14 * np.max(np.abs(direct[name])))
        assert law.state_gain().tolist() == list(row) and law.road_gain() == 30.0
        assert law.plant_stability(plant).stable == StateFeedback(gain=row, road_feedforward=30.0).stability().stable
    on_seat = StateFeedback(gain=np.ones((2, 6)))
    with pytest.raises(ParameterError, match="other than 'suspension'"):
        on_seat.state_gain()
    assert "gain = [[1, 1, 1, 1, 1, 1], [1, 1, 1, 1, 1, 1]]" in on_seat.describe()


def test_the_lqr_takes_its_four_weights_by_the_plants_structure_not_its_name():
    """The paper's preset renamed keeps the LQR's four weights (its objective weighs the
    four LQR outputs); a quarter car named like the paper's preset gets its own objective's
    weights; backstepping, derived for the seat model, is refused on the impostor in one
    line and accepted on the renamed preset."""
    import dataclasses

    paper = load_model("seat-quarter-car")
    renamed = dataclasses.replace(paper, name="my-car")
    impostor = dataclasses.replace(load_model("quarter-car"), name="seat-quarter-car")
    lqr = LQR()
    assert lqr.plant_parameters(renamed) == lqr.parameters()
    np.testing.assert_array_equal(lqr.plant_gains(renamed)[0], lqr.plant_gains(paper)[0])
    assert set(lqr.plant_parameters(impostor)["output_weights"]) == {k for k, _ in impostor.objective.weights}
    np.testing.assert_array_equal(lqr.plant_gains(impostor)[0], lqr.plant_gains(load_model("quarter-car"))[0])
    with pytest.raises(ParameterError) as info:
        Backstepping().plant_gains(impostor)
    assert "not allowed on model 'seat-quarter-car'" in str(info.value) and "\n" not in str(info.value)
    np.testing.assert_array_equal(Backstepping().plant_gains(renamed)[0], Backstepping().plant_gains(paper)[0])


def test_stability_transfer_function_and_to_dict_take_a_plant_too():
    """One name per analysis: on a Plant the controller's stability, transfer function and
    record are those of the plant methods (and on the paper's preset, the paper's)."""
    half = load_model("half-car")
    sky = Skyhook(c_sky=2500.0)
    h = sky.transfer_function(half, OMEGA)
    direct = sky.plant_transfer_function(half, OMEGA)
    assert set(h) == set(direct) and all(np.array_equal(h[k], direct[k]) for k in h)
    assert sky.stability(half).to_dict() == sky.plant_stability(half).to_dict()
    assert sky.to_dict(half) == sky.plant_to_dict(half)
    paper = load_model("seat-quarter-car")
    tf = sky.transfer_function(paper, OMEGA, outputs=["body_acceleration"])
    np.testing.assert_allclose(tf["body_acceleration"], sky.transfer_function(VehicleModel(), OMEGA)["body_acceleration"],
                               rtol=1e-9)


@pytest.mark.parametrize("model, driven", [("half-car", ["rear"]), ("half-car-seat", ["front", "rear"]),
                                           ("seat-quarter-car", ["suspension"])])
def test_an_lqr_driving_some_actuators_is_the_lqr_of_the_plant_built_with_only_those(model, driven):
    """lqr_design(actuators=...) holds the other actuators at zero force: the same design as
    on the plant assembled without them (its own B and D columns), and its Riccati residual."""
    import dataclasses

    plant = load_model(model)
    kept = tuple(a for a in plant.actuators if a.name in driven)
    sub = dataclasses.replace(plant, actuators=kept, channels=(), objective=None,
                              outputs=tuple(o for o in plant.outputs if o.quantity != "actuator_force"
                                            or o.of in driven))
    weights = {name: 1.0 / (i + 1) for i, name in enumerate(sub.output_names) if "force" not in name}
    design = lqr_design(plant, output_weights=weights, force_weight=1e-6, actuators=driven)
    alone = lqr_design(sub, output_weights=weights, force_weight=1e-6)
    assert design.K.shape == (len(driven), 2 * plant.n_dof) and design.outputs == alone.outputs
    np.testing.assert_allclose(design.K, alone.K, rtol=1e-9, atol=1e-12 * np.max(np.abs(alone.K)))
    np.testing.assert_allclose(design.P, alone.P, rtol=1e-9, atol=1e-12 * np.max(np.abs(alone.P)))
    assert design.relative_residual() < 1e-10
    with pytest.raises(ParameterError, match="actuators"):
        lqr_design(plant, output_weights=weights, force_weight=1e-6, actuators=["nowhere"])


def test_the_lqr_from_the_objective_takes_a_plant():
    """controller_for('lqr', model=plant): on the paper's preset the weights of its
    VehicleModel; on another plant the design road, whose weights its own objective gives."""
    from tdsuspension.controllers import controller_for
    from tdsuspension.scenarios import get_scenario

    road = get_scenario("paper-harmonic").road
    paper = LQR.from_objective(load_model("seat-quarter-car"), road)
    assert paper.output_weights == LQR.from_objective(VehicleModel(), road).output_weights
    assert paper.force_weight == pytest.approx(LQR.from_objective(VehicleModel(), road).force_weight, rel=1e-12)
    half = load_model("half-car")
    lqr = controller_for("lqr", scenario="paper-harmonic", model=half)
    assert lqr.design_road == road
    np.testing.assert_array_equal(lqr.plant_gains(half)[0], LQR(design_road=road).plant_gains(half)[0])
