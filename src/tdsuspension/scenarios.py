"""Named simulation scenarios: the paper's harmonic and random cases and standard ones.

A :class:`Scenario` bundles a road with the default duration, settle time (start of the
metrics window), step and seed. The registry :data:`SCENARIOS` holds

* ``"paper-harmonic"``: ``x_r = 0.05 sin(6.6 t)`` m (Table 3, Figure 6), with the paper's
  reported optimum ``g = 18815.1535 N/m, tau = 0.868044 s``;
* ``"paper-random"``: ``G(f) = 7.3e-6 / f^2`` m^2/Hz on 1-8 Hz by harmonic superposition
  (Table 4; reconstructed, see :meth:`tdsuspension.road.RandomRoad.paper`), with the
  paper's reported optimum ``g = -33108.8 N/m, tau = 0.992053 s``;
* ``"iso8608-<class>-<speed>mps"`` for ISO 8608 classes A-H at a speed in m/s (any such
  name works with :func:`get_scenario`; a few common ones are listed);
* ``"bump"``: a 5 cm, 2 m long ``1 - cos`` bump at 10 m/s.
"""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass

from ._validation import check_real
from .errors import ParameterError
from .road import ISO8608_CLASSES, BumpRoad, HarmonicRoad, RandomRoad, Road

__all__ = ["Scenario", "SCENARIOS", "get_scenario", "iso8608_scenario", "scenario_names",
           "PAPER_HARMONIC_OPTIMUM", "PAPER_RANDOM_OPTIMUM"]

#: The paper's reported optimum for the harmonic case (Section 4.2), (g in N/m, tau in s).
PAPER_HARMONIC_OPTIMUM = (18815.1534673518, 0.868044394480619)
#: The paper's reported optimum for the random case; printed "g1 = -33,108.8", it is g in N/m.
PAPER_RANDOM_OPTIMUM = (-33108.79988701554, 0.992053286298810)


@dataclass(frozen=True)
class Scenario:
    """A road with default simulation settings.

    Parameters
    ----------
    name : str
    description : str
    road : Road
    duration : float
        Default simulated time, s.
    settle : float
        Default start of the metrics window, s (transients excluded).
    dt : float
        Default step, s.
    seed : int
        Seed of the road's random phases (0 and unused for deterministic roads).
    paper_optimum : tuple of float, optional
        ``(g, tau)`` the paper reports for this scenario.
    """

    name: str
    description: str
    road: Road
    duration: float
    settle: float
    dt: float
    seed: int = 0
    paper_optimum: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        duration = check_real("duration", self.duration, positive=True)
        settle = check_real("settle", self.settle, nonnegative=True)
        dt = check_real("dt", self.dt, positive=True)
        if settle >= duration:
            raise ParameterError(f"settle = {settle!r} is not allowed: must be < duration = {duration!r}")
        if dt >= duration:
            raise ParameterError(f"dt = {dt!r} is not allowed: must be < duration = {duration!r}")

    def with_seed(self, seed: int) -> "Scenario":
        """The same scenario with another seed (random roads draw new phases)."""
        seed = check_real("seed", seed, integer=True, nonnegative=True)
        road = self.road
        if isinstance(road, RandomRoad):
            road = dataclasses.replace(road, seed=seed)
        return dataclasses.replace(self, road=road, seed=seed)

    def to_dict(self) -> dict[str, object]:
        return {"name": self.name, "description": self.description, "road": self.road.to_dict(),
                "duration": self.duration, "settle": self.settle, "dt": self.dt, "seed": self.seed,
                "paper_optimum": None if self.paper_optimum is None else list(self.paper_optimum)}


def iso8608_scenario(road_class: str, speed: float, *, seed: int = 0, duration: float = 20.0,
                     settle: float = 2.0, dt: float = 5e-4) -> Scenario:
    """ISO 8608 class `road_class` at `speed` m/s (band 0.5-30 Hz, 300 lines)."""
    road = RandomRoad.iso8608(road_class, speed, seed=seed)
    return Scenario(
        name=f"iso8608-{road_class}-{speed:g}mps",
        description=f"ISO 8608 class {road_class} road at {speed:g} m/s ({speed * 3.6:g} km/h), "
                    "0.5-30 Hz, harmonic superposition",
        road=road, duration=duration, settle=settle, dt=dt, seed=seed)


def _registry() -> dict[str, Scenario]:
    seed = 2021
    scenarios = [
        Scenario(name="paper-harmonic",
                 description="the paper's harmonic case x_r = 0.05 sin(6.6 t) m (Table 3, Figure 6)",
                 road=HarmonicRoad(), duration=20.0, settle=10.0, dt=1e-3,
                 paper_optimum=PAPER_HARMONIC_OPTIMUM),
        Scenario(name="paper-random",
                 description="the paper's random case (Table 4): G(f) = 7.3e-6/f^2 m^2/Hz on 1-8 Hz",
                 road=RandomRoad.paper(seed=seed), duration=20.0, settle=2.0, dt=1e-3, seed=seed,
                 paper_optimum=PAPER_RANDOM_OPTIMUM),
        Scenario(name="bump", description="a 5 cm, 2 m long 1-cos bump at 10 m/s",
                 road=BumpRoad(), duration=5.0, settle=0.0, dt=1e-3),
    ]
    for road_class, speed in (("A", 30.0), ("B", 25.0), ("C", 20.0), ("D", 15.0)):
        scenarios.append(iso8608_scenario(road_class, speed, seed=seed))
    return {s.name: s for s in scenarios}


#: The named scenarios (see the module docstring).
SCENARIOS: dict[str, Scenario] = _registry()

_ISO_NAME = re.compile(r"^iso8608-([A-H])-([0-9]+(?:\.[0-9]+)?)mps$")


def scenario_names() -> list[str]:
    return list(SCENARIOS)


def get_scenario(name: str, *, seed: int | None = None) -> Scenario:
    """A scenario by name (any ``iso8608-<A..H>-<speed>mps`` works), optionally reseeded.

    Raises
    ------
    ParameterError
        For an unknown name.

    Examples
    --------
    >>> get_scenario("iso8608-E-12.5mps").road.road_class
    'E'
    """
    if name in SCENARIOS:
        scenario = SCENARIOS[name]
    else:
        match = _ISO_NAME.match(str(name))
        if match is None:
            raise ParameterError(
                f"scenario = {name!r} is not allowed: must be one of {', '.join(SCENARIOS)} "
                f"or iso8608-<{''.join(ISO8608_CLASSES)}>-<speed>mps"
            )
        scenario = iso8608_scenario(match.group(1), float(match.group(2)), seed=2021)
    return scenario if seed is None else scenario.with_seed(seed)
