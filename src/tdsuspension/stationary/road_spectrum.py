"""The road's continuous displacement spectrum ``G(f) = level f^-w`` on a band."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validation import check_real
from ..errors import ParameterError

__all__ = ["RoadSpectrum", "as_spectrum"]


@dataclass(frozen=True, kw_only=True)
class RoadSpectrum:
    """One-sided road displacement PSD ``G(f) = level f^-waviness`` on ``[f_min, f_max]`` Hz.

    Parameters
    ----------
    level : float
        m^2/Hz at 1 Hz (for ``waviness = 2``: ``G_v = 4 pi^2 level`` is the one-sided PSD
        of the road velocity, (m/s)^2/Hz).
    waviness : float
        The exponent w (ISO 8608: 2).
    f_min, f_max : float
        Band, Hz (default the whole axis: 0 to infinity).
    """

    level: float
    waviness: float = 2.0
    f_min: float = 0.0
    f_max: float = math.inf

    def __post_init__(self) -> None:
        object.__setattr__(self, "level", float(check_real("level", self.level, positive=True)))
        object.__setattr__(self, "waviness", float(check_real("waviness", self.waviness, low=0.0, high=4.0)))
        object.__setattr__(self, "f_min", float(check_real("f_min", self.f_min, nonnegative=True)))
        f_max = self.f_max
        if not (isinstance(f_max, (int, float)) and not isinstance(f_max, bool) and f_max == math.inf):
            f_max = float(check_real("f_max", f_max, positive=True))
        if f_max <= self.f_min:
            raise ParameterError(f"f_max = {f_max!r} is not allowed: must be > f_min = {self.f_min!r}")
        object.__setattr__(self, "f_max", float(f_max))

    @classmethod
    def iso8608(cls, road_class: str, speed: float, *, waviness: float = 2.0, f_min: float = 0.0,
                f_max: float = math.inf) -> "RoadSpectrum":
        """ISO 8608 class `road_class` driven at `speed` m/s (temporal PSD)."""
        from ..road import iso8608_level

        # the exponent enters the level, so it is checked before the level is computed
        waviness = float(check_real("waviness", waviness, low=0.0, high=4.0))
        return cls(level=iso8608_level(road_class, speed, waviness=waviness), waviness=waviness,
                   f_min=f_min, f_max=f_max)

    @classmethod
    def of_road(cls, road) -> "RoadSpectrum":
        """The continuous spectrum a :class:`~tdsuspension.road.RandomRoad` samples."""
        from ..road import RandomRoad

        if not isinstance(road, RandomRoad):
            raise ParameterError(f"road = {road!r} is not allowed: must be a RandomRoad")
        return cls(level=road.level, waviness=road.waviness, f_min=road.f_min, f_max=road.f_max)

    @property
    def white_velocity(self) -> bool:
        """True for white road velocity on the whole axis (w = 2, band 0 to infinity)."""
        return self.waviness == 2.0 and self.f_min == 0.0 and self.f_max == math.inf

    def psd(self, f) -> np.ndarray:
        """``G(f)``, m^2/Hz (zero outside the band)."""
        f = np.asarray(f, dtype=float)
        inside = (f >= self.f_min) & (f <= self.f_max) & (f > 0)
        safe = np.where(inside, f, 1.0)
        return np.where(inside, self.level * safe ** (-self.waviness), 0.0)

    def to_dict(self) -> dict[str, object]:
        return {"level_m2_per_Hz": self.level, "waviness": self.waviness, "f_min_Hz": self.f_min,
                "f_max_Hz": None if self.f_max == math.inf else self.f_max}



def as_spectrum(road, *, argument: str = "road") -> "RoadSpectrum":
    """A :class:`RoadSpectrum`, or the continuous spectrum a
    :class:`~tdsuspension.road.RandomRoad` samples (:meth:`RoadSpectrum.of_road`)."""
    from ..road import RandomRoad

    if isinstance(road, RoadSpectrum):
        return road
    if isinstance(road, RandomRoad):
        return RoadSpectrum.of_road(road)
    raise ParameterError(f"{argument} = {road!r:.80} is not allowed: must be a RoadSpectrum or a RandomRoad",
                         parameter=argument)
