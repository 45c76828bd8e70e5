"""Controller comparison in the layout of the paper's Tables 3 and 4 (and its Figure 6).

For each controller: the stability check (an unstable design is reported, not
simulated), a time simulation on the road from rest, and the RMS and peak of the four
ride quantities of Eq. (15) -- passenger acceleration, body acceleration, suspension
deflection, tyre dynamic load -- over two windows:

- ``steady_state``: ``settle <= t <= duration`` (start-up transient excluded; the stable
  comparison, and for a harmonic road the values are the steady-state amplitudes);
- ``with_transient``: ``0 <= t <= duration``. The paper's Table 3 RMS values include the
  start-up transient of a finite window (its window is not stated).

Improvements are ``100 (sigma_ref - sigma) / sigma_ref`` percent (the paper's
"optimized percentage"), against the passive suspension and against backstepping.
For linear controllers on sinusoidal roads the exact steady-state RMS from the
frequency domain (:func:`tdsuspension.tuning.steady_state_rms`) is given too: it is what
the steady-state window converges to.

:func:`compare` takes any :class:`~tdsuspension.plant.Plant` (the paper's ``VehicleModel``
runs on its own simulator) and returns one :class:`Comparison`; on a plant it uses the
plant simulator (:func:`tdsuspension.simulation.simulate`): the quantities are the outputs of the plant's objective and its actuator forces, and the controllers
those that apply on any plant (:data:`PLANT_CONTROLLERS`; backstepping is derived for the
paper's model only).

A :class:`Comparison` may carry a published table shown beside it (:attr:`Comparison.paper_table`):
the paper's layer attaches its printed Tables 3 and 4 to a comparison of the paper's model on
its roads (:func:`tdsuspension.paper.report.comparisons.with_paper_table`). The old name
``PAPER_TABLES`` here is deprecated: use :data:`tdsuspension.paper.tables.PAPER_TABLES`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from ._deprecation import module_getattr
from ._validation import check_choice
from .controllers import ClosedLoopStability, Controller, Passive
from .errors import ParameterError
from .metrics import RIDE_QUANTITIES, ride_metrics
from .plant import Plant, as_plant

__all__ = [
    "DEFAULT_CONTROLLERS",
    "WINDOWS",
    "ControllerRun",
    "Comparison",
    "PLANT_CONTROLLERS",
    "compare",
    "compare_plant_controllers",
    "improvement_percent",
]

#: The controllers compared by default (the paper's three, then the classics).
DEFAULT_CONTROLLERS = ("passive", "backstepping", "delay", "skyhook", "lqr")

#: The registry names of the controllers that apply on any plant (skyhook, ideal or clipped,
#: and LQR on the actuators its delayed channels drive; backstepping is derived for the
#: paper's model).
PLANT_CONTROLLERS = ("passive", "delay", "skyhook", "skyhook-semiactive", "lqr")

#: The two metric windows.
WINDOWS = ("steady_state", "with_transient")

#: Units of the ride quantities, for tables.
UNITS = {"passenger_acceleration": "m/s^2", "body_acceleration": "m/s^2",
         "suspension_deflection": "m", "tire_dynamic_load": "N", "actuator_force": "N"}

#: Units of a plant's outputs by their quantity (a pitch or roll acceleration: rad/s^2).
QUANTITY_UNITS = {"acceleration": "m/s^2", "velocity": "m/s", "displacement": "m", "deflection": "m",
                  "force": "N", "dynamic_load": "N", "actuator_force": "N"}

def improvement_percent(value: float, reference: float) -> float | None:
    """``100 (reference - value) / reference``; None if either is not finite or ref is 0."""
    if not (math.isfinite(value) and math.isfinite(reference)) or reference == 0:
        return None
    return 100.0 * (reference - value) / reference


@dataclass(frozen=True, eq=False)
class ControllerRun:
    """One controller of a comparison.

    Attributes
    ----------
    name : str
        Key in the comparison (the controller's name, made unique).
    controller : Controller
    stability : ClosedLoopStability
        The check made before simulating.
    result : SimulationResult or None
        None if the loop is unstable (never simulated).
    metrics : dict of str -> RideMetrics
        Per window (:data:`WINDOWS`); empty if unstable. The actuator force is included.
    exact_steady_state_rms : dict of str -> float or None
        Frequency-domain steady-state RMS (linear controllers, sinusoidal roads).
    quantities : tuple of str
        The compared outputs (default the paper's four of Eq. 15).
    forces : tuple of str
        The actuator-force outputs (one: ``actuator_force`` is ``{"rms", "peak"}`` in
        :meth:`to_dict`; several: keyed by output name).
    channels : tuple of dict
        On a plant, the delayed channels the controller drives (name, sensor, actuator, g,
        tau): the delayed feedback measures the plant's own sensor.
    """

    name: str
    controller: Controller
    stability: ClosedLoopStability
    result: object | None
    metrics: dict
    exact_steady_state_rms: dict | None
    quantities: tuple = RIDE_QUANTITIES
    forces: tuple = ("actuator_force",)
    channels: tuple = ()

    @property
    def simulated(self) -> bool:
        """The run was simulated (an unstable loop never is)."""
        flags = None if self.result is None else self.result.simulated
        return self.result is not None and (flags is None or bool(flags[0]))

    @property
    def bounded(self) -> bool | None:
        """The run stayed within the simulator's safety bound (None: not simulated)."""
        return None if self.result is None else bool(self.result.bounded[0])

    @property
    def stable(self) -> bool:
        if not self.stability.stable or self.result is None:
            return False
        verdict = self.result.stable     # the paper's simulator: its verdict and bounded
        return bool(self.result.bounded[0]) and (verdict is None or bool(verdict[0]))

    def rms(self, window: str = "steady_state") -> dict[str, float]:
        """RMS of the compared quantities over a window (inf when unstable)."""
        check_choice("window", window, WINDOWS)
        if not self.metrics:
            return {q: math.inf for q in self.quantities}
        return {q: float(self.metrics[window].rms[q][0]) for q in self.quantities}

    def peak(self, window: str = "steady_state") -> dict[str, float]:
        check_choice("window", window, WINDOWS)
        if not self.metrics:
            return {q: math.inf for q in self.quantities}
        return {q: float(self.metrics[window].peak[q][0]) for q in self.quantities}

    def _window_dict(self, window: str) -> dict[str, object]:
        if not self.metrics:
            return {"rms": None, "peak": None, "actuator_force": None}
        m = self.metrics[window]
        forces = {f: {"rms": float(m.rms[f][0]), "peak": float(m.peak[f][0])} for f in self.forces}
        return {"rms": self.rms(window), "peak": self.peak(window),
                "actuator_force": next(iter(forces.values())) if len(forces) == 1 else forces}

    def to_dict(self, model=None) -> dict[str, object]:
        """The run as JSON; the controller's gains are those on `model`, the vehicle
        simulated (a VehicleModel or a Plant; default Table 1)."""
        steady = self._window_dict("steady_state")
        record = (self.controller.plant_to_dict(model) if isinstance(model, Plant)
                  else self.controller.to_dict(model))
        out = {"stable": self.stable, **steady,
               "with_transient": self._window_dict("with_transient"),
               "exact_steady_state_rms": self.exact_steady_state_rms,
               "controller": record, "stability": self.stability.to_dict()}
        if self.channels:
            out["channels"] = [dict(c) for c in self.channels]
        if self.result is not None and not self.stable:
            out["diverged_at"] = float(self.result.diverged_at[0])
        return out


@dataclass(frozen=True, eq=False)
class Comparison:
    """Result of :func:`compare` (see the module docstring).

    Attributes
    ----------
    runs : dict of str -> ControllerRun
        In the order given; ``passive`` is always present (the reference).
    model : VehicleModel or Plant
        The vehicle compared: a plant, or the paper's model (an adapter on its own simulator).
    road : Road
    scenario : str or None
    duration, settle, dt : float
        Simulated time, start of the steady-state window, step (s).
    notes : dict of str -> tuple of str
        Per controller, what makes its numbers doubtful (a step that under-resolves its
        loop, a window inside its start-up transient) and what a reader must know about its
        design (backstepping: what it feeds back); only controllers with notes.
    window_notes : tuple of str
        What makes every controller's numbers doubtful (the window or the road).
    unsettled : tuple of str
        Controllers whose start-up transient is not over at `settle` (their
        ``steady_state`` window still holds it).
    quantities, forces : tuple of str
        The compared outputs and the actuator-force outputs (see :class:`ControllerRun`).
    units : mapping of str -> str
        The unit of every compared output.
    comfort_signal : str or None
        The output ISO 2631-1 comfort is taken at (None: the vehicle has none).
    paper_table : mapping or None
        A published table shown beside the comparison (``paper_table`` in :meth:`to_dict`);
        None unless a caller attaches one (the paper's layer: its Tables 3 and 4).
    """

    runs: dict
    model: object
    road: object
    scenario: str | None
    duration: float
    settle: float
    dt: float
    notes: Mapping = field(default_factory=dict)
    window_notes: tuple = ()
    unsettled: tuple = ()
    quantities: tuple = RIDE_QUANTITIES
    forces: tuple = ("actuator_force",)
    units: Mapping = field(default_factory=lambda: dict(UNITS))
    comfort_signal: str | None = None
    paper_table: Mapping | None = None

    @property
    def stable(self) -> bool:
        """True if every controller's closed loop is stable."""
        return all(r.stable for r in self.runs.values())

    def comfort(self, window: str = "steady_state") -> dict:
        """ISO 2631-1 (a_w with W_k, VDV, crest factor, Annex C bands) at the vehicle's seat or
        driver point (:attr:`comfort_signal`, :func:`tdsuspension.metrics.comfort_output`) per
        controller over a window; None for an unstable one. Empty if the vehicle has no
        vertical acceleration output."""
        from .metrics import iso2631

        check_choice("window", window, WINDOWS)
        if self.comfort_signal is None:
            return {}
        settle = self.settle if window == "steady_state" else 0.0
        return {name: (iso2631(run.result, signal=self.comfort_signal, settle=settle) if run.stable else None)
                for name, run in self.runs.items()}

    def comfort_dict(self) -> dict[str, object] | None:
        """:meth:`comfort` of both windows as JSON (``{"signal", "seat", window: {name: ...}}``);
        None without a comfort point. Kept out of :meth:`to_dict`, whose keys the paper's
        report records."""
        if self.comfort_signal is None:
            return None
        from .metrics import seat_output

        out: dict[str, object] = {"signal": self.comfort_signal,
                                  "seat": seat_output(as_plant(self.model, argument="model")) is not None}
        for window in WINDOWS:
            out[window] = {name: None if c is None else c.to_dict(0) for name, c in self.comfort(window).items()}
        return out

    def comfort_table(self) -> str:
        """a_w (W_k), VDV and the Annex C bands per controller, steady-state window."""
        comfort = self.comfort("steady_state")
        if not comfort:
            return ""
        lines = [f"ISO 2631-1 at {self.comfort_signal}, [{self.settle:g}, {self.duration:g}] s"]
        for name, c in comfort.items():
            if c is None:
                lines.append(f"  {name}: unstable")
                continue
            d = c.to_dict(0)
            lines.append(f"  {name}: a_w = {d['a_w']:.4g} m/s^2 (Wk), VDV = {d['vdv']:.4g} m/s^1.75, "
                         f"crest factor {d['crest_factor']:.3g}; {', '.join(d['comfort'])}")
        return "\n".join(lines)

    def improvement(self, reference: str = "passive", *, window: str = "steady_state") -> dict | None:
        """RMS improvement of every other controller against `reference`, percent.

        Returns None if `reference` is not part of the comparison; entries are None
        for unstable controllers.
        """
        check_choice("window", window, WINDOWS)
        if reference not in self.runs:
            return None
        ref = self.runs[reference]
        ref_rms = ref.rms(window) if ref.stable else None
        out = {}
        for name, run in self.runs.items():
            if name == reference:
                continue
            if ref_rms is None or not run.stable:
                out[name] = None
                continue
            rms = run.rms(window)
            out[name] = {q: improvement_percent(rms[q], ref_rms[q]) for q in self.quantities}
        return out

    def to_dict(self) -> dict[str, object]:
        out: dict[str, object] = {
            "scenario": self.scenario,
            "road": self.road.to_dict(),
            "duration": self.duration, "dt": self.dt,
            "window": {"steady_state": [self.settle, self.duration], "with_transient": [0.0, self.duration]},
            "stable": self.stable,
            "notes": {name: list(notes) for name, notes in self.notes.items()},
            "window_notes": list(self.window_notes),
            "controllers": {name: run.to_dict(self.model) for name, run in self.runs.items()},
            "improvement_vs_passive_percent": self.improvement("passive"),
            "improvement_vs_backstepping_percent": self.improvement("backstepping"),
            "with_transient": {
                "improvement_vs_passive_percent": self.improvement("passive", window="with_transient"),
                "improvement_vs_backstepping_percent": self.improvement("backstepping",
                                                                        window="with_transient"),
            },
        }
        if self.paper_table is not None:
            out["paper_table"] = self.paper_table
        if isinstance(self.model, Plant):
            out["model"] = self.model.name
        return out

    def table(self, window: str = "steady_state") -> str:
        """The paper's Table 3/4 layout: RMS per controller, then the improvements (%)."""
        check_choice("window", window, WINDOWS)
        names = list(self.runs)
        if window == "with_transient":
            span = f"[0, {self.duration:g}] s, start-up transient included"
        else:
            span = f"[{self.settle:g}, {self.duration:g}] s, start-up transient excluded"
            if self.unsettled:
                span += f" (but not yet over for {', '.join(self.unsettled)}: see the notes)"
        width = max(12, *(len(n) + 2 for n in names))
        label = max(32, *(len(q) + len(self.units[q]) + 5 for q in self.quantities + self.forces))
        head = f"{'RMS':<{label}}" + "".join(f"{n:>{width}}" for n in names)
        lines = [f"RMS over {span}", head]
        for q in self.quantities + self.forces:
            cells = []
            for n in names:
                run = self.runs[n]
                if not run.stable:
                    cells.append(f"{'unstable':>{width}}")
                else:
                    v = float(run.metrics[window].rms[q][0])
                    cells.append(f"{v:>{width}.5g}")
            lines.append(f"{q + ' (' + self.units[q] + ')':<{label}}" + "".join(cells))
        for ref in ("passive", "backstepping"):
            imp = self.improvement(ref, window=window)
            if imp is None or not imp:
                continue
            lines.append(f"improvement vs {ref} (%)")
            cols = [n for n in names if n != ref]
            lines.append(f"{'':<{label}}" + "".join(f"{n:>{width}}" for n in cols))
            for q in self.quantities:
                cells = []
                for n in cols:
                    v = None if imp[n] is None else imp[n][q]
                    cells.append(f"{'-':>{width}}" if v is None else f"{v:>{width}.2f}")
                lines.append(f"{q:<{label}}" + "".join(cells))
        return "\n".join(lines)

    def plot(self, path=None, **kwargs):
        """Time histories of every stable controller (the paper's Figure 6); see
        :func:`tdsuspension.plotting.plot_comparison`."""
        from .plotting import plot_comparison

        if isinstance(self.model, Plant):
            raise ParameterError(f"a plot of the comparison on model {self.model.name!r} is not allowed: the "
                                 "figure shows the paper's model's time histories")
        return plot_comparison(self, path=path, **kwargs)


def _prepare_run(road, controllers, *, duration, settle, dt, option_names):
    """The checks every comparison makes first: the window's notes (refusing a window whose
    numbers would mean nothing), the step against the road, and the controllers by unique
    name with the passive reference first."""
    from .road import Road
    from .scenarios import check_window
    from .simulation import check_step

    if not isinstance(road, Road):
        raise ParameterError(f"road = {road!r:.60} is not allowed: must be a Road (tdsuspension.road)",
                             parameter="road", value=road)
    if controllers is None or isinstance(controllers, (str, bytes)) or not hasattr(controllers, "__iter__"):
        raise ParameterError(f"controllers = {controllers!r:.60} is not allowed: must be a sequence of Controller "
                             "or a mapping of name -> Controller", parameter="controllers", value=controllers)
    option_names = dict(option_names or {})
    window_notes = tuple(check_window(road, duration=duration, settle=settle, names=option_names))
    check_step(road, dt, duration=duration, name=option_names.get("dt", "dt"))
    named = _unique_names(controllers)
    if "passive" not in named:
        named = {"passive": Passive(), **named}
    return option_names, window_notes, named


def _unique_names(controllers) -> dict[str, Controller]:
    if isinstance(controllers, Mapping):
        items = list(controllers.items())
    else:
        items = []
        seen: dict[str, int] = {}
        for c in controllers:
            if not isinstance(c, Controller):
                raise ParameterError(f"controller {c!r} is not allowed: must be a Controller "
                                     "(use compare_scenario for names)")
            n = seen.get(c.name, 0) + 1
            seen[c.name] = n
            items.append((c.name if n == 1 else f"{c.name}-{n}", c))
    out = {}
    for name, c in items:
        if not isinstance(c, Controller):
            raise ParameterError(f"controller {name!r} = {c!r} is not allowed: must be a Controller")
        out[str(name)] = c
    return out


def compare(plant, *, controllers, road, duration: float, settle: float, dt: float = 1e-3,
            scenario: str | None = None, option_names: Mapping[str, str] | None = None) -> Comparison:
    """Simulate several controllers on one vehicle and road and tabulate them (the paper's
    Tables 3 and 4 on its model; any plant).

    Each loop is checked first (eigenvalues; the exact analysis of the delayed loop) and
    simulated from rest only if stable; the RMS and peak of the compared outputs and the
    actuator forces are taken over the two windows of :data:`WINDOWS`.

    Parameters
    ----------
    plant : Plant or adapter
        The vehicle. A :class:`~tdsuspension.plant.Plant` runs on the plant simulator
        (:func:`tdsuspension.simulation.simulate`) over its objective's outputs and its
        actuator forces; an adapter carrying a plant (the paper's ``VehicleModel``) runs on
        its own simulator over the ride quantities of Eq. (15).
    controllers : sequence of Controller or mapping of str -> Controller
        The passive suspension is added as the reference if missing. On a plant a force
        limit bounds each active channel's whole force and a semi-active controller's
        channels are dissipative-only devices (:meth:`Controller.plant_force_law`).
    road : Road
        One profile for every track; each contact sees it with its wheelbase delay.
    duration : float
        Simulated time from rest, s.
    settle : float
        Start of the steady-state window, s (``0 <= settle < duration``).
    dt : float
        Step, s.
    scenario : str, optional
        Name recorded in the result (the paper's layer attaches its printed table to a
        comparison of its model on one of its roads).
    option_names : mapping of str to str, optional
        How ``duration``, ``settle``, ``dt`` and ``tau`` are called in messages and notes
        (the command line passes its options, e.g. ``{"settle": "--settle"}``).

    Returns
    -------
    Comparison
        Unstable controllers are listed with their stability check and no metrics.

    Raises
    ------
    ParameterError
        For a run whose numbers would mean nothing
        (:func:`tdsuspension.scenarios.check_window`), a step that does not resolve the
        road (:func:`tdsuspension.simulation.check_step`), a delay not shorter than
        `duration`, or a controller not defined on the vehicle.
    """
    vehicle = as_plant(plant)
    kwargs = dict(road=road, duration=duration, settle=settle, dt=dt, scenario=scenario,
                  option_names=option_names)
    if vehicle is plant:
        return _compare_plant(vehicle, controllers, **kwargs)
    return _compare_adapter(plant, controllers, **kwargs)


def compare_plant_controllers(plant, controllers, *, road, duration: float, settle: float, dt: float = 1e-3,
                              scenario: str | None = None,
                              option_names: Mapping[str, str] | None = None) -> Comparison:
    """Deprecated: :func:`compare` (``controllers`` by keyword)."""
    from ._deprecation import moved

    moved("tdsuspension.comparison.compare_plant_controllers",
          "tdsuspension.comparison.compare(plant, controllers=...)")
    return compare(plant, controllers=controllers, road=road, duration=duration, settle=settle, dt=dt,
                   scenario=scenario, option_names=option_names)


def _compare_adapter(model, controllers, *, road, duration, settle, dt, scenario, option_names) -> Comparison:
    """:func:`compare` on an adapter with its own simulator (the paper's model)."""
    from .scenarios import transient_note
    from .tuning import steady_state_rms

    option_names, window_notes, named = _prepare_run(road, controllers, duration=duration, settle=settle, dt=dt,
                                                     option_names=option_names)
    quantities = RIDE_QUANTITIES + ("actuator_force",)
    runs, notes, unsettled = {}, {}, []
    for name, ctrl in named.items():
        stability = ctrl.stability(model)
        result, metrics, exact = None, {}, None
        if stability.stable:
            transient = transient_note(road, duration=duration, settle=settle,
                                       decay_rate=-stability.spectral_abscissa,
                                       delay=float(getattr(ctrl, "tau", 0.0) or 0.0), names=option_names)
            unsettled += [name] if transient else []
            found = [stability.resolution_note(dt), transient, *_design_notes(ctrl, model, road)]
            if any(found):
                notes[name] = tuple(n for n in found if n)
            result = ctrl.simulate(model, road, duration=duration, dt=dt, check_stability=False,
                                   outputs=quantities)
            metrics = {"steady_state": ride_metrics(result, settle=settle, quantities=quantities),
                       "with_transient": ride_metrics(result, settle=0.0, quantities=quantities)}
            if not bool(result.stable[0]):
                metrics = {}
            if ctrl.is_linear and getattr(road, "has_spectrum", False):
                exact = steady_state_rms(ctrl, model, road)
        runs[name] = ControllerRun(name=name, controller=ctrl, stability=stability, result=result,
                                   metrics=metrics, exact_steady_state_rms=exact)
    return Comparison(runs=runs, model=model, road=road, scenario=scenario, duration=float(duration),
                      settle=float(settle), dt=float(dt), notes=notes, window_notes=window_notes,
                      unsettled=tuple(unsettled), comfort_signal=_comfort_signal(as_plant(model, argument="model"),
                                                                                 quantities))


def _design_notes(ctrl, model, road) -> tuple[str, ...]:
    """A controller's own notes on its design (backstepping's: what it feeds back)."""
    notes = getattr(ctrl, "design_notes", None)
    return tuple(notes(model, road=road)) if notes is not None else ()


__getattr__ = module_getattr(__name__, {"PAPER_TABLES": "tdsuspension.paper.tables:PAPER_TABLES",
                                        "compare_scenario": "tdsuspension.paper.comparison:compare_scenario",
                                        "compare_controllers": "tdsuspension.paper.comparison:compare_controllers"})


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))


