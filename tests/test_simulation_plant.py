"""The generic batched simulator on any plant, against the method-of-steps reference."""

import numpy as np
import pytest

from dde_reference import method_of_steps
from tdsuspension import ParameterError, VehicleModel
from tdsuspension.models import full_car, half_car, seat_quarter_car
from tdsuspension.road import MultisineRoad, RandomRoad, Sinusoids
from tdsuspension.simulation import PlantForceLaw, PlantHistory, Simulator, simulate

ROAD = MultisineRoad(Sinusoids(omega=[7.0, 19.0, 41.0], amplitude=[0.02, 0.006, 0.002], phase=[0.3, 1.1, 2.0]))
SPEED = 15.0
DURATION = 2.0
# The reference's own error (largest state's max |X - X_ref| over max |X_ref| on the 0.05 s
# grid, against DOP853 at rtol = 1e-12, atol = 1e-15): already at rtol = 1e-9 it was 1.7e-9
# (half car, one channel), 2.7e-9 (two) and 1.3e-9 (full car, four) over DURATION, 700 times
# below the tightest assertion (2e-6), and 2.0e-9 for the function history over
# HISTORY_DURATION (its check: 2e-5); TIGHT is ten times tighter still. At LOOSE it is 3.7e-8
# for the state feedback, 500 times below its 2e-5 (the function history's 2.6e-7 there would
# be too close).
TIGHT = {"rtol": 1e-10, "atol": 1e-13}
LOOSE = {"rtol": 1e-8, "atol": 1e-11}
# the history's effect is at the start: 0.6 s holds five front-channel delays and three
# wheelbase delays
HISTORY_DURATION = 0.6
_REFERENCES = {}


def _reference(plant, road, speed, t_end):
    """The plant's DDE by the method of steps: every channel its own delay, every contact
    its track's road delayed by the wheelbase (cached: several tests share a case)."""
    m = plant.matrices
    delays = plant.contact_delays(speed)
    lines = road.sinusoids()
    has_rate = bool(np.any(m.E_dot))

    def inputs(t):
        arg = np.multiply.outer(t - delays, lines.omega) + lines.phase
        u = np.sin(arg) @ lines.amplitude
        if not has_rate:
            return u
        return np.concatenate([u, np.cos(arg) @ (lines.amplitude * lines.omega)])

    e = np.hstack([m.E, m.E_dot]) if has_rate else m.E
    key = (plant.name, tuple((c.gain, c.delay) for c in plant.channels), speed, t_end)
    if key not in _REFERENCES:
        _REFERENCES[key] = method_of_steps(m.A, plant.delayed_matrices(), e, [c.delay for c in plant.channels],
                                           inputs, t_end, **TIGHT)
    return _REFERENCES[key]


def _state_error(result, reference, particle=0, grid=0.05, start=0):
    every = int(round(grid / result.dt))
    t = result.time[::every][start:]
    x = result.states[particle, ::every][start:]
    ref = np.array([reference(tt) for tt in t])
    return float(np.max(np.max(np.abs(x - ref), axis=0) / np.max(np.abs(ref), axis=0)))


def _channels(plant, settings):
    for name, (gain, delay) in settings.items():
        plant = plant.with_channel(name, gain=gain, delay=delay)
    return plant


HALF_ONE = {"front": (4000.0, 0.12)}
HALF_TWO = {"front": (4000.0, 0.12), "rear": (-3000.0, 0.0731)}
FULL_FOUR = {"front_left": (3000.0, 0.1), "front_right": (-2000.0, 0.0457),
             "rear_left": (2500.0, 0.0833), "rear_right": (1500.0, 0.151)}


@pytest.mark.parametrize("make, settings", [(half_car, HALF_ONE), (half_car, HALF_TWO), (full_car, FULL_FOUR)],
                         ids=["half-car-one-channel", "half-car-two-delays", "full-car-four-delays"])
@pytest.mark.parametrize("hold, dt, tolerance", [("cubic", 2e-3, 2e-6), ("linear", 1e-3, 2e-3)])
def test_against_method_of_steps(make, settings, hold, dt, tolerance):
    """Several delayed channels and wheelbase delays (rear contacts see the road later)."""
    plant = _channels(make(), settings)
    assert np.max(plant.contact_delays(SPEED)) > 0.1       # the wheelbase delay is in play
    reference = _reference(plant, ROAD, SPEED, DURATION)
    res = simulate(plant, ROAD, duration=DURATION, dt=dt, speed=SPEED, hold=hold)
    assert res.bounded.all()
    err = _state_error(res, reference)
    assert err < tolerance, err
    # without the wheelbase delay the run is a different one: the check can fail
    wrong = simulate(plant, ROAD, duration=DURATION, dt=dt, speed=1e9, hold=hold)
    assert _state_error(wrong, reference) > 100 * tolerance


