"""Control laws behind one interface: passive, delayed feedback, skyhook, LQR and a general
state feedback (see :mod:`tdsuspension.controllers`)."""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .._validation import check_array, check_choice, check_real
from ..errors import ParameterError, StabilityError
from ..metrics import OBJECTIVE_WEIGHTS
from ..model import (ACTUATORS, OUTPUTS, SENSORS, STATE_NAMES, DelayedFeedback, VehicleModel, check_delay,
                     check_gain)
from ..parameters import VehicleParameters
from .design import LQR_OUTPUTS, LQRDesign, _lqr_design
from .tuned import TUNED_PARAMETERS, _tuned

__all__ = [
    "Controller",
    "Passive",
    "DelayedFeedbackController",
    "ChannelFeedback",
    "Skyhook",
    "LQR",
    "StateFeedback",
    "PlantStateFeedback",
    "ClosedLoopStability",
    "plant_loop_stability",
    "closed_loop_transfer_function",
    "RELATIVE_DISPLACEMENTS",
]

#: Indices of the displacements in the state (x_p, x_s, x_u); ``X - x_r * 1_disp`` is the
#: state relative to the road.
RELATIVE_DISPLACEMENTS = np.array([0.0, 0.0, 0.0, 1.0, 1.0, 1.0])


def _vehicle(model) -> VehicleModel:
    if model is None:
        return VehicleModel()
    if isinstance(model, VehicleParameters):
        return VehicleModel(parameters=model)
    if isinstance(model, VehicleModel):
        return model
    raise ParameterError(f"model = {model!r} is not allowed: must be a VehicleModel or VehicleParameters")


def _check_plant(plant) -> None:
    from ..plant import Plant

    if not isinstance(plant, Plant):
        raise ParameterError(f"plant = {plant!r} is not allowed: must be a Plant (tdsuspension.models.load_model)")


def _zero_gains(plant) -> tuple[np.ndarray, np.ndarray]:
    return (np.zeros((len(plant.actuators), 2 * plant.n_dof)),
            np.zeros((len(plant.actuators), len(plant.contacts))))


def _rigid_heave(plant) -> np.ndarray:
    """The coordinates in which every node of the plant is 1 m higher (heave 1, no rotation),
    in the order of the plant's degrees of freedom."""
    h = [1.0] * len(plant.masses)
    for body in plant.bodies:
        h += [1.0] + [0.0] * sum(v is not None for v in (body.pitch_inertia, body.roll_inertia))
    return np.array(h)


def _channel_actuators(plant) -> list[int]:
    """The actuators the plant's delayed channels drive (its active suspension)."""
    names = dict.fromkeys(c.actuator for c in plant.channels)
    return [plant.actuator_names.index(a) for a in names]


def _check_limit(value) -> float:
    if isinstance(value, (int, float)) and not isinstance(value, bool) and value == math.inf:
        return math.inf
    return float(check_real("force_limit", value, positive=True))


# ---------------------------------------------------------------------------------------
# closed-loop frequency response and stability
# ---------------------------------------------------------------------------------------
def closed_loop_transfer_function(model: VehicleModel, omega, *, state_gain=None,
                                  road_gain: float = 0.0, g: float = 0.0, tau: float = 0.0,
                                  sensor: str = "wheel_displacement",
                                  outputs: Sequence[str] = OUTPUTS) -> dict[str, np.ndarray]:
    """Transfer functions from road displacement to the outputs of a linear closed loop.

    ``f = k . X + k_r x_r + g e^{-s tau} c . X`` on the paper's actuator: the paper
    preset's plant through :func:`tdsuspension.frequency.transfer_function` (the one
    closed-loop transfer function; accelerations as ``s^2`` times the displacements, no
    cancellation at low frequency).

    Parameters
    ----------
    model : VehicleModel
        Vehicle (its own feedback is ignored; the loop is given here).
    omega : float or array_like, shape (n,)
        Angular frequencies, rad/s (>= 0).
    state_gain : array_like, shape (6,), optional
        ``k`` (default zero).
    road_gain : float
        ``k_r``, N/m.
    g, tau : float
        Delayed channel (gain in N/m or N s/m, delay in s).
    sensor : str
        Measured signal of the delayed channel (:data:`~tdsuspension.model.SENSORS`).
    outputs : sequence of str
        Names from :data:`~tdsuspension.model.OUTPUTS`.

    Returns
    -------
    dict of str -> complex ndarray, shape (n,)
        Output per unit road displacement.
    """
    from ..frequency import transfer_function

    model = _vehicle(model)
    omega = np.atleast_1d(check_array("omega", omega)).astype(float)
    if omega.size == 0:
        raise ParameterError("omega = [] is not allowed: give at least one frequency, rad/s", parameter="omega",
                             value=omega)
    if np.any(omega < 0):
        raise ParameterError(f"omega = {float(omega[omega < 0][0])!r} is not allowed: must be >= 0 rad/s")
    for name in outputs:
        check_choice("output", name, OUTPUTS)
    plant = VehicleModel(parameters=model.parameters, feedback=DelayedFeedback(sensor=sensor)).plant
    actuator = plant.actuator_names.index(plant.channels[0].actuator)
    k_x = np.zeros((len(plant.actuators), 2 * plant.n_dof))
    k_r = np.zeros((len(plant.actuators), len(plant.contacts)))
    if state_gain is not None:
        k_x[actuator] = np.asarray(state_gain, dtype=float)
    k_r[actuator] = road_gain
    return transfer_function(plant, omega, outputs=list(outputs), gains=[float(g)], delays=[float(tau)],
                             state_gain=k_x, road_gain=k_r)


