"""The stability screen with an instantaneous state feedback beside the delayed channels,
against independent verdicts: eigenvalues of the delay-free state matrix; the vehicle whose
damper and spring are changed by what the feedback adds (exact: the same verdicts and
critical delays); the argument principle and the spectral roots of the loop written by hand
for a delayed channel beside a skyhook on the half car."""

from __future__ import annotations

import numpy as np
import pytest

from tdsuspension.controllers import LQR, Skyhook
from tdsuspension.errors import ParameterError
from tdsuspension.models import load_model
from tdsuspension.stability import (
    ChannelSystem,
    analyze_stability,
    argument_principle_count,
    channel_roots,
    eigenvalue_stability,
    screen_loops,
)
from tdsuspension.stability.screen import ScreenCache
from tdsuspension.stability.state_feedback import fold_state_feedback


def _suspension_gain(plant, pairs):
    """``f_a = c (v_top - v_wheel) + k (x_top - x_wheel)`` per actuator a (+f on the wheel,
    -f on the sprung point): a damper c and a spring k beside the suspension element."""
    n = plant.n_dof
    k_x = np.zeros((len(plant.actuators), 2 * n))
    for a, (c, k) in pairs.items():
        act = plant.actuators[plant.actuator_names.index(a)]
        top = np.array(plant._node_row(act.reaction, float))
        wheel = np.array(plant._node_row(act.on, float))
        k_x[plant.actuator_names.index(a), :n] = c * (top - wheel)
        k_x[plant.actuator_names.index(a), n:] = k * (top - wheel)
    return k_x


def test_delay_free_loops_with_a_state_feedback_are_the_eigenvalues_of_the_state_matrix():
    """Random state gains, one per particle, beside random delay-free channel gains on the
    half car: the verdict of ``A + B_x K_x + sum_j g_j b_j c_j^T`` written out here."""
    plant = load_model("half-car")
    rng = np.random.default_rng(12)
    p = 40
    m = plant.matrices
    scale = np.concatenate([np.full(plant.n_dof, 3000.0), np.full(plant.n_dof, 3e4)])
    k_x = rng.normal(size=(p, len(plant.actuators), 2 * plant.n_dof)) * scale
    gains = rng.uniform(-4e4, 4e4, (p, 2))
    gains[:4] = 0.0
    delays = np.zeros_like(gains)
    delays[:4] = 0.3                       # no active channel: the state feedback alone
    cols = [plant.actuator_names.index(c.actuator) for c in plant.channels]
    expected = []
    for i in range(p):
        a = m.A + m.B_x @ k_x[i] + sum(gains[i, j] * np.outer(m.B_x[:, cols[j]], m.sensors[j]) for j in range(2))
        expected.append(eigenvalue_stability(a).stable)
    screen = screen_loops(plant, gains, delays, state_gain=k_x)
    assert screen.stable.tolist() == expected and any(expected) and not all(expected)
    assert set(screen.method) == {"delay-free"}
    # one gain for every particle, given once
    shared = screen_loops(plant, gains, delays, state_gain=k_x[7])
    alone = [screen_loops(plant, gains[i:i + 1], delays[i:i + 1], state_gain=k_x[7:8]).stable[0] for i in range(p)]
    assert shared.stable.tolist() == alone
    assert shared.stable.tolist() != screen_loops(plant, gains, delays).stable.tolist()


@pytest.mark.parametrize("model, changes, gain", [
    ("quarter-car", {"suspension": (700.0, 4000.0)}, -2e5),
    ("half-car", {"front": (500.0, 3000.0), "rear": (-250.0, 6000.0)}, -1e5),
])
def test_a_feedback_equal_to_a_damper_and_a_spring_gives_that_vehicles_verdicts_exactly(model, changes, gain):
    """Integer changes, so that both vehicles' exact matrices are the same rationals: every
    row (one delay, equal delays, distinct delays) gets the changed vehicle's verdict, which
    differs from the unchanged vehicle's on some rows, and the same critical delays."""
    plant = load_model(model)
    k_x = _suspension_gain(plant, changes)
    values = plant.parameters()
    names = {"quarter-car": {"suspension": ("c2", "k2")},
             "half-car": {"front": ("c_front", "k_front"), "rear": ("c_rear", "k_rear")}}[model]
    stiffer = plant.with_values({name: values[name] + d for a, (c, k) in changes.items()
                                 for name, d in zip(names[a], (c, k))})
    j = 0
    exact = analyze_stability(stiffer.with_channel(plant.channel_names[j], gain=gain, delay=0.05))
    critical = sorted(t for c in exact.exact.crossings for t in c.critical_delays(1.0))
    assert critical
    near = [t * f for t in critical[:6] for f in (1 - 1e-7, 1 + 1e-7)]
    rng = np.random.default_rng(3)
    rows_g, rows_t = [], []
    for t in near + list(rng.uniform(0.0, 1.0, 10)):
        g = np.zeros(len(plant.channels))
        g[j] = gain
        rows_g.append(g)
        rows_t.append(np.full(len(plant.channels), t))
    if len(plant.channels) > 1:           # equal and distinct delays on both channels
        for g, t in (([3e4, -2e4], [0.05, 0.05]), ([-6e4, -6e4], [0.04, 0.04]), ([2e4, 1e4], [0.03, 0.07]),
                     ([-9e4, 4e4], [0.1, 0.02])):
            rows_g.append(np.array(g))
            rows_t.append(np.array(t))
    gains, delays = np.array(rows_g), np.array(rows_t)
    folded = screen_loops(plant, gains, delays, state_gain=k_x, cache=ScreenCache())
    reference = screen_loops(stiffer, gains, delays, cache=ScreenCache())
    assert folded.stable.tolist() == reference.stable.tolist()
    assert folded.method == reference.method
    assert folded.stable.any() and not folded.stable.all()
    assert folded.stable.tolist() != screen_loops(plant, gains, delays, cache=ScreenCache()).stable.tolist()
    # the exact analysis of the folded loop: the changed vehicle's polynomials and delays
    loop = fold_state_feedback(plant.with_channel(plant.channel_names[j], gain=gain, delay=0.05), k_x)
    same = analyze_stability(loop)
    assert same.exact.stable_delay_intervals == exact.exact.stable_delay_intervals
    assert sorted(t for c in same.exact.crossings for t in c.critical_delays(1.0)) == critical