def test_outputs_by_name_are_the_plant_rows():
    """Output samples equal C X + D f + F u formed from the states and the delayed forces."""
    plant = _channels(half_car(), HALF_TWO)
    res = simulate(plant, ROAD, duration=DURATION, dt=1e-3, speed=SPEED, hold="cubic", save_every=50)
    m = plant.matrices
    t = res.time
    x = res.states[0]
    lines = ROAD.sinusoids()
    u = np.column_stack([lines.evaluate(t - d) for d in plant.contact_delays(SPEED)])
    reference = _reference(plant, ROAD, SPEED, DURATION)
    forces = np.zeros((t.size, len(plant.actuators)))
    for j, ch in enumerate(plant.channels):
        a = plant.actuator_names.index(ch.actuator)
        forces[:, a] += ch.gain * np.array([m.sensors[j] @ reference(tt - ch.delay) for tt in t])
    for i, name in enumerate(plant.output_names):
        expected = x @ m.C_y[i] + forces @ m.D_y[i] + u @ m.F_y[i]
        scale = np.max(np.abs(expected))
        assert np.max(np.abs(res.outputs[name][0] - expected)) < 1e-4 * scale, name


def test_paper_model_generic_kernel_equals_the_paper_kernel():
    """The paper's model through the generic kernel: the paper's kernel's numbers to 1e-12."""
    rng = np.random.default_rng(7)
    g = rng.uniform(-30000.0, 30000.0, 6)
    tau = rng.uniform(0.01, 1.0, 6)
    road = RandomRoad.paper(seed=3, n_intervals=40)
    for hold in ("linear", "cubic"):
        runs = {k: Simulator(model=VehicleModel(), road=road, duration=4.0, dt=2e-3, hold=hold,
                             kernel=k).run(g, tau) for k in ("paper", "generic")}
        a, b = runs["paper"], runs["generic"]
        assert a.simulated.any()
        for name in a.outputs:
            scale = np.max(np.abs(a.outputs[name]))
            assert np.max(np.abs(a.outputs[name] - b.outputs[name])) <= 1e-12 * scale, name
        np.testing.assert_array_equal(a.valid_samples, b.valid_samples)
        assert np.max(np.abs(a.states - b.states)) <= 1e-12 * np.max(np.abs(a.states))


def test_paper_preset_through_the_plant_equals_the_paper_model():
    """simulate on the seat-quarter-car preset gives the paper model's run."""
    g, tau = 18815.15, 0.868
    plant = seat_quarter_car().with_channel("suspension", gain=g, delay=tau)
    road = RandomRoad.paper(seed=3, n_intervals=40)
    a = simulate(plant, road, duration=4.0, dt=2e-3, hold="cubic")
    b = Simulator(model=VehicleModel(), road=road, duration=4.0, dt=2e-3, hold="cubic").run(g, tau)
    for name in ("passenger_acceleration", "body_acceleration", "suspension_deflection", "tire_dynamic_load"):
        scale = np.max(np.abs(b.outputs[name]))
        assert np.max(np.abs(a.outputs[name][0] - b.outputs[name][0])) < 1e-9 * scale, name


def test_a_batch_of_plants_equals_single_runs():
    base = _channels(half_car(), HALF_ONE)
    plants = [base.with_values({"k_front": k}) for k in (16000.0, 18000.0, 21000.0)]
    batch = simulate(plants, ROAD, duration=1.0, dt=2e-3, speed=SPEED)
    for i, p in enumerate(plants):
        one = simulate(p, ROAD, duration=1.0, dt=2e-3, speed=SPEED)
        np.testing.assert_array_equal(batch.states[i], one.states[0])
    assert np.max(np.abs(batch.states[0] - batch.states[2])) > 0


