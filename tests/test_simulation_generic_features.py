"""The generic kernel's force laws beyond the linear loop: delays shorter than the step
(an implicit step), a limiter around the delayed force and an instantaneous feedback
together, and dissipative-only (semi-active) devices.

On the paper's model against the paper's own kernel; on the half car (two channels, the
wheelbase delay) against the method-of-steps reference and against the law itself."""

import dataclasses

import numpy as np
import pytest

from dde_reference import method_of_steps
from tdsuspension import ParameterError, VehicleModel
from tdsuspension.models import half_car
from tdsuspension.plant import Channel
from tdsuspension.road import MultisineRoad, RandomRoad, Sinusoids
from tdsuspension.simulation import ForceLaw, PlantForceLaw, Simulator, simulate

PAPER_ROAD = RandomRoad.paper(seed=3, n_intervals=40)
DT = 2e-3
ROAD = MultisineRoad(Sinusoids(omega=[7.0, 19.0, 41.0], amplitude=[0.02, 0.006, 0.002], phase=[0.3, 1.1, 2.0]))
SPEED = 15.0
DURATION = 0.6          # a wheelbase delay (0.18 s) three times over

# skyhook-like state feedback (f up on the wheel, down on the body: f = c v_body damps the
# body) and a road feed-forward, on the paper's model in the order of STATE_NAMES
SKYHOOK = [0.0, -1500.0, 300.0, 0.0, 2000.0, -2000.0]
PAPER_LAWS = {
    "limiter": ForceLaw(force_limit=30.0),
    "limiter-with-feedback": ForceLaw(state_gain=SKYHOOK, road_gain=500.0, force_limit=60.0),
    "dissipative-only": ForceLaw(state_gain=[0.0, -2500.0, 2500.0, 0.0, 0.0, 0.0], dissipative_only=True),
    "dissipative-and-limited": ForceLaw(state_gain=[0.0, -2500.0, 2500.0, 0.0, 0.0, 0.0], dissipative_only=True,
                                        force_limit=20.0),
}


def _paper_swarm():
    """Random (g, tau), a third of the delays shorter than the step and one exactly zero."""
    rng = np.random.default_rng(5)
    g = rng.uniform(-20000.0, 20000.0, 10)
    tau = np.concatenate([[0.0], rng.uniform(0.0, DT, 3), rng.uniform(0.01, 0.5, 6)])
    return g, tau


def _assert_kernels_agree(law, hold, g, tau):
    runs = {k: Simulator(model=VehicleModel(), road=PAPER_ROAD, duration=3.0, dt=DT, hold=hold, force_law=law,
                         kernel=k).run(g, tau) for k in ("paper", "generic")}
    a, b = runs["paper"], runs["generic"]
    assert a.simulated.all() and not a.diverged.any()
    for name in a.outputs:
        scale = np.max(np.abs(a.outputs[name]))
        assert np.max(np.abs(a.outputs[name] - b.outputs[name])) <= 1e-12 * scale, name
    force = np.max(np.abs(a.actuator_force))
    assert np.max(np.abs(a.actuator_force - b.actuator_force)) <= 1e-12 * force
    assert np.max(np.abs(a.states - b.states)) <= 1e-12 * np.max(np.abs(a.states))
    np.testing.assert_array_equal(a.valid_samples, b.valid_samples)
    return a


@pytest.mark.parametrize("hold", ["linear", "cubic"])
def test_delays_shorter_than_the_step_on_the_paper_model(hold):
    g, tau = _paper_swarm()
    a = _assert_kernels_agree(ForceLaw(), hold, g, tau)
    # the implicit step is in play: the delay below dt gives another run than tau = dt
    late = Simulator(model=VehicleModel(), road=PAPER_ROAD, duration=3.0, dt=DT, hold=hold,
                     kernel="generic").run(g[1], DT)
    assert np.max(np.abs(late.states[0] - a.states[1])) > 1e-3 * np.max(np.abs(a.states[1]))


