"""The package's public names: plant-first, one name per thing, the paper's names only under
:mod:`tdsuspension.paper` (the earlier top-level names warn for one release)."""

from __future__ import annotations

import importlib
import inspect
import subprocess
import sys

import pytest

import tdsuspension
from cli_helpers import HANG

#: The public names, exactly.
PUBLIC = [
    "__version__",
    "TdsuspensionError", "ParameterError", "StabilityError", "SimulationError",
    "Plant", "load_model", "PRESETS",
    "frequency_response", "FrequencyResponse", "analyze_stability", "StabilityAnalysis", "simulate",
    "stationary_rms", "RoadSpectrum", "optimize", "compare",
    "Controller", "Passive", "DelayedFeedbackController", "ChannelFeedback", "Skyhook", "LQR", "StateFeedback",
    "Road", "HarmonicRoad", "MultisineRoad", "RandomRoad", "BumpRoad", "ProfileRoad",
]

#: The names the package had before and where each lives now (a use warns).
DEPRECATED = {
    "VehicleModel": "tdsuspension.paper.vehicle", "DelayedFeedback": "tdsuspension.paper.vehicle",
    "StateSpace": "tdsuspension.paper.vehicle", "SENSORS": "tdsuspension.paper.vehicle",
    "ACTUATORS": "tdsuspension.paper.vehicle", "OUTPUTS": "tdsuspension.paper.vehicle",
    "VehicleParameters": "tdsuspension.paper.parameters", "NondimensionalGroups": "tdsuspension.paper.parameters",
    "gain_delay_chart": "tdsuspension.paper.charts", "damping_gain_map": "tdsuspension.paper.charts",
    "Peak": "tdsuspension.frequency", "HarmonicSteadyState": "tdsuspension.frequency",
    "transfer_function": "tdsuspension.frequency", "harmonic_steady_state": "tdsuspension.frequency",
    "characteristic_quasi_polynomial": "tdsuspension.stability", "stable_mask": "tdsuspension.stability",
    "unstable_root_count": "tdsuspension.stability", "rightmost_roots": "tdsuspension.stability",
}

#: The analyses, each taking the plant as its first argument.
ENTRY_POINTS = ("frequency_response", "analyze_stability", "simulate", "stationary_rms", "optimize", "compare")

#: Entry points whose function on this branch still takes the paper's model first (their
#: plant versions are being made in the analysis modules); the list only shrinks.
def _first_argument(name: str) -> str:
    return next(iter(inspect.signature(getattr(tdsuspension, name)).parameters))


def test_the_public_names_are_exactly_these():
    assert tdsuspension.__all__ == PUBLIC
    assert len(set(PUBLIC)) == len(PUBLIC)


def test_every_public_name_resolves_without_a_warning_and_none_is_the_papers():
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error", DeprecationWarning)
        values = {name: getattr(tdsuspension, name) for name in PUBLIC}
    for name, value in values.items():
        module = getattr(value, "__module__", None) or ""
        assert not module.startswith("tdsuspension.paper"), (name, module)
    assert set(PUBLIC) <= set(dir(tdsuspension))
    assert tdsuspension.load_model("half-car").name == "half-car"
    assert isinstance(tdsuspension.load_model("half-car"), tdsuspension.Plant)
    assert set(tdsuspension.PRESETS) >= {"seat-quarter-car", "quarter-car", "half-car", "full-car"}
    # the controllers' plant versions (one record each)
    assert tdsuspension.StateFeedback is importlib.import_module("tdsuspension.controllers.laws").StateFeedback


@pytest.mark.parametrize("name", ENTRY_POINTS)
def test_the_entry_points_take_the_plant_first(name):
    assert _first_argument(name) == "plant"


@pytest.mark.parametrize("name, home", sorted(DEPRECATED.items()))
def test_the_earlier_names_warn_name_their_home_and_still_work(name, home):
    assert name not in tdsuspension.__all__
    with pytest.warns(DeprecationWarning, match=rf"tdsuspension\.{name} is deprecated.*use {home}\.{name}") as caught:
        value = getattr(tdsuspension, name)
    assert value is getattr(importlib.import_module(home), name)
    assert [w.filename for w in caught] == [__file__]      # the line that used it, so __main__ sees it


