"""The paper's 3-DOF model under its earlier import path: it is :mod:`tdsuspension.paper.vehicle`.

Every name warns (``DeprecationWarning``) on use and names its new home; this module goes in
the next release.
"""

from ._deprecation import module_getattr

_MOVED = {
    **{name: f"tdsuspension.paper.vehicle:{name}" for name in ("VehicleModel", "DelayedFeedback", "StateSpace")},
    **{name: f"tdsuspension.models.paper:{name}" for name in ("SENSORS", "ACTUATORS", "OUTPUTS", "STATE_NAMES")},
    **{name: f"tdsuspension._validation:{name}" for name in ("check_gain", "check_delay")},
    "VehicleParameters": "tdsuspension.paper.parameters:VehicleParameters",
}

__all__ = list(_MOVED)

__getattr__ = module_getattr(__name__, _MOVED)


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