def test_particles_are_independent_of_the_batch():
    """A particle gives the same numbers alone and in a batch (SIMD lanes, threads)."""
    plant = _channels(half_car(), HALF_TWO)
    rng = np.random.default_rng(11)
    gains = rng.uniform(-4000.0, 4000.0, (9, 2))
    delays = rng.uniform(0.01, 0.2, (9, 2))
    batch = simulate(plant, ROAD, duration=1.0, dt=2e-3, speed=SPEED, gains=gains, delays=delays)
    for i in (0, 5, 8):
        one = simulate(plant, ROAD, duration=1.0, dt=2e-3, speed=SPEED, gains=gains[i], delays=delays[i])
        np.testing.assert_array_equal(batch.states[i], one.states[0])


def test_saturation_per_channel_bounds_the_force():
    plant = _channels(half_car(), HALF_TWO)
    free = simulate(plant, ROAD, duration=2.0, dt=1e-3, speed=SPEED)
    peak = np.max(np.abs(free.outputs["front_force"]))
    limited = simulate(plant, ROAD, duration=2.0, dt=1e-3, speed=SPEED,
                             force_limits={"front": 0.5 * peak})
    assert np.max(np.abs(limited.outputs["front_force"])) <= 0.5 * peak * (1 + 1e-12)
    np.testing.assert_array_equal(limited.outputs["rear_force"][0, :100], free.outputs["rear_force"][0, :100])


@pytest.mark.parametrize("kwargs, words", [
    ({"outputs": ["nope"]}, "output"),
    ({"road": {"left": ROAD}}, "track 'centre'"),
    ({"gains": [[1.0, 2.0, 3.0]]}, "one column per channel"),
])
def test_bad_input_is_refused(kwargs, words):
    options = {"road": ROAD, "duration": 0.5, **kwargs}
    with pytest.raises(ParameterError, match=words):
        simulate(half_car(), **options)


def test_unstable_loops_of_several_channels_are_reported_not_simulated():
    """The screen against the time domain: the loop it refuses grows without bound when
    run unscreened, the one it accepts stays bounded."""
    gains = [[40000.0, -30000.0], [3e5, 3e5]]
    delays = [[0.12, 0.0731]] * 2
    res = simulate(half_car(), ROAD, duration=0.5, dt=2e-3, speed=SPEED, gains=gains, delays=delays)
    assert res.stable.tolist() == [True, False]
    assert res.simulated.tolist() == [True, False]
    assert res.stability_method == ("several delays", "several delays")
    assert np.all(res.states[1] == 0.0) and np.any(res.states[0] != 0.0)
    assert res.to_dict()["stable"] == [True, False]
    free = simulate(half_car(), ROAD, duration=4.0, dt=2e-3, speed=SPEED, gains=gains, delays=delays,
                          keep_states=False, check_stability=False)
    assert free.bounded.tolist() == [True, False]
    assert not free.stability_checked.any() and free.stability_method == ()
    assert free.stable.tolist() == free.bounded.tolist() == [True, False]


def test_one_channel_screen_agrees_with_the_paper_models_exact_check():
    """The plant's exact one-delay verdict (its own n x n determinant) against the paper
    model's swarm engine, on random designs of both signs of the answer."""
    rng = np.random.default_rng(3)
    g = np.concatenate([rng.uniform(-40000.0, 150000.0, 5), [1.5e5]])
    tau = np.concatenate([rng.uniform(0.01, 1.0, 5), [0.046]])
    res = simulate(seat_quarter_car(), ROAD, duration=0.1, dt=2e-3, gains=g[:, None], delays=tau[:, None])
    check = Simulator(model=VehicleModel(), road=ROAD, duration=0.1, dt=2e-3).stability(g, tau)
    np.testing.assert_array_equal(res.stable, check.stable)
    assert not res.stable.all() and res.stable.any()
    assert set(res.stability_method) == {"one delay"}
    passive = simulate(seat_quarter_car(), ROAD, duration=0.1, dt=2e-3, gains=[0.0], delays=[0.3])
    assert passive.stable.tolist() == [True] and passive.stability_method == ("delay-free",)


# ----------------------------------------------------------------- plant histories and force laws
def _past(t):
    """A smooth past of the half car (the body heaving and pitching, the front wheel
    displaced), in the order of half_car().state_names."""
    t = np.asarray(t, dtype=float)
    w = 5.0
    x = np.zeros(t.shape + (8,))
    x[..., 6] = 0.02 * np.cos(w * t)            # body_displacement
    x[..., 2] = -0.02 * w * np.sin(w * t)       # body_velocity
    x[..., 7] = 0.01 * np.sin(w * t + 0.4)      # body_pitch_angle
    x[..., 3] = 0.01 * w * np.cos(w * t + 0.4)  # body_pitch_rate
    x[..., 4] = 0.015                           # front_wheel_displacement
    return x