@pytest.mark.parametrize("hold", ["linear", "cubic"])
@pytest.mark.parametrize("law", PAPER_LAWS, ids=list(PAPER_LAWS))
def test_force_laws_on_the_paper_model(law, hold):
    g, tau = _paper_swarm()
    a = _assert_kernels_agree(PAPER_LAWS[law], hold, g, tau)
    f = a.actuator_force
    limit = PAPER_LAWS[law].force_limit
    if np.isfinite(limit):      # the limiter is active, and bounds the whole force
        assert np.max(np.abs(f)) <= limit * (1 + 1e-12)
        assert np.mean(np.abs(f) >= limit * (1 - 1e-12)) > 0.02
    if PAPER_LAWS[law].dissipative_only:
        assert 0.05 < np.mean(f == 0.0) < 0.99


# ----------------------------------------------------------------- the half car
HALF_FEEDBACK = {"state_feedback": {"front": {"body_velocity": 1500.0},
                                    "rear": {"body_velocity": 1200.0, "rear_wheel_velocity": -300.0}},
                 "road_feedback": {"rear": {"rear_wheel": -2000.0}}}
# the front delay below the step: its step is implicit, coupled through the new state to
# the rear channel's feedback
HALF_CHANNELS = {"front": (4000.0, 0.0007), "rear": (-3000.0, 0.0731)}
# about half the peaks of the unlimited run (about 240 N and 295 N): saturated about 56 % and 11 %
# of the time
HALF_LIMITS = {"front": 120.0, "rear": 150.0}


def _half_car():
    plant = half_car()
    for name, (gain, delay) in HALF_CHANNELS.items():
        plant = plant.with_channel(name, gain=gain, delay=delay)
    return plant


def _contact_road(plant):
    lines = ROAD.sinusoids()
    delays = plant.contact_delays(SPEED)
    return lambda t: np.sin(np.multiply.outer(t - delays, lines.omega) + lines.phase) @ lines.amplitude


@pytest.fixture(scope="module")
def saturated_reference():
    """``X' = A X + E r + sum_j b_j sat_j(g_j c_j X(t - tau_j) + K_a X + K_r,a r)`` by the
    method of steps."""
    plant = _half_car()
    law = PlantForceLaw(force_limits=HALF_LIMITS, **HALF_FEEDBACK)
    k_x, k_r, limits = law.gains(plant)
    m = plant.matrices
    b_x, sensors = np.asarray(m.B_x), np.asarray(m.sensors)
    actuators = [plant.actuator_names.index(c.actuator) for c in plant.channels]
    gains = [c.gain for c in plant.channels]
    road = _contact_road(plant)

    def force(t, x, delayed):
        u = road(t)
        out = np.zeros_like(x)
        for j, a in enumerate(actuators):
            f = gains[j] * (sensors[j] @ delayed[j]) + k_x[a] @ x + k_r[a] @ u
            out += b_x[:, a] * np.clip(f, -limits[j], limits[j])
        return out

    zero = np.zeros_like(np.asarray(m.A))
    return method_of_steps(m.A, [zero, zero], m.E, [c.delay for c in plant.channels], road, DURATION,
                           force=force, rtol=1e-10, atol=1e-13)


def _state_error(result, reference, grid=0.01):
    every = int(round(grid / result.dt))
    t = result.time[::every][1:]
    x = result.states[0, ::every][1:]
    ref = np.array([reference(tt) for tt in t])
    return float(np.max(np.max(np.abs(x - ref), axis=0) / np.max(np.abs(ref), axis=0)))