@dataclass(frozen=True, eq=False)
class ClosedLoopStability:
    """The stability check of a controller's closed loop (done before any simulation).

    Attributes
    ----------
    controller : str
        The controller's name.
    stable : bool
        True if the loop is asymptotically stable (every root in the open left half-plane;
        for the semi-active device: by passivity).
    method : str
        How it was decided (eigenvalues, the delay stability-switch analysis, passivity).
    spectral_abscissa : float
        Largest real part of the (linear part's) characteristic roots, 1/s.
    rightmost_roots : ndarray of complex
        The rightmost roots (Im >= 0), 1/s.
    classification : str or None
        Theorem 1 class of a loop with one delay (or one common delay); None otherwise.
    note : str
        What the check does not cover (e.g. saturation).
    delayed : bool
        The loop has a delay (its roots come from the spectral method).
    """

    controller: str
    stable: bool
    method: str
    spectral_abscissa: float
    rightmost_roots: np.ndarray
    classification: str | None = None
    note: str = ""
    delayed: bool = False

    def root_text(self, digits: int = 6) -> str:
        """``"rightmost root a+bi 1/s"``, or for an unstable loop whose computed roots are
        all stable (the spectral method missed the unstable ones), which root that is."""
        if not self.rightmost_roots.size:
            return "no root computed"
        root = complex(self.rightmost_roots[0])
        text = f"{root.real:.{digits}g}{root.imag:+.{digits}g}i 1/s"
        if not self.stable and root.real < 0:
            return ("its unstable roots were not located by the spectral method, whose "
                    f"rightmost root is {text}")
        return f"rightmost root {text}"

    def raise_if_unstable(self, description: str = "") -> None:
        """Raise :class:`StabilityError` if the loop is not asymptotically stable."""
        if not self.stable:
            raise StabilityError(
                f"controller {self.controller!r}{' (' + description + ')' if description else ''} "
                f"is not allowed here: its closed loop is not asymptotically stable "
                f"({self.root_text()}, by {self.method}); "
                "change its gains"
            )

    def resolution_note(self, dt: float, hold: str | None = None) -> str:
        """A warning if the step `dt` does not resolve the delayed loop's slow roots, else "".

        The hold integrates the delay-free dynamics exactly, but the delayed feedback is
        interpolated between steps, so a delayed loop's own oscillations need the step the
        road's do (``|s| dt <= 1``, :data:`tdsuspension.simulation.RESOLUTION`). Checked
        for the rightmost roots that persist in a ride simulation (``Re s > -10`` 1/s); a
        loop close to its stability boundary has such a root at a high frequency. With
        ``hold="linear"`` the note also suggests the cubic hold.
        """
        from ..simulation import RESOLUTION

        if not self.delayed or not self.stable:
            return ""
        roots = np.asarray(self.rightmost_roots, dtype=complex)
        slow = roots[(roots.real > -10.0) & (np.abs(roots) * dt > RESOLUTION)]
        if slow.size == 0:
            return ""
        worst = slow[np.argmax(np.abs(slow))]
        return (f"dt = {dt:g} s under-resolves the delayed loop: its root {worst.real:.4g}"
                f"{worst.imag:+.4g}i 1/s has |s| dt = {abs(worst) * dt:.3g} > {RESOLUTION:g} (the "
                f"delayed feedback is interpolated between steps); use dt <= "
                f"{RESOLUTION / abs(worst):.3g} s" + (" or the cubic hold" if hold == "linear" else ""))

    def to_dict(self) -> dict[str, object]:
        return {"controller": self.controller, "stable": self.stable, "method": self.method,
                "spectral_abscissa": self.spectral_abscissa,
                "rightmost_roots": [complex(r) for r in self.rightmost_roots],
                "classification": self.classification, "note": self.note}


def _upper_half(roots: np.ndarray) -> np.ndarray:
    roots = np.asarray(roots, dtype=complex)
    roots = roots[roots.imag >= -1e-12 * np.maximum(1.0, np.abs(roots))]
    return roots[np.argsort(-roots.real, kind="stable")]


def _eigen_stability(name: str, a: np.ndarray, method: str, note: str = "") -> ClosedLoopStability:
    # the same test (and tolerance) as the simulator's check before a run
    from ..stability import eigenvalue_stability

    test = eigenvalue_stability(a)
    return ClosedLoopStability(controller=name, stable=test.stable, method=method,
                               spectral_abscissa=test.abscissa, rightmost_roots=_upper_half(test.eigenvalues),
                               note=note)


def plant_loop_stability(plant, *, state_gain=None, controller: str = "loop") -> ClosedLoopStability:
    """The verdict on a plant's linear loop at its channels' gains and delays, with its roots.

    The verdict is the stability screen's (:func:`tdsuspension.stability.screen_loops`,
    `state_gain` folded into the loop): eigenvalues of ``A + B_x K_x + sum_j g_j B_x e_j
    c_j^T`` without delay, else the exact one-delay or common-delay analysis, or the
    spectral method checked by the argument principle. The rightmost roots are the
    eigenvalues, or for a delayed loop the spectral roots of
    :func:`tdsuspension.stability.analyze_plant_stability` (with the Theorem 1 class where
    one delay decides).

    Parameters
    ----------
    plant : Plant
        With its channels' gains (N/m, N s/m for a velocity sensor) and delays (s).
    state_gain : array_like, shape (n_actuators, 2 n_dof), optional
        ``K_x`` of an instantaneous feedback ``f = K_x X`` (N s/m, N/m; default none).
    controller : str
        The name the result carries.

    Returns
    -------
    ClosedLoopStability
    """
    from ..stability.plant_stability import analyze_plant_stability
    from ..stability.screen import SCREEN_METHODS, screen_loops
    from ..stability.state_feedback import fold_state_feedback

    _check_plant(plant)
    k_x = None if state_gain is None or not np.any(state_gain) else np.asarray(state_gain, dtype=float)
    verdict = screen_loops(plant, [[c.gain for c in plant.channels]], [[c.delay for c in plant.channels]],
                           state_gain=k_x).verdict(0)
    folded = plant if k_x is None else fold_state_feedback(plant, k_x)
    if verdict.method in ("delay-free", "invalid"):
        a = np.array(folded.matrices.A) + sum(np.array(a_j) for a_j in folded.delayed_matrices())
        method = ("eigenvalues of A + B_x K_x" if verdict.method == "delay-free"
                  else f"{verdict.method}: {SCREEN_METHODS[verdict.method]}")
        shown = _eigen_stability(controller, a, method, verdict.note)
        return dataclasses.replace(shown, stable=verdict.stable)
    analysis = analyze_plant_stability(folded)
    notes = [verdict.note, analysis.note]
    if bool(analysis.stable) != verdict.stable:
        notes.append(f"the {analysis.method} analysis alone says {'stable' if analysis.stable else 'not stable'}; "
                     "the screen's verdict is kept")
    return ClosedLoopStability(
        controller=controller, stable=verdict.stable,
        method=f"{verdict.method}: {SCREEN_METHODS[verdict.method]} (tdsuspension.stability) with spectral roots",
        spectral_abscissa=float(analysis.spectrum.abscissa), rightmost_roots=_upper_half(analysis.spectrum.roots),
        classification=getattr(analysis.exact, "classification", None), delayed=True,
        note="; ".join(dict.fromkeys(n for n in notes if n)))