def _hand_written_loop(plant, k_x, gains, delays) -> ChannelSystem:
    """``M q'' + (C - B K_v) q' + (K - B K_d) q = sum_j g_j b_j y_j(t - tau_j)`` from the
    plant's float matrices."""
    m = plant.matrices
    n = plant.n_dof
    cols = [plant.actuator_names.index(c.actuator) for c in plant.channels]
    sensors = np.asarray(m.sensors)
    return ChannelSystem(M=np.asarray(m.M), C=m.C - m.B @ k_x[:, :n], K=m.K - m.B @ k_x[:, n:],
                         b=m.B[:, cols].T.copy(), d=sensors[:, n:], v=sensors[:, :n],
                         gains=np.asarray(gains, float), delays=np.asarray(delays, float),
                         names=plant.channel_names)


def test_a_delayed_channel_beside_a_skyhook_on_the_half_car_against_the_argument_principle():
    """Skyhook per actuator (and LQR) beside one or two delayed channels: the screen's verdict
    (exact one-delay and common-delay analyses, spectral method) against the number of roots
    with Re s > 0 by the argument principle and by the spectral roots of the loop written out
    here."""
    plant = load_model("half-car")
    skyhook, _ = Skyhook(c_sky=2500.0).plant_gains(plant)
    rows = [(skyhook, [-1e5, 0.0], [0.05, 0.0]), (skyhook, [-1e5, 0.0], [0.3, 0.0]),
            (skyhook, [0.0, 1e5], [0.0, 0.12]), (skyhook, [0.0, -2e5], [0.0, 0.02]),
            (skyhook, [3e4, -2e4], [0.05, 0.05]), (skyhook, [-1e5, -1e5], [0.06, 0.06]),
            (skyhook, [2e4, 1e4], [0.03, 0.07]), (skyhook, [-1.5e5, 4e4], [0.1, 0.02])]
    lqr, _ = LQR().plant_gains(plant)
    rows += [(lqr, [-1e5, 0.0], [0.05, 0.0]), (lqr, [2e5, -3e4], [0.04, 0.09])]
    k_x = np.array([r[0] for r in rows])
    gains = np.array([r[1] for r in rows])
    delays = np.array([r[2] for r in rows])
    screen = screen_loops(plant, gains, delays, state_gain=k_x, cache=ScreenCache())
    assert {"one delay", "equal delays", "several delays"} <= set(screen.method)
    for i in range(len(rows)):
        system = _hand_written_loop(plant, k_x[i], gains[i], delays[i])
        count = argument_principle_count(system)
        spectral = channel_roots(system)
        assert count.count is not None and count.count == spectral.unstable_count, i
        assert screen.stable[i] == (count.count == 0), (i, screen.method[i], count.count)
    assert screen.stable.any() and not screen.stable.all()


@pytest.mark.parametrize("state_gain, words", [
    (np.zeros((1, 3)), r"state_gain of shape \(1, 3\) is not allowed for particle 0"),
    ([np.zeros((1, 4))] * 3, "state_gain with 3 gains is not allowed for 2 particles"),
    ("K", "state_gain = 'K' is not allowed"),
])
def test_bad_state_gains_are_refused_naming_the_argument(state_gain, words):
    plant = load_model("quarter-car")
    with pytest.raises(ParameterError, match=words):
        screen_loops(plant, [[1.0], [2.0]], [[0.1], [0.1]], state_gain=state_gain)


def test_a_row_whose_state_gain_is_not_finite_is_invalid_not_raised():
    plant = load_model("quarter-car")
    k = np.zeros((2, 1, 4))
    k[1, 0, 0] = np.nan
    screen = screen_loops(plant, [[1000.0], [1000.0]], [[0.1], [0.1]], state_gain=k)
    assert screen.method == ("one delay", "invalid") and not screen.stable[1]
    assert "state gain" in screen.verdict(1).note


def test_a_delay_free_root_on_the_axis_up_to_rounding_is_not_stable():
    """A quarter car damped by 1e-9 N s/m: its roots' real parts (about -1e-11 1/s) are
    rounding beside |A| ~ 5e3 1/s. The screen gives eigenvalue_stability's verdict (the
    controllers' test before a run), not the sign of a rounded real part."""
    plant = load_model("quarter-car").with_values({"c2": 1e-9})
    a = np.asarray(plant.matrices.A)
    assert -1e-9 < np.linalg.eigvals(a).real.max() < 0
    screen = screen_loops(plant, [[0.0], [0.0]], [[0.0], [0.1]])
    assert screen.stable.tolist() == [False, False] == [eigenvalue_stability(a).stable] * 2
    assert screen.method == ("delay-free", "delay-free")
    damped = load_model("quarter-car")
    assert screen_loops(damped, [[0.0]], [[0.0]]).stable.tolist() == [eigenvalue_stability(damped.matrices.A).stable]
