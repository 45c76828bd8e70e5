"""The paper's Table 1 parameters under their earlier import path: they are
:mod:`tdsuspension.paper.parameters`.

Every name warns (``DeprecationWarning``) on use and names its new home; this module goes in
the next release.
"""

from ._deprecation import module_getattr

_MOVED = {
    **{name: f"tdsuspension.paper.parameters:{name}"
       for name in ("VehicleParameters", "NondimensionalGroups", "c2_from_zeta2")},
    "GRAVITY": "tdsuspension.plant:GRAVITY",
    "parse_assignments": "tdsuspension.paper.parameters:parse_assignments",
}

__all__ = list(_MOVED)

__getattr__ = module_getattr(__name__, _MOVED)


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
