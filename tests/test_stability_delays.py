"""Several delayed channels: collocation, argument principle, equal-delay exact analysis,
checked against closed forms, decoupled loops and the exact one-delay analysis."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

from tdsuspension.models import load_model
from tdsuspension.plant import Actuator, Channel, Damper, Mass, Plant, Point, RigidBody, Spring
from tdsuspension.stability.characteristic import plant_quasi_polynomial
from tdsuspension.stability.delays import (
    StateDelaySystem,
    argument_principle_count,
    channel_roots,
    channel_system,
)
from tdsuspension.stability.equal_delays import analyze_equal_delays
from tdsuspension.stability import analyze_stability
from tdsuspension.stability.switching import analyze_quasi_polynomial


def scalar(gains, delays):
    """``x' = sum_j g_j x(t - tau_j)``."""
    m = len(gains)
    return StateDelaySystem(A=[[0.0]], B=[[1.0] * m], Cs=[[1.0]] * m, gains=gains, delays=delays)


def verdicts(system):
    r = channel_roots(system)
    return r, argument_principle_count(system)


# ---------------------------------------------------------------------- closed forms
@pytest.mark.parametrize("delta", [0.2, 0.5])
def test_two_equal_gain_delays_against_their_closed_boundary(delta):
    # x' = -a (x(t - t1) + x(t - t2)): s + 2 a e^{-s sigma} cos(s delta) = 0 with
    # sigma = (t1 + t2)/2, delta = (t1 - t2)/2; the first crossing has w = 2 a cos(w delta)
    # and w sigma = pi/2, so the loop is stable for sigma < pi / (2 w)
    a = 1.0
    w = brentq(lambda x: x - 2 * a * math.cos(x * delta), 1e-9, 2 * a)
    sigma = math.pi / (2 * w)
    for factor, unstable in ((0.97, 0), (1.03, 2)):
        s = factor * sigma
        r, arg = verdicts(scalar([-a, -a], [s + delta, s - delta]))
        assert r.converged and r.unstable_count == unstable and arg.count == unstable
    # on the boundary the rightmost root is i w itself
    r = channel_roots(scalar([-a, -a], [sigma + delta, sigma - delta]))
    assert r.rightmost == pytest.approx(1j * w, abs=1e-9)


@pytest.mark.parametrize(("a", "b"), [(0.5, 1.0), (-0.5, 2.0)])
def test_hayes_equation_as_an_instantaneous_and_a_delayed_channel(a, b):
    # x' = -a x - b x(t - tau), b > |a|: stable iff tau < arccos(-a/b) / sqrt(b^2 - a^2)
    critical = math.acos(-a / b) / math.sqrt(b * b - a * a)
    for factor, unstable in ((0.98, 0), (1.02, 2)):
        r, arg = verdicts(scalar([-a, -b], [0.0, factor * critical]))
        assert r.unstable_count == unstable and arg.count == unstable
    r = channel_roots(scalar([-a, -b], [0.0, critical]))
    assert r.rightmost == pytest.approx(1j * math.sqrt(b * b - a * a), abs=1e-9)


def test_hayes_delay_independent_case_stays_stable_for_long_delays():
    r, arg = verdicts(scalar([-2.0, -1.0], [0.0, 30.0]))     # a > |b|
    assert r.unstable_count == 0 and arg.count == 0 and r.abscissa < 0


# ---------------------------------------------------------------------- decoupled loops
def two_quarter_cars() -> Plant:
    """Two quarter cars side by side, nothing between them, one channel each."""
    parts = {}
    for name, m_body, k in (("left", 300.0, 16000.0), ("right", 380.0, 21000.0)):
        parts[name] = dict(
            masses=(Mass(name=f"{name}_body", mass=m_body), Mass(name=f"{name}_wheel", mass=40.0)),
            springs=(Spring(name=f"k_{name}", between=(f"{name}_body", f"{name}_wheel"), stiffness=k),
                     Spring(name=f"kt_{name}", between=(f"{name}_wheel", "road"), stiffness=190000.0)),
            dampers=(Damper(name=f"c_{name}", between=(f"{name}_body", f"{name}_wheel"), damping=1200.0),),
            actuators=(Actuator(name=name, on=f"{name}_wheel", reaction=f"{name}_body"),),
            channels=(Channel(name=name, actuator=name, sensor=f"{name}_wheel.displacement"),))
    return Plant(name="pair", **{key: parts["left"][key] + parts["right"][key] for key in parts["left"]})


def alone(plant: Plant, keep: str) -> Plant:
    return plant.with_channel(next(c for c in plant.channel_names if c != keep), gain=0.0)


