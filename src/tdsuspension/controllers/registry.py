"""The controllers by name: :data:`CONTROLLERS` and :func:`controller_for`, filled by
plug-ins with :func:`register_controller` (as :mod:`tdsuspension.paper` registers its
backstepping when it is imported)."""

from __future__ import annotations

import math
from collections.abc import Callable

from .._validation import check_choice
from ..errors import ParameterError
from .base import Controller
from .laws import DelayedFeedbackController, Passive, Skyhook
from .lqr import LQR

__all__ = ["CONTROLLERS", "controller_for", "controller_names", "register_controller"]

# ---------------------------------------------------------------------------------------
# registry
# ---------------------------------------------------------------------------------------
#: Controller names and what they build (see :func:`controller_for`).
CONTROLLERS: dict[str, str] = {
    "passive": "passive suspension (no actuator force)",
    "delay": "the paper's delayed wheel-displacement feedback f = g x_u(t - tau)",
    "skyhook": "ideal skyhook damper f = c_sky xdot_s, c_sky tuned on Eq. (15)",
    "skyhook-semiactive": "Karnopp's clipped (semi-active) skyhook, c_sky tuned on Eq. (15)",
    "lqr": "full-state LQR on the four Eq. (15) terms and the force (road-relative coordinates)",
}


#: The builders of registered plug-in controllers: ``build(scenario, **active)`` with
#: `scenario` one of the tuned scenarios and `active` the saturation (``force_limit``).
_PLUGINS: dict[str, Callable[..., Controller]] = {}


def register_controller(name: str, description: str, build: Callable[..., Controller]) -> None:
    """Add a controller to :data:`CONTROLLERS` under `name` (a plug-in, e.g. the paper's).

    Parameters
    ----------
    name : str
        The registry name (not one of the built-in controllers).
    description : str
        One line for :data:`CONTROLLERS` and the command line's help.
    build : callable
        ``build(scenario, force_limit=...)`` -> :class:`Controller`, the controller with its
        gains tuned for ``"paper-harmonic"`` or ``"paper-random"``.

    Raises
    ------
    ParameterError
        If `name` is a built-in controller or registered by another builder.
    """
    if not isinstance(name, str) or not name or not callable(build):
        raise ParameterError(f"register_controller({name!r}, ..., {build!r}) is not allowed: give a name and "
                             "a callable builder", parameter="name", value=name)
    if name in CONTROLLERS and _PLUGINS.get(name) is not build:
        raise ParameterError(f"name = {name!r} is not allowed: a controller of that name is already registered",
                             parameter="name", value=name)
    CONTROLLERS[name] = str(description)
    _PLUGINS[name] = build


def controller_names() -> list[str]:
    return list(CONTROLLERS)


def controller_for(name: str, *, scenario: str | None = None, model=None, road=None,
                   g: float | None = None, tau: float | None = None,
                   force_limit: float = math.inf, sensor: str = "wheel_displacement",
                   actuator: str = "body_wheel") -> Controller:
    """A controller by registry name with the defaults for a scenario.

    Parameters
    ----------
    name : str
        One of :data:`CONTROLLERS` (``backstepping`` once :mod:`tdsuspension.paper`, which
        registers it, is imported).
    scenario : str, optional
        ``"paper-harmonic"`` or ``"paper-random"`` select the gains tuned for that road
        and, for ``delay``, the paper's optimum; other scenarios use the paper-random
        gains (LQR: weights from `road`, or from the paper-random road for a road
        without a spectrum, a bump or a measured profile).
    model : VehicleModel or Plant, optional
        Vehicle (LQR weights are computed for it; :meth:`LQR.from_objective`). Plug-ins (backstepping) and skyhook get the gains
        stored for Table 1's vehicle; :func:`tdsuspension.tuning.tuned_controller` tunes
        them for `model`.
    road : Road, optional
        Road for the LQR weights (default: the scenario's).
    g, tau : float, optional
        Delayed feedback (``delay`` only): both, or neither for the paper's optimum of the
        scenario.
    force_limit : float
        Saturation for every active controller, N.
    sensor, actuator : str
        The delayed feedback's measured signal and force location (``delay`` only; the
        other controllers act between body and wheel).

    Raises
    ------
    ParameterError
        For an unknown name, or ``g``/``tau`` missing for ``delay`` on a road without a
        paper optimum, or given for another controller.
    """
    check_choice("controller", name, CONTROLLERS)
    if name != "delay" and (g is not None or tau is not None):
        raise ParameterError(f"g = {g!r}, tau = {tau!r} are not allowed for controller {name!r}: "
                             "they belong to the delayed feedback")
    if name != "delay" and (sensor, actuator) != ("wheel_displacement", "body_wheel"):
        raise ParameterError(f"sensor = {sensor!r}, actuator = {actuator!r} are not allowed for "
                             f"controller {name!r}: they belong to the delayed feedback")
    tuned_for = scenario if scenario in ("paper-harmonic", "paper-random") else "paper-random"
    active = {} if force_limit == math.inf else {"force_limit": force_limit}
    if name == "passive":
        return Passive()
    if name == "delay":
        if (g is None) != (tau is None):
            given, missing = ("g", "tau") if tau is None else ("tau", "g")
            raise ParameterError(
                f"{given} without {missing} is not allowed for the delayed feedback: give both (or "
                "neither, for the paper's optimum on its harmonic and random roads)")
        if g is None or tau is None:
            if scenario not in ("paper-harmonic", "paper-random"):
                raise ParameterError(
                    f"g = {g!r}, tau = {tau!r} are not allowed for the delayed feedback on "
                    f"scenario {scenario!r}: give both (only the paper's harmonic and random "
                    "roads have default values)")
            optimum = DelayedFeedbackController.paper_optimum(scenario)
            g, tau = optimum.g, optimum.tau
        return DelayedFeedbackController(g=g, tau=tau, sensor=sensor, actuator=actuator, **active)
    if name in _PLUGINS:
        return _PLUGINS[name](tuned_for, **active)
    if name in ("skyhook", "skyhook-semiactive"):
        return Skyhook.tuned(tuned_for, semi_active=name == "skyhook-semiactive", **active)
    # lqr
    if road is None or not road.has_spectrum:
        # a bump or a measured profile has no spectrum to weigh by: the paper-random
        # weights, as the other controllers' gains on such roads
        from ..scenarios import get_scenario

        road = get_scenario(tuned_for if road is not None or scenario is None else scenario).road
    return LQR.from_objective(model, road, **active)

