"""The limits of tdsuspension.limits: huge, tiny and malformed inputs get one line and exit
code 2 (through the command line as a user runs it), accepted extremes run without a warning."""

import warnings

import numpy as np
import pytest

from cli_helpers import assert_one_line_error, run_cli
from tdsuspension import ParameterError, frequency_response
from tdsuspension.paper.vehicle import VehicleModel
from tdsuspension.paper.parameters import VehicleParameters
from tdsuspension.limits import DAMPING_RANGE, MASS_RANGE, MAX_GAIN, STIFFNESS_RANGE
from tdsuspension.road import HarmonicRoad, RandomRoad
from tdsuspension.simulation import simulate
from tdsuspension.stability import stable_mask

#: (arguments, fragments of the one-line error); every case fails before any heavy work.
CASES = [
    (["frf", "--set", "c2=1e300"], ["--set c2 = 1e300", "[0, 1e+08] N s/m"]),
    (["stability", "--set", "k3=1e300"], ["--set k3 = 1e300", "[1, 1e+10] N/m"]),
    (["stability", "--set", "m_p=1e-300"], ["--set m_p = 1e-300", "[0.001, 1e+07] kg"]),
    (["params", "--set", "m_p=1e-320"], ["--set m_p = 1e-320", "a mass must be within"]),
    (["frf", "--g", "1e300"], ["--g = 1e300", "<= 1e+08"]),
    (["stability", "--g", "1e15"], ["--g = 1e15", "<= 1e+08"]),
    (["stability", "--g", "1.5e5", "--tau-max", "1e9"], ["--tau-max = 1e9", "<= 100"]),
    (["simulate", "--road", "harmonic", "--duration", "1e9"], ["--duration = 1e9", "1e+12 steps", "limit of 5e+06"]),
    (["simulate", "--road", "harmonic", "--controller", "delay", "--g", "1000", "--tau", "1e9"],
     ["--tau = 1e9", "<= 100 s"]),
    (["stability-map", "--plane", "g-tau", "--resolution", "100000", "100000"], ["--resolution 100000", "2000"]),
    (["stability-map", "--plane", "g-tau", "--tau-max", "1e6", "--resolution", "10", "10",
      "--abscissa-resolution", "0", "0"], ["--tau-max = 1e6", "<= 100 s"]),
    (["frf", "--points", "100000000"], ["--points = 100000000", "<= 200000"]),
    (["frf", "--omega-min", "1e-300", "--omega-max", "1e300"], ["--omega-min = 1e-300", "[1e-06, 1e+07] rad/s"]),
    (["simulate", "--road", "random", "--intervals", "100000000"], ["--intervals = 100000000", "<= 10000"]),
    (["simulate", "--road", "harmonic", "--amplitude", "1e300"], ["--amplitude = 1e300", "<= 1000"]),
    (["optimize", "--road", "harmonic", "--particles", "1000000"], ["--particles = 1000000", "<= 10000"]),
    (["optimize", "--road", "harmonic", "--tau-bounds", "0", "1e9"], ["--tau-bounds 0 1e9", "[0, 100] s"]),
    (["frf", "--plot", "figure.xyz"], ["--plot = 'figure.xyz'", "suffix '.xyz'", ".png, .pdf, .svg"]),
    (["stability", "--plot", "figure"], ["--plot = 'figure'", "no suffix"]),
    (["stability-map", "--plane", "g1-zeta2", "--plot", "missing/map.png"], ["'missing'", "does not exist"]),
    (["simulate", "--road", "harmonic", "--plot", "fig.gif"], ["--plot", "'.gif'"]),
    (["simulate", "--road", "harmonic", "--csv", "missing/h.csv"], ["--csv", "does not exist"]),
    (["reproduce", "--quick", "--out", "afile/sub"], ["--out = 'afile/sub'", "'afile' is a file"]),
    (["reproduce", "--quick", "--out", "afile"], ["--out = 'afile'", "is a file"]),
    (["params", "--params", "latin1.toml"], ["--params = 'latin1.toml'", "not a UTF-8 text file"]),
    (["simulate", "--road", "file", "--file", "latin1.toml"], ["--file = 'latin1.toml'", "not a UTF-8"]),
]


def test_bad_and_huge_inputs_are_one_line_exit_2(tmp_path):
    (tmp_path / "afile").write_text("not a directory\n")
    (tmp_path / "latin1.toml").write_bytes(b"\xff\xfe m_p = 70\n")
    procs = [run_cli(*args, cwd=tmp_path) for args, _ in CASES]
    for (args, fragments), proc in zip(CASES, procs):
        try:
            assert_one_line_error(proc, *fragments)
        except AssertionError as exc:
            raise AssertionError(f"{args}: {exc}") from None
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile", "latin1.toml"]   # nothing written


@pytest.mark.parametrize("kind, bounds, name", [("mass", MASS_RANGE, "m_u"), ("stiffness", STIFFNESS_RANGE, "k2"),
                                                ("damping", DAMPING_RANGE, "c1")])
def test_parameter_ranges_are_inclusive(kind, bounds, name):
    low, high = bounds
    for value in (low, high):
        assert getattr(VehicleParameters(**{name: value}), name) == value
    for value in ([low / 2] if low > 0 else []) + [high * 2]:
        with pytest.raises(ParameterError, match=rf"^{name} = .* a {kind} must be within"):
            VehicleParameters(**{name: value})


def test_accepted_extremes_run_without_warnings():
    """Corners of the accepted ranges: no RuntimeWarning (overflow, invalid) anywhere."""
    light_stiff = VehicleParameters(m_p=1e-3, m_s=1e-3, m_u=1e-3, k1=1e10, k2=1e10, k3=1e10,
                                    c1=1e8, c2=1e8)
    heavy_soft = VehicleParameters(m_p=1e7, m_s=1e7, m_u=1e7, k1=1.0, k2=1.0, k3=1.0, c1=0.0, c2=0.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for p in (light_stiff, heavy_soft):
            for g in (-MAX_GAIN, MAX_GAIN):
                model = VehicleModel(parameters=p).with_feedback(g=g, tau=100.0)
                fr = frequency_response(model, np.geomspace(1e-6, 1e7, 400))
                assert all(np.all(np.isfinite(v)) for v in fr.responses.values())
                assert stable_mask(p, g, [0.0, 1.0, 100.0]).shape == (3,)
            res = simulate(VehicleModel(parameters=p), HarmonicRoad(amplitude=1e3, omega=600.0),
                           duration=0.2, gains=[[0.0], [MAX_GAIN]], delays=[[0.0], [100.0]],
                           check_stability=False)
            assert all(np.all(np.isfinite(v)) for v in res.outputs.values())
        road = RandomRoad(level=1.0, f_min=0.01, f_max=100.0, n_intervals=10_000, seed=1)
        assert np.all(np.isfinite(simulate(VehicleModel(), road, duration=0.5).outputs["tire_dynamic_load"]))


def test_main_turns_a_numerical_failure_into_one_line(monkeypatch, capsys):
    """The last safety net behind the limits: a numerical exception from a computation
    becomes one line naming the command, exit code 2."""
    from tdsuspension.cli import frf, main

    for error in (OverflowError("math range error"), np.linalg.LinAlgError("Singular matrix"),
                  MemoryError("Unable to allocate 216. GiB"), FloatingPointError("overflow")):
        def boom(args, error=error):
            raise error
        monkeypatch.setattr(frf, "run", boom)
        assert main(["frf"]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("tdsuspension: error: the frf computation failed")
        assert type(error).__name__ in err[0] and "magnitudes" in err[0]