# measured: 5.2e-5 (linear) and 8.9e-5 (cubic; the kinks of the saturated force cost the
# cubic hold its fourth order); without the coupling of the two channels through the new
# state 2.7e-4 and 5.2e-4; the unlimited run is 0.145 away
@pytest.mark.parametrize("hold, dt, tolerance", [("linear", 1e-3, 1.2e-4), ("cubic", 2e-3, 2e-4)])
def test_limiter_with_feedback_and_a_delay_below_the_step_against_method_of_steps(hold, dt, tolerance,
                                                                                 saturated_reference):
    plant = _half_car()
    assert plant.channels[0].delay < dt and np.max(plant.contact_delays(SPEED)) > 0.1
    law = PlantForceLaw(force_limits=HALF_LIMITS, **HALF_FEEDBACK)
    run = {"duration": DURATION, "dt": dt, "speed": SPEED, "hold": hold, "check_stability": False}
    res = simulate(plant, ROAD, force_law=law, **run)
    assert res.bounded.all()
    err = _state_error(res, saturated_reference)
    assert err < tolerance, err
    for name, limit in HALF_LIMITS.items():      # the total actuator force is bounded
        force = np.abs(res[f"{name}_force"][0])
        assert np.max(force) <= limit * (1 + 1e-12)
        assert np.mean(force >= limit * (1 - 1e-12)) > 0.05, name
    free = simulate(plant, ROAD, force_law=PlantForceLaw(**HALF_FEEDBACK), **run)
    assert _state_error(free, saturated_reference) > 100 * tolerance


def test_dissipative_devices_never_supply_power_and_follow_the_law_elsewhere():
    """Both axles semi-active (a delayed channel and a skyhook feedback each). At every node
    the force puts no power in, ``f v <= 0`` (``v`` the actuator's relative velocity); where
    it is not zero it is the law ``g c X(t - tau) + K X + K_r r`` (tau a whole number of
    steps: the delayed value is a node's)."""
    lag = 30
    plant = half_car().with_channel("front", gain=3000.0, delay=lag * DT).with_channel("rear", gain=-2000.0,
                                                                                      delay=lag * DT)
    feedback = {"front": {"body_velocity": 2500.0, "front_wheel_velocity": -800.0},
                "rear": {"body_velocity": 2500.0, "rear_wheel_velocity": -800.0}}
    law = PlantForceLaw(state_feedback=feedback, road_feedback={"rear": {"rear_wheel": -1500.0}},
                        dissipative_only=["front", "rear"])
    k_x, k_r, _ = law.gains(plant)
    res = simulate(plant, ROAD, duration=2.0, dt=DT, speed=SPEED, hold="cubic", force_law=law,
                         check_stability=False)
    x = res.states[0]
    m = plant.matrices
    u = np.column_stack([ROAD.sinusoids().evaluate(res.time - d) for d in plant.contact_delays(SPEED)])
    for j, ch in enumerate(plant.channels):
        a = plant.actuator_names.index(ch.actuator)
        f = res[f"{ch.name}_force"][0]
        v = x[:, :plant.n_dof] @ np.asarray(m.B)[:, a]
        scale = np.max(np.abs(f)) * np.max(np.abs(v))
        assert np.all(f * v <= 1e-12 * scale), ch.name
        delayed = np.concatenate([np.zeros(lag), x[:-lag] @ np.asarray(m.sensors)[j]])
        wanted = ch.gain * delayed + x @ k_x[a] + u @ k_r[a]
        on = f != 0.0
        assert 0.2 < np.mean(on) < 0.8, ch.name           # the device switches
        np.testing.assert_allclose(f[on], wanted[on], rtol=0, atol=1e-9 * np.max(np.abs(wanted)))
        assert np.any(wanted * v > 1e-3 * scale), ch.name  # the active law would put power in


# ----------------------------------------------------------------- refusals
def _two_channels_on_front():
    plant = half_car()
    extra = Channel(name="front_rate", actuator="front", sensor="front_wheel.velocity", gain=100.0, delay=0.05)
    return dataclasses.replace(plant, channels=plant.channels + (extra,))


