"""The comparison of controllers on the paper's named scenarios: :func:`compare_scenario`
(each controller with its defaults, on the paper's model by default) and the previous
release's :func:`compare_controllers`. Both call :func:`tdsuspension.comparison.compare`."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from .._deprecation import moved
from ..comparison import DEFAULT_CONTROLLERS, Comparison, compare
from ..errors import ParameterError
from .controllers import _vehicle

__all__ = ["compare_scenario", "compare_controllers"]


def compare_controllers(controllers, *, road, model=None, duration: float, settle: float,
                        dt: float = 1e-3, scenario: str | None = None,
                        option_names: Mapping[str, str] | None = None) -> Comparison:
    """Deprecated: :func:`compare` with ``plant=model`` (default Table 1's model)."""
    moved("tdsuspension.comparison.compare_controllers", "tdsuspension.comparison.compare(plant, controllers=...)")
    return compare(_vehicle(model), controllers=controllers, road=road, duration=duration, settle=settle, dt=dt,
                   scenario=scenario, option_names=option_names)


def compare_scenario(scenario: str = "paper-harmonic", *, controllers: Sequence[str] | None = None,
                     g: float | None = None, tau: float | None = None, duration: float | None = None,
                     settle: float | None = None, dt: float | None = None,
                     force_limit: float = math.inf, model=None,
                     option_names: Mapping[str, str] | None = None) -> Comparison:
    """:func:`compare` on a named scenario with each controller's defaults.

    Backstepping and skyhook get the gains tuned for the scenario and `model`
    (:func:`tdsuspension.tuning.tuned_controller`), LQR the weights from its road, the delayed feedback `g`, `tau` or the paper's optimum
    (:func:`tdsuspension.controllers.controller_for`).

    Parameters
    ----------
    scenario : str or Scenario
        A name of :mod:`tdsuspension.scenarios` (e.g. ``"paper-harmonic"``, ``"paper-random"``),
        or a :class:`~tdsuspension.scenarios.Scenario` (any road with its defaults).
    controllers : sequence of str, optional
        Registry names (default: those of :data:`DEFAULT_CONTROLLERS` that are registered;
        ``backstepping`` once :mod:`tdsuspension.paper.backstepping` is imported).
    g, tau : float, optional
        The delayed feedback's gain (N/m) and delay (s).
    duration, settle, dt : float, optional
        Default: the scenario's.
    force_limit : float
        Saturation of every active controller, N.
    model : VehicleModel, optional
    option_names : mapping of str to str, optional
        How the arguments are called in messages (see :func:`compare`).
    """
    from ..scenarios import Scenario, get_scenario
    from ..tuning import tuned_controller

    sc = scenario if isinstance(scenario, Scenario) else get_scenario(scenario)
    if controllers is None:
        from ..controllers.registry import CONTROLLERS

        controllers = [name for name in DEFAULT_CONTROLLERS if name in CONTROLLERS]
    names = list(dict.fromkeys(controllers))
    if not names:
        raise ParameterError("controllers = [] is not allowed: give at least one controller")
    if "delay" not in names and (g is not None or tau is not None):
        raise ParameterError("g and tau are not allowed without the controller 'delay'")
    ctrls = {n: tuned_controller(n, scenario=sc.name, model=model, road=sc.road,
                               g=g if n == "delay" else None, tau=tau if n == "delay" else None,
                               force_limit=force_limit) for n in names}
    return compare(_vehicle(model), controllers=ctrls, road=sc.road,
                   duration=sc.duration if duration is None else duration,
                   settle=sc.settle if settle is None else settle,
                   dt=sc.dt if dt is None else dt, scenario=sc.name, option_names=option_names)

