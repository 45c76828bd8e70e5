"""loop_stability: which test decides a linear loop, checked by independent routes."""

import numpy as np
import pytest

from tdsuspension import ParameterError
from tdsuspension.paper.vehicle import VehicleModel
from tdsuspension.paper.parameters import VehicleParameters
from tdsuspension.stability import eigenvalue_stability, loop_stability, rightmost_roots

PARAMS = VehicleParameters()
MODEL = VehicleModel()


def test_the_exact_verdict_agrees_with_the_spectral_rightmost_root():
    """Points well inside and well outside the stable region of the (g, tau) plane: the
    crossing-delay analysis and the spectral method (collocation + Newton) agree."""
    g = np.array([18815.15, -33108.8, 1.5e5, 1.5e5, 3e5, -3e5, 2.5e5])
    tau = np.array([0.868, 0.992, 0.02, 0.3, 0.5, 0.6, 0.01])
    s = loop_stability(PARAMS, g, tau)
    assert s.checked.all() and s.method == ("exact",) * g.size
    for i in range(g.size):
        spectrum = rightmost_roots(MODEL.with_feedback(g=g[i], tau=tau[i]), count=2)
        assert abs(spectrum.abscissa) > 1e-3                    # away from a boundary
        assert s.stable[i] == (spectrum.abscissa < 0), (g[i], tau[i])
        assert s.unstable_roots[i] == spectrum.unstable_count, (g[i], tau[i])
    assert s.stable.any() and (~s.stable).any()


def test_state_feedback_without_delay_uses_eigenvalues_and_with_delay_is_not_checked():
    k = np.zeros(6)
    k[1] = 3000.0                                            # skyhook-like body-velocity gain
    s = loop_stability(PARAMS, [0.0, 1e4, 1e4], [0.5, 0.0, 0.2], state_gain=k)
    assert s.method == ("eigenvalues", "eigenvalues", "none")
    assert s.checked.tolist() == [True, True, False]
    assert s.stable.tolist()[:2] == [True, True] and not s.stable[2] and s.unstable_roots[2] == -1
    assert s.refused.tolist() == [False, False, False]       # unchecked is never refused


def test_eigenvalue_stability_on_closed_forms():
    # a damped oscillator, an undamped one (on the axis: not asymptotically stable), a saddle
    assert eigenvalue_stability([[0.0, 1.0], [-4.0, -0.2]]).stable
    undamped = eigenvalue_stability([[0.0, 1.0], [-4.0, 0.0]])
    assert not undamped.stable and undamped.unstable_roots == 2 and undamped.abscissa == pytest.approx(0.0)
    saddle = eigenvalue_stability([[0.0, 1.0], [4.0, 0.0]])
    assert not saddle.stable and saddle.abscissa == pytest.approx(2.0)
    # stiff: a 1e11 1/s mode beside a lightly damped oscillator (Re = -0.005 1/s)
    stiff = np.zeros((3, 3))
    stiff[0, 0] = -1e11
    stiff[1:, 1:] = [[0.0, 1.0], [-4.0, -0.01]]
    assert eigenvalue_stability(stiff).stable
    stiff[2, 2] = 0.0
    assert not eigenvalue_stability(stiff).stable


def test_bad_input():
    with pytest.raises(ParameterError, match="tau = -0.1"):
        loop_stability(PARAMS, 1.0, -0.1)
    with pytest.raises(ParameterError, match="same length"):
        loop_stability(PARAMS, [1.0, 2.0], [0.1, 0.2, 0.3])
    with pytest.raises(ParameterError, match="state_gain has 3 entries"):
        loop_stability(PARAMS, 1.0, 0.1, state_gain=[1.0, 2.0, 3.0])


def test_eigenvalue_test_does_not_reject_a_stable_stiff_vehicle():
    """A stiff vehicle inside the documented limits: ||A|| ~ 1e13 while the slowest mode
    decays at 0.0246 1/s. Balancing keeps the tolerance far below that decay rate; the
    undelayed state feedback is judged like the exact test judges the passive loop."""
    import numpy as np

    from tdsuspension.paper.vehicle import VehicleModel
    from tdsuspension.paper.parameters import VehicleParameters
    from tdsuspension.stability.closed_loop import eigenvalue_stability, loop_stability

    p = VehicleParameters(m_p=1e-3, k1=1e10, c1=1e3, c2=20)
    a = VehicleModel(parameters=p).state_space.A
    result = eigenvalue_stability(a)
    assert result.stable and -0.03 < result.abscissa < -0.02
    assert loop_stability(p, [0.0], [0.0]).stable[0]
    assert loop_stability(p, [0.0], [0.0], state_gain=[0, -1, 0, 0, 0, 0]).stable[0]
    # and a truly unstable one is still caught
    assert not eigenvalue_stability(a + 0.05 * np.eye(6)).stable


def test_an_unstable_verdict_never_shows_a_stable_root_as_the_rightmost():
    from tdsuspension.controllers import ClosedLoopStability

    missed = ClosedLoopStability(controller="delay", stable=False, method="exact",
                                 spectral_abscissa=-0.0148, rightmost_roots=np.array([-0.0148 + 5.5j]))
    assert "were not located by the spectral method" in missed.root_text()
    assert not missed.root_text().startswith("rightmost root")
    found = ClosedLoopStability(controller="delay", stable=False, method="exact",
                                spectral_abscissa=0.02, rightmost_roots=np.array([0.02 + 5.5j]))
    assert found.root_text(4) == "rightmost root 0.02+5.5i 1/s"
