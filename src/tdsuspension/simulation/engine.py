"""The one entry point of the simulator, :func:`simulate`, and its engines chosen by the
loop's structure (:data:`ENGINES`)."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from .._deprecation import moved
from .._validation import check_choice, refuse
from ..errors import ParameterError
from ..plant import Plant, as_plant
from ..road import ProfileRoad, Road
from .inputs import _REST, ForceLaw, History, PlantForceLaw, PlantHistory
from .one_channel import serves_one_channel
from .plant import simulate_generic
from .result import SimulationResult
from .simulator import KERNELS, simulate_one_channel

__all__ = ["simulate", "ENGINES", "Engine", "LoopStructure", "engine_for"]


@dataclass(frozen=True)
class LoopStructure:
    """What decides the engine: the loop's shape, never a preset's name.

    Attributes
    ----------
    n_states, n_channels, n_contacts : int
    one_channel_form : bool
        The options are the one-channel engine's: one road, a force law and a history of
        the state vector (:class:`ForceLaw`, :class:`History`) or none beyond rest (or, for
        a measured profile, the static equilibrium on its height at t = 0), no per-channel
        names.
    batch_of_plants : bool
        A sequence of plants, one per particle.
    """

    n_states: int
    n_channels: int
    n_contacts: int
    one_channel_form: bool
    batch_of_plants: bool = False


@dataclass(frozen=True)
class Engine:
    """A registered way to run a loop: `serves` says for which structures, `run` runs it."""

    name: str
    serves: Callable[[LoopStructure], bool]
    run: Callable[..., SimulationResult]
    summary: str


def _serves_one_channel(s: LoopStructure) -> bool:
    return s.one_channel_form and not s.batch_of_plants and (s.n_states, s.n_channels, s.n_contacts) == (6, 1, 1)


#: The engines, most specialised first: the first whose ``serves`` accepts the structure runs.
ENGINES: list[Engine] = [
    Engine("one-channel", _serves_one_channel, lambda **kw: _run_one_channel(**kw),
           "one channel on six states and one contact (any plant of that shape): the prepared Simulator "
           "with the hand-unrolled kernel as its fast path (and the SIMD lane kernel where the force is "
           "explicit)"),
    Engine("generic", lambda s: True, lambda **kw: _run_generic(**kw),
           "any plant, any number of channels and contacts: the SIMD lane kernel"),
]


def engine_for(structure: LoopStructure) -> Engine:
    """The first engine of :data:`ENGINES` that serves `structure` (a :class:`LoopStructure`)."""
    if not isinstance(structure, LoopStructure):
        raise refuse("structure", structure, "must be a LoopStructure")
    for engine in ENGINES:
        if engine.serves(structure):
            return engine
    raise ParameterError(f"plant is not allowed: no simulation engine serves {structure}")


def _one_channel_values(name: str, value):
    """A one-channel loop's gains or delays as (p,) (accepting (p, 1) too; the engine checks them)."""
    if value is None or isinstance(value, (str, bytes)):
        return value
    try:
        a = np.asarray(value)
    except (TypeError, ValueError):
        return value
    if a.ndim == 2 and a.shape[1] == 1:
        return a[:, 0]
    if a.ndim > 1:
        raise refuse(name, value, "must have one column: the plant has one channel")
    return value


def _run_one_channel(*, plant, road, gains, delays, options, names) -> SimulationResult:
    del options["speed"], options["force_limits"]     # one contact: no wheelbase delay; limits: named
    history = options["history"]
    if isinstance(history, PlantHistory):             # rest, or the equilibrium on a profile's start
        options["history"] = None if history.kind == "equilibrium" else _REST
    elif history is None and isinstance(plant, Plant):
        options["history"] = _REST                    # a plant starts at rest unless told otherwise
    outputs = options.pop("outputs")
    if outputs is not None:
        options["outputs"] = (outputs,) if isinstance(outputs, str) else tuple(outputs)
    result = simulate_one_channel(plant, road, g=_one_channel_values(names[0], gains),
                                  tau=_one_channel_values(names[1], delays), names=names, **options)
    if isinstance(plant, Plant) and options["force_law"] is None:    # a plant's law is by its names
        result = dataclasses.replace(result, force_law=PlantForceLaw())
    return result


