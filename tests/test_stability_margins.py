"""Delay and gain margins, against the exact stability switches and the exact counts."""

from __future__ import annotations

import numpy as np
import pytest

from tdsuspension.models import load_model
from tdsuspension.stability.characteristic import plant_quasi_polynomial
from tdsuspension.stability.delays import channel_roots, channel_system
from tdsuspension.stability import stability_margins
from tdsuspension.stability.margins import delay_independent, delay_margin, gain_margin
from tdsuspension.stability.switching import analyze_quasi_polynomial


def paper(gain: float, delay: float):
    return load_model("seat-quarter-car").with_channel("suspension", gain=gain, delay=delay)


def exact_stable(plant) -> bool:
    channel = plant.channels[0]
    return bool(analyze_quasi_polynomial(plant_quasi_polynomial(plant)).is_stable(channel.delay))


@pytest.mark.parametrize(("gain", "delay"), [(-1.1e5, 0.06), (-1.1e5, 0.17), (-3e5, 0.003)])
def test_one_channel_delay_margin_is_the_exact_stable_interval(gain, delay):
    exact = analyze_quasi_polynomial(plant_quasi_polynomial(paper(gain, delay)))
    lo, hi = next((lo, hi) for lo, hi in exact.stable_delay_intervals if lo <= delay < (hi or np.inf))
    margin = delay_margin(paper(gain, delay))
    assert margin.lower == pytest.approx(lo / delay, rel=1e-9, abs=1e-12)
    assert margin.upper == pytest.approx(hi / delay, rel=1e-9)
    assert margin.complete and not margin.unbounded


def test_delay_independent_design_has_an_unbounded_delay_margin():
    plant = paper(18815.1535, 0.868044)
    assert analyze_quasi_polynomial(plant_quasi_polynomial(plant)).delay_independent
    margin = delay_margin(plant)
    assert margin.lower == 0.0 and margin.upper is None and margin.unbounded
    assert stability_margins(plant).to_dict()["delay_margin"]["upper"] is None


@pytest.mark.parametrize(("gain", "delay"), [(-1.1e5, 0.06), (4e4, 0.02)])
def test_one_channel_gain_margin_bounds_are_exact_switches(gain, delay):
    margin = gain_margin(paper(gain, delay))
    assert margin.complete
    for bound in (margin.lower, margin.upper):
        inside = 1 + (bound - 1) * (1 - 1e-6)
        outside = 1 + (bound - 1) * (1 + 1e-6)
        assert exact_stable(paper(gain * inside, delay))
        assert not exact_stable(paper(gain * outside, delay))
    for k in np.linspace(margin.lower, margin.upper, 9)[1:-1]:
        assert exact_stable(paper(gain * k, delay))


def half_car(g, tau):
    plant = load_model("half-car")
    for name, gi, ti in zip(plant.channel_names, g, tau):
        plant = plant.with_channel(name, gain=gi, delay=ti)
    return plant


def spectral_unstable(plant) -> int:
    return channel_roots(plant).unstable_count


def test_common_delay_margin_of_distinct_delays_brackets_the_switches():
    plant = half_car((-21657.8, -82967.4), (0.0262, 0.0398))
    system = channel_system(plant)
    assert not delay_independent(system)
    margin = delay_margin(plant)
    assert margin.complete and margin.method.startswith("crossings of the torus")
    for bound in (margin.lower, margin.upper):
        for factor, unstable in ((1 - 1e-3 * np.sign(bound - 1), False), (1 + 1e-3 * np.sign(bound - 1), True)):
            scaled = system.with_values(delays=system.delays * bound * factor)
            assert (channel_roots(scaled).unstable_count > 0) == unstable


def test_common_delay_margin_with_equal_delays_is_exact():
    plant = half_car((-1e5, -8e4), (0.05, 0.05))
    margin = delay_margin(plant)
    assert margin.method == "exact, one common delay"
    assert margin.lower == pytest.approx(0.0445007 / 0.05, rel=1e-5)
    assert margin.upper == pytest.approx(0.0885644 / 0.05, rel=1e-5)


def test_common_gain_margin_of_two_channels_brackets_the_switches():
    plant = half_car((-21657.8, -82967.4), (0.0262, 0.0398))
    margin = gain_margin(plant)
    system = channel_system(plant)
    for bound in (margin.lower, margin.upper):
        inside = system.with_values(gains=system.gains * (1 + (bound - 1) * (1 - 1e-4)))
        outside = system.with_values(gains=system.gains * (1 + (bound - 1) * (1 + 1e-4)))
        assert channel_roots(inside).unstable_count == 0 and channel_roots(outside).unstable_count > 0


def test_margins_of_an_unstable_loop_are_empty():
    out = stability_margins(paper(-1.1e5, 0.03)).to_dict()
    assert out["delay_margin"] == {"lower": None, "upper": None, "unbounded": False, "stable": False}
    assert out["gain_margin"]["stable"] is False
