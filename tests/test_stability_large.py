"""Large models take the floating path: a chain of masses beyond the exact characteristic's
degree limit, against numpy's eigenvalues and a solve of the dynamic stiffness matrix."""

from __future__ import annotations

import numpy as np
import pytest

from tdsuspension.errors import ParameterError
from tdsuspension.models import load_model
from tdsuspension.stability import screen_loops
from tdsuspension.stability.characteristic import MAX_EXACT_DEGREE, plant_characteristic
from tdsuspension.stability.equal_delays import equal_delay_polynomials
from tdsuspension.stability.analysis import analyze_stability, stability_method

def mass(i: int) -> float:
    return 10.0 + i % 3


def stiffness(i: int) -> float:
    return 20000.0 + 1000.0 * (i % 5)


def damping(i: int) -> float:
    return 200.0 + 10.0 * (i % 4)


def chain_file(path, n: int, *, gain: float = -200.0, delay: float = 0.01):
    """n masses in series, the last on the road, an actuator between the first two fed back
    with the first mass's velocity."""
    lines = ["format = 1", f'name = "chain-{n}"', 'description = "masses in series"', ""]
    for i in range(n):
        lines += ["[[mass]]", f'name = "m{i}"', f"mass = {mass(i)}", ""]
    for i in range(n):
        other = "road" if i == n - 1 else f"m{i + 1}"
        lines += ["[[spring]]", f'name = "k{i}"', f'between = ["m{i}", "{other}"]', f"stiffness = {stiffness(i)}", ""]
        lines += ["[[damper]]", f'name = "c{i}"', f'between = ["m{i}", "{other}"]', f"damping = {damping(i)}", ""]
    lines += ["[[actuator]]", 'name = "act"', 'on = "m0"', 'reaction = "m1"', ""]
    lines += ["[[feedback]]", 'name = "act"', 'actuator = "act"', 'sensor = "m0.velocity"', f"gain = {gain}",
              f"delay = {delay}", ""]
    file = path / f"chain{n}.toml"
    file.write_text("\n".join(lines))
    return load_model(str(file))


def hand_matrices(n: int):
    """M, C, K of the chain written out, and the actuator column (+1 on m0, -1 on m1)."""
    m = np.diag([mass(i) for i in range(n)])
    k, c = np.zeros((n, n)), np.zeros((n, n))
    for i in range(n):
        for mat, value in ((k, stiffness(i)), (c, damping(i))):
            mat[i, i] += value
            if i + 1 < n:
                mat[i + 1, i + 1] += value
                mat[i, i + 1] -= value
                mat[i + 1, i] -= value
    b = np.zeros(n)
    b[0], b[1] = 1.0, -1.0
    return m, c, k, b


@pytest.fixture(scope="module")
def chain50(tmp_path_factory):
    return chain_file(tmp_path_factory.mktemp("chain"), 50)


def test_the_limit_sends_large_plants_to_the_spectral_method(chain50, tmp_path):
    assert 2 * 50 > MAX_EXACT_DEGREE
    assert stability_method(chain50) == "spectral"
    small = chain_file(tmp_path, 10)
    assert stability_method(small) == "one delay"
    # the exact characteristic is refused before any work, naming the limit
    with pytest.raises(ParameterError, match="MAX_EXACT_DEGREE"):
        plant_characteristic(chain50)
    with pytest.raises(ParameterError, match="MAX_EXACT_DEGREE"):
        equal_delay_polynomials(chain50)


def test_fifty_masses_without_delay_agree_with_the_eigenvalues(chain50):
    plant = chain50.with_channel("act", delay=0.0)
    m, c, k, b = hand_matrices(50)
    g = plant.channels[0].gain
    # f = g v0 on m0, -f on m1: a damping change -g b e0^T
    c_loop = c - g * np.outer(b, np.eye(50)[0])
    a = np.block([[-np.linalg.solve(m, c_loop), -np.linalg.solve(m, k)], [np.eye(50), np.zeros((50, 50))]])
    lam = np.linalg.eigvals(a)
    rightmost = lam[np.argmax(lam.real)]
    result = analyze_stability(plant)
    assert result.method == "spectral" and result.exact is None
    assert result.stable is bool(np.max(lam.real) < 0)
    assert result.spectrum.rightmost.real == pytest.approx(rightmost.real, rel=1e-8)
    assert abs(result.spectrum.rightmost.imag) == pytest.approx(abs(rightmost.imag), rel=1e-8)
    screen = screen_loops(plant, [[g]], [[0.0]])
    assert screen.stable.tolist() == [bool(np.max(lam.real) < 0)]