# ---------------------------------------------------------------------------------------
# the interface
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True, kw_only=True)
class Controller:
    """Base class: a control law ``f = limit(g y_m(t - tau) + k @ X + k_r x_r)``.

    Subclasses provide :meth:`state_gain` (and :attr:`feedback`, :meth:`road_gain`,
    :attr:`force_limit`, :attr:`semi_active` where they differ from the defaults).
    """

    _name: ClassVar[str] = "controller"

    # ----------------------------------------------------------------- the law
    @property
    def name(self) -> str:
        """Registry name (see :data:`CONTROLLERS`)."""
        return self._name

    @property
    def feedback(self) -> DelayedFeedback:
        """The delayed channel (default none)."""
        return DelayedFeedback()

    @property
    def force_limit(self) -> float:
        """Saturation ``|f| <= force_limit``, N (inf: none)."""
        return math.inf

    @property
    def semi_active(self) -> bool:
        """True for a device that may only dissipate (the force is zeroed otherwise)."""
        return False

    def state_gain(self, model=None) -> np.ndarray:
        """``k`` of ``f = k @ X``, shape (6,), in the order of :data:`STATE_NAMES`."""
        return np.zeros(6)

    def road_gain(self, model=None) -> float:
        """Road feed-forward ``k_r`` of ``f = ... + k_r x_r``, N/m (default 0)."""
        return 0.0

    @property
    def is_linear(self) -> bool:
        """True without a limiter (no saturation, not semi-active)."""
        return self.force_limit == math.inf and not self.semi_active

    @property
    def is_delayed(self) -> bool:
        fb = self.feedback
        return fb.g != 0.0 and fb.tau > 0.0

    def closed_loop_model(self, model=None) -> VehicleModel:
        """The vehicle with this controller's delayed channel (``g``, ``tau``, sensor)."""
        return VehicleModel(parameters=_vehicle(model).parameters, feedback=self.feedback)

    def force_law(self, model=None):
        """The simulator's :class:`~tdsuspension.simulation.ForceLaw` for this controller."""
        from ..simulation import ForceLaw

        return ForceLaw(state_gain=self.state_gain(model), force_limit=self.force_limit,
                        dissipative_only=self.semi_active, road_gain=self.road_gain(model))

    def force(self, state, *, model=None, road_displacement=0.0, delayed_measurement=0.0) -> np.ndarray:
        """The actuator force the law gives at a state (what the simulator applies at a node).

        Parameters
        ----------
        state : array_like, shape (..., 6)
            ``X`` in the order of :data:`STATE_NAMES` (m/s, m).
        model : VehicleModel or VehicleParameters, optional
            The vehicle (default Table 1).
        road_displacement : float or array_like
            ``x_r`` at that time, m.
        delayed_measurement : float or array_like
            ``y_m(t - tau)`` of the delayed channel (m or m/s).

        Returns
        -------
        ndarray
            Force, N (shape of the leading axes of `state`).
        """
        x = np.asarray(check_array("state", state), dtype=float)
        if x.shape[-1:] != (6,):
            raise ParameterError(f"state has shape {x.shape}, which is not allowed: the last axis must have 6 entries")
        model = _vehicle(model)
        f = (x @ self.state_gain(model) + self.road_gain(model) * np.asarray(road_displacement, dtype=float)
             + self.feedback.g * np.asarray(delayed_measurement, dtype=float))
        if self.force_limit != math.inf:
            f = np.clip(f, -self.force_limit, self.force_limit)
        if self.semi_active:
            b = self.closed_loop_model(model).actuator_vector
            power = f * (x[..., :3] @ b)
            f = np.where(power > 0.0, 0.0, f)
        return np.asarray(f, dtype=float)

    # ----------------------------------------------------------------- analysis
    def stability(self, model=None) -> ClosedLoopStability:
        """Check the closed loop before it is simulated (see the module docstring).

        Undelayed loops: eigenvalues of ``A + B k^T + g B c^T``. Delayed loop: the exact
        stability-switch analysis (:func:`tdsuspension.stability.analyze_stability`) with
        its spectral rightmost roots. Semi-active: the device only dissipates, so the
        passive suspension's energy is a Lyapunov function (stable if the passive
        suspension is). With saturation the linear (unsaturated) loop is checked: a
        stable linear loop is locally stable, and because the passive suspension is
        exponentially stable a bounded force keeps every state bounded.

        The result is cached per controller and vehicle (a check-then-simulate sequence
        analyses the loop once).
        """
        return _cached_stability(self, _vehicle(model).parameters)

    def _stability(self, parameters: VehicleParameters) -> ClosedLoopStability:
        model = VehicleModel(parameters=parameters)
        clm = self.closed_loop_model(model)
        ss = clm.state_space
        k = self.state_gain(model)
        fb = self.feedback
        note = ""
        if self.force_limit != math.inf and not self.semi_active:
            note = ("saturation: the unsaturated linear loop is checked (local stability); "
                    "the bounded force keeps the states bounded since the passive suspension is stable")
        if self.semi_active:
            passive = _eigen_stability(self.name, ss.A, "passivity")
            return dataclasses.replace(
                passive, method="passivity (dissipative device; the passive eigenvalues are shown)",
                note="the clipped force never adds energy: V = kinetic + spring energy is non-increasing without road input")
        if self.is_delayed:
            if np.any(k != 0):
                raise ParameterError(
                    f"controller {self.name!r} is not allowed: a delayed channel together with an "
                    "instantaneous state feedback is not supported by the stability analysis")
            from ..stability import analyze_stability

            analysis = analyze_stability(clm)
            roots = _upper_half(analysis.spectrum.roots)
            stable = bool(analysis.is_stable(fb.tau))
            return ClosedLoopStability(
                controller=self.name, stable=stable,
                method="delay stability switches (exact; tdsuspension.stability) with spectral roots",
                spectral_abscissa=float(analysis.spectrum.abscissa), rightmost_roots=roots,
                classification=analysis.classification, delayed=True,
                note="; ".join(n for n in (note, analysis.spectral_note) if n))
        a = ss.A + np.outer(ss.B, k) + fb.g * np.outer(ss.B, ss.sensor)
        if not np.any(k):
            # f = g y_m(t) (passive: g = 0): the exact root count decides, the eigenvalues
            # are shown (the same test as the simulator's, robust for stiff vehicles)
            from ..stability import loop_stability

            exact = loop_stability(parameters, fb.g, 0.0, sensor=fb.sensor, actuator=fb.actuator)
            shown = _eigen_stability(self.name, a, "", note)
            return dataclasses.replace(shown, stable=bool(exact.stable[0]),
                                       method="exact root count (Routh-Hurwitz; tdsuspension.stability) "
                                              "with the eigenvalues of A + g B c^T")
        return _eigen_stability(self.name, a, "eigenvalues of A + B k^T", note)

    def transfer_function(self, model=None, omega=None, *, outputs: Sequence[str] = OUTPUTS):
        """Closed-loop transfer functions (road displacement to outputs) of a linear controller.

        See :func:`closed_loop_transfer_function`.

        Raises
        ------
        ParameterError
            If the controller is not linear (saturation or semi-active).
        """
        if not self.is_linear:
            raise ParameterError(
                f"controller {self.name!r} with force_limit = {self.force_limit!r}, semi_active = "
                f"{self.semi_active!r} is not allowed here: only a linear controller has a transfer function")
        if omega is None:
            raise ParameterError("omega = None is not allowed: give the angular frequencies, rad/s")
        fb = self.feedback
        model = _vehicle(model)
        return closed_loop_transfer_function(model, omega, state_gain=self.state_gain(model),
                                             road_gain=self.road_gain(model), g=fb.g, tau=fb.tau,
                                             sensor=fb.sensor, outputs=outputs)

    # ----------------------------------------------------------------- any vehicle
    def plant_gains(self, plant) -> tuple[np.ndarray, np.ndarray]:
        """The instantaneous law on a plant: ``f = K_x X + K_r r``.

        Returns
        -------
        K_x : ndarray, shape (n_actuators, 2 n_dof)
            N per m/s and N per m, state ``X = [q'; q]``.
        K_r : ndarray, shape (n_actuators, n_contacts)
            N/m on the road under each contact.

        Raises
        ------
        ParameterError
            If this law is not defined on `plant`.
        """
        _check_plant(plant)
        raise ParameterError(f"controller {self.name!r} is not allowed on model {plant.name!r}: it is "
                             "defined for the paper's seat-quarter-car model only")

    def closed_loop_plant(self, plant):
        """`plant` with this controller's delayed channel (its gains otherwise zero)."""
        _check_plant(plant)
        return dataclasses.replace(plant, channels=tuple(dataclasses.replace(c, gain=0.0, delay=0.0)
                                                         for c in plant.channels))

    def plant_transfer_function(self, plant, omega, *, outputs=None, speed: float | None = None,
                                track: str | None = None) -> dict[str, np.ndarray]:
        """Closed-loop transfer functions of a linear controller on any plant
        (:func:`tdsuspension.frequency.transfer_function`)."""
        from ..frequency import transfer_function

        if not self.is_linear:
            raise ParameterError(
                f"controller {self.name!r} with force_limit = {self.force_limit!r}, semi_active = "
                f"{self.semi_active!r} is not allowed here: only a linear controller has a transfer function")
        k_x, k_r = self.plant_gains(plant)
        return transfer_function(self.closed_loop_plant(plant), omega, outputs=outputs, speed=speed,
                                 track=track, state_gain=k_x, road_gain=k_r)

    def plant_stability(self, plant) -> ClosedLoopStability:
        """The closed loop on any plant (:func:`plant_loop_stability` on
        :meth:`closed_loop_plant` with ``K_x`` of :meth:`plant_gains`): the stability
        screen's verdict with the eigenvalues, or for a delayed loop the spectral rightmost
        roots; the semi-active device by passivity."""
        k_x, _ = self.plant_gains(plant)
        loop = self.closed_loop_plant(plant)
        if self.semi_active:
            passive = _eigen_stability(self.name, np.array(loop.matrices.A), "passivity")
            return dataclasses.replace(passive, method="passivity (dissipative device; the passive "
                                                       "eigenvalues are shown)")
        return plant_loop_stability(loop, state_gain=k_x, controller=self.name)

    def plant_force_law(self, plant):
        """This controller's force law on `plant` for
        :func:`~tdsuspension.simulation.simulate_plant` (run on :meth:`closed_loop_plant`).

        The instantaneous feedback ``K_x X + K_r r`` of :meth:`plant_gains` per actuator; a
        finite :attr:`force_limit` bounds every active channel's whole force (its delayed
        part and the feedback of its actuator); :attr:`semi_active` makes the channels of
        the fed-back actuators dissipative-only devices.

        Returns
        -------
        PlantForceLaw

        Raises
        ------
        ParameterError
            If a limited or semi-active feedback acts on an actuator that drives no
            delayed channel (the plant gives its limiter no channel to carry it).
        """
        from ..simulation import PlantForceLaw

        k_x, k_r = self.plant_gains(plant)
        loop = self.closed_loop_plant(plant)
        fed = [a for i, a in enumerate(loop.actuator_names) if np.any(k_x[i]) or np.any(k_r[i])]
        nonlinear = self.force_limit != math.inf or self.semi_active
        carried = {c.actuator for c in loop.channels}
        missing = [a for a in fed if a not in carried]
        if nonlinear and missing:
            raise ParameterError(
                f"controller {self.name!r} with force_limit = {self.force_limit!r}, semi_active = "
                f"{self.semi_active!r} is not allowed on model {plant.name!r}: actuator {missing[0]!r} drives "
                "no delayed channel to carry its limiter or device")
        bounded = [c.name for c in loop.channels if c.gain != 0.0 or c.actuator in fed]
        limits = {n: self.force_limit for n in bounded} if self.force_limit != math.inf else None
        devices = tuple(c.name for c in loop.channels if c.actuator in fed) if self.semi_active else ()
        return PlantForceLaw.from_gains(loop, state_gain=k_x, road_gain=k_r, force_limits=limits,
                                        dissipative_only=devices)

    # ----------------------------------------------------------------- simulation
    def simulator(self, model=None, road=None, *, duration: float, dt: float = 1e-3, history=None,
                  save_every: int = 1, outputs: Sequence[str] = OUTPUTS, check_stability: bool = True,
                  divergence_limit: float | None = None, hold: str = "linear", keep_states: bool = True):
        """A :class:`~tdsuspension.simulation.Simulator` for this controller (stability checked first).

        Its :meth:`~tdsuspension.simulation.Simulator.run` defaults to this controller's
        ``(g, tau)``; an optimiser may pass a swarm instead (the force law, including the
        saturation, stays this controller's). With `check_stability` the simulator also
        checks every particle of a swarm before running it (the same tests, see
        :func:`tdsuspension.stability.loop_stability`).

        Raises
        ------
        StabilityError
            If `check_stability` and the closed loop is not asymptotically stable.
        """
        from ..simulation import Simulator

        model = _vehicle(model)
        if road is None:
            raise ParameterError("road = None is not allowed: give a Road")
        if check_stability:
            self.stability(model).raise_if_unstable(self.describe())
        return Simulator(model=self.closed_loop_model(model), road=road, duration=duration, dt=dt,
                         history=history,
                         force_law=self.force_law(model), save_every=save_every,
                         divergence_limit=divergence_limit, outputs=tuple(outputs), hold=hold,
                         check_stability=check_stability, keep_states=keep_states)

    def simulate(self, model=None, road=None, *, duration: float, dt: float = 1e-3, history=None,
                 save_every: int = 1, outputs: Sequence[str] = OUTPUTS, check_stability: bool = True,
                 hold: str = "linear"):
        """Simulate this controller on a road (after the stability check).

        Returns
        -------
        SimulationResult
            One particle.

        Raises
        ------
        StabilityError
            For an unstable closed loop (nothing is simulated).
        """
        return self.simulator(model, road, duration=duration, dt=dt, history=history,
                              save_every=save_every, outputs=outputs, hold=hold,
                              check_stability=check_stability).run()

    # ----------------------------------------------------------------- description
    def parameters(self) -> dict[str, object]:
        """The controller's own parameters (JSON-ready)."""
        out = {}
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if isinstance(v, np.ndarray):
                v = v.tolist()
            elif isinstance(v, tuple):
                v = list(v)
            elif isinstance(v, float) and v == math.inf:
                v = None
            out[f.name] = v
        return out

    def plant_parameters(self, plant) -> dict[str, object]:
        """:meth:`parameters` as they act on `plant` (the design's own values where the
        controller derives them from the plant, as :class:`LQR` does)."""
        return self.parameters()

    def describe(self, plant=None) -> str:
        """A one-line description with the parameters (for tables and legends); with
        `plant`, those acting on it (:meth:`plant_parameters`)."""
        parts = []
        shown = self.parameters() if plant is None else self.plant_parameters(plant)
        for key, value in shown.items():
            if value is None or value is False:
                continue
            if isinstance(value, dict) and "kind" in value:       # a road: by its kind
                value = value["kind"]
            elif isinstance(value, dict):       # values by name
                value = "{" + ", ".join(f"{k}: {v:.4g}" for k, v in value.items()) + "}"
            elif isinstance(value, list):
                value = "[" + ", ".join(f"{v:.4g}" for v in value) + "]"
            elif isinstance(value, float):
                value = f"{value:.6g}"
            parts.append(f"{key} = {value}")
        return ", ".join(parts)

    def plant_to_dict(self, plant) -> dict[str, object]:
        """:meth:`to_dict` on any plant: the gains ``K_x`` and ``K_r`` of :meth:`plant_gains`
        (per actuator) and the delayed channels of :meth:`closed_loop_plant`."""
        k_x, k_r = self.plant_gains(plant)
        loop = self.closed_loop_plant(plant)
        return {"name": self.name, "parameters": self.plant_parameters(plant),
                "state_gain": k_x.tolist(), "road_gain": k_r.tolist(), "actuators": list(plant.actuator_names),
                "states": list(plant.state_names),
                "delayed_feedback": [{"name": c.name, "g": c.gain, "tau": c.delay, "sensor": str(c.sensor),
                                      "actuator": c.actuator} for c in loop.channels if c.gain != 0.0],
                "force_limit": None if self.force_limit == math.inf else self.force_limit,
                "semi_active": self.semi_active, "linear": self.is_linear}

    def to_dict(self, model=None) -> dict[str, object]:
        """The controller as JSON, with its gains on `model` (default Table 1)."""
        model = _vehicle(model)
        return {"name": self.name, "parameters": self.parameters(),
                "state_gain": self.state_gain(model).tolist(), "road_gain": self.road_gain(model),
                "delayed_feedback": self.feedback.to_dict(),
                "force_limit": None if self.force_limit == math.inf else self.force_limit,
                "semi_active": self.semi_active, "linear": self.is_linear}