def test_the_paper_names_are_in_the_papers_package():
    import tdsuspension.paper as paper

    for name in ("VehicleModel", "DelayedFeedback", "StateSpace", "SENSORS", "ACTUATORS", "OUTPUTS",
                 "VehicleParameters", "NondimensionalGroups", "gain_delay_chart", "damping_gain_map"):
        assert name in paper.__all__ and getattr(paper, name) is getattr(importlib.import_module(DEPRECATED[name]),
                                                                         name)


def test_an_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no_such_name"):
        tdsuspension.no_such_name


def test_a_script_using_an_earlier_name_is_shown_the_warning():
    # Python shows a DeprecationWarning by default only when it is attributed to __main__
    code = "import tdsuspension\nassert tdsuspension.VehicleModel().plant.name == 'seat-quarter-car'\n"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=HANG)
    assert done.returncode == 0, done.stderr
    assert "<string>:2: DeprecationWarning: tdsuspension.VehicleModel is deprecated" in done.stderr
    assert "use tdsuspension.paper.vehicle.VehicleModel" in done.stderr


def test_importing_the_package_loads_neither_the_paper_nor_the_analyses():
    code = ("import sys, tdsuspension\n"
            "print(' '.join(sorted(m for m in sys.modules if m.startswith('tdsuspension'))))\n")
    done = subprocess.run([sys.executable, "-W", "error", "-c", code], capture_output=True, text=True,
                          timeout=HANG)
    assert done.returncode == 0, done.stderr
    loaded = done.stdout.split()
    assert "tdsuspension" in loaded
    assert not [m for m in loaded if m.startswith("tdsuspension.paper")], loaded
    assert loaded == ["tdsuspension", "tdsuspension._deprecation", "tdsuspension.errors"]


def test_a_public_name_loads_its_module_only():
    code = ("import sys, tdsuspension\n"
            "assert tdsuspension.load_model('quarter-car').name == 'quarter-car'\n"
            "print('tdsuspension.paper' in sys.modules, 'tdsuspension.simulation' in sys.modules)\n")
    done = subprocess.run([sys.executable, "-W", "error", "-c", code], capture_output=True, text=True,
                          timeout=HANG)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["False", "False"]


def test_optimize_is_the_package_and_callable_as_its_entry_point():
    import tdsuspension.optimize as opt
    from tdsuspension.optimize import pso
    from tdsuspension.optimize.engine import optimize as entry

    assert tdsuspension.optimize is opt is importlib.import_module("tdsuspension.optimize")
    assert opt.optimize is entry and pso.particle_swarm is opt.particle_swarm
    from tdsuspension import optimize

    assert optimize is opt and callable(optimize)


def test_calling_the_optimize_package_is_the_entry_point_and_finds_a_delayed_resonator():
    """The paper's harmonic case on the exact steady state: the swarm ends on one of the
    delayed resonators (their closed form, :func:`delayed_resonator`) that cancel the body's
    motion at the road's frequency, the same point bit for bit as the function itself."""
    import numpy as np

    from tdsuspension.optimize import delayed_resonator
    from tdsuspension.paper.vehicle import VehicleModel
    from tdsuspension.scenarios import get_scenario

    harmonic = get_scenario("paper-harmonic")
    plant = tdsuspension.load_model("seat-quarter-car")
    called = tdsuspension.optimize(plant, road=harmonic, evaluator="spectral", seed=3)
    direct = tdsuspension.optimize.optimize(plant, road=harmonic, evaluator="spectral", seed=3)
    assert type(called) is type(direct)
    assert (called.g, called.tau, called.objective) == (direct.g, direct.tau, direct.objective)
    timed = ("seconds",)     # wall-clock time of each run
    assert ({k: v for k, v in called.to_dict().items() if k not in timed}
            == {k: v for k, v in direct.to_dict().items() if k not in timed})
    resonators = delayed_resonator(VehicleModel(), 6.6, tau_max=2.0)
    k = int(np.argmin(np.abs(resonators.tau - called.tau) + np.abs(resonators.g - called.g) / resonators.gain))
    assert called.g == pytest.approx(resonators.g[k], rel=1e-9)
    assert called.tau == pytest.approx(resonators.tau[k], abs=1e-9)
