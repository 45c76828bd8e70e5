import json
import math

import numpy as np
import pytest
from scipy.linalg import schur, solve_continuous_lyapunov

from tdsuspension import ParameterError, StabilityError, VehicleModel, VehicleParameters
from tdsuspension._json import dumps
from tdsuspension.controllers import (CONTROLLERS, LQR, TUNED_PARAMETERS,
                                      DelayedFeedbackController, Passive, Skyhook, StateFeedback,
                                      closed_loop_transfer_function, controller_for)
from tdsuspension.frequency import transfer_function
from tdsuspension.paper.backstepping import Backstepping
from tdsuspension.road import HarmonicRoad, RandomRoad
from tdsuspension.scenarios import PAPER_HARMONIC_OPTIMUM, PAPER_RANDOM_OPTIMUM, SCENARIOS
from tdsuspension.simulation import History
from tdsuspension.tuning import DEFAULT_STABILITY_MARGIN, steady_state_objective, tune

P = VehicleParameters()
MODEL = VehicleModel()
STATE = np.array([0.31, -0.42, 0.77, 0.012, -0.023, 0.017])   # [xdot_p, xdot_s, xdot_u, x_p, x_s, x_u]


def _hand_backstepping(x, ka, kb, kp, cw):
    """The backstepping force written out from its derivation (not from the gain vector)."""
    vp, vs, vu, xp, xs, xu = x
    f_passive = P.k1 * (xp - xs) + P.c1 * (vp - vs) + P.k2 * (xu - xs) + P.c2 * (vu - vs)
    z1 = xs
    z2 = vs + ka * z1
    return f_passive - cw * (vu - vs) + P.m_s * ka * vs + kp * z1 + kb * z2


def _active_controllers():
    return [DelayedFeedbackController(g=3000.0, tau=0.2), Backstepping(), Skyhook(),
            Skyhook(semi_active=True), LQR(), StateFeedback(gain=(10, 200, -30, 400, -500, 600),
                                                            road_feedforward=-100.0)]


# ------------------------------------------------------------------ laws by hand
def test_each_law_against_a_hand_computation():
    road_x = 0.013
    assert Passive().force(STATE).item() == 0.0
    delay = DelayedFeedbackController(g=18815.0, tau=0.8)
    assert delay.force(STATE, delayed_measurement=0.004).item() == pytest.approx(18815.0 * 0.004, rel=1e-15)
    bs = Backstepping(k_a=3.0, k_b=2500.0, k_p=40.0, wheel_damping=120.0)
    assert bs.force(STATE).item() == pytest.approx(_hand_backstepping(STATE, 3.0, 2500.0, 40.0, 120.0), rel=1e-12)
    assert Skyhook(c_sky=2500.0).force(STATE).item() == pytest.approx(2500.0 * -0.42, rel=1e-15)
    # clipped skyhook: xdot_s (xdot_s - xdot_u) = -0.42 * -1.19 > 0 -> the force is applied ...
    semi = Skyhook(c_sky=2500.0, semi_active=True)
    assert semi.force(STATE).item() == pytest.approx(2500.0 * -0.42, rel=1e-15)
    # ... and with xdot_u < xdot_s < 0 it is not (it would push energy in)
    other = STATE.copy()
    other[2] = -0.9
    assert semi.force(other).item() == 0.0
    assert Skyhook(c_sky=2500.0).force(other).item() == pytest.approx(-1050.0)
    lqr = LQR()
    K = lqr.design().K
    relative = STATE - road_x * np.array([0, 0, 0, 1, 1, 1])
    assert lqr.force(STATE, road_displacement=road_x).item() == pytest.approx(-K @ relative, rel=1e-12)
    absolute = LQR(road_relative=False)
    assert absolute.force(STATE, road_displacement=road_x).item() == pytest.approx(-K @ STATE, rel=1e-12)
    sf = StateFeedback(gain=(1, 2, 3, 4, 5, 6), road_feedforward=-7.0)
    assert sf.force(STATE, road_displacement=road_x).item() == pytest.approx(
        np.dot([1, 2, 3, 4, 5, 6], STATE) - 7.0 * road_x, rel=1e-14)


