"""The public Python API refuses wrong types, shapes, None, NaN, booleans and complex
numbers with a ParameterError that names the argument (never a TypeError, IndexError or
AttributeError from deep inside)."""

import numpy as np
import pytest

import tdsuspension.optimize as opt
import tdsuspension.stability as stab
from tdsuspension import ParameterError, analyze_stability, frequency_response, load_model
from tdsuspension.paper.vehicle import DelayedFeedback, VehicleModel
from tdsuspension.paper.parameters import VehicleParameters
from tdsuspension.stability import characteristic_quasi_polynomial, rightmost_roots, stable_mask, unstable_root_count
from tdsuspension.paper.charts import damping_gain_map, gain_delay_chart
from tdsuspension.frequency import harmonic_steady_state, transfer_function
from tdsuspension.scenarios import get_scenario

P = VehicleParameters()
M = VehicleModel().with_feedback(g=1e3, tau=0.1)
QP = characteristic_quasi_polynomial(M)


def _sphere(x):
    return np.sum(np.asarray(x) ** 2, axis=1)


BOX = [[-1.0, 1.0], [-1.0, 1.0]]

# (call, fragment the message must contain)
BAD_CALLS = [
    # models and parameters where something else was given
    (lambda: frequency_response(None), "plant = None is not allowed"),
    (lambda: frequency_response("car"), "plant = 'car' is not allowed"),
    (lambda: transfer_function(None, [1.0, 2.0]), "plant = None is not allowed"),
    (lambda: harmonic_steady_state(P, 6.6, 0.05), "plant = VehicleParameters"),
    (lambda: characteristic_quasi_polynomial(None), "model = None"),
    (lambda: rightmost_roots(None), "system = None"),
    (lambda: stable_mask(None, [1e3], [0.1]), "parameters = None"),
    (lambda: unstable_root_count("Table 1", [1e3], [0.1]), "parameters = 'Table 1'"),
    (lambda: damping_gain_map(None), "parameters = None"),
    (lambda: stab.feedback_characteristic([1, 2]), "parameters = [1, 2]"),
    (lambda: stab.loop_stability(None, [1e3], [0.1]), "parameters = None"),
    (lambda: stab.f_polynomial(None), "quasi_polynomial = None"),
    (lambda: opt.line_responses(None, [1.0, 2.0]), "model = None"),
    (lambda: opt.delayed_resonator(None, 6.6, tau_max=2.0), "model = None"),
    (lambda: opt.make_evaluator(None), "scenario = None"),
    (lambda: opt.evaluate_feedback("paper-harmonic", 1e3, 0.1), "scenario = 'paper-harmonic'"),
    # shapes
    (lambda: stable_mask(P, [1e3, 2e3], [0.1, 0.2, 0.3]), "g has shape (2,) and tau (3,)"),
    (lambda: unstable_root_count(P, [], [0.1, 0.2]), "g has shape (0,) and tau (2,)"),
    (lambda: transfer_function(M, np.ones((2, 2))), "omega has 2 dimensions"),
    (lambda: opt.line_responses(M, np.ones((2, 2))), "omega has 2 dimensions"),
    (lambda: DelayedFeedback(g=[1e3, 2e3]), "g = [1000.0, 2000.0]"),
    (lambda: DelayedFeedback(tau=np.array([0.1, 0.2])), "tau = array("),
    (lambda: opt.evaluate_feedback(get_scenario("paper-harmonic"), [1e3, 2e3], 0.1,
                                   evaluator="spectral"), "g = [1000.0, 2000.0]"),
    (lambda: gain_delay_chart(P, g=[1e3, 2e3], tau=[0.1, 0.2], abscissa_resolution=5),
     "abscissa_resolution = 5"),
    (lambda: stab.class_boundaries(P, zeta2=[0.5], g1_range=[]), "g1_range = []"),
    (lambda: stab.CharacteristicQuasiPolynomial(p=None, q=(1,)), "p = None"),
    (lambda: stab.CharacteristicQuasiPolynomial(p=(1, 2), q=np.ones((2, 2))), "q = array("),
    # strings where a list (or a number) is expected
    (lambda: P.with_overrides("c2=5"), "values = 'c2=5'"),
    (lambda: P.with_overrides(None), "values = None"),
    (lambda: frequency_response(M, outputs="body_acceleration"), "outputs = 'body_acceleration'"),
    (lambda: frequency_response(M, outputs=5), "outputs = 5"),
    (lambda: gain_delay_chart(P, g=[1e3, 2e3], tau=[0.1, 0.2], abscissa_resolution=None,
                              points="A"), "points = 'A'"),
    (lambda: damping_gain_map(P, points=[("A", 1.0)]), "points entry ('A', 1.0)"),
    (lambda: stab.revised_sign_list("+-"), "signs = '+-'"),
    (lambda: stab.sign_list_root_counts(None), "signs = None"),
    (lambda: stab.sturm_real_root_count((1, 0, -1), low="abc"), "low = 'abc'"),
    (lambda: stab.map_class("two", True), "real_roots = 'two'"),
    (lambda: stable_mask(P, "1000", [0.1]), "g = '1000'"),
    (lambda: transfer_function(M, True), "omega = True"),
    (lambda: stable_mask(P, 1e3, True), "tau = True"),
    # None, NaN, booleans and complex numbers where a number is expected
    (lambda: stable_mask(P, None, [0.1]), "g = None"),
    (lambda: stable_mask(P, [True, False], [0.1, 0.1]), "g = [True, False]"),
    (lambda: rightmost_roots(M, tol=None), "tol = None"),
    (lambda: rightmost_roots(M, n_initial=float("nan")), "n_initial = nan"),
    (lambda: rightmost_roots(M, reduced="yes"), "reduced = 'yes'"),
    (lambda: stab.generator_matrix(stab.DelaySystem.from_model(M), None), "n = None"),
    (lambda: opt.make_evaluator(load_model("seat-quarter-car"), get_scenario("paper-harmonic"), evaluator="time",
                                divergence_limit="big"), "divergence_limit = 'big'"),
    # callables and generators
    (lambda: opt.particle_swarm(None, BOX, particles=4, iterations=2), "objective = None"),
    (lambda: opt.adaptive_pso(_sphere, BOX, particles=4, iterations=2, callback="print"),
     "callback = 'print'"),
    (lambda: opt.standard_pso(_sphere, BOX, particles=4, iterations=2, rng=7), "rng = 7"),
    (lambda: opt.differential_evolution("sphere", BOX, particles=5, iterations=2), "objective = 'sphere'"),
    (lambda: opt.optimize(load_model("seat-quarter-car"), road=get_scenario("paper-harmonic"), evaluator="spectral",
                          particles=4, iterations=2, polish="no"), "polish = 'no'"),
    (lambda: VehicleModel().with_feedback(gain=1e3), "with_feedback(gain=...)"),
]