def _run_generic(*, plant, road, gains, delays, options, names) -> SimulationResult:
    kernel = options.pop("kernel")
    if kernel == "paper":
        raise refuse("kernel", kernel, "the hand-unrolled kernel serves one channel on six states only: "
                     "use 'auto' or 'generic'")
    return simulate_generic(plant, road, gains=gains, delays=delays, **options)


def _one_channel_history(history, road) -> bool:
    """True if the one-channel engine runs `history` given by the plant's names: rest, or the
    static equilibrium on a measured profile's height at t = 0 (every particle its own)."""
    if not isinstance(history, PlantHistory) or history.initial:
        return False
    if history.kind == "rest":
        return True
    return (history.kind == "equilibrium" and isinstance(road, ProfileRoad)
            and history.road_height == float(road.displacement(0.0)))


def _structure(plant, road, force_law, history, force_limits) -> tuple[object, LoopStructure]:
    if not isinstance(plant, (str, bytes, Plant)) and isinstance(plant, Sequence) and plant \
            and all(isinstance(p, Plant) for p in plant):
        first = plant[0]
        return plant, LoopStructure(len(first.state_names), len(first.channels), len(first.contacts), False,
                                    batch_of_plants=True)
    inner = as_plant(plant)
    named = isinstance(force_law, PlantForceLaw) or isinstance(history, PlantHistory) or bool(force_limits)
    scalar = isinstance(force_law, ForceLaw) or isinstance(history, History)
    if named and scalar:
        raise refuse("history", history, "must be a PlantHistory with a PlantForceLaw (by the plant's names), "
                     "or a History with a ForceLaw (of the state vector)")
    if scalar and not serves_one_channel(inner):
        raise refuse("force_law" if isinstance(force_law, ForceLaw) else "history",
                     force_law if isinstance(force_law, ForceLaw) else history,
                     "must be a PlantForceLaw / PlantHistory (by the plant's names) for a plant that is not "
                     "one channel on six states and one contact")
    one_form = isinstance(road, Road) and (force_law is None or isinstance(force_law, ForceLaw)) \
        and not force_limits and (history is None or isinstance(history, History)
                                  or _one_channel_history(history, road))
    structure = LoopStructure(len(inner.state_names), len(inner.channels), len(inner.contacts), one_form)
    return (plant if structure.one_channel_form else inner), structure