@pytest.mark.parametrize("controller", _active_controllers() + [Passive()], ids=lambda c: c.name)
def test_the_simulator_applies_the_law_at_the_first_node(controller):
    """The force of the simulator at t = 0 (state held constant before) is the hand value."""
    road = HarmonicRoad(phase=0.7)
    res = controller.simulate(MODEL, road, duration=0.01, history=History.constant(STATE))
    x_r0 = 0.05 * math.sin(0.7)
    expected = controller.force(STATE, road_displacement=x_r0, delayed_measurement=STATE[5])
    assert res.actuator_force[0, 0] == pytest.approx(float(expected), rel=1e-12, abs=1e-12)
    assert res.outputs["actuator_force"][0, 0] == pytest.approx(float(expected), rel=1e-12, abs=1e-12)


def test_backstepping_gain_vector_is_the_derived_law(rng):
    bs = Backstepping(k_a=2.0, k_b=800.0, k_p=1.0, wheel_damping=30.0)
    states = rng.normal(size=(20, 6))
    hand = np.array([_hand_backstepping(x, 2.0, 800.0, 1.0, 30.0) for x in states])
    np.testing.assert_allclose(states @ bs.state_gain(), hand, rtol=1e-12, atol=1e-9)


# ------------------------------------------------------------------ backstepping: Lyapunov
@pytest.mark.parametrize("wheel_damping", [0.0, 60.0])
def test_backstepping_lyapunov_function_decreases_without_road(wheel_damping):
    bs = Backstepping(k_a=2.0, k_b=3000.0, k_p=500.0, wheel_damping=wheel_damping)
    x0 = np.array([0.0, 0.3, -0.2, 0.02, 0.05, -0.01])
    res = bs.simulate(MODEL, HarmonicRoad(amplitude=0.0), duration=3.0, dt=1e-4, save_every=10,
                      history=History.constant(x0), check_stability=False)
    x = res.states[0]
    v = bs.lyapunov(x)
    rate = bs.lyapunov_rate(x)
    # the closed-form Vdot is the derivative of V along the simulated trajectory
    dv = np.gradient(v, res.time)
    scale = np.max(np.abs(rate))
    np.testing.assert_allclose(dv[5:-5], rate[5:-5], atol=2e-4 * scale)
    if wheel_damping == 0.0:
        assert np.all(np.diff(v) <= 1e-12 * v[0])       # monotone, whatever the wheel does
        assert np.all(rate <= 0)
        decay = v[-1] / v[0]
        assert decay < 1e-3
    else:
        assert v[-1] < 1e-2 * v[0]


def test_backstepping_without_wheel_damping_is_only_marginally_stable():
    """With c_w = 0 the loop is block triangular: body, seat on a fixed base, undamped wheel."""
    ka, kb, kp = 2.0, 3000.0, 500.0
    st = Backstepping(k_a=ka, k_b=kb, k_p=kp, wheel_damping=0.0).stability()
    assert not st.stable and st.method.startswith("eigenvalues")
    expected = np.concatenate([np.roots([P.m_s, P.m_s * ka + kb, kp + kb * ka]),
                               np.roots([P.m_p, P.c1, P.k1]),
                               [1j * math.sqrt(P.k3 / P.m_u), -1j * math.sqrt(P.k3 / P.m_u)]])
    a = MODEL.state_space.A + np.outer(MODEL.state_space.B, Backstepping(k_a=ka, k_b=kb, k_p=kp,
                                                                          wheel_damping=0.0).state_gain())
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(a)), np.sort_complex(expected), rtol=1e-9)
    assert abs(st.spectral_abscissa) < 1e-8
    with pytest.raises(StabilityError, match="backstepping"):
        Backstepping(k_a=ka, k_b=kb, k_p=kp, wheel_damping=0.0).simulate(MODEL, HarmonicRoad(), duration=1.0)
    assert Backstepping(k_a=ka, k_b=kb, k_p=kp, wheel_damping=50.0).stability().stable