@pytest.mark.parametrize("call, fragment", BAD_CALLS, ids=[f for _, f in BAD_CALLS])
def test_bad_arguments_raise_a_parameter_error_naming_them(call, fragment):
    with pytest.raises(ParameterError) as info:
        call()
    assert fragment in str(info.value)


def test_the_error_carries_the_argument_and_its_value():
    with pytest.raises(ParameterError) as info:
        DelayedFeedback(g=1e3, tau=float("inf"))
    assert info.value.parameter == "tau" and info.value.value == float("inf")
    assert isinstance(info.value, ValueError)


def test_an_override_names_its_source_and_the_value_as_written():
    with pytest.raises(ParameterError, match=r"^--set c2 = 1e999 is not allowed: must be finite$"):
        P.with_overrides(["c2=1e999"])
    with pytest.raises(ParameterError, match=r"^car\.toml: m_p = -3 is not allowed: must be > 0$"):
        P.with_overrides({"m_p": -3}, source="car.toml")


def test_valid_inputs_of_other_numeric_types_are_still_accepted():
    assert DelayedFeedback(g=np.float32(2.5), tau=np.array(0.1)).tau == pytest.approx(0.1)
    assert stable_mask(P, np.array([1000, 2000], dtype=np.int64), 0.1).tolist() == [True, True]
    assert analyze_stability(M, tau_max=2).tau_max == 2.0


# -- the plant layer: every argument of the plant, model, frequency, stationary and
# -- interop functions is checked where it enters
from tdsuspension import frequency as _frequency  # noqa: E402
from tdsuspension import interop as _interop  # noqa: E402
from tdsuspension import models as _models  # noqa: E402
from tdsuspension import plant as _plant  # noqa: E402
from tdsuspension import stationary as _stationary  # noqa: E402