@pytest.mark.parametrize(("gains", "delays"), [((-9e4, 6e4), (0.02, 0.09)), ((1.5e5, -1.2e5), (0.11, 0.04))])
def test_decoupled_channels_give_the_union_of_their_roots(gains, delays):
    pair = two_quarter_cars()
    for name, g, t in zip(pair.channel_names, gains, delays):
        pair = pair.with_channel(name, gain=g, delay=t)
    both = channel_roots(pair, count=10)
    singles = [channel_roots(alone(pair, name), count=10) for name in pair.channel_names]
    exact = [analyze_quasi_polynomial(plant_quasi_polynomial(alone(pair, name))) for name in pair.channel_names]
    # the single loops see the other car passive, whose roots are common to both runs
    union = np.concatenate([s.roots for s in singles])
    for root in both.roots:
        assert np.min(np.abs(union - root)) <= 1e-8 * max(1.0, abs(root))
    counts = [int(e.unstable_root_count(t)) for e, t in zip(exact, delays)]
    assert both.unstable_count == sum(counts)
    assert argument_principle_count(pair).count == sum(counts)
    assert sum(counts) > 0 or both.abscissa < 0


# ---------------------------------------------------------------------- symmetric half car
A_HALF, BODY, INERTIA = 1.4, 700.0, 1100.0
WHEEL, K, C, KT = 40.0, 20000.0, 1100.0, 200000.0


def symmetric_half_car(gain: float, delay: float) -> Plant:
    points, masses, springs, dampers, actuators, channels = [], [], [], [], [], []
    for name, x in (("front", A_HALF), ("rear", -A_HALF)):
        points.append(Point(name=f"{name}_corner", body="body", x=x))
        masses.append(Mass(name=f"{name}_wheel", mass=WHEEL, x=x))
        springs += [Spring(name=f"k_{name}", between=(f"{name}_corner", f"{name}_wheel"), stiffness=K),
                    Spring(name=f"kt_{name}", between=(f"{name}_wheel", "road"), stiffness=KT)]
        dampers.append(Damper(name=f"c_{name}", between=(f"{name}_corner", f"{name}_wheel"), damping=C))
        actuators.append(Actuator(name=name, on=f"{name}_wheel", reaction=f"{name}_corner"))
        channels.append(Channel(name=name, actuator=name, sensor=f"{name}_wheel.displacement",
                                gain=gain, delay=delay))
    return Plant(name="symmetric-half-car", bodies=(RigidBody(name="body", mass=BODY, pitch_inertia=INERTIA),),
                 points=tuple(points), masses=tuple(masses), springs=tuple(springs), dampers=tuple(dampers),
                 actuators=tuple(actuators), channels=tuple(channels))


def corner_loop(body_mass: float, gain: float, delay: float) -> Plant:
    """Heave (body m/2) or pitch (body I / (2 a^2)) of the symmetric half car, as a quarter car."""
    return Plant(name="corner", masses=(Mass(name="body", mass=body_mass), Mass(name="wheel", mass=WHEEL)),
                 springs=(Spring(name="k", between=("body", "wheel"), stiffness=K),
                          Spring(name="kt", between=("wheel", "road"), stiffness=KT)),
                 dampers=(Damper(name="c", between=("body", "wheel"), damping=C),),
                 actuators=(Actuator(name="a", on="wheel", reaction="body"),),
                 channels=(Channel(name="a", actuator="a", sensor="wheel.displacement", gain=gain, delay=delay),))


@pytest.mark.parametrize("gain", [-1.2e5, 9e4])
def test_symmetric_half_car_splits_into_heave_and_pitch_one_delay_loops(gain):
    hc = analyze_equal_delays(symmetric_half_car(gain, 0.05))
    loops = [analyze_quasi_polynomial(plant_quasi_polynomial(corner_loop(m, gain, 0.05)))
             for m in (BODY / 2, INERTIA / (2 * A_HALF**2))]
    omegas = sorted(c.omega for loop in loops for c in loop.crossings)
    assert [c.omega for c in hc.crossings] == pytest.approx(omegas, rel=1e-10)
    want = {round(c.omega, 6): (c.direction, c.theta) for loop in loops for c in loop.crossings}
    for c in hc.crossings:
        direction, theta = want[round(c.omega, 6)]
        assert c.direction == direction and c.theta == pytest.approx(theta, abs=1e-9)
    taus = np.linspace(0.003, 0.4, 60)
    assert np.array_equal(hc.unstable_root_count(taus), sum(loop.unstable_root_count(taus) for loop in loops))
    assert np.array_equal(hc.is_stable(taus), loops[0].is_stable(taus) & loops[1].is_stable(taus))
    # and the spectra: every root of the half car is a root of one of the two loops
    for tau in (0.02, 0.2):
        roots = channel_roots(symmetric_half_car(gain, tau), count=8).roots
        union = np.concatenate([channel_roots(corner_loop(m, gain, tau), count=8).roots
                                for m in (BODY / 2, INERTIA / (2 * A_HALF**2))])
        for root in roots[:6]:
            assert np.min(np.abs(union - root)) <= 1e-7 * abs(root)


