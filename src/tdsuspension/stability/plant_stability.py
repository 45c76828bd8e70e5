"""Old home of the verdict on any plant's loop: :mod:`tdsuspension.stability.analysis`.

``analyze_plant_stability`` and ``PlantStability`` are deprecated aliases of
:func:`tdsuspension.stability.analyze_stability` and
:class:`tdsuspension.stability.StabilityAnalysis` (one entry point, one record).
"""

from __future__ import annotations

from .._deprecation import module_getattr, moved
from .analysis import METHODS, active_channels, stability_method

__all__ = ["METHODS", "active_channels", "stability_method"]


def analyze_plant_stability(plant, *, tau_max: float | None = None):
    """Deprecated: :func:`tdsuspension.stability.analyze_stability` (the same record)."""
    from .analysis import analyze_stability

    moved("tdsuspension.stability.analyze_plant_stability", "tdsuspension.stability.analyze_stability")
    return analyze_stability(plant, tau_max=tau_max)


__getattr__ = module_getattr(__name__, {
    "PlantStability": "tdsuspension.stability.analysis:StabilityAnalysis",
    "one_channel_delay_system": "tdsuspension.stability.spectrum:one_channel_delay_system",
})