_PAPER = _models.preset("seat-quarter-car")
_HALF = _models.preset("half-car")
_ISO_C = _stationary.RoadSpectrum.iso8608("C", 20.0)

PLANT_CASES = [
    ("outputs", lambda v: _frequency.transfer_function(_PAPER, [1.0], outputs=v)),
    ("outputs", lambda v: _stationary.stationary_rms(_PAPER, _ISO_C, outputs=v)),
    ("outputs", lambda v: _interop.frequency_response_data(_PAPER, [1.0], outputs=v)),
    ("track", lambda v: _frequency.transfer_function(_PAPER, [1.0], track=v)),
    ("speed", lambda v: _stationary.stationary_rms(_PAPER, _ISO_C, speed=v)),
    ("channel", lambda v: _PAPER.with_channel(v, gain=1.0)),
    ("masses", lambda v: _plant.Plant(name="x", masses=v)),
    ("waviness", lambda v: _stationary.RoadSpectrum.iso8608("C", 20.0, waviness=v)),
    ("body", lambda v: _models.with_seat(_HALF, body=v)),
    ("weight", lambda v: _models.with_seat(_HALF, weight=v)),
]


_BAD_VALUES = [("None", None), ("nan", float("nan")), ("bool", True), ("float", 1.5), ("str", "x"),
               ("list", [1]), ("array", np.array([1.0, 2.0]))]
#: Combinations where the value is a valid one: 1.5 as a speed, seat weight or waviness;
#: None for every track, every output, the default speed.
_VALID = {("speed", "float"), ("weight", "float"), ("waviness", "float"), ("track", "None"),
          ("outputs", "None"), ("speed", "None")}
_PLANT_BAD = [(name, call, label, bad) for i, (name, call) in enumerate(PLANT_CASES)
              for label, bad in _BAD_VALUES if (name, label) not in _VALID]


@pytest.mark.parametrize("name, call, label, bad", _PLANT_BAD,
                         ids=[f"{n}-{label}" for n, _, label, _ in _PLANT_BAD])
def test_plant_layer_refuses_bad_arguments_by_name(name, call, label, bad):
    with pytest.raises(ParameterError, match=name):
        call(bad)


def test_frequency_response_data_refuses_a_string_frequency():
    with pytest.raises(ParameterError, match="omega"):
        _interop.frequency_response_data(_PAPER, "1")


# -- the whole public surface: None, a string or an empty array as any main argument is a
# -- ParameterError (or the call is valid), never a raw AttributeError, TypeError or numpy error
import importlib  # noqa: E402
import inspect  # noqa: E402
import warnings  # noqa: E402

from tdsuspension.errors import TdsuspensionError  # noqa: E402

#: (the package last: a name it re-exports is labelled by the module that defines it)
_SURFACE = ["tdsuspension.controllers", "tdsuspension.simulation", "tdsuspension.stationary",
            "tdsuspension.frequency", "tdsuspension.comparison", "tdsuspension.plant", "tdsuspension.models",
            "tdsuspension.stability", "tdsuspension.optimize", "tdsuspension.metrics", "tdsuspension.road",
            "tdsuspension.tuning", "tdsuspension.scenarios", "tdsuspension.paper.parameters", "tdsuspension.interop",
            "tdsuspension"]

#: A valid value for each main argument the sweep fills in when it spoils another one.
_GOOD = {"plant": lambda: _models.quarter_car(), "model": lambda: VehicleModel(),
         "road": lambda: get_scenario("paper-harmonic").road, "omega": lambda: np.array([1.0, 2.0]),
         "duration": lambda: 1.0, "settle": lambda: 0.5, "parameters": lambda: P,
         "controller": lambda: _passive(), "controllers": lambda: [_passive()]}
_SPOILED = [("None", None), ("str", "a"), ("empty", np.array([]))]


def _passive():
    from tdsuspension.controllers import Passive

    return Passive()