def test_plant_history_names_the_plants_states():
    names = half_car().state_names
    assert names[2] == "body_velocity" and names[3] == "body_pitch_rate" and names[4] == "front_wheel_displacement"
    assert names[6] == "body_displacement" and names[7] == "body_pitch_angle"


def _history_x0():
    x0 = _past(0.0).copy()
    x0[5] = -0.01                                  # the jump of rear_wheel_displacement
    return x0


@pytest.fixture(scope="module")
def history_reference():
    """The half car with the front channel from the past `_past` and the jump, by the
    method of steps (one run for both holds)."""
    plant = _channels(half_car(), HALF_ONE)
    m = plant.matrices
    lines = ROAD.sinusoids()
    delays = plant.contact_delays(SPEED)
    return method_of_steps(m.A, plant.delayed_matrices(), m.E, [c.delay for c in plant.channels],
                           lambda t: np.sin(np.multiply.outer(t - delays, lines.omega) + lines.phase)
                           @ lines.amplitude, HISTORY_DURATION, history=_past, x0=_history_x0(), **TIGHT)


@pytest.mark.parametrize("hold, dt, tolerance", [("cubic", 2e-3, 2e-5), ("linear", 1e-3, 3e-3)])
def test_function_history_against_method_of_steps(hold, dt, tolerance, history_reference):
    """A non-rest past with a jump at t = 0, one delayed channel and the wheelbase delay."""
    plant = _channels(half_car(), HALF_ONE)
    assert np.max(plant.contact_delays(SPEED)) > 0.1
    jump = {"rear_wheel_displacement": -0.01}
    history = PlantHistory.from_function(lambda t: _past(t), initial=jump)
    x0 = _history_x0()
    reference = history_reference
    run = {"duration": HISTORY_DURATION, "dt": dt, "speed": SPEED, "hold": hold}
    res = simulate(plant, ROAD, history=history, **run)
    np.testing.assert_array_equal(res.states[0, 0], x0)
    err = _state_error(res, reference, start=1)     # the reference gives the history's side at t = 0
    assert err < tolerance, err
    rest = simulate(plant, ROAD, **run)
    assert _state_error(rest, reference, start=1) > 100 * tolerance       # the history is in play
    no_jump = simulate(plant, ROAD, history=PlantHistory.from_function(_past), **run)
    assert _state_error(no_jump, reference, start=1) > 100 * tolerance    # and so is the jump


def test_constant_history_is_the_function_history_of_a_constant():
    plant = _channels(half_car(), HALF_TWO)
    state = {"body_displacement": 0.02, "front_wheel_velocity": -0.1}
    a = simulate(plant, ROAD, duration=0.5, dt=2e-3, speed=SPEED, hold="cubic",
                       history=PlantHistory.constant(state))
    x = np.zeros(8)
    x[6], x[0] = 0.02, -0.1
    b = simulate(plant, ROAD, duration=0.5, dt=2e-3, speed=SPEED, hold="cubic",
                       history=PlantHistory.from_function(lambda t: np.tile(x, (np.size(t), 1)),
                                                          derivative=lambda t: np.zeros((np.size(t), 8))))
    np.testing.assert_array_equal(a.states, b.states)
    np.testing.assert_array_equal(a.states[0, 0], x)


@pytest.mark.parametrize("gain, limit", [(0.0, None), (12000.0, None), (12000.0, 50.0)])
def test_equilibrium_history_is_the_paper_models_equilibrium_and_stays_put(gain, limit):
    """On a level road at the history's height the vehicle stays at rest; its state is the
    paper model's static equilibrium (the stiffness matrix with the feedback), saturated
    at the force limit."""
    from tdsuspension.road import ProfileRoad
    from tdsuspension.simulation import ForceLaw, History

    height = 0.03
    road = ProfileRoad(time=np.linspace(-1.0, 3.0, 401), displacement_samples=np.full(401, height))
    plant = seat_quarter_car().with_channel("suspension", gain=gain, delay=0.05)
    law = PlantForceLaw(force_limits={} if limit is None else {"suspension": limit})
    res = simulate(plant, road, duration=1.0, dt=1e-3, history=PlantHistory.equilibrium(height),
                         force_law=law, check_stability=False)
    paper = History.equilibrium(VehicleModel().with_feedback(g=gain, tau=0.05), height,
                                force_law=ForceLaw() if limit is None else ForceLaw(force_limit=limit))
    expected = paper.initial_state()
    np.testing.assert_allclose(res.states[0, 0], expected, rtol=1e-10, atol=1e-14)
    assert np.max(np.abs(res.states[0] - expected)) < 1e-9 * height
    if gain == 0.0:
        np.testing.assert_allclose(expected[3:], height, rtol=1e-12)     # every mass on the road
    else:
        assert abs(expected[4] - height) > 1e-3 * height                # the actuator holds the body