def output_units(plant) -> dict[str, str]:
    """The unit of each named output of `plant` (rad/s^2 for a body's pitch or roll
    acceleration)."""
    rotations = {f"{b.name}_{axis}" for b in plant.bodies for axis in ("pitch", "roll")}
    return {o.name: ("rad/s^2" if o.quantity == "acceleration" and o.of in rotations else QUANTITY_UNITS[o.quantity])
            for o in plant.outputs}


def _plant_metrics(result, quantities, *, settle: float):
    """:class:`~tdsuspension.metrics.RideMetrics` of a one-particle plant run over
    ``settle <= t <= duration`` (the window of :func:`~tdsuspension.metrics.ride_metrics`)."""
    from .metrics import RideMetrics

    mask = result.time >= settle - 1e-9 * result.dt
    bounded = result.bounded
    rms, peak = {}, {}
    for name in quantities:
        x = result.outputs[name][:, mask]
        rms[name] = np.where(bounded, np.sqrt(np.mean(x * x, axis=-1)), np.inf)
        peak[name] = np.where(bounded, np.max(np.abs(x), axis=-1), np.inf)
    return RideMetrics(rms=rms, peak=peak, stable=bounded.copy(), settle=float(settle),
                       until=float(result.time[-1]), samples=int(mask.sum()))


