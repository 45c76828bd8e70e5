"""The paper's ``(g, tau)`` entry points of the previous release, as thin wrappers.

Each builds the one :class:`~tdsuspension.optimize.evaluation.Evaluator` on the one-channel
design space :meth:`~tdsuspension.optimize.space.DesignSpace.feedback` (with the paper's
objective of Eq. (15)-(19) for the paper's model, the plant's declared one for a
:class:`~tdsuspension.plant.Plant`) and warns that the thing lives in :func:`optimize`,
:func:`~tdsuspension.optimize.evaluation.make_evaluator` now.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cached_property

import numpy as np

from .._deprecation import moved
from .._validation import check_array
from ..errors import ParameterError
from ..metrics import DEFAULT_Z_MAX, RIDE_QUANTITIES
from .engine import Optimization, evaluate_point, optimize, run_feedback
from .evaluation import WEIGHTS, Evaluation, Evaluator, _pairs, build_evaluator, check_scenario, feedback_setup
from .measurement import DEFAULT_SPECTRUM, SpectralMeasurement, TimeMeasurement
from .space import DEFAULT_G_BOUNDS, DEFAULT_TAU_BOUNDS, DesignSpace

__all__ = ["optimize_feedback", "evaluate_feedback", "TimeDomainEvaluator", "SpectralEvaluator",
           "PlantSpectralEvaluator", "PlantTimeDomainEvaluator", "line_responses", "optimize_channels",
           "make_channel_evaluator"]

def optimize_feedback(scenario, *, evaluator: str = "time", method: str = "adaptive-pso", particles: int = 40,
                      iterations: int = 100, seed: int | None = 0, g_bounds=DEFAULT_G_BOUNDS,
                      tau_bounds=DEFAULT_TAU_BOUNDS, model=None, callback: Callable[[int, float], None] | None = None,
                      polish: bool = True, **evaluator_options) -> Optimization:
    """Deprecated: :func:`tdsuspension.optimize.optimize` on the one-channel ``(g, tau)`` space.

    Optimises ``(g, tau)`` of the delayed feedback of `model` (default Table 1) for a scenario
    and evaluates the paper's reported optimum on the same objective (its ``paper``)."""
    moved("tdsuspension.optimize.optimize_feedback", "tdsuspension.optimize.optimize")
    return run_feedback(scenario, evaluator=evaluator, method=method, particles=particles, iterations=iterations,
                        seed=seed, g_bounds=g_bounds, tau_bounds=tau_bounds, model=model, callback=callback,
                        polish=polish, **evaluator_options)


def evaluate_feedback(scenario, g: float, tau: float, *, evaluator: str = "time", model=None,
                      **evaluator_options) -> Evaluation:
    """Deprecated: the :class:`~tdsuspension.optimize.evaluation.Evaluator` of
    :func:`~tdsuspension.optimize.evaluation.make_evaluator` at one point ``(g, tau)``."""
    moved("tdsuspension.optimize.evaluate_feedback", "tdsuspension.optimize.make_evaluator(...).evaluate")
    return evaluate_point(scenario, g, tau, evaluator=evaluator, model=model, **evaluator_options)


class _FeedbackEvaluator:
    """A ``(g, tau)`` evaluator of the previous release over the one :class:`Evaluator`."""

    _new = "tdsuspension.optimize.make_evaluator"

    def __init__(self, *, road, measurement: dict, model=None, plant=None, channel=None, **objective) -> None:
        moved(f"tdsuspension.optimize.{type(self).__name__}", self._new, stacklevel=4)
        source = plant if plant is not None else model
        plant_, definition, _, _, _ = feedback_setup(source, objective)
        kind = TimeMeasurement if self.name == "time" else SpectralMeasurement
        try:
            self.evaluator = Evaluator(space=DesignSpace.feedback(plant_, channel=channel),
                                       measurement=kind(road=road, **measurement), objective=definition)
        except TypeError as exc:
            raise ParameterError(f"an option of the {self.name} evaluator is not allowed: {exc}") from None
        self.road, self.plant = road, plant_
        self.model = model if model is not None else plant_

    @classmethod
    def from_scenario(cls, scenario, *, model=None, plant=None, sampled: bool = False, **options):
        """The evaluator for a scenario (its duration, settle time and step; ``sampled=True``:
        a spectral evaluator on its time-domain window)."""
        check_scenario(scenario)
        if cls.name == "time":
            options = {"duration": scenario.duration, "settle": scenario.settle, "dt": scenario.dt, **options}
        elif sampled and "window" not in options:
            options["window"] = (scenario.settle, scenario.duration, scenario.dt)
        source = {"model": model} if plant is None else {"plant": plant}
        return cls(road=scenario.road, **source, **options)

    @property
    def spectrum(self):
        return self.evaluator.spectrum

    @property
    def passive_rms(self) -> dict[str, float]:
        return {k: v for k, v in self.evaluator.passive_rms.items() if k in self.evaluator.objective.outputs}

    def stable(self, g, tau) -> np.ndarray:
        """The exact stability verdict of each ``(g[i], tau[i])`` (False for tau < 0)."""
        x = _pairs(g, tau)
        gains, delays = self.evaluator.space.channel_values(x)
        return np.array([s is not None and s.stable for s in self.evaluator.screen(gains, delays)], dtype=bool)

    def evaluate(self, g, tau) -> Evaluation:
        """J, terms and every constraint for the swarm ``(g[i], tau[i])``."""
        return self.evaluator.evaluate(_pairs(g, tau))

    def __call__(self, swarm) -> np.ndarray:
        return self.evaluator(swarm)


