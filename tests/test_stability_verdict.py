"""One stability verdict everywhere: the modal analysis, the stationary response, the
stability screen and the controllers decide a loop alike, and a controller's verdict on a
delayed loop carries its rightmost roots (against Lambert W and the characteristic
equation)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.special import lambertw

from tdsuspension.controllers import Skyhook, StateFeedback, plant_loop_stability
from tdsuspension.errors import StabilityError
from tdsuspension.models import load_model
from tdsuspension.plant import Actuator, Channel, Damper, Mass, Output, Plant, Spring, modes
from tdsuspension.stability import analyze_stability, screen_loops
from tdsuspension.stationary import RoadSpectrum, stationary_rms

C2 = 1500.0      # N s/m, the quarter car's suspension damper


def _quarter_car_with_net_damping(net: float) -> Plant:
    """The quarter car with a delay-free relative-velocity channel ``f = g (zdot_body -
    zdot_wheel)`` that leaves ``net`` N s/m of the suspension damping (g = net - c2)."""
    plant = load_model("quarter-car")
    assert plant.parameters()["c2"] == C2
    channel = Channel(name="suspension", actuator="suspension", sensor="body.velocity - wheel.velocity",
                      gain=-(C2 - net))
    return dataclasses.replace(plant, channels=(channel,))


def _verdicts(plant: Plant) -> dict[str, bool]:
    """Every float verdict on the plant's delay-free loop."""
    gains = [[c.gain for c in plant.channels]]
    delays = [[c.delay for c in plant.channels]]
    try:
        stationary_rms(plant, RoadSpectrum(level=1e-5), method="lyapunov")
        stationary = True
    except StabilityError:
        stationary = False
    return {"modes": modes(plant, closed_loop=True).stable, "screen": bool(screen_loops(plant, gains, delays).stable[0]),
            "stationary": stationary, "controller": plant_loop_stability(plant).stable}


@pytest.mark.parametrize("net, stable", [(300.0, True), (-300.0, False)])
def test_a_clearly_stable_and_a_clearly_unstable_loop_agree_with_the_exact_analysis(net, stable):
    plant = _quarter_car_with_net_damping(net)
    assert bool(analyze_stability(plant).stable) is stable
    assert _verdicts(plant) == dict.fromkeys(("modes", "screen", "stationary", "controller"), stable)


def test_a_loop_damped_by_a_nanonewton_second_per_metre_is_not_stable_anywhere():
    """1e-9 N s/m of net damping puts the body-wheel mode's roots about 1e-12 1/s left of the
    axis, far inside the rounding of the eigenvalues (about eps ||A|| = 1e-12 1/s): every
    float verdict says "not stable" alike; the exact root count, in rational arithmetic,
    sees the true sign."""
    for plant in (_quarter_car_with_net_damping(1e-9), load_model("quarter-car").with_values({"c2": 1e-9})):
        a = np.array(plant.matrices.A) + sum(plant.delayed_matrices())
        assert -1e-9 < np.max(np.linalg.eigvals(a).real) < 1e-9
        assert bool(analyze_stability(plant).stable)
        assert _verdicts(plant) == dict.fromkeys(("modes", "screen", "stationary", "controller"), False)
    # the passive vehicle's modal analysis too
    assert not modes(load_model("quarter-car").with_values({"c2": 1e-9})).stable


def _scalar_plant(gain: float, delay: float) -> Plant:
    """``z'' + 3 z' + 2 z = g (z' + 2 z)(t - tau)``: the characteristic equation factors into
    ``(s + 2)(s + 1 - g e^{-s tau})``, a fixed root -2 and the scalar delay equation
    ``x' = -x + g x(t - tau)`` (roots ``-1 + W_k(g tau e^{tau}) / tau``)."""
    return Plant(name="scalar", masses=(Mass(name="m", mass=1.0),),
                 springs=(Spring(name="k", between=("m", "road"), stiffness=2.0),),
                 dampers=(Damper(name="c", between=("m", "road"), damping=3.0),),
                 actuators=(Actuator(name="push", on="m"),),
                 channels=(Channel(name="push", actuator="push", sensor="m.velocity + 2 * m.displacement",
                                   gain=gain, delay=delay),),
                 outputs=(Output(name="acceleration", quantity="acceleration", of="m"),))