@functools.lru_cache(maxsize=256)
def _cached_stability(controller: Controller, parameters: VehicleParameters) -> ClosedLoopStability:
    result = controller._stability(parameters)
    result.rightmost_roots.setflags(write=False)       # shared by the cache
    return result


@dataclass(frozen=True, kw_only=True)
class _Active(Controller):
    """An active controller: has a saturation ``force_limit`` (N; default inf, none)."""

    force_limit: float = math.inf

    def __post_init__(self) -> None:
        object.__setattr__(self, "force_limit", _check_limit(self.force_limit))


# ---------------------------------------------------------------------------------------
# the controllers
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True, kw_only=True)
class Passive(Controller):
    """The passive suspension: no actuator force.

    Examples
    --------
    >>> Passive().force([0.1, 0.2, 0.3, 0.01, 0.02, 0.03]).item()
    0.0
    """

    _name: ClassVar[str] = "passive"

    def plant_gains(self, plant) -> tuple[np.ndarray, np.ndarray]:
        _check_plant(plant)
        return _zero_gains(plant)


@dataclass(frozen=True, kw_only=True)
class DelayedFeedbackController(_Active):
    """The paper's controller: delayed wheel-displacement feedback ``f = g x_u(t - tau)``.

    Parameters
    ----------
    g : float
        Gain, N/m (N s/m for a velocity sensor).
    tau : float
        Delay, s (>= 0).
    sensor : str
        Measured signal (default ``"wheel_displacement"``, the paper's).
    force_limit : float
        Saturation, N (default none).

    Notes
    -----
    Its stability is decided by the exact stability-switch analysis of the paper's
    Section 3 (:func:`tdsuspension.stability.analyze_stability`).

    Examples
    --------
    >>> c = DelayedFeedbackController.paper_optimum("paper-harmonic")
    >>> round(c.g, 4), round(c.tau, 6)
    (18815.1535, 0.868044)
    """

    _name: ClassVar[str] = "delay"
    g: float = 0.0
    tau: float = 0.0
    sensor: str = "wheel_displacement"
    actuator: str = "body_wheel"

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "g", check_gain("g", self.g))
        object.__setattr__(self, "tau", check_delay("tau", self.tau))
        check_choice("sensor", self.sensor, SENSORS)
        check_choice("actuator", self.actuator, ACTUATORS)

    @property
    def feedback(self) -> DelayedFeedback:
        return DelayedFeedback(g=self.g, tau=self.tau, sensor=self.sensor, actuator=self.actuator)

    def plant_gains(self, plant) -> tuple[np.ndarray, np.ndarray]:
        _check_plant(plant)
        return _zero_gains(plant)

    def closed_loop_plant(self, plant):
        """`plant` with ``(g, tau)`` on its one delayed channel (the sensor and actuator are
        the plant's; on the paper's preset the ones of this controller)."""
        from ..models.paper import paper_channel, paper_parameters

        plant = super().closed_loop_plant(plant)
        if len(plant.channels) != 1:
            raise ParameterError(
                f"controller 'delay' is not allowed on model {plant.name!r}: it has {len(plant.channels)} "
                f"delayed channels ({', '.join(plant.channel_names) or 'none'}); one is supported")
        if paper_parameters(plant) is not None:
            channel = paper_channel(gain=self.g, delay=self.tau, sensor=self.sensor, actuator=self.actuator)
            return dataclasses.replace(plant, channels=(channel,))
        return plant.with_channel(plant.channel_names[0], gain=self.g, delay=self.tau)

    def stable_swarm(self, g, tau, *, model=None) -> np.ndarray:
        """Closed-loop stability of a whole swarm of ``(g, tau)`` with this sensor (vectorised).

        The optimiser's feasibility test: :func:`tdsuspension.stability.stable_mask` (exact
        crossing-delay theory), so that no unstable particle is ever simulated.

        Parameters
        ----------
        g, tau : array_like
            Gains (N/m) and delays (s), broadcast against each other.
        model : VehicleModel or VehicleParameters, optional

        Returns
        -------
        ndarray of bool
        """
        from ..stability import stable_mask

        return stable_mask(_vehicle(model).parameters, g, tau, sensor=self.sensor, actuator=self.actuator)

    @classmethod
    def paper_optimum(cls, scenario: str, **options) -> "DelayedFeedbackController":
        """The paper's reported optimum ``(g, tau)`` for ``"paper-harmonic"`` or ``"paper-random"``."""
        from ..scenarios import get_scenario

        sc = get_scenario(scenario)
        if sc.paper_optimum is None:
            raise ParameterError(
                f"scenario = {scenario!r} is not allowed: the paper reports an optimum only for "
                "paper-harmonic and paper-random")
        g, tau = sc.paper_optimum
        return cls(g=g, tau=tau, **options)