def _compare_plant(plant, controllers, *, road, duration, settle, dt, scenario, option_names) -> Comparison:
    """:func:`compare` on a plant, with the plant simulator: each controller acts through
    :meth:`~tdsuspension.controllers.Controller.closed_loop_plant` (skyhook and LQR on the
    actuators the plant's delayed channels drive, the delayed feedback on its channels)."""
    from .controllers.laws import _check_plant
    from .scenarios import transient_note
    from .simulation import simulate

    _check_plant(plant)
    option_names, window_notes, named = _prepare_run(road, controllers, duration=duration, settle=settle, dt=dt,
                                                     option_names=option_names)
    quantities = tuple(plant.objective.to_dict())
    forces = tuple(o.name for o in plant.outputs if o.quantity == "actuator_force")
    units = output_units(plant)
    speed = getattr(road, "speed", None)
    laws = {name: ctrl.plant_force_law(plant) for name, ctrl in named.items()}
    comfort = _comfort_signal(plant, [o.name for o in plant.outputs])
    simulated = tuple(dict.fromkeys(quantities + forces + ((comfort,) if comfort else ())))
    runs, notes, unsettled = {}, {}, []
    for name, ctrl in named.items():
        stability = ctrl.plant_stability(plant)
        result, metrics, exact = None, {}, None
        loop = ctrl.closed_loop_plant(plant)
        channels = tuple({"name": c.name, "sensor": str(c.sensor), "actuator": c.actuator, "g": c.gain,
                          "tau": c.delay, "gain_unit": c.gain_unit} for c in loop.channels if c.gain != 0)
        if stability.stable:
            delay = max((c.delay for c in loop.channels if c.gain != 0), default=0.0)
            transient = transient_note(road, duration=duration, settle=settle,
                                       decay_rate=-stability.spectral_abscissa, delay=delay, names=option_names)
            unsettled += [name] if transient else []
            found = [stability.resolution_note(dt), transient, *_design_notes(ctrl, plant, road)]
            if any(found):
                notes[name] = tuple(n for n in found if n)
            result = simulate(loop, road, duration=duration, dt=dt, outputs=simulated,
                             force_law=laws[name], keep_states=False, check_stability=False,
                             history=start_history(road))
            metrics = {"steady_state": _plant_metrics(result, quantities + forces, settle=settle),
                       "with_transient": _plant_metrics(result, quantities + forces, settle=0.0)}
            if not bool(result.bounded[0]):
                metrics = {}
            if ctrl.is_linear and getattr(road, "has_spectrum", False):
                from .frequency import line_statistics

                lines = road.sinusoids()
                h = ctrl.plant_transfer_function(plant, lines.omega, outputs=quantities, speed=speed)
                exact = {q: float(v) for q, v in
                         line_statistics(h, lines.amplitude, lines.phase, lines.omega)[0].items()}
        runs[name] = ControllerRun(name=name, controller=ctrl, stability=stability, result=result,
                                   metrics=metrics, exact_steady_state_rms=exact, quantities=quantities,
                                   forces=forces, channels=channels)
    return Comparison(runs=runs, model=plant, road=road, scenario=scenario, duration=float(duration),
                      settle=float(settle), dt=float(dt), notes=notes, window_notes=window_notes,
                      unsettled=tuple(unsettled), quantities=quantities, forces=forces, units=units,
                      comfort_signal=comfort)


def _comfort_signal(plant, available) -> str | None:
    """The output where ISO 2631-1 comfort is judged on `plant`, if it is one of `available`."""
    from .metrics import comfort_output

    try:
        signal = comfort_output(plant)
    except ParameterError:
        return None
    return signal if signal in available else None


def start_history(road):
    """How a plant run on `road` starts: at rest, or for a measured profile in static
    equilibrium on its first sample (it holds its first value before its start, so every
    contact, each at its own wheelbase delay, starts on that height); None is at rest."""
    from .road import ProfileRoad
    from .simulation import PlantHistory

    if not isinstance(road, ProfileRoad):
        return None
    height = float(road.displacement(0.0))
    return None if height == 0.0 else PlantHistory.equilibrium(road_height=height)