@pytest.mark.parametrize("gain, delay, stable", [(-3.0, 0.3, True), (-3.0, 0.8, False), (0.5, 1.0, True)])
def test_the_rightmost_roots_of_a_scalar_delayed_loop_are_lambert_w(gain, delay, stable):
    # x' = -x - 3 x(t - tau) loses stability at tau = arccos(-1/3) / sqrt(8) = 0.6755 s
    verdict = plant_loop_stability(_scalar_plant(gain, delay), controller="delay")
    assert verdict.stable is stable and verdict.delayed and verdict.classification is not None
    exact = -1.0 + lambertw(gain * delay * math.exp(delay), np.arange(-30, 31)) / delay
    exact = np.concatenate([exact[exact.imag >= 0], [-2.0]])
    exact = exact[np.argsort(-exact.real)]
    roots = verdict.rightmost_roots
    assert roots.size >= 4
    np.testing.assert_allclose(roots[:4], exact[:4], rtol=1e-9, atol=1e-9)
    assert verdict.spectral_abscissa == pytest.approx(exact[0].real, rel=1e-9, abs=1e-12)
    assert (verdict.spectral_abscissa < 0) is stable


def _characteristic_residual(plant: Plant, state_gain: np.ndarray, s: complex) -> float:
    """The smallest singular value of ``s I - A_K - sum_j A_j e^{-s tau_j}`` relative to its
    largest (0 at a characteristic root), with ``A_K = A + B_x K_x`` written out here from
    the plant's matrices."""
    m = plant.matrices
    a = np.array(m.A) + np.array(m.B_x) @ state_gain
    total = s * np.eye(a.shape[0]) - a
    for ch, a_j in zip(plant.channels, plant.delayed_matrices()):
        total = total - a_j * np.exp(-s * ch.delay)
    sigma = np.linalg.svd(total, compute_uv=False)
    return float(sigma[-1] / sigma[0])


@pytest.mark.parametrize("gains, delays", [([-2e4, -2e4], [0.02, 0.04]), ([3e4, -2e4], [0.05, 0.05]),
                                           ([-1.5e5, 4e4], [0.1, 0.02])])
def test_a_delayed_loop_with_a_state_feedback_gets_its_roots_from_the_plant_analysis(gains, delays):
    """The half car with a skyhook per actuator beside both delayed channels: the roots the
    controller reports are those of :func:`analyze_stability` on the folded loop, and
    each one solves the characteristic equation written out here."""
    from tdsuspension.stability.state_feedback import fold_state_feedback

    @dataclasses.dataclass(frozen=True, kw_only=True)
    class SkyhookBesideChannels(StateFeedback):
        channel_gains: tuple = ()
        channel_delays: tuple = ()

        def closed_loop_plant(self, plant):
            return plant.with_channels(gains=self.channel_gains, delays=self.channel_delays)

    half = load_model("half-car")
    k_x, _ = Skyhook(c_sky=2500.0).plant_gains(half)
    law = SkyhookBesideChannels(gain=k_x, channel_gains=tuple(gains), channel_delays=tuple(delays))
    verdict = law.plant_stability(half)
    loop = half.with_channels(gains=gains, delays=delays)
    reference = analyze_stability(fold_state_feedback(loop, k_x))
    assert verdict.stable == bool(reference.stable) and verdict.delayed
    upper = reference.spectrum.roots[reference.spectrum.roots.imag >= -1e-9]
    np.testing.assert_allclose(np.sort_complex(verdict.rightmost_roots), np.sort_complex(upper), rtol=1e-12)
    assert verdict.spectral_abscissa == reference.spectrum.abscissa
    assert np.isfinite(verdict.spectral_abscissa) and verdict.rightmost_roots.size >= 2
    for s in verdict.rightmost_roots[:4]:
        assert _characteristic_residual(loop, k_x, complex(s)) < 1e-9, s


def test_a_channel_chart_gives_the_plants_own_loop_the_screens_verdict():
    from tdsuspension.stability import channel_chart

    for net, stable in ((1e-9, False), (300.0, True), (-300.0, False)):
        plant = _quarter_car_with_net_damping(net)
        chart = channel_chart(plant, x="g_suspension", y="tau_suspension", x_values=[-C2, 0.0],
                              y_values=[0.0, 0.01])
        assert chart.point["stable"] is stable, net