@dataclass(frozen=True, kw_only=True)
class ChannelFeedback(_Active):
    """The delayed loop of a plant's channels, ``f_j = g_j y_j(t - tau_j)``, any number of them.

    The registry's ``delay`` on a plant with several delayed channels (each channel keeps
    the plant's sensor and actuator; channels not named here keep zero gain).

    Parameters
    ----------
    channels : sequence of (str, float, float)
        ``(name, g, tau)`` per channel: the gain (N/m, N s/m for a velocity sensor) and the
        delay (s, >= 0).
    force_limit : float
        Saturation of every active channel, N (default none).

    Examples
    --------
    >>> from tdsuspension.models import half_car
    >>> loop = ChannelFeedback(channels=(("front", -2000.0, 0.02), ("rear", -2000.0, 0.04)))
    >>> [c.delay for c in loop.closed_loop_plant(half_car()).channels]
    [0.02, 0.04]
    """

    _name: ClassVar[str] = "delay"
    channels: tuple = ()

    def __post_init__(self) -> None:
        super().__post_init__()
        if isinstance(self.channels, (str, bytes)) or not isinstance(self.channels, Sequence):
            raise ParameterError(f"channels = {self.channels!r} is not allowed: must be a sequence of "
                                 "(name, g, tau)", parameter="channels", value=self.channels)
        checked = []
        for item in self.channels:
            if isinstance(item, (str, bytes)) or not isinstance(item, Sequence) or len(item) != 3 \
                    or not isinstance(item[0], str):
                raise ParameterError(f"channels entry {item!r} is not allowed: must be (name, g, tau)",
                                     parameter="channels", value=self.channels)
            checked.append((item[0], float(check_gain("g", item[1])), float(check_delay("tau", item[2]))))
        names = [c[0] for c in checked]
        if len(set(names)) != len(names):
            raise ParameterError(f"channels = {self.channels!r} is not allowed: a channel is named twice",
                                 parameter="channels", value=self.channels)
        object.__setattr__(self, "channels", tuple(checked))

    @property
    def is_delayed(self) -> bool:
        return any(g != 0.0 and tau > 0.0 for _, g, tau in self.channels)

    def parameters(self) -> dict[str, object]:
        return {"channels": [{"name": n, "g": g, "tau": tau} for n, g, tau in self.channels],
                "force_limit": None if self.force_limit == math.inf else self.force_limit}

    def describe(self, plant=None) -> str:
        text = "; ".join(f"{n}: g = {g:.6g}, tau = {tau:.6g} s" for n, g, tau in self.channels)
        return text + (f"; force_limit = {self.force_limit:.6g}" if self.force_limit != math.inf else "")

    def closed_loop_model(self, model=None) -> VehicleModel:
        raise ParameterError("controller 'delay' with channels is not allowed on the paper's VehicleModel: it acts "
                             "on a plant's channels (use DelayedFeedbackController on the paper's model)")

    def plant_gains(self, plant) -> tuple[np.ndarray, np.ndarray]:
        _check_plant(plant)
        return _zero_gains(plant)

    def closed_loop_plant(self, plant):
        """`plant` with every named channel's ``(g, tau)`` (the others at zero gain)."""
        plant = super().closed_loop_plant(plant)
        for name, g, tau in self.channels:
            if name not in plant.channel_names:
                raise ParameterError(f"channel {name!r} is not allowed on model {plant.name!r}: its channels are "
                                     f"{', '.join(plant.channel_names) or 'none'}", parameter="channels",
                                     value=name)
            plant = plant.with_channel(name, gain=g, delay=tau)
        return plant