def test_equilibrium_history_of_several_gains_runs_each_from_its_own():
    from tdsuspension.road import ProfileRoad

    height = -0.02
    road = ProfileRoad(time=np.linspace(0.0, 2.0, 201), displacement_samples=np.full(201, height))
    plant = _channels(half_car(), HALF_TWO)
    gains = [[4000.0, -3000.0], [1000.0, 2000.0], [4000.0, -3000.0]]
    delays = [[0.12, 0.0731], [0.05, 0.09], [0.12, 0.0731]]
    res = simulate(plant, road, duration=0.5, dt=2e-3, speed=SPEED, gains=gains, delays=delays,
                         history=PlantHistory.equilibrium(height))
    assert np.max(np.abs(res.states[0, 0] - res.states[1, 0])) > 1e-4 * abs(height)
    for i in range(3):
        assert np.max(np.abs(res.states[i] - res.states[i, 0])) < 1e-9 * abs(height)
    np.testing.assert_array_equal(res.states[0], res.states[2])


def test_state_feedback_against_method_of_steps():
    """An instantaneous state and road feedback on the rear actuator beside the delayed
    front channel: the DDE with A + B_x K_x and E + B_x K_r."""
    plant = _channels(half_car(), HALF_ONE)
    law = PlantForceLaw(state_feedback={"rear": {"body_velocity": -1500.0, "rear_wheel_velocity": 300.0,
                                                 "rear_wheel_displacement": 2000.0}},
                        road_feedback={"rear": {"rear_wheel": -2000.0}})
    k_x, k_r, _ = law.gains(plant)
    m = plant.matrices
    b_x = np.asarray(m.B_x)
    lines = ROAD.sinusoids()
    delays = plant.contact_delays(SPEED)
    reference = method_of_steps(np.asarray(m.A) + b_x @ k_x, plant.delayed_matrices(), np.asarray(m.E) + b_x @ k_r,
                                [c.delay for c in plant.channels],
                                lambda t: np.sin(np.multiply.outer(t - delays, lines.omega) + lines.phase)
                                @ lines.amplitude, DURATION, **LOOSE)
    res = simulate(plant, ROAD, duration=DURATION, dt=2e-3, speed=SPEED, hold="cubic", force_law=law,
                         check_stability=False)
    assert _state_error(res, reference) < 2e-5
    plain = simulate(plant, ROAD, duration=DURATION, dt=2e-3, speed=SPEED, hold="cubic")
    assert _state_error(plain, reference) > 2e-3
    # the rear force output is the feedback's force
    x = res.states[0]
    u = np.column_stack([lines.evaluate(res.time - d) for d in delays])
    expected = x @ k_x[1] + u @ k_r[1]
    np.testing.assert_allclose(res.outputs["rear_force"][0], expected, rtol=0, atol=1e-9 * np.max(np.abs(expected)))


def test_delay_free_state_feedback_is_screened_by_the_closed_loop_eigenvalues():
    plant = half_car()
    # +f acts up on the wheel and down on the body: f = c v_body damps the body (skyhook)
    good = PlantForceLaw(state_feedback={"front": {"body_velocity": 2000.0}})
    bad = PlantForceLaw(state_feedback={"front": {"front_wheel_displacement": 5e5, "body_displacement": -5e5}})
    zero = np.zeros((1, 2))
    ok = simulate(plant, ROAD, duration=0.2, dt=2e-3, speed=SPEED, gains=zero, delays=zero, force_law=good)
    no = simulate(plant, ROAD, duration=0.2, dt=2e-3, speed=SPEED, gains=zero, delays=zero, force_law=bad)
    assert ok.stable.tolist() == [True] and no.stable.tolist() == [False]
    assert np.all(no.states == 0.0)
    free = simulate(plant, ROAD, duration=2.0, dt=2e-3, speed=SPEED, gains=zero, delays=zero, force_law=bad,
                          check_stability=False, keep_states=False)
    assert not free.bounded[0]