@pytest.mark.parametrize("make, words", [
    (lambda: PlantForceLaw(dissipative_only="front"),
     "dissipative_only = 'front' is not allowed: must be a collection of channel names"),
    (lambda: simulate(half_car(), ROAD, duration=0.1, speed=SPEED,
                            force_law=PlantForceLaw(dissipative_only=["middle"])),
     r"dissipative_only = \['middle'\] is not allowed: 'middle' is not a channel of 'half-car' "
     r"\(its channels: front, rear\)"),
    (lambda: simulate(_two_channels_on_front(), ROAD, duration=0.1, speed=SPEED, check_stability=False,
                            force_law=PlantForceLaw(force_limits={"front": 10.0},
                                                    state_feedback={"front": {"body_velocity": 1.0}})),
     r"force_limits\['front'\] = 10.0 is not allowed together with the instantaneous feedback on actuator "
     r"'front', which also carries channel\(s\) front_rate"),
    (lambda: simulate(_two_channels_on_front(), ROAD, duration=0.1, speed=SPEED, check_stability=False,
                            force_law=PlantForceLaw(dissipative_only=["front_rate"],
                                                    road_feedback={"front": {"front_wheel": 1.0}})),
     r"dissipative_only = \['front_rate'\] is not allowed together with the instantaneous feedback on "
     r"actuator 'front', which also carries channel\(s\) front"),
])
def test_refusals_name_the_option(make, words):
    with pytest.raises(ParameterError, match=words) as info:
        make()
    assert "\n" not in str(info.value)


def test_a_limited_channel_beside_feedback_on_another_actuator_is_allowed():
    """The feedback of an actuator without a limited channel stays folded into the matrices
    (the same numbers as without the limit where the limit is not reached)."""
    plant = _two_channels_on_front()
    law = PlantForceLaw(force_limits={"rear": 1e9}, state_feedback={"front": {"body_velocity": 500.0}})
    a = simulate(plant, ROAD, duration=0.3, dt=DT, speed=SPEED, force_law=law, check_stability=False)
    b = simulate(plant, ROAD, duration=0.3, dt=DT, speed=SPEED, check_stability=False,
                       force_law=PlantForceLaw(state_feedback=law.state_feedback))
    np.testing.assert_array_equal(a.states, b.states)


@pytest.mark.parametrize("limit", [None, 50.0])
def test_equilibrium_history_with_the_feedback_inside_the_limiter(limit):
    """The plant's static equilibrium with the actuator's feedback inside its channel's
    limiter is the paper model's (``History.equilibrium`` with the same ``ForceLaw``), and
    the vehicle stays there on a level road."""
    from tdsuspension.models import seat_quarter_car
    from tdsuspension.road import ProfileRoad
    from tdsuspension.simulation import History, PlantHistory

    height, gain, delay = 0.03, 12000.0, 0.05
    state_gain = [0.0, 1000.0, 0.0, 0.0, 3000.0, -3000.0]     # skyhook damping and a spring
    road = ProfileRoad(time=np.linspace(-1.0, 3.0, 401), displacement_samples=np.full(401, height))
    plant = seat_quarter_car().with_channel("suspension", gain=gain, delay=delay)
    names = plant.state_names
    law = PlantForceLaw(force_limits={} if limit is None else {"suspension": limit},
                        state_feedback={"suspension": {n: k for n, k in zip(names, state_gain) if k}},
                        road_feedback={"suspension": {"wheel": 2000.0}})
    res = simulate(plant, road, duration=0.5, dt=1e-3, history=PlantHistory.equilibrium(height),
                         force_law=law, check_stability=False)
    paper = History.equilibrium(VehicleModel().with_feedback(g=gain, tau=delay), height,
                                force_law=ForceLaw(state_gain=state_gain, road_gain=2000.0,
                                                   force_limit=np.inf if limit is None else limit))
    expected = paper.initial_state()
    np.testing.assert_allclose(res.states[0, 0], expected, rtol=1e-10, atol=1e-14)
    assert np.max(np.abs(res.states[0] - expected)) < 1e-9 * height
    assert abs(expected[4] - expected[5]) > 1e-3 * height        # the actuator holds the body
