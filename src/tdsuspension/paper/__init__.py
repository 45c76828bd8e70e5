"""What is specific to the paper, "Time-Delay Vibration Reduction Control of 3-DOF Vehicle
Model with Vehicle Seat" (MDPI, 2021), on top of the generic layer.

- :mod:`.vehicle`: its model as an adapter on the ``seat-quarter-car`` preset,
  :class:`~tdsuspension.paper.vehicle.VehicleModel` with one
  :class:`~tdsuspension.paper.vehicle.DelayedFeedback` (Eq. 1-5);
- :mod:`.parameters`: its Table 1 (:class:`~tdsuspension.paper.parameters.VehicleParameters`,
  :data:`~tdsuspension.paper.parameters.PAPER_TABLE1`) and the dimensionless groups of Eq. (6)-(8);
- :mod:`.charts`: its Figure 3 -- the (g1, zeta2) plane by the sign list of F (Table 2),
  with exact class boundaries -- and the (g, tau) chart of its model, with its optima
  :data:`~tdsuspension.paper.charts.PAPER_OPTIMA`;
- :mod:`.backstepping`: its baseline controller, derived for its seat-body-wheel model;
- :mod:`.tables`: the RMS values of its Tables 3 and 4;
- :mod:`.report`: the reproduction report (``tdsuspension reproduce``), which also holds
  the numbers the paper prints (Table 1, its Figure 2 peaks, the Table 2 sign lists).

The paper's model itself is the preset ``seat-quarter-car`` of :mod:`tdsuspension.models`,
the default of every command. This package reads the generic layer (plant, analyses,
controllers, design); nothing there imports it, except the command line and the
compatibility names the earlier import paths keep for one release.
"""

from __future__ import annotations

import importlib

_MODULES = ("vehicle", "parameters", "charts", "backstepping", "controllers", "comparison", "report", "tables")

__all__ = [*_MODULES, "VehicleModel", "DelayedFeedback", "StateSpace", "SENSORS", "ACTUATORS", "OUTPUTS",
           "STATE_NAMES", "VehicleParameters", "NondimensionalGroups", "PAPER_TABLE1", "c2_from_zeta2",
           "Backstepping", "PAPER_OPTIMA", "PAPER_TABLE2", "PAPER_TABLES", "damping_gain_map", "gain_delay_chart",
           "class_boundaries", "reproduce", "ReproductionResult"]

#: Names of this package and the module each is defined in, imported on first use (the
#: report pulls in the optimiser and the comparison, which the charts do not need).
_NAMES = {
    **{name: "vehicle" for name in ("VehicleModel", "DelayedFeedback", "StateSpace", "SENSORS", "ACTUATORS",
                                    "OUTPUTS", "STATE_NAMES")},
    **{name: "parameters" for name in ("VehicleParameters", "NondimensionalGroups", "PAPER_TABLE1",
                                       "c2_from_zeta2")},
    "Backstepping": "backstepping",
    "PAPER_OPTIMA": "charts", "damping_gain_map": "charts", "gain_delay_chart": "charts",
    "class_boundaries": "charts",
    "PAPER_TABLE2": "report.stages",
    "PAPER_TABLES": "tables",
    "reproduce": "report.reproduce", "ReproductionResult": "report.reproduce",
}


def __getattr__(name: str):
    if name in _MODULES:
        return importlib.import_module(f"{__name__}.{name}")
    if name in _NAMES:
        return getattr(importlib.import_module(f"{__name__}.{_NAMES[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
