"""The batched stability screen against independent verdicts: one exact stability-switch
analysis per gain, Lambert W for the scalar delay equation, eigenvalues of the delay-free
loop, the spectral and argument-principle verdict for several channels."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from scipy.special import lambertw

from tdsuspension.errors import ParameterError
from tdsuspension.models import load_model
from tdsuspension.plant import modes
from tdsuspension.stability import analyze_stability, analyze_quasi_polynomial, screen_loops
from tdsuspension.stability.characteristic import plant_characteristic
from tdsuspension.stability.screen import ScreenCache
from tdsuspension.stability.gain_engine import _GainEngine, characteristic_engine, engine_counts


def _reference_points(plant, channel: str, gains, rng):
    """(gains, delays, verdicts) of one exact analysis per gain: random delays, and delays a
    relative 1e-7 either side of every critical delay (where roots cross the axis)."""
    exact = plant_characteristic(plant.with_channels(gains=np.zeros(len(plant.channels))), channel=channel)
    g_out, t_out, v_out = [], [], []
    for g in gains:
        analysis = analyze_quasi_polynomial(exact.at_gain(float(g)))
        near = [t * f for c in analysis.crossings for t in c.critical_delays(1.5)[:3] for f in (1 - 1e-7, 1 + 1e-7)]
        taus = np.concatenate([rng.uniform(0.0, 1.5, 6), [0.0], near])
        g_out.append(np.full(taus.size, float(g)))
        t_out.append(taus)
        v_out.append(analysis.is_stable(taus))
    return np.concatenate(g_out), np.concatenate(t_out), np.concatenate(v_out)


@pytest.mark.parametrize("model, channel, low, high", [
    ("quarter-car", "suspension", -3e5, 3e5),
    ("half-car", "front", -1.5e5, 1.5e5),
    ("half-car", "rear", -1.5e5, 1.5e5),
])
def test_one_delay_screen_equals_one_exact_analysis_per_gain(model, channel, low, high):
    """Random gains (also past the 200 evaluations after which the engine answers from its
    exact breakpoint tables) and delays on both sides of the critical delays."""
    rng = np.random.default_rng(sum(map(ord, model + channel)))
    plant = load_model(model)
    g, tau, expected = _reference_points(plant, channel, rng.uniform(low, high, 12 if model == "quarter-car" else 7),
                                         rng)
    j = plant.channel_names.index(channel)
    gains = np.zeros((g.size, len(plant.channels)))
    delays = np.full(gains.shape, 0.05)
    gains[:, j], delays[:, j] = g, tau
    cache = ScreenCache()
    screen = screen_loops(plant, gains, delays, cache=cache)
    assert g.size >= 80 and expected.any() and not expected.all()
    np.testing.assert_array_equal(screen.stable, expected)
    delayed = tau > 0
    assert {screen.method[i] for i in np.flatnonzero(delayed)} == {"one delay"}
    assert {screen.method[i] for i in np.flatnonzero(~delayed)} == {"delay-free"}
    # more gains than the engine's table threshold: the tables answer, still exact
    many = rng.uniform(low, high, 300)
    taus = rng.uniform(0.0, 1.0, 300)
    gains = np.zeros((300, len(plant.channels)))
    gains[:, j] = many
    delays = np.full(gains.shape, 0.05)
    delays[:, j] = taus
    again = screen_loops(plant, gains, delays, cache=cache).stable
    exact = plant_characteristic(plant.with_channels(gains=np.zeros(len(plant.channels))), channel=channel)
    assert characteristic_engine(exact.p, exact.q_per_gain)._tables
    # every gain counted on its own by Sturm sequences (an engine that never builds tables)
    alone = _GainEngine(exact.p, exact.q_per_gain)
    counts = np.array([alone.exact_counts(float(x)) for x in many])
    assert alone._tables is None
    np.testing.assert_array_equal(characteristic_engine(exact.p, exact.q_per_gain).batch_counts(many), counts)
    picks = rng.choice(300, 5, replace=False)
    reference = [bool(analyze_quasi_polynomial(exact.at_gain(float(many[i]))).is_stable(taus[i])) for i in picks]
    assert again[picks].tolist() == reference


def test_the_engine_on_the_scalar_delay_equation_against_lambert_w():
    """``x' = a x + b x(t - tau)``: the roots are ``a + W_k(b tau e^{-a tau}) / tau``; the
    number with Re s > 0 over the branches against the engine's exact count, and the
    stability boundary against ``tau* = arccos(-a / b) / sqrt(b^2 - a^2)``."""
    for a, b in ((Fraction(-1, 2), Fraction(-2)), (Fraction(1, 4), Fraction(-3)), (Fraction(-1), Fraction(-1, 2))):
        eng = characteristic_engine((-a, 1), (-1,))
        tau = np.concatenate([np.linspace(0.0, 6.0, 61)[1:], [0.37, 1.91]])
        counts, marginal = engine_counts(eng, np.full(tau.shape, float(b)), tau)
        assert not marginal.any()
        for t, n in zip(tau, counts):
            roots = float(a) + lambertw(float(b) * t * math.exp(-float(a) * t), np.arange(-40, 41)) / t
            assert int(np.sum(roots.real > 0)) == n, (a, b, t)
        if -b > abs(a):
            star = math.acos(-a / b) / math.sqrt(b * b - a * a)
            near = np.array([star * (1 - 1e-9), star * (1 + 1e-9)])
            counts, _ = engine_counts(eng, np.full(2, float(b)), near)
            assert counts.tolist() == [0, 2]             # stable at tau = 0 (a + b < 0), a pair crosses
        else:
            assert np.all(counts == 0)                    # |b| < -a: stable for every delay


def test_delay_free_rows_are_the_eigenvalues_of_the_closed_loop():
    plant = load_model("half-car")
    rng = np.random.default_rng(5)
    gains = np.column_stack([rng.uniform(-3e5, 3e5, 30), rng.uniform(-3e5, 3e5, 30)])
    gains[:3] = 0.0
    delays = np.zeros_like(gains)
    delays[:3] = 0.2                     # no active channel: the passive vehicle whatever the delay
    screen = screen_loops(plant, gains, delays)
    expected = [modes(plant.with_channels(gains=g, delays=t), closed_loop=True).stable
                for g, t in zip(gains, delays)]
    assert screen.stable.tolist() == expected and any(expected) and not all(expected)
    assert set(screen.method) == {"delay-free"}
    assert np.all(screen.agree == -1) and screen.verdict(0).agree is None


def test_several_channels_equal_and_distinct_delays_against_the_plant_analysis():
    plant = load_model("half-car")
    rows = [([3000.0, 2000.0], [0.02, 0.03]), ([3000.0, 2000.0], [0.03, 0.03]), ([-2e5, -2e5], [0.05, 0.08]),
            ([-2e5, -2e5], [0.05, 0.05]), ([40000.0, -30000.0], [0.12, 0.0731])]
    gains = np.array([r[0] for r in rows])
    delays = np.array([r[1] for r in rows])
    screen = screen_loops(plant, gains, delays)
    expected = [analyze_stability(plant.with_channels(gains=g, delays=t)) for g, t in rows]
    assert screen.stable.tolist() == [e.stable for e in expected]
    assert screen.method == tuple(e.method for e in expected)
    assert screen.stable.any() and not screen.stable.all()
    for i, e in enumerate(expected):
        if e.method == "several delays":
            assert screen.verdict(i).agree == e.agree and screen.verdict(i).note == e.note


def test_invalid_rows_are_reported_not_raised_and_plants_may_differ_per_row():
    base = load_model("quarter-car")
    soft = base.with_values({"k2": 9000.0, "c2": 600.0})
    gains = np.array([[5000.0], [np.nan], [-2e5], [-2e5], [1e4]])
    delays = np.array([[0.05], [0.1], [-0.1], [0.3], [np.inf]])
    plants = [base, base, soft, soft, base]
    screen = screen_loops(plants, gains, delays)
    assert screen.method[1] == screen.method[2] == screen.method[4] == "invalid"
    assert not screen.stable[[1, 2, 4]].any() and screen.valid.tolist() == [True, False, False, True, False]
    assert screen.verdict(1).note
    for plant, i in ((base, 0), (soft, 3)):
        alone = screen_loops(plant, gains[i:i + 1], delays[i:i + 1])
        exact = plant_characteristic(plant, channel="suspension").at_gain(gains[i, 0])
        assert screen.stable[i] == alone.stable[0] == analyze_quasi_polynomial(exact).is_stable(delays[i, 0])
    assert screen.to_dict()["method"][1] == "invalid"


@pytest.mark.parametrize("plants, gains, delays, words", [
    ("car", [[1.0]], [[0.1]], "plants = 'car'"),
    (None, [[1.0, 2.0]], [[0.1, 0.2]], r"gains of shape \(1, 2\)"),
    (None, [[1.0]], [[0.1], [0.2]], r"delays of shape \(2, 1\)"),
    ("two", [[1.0]] * 3, [[0.1]] * 3, "2 plants are not allowed for 3 particles"),
])
def test_bad_batches_are_refused_naming_the_argument(plants, gains, delays, words):
    plant = load_model("quarter-car")
    given = {None: plant, "two": [plant, plant]}.get(plants, plants)
    with pytest.raises(ParameterError, match=words):
        screen_loops(given, gains, delays)


def test_a_variant_plant_keeps_the_description_and_checks_the_channel():
    plant = load_model("half-car")
    variant = plant.with_channels(gains=[1000.0, -2000.0], delays=[0.01, 0.02])
    checked = plant.with_channel("front", gain=1000.0, delay=0.01).with_channel("rear", gain=-2000.0, delay=0.02)
    import dataclasses

    rebuilt = dataclasses.replace(plant, channels=variant.channels)      # validated from scratch
    assert variant == checked == rebuilt
    for key in ("A", "B_x", "sensors", "C_y"):
        np.testing.assert_array_equal(getattr(variant.matrices, key), getattr(rebuilt.matrices, key))
    assert plant == load_model("half-car") and plant.channels != variant.channels      # the original untouched
    with pytest.raises(ParameterError, match="delay"):
        plant.with_channels(delays=[0.01, -1.0])
    with pytest.raises(ParameterError, match="gains of length 1"):
        plant.with_channels(gains=[1.0])


HALF_CAR_STUDY = """
format = 1
name = "half-car-load"
model = "half-car"
road = "random"
evaluator = "spectral"
seed = 4
samples = 2
sampling = "random"