def simulate(plant, road, *, duration: float, dt: float = 1e-3, gains=None, delays=None,
             speed: float | None = None, hold: str = "linear", outputs: Sequence[str] | None = None,
             force_law: ForceLaw | PlantForceLaw | None = None,
             force_limits: Mapping[str, float] | None = None,
             history: History | PlantHistory | None = None, save_every: int = 1,
             keep_states: bool = True, divergence_limit: float | None = None,
             check_stability: bool = True, kernel: str = "auto", engine: str = "auto", g=None,
             tau=None) -> SimulationResult:
    """Simulate a plant's delayed loop for a batch of channel settings.

    Parameters
    ----------
    plant : Plant, adapter carrying one (a ``VehicleModel``), or sequence of Plant
        The vehicle and its channels ``f_j = g_j y_j(t - tau_j)``. A sequence of plants
        of the same structure runs one particle per plant.
    road : Road or mapping of track -> Road
        One profile for every track, or one per track; each contact sees its track's
        profile delayed by ``Plant.contact_delays(speed)``.
    duration : float
        Simulated time, s (rounded up to a whole number of steps).
    dt : float
        Step, s (default 1e-3; it must resolve the road, see :func:`check_step`).
    gains, delays : array_like, shape (p, K), (K,) or, for one channel, (p,), optional
        Each particle's channel gains and delays (s), in the order of ``plant.channels``;
        default the plant's own.
    speed : float, optional
        Vehicle speed for the wheelbase delays, m/s (several contacts).
    hold : {"linear", "cubic"}
        Input hold: linear (error ``O(dt^2)``) or cubic Hermite (``O(dt^4)``).
    outputs : sequence of str, optional
        Output names of the plant (default all).
    force_law : PlantForceLaw or ForceLaw, optional
        Force limits, dissipative-only devices and instantaneous feedback, by the plant's
        names (:class:`PlantForceLaw`) or, for the one-channel adapter, of its state vector
        (:class:`ForceLaw`).
    force_limits : mapping of channel name -> float, optional
        Short for ``PlantForceLaw(force_limits=...)``, N.
    history : PlantHistory or History, optional
        The state before t = 0 (default rest; on a measured profile under the one-channel
        adapter, the static equilibrium on its first sample).
    save_every : int
        Keep every `save_every`-th node.
    keep_states : bool
        Store the state histories (False leaves ``states`` as None).
    divergence_limit : float, optional
        The safety net's bound on every state component, m or m/s (default
        :data:`DIVERGENCE_FACTOR` times the input's size).
    check_stability : bool
        Decide every particle's loop first and simulate only those not found unstable.
    kernel : {"auto", "generic", "paper"}
        The compiled loop of the one-channel engine (:data:`KERNELS`); a loop of any other
        structure runs the generic one.
    engine : {"auto", "one-channel", "generic"}
        The engine of :data:`ENGINES` (default the first that serves the loop's structure,
        :func:`engine_for`); a named one must serve it.
    g, tau : deprecated
        Old spellings of `gains` and `delays`.

    Returns
    -------
    SimulationResult

    Examples
    --------
    >>> from tdsuspension import VehicleModel
    >>> from tdsuspension.road import HarmonicRoad
    >>> res = simulate(VehicleModel(), HarmonicRoad(), duration=2.0, gains=[0.0, 3000.0], delays=0.5)
    >>> res.states.shape, res.stable.tolist(), res.success.tolist()
    ((2, 2001, 6), [True, True], [True, True])
    >>> late = simulate(VehicleModel(), HarmonicRoad(), duration=2.0, gains=1.5e5, delays=0.046)
    >>> late.stable.tolist(), late.simulated.tolist(), late.unstable_roots.tolist(), late.status.tolist()
    ([False], [False], [2], [2])
    >>> fast = simulate(VehicleModel(), HarmonicRoad(), duration=2.0, dt=0.01, hold="cubic",
    ...                 gains=3000.0, delays=0.5)
    >>> bool(abs(fast.states[0, -1] - res.states[1, ::10][-1]).max() < 1e-5)
    True
    """
    for old, new, value in (("g", "gains", g), ("tau", "delays", tau)):
        if value is not None:
            moved(f"simulate(..., {old}=...)", f"simulate(..., {new}=...)")
            if (gains if new == "gains" else delays) is not None:
                raise refuse(old, value, f"must not be given with {new}")
    names = ("g" if g is not None else "gains", "tau" if tau is not None else "delays")
    gains = g if g is not None else gains
    delays = tau if tau is not None else delays
    for name, value in zip(names, (gains, delays)):
        if isinstance(value, (str, bytes)):
            raise refuse(name, value, "must be an array of real numbers")
        if value is not None and np.ndim(value) >= 1 and np.size(value) == 0:
            raise ParameterError(f"{names[0]} and {names[1]} with 0 particles are not allowed: give at least one row",
                                 parameter=name)
    check_choice("kernel", kernel, KERNELS)
    check_choice("engine", engine, ("auto",) + tuple(e.name for e in ENGINES))
    target, structure = _structure(plant, road, force_law, history, force_limits)
    options = dict(duration=duration, dt=dt, speed=speed, hold=hold, outputs=outputs, force_law=force_law,
                   force_limits=force_limits, history=history, save_every=save_every, keep_states=keep_states,
                   divergence_limit=divergence_limit, check_stability=check_stability, kernel=kernel)
    chosen = engine_for(structure)
    if engine != "auto" and engine != chosen.name:
        chosen = next(e for e in ENGINES if e.name == engine)
        if not chosen.serves(structure):
            raise refuse("engine", engine, f"the {engine} engine does not serve this loop ({structure})")
    if chosen.name != "one-channel":
        target = as_plant(plant) if not structure.batch_of_plants else target
    return chosen.run(plant=target, road=road, gains=gains, delays=delays, options=options, names=names)


def simulate_plant(plant, road, **options) -> SimulationResult:
    """Deprecated: :func:`simulate` (same arguments, the generic engine)."""
    moved("tdsuspension.simulation.simulate_plant", "tdsuspension.simulation.simulate")
    return simulate_generic(plant, road, **options)