@dataclass(frozen=True, kw_only=True)
class Skyhook(_Active):
    """Skyhook damping: a damper from the body to the "sky", ``f = c_sky xdot_s``.

    The actuator pushes the body with ``-f``, so the body feels ``-c_sky xdot_s`` in
    addition to the passive suspension (Karnopp, Crosby & Harwood, 1974).

    With ``semi_active=True`` the device is Karnopp's clipped skyhook: it can only
    dissipate, so the force is applied when ``xdot_s (xdot_s - xdot_u) > 0`` (then
    ``f (xdot_u - xdot_s) <= 0``: the actuator absorbs power) and is zero otherwise. That
    law is not linear; its stability follows from passivity.

    Parameters
    ----------
    c_sky : float
        Skyhook damping, N s/m (>= 0).
    semi_active : bool
        Clipped (semi-active) form.
    force_limit : float
        Saturation, N (default none).
    tuned_for : str, optional
        What `c_sky` was tuned for when not the paper's vehicle (e.g. ``"quarter-car on
        paper-harmonic"``; :func:`tdsuspension.tuning.tuned_plant_gains`); recorded only.

    Examples
    --------
    >>> Skyhook(c_sky=2000.0).force([0.0, 0.5, 0.0, 0.0, 0.0, 0.0]).item()
    1000.0
    """

    _name: ClassVar[str] = "skyhook"
    c_sky: float = TUNED_PARAMETERS["skyhook"]["paper-random"]["c_sky"]
    semi_active: bool = False
    tuned_for: str | None = None

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "c_sky", float(check_real("c_sky", self.c_sky, nonnegative=True)))
        if not isinstance(self.semi_active, bool):
            raise ParameterError(f"semi_active = {self.semi_active!r} is not allowed: must be True or False")
        if self.tuned_for is not None and not isinstance(self.tuned_for, str):
            raise ParameterError(f"tuned_for = {self.tuned_for!r:.60} is not allowed: must be a string or None",
                                 parameter="tuned_for", value=self.tuned_for)

    @property
    def name(self) -> str:
        return "skyhook-semiactive" if self.semi_active else "skyhook"

    def parameters(self) -> dict[str, object]:
        out = super().parameters()
        if out.get("tuned_for") is None:
            out.pop("tuned_for", None)
        return out

    @classmethod
    def tuned(cls, scenario: str = "paper-random", *, semi_active: bool = False, **options) -> "Skyhook":
        """``c_sky`` tuned on the Eq. (15) objective for a scenario (ideal or clipped form), for
        Table 1's vehicle (:func:`tdsuspension.tuning.tuned_gains` for another)."""
        kind = "skyhook-semiactive" if semi_active else "skyhook"
        return cls(**{**_tuned(kind, scenario), "semi_active": semi_active, **options})

    def state_gain(self, model=None) -> np.ndarray:
        k = np.zeros(6)
        k[STATE_NAMES.index("body_velocity")] = self.c_sky
        return k

    def plant_gains(self, plant) -> tuple[np.ndarray, np.ndarray]:
        """Per actuator of the plant's active suspension (the actuators its channels drive),
        ``f_a = c_sky zdot_reaction``: the sprung point the actuator pushes down with ``-f``
        feels a damper to the sky."""
        _check_plant(plant)
        k_x, k_r = _zero_gains(plant)
        for a in _channel_actuators(plant):
            reaction = plant.actuators[a].reaction
            k_x[a, :plant.n_dof] = self.c_sky * np.array(plant._node_row(reaction, float))
        return k_x, k_r


