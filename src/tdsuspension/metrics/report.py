"""Every ride metric of a run at once: RMS and peaks, ISO 2631-1 and the constraints."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .iso2631 import ComfortMetrics, iso2631
from .ride import DEFAULT_Z_MAX, ConstraintCheck, RideMetrics, check_constraints, ride_metrics

__all__ = ["RideReport", "ride_report"]


# ---------------------------------------------------------------------------------------
# everything at once
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class RideReport:
    """RMS, peaks, ISO 2631-1 and constraints of one simulation batch."""

    metrics: RideMetrics
    comfort: ComfortMetrics
    constraints: ConstraintCheck

    @property
    def stable(self) -> np.ndarray:
        return self.metrics.stable

    def to_dict(self, particle: int | None = None) -> dict[str, object]:
        if particle is None and self.stable.size == 1:
            particle = 0
        stable = self.stable.tolist() if particle is None else bool(self.stable[particle])
        return {"stable": stable, **self.metrics.to_dict(particle),
                "iso2631": self.comfort.to_dict(particle),
                "constraints": self.constraints.to_dict(particle)}


def ride_report(result, *, settle: float = 0.0, until: float | None = None,
                z_max: float = DEFAULT_Z_MAX) -> RideReport:
    """All ride metrics of a simulation over the window after `settle` (see the module)."""
    return RideReport(metrics=ride_metrics(result, settle=settle, until=until),
                      comfort=iso2631(result, settle=settle, until=until),
                      constraints=check_constraints(result, z_max=z_max, settle=settle, until=until))