[factors]
body = { distribution = "uniform", low = 600.0, high = 900.0 }

[[controller]]
name = "delay"
channel = "front"
g = 3000.0
tau = 0.02
"""


def test_a_study_screens_loops_of_several_channels_on_its_member_vehicles():
    """Both channels active on each member's half car (a study's vehicles differ): equal
    and distinct delays decided as the plant analysis decides them, where the study's
    check refused them before."""
    from tdsuspension.studies import members, parse_study
    from tdsuspension.studies.evaluators import loop_stable, member_plant, swarm_stable

    study = parse_study(HALF_CAR_STUDY)
    gains = np.array([[3000.0, 2000.0], [3000.0, 2000.0], [-2e5, -2e5], [-2e5, -2e5]])
    delays = np.array([[0.02, 0.03], [0.03, 0.03], [0.05, 0.08], [0.05, 0.05]])
    seen = []
    for member in members(study):
        plant = member_plant(study, member)
        cache: dict = {}
        batch = swarm_stable(plant, 0, gains, delays, cache=cache)
        one_by_one = [loop_stable(plant, g, t, cache=cache) for g, t in zip(gains, delays)]
        expected = [analyze_stability(plant.with_channels(gains=g, delays=t)).stable
                    for g, t in zip(gains, delays)]
        assert batch.tolist() == one_by_one == expected
        seen.extend(expected)
    assert any(seen) and not all(seen)
    assert len({member_plant(study, m).parameters()["body"] for m in members(study)}) == 2