def test_equal_delay_analysis_of_one_channel_is_the_one_delay_analysis():
    plant = load_model("seat-quarter-car").with_channel("suspension", gain=-1.1e5, delay=0.03)
    ours = analyze_equal_delays(plant)
    ref = analyze_quasi_polynomial(plant_quasi_polynomial(plant))
    assert [c.omega for c in ours.crossings] == pytest.approx([c.omega for c in ref.crossings], rel=1e-12)
    assert [c.direction for c in ours.crossings] == [c.direction for c in ref.crossings]
    flat = lambda intervals: [x for pair in intervals for x in pair]  # noqa: E731
    assert flat(ours.stable_delay_intervals) == pytest.approx(flat(ref.stable_delay_intervals), rel=1e-9)


# ---------------------------------------------------------------------- random designs
@settings(max_examples=12, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(g=st.tuples(st.floats(-2e5, 2e5), st.floats(-2e5, 2e5)),
       tau=st.tuples(st.floats(0.0, 0.3), st.floats(0.001, 0.3)))
def test_spectral_counts_match_the_argument_principle_on_random_half_cars(g, tau):
    plant = load_model("half-car").with_channel("front", gain=g[0], delay=tau[0]) \
        .with_channel("rear", gain=g[1], delay=tau[1])
    r = channel_roots(plant)
    arg = argument_principle_count(plant)
    assert arg.count is not None and r.converged
    assert r.unstable_count == arg.count
    assert np.all(r.residuals < 1e-12)


def test_a_gain_below_rounding_of_the_plant_leaves_the_delay_free_roots_converged():
    # The delayed term 5e-196 b c^T cannot move a root; its history block alone would add
    # collocation eigenvalues that never settle (found by the random-designs test).
    base = load_model("half-car").with_channel("front", gain=0.0, delay=0.0)
    tiny = base.with_channel("rear", gain=5.139220003952326e-196, delay=0.25)
    r = channel_roots(tiny)
    free = channel_roots(base.with_channel("rear", gain=0.0, delay=0.25))
    assert r.converged and r.unstable_count == argument_principle_count(tiny).count == 0
    np.testing.assert_allclose(r.roots[:6], free.roots[:6], rtol=1e-12)


def test_full_car_with_four_delays_agrees_between_the_methods():
    fc = load_model("full-car")
    for name, g, t in zip(fc.channel_names, (3e4, -2e4, 1e5, -1.5e5), (0.01, 0.02, 0.03, 0.05)):
        fc = fc.with_channel(name, gain=g, delay=t)
    result = analyze_stability(fc)
    assert result.method == "several delays" and result.agree
    assert result.spectrum.unstable_count == result.argument.count


def test_plant_stability_reports_disagreement():
    from dataclasses import replace

    plant = load_model("half-car").with_channel("front", gain=-1e5, delay=0.05) \
        .with_channel("rear", gain=-8e4, delay=0.03)
    result = analyze_stability(plant)
    assert result.agree and result.note == "" and result.unstable_roots == 2 and not result.stable
    wrong = replace(result, argument=replace(result.argument, count=0))
    assert not wrong.agree and "disagree" in wrong.note and wrong.unstable_roots is None
    assert wrong.to_dict()["methods_agree"] is False and not wrong.stable


def test_channel_system_of_the_paper_model_has_the_exact_characteristic_function():
    plant = load_model("seat-quarter-car").with_channel("suspension", gain=-4e4, delay=0.07)
    qp = plant_quasi_polynomial(plant)
    s = np.array([0.3 + 2j, -1 + 40j, 5.0])
    assert channel_system(plant).determinant(s) == pytest.approx(qp(s, 0.07), rel=1e-10)


def test_bad_inputs_are_refused_naming_the_argument():
    from tdsuspension.errors import ParameterError

    with pytest.raises(ParameterError, match="plant = None"):
        analyze_equal_delays(None)
    with pytest.raises(ParameterError, match="plant = None"):
        channel_roots(None)
    plant = load_model("half-car").with_channel("front", gain=1e4, delay=0.01).with_channel("rear", gain=1e4,
                                                                                           delay=0.02)
    with pytest.raises(ParameterError, match="delays differ"):
        analyze_equal_delays(plant)
    with pytest.raises(ParameterError, match="'middle'"):
        analyze_equal_delays(plant, channels=["middle"])
    with pytest.raises(ParameterError, match="delays must be >= 0"):
        StateDelaySystem(A=[[0.0]], B=[[1.0]], Cs=[[1.0]], gains=[1.0], delays=[-1.0])


def test_a_root_on_the_axis_leaves_the_argument_count_undecided():
    # x' = -x(t - pi/2) has the roots +-i exactly
    on = argument_principle_count(scalar([-1.0], [math.pi / 2]))
    assert on.count is None and on.on_axis
    off = argument_principle_count(scalar([-1.0], [math.pi / 2 * (1 - 1e-3)]))
    assert off.count == 0 and not off.on_axis