@dataclass(frozen=True, kw_only=True)
class LQR(_Active):
    """Full-state LQR on the paper's four objective terms and the actuator force.

    Minimises ``int (sum_i w_i z_i^2 + r f^2) dt`` over ``f = -K X_rel`` with z the
    passenger and body accelerations (m/s^2), the suspension deflection (m) and the tyre
    dynamic load (N) (:class:`LQRDesign`; solved by :func:`scipy.linalg.solve_continuous_are`,
    the cross term N included because the accelerations depend on f directly).

    Coordinates. With ``road_relative=True`` (default) the displacements are measured from
    the road under the wheel, ``X_rel = X - x_r [0, 0, 0, 1, 1, 1]``. The springs only
    see relative displacements, so ``A`` and the outputs are the same in these
    coordinates and the road enters only through its velocity:
    ``Xdot_rel = A X_rel + B f - [0, 0, 0, 1, 1, 1] xdot_r``. The LQR gain is therefore
    also the H2-optimal state feedback for a road whose *velocity* is white noise --
    exactly the ``1/f^2`` displacement PSD of ISO 8608 and of the paper's random road.
    Implemented in the simulator's absolute state this is ``f = -K X + (K . [0,0,0,1,1,1])
    x_r``: a state feedback plus a road feed-forward (the tyre deflection ``x_u - x_r`` is
    a state of the design). With ``road_relative=False`` the same gain acts on the
    absolute state (``k_r = 0``); it then regulates the vehicle to the absolute zero
    and does poorly on a road.

    Parameters
    ----------
    output_weights : sequence of 4 float
        ``w_i`` of the four outputs, 1/(unit)^2 (>= 0).
    force_weight : float
        ``r``, 1/N^2 (>= 0; R must be > 0 overall).
    road_relative : bool
        Coordinates of the design (see above).
    design_road : Road, optional
        The road the weights are made for (a sum of sinusoids): on a plant other than the
        paper's, :meth:`plant_design` weighs the plant's objective on it (default None:
        the paper-random road). :meth:`from_objective` sets it to its road.
    force_limit : float
        Saturation, N (default none).

    Defaults: :meth:`from_objective` on the paper-random scenario (weights
    ``mu_i / sigma_i,passive^2``, force weight ``1 / F_static^2``).

    Examples
    --------
    >>> lqr = LQR()
    >>> lqr.design().relative_residual() < 1e-12
    True
    """

    _name: ClassVar[str] = "lqr"
    output_weights: tuple = (6.391822552191238, 4.203881188588881, 17801.120369431508,
                             1.5118363622355553e-05)
    force_weight: float = 5.008241038837299e-08
    road_relative: bool = True
    design_road: object = None

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.design_road is not None and not getattr(self.design_road, "has_spectrum", False):
            raise ParameterError(f"design_road = {self.design_road!r} is not allowed: must be None or a sum of "
                                 "sinusoids (harmonic, multisine or random road), whose exact steady state "
                                 "gives the weights", parameter="design_road", value=self.design_road)
        w = np.array(check_array("output_weights", self.output_weights, ndim=1), dtype=float)
        if w.shape != (4,):
            raise ParameterError(
                f"output_weights has {w.size} entries, which is not allowed: must have 4 "
                f"({', '.join(LQR_OUTPUTS)})")
        if np.any(w < 0):
            raise ParameterError(f"output_weights = {w.tolist()!r} is not allowed: must be >= 0")
        object.__setattr__(self, "output_weights", tuple(float(v) for v in w))
        object.__setattr__(self, "force_weight",
                           float(check_real("force_weight", self.force_weight, nonnegative=True)))
        if not isinstance(self.road_relative, bool):
            raise ParameterError(f"road_relative = {self.road_relative!r} is not allowed: must be True or False")

    @classmethod
    def from_objective(cls, model=None, road=None, *, weights: Sequence[float] = OBJECTIVE_WEIGHTS,
                       force_weight: float | None = None, **options) -> "LQR":
        """Weights from the paper's objective (Eq. 15) on a road: ``w_i = mu_i / sigma_i,passive^2``.

        ``sigma_i,passive`` is the exact steady-state RMS of the passive suspension on
        `road` (a sum of sinusoids), so that the LQR cost is the quadratic analogue of
        Eq. (15). `force_weight` defaults to ``1 / F^2`` with the static tyre load F of
        Eq. (18): an RMS force equal to the vehicle's weight costs as much as the whole
        passive ride.
        """
        from ..frequency import line_statistics

        model = _vehicle(model)
        if road is None:
            from ..scenarios import get_scenario

            road = get_scenario("paper-random").road
        mu = np.array(check_array("weights", weights, ndim=1), dtype=float)
        if mu.shape != (4,):
            raise ParameterError(f"weights has {mu.size} entries, which is not allowed: must have 4")
        if not getattr(road, "has_spectrum", False):
            raise ParameterError(
                f"road = {road!r} is not allowed here: the exact steady state needs a sum of "
                "sinusoids (harmonic, multisine or random road)")
        lines = road.sinusoids()
        passive = Passive().transfer_function(model, lines.omega, outputs=LQR_OUTPUTS)
        sigma, _ = line_statistics(passive, lines.amplitude, lines.phase, lines.omega)
        w = mu / np.array([float(sigma[q]) for q in LQR_OUTPUTS]) ** 2
        if force_weight is None:
            force_weight = 1.0 / model.parameters.static_tire_load**2
        return cls(output_weights=tuple(w), force_weight=force_weight, **{"design_road": road, **options})

    def design(self, model=None) -> LQRDesign:
        """Solve the Riccati equation (see :class:`LQRDesign`; cached per vehicle and weights).

        Raises
        ------
        ParameterError
            If ``R = D_z^T W D_z + r`` is not positive.
        """
        return _lqr_design(_vehicle(model).parameters, self.output_weights, self.force_weight)

    def state_gain(self, model=None) -> np.ndarray:
        return -self.design(model).K

    def parameters(self) -> dict[str, object]:
        out = super().parameters()
        out["design_road"] = None if self.design_road is None else self.design_road.to_dict()
        return out

    def road_gain(self, model=None) -> float:
        if not self.road_relative:
            return 0.0
        return float(self.design(model).K @ RELATIVE_DISPLACEMENTS)

    def plant_design(self, plant, road=None):
        """The LQR of any plant (:func:`~tdsuspension.controllers.design.plant_lqr_design`).

        On the paper's preset the four weights of this controller; on another plant the
        plant's objective, ``w_i = mu_i / sigma_i,passive^2`` on `road` (default
        :attr:`design_road`, else the paper-random road; at the road's speed for the
        wheelbase delays), with the force weight ``1 / (W / n_a)^2`` per actuator (W the
        vehicle's weight: each actuator's share costs as much as the passive ride).
        """
        from .design import plant_lqr_design

        weights, force, actuated = self._plant_weights(plant, road)
        sub = dataclasses.replace(plant, actuators=tuple(plant.actuators[a] for a in actuated),
                                  channels=(), outputs=tuple(o for o in plant.outputs
                                                             if o.quantity != "actuator_force"
                                                             or o.of in {plant.actuators[a].name for a in actuated}),
                                  objective=None)
        return plant_lqr_design(sub, output_weights=weights, force_weight=force[actuated]), actuated

    def _plant_weights(self, plant, road=None):
        """The output weights (by name), the force weight of every actuator and the actuated
        ones of :meth:`plant_design`."""
        from ..models.paper import paper_parameters
        from .design import objective_output_weights

        _check_plant(plant)
        if paper_parameters(plant) is not None:
            weights = dict(zip(LQR_OUTPUTS, self.output_weights))
            force = np.zeros(len(plant.actuators))
            force[plant.actuator_names.index(plant.channels[0].actuator)] = self.force_weight
            # the paper's design drives one actuator: the others are held at zero force
            actuated = [plant.actuator_names.index(plant.channels[0].actuator)]
        else:
            road = self.design_road if road is None else road
            if road is None:
                from ..scenarios import get_scenario

                road = get_scenario("paper-random").road
            weights = objective_output_weights(plant, road, speed=getattr(road, "speed", None))
            actuated = _channel_actuators(plant)
            share = plant.static_equilibrium().total_weight / len(actuated)
            force = np.full(len(plant.actuators), 1.0 / share**2)
        return weights, force, actuated

    def plant_parameters(self, plant) -> dict[str, object]:
        """On the paper's preset :meth:`parameters`; on another plant the weights that
        :meth:`plant_design` takes from the plant's objective (by output name) and the force
        weight of each actuator it drives, in place of the paper's four."""
        from ..models.paper import paper_parameters

        _check_plant(plant)
        out = self.parameters()
        if paper_parameters(plant) is None:
            weights, force, actuated = self._plant_weights(plant)
            out["output_weights"] = {k: float(v) for k, v in weights.items()}
            out["force_weight"] = {plant.actuators[a].name: float(force[a]) for a in actuated}
        return out

    def plant_gains(self, plant) -> tuple[np.ndarray, np.ndarray]:
        """``f = -K X_rel``; with ``road_relative`` the displacements are measured from the road
        (``X_rel = X - x_r [0; h]``, h the rigid heave of every node), which gives the road
        feed-forward ``K . [0; h]`` shared by the contacts (exact when every contact sees
        the same road, i.e. without wheelbase delay)."""
        design, actuated = self.plant_design(plant)
        k_x, k_r = _zero_gains(plant)
        k_x[actuated] = -design.K
        if self.road_relative:
            heave = np.concatenate([np.zeros(plant.n_dof), _rigid_heave(plant)])
            k_r[actuated] = (design.K @ heave)[:, None] / len(plant.contacts)
        return k_x, k_r