# ------------------------------------------------------------------ LQR
def _hamiltonian_gain(design):
    """LQR gain from the stable invariant subspace of the Hamiltonian (independent of scipy's ARE)."""
    a, b, q, n, r = design.A, design.B[:, None], design.Q, design.N, design.R
    ri = np.linalg.inv(r)
    a_t = a - b @ ri @ n.T
    q_t = q - n @ ri @ n.T
    h = np.block([[a_t, -b @ ri @ b.T], [-q_t, -a_t.T]])
    t, z, sdim = schur(h, sort="lhp")
    assert sdim == 6
    u1, u2 = z[:6, :6], z[6:, :6]
    p = np.real(u2 @ np.linalg.inv(u1))
    return (ri @ (b.T @ p + n.T))[0], p


@pytest.mark.parametrize("lqr", [LQR(), LQR(output_weights=(1.0, 0.0, 1e4, 1e-6), force_weight=1e-7),
                                 LQR.from_objective(MODEL, HarmonicRoad())], ids=["default", "other", "harmonic"])
def test_lqr_riccati_residual_and_independent_solution(lqr):
    d = lqr.design()
    assert d.relative_residual() < 1e-10
    k_h, p_h = _hamiltonian_gain(d)
    np.testing.assert_allclose(d.K, k_h, rtol=1e-6, atol=1e-9 * np.max(np.abs(k_h)))
    np.testing.assert_allclose(d.P, p_h, rtol=1e-6, atol=1e-9 * np.max(np.abs(p_h)))
    assert np.all(d.closed_loop_eigenvalues.real < 0)
    assert lqr.stability().stable


def test_lqr_gain_minimises_its_quadratic_cost(rng):
    """x0^T P x0 is the cost of the optimal gain; perturbed gains cost more (Lyapunov equation)."""
    d = LQR().design()
    a, b = d.A, d.B[:, None]

    def cost(k, x0):
        acl = a - b @ k[None, :]
        weight = d.Q - d.N @ k[None, :] - k[:, None] @ d.N.T + k[:, None] * d.R[0, 0] @ k[None, :]
        x = solve_continuous_lyapunov(acl.T, -weight)
        return float(x0 @ x @ x0)

    x0 = np.array([0.1, 0.2, -0.3, 0.01, 0.02, -0.01])
    best = cost(d.K, x0)
    assert best == pytest.approx(float(x0 @ d.P @ x0), rel=1e-8)
    for _ in range(10):
        k = d.K * (1 + 0.05 * rng.normal(size=6))
        if np.all(np.linalg.eigvals(a - b @ k[None, :]).real < 0):
            assert cost(k, x0) > best


def test_lqr_defaults_are_the_objective_weights_on_the_paper_random_road():
    derived = LQR.from_objective(MODEL, SCENARIOS["paper-random"].road)
    np.testing.assert_allclose(LQR().output_weights, derived.output_weights, rtol=1e-9)
    assert LQR().force_weight == pytest.approx(1.0 / P.static_tire_load**2, rel=1e-12)


# ------------------------------------------------------------------ zero gains = passive
@pytest.mark.parametrize("controller", [DelayedFeedbackController(g=0.0, tau=0.5), Skyhook(c_sky=0.0),
                                        Skyhook(c_sky=0.0, semi_active=True), StateFeedback(),
                                        LQR(output_weights=(0, 0, 0, 0), force_weight=1.0)],
                         ids=lambda c: c.name)
def test_zero_gains_equal_passive(controller):
    road = RandomRoad.paper(seed=3, n_intervals=40)
    passive = Passive().simulate(MODEL, road, duration=3.0)
    res = controller.simulate(MODEL, road, duration=3.0)
    assert np.max(np.abs(controller.state_gain())) < 1e-9
    for name in ("passenger_acceleration", "body_acceleration", "suspension_deflection", "tire_dynamic_load"):
        np.testing.assert_allclose(res.outputs[name], passive.outputs[name], rtol=0,
                                   atol=1e-9 * np.max(np.abs(passive.outputs[name])))
    assert np.max(np.abs(res.actuator_force)) < 1e-6


