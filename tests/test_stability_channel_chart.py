"""Stability charts over two channel parameters, against the exact equal-delay analysis."""

from __future__ import annotations

import numpy as np
import pytest

from cli_helpers import assert_one_line_error, run_cli, run_json

from tdsuspension.errors import ParameterError
from tdsuspension.models import load_model
from tdsuspension.stability.channel_chart import channel_chart
from tdsuspension.stability.equal_delays import analyze_equal_delays


def half_car(tau: float = 0.05):
    return load_model("half-car").with_channel("front", gain=-1e5, delay=tau).with_channel("rear", gain=-8e4,
                                                                                          delay=tau)


def test_the_diagonal_of_a_delay_chart_is_the_exact_common_delay_verdict():
    taus = np.linspace(0.0, 0.1, 11)
    chart = channel_chart(half_car(), x="tau_front", y="tau_rear", x_values=taus, y_values=taus)
    exact = analyze_equal_delays(half_car())
    switches = np.array(exact.switch_delays)
    for i, tau in enumerate(taus):
        if switches.size and np.min(np.abs(switches - tau)) < 2e-3:
            continue              # too close to a switch for a fixed discretisation
        assert chart.stable[i, i] == bool(exact.is_stable(tau)), tau
    assert 0 < chart.stable_fraction < 1
    assert chart.point == pytest.approx({"x": 0.05, "y": 0.05, "spectral_abscissa": chart.point["spectral_abscissa"],
                                         "stable": True})


def test_chart_refuses_unknown_or_repeated_parameters():
    with pytest.raises(ParameterError, match="tau_front"):
        channel_chart(half_car(), x="tau_middle", y="tau_rear", x_values=[0.0, 0.1], y_values=[0.0, 0.1])
    with pytest.raises(ParameterError, match="same parameter"):
        channel_chart(half_car(), x="g_rear", y="g_rear", x_values=[0.0, 1.0], y_values=[0.0, 1.0])


def test_chart_on_the_command_line(tmp_path):
    target = tmp_path / "chart.png"
    out = run_json("stability", "--model", "half-car", "--channel", "front:g=-1e5,tau=0.05", "--channel",
                   "rear:g=-8e4,tau=0.05", "--chart", "g_front,g_rear", "--chart-resolution", "4", "3",
                   "--chart-grids", "--plot", str(target))
    assert out["x"] == "g_front" and out["resolution"] == [4, 3]
    assert np.array(out["spectral_abscissa"]).shape == (4, 3)
    assert target.read_bytes()[:4] == b"\x89PNG"
    assert_one_line_error(run_cli("stability", "--model", "half-car", "--chart", "tau_front,tau_front"),
                          "--chart = 'tau_front,tau_front'", "tau_rear")
    assert_one_line_error(run_cli("stability", "--model", "half-car", "--chart", "tau_front,tau_rear",
                                  "--chart-x", "0.1:0"), "--chart-x = '0.1:0'", "HI > LO")
    assert_one_line_error(run_cli("stability", "--chart-y", "0:1"), "--chart-y", "without --chart")