def _public_calls():
    """(label, function, required argument names) of every public function and class whose
    required arguments are all main arguments the sweep knows (or who has one alone)."""
    seen, out = set(), []
    for module_name in _SURFACE:
        module = importlib.import_module(module_name)
        for name in getattr(module, "__all__", []):
            obj = getattr(module, name, None)
            if not callable(obj) or id(obj) in seen or (isinstance(obj, type) and issubclass(obj, BaseException)):
                continue
            seen.add(id(obj))
            try:
                signature = inspect.signature(obj)
            except (TypeError, ValueError):
                continue
            kinds = (inspect.Parameter.POSITIONAL_OR_KEYWORD, inspect.Parameter.KEYWORD_ONLY)
            required = [p.name for p in signature.parameters.values() if p.default is p.empty and p.kind in kinds]
            if len(required) == 1 or (len(required) > 1 and all(r in _GOOD for r in required)):
                out.append((f"{module_name}.{name}", obj, required))
    return out


_CALLS = [(label, obj, target, required, spoiled, bad) for label, obj, required in _public_calls()
          for target in required if len(required) == 1 or target in _GOOD for spoiled, bad in _SPOILED]


def test_the_sweep_covers_the_main_entry_points():
    labels = {label for label, *_ in _CALLS}
    for name in ("tdsuspension.simulation.simulate", "tdsuspension.plant.parse_model",
                 "tdsuspension.comparison.compare", "tdsuspension.frequency.transfer_function",
                 "tdsuspension.metrics.ride_metrics", "tdsuspension.tuning.tune"):
        assert name in labels


@pytest.mark.parametrize("label, obj, target, required, spoiled, bad", _CALLS,
                         ids=[f"{c[0]}-{c[2]}-{c[4]}" for c in _CALLS])
def test_public_api_refuses_none_strings_and_empty_arrays_by_name(label, obj, target, required, spoiled, bad):
    kwargs = {name: (bad if name == target else _GOOD[name]()) for name in required}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            obj(**kwargs)
        except TdsuspensionError:
            pass
        except Exception as exc:      # noqa: BLE001 - the point of the test
            pytest.fail(f"{label}({target}={bad!r}) raised {type(exc).__name__}: {exc}")


# -- the cases of issue 21 by name
def test_simulate_refuses_what_it_cannot_run():
    road = get_scenario("paper-harmonic").road
    with pytest.raises(ParameterError, match="plant = None"):
        from tdsuspension.simulation import simulate

        simulate(None, road, duration=1.0)
    with pytest.raises(ParameterError, match="gains = 'a'"):
        simulate(_PAPER, road, duration=1.0, gains="a", delays=[0.0])
    with pytest.raises(ParameterError, match="0 particles"):
        simulate(_PAPER, road, duration=1.0, gains=np.zeros((0, 1)), delays=np.zeros((0, 1)))


def test_simulate_has_the_simulators_memory_guard():
    """500 particles x 100 s at 1 ms are refused with the estimate before anything is
    allocated, as the paper's Simulator refuses them (one guard for both paths)."""
    from tdsuspension.simulation import Simulator, simulate

    road = get_scenario("paper-harmonic").road
    with pytest.raises(ParameterError, match=r"500 particle\(s\) x 100001 samples .* GiB") as plant_run:
        simulate(_PAPER, road, duration=100.0, dt=1e-3, gains=np.zeros((500, 1)), delays=np.zeros((500, 1)))
    with pytest.raises(ParameterError, match=r"500 particle\(s\) x 100001 samples .* GiB"):
        Simulator(model=VehicleModel(), road=road, duration=100.0, dt=1e-3).run(np.zeros(500), np.zeros(500))
    needed = float(str(plant_run.value).split("need ")[1].split(" GiB")[0])
    # 500 particles x 100001 samples x (8 outputs + 6 states) doubles
    assert needed >= 500 * 100001 * 14 * 8 / 2**30


def test_a_paper_state_feedback_on_another_plant_is_refused_by_name():
    from tdsuspension.controllers import StateFeedback

    with pytest.raises(ParameterError, match="gain has 6 entries"):
        StateFeedback(gain=(1.0, 0, 0, 0, 0, 0)).plant_gains(_models.quarter_car())


def test_empty_batches_are_refused_by_name():
    with pytest.raises(ParameterError, match="omega = \\[\\]"):
        _frequency.transfer_function(_PAPER, [])
    with pytest.raises(ParameterError, match="gains of shape \\(0, 2\\)"):
        _stationary.stationary_rms(_HALF, _ISO_C, gains=np.zeros((0, 2)), delays=np.zeros((0, 2)), speed=20.0)
    with pytest.raises(ParameterError, match="text = None"):
        _plant.parse_model(None)