@dataclass(frozen=True, kw_only=True)
class StateFeedback(_Active):
    """A given linear state feedback ``f = k @ X + k_r x_r`` (e.g. from another design tool).

    Parameters
    ----------
    gain : array_like, shape (6,)
        ``k`` in the order of :data:`~tdsuspension.model.STATE_NAMES` (N s/m, N/m).
    road_feedforward : float
        ``k_r``, N/m.
    semi_active : bool
        Zero the force whenever it would add energy.
    force_limit : float
        Saturation, N.
    """

    _name: ClassVar[str] = "state-feedback"
    gain: tuple = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    road_feedforward: float = 0.0
    semi_active: bool = False

    def __post_init__(self) -> None:
        super().__post_init__()
        k = np.array(check_array("gain", self.gain, ndim=1), dtype=float)
        if k.shape != (6,):
            raise ParameterError(f"gain has {k.size} entries, which is not allowed: must have 6 "
                                 f"({', '.join(STATE_NAMES)})")
        object.__setattr__(self, "gain", tuple(float(v) for v in k))
        object.__setattr__(self, "road_feedforward",
                           float(check_real("road_feedforward", self.road_feedforward)))
        if not isinstance(self.semi_active, bool):
            raise ParameterError(f"semi_active = {self.semi_active!r} is not allowed: must be True or False")

    def state_gain(self, model=None) -> np.ndarray:
        return np.array(self.gain)

    def road_gain(self, model=None) -> float:
        return self.road_feedforward

    def plant_gains(self, plant) -> tuple[np.ndarray, np.ndarray]:
        """The paper's 6-entry gain on its preset's channel actuator; on another plant the
        gain of :class:`PlantStateFeedback`."""
        from ..models.paper import paper_parameters

        _check_plant(plant)
        if paper_parameters(plant) is None:
            raise ParameterError(f"controller 'state-feedback' with a {len(self.gain)}-entry gain is not "
                                 f"allowed on model {plant.name!r}: use PlantStateFeedback with a gain of "
                                 f"shape (actuators, states) = ({len(plant.actuators)}, {2 * plant.n_dof})")
        k_x, k_r = _zero_gains(plant)
        a = plant.actuator_names.index(plant.channels[0].actuator)
        k_x[a] = self.gain
        k_r[a] = self.road_feedforward
        return k_x, k_r


@dataclass(frozen=True, kw_only=True)
class PlantStateFeedback(_Active):
    """A given state feedback on any plant, ``f = K_x X + K_r r``.

    Parameters
    ----------
    gain : array_like, shape (n_actuators, 2 n_dof)
        ``K_x`` in the plant's state order ``X = [q'; q]`` (N s/m, N/m).
    road_feedforward : array_like, shape (n_actuators, n_contacts), optional
        ``K_r``, N/m (default zero).
    force_limit : float
        Saturation, N.
    """

    _name: ClassVar[str] = "state-feedback"
    gain: tuple = ()
    road_feedforward: tuple = ()

    def __post_init__(self) -> None:
        super().__post_init__()
        k = np.array(check_array("gain", self.gain, ndim=2), dtype=float)
        object.__setattr__(self, "gain", tuple(map(tuple, k)))
        if len(self.road_feedforward):
            r = np.array(check_array("road_feedforward", self.road_feedforward, ndim=2), dtype=float)
            object.__setattr__(self, "road_feedforward", tuple(map(tuple, r)))

    def plant_gains(self, plant) -> tuple[np.ndarray, np.ndarray]:
        _check_plant(plant)
        k_x, k_r = _zero_gains(plant)
        k = np.array(self.gain)
        if k.shape != k_x.shape:
            raise ParameterError(f"gain has shape {k.shape}, which is not allowed on model {plant.name!r}: "
                                 f"must be (actuators, states) = {k_x.shape}")
        if len(self.road_feedforward):
            r = np.array(self.road_feedforward)
            if r.shape != k_r.shape:
                raise ParameterError(f"road_feedforward has shape {r.shape}, which is not allowed on model "
                                     f"{plant.name!r}: must be (actuators, contacts) = {k_r.shape}")
            k_r = r
        return k, k_r
