"""The reproduction report under its earlier name: it is :mod:`tdsuspension.paper.report`.

Every name warns (``DeprecationWarning``) on use and names its new home; this module goes in
the next release.
"""

from .._deprecation import module_getattr

_MOVED = {name: f"tdsuspension.paper.report:{name}" for name in ("reproduce", "ReproductionResult")}

__all__ = list(_MOVED)

__getattr__ = module_getattr(__name__, _MOVED)


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