class TimeDomainEvaluator(_FeedbackEvaluator):
    """Deprecated: the :class:`Evaluator` with a :class:`TimeMeasurement` on ``(g, tau)``."""

    name = "time"

    def __init__(self, *, road, duration, settle, model=None, dt: float = 1e-3, z_max: float = DEFAULT_Z_MAX,
                 weights=WEIGHTS, divergence_limit=None, force_limit=np.inf) -> None:
        super().__init__(road=road, model=model, z_max=z_max, weights=weights,
                         measurement={"duration": duration, "settle": settle, "dt": dt,
                                      "divergence_limit": divergence_limit, "force_limit": force_limit})


class SpectralEvaluator(_FeedbackEvaluator):
    """Deprecated: the :class:`Evaluator` with a :class:`SpectralMeasurement` on ``(g, tau)``."""

    name = "spectral"

    def __init__(self, *, road, model=None, z_max: float = DEFAULT_Z_MAX, weights=WEIGHTS, window=None,
                 spectrum=None) -> None:
        if spectrum is None:
            spectrum = DEFAULT_SPECTRUM if window is None else "lines"
        super().__init__(road=road, model=model, z_max=z_max, weights=weights,
                         measurement={"window_samples": window, "spectrum": spectrum})

    @cached_property
    def lines(self):
        """The road's :class:`~tdsuspension.road.Sinusoids`."""
        return self.road.sinusoids()

    def responses(self, g, tau) -> dict[str, np.ndarray]:
        """Closed-loop transfer functions at the road's lines, shape (p, n_lines) each."""
        from ..frequency import channel_responses

        x = _pairs(g, tau)
        parts = channel_responses(self.plant, self.lines.omega, outputs=RIDE_QUANTITIES)
        return parts.closed_loop(x[:, 0], x[:, 1])


class PlantSpectralEvaluator(_FeedbackEvaluator):
    """Deprecated: the :class:`Evaluator` of a plant's one channel with a :class:`SpectralMeasurement`."""

    name = "spectral"

    def __init__(self, *, road, plant, channel=None, speed=None, spectrum=None) -> None:
        super().__init__(road=road, plant=plant, channel=channel,
                         measurement={"speed": speed, "spectrum": DEFAULT_SPECTRUM if spectrum is None else spectrum})


class PlantTimeDomainEvaluator(_FeedbackEvaluator):
    """Deprecated: the :class:`Evaluator` of a plant's one channel with a :class:`TimeMeasurement`."""

    name = "time"

    def __init__(self, *, road, plant, duration, settle, dt: float = 1e-3, channel=None, speed=None,
                 hold: str = "linear") -> None:
        super().__init__(road=road, plant=plant, channel=channel,
                         measurement={"duration": duration, "settle": settle, "dt": dt, "speed": speed,
                                      "hold": hold})


def line_responses(model, omega) -> tuple[dict, dict, np.ndarray, np.ndarray]:
    """Deprecated: :func:`tdsuspension.frequency.channel_responses` of the model's plant.

    Returns ``(passive, forced, alpha, beta)`` with ``H = passive + forced * f`` and
    ``f = gamma alpha / (1 - gamma beta)``, ``gamma = g e^{-i omega tau}``."""
    from ..frequency import channel_responses
    from ..plant import as_plant

    moved("tdsuspension.optimize.line_responses", "tdsuspension.frequency.channel_responses")
    plant = as_plant(model, argument="model")
    omega = np.atleast_1d(check_array("omega", omega)).astype(float)
    if omega.ndim != 1:
        raise ParameterError(f"omega has {omega.ndim} dimensions, which is not allowed: must be a "
                             "1-D array of frequencies", parameter="omega", value=omega)
    if np.any(omega <= 0):
        raise ParameterError(f"omega = {float(omega[omega <= 0][0])!r} is not allowed: must be > 0 rad/s")
    parts = channel_responses(plant, omega, outputs=RIDE_QUANTITIES)
    return parts.passive, parts.forced, parts.alpha, parts.beta


def make_channel_evaluator(scenario, *, plant, tune, bounds=None, evaluator: str = "spectral",
                           g_bounds=DEFAULT_G_BOUNDS, tau_bounds=DEFAULT_TAU_BOUNDS, speed=None,
                           **options) -> Evaluator:
    """Deprecated: :func:`tdsuspension.optimize.make_evaluator` (plant first)."""
    moved("tdsuspension.optimize.channels.make_channel_evaluator", "tdsuspension.optimize.make_evaluator")
    return build_evaluator(plant, scenario, tune=tune, bounds=bounds, evaluator=evaluator, g_bounds=g_bounds,
                          tau_bounds=tau_bounds, speed=speed, **options)


def optimize_channels(scenario, *, plant, tune, bounds=None, evaluator: str = "spectral", **options) -> Optimization:
    """Deprecated: :func:`tdsuspension.optimize.optimize` (plant first, ``road=scenario``)."""
    moved("tdsuspension.optimize.channels.optimize_channels", "tdsuspension.optimize.optimize")
    return optimize(plant, road=scenario, tune=tune, bounds=bounds, evaluator=evaluator, **options)