# ------------------------------------------------------------------ saturation
@pytest.mark.parametrize("controller", _active_controllers(), ids=lambda c: c.name)
def test_saturation_is_respected(controller):
    import dataclasses

    road = HarmonicRoad()
    free = controller.simulate(MODEL, road, duration=4.0)
    peak = np.max(np.abs(free.actuator_force))
    limit = 0.4 * peak
    limited = dataclasses.replace(controller, force_limit=limit)
    assert limited.force_limit == limit and not limited.is_linear
    res = limited.simulate(MODEL, road, duration=4.0)
    f = res.actuator_force[0]
    assert np.max(np.abs(f)) <= limit * (1 + 1e-12)
    assert np.max(np.abs(f)) == pytest.approx(limit, rel=1e-9)        # the limit is reached
    assert np.sum(np.abs(f) >= limit * (1 - 1e-12)) > 10
    big = np.full(6, 10.0)
    assert np.all(np.abs(limited.force(big, road_displacement=1.0, delayed_measurement=10.0)) <= limit)
    st = limited.stability()
    assert st.stable
    if not limited.semi_active:
        assert "saturation" in st.note


# ------------------------------------------------------------------ frequency domain
@pytest.mark.slow
@pytest.mark.parametrize("controller", [Backstepping.tuned("paper-harmonic"), Skyhook(c_sky=3000.0), LQR(),
                                        DelayedFeedbackController(g=3000.0, tau=0.3),
                                        StateFeedback(gain=(0, 1500, 0, 0, 2000, 0), road_feedforward=500.0)],
                         ids=lambda c: c.name)
@pytest.mark.parametrize("omega", [6.6, 23.0])
def test_closed_loop_transfer_function_equals_simulated_steady_state(controller, omega):
    road = HarmonicRoad(amplitude=0.02, omega=omega)
    names = ("passenger_acceleration", "body_acceleration", "suspension_deflection", "tire_dynamic_load",
             "actuator_force")
    res = controller.simulate(MODEL, road, duration=36.0, dt=2e-4, save_every=5, outputs=names)
    mask = res.time >= 30.0
    t = res.time[mask]
    h = controller.transfer_function(MODEL, [omega], outputs=names)
    for name in names:
        expected = 0.02 * np.abs(h[name][0]) * np.sin(omega * t + np.angle(h[name][0]))
        scale = np.max(np.abs(expected))
        assert np.max(np.abs(res.outputs[name][0, mask] - expected)) < 2e-4 * scale, name


def test_delayed_transfer_function_matches_the_frequency_module():
    omega = np.geomspace(0.5, 150.0, 200)
    g, tau = PAPER_RANDOM_OPTIMUM
    ours = DelayedFeedbackController(g=g, tau=tau).transfer_function(MODEL, omega)
    ref = transfer_function(MODEL.with_feedback(g=g, tau=tau), omega)
    for name in ref:
        np.testing.assert_allclose(ours[name], ref[name], rtol=1e-9, atol=1e-12 * np.max(np.abs(ref[name])))
    # and a state feedback on x_u is the undelayed feedback of the frequency module
    sf = closed_loop_transfer_function(MODEL, omega, state_gain=[0, 0, 0, 0, 0, 2500.0])
    ref0 = transfer_function(MODEL.with_feedback(g=2500.0, tau=0.0), omega)
    np.testing.assert_allclose(sf["tire_dynamic_load"], ref0["tire_dynamic_load"], rtol=1e-9)


def test_nonlinear_controllers_have_no_transfer_function():
    with pytest.raises(ParameterError, match="linear"):
        Skyhook(semi_active=True).transfer_function(MODEL, [1.0])
    with pytest.raises(ParameterError, match="linear"):
        LQR(force_limit=100.0).transfer_function(MODEL, [1.0])


# ------------------------------------------------------------------ stability checks
def test_delayed_loop_uses_the_exact_stability_analysis():
    paper = DelayedFeedbackController(g=PAPER_HARMONIC_OPTIMUM[0], tau=PAPER_HARMONIC_OPTIMUM[1]).stability()
    assert paper.stable and paper.classification == "delay-independent stable"
    assert paper.spectral_abscissa == pytest.approx(-1.7513, abs=1e-3)
    bad = DelayedFeedbackController(g=5e5, tau=0.05)
    st = bad.stability()
    assert not st.stable and st.spectral_abscissa > 0 and "switches" in st.method
    with pytest.raises(StabilityError, match="not asymptotically stable"):
        bad.simulate(MODEL, HarmonicRoad(), duration=1.0)
    # undelayed feedback (tau = 0): the exact root count, the eigenvalues shown agree
    st0 = DelayedFeedbackController(g=-3e5, tau=0.0).stability()
    assert st0.method.startswith("exact root count") and st0.stable and st0.spectral_abscissa < 0
    st1 = DelayedFeedbackController(g=3e5, tau=0.0).stability()
    assert not st1.stable and st1.spectral_abscissa > 0