def test_force_law_from_controller_gains_is_the_named_law():
    plant = half_car()
    k_x = np.zeros((2, 8))
    k_x[0, 2] = -1500.0
    k_r = np.zeros((2, 2))
    k_r[1, 1] = 700.0
    law = PlantForceLaw.from_gains(plant, state_gain=k_x, road_gain=k_r)
    assert law.to_dict()["state_feedback"] == {"front": {"body_velocity": -1500.0}}
    assert law.to_dict()["road_feedback"] == {"rear": {"rear_wheel": 700.0}}
    back = law.gains(plant)
    np.testing.assert_array_equal(back[0], k_x)
    np.testing.assert_array_equal(back[1], k_r)


@pytest.mark.parametrize("kwargs, words", [
    ({"history": PlantHistory.constant({"body_heave": 0.1})}, r"history.state\['body_heave'\].*body_velocity"),
    ({"history": PlantHistory.from_function(lambda t: np.zeros((np.size(t), 6)))}, r"history.function returned shape"),
    ({"history": "rest"}, "history = 'rest' is not allowed: must be a PlantHistory"),
    ({"force_law": PlantForceLaw(state_feedback={"middle": {"body_velocity": 1.0}})},
     r"state_feedback\['middle'\].*actuators of 'half-car' are front, rear"),
    ({"force_law": PlantForceLaw(road_feedback={"front": {"front": 1.0}})}, r"road_feedback\['front'\]\['front'\]"),
    ({"force_law": PlantForceLaw(force_limits={"rear": 10.0}), "force_limits": {"rear": 5.0}},
     "force_limits = .* must not be given with force_law"),
    ({"force_limits": {"middle": 5.0}}, r"force_limits\['middle'\] = 5.0 is not allowed: the channels are front, rear"),
])
def test_bad_history_or_force_law_is_refused_in_one_line(kwargs, words):
    options = {"road": ROAD, "duration": 0.2, "speed": SPEED, **kwargs}
    with pytest.raises(ParameterError, match=words) as info:
        simulate(half_car(), **options)
    assert "\n" not in str(info.value)


def test_a_delayed_channel_beside_a_state_feedback_is_decided_by_the_exact_one_delay_screen():
    """The loop the simulator refused before it could be screened: its verdict is the
    screen's with the feedback folded in, stable and unstable."""
    from tdsuspension.stability import screen_loops

    plant = half_car()
    law = PlantForceLaw(state_feedback={"rear": {"body_velocity": 1500.0}})
    gains, delays = [[4000.0, 0.0], [-1e5, 0.0]], [[0.1, 0.0], [0.3, 0.0]]
    result = simulate(plant, ROAD, duration=0.2, speed=SPEED, gains=gains, delays=delays, force_law=law)
    expected = screen_loops(plant, gains, delays, state_gain=law.gains(plant)[0])
    assert result.stability_method == expected.method == ("one delay", "one delay")
    assert result.stable.tolist() == expected.stable.tolist() == [True, False]


@pytest.mark.parametrize("make, words", [
    (lambda: PlantHistory(kind="constant"), "history.state is not allowed missing for kind = 'constant'"),
    (lambda: PlantHistory(kind="rest", road_height=0.1), "history.road_height is not allowed with kind = 'rest'"),
    (lambda: PlantHistory(kind="past"), "history.kind = 'past' is not allowed"),
    (lambda: PlantHistory.constant({"body_velocity": "fast"}), r"history.state\['body_velocity'\]"),
    (lambda: PlantHistory.from_function(3.0), "history.function = 3.0 is not allowed: must be callable"),
    (lambda: PlantForceLaw(force_limits={"front": -1.0}), r"force_limits\['front'\] = -1.0 is not allowed"),
    (lambda: PlantForceLaw(state_feedback=[1.0, 2.0]), "state_feedback = .* must be a mapping"),
    (lambda: PlantHistory.equilibrium(float("nan")), "history.road_height"),
])
def test_bad_records_are_refused_when_built(make, words):
    with pytest.raises(ParameterError, match=words) as info:
        make()
    assert "\n" not in str(info.value)