@pytest.mark.parametrize(("gain", "stable"), [(-200.0, True), (4000.0, False)])
def test_fifty_masses_with_a_delay_are_decided_in_floating_point(chain50, gain, stable):
    plant = chain50.with_channel("act", gain=gain, delay=0.01)
    result = analyze_stability(plant)
    assert result.method == "spectral" and result.agree
    assert result.stable is stable
    assert result.argument.count == (0 if stable else result.unstable_roots)
    # the rightmost root is a zero of the dynamic stiffness matrix written out by hand
    m, c, k, b = hand_matrices(50)
    s = result.spectrum.rightmost
    z = m * s**2 + c * s + k - gain * np.exp(-s * 0.01) * s * np.outer(b, np.eye(50)[0])
    sigma = np.linalg.svd(z, compute_uv=False)
    assert sigma[-1] / sigma[0] < 1e-10
    assert bool(s.real < 0) is stable


def test_the_screen_of_fifty_masses_takes_the_spectral_method(chain50):
    # one row stable, one unstable (the gains of the test above)
    screen = screen_loops(chain50, [[-200.0], [4000.0]], [[0.01], [0.01]])
    assert screen.method == ("spectral", "spectral") and screen.stable.tolist() == [True, False]


def test_fifty_masses_frequency_response_agrees_with_a_solve(chain50):
    from tdsuspension.frequency import point_accelerations

    m, c, k, b = hand_matrices(50)
    g, tau = chain50.channels[0].gain, chain50.channels[0].delay
    omega = np.array([0.7, 3.1, 12.0, 55.0])
    found = point_accelerations(chain50, omega, points=["m0", "m25", "m49"])
    for i, w in enumerate(omega):
        s = 1j * w
        z = m * s**2 + c * s + k - g * np.exp(-s * tau) * s * np.outer(b, np.eye(50)[0])
        road = np.zeros(50, dtype=complex)
        road[-1] = stiffness(49) + damping(49) * s           # the last mass's spring and damper to the road
        x = np.linalg.solve(z, road)
        for name, j in (("m0", 0), ("m25", 25), ("m49", 49)):
            assert found[name][i] == pytest.approx(s**2 * x[j], rel=1e-8)


def test_thirty_masses_stability_finishes_on_the_spectral_path(tmp_path):
    plant = chain_file(tmp_path, 30)
    result = analyze_stability(plant)
    assert result.method == "spectral" and result.stable and result.agree
    assert result.to_dict()["method"] == "spectral" and result.to_dict()["stable_at_tau"] is True


def test_the_command_line_reports_the_spectral_method_and_refuses_the_exact_options(tmp_path):
    from cli_helpers import assert_one_line_error, run_cli, run_json

    chain_file(tmp_path, 30)
    path = str(tmp_path / "chain30.toml")
    out = run_json("stability", "--model", path)
    assert out["method"] == "spectral" and out["stable_at_tau"] is True and out["methods_agree"] is True
    assert_one_line_error(run_cli("stability", "--model", path, "--plot", str(tmp_path / "x.png")),
                          "--plot", "degrees of freedom")
    assert not (tmp_path / "x.png").exists()


def test_a_plant_beyond_the_floating_limit_is_refused_before_any_work(tmp_path):
    from tdsuspension.stability.delays import MAX_STABILITY_DOF

    plant = chain_file(tmp_path, MAX_STABILITY_DOF + 1)
    with pytest.raises(ParameterError, match="MAX_STABILITY_DOF"):
        analyze_stability(plant)
    with pytest.raises(ParameterError, match="MAX_STABILITY_DOF"):
        screen_loops(plant, [[-200.0]], [[0.01]])