def test_a_stiff_vehicle_is_judged_by_its_slow_modes():
    """A 1 g seat on a 1e10 N/m spring with 1e8 N s/m: eigenvalues up to 1e11 1/s. The
    passive loop is stable (slowest mode about -1.9 1/s); a tolerance scaled by the
    largest eigenvalue called it unstable."""
    stiff = VehicleParameters(m_p=1e-3, k1=1e10, c1=1e8)
    assert Passive().stability(stiff).stable
    assert Skyhook(c_sky=2000.0).stability(stiff).stable


def test_destabilising_state_feedback_is_reported_not_simulated():
    bad = StateFeedback(gain=(0, -30000.0, 0, 0, 0, 0))     # negative skyhook: pumps the body
    st = bad.stability()
    assert not st.stable and st.spectral_abscissa > 0
    with pytest.raises(StabilityError, match="state-feedback"):
        bad.simulator(MODEL, HarmonicRoad(), duration=1.0)


def test_semi_active_stability_is_by_passivity():
    st = Skyhook(semi_active=True).stability()
    assert st.stable and st.method.startswith("passivity")
    np.testing.assert_allclose(st.spectral_abscissa, np.max(np.linalg.eigvals(MODEL.state_space.A).real))


# ------------------------------------------------------------------ tuned defaults
@pytest.mark.slow
@pytest.mark.parametrize("scenario", ["paper-harmonic", "paper-random"])
def test_tuned_defaults_are_reproduced_by_the_tuner(scenario):
    sc = SCENARIOS[scenario]
    for kind, template in (("backstepping", Backstepping()), ("skyhook", Skyhook())):
        stored = TUNED_PARAMETERS[kind][scenario]
        ctrl = type(template)(**stored)
        obj = steady_state_objective(ctrl, MODEL, sc.road, stability_margin=0.0)
        assert obj.spectral_abscissa <= -DEFAULT_STABILITY_MARGIN + 1e-6
        assert all(v for k, v in obj.constraints.items() if k != "stability_margin")
        fresh = tune(template, MODEL, sc.road)
        assert fresh.success
        assert obj.value == pytest.approx(fresh.objective.value, rel=1e-3)
        assert obj.value < 0.7          # far better than passive (J = 1)
    stored = TUNED_PARAMETERS["skyhook-semiactive"][scenario]
    fresh = tune(Skyhook(semi_active=True), MODEL, sc.road, evaluator="time", duration=sc.duration,
                 settle=sc.settle, dt=sc.dt, max_evaluations=60)
    assert fresh.success
    assert fresh.parameters["c_sky"] == pytest.approx(stored["c_sky"], rel=1e-3)


def test_tuned_and_registry_defaults():
    assert Backstepping() == Backstepping.tuned("paper-random")
    assert Skyhook.tuned("paper-harmonic", semi_active=True).c_sky == TUNED_PARAMETERS[
        "skyhook-semiactive"]["paper-harmonic"]["c_sky"]
    d = controller_for("delay", scenario="paper-random")
    assert (d.g, d.tau) == PAPER_RANDOM_OPTIMUM
    assert controller_for("backstepping", scenario="paper-harmonic") == Backstepping.tuned("paper-harmonic")
    assert controller_for("skyhook-semiactive", scenario="iso8608-C-20mps").semi_active
    assert controller_for("delay", scenario="bump", g=1000.0, tau=0.1).g == 1000.0
    assert set(CONTROLLERS) == {"passive", "delay", "backstepping", "skyhook", "skyhook-semiactive", "lqr"}
    for name in CONTROLLERS:
        c = controller_for(name, scenario="paper-harmonic", force_limit=2000.0)
        assert c.name == name
        assert c.force_limit == (math.inf if name == "passive" else 2000.0)
        json.loads(dumps(c.to_dict()))


# ------------------------------------------------------------------ validation
@pytest.mark.parametrize("build, fragment", [
    (lambda: Backstepping(k_a=-1.0), "k_a = -1.0"),
    (lambda: Backstepping(wheel_damping=-5.0), "wheel_damping = -5.0"),
    (lambda: Skyhook(c_sky=float("nan")), "c_sky"),
    (lambda: Skyhook(force_limit=0.0), "force_limit = 0.0"),
    (lambda: LQR(output_weights=(1.0, 2.0)), "output_weights has 2 entries"),
    (lambda: LQR(output_weights=(0, 0, 0, 0), force_weight=0.0).design(), "R > 0"),
    (lambda: StateFeedback(gain=(1, 2, 3)).state_gain(), "gain has 3 entries"),
    (lambda: StateFeedback(gain=[[[1.0]]]), "gain has shape (1, 1, 1)"),
    (lambda: DelayedFeedbackController(tau=-0.1), "tau = -0.1"),
    (lambda: controller_for("fuzzy"), "controller = 'fuzzy'"),
    (lambda: controller_for("lqr", g=1.0), "belong to the delayed feedback"),
    (lambda: controller_for("delay", scenario="bump"), "give both"),
    (lambda: controller_for("delay", scenario="paper-random", g=1000.0), "g without tau is not allowed"),
    (lambda: controller_for("delay", scenario="paper-harmonic", tau=0.5), "tau without g is not allowed"),
    (lambda: Backstepping.tuned("bump"), "tuned for paper-harmonic, paper-random"),
    (lambda: Passive().force([1.0, 2.0]), "last axis must have 6"),
])
def test_bad_input_names_the_parameter(build, fragment):
    with pytest.raises(ParameterError, match=None) as info:
        build()
    assert fragment in str(info.value)


def test_keyword_only_and_frozen():
    with pytest.raises(TypeError):
        Backstepping(1.0)  # noqa
    with pytest.raises(Exception):
        Backstepping().k_a = 3.0


def test_delay_controller_swarm_stability_matches_the_single_checks():
    ctrl = DelayedFeedbackController()
    g = np.array([PAPER_HARMONIC_OPTIMUM[0], 5e5, -1.1e5, -1.1e5, 0.0])
    tau = np.array([PAPER_HARMONIC_OPTIMUM[1], 0.05, 0.03, 0.4, 0.3])
    mask = ctrl.stable_swarm(g, tau)
    single = [DelayedFeedbackController(g=a, tau=b).stability().stable for a, b in zip(g, tau)]
    assert mask.tolist() == single and True in single and False in single


def test_the_registry_is_filled_by_plug_ins_and_no_controller_module_imports_the_paper():
    """controllers/ names no paper module (the paper registers backstepping itself, as
    scipy's METHODS); a plug-in is built by controller_for with the scenario's gains and the
    saturation, and a name taken is refused in one line."""
    import ast
    import pathlib

    import tdsuspension.controllers as controllers
    from tdsuspension.controllers import register_controller
    from tdsuspension.controllers.registry import _PLUGINS

    root = pathlib.Path(controllers.__file__).parent
    for path in sorted(root.glob("*.py")) + [root.parent / "tuning.py"]:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                module = "." * node.level + (node.module or "")
                names = [module] + [f"{module}.{a.name}" for a in node.names]
            elif isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            else:
                continue
            for name in names:
                parts = name.lstrip(".").split(".")
                # the structural recognizer models.paper is generic (it reads no paper/ module)
                assert "paper" not in parts or parts[parts.index("paper") - 1:][:1] == ["models"], (path.name, name)
    assert _PLUGINS["backstepping"]("paper-harmonic", force_limit=500.0) == Backstepping.tuned(
        "paper-harmonic", force_limit=500.0)
    built = []
    register_controller("test-passive", "a passive plug-in", lambda scenario, **active: built.append(
        (scenario, active)) or Passive())
    try:
        assert controller_for("test-passive", scenario="paper-harmonic", force_limit=300.0) == Passive()
        assert built == [("paper-harmonic", {"force_limit": 300.0})] and "test-passive" in controllers.CONTROLLERS
        with pytest.raises(ParameterError, match="name = 'skyhook' is not allowed: a controller of that name"):
            register_controller("skyhook", "another", lambda scenario, **active: Passive())
    finally:
        controllers.CONTROLLERS.pop("test-passive")
        _PLUGINS.pop("test-passive")
