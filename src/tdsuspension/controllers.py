"""Suspension controllers behind one interface: passive, the paper's delayed feedback,
backstepping (the paper's baseline), skyhook (ideal and clipped semi-active), LQR, and a
general state feedback.

Every controller is a frozen dataclass whose options are keyword-only. It says how the
actuator force between body and wheel is formed (the paper's actuator: ``+f`` on the
left-hand side of the body equation (2), ``-f`` on that of the wheel equation (3), i.e.
``b = [0, -1, +1]``; a positive force pushes the body down and the wheel up):

``f(t) = limit( g * y_m(t - tau) + k . X(t) + k_r * x_r(t) )``

with the delayed channel ``(g, tau, sensor)`` of :class:`~tdsuspension.model.DelayedFeedback`,
an instantaneous state feedback ``k`` in the state order of
:data:`~tdsuspension.model.STATE_NAMES` ``X = [xdot_p, xdot_s, xdot_u, x_p, x_s, x_u]``
(N per m/s, N per m), a road feed-forward ``k_r`` (N/m; only the road-relative LQR uses
it) and a limiter: saturation ``|f| <= force_limit`` (every active controller has one,
default none) or a semi-active device that may only dissipate. That is exactly the
simulator's :class:`~tdsuspension.simulation.ForceLaw`, so :meth:`Controller.simulate`,
the comparison (:mod:`tdsuspension.comparison`) and an optimiser all use the same
objects:

- :meth:`Controller.stability` checks the closed loop *before* anything is simulated:
  eigenvalues of ``A + B k^T`` for undelayed loops, the exact stability-switch analysis
  of :mod:`tdsuspension.stability` (Cooke-van den Driessche, the paper's Section 3) for the
  delayed one, passivity for the semi-active device. :meth:`Controller.simulate` and
  :meth:`Controller.simulator` raise :class:`~tdsuspension.errors.StabilityError` for an
  unstable design instead of simulating it into overflow.
- :meth:`Controller.force` evaluates the control law at a given state (what the
  simulator applies at a node), :meth:`Controller.transfer_function` the closed-loop
  frequency response of a linear controller.

Controllers (registry :data:`CONTROLLERS`, factory :func:`controller_for`)
--------------------------------------------------------------------------
``passive``             :class:`Passive` -- no actuator force.
``delay``               :class:`DelayedFeedbackController` -- the paper's
                        ``f = g x_u(t - tau)``.
``backstepping``        :class:`Backstepping` -- the paper's baseline, derived below.
``skyhook``             :class:`Skyhook` -- ideal skyhook damper ``f = c_sky xdot_s``.
``skyhook-semiactive``  :class:`Skyhook` with ``semi_active=True`` -- Karnopp's clipped
                        form.
``lqr``                 :class:`LQR` -- full-state LQR (scipy's Riccati solver) on the
                        paper's four objective terms and the force.
``state-feedback``      :class:`StateFeedback` -- any gain vector.

Defaults: how the baselines were made fair
------------------------------------------
The paper tunes its delayed feedback per road on the objective of Eq. (15). The
baselines get the same treatment: the free gains of backstepping and skyhook were
tuned per scenario on the *same* Eq. (15) objective (steady state, computed exactly in
the frequency domain; :func:`tdsuspension.tuning.tune`), subject to the constraints of
Eq. (19) and one stated robustness requirement, a closed-loop decay rate of at least
:data:`~tdsuspension.tuning.DEFAULT_STABILITY_MARGIN` = 0.5 1/s (every mode decays at
least like ``e^{-t/2}``; both of the paper's optima satisfy it, with 1.75 and 0.70 1/s).
The values are stored in :data:`TUNED_PARAMETERS` (reproduced by a test);
``Backstepping.tuned(scenario)`` returns them, the plain constructor gives the
``paper-random`` set (the broadband road). The LQR weights are the Eq. (15) weights
divided by the squared passive RMS values on the road (the quadratic analogue of
Eq. 15), the force weight ``1/F^2`` with the static tyre load ``F`` of Eq. (18)
(:meth:`LQR.from_objective`). The semi-active skyhook is nonlinear: its ``c_sky`` was
tuned on the same objective evaluated by time simulation over the scenario's
steady-state window (``tune(..., evaluator="time")``).

Information: the delayed feedback uses one signal (``x_u``) through a delay; the
baselines use the full state without delay and an ideal actuator -- they are
upper-bound designs, not equal-information ones.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ._validation import check_array, check_choice, check_real
from .errors import ParameterError, StabilityError
from .metrics import OBJECTIVE_WEIGHTS, RIDE_QUANTITIES
from .model import (ACTUATORS, OUTPUTS, SENSORS, STATE_NAMES, DelayedFeedback, VehicleModel, check_delay,
                    check_gain)
from .parameters import VehicleParameters

__all__ = [
    "Controller",
    "Passive",
    "DelayedFeedbackController",
    "Backstepping",
    "Skyhook",
    "LQR",
    "LQRDesign",
    "StateFeedback",
    "ClosedLoopStability",
    "CONTROLLERS",
    "TUNED_PARAMETERS",
    "controller_for",
    "controller_names",
    "closed_loop_transfer_function",
    "RELATIVE_DISPLACEMENTS",
]

#: Indices of the displacements in the state (x_p, x_s, x_u); ``X - x_r * 1_disp`` is the
#: state relative to the road.
RELATIVE_DISPLACEMENTS = np.array([0.0, 0.0, 0.0, 1.0, 1.0, 1.0])

#: Controller parameters tuned per scenario on the Eq. (15) objective (see the module
#: docstring); reproduced by ``tests/test_controllers.py`` with :func:`tdsuspension.tuning.tune`
#: from :data:`tdsuspension.tuning.TUNING_SPACES`. Units: k_a 1/s, k_b and wheel_damping
#: and c_sky N s/m. The Eq. (15) objective is evaluated in steady state, exactly, for the
#: linear controllers and by time simulation of the scenario (its duration, settle and
#: step) for the semi-active skyhook.
TUNED_PARAMETERS: dict[str, dict[str, dict[str, float]]] = {
    "backstepping": {
        "paper-harmonic": {"k_a": 23.82296342912481, "k_b": 15155.145439161292,
                           "wheel_damping": 80.74268323875889},
        "paper-random": {"k_a": 32.70967631879014, "k_b": 234.38256968405238,
                         "wheel_damping": 49.302179308016875},
    },
    "skyhook": {
        "paper-harmonic": {"c_sky": 30724.066758592755},
        "paper-random": {"c_sky": 30724.066840126994},
    },
    "skyhook-semiactive": {
        "paper-harmonic": {"c_sky": 4742.135810020945},
        "paper-random": {"c_sky": 1070.0744880614463},
    },
}

def _vehicle(model) -> VehicleModel:
    if model is None:
        return VehicleModel()
    if isinstance(model, VehicleParameters):
        return VehicleModel(parameters=model)
    if isinstance(model, VehicleModel):
        return model
    raise ParameterError(f"model = {model!r} is not allowed: must be a VehicleModel or VehicleParameters")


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
    preset's plant through :func:`tdsuspension.frequency.plant_transfer_function` (the one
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
    from .frequency import plant_transfer_function

    model = _vehicle(model)
    omega = np.atleast_1d(check_array("omega", omega)).astype(float)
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
    return plant_transfer_function(plant, omega, outputs=list(outputs), gains=[float(g)], delays=[float(tau)],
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
        Theorem 1 class of the delayed loop (None for undelayed loops).
    note : str
        What the check does not cover (e.g. saturation).
    """

    controller: str
    stable: bool
    method: str
    spectral_abscissa: float
    rightmost_roots: np.ndarray
    classification: str | None = None
    note: str = ""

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
        from .simulation import RESOLUTION

        if self.classification is None or not self.stable:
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
    from .stability import eigenvalue_stability

    test = eigenvalue_stability(a)
    return ClosedLoopStability(controller=name, stable=test.stable, method=method,
                               spectral_abscissa=test.abscissa, rightmost_roots=_upper_half(test.eigenvalues),
                               note=note)


# ---------------------------------------------------------------------------------------
# the interface
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True, kw_only=True)
class Controller:
    """Base class: a control law ``f = limit(g y_m(t - tau) + k . X + k_r x_r)``.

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
        """``k`` of ``f = k . X``, shape (6,), in the order of :data:`STATE_NAMES`."""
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
        from .simulation import ForceLaw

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
            from .stability import analyze_stability

            analysis = analyze_stability(clm)
            roots = _upper_half(analysis.spectrum.roots)
            stable = bool(analysis.is_stable(fb.tau))
            return ClosedLoopStability(
                controller=self.name, stable=stable,
                method="delay stability switches (exact; tdsuspension.stability) with spectral roots",
                spectral_abscissa=float(analysis.spectrum.abscissa), rightmost_roots=roots,
                classification=analysis.classification,
                note="; ".join(n for n in (note, analysis.spectral_note) if n))
        a = ss.A + np.outer(ss.B, k) + fb.g * np.outer(ss.B, ss.sensor)
        if not np.any(k):
            # f = g y_m(t) (passive: g = 0): the exact root count decides, the eigenvalues
            # are shown (the same test as the simulator's, robust for stiff vehicles)
            from .stability import loop_stability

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
        from .simulation import Simulator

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

    def describe(self) -> str:
        """A one-line description with the parameters (for tables and legends)."""
        parts = []
        for key, value in self.parameters().items():
            if value is None or value is False:
                continue
            if isinstance(value, list):
                value = "[" + ", ".join(f"{v:.4g}" for v in value) + "]"
            elif isinstance(value, float):
                value = f"{value:.6g}"
            parts.append(f"{key} = {value}")
        return ", ".join(parts)

    def to_dict(self, model=None) -> dict[str, object]:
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
        from .stability import stable_mask

        return stable_mask(_vehicle(model).parameters, g, tau, sensor=self.sensor, actuator=self.actuator)

    @classmethod
    def paper_optimum(cls, scenario: str, **options) -> "DelayedFeedbackController":
        """The paper's reported optimum ``(g, tau)`` for ``"paper-harmonic"`` or ``"paper-random"``."""
        from .scenarios import get_scenario

        sc = get_scenario(scenario)
        if sc.paper_optimum is None:
            raise ParameterError(
                f"scenario = {scenario!r} is not allowed: the paper reports an optimum only for "
                "paper-harmonic and paper-random")
        g, tau = sc.paper_optimum
        return cls(g=g, tau=tau, **options)


@dataclass(frozen=True, kw_only=True)
class Backstepping(_Active):
    """Backstepping active suspension, the paper's baseline ("inverse control").

    The paper does not give its design; this one follows the errata sheet's outline and is
    derived here. The body equation (2) with the actuator reads

    ``m_s xddot_s = F_p - f``,
    ``F_p = k1 (x_p - x_s) + c1 (xdot_p - xdot_s) + k2 (x_u - x_s) + c2 (xdot_u - xdot_s)``

    (``F_p``: the passive seat and suspension forces on the body).

    Step 1 (states and virtual control). Regulate the body: ``z1 = x_s``. Treat the body
    velocity as the virtual control of ``z1dot = xdot_s`` and choose
    ``alpha(z1) = -k_a z1`` (``k_a > 0``, 1/s); the error of the virtual control is
    ``z2 = xdot_s - alpha = xdot_s + k_a z1``, so ``z1dot = -k_a z1 + z2``.

    Step 2 (the force). ``m_s z2dot = F_p - f + m_s k_a xdot_s``. Choose

    ``f = F_p - c_w (xdot_u - xdot_s) + m_s k_a xdot_s + k_p z1 + k_b z2``

    so that ``m_s z2dot = -k_p z1 - k_b z2 + c_w (xdot_u - xdot_s)``.

    Lyapunov argument. ``V = k_p z1^2 / 2 + m_s z2^2 / 2`` (J) gives

    ``Vdot = -k_p k_a z1^2 - k_b z2^2 + c_w z2 (xdot_u - xdot_s)``.

    With ``c_w = 0`` (the errata sheet's design; there ``k_p = 1`` N/m, the weight that
    makes V dimensionally consistent) ``Vdot <= 0`` with equality only at ``z = 0``: the
    body converges exponentially to rest whatever the road does. But then the body is
    decoupled, the seat is a passive oscillator on a fixed base and the wheel obeys
    ``m_u xddot_u + k3 x_u = k3 x_r + (decaying terms)``: with no tyre damping in
    Table 1 the wheel is an *undamped* oscillator at ``sqrt(k3 / m_u)`` (68.5 rad/s) --
    the closed loop is only marginally stable, and :meth:`stability` says so. The term
    ``c_w (xdot_u - xdot_s)`` (``wheel_damping``) leaves that much of the suspension
    damping uncancelled; for the body it is an input, and
    ``Vdot <= -k_p k_a z1^2 - (k_b/2) z2^2 + c_w^2 (xdot_u - xdot_s)^2 / (2 k_b)``,
    i.e. the body subsystem is input-to-state stable with respect to the suspension
    velocity, while the wheel gains the damping ``c_w``. Asymptotic stability of the
    whole loop is then checked on the eigenvalues (:meth:`stability`).

    Closed-loop body: ``m_s xddot_s + (m_s k_a + k_b + c_w) xdot_s + (k_p + k_b k_a) x_s
    = c_w xdot_u``.

    The law is a linear state feedback; its gain in the state order
    ``[xdot_p, xdot_s, xdot_u, x_p, x_s, x_u]`` is

    ``k = [c1, -(c1 + c2) + c_w + m_s k_a + k_b, c2 - c_w, k1, -(k1 + k2) + k_p + k_b k_a, k2]``.

    It uses the absolute body displacement and velocity (in practice from inertial
    sensing) and the seat and wheel states, without delay.

    Parameters
    ----------
    k_a : float
        Gain of the virtual control, 1/s (> 0).
    k_b : float
        Gain on z2, N s/m (> 0).
    k_p : float
        Weight of z1 in V (the errata sheet's value 1 N/m), N/m (> 0).
    wheel_damping : float
        ``c_w``, the suspension damping left uncancelled, N s/m (>= 0).
    force_limit : float
        Saturation, N (default none).

    Defaults are the gains tuned on the paper-random scenario (see the module docstring
    and :data:`TUNED_PARAMETERS`); :meth:`tuned` gives them per scenario.

    Examples
    --------
    >>> bs = Backstepping(k_a=2.0, k_b=3000.0, wheel_damping=0.0)
    >>> bs.stability().stable          # the undamped wheel: only marginally stable
    False
    """

    _name: ClassVar[str] = "backstepping"
    k_a: float = TUNED_PARAMETERS["backstepping"]["paper-random"]["k_a"]
    k_b: float = TUNED_PARAMETERS["backstepping"]["paper-random"]["k_b"]
    k_p: float = 1.0
    wheel_damping: float = TUNED_PARAMETERS["backstepping"]["paper-random"]["wheel_damping"]

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "k_a", float(check_real("k_a", self.k_a, positive=True)))
        object.__setattr__(self, "k_b", float(check_real("k_b", self.k_b, positive=True)))
        object.__setattr__(self, "k_p", float(check_real("k_p", self.k_p, positive=True)))
        object.__setattr__(self, "wheel_damping",
                           float(check_real("wheel_damping", self.wheel_damping, nonnegative=True)))

    @classmethod
    def tuned(cls, scenario: str = "paper-random", **options) -> "Backstepping":
        """The gains tuned on the Eq. (15) objective for a scenario (:data:`TUNED_PARAMETERS`)."""
        return cls(**{**_tuned("backstepping", scenario), **options})

    def state_gain(self, model=None) -> np.ndarray:
        p = _vehicle(model).parameters
        ka, kb, kp, cw = self.k_a, self.k_b, self.k_p, self.wheel_damping
        return np.array([p.c1, -(p.c1 + p.c2) + cw + p.m_s * ka + kb, p.c2 - cw,
                         p.k1, -(p.k1 + p.k2) + kp + kb * ka, p.k2])

    def errors(self, states) -> tuple[np.ndarray, np.ndarray]:
        """``(z1, z2) = (x_s, xdot_s + k_a x_s)`` for states of shape (..., 6)."""
        x = np.asarray(states, dtype=float)
        return x[..., 4], x[..., 1] + self.k_a * x[..., 4]

    def lyapunov(self, states, model=None) -> np.ndarray:
        """``V = k_p z1^2 / 2 + m_s z2^2 / 2``, J."""
        z1, z2 = self.errors(states)
        return 0.5 * self.k_p * z1**2 + 0.5 * _vehicle(model).parameters.m_s * z2**2

    def lyapunov_rate(self, states) -> np.ndarray:
        """``Vdot = -k_p k_a z1^2 - k_b z2^2 + c_w z2 (xdot_u - xdot_s)`` (W) before saturation."""
        x = np.asarray(states, dtype=float)
        z1, z2 = self.errors(x)
        return (-self.k_p * self.k_a * z1**2 - self.k_b * z2**2
                + self.wheel_damping * z2 * (x[..., 2] - x[..., 1]))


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

    Examples
    --------
    >>> Skyhook(c_sky=2000.0).force([0.0, 0.5, 0.0, 0.0, 0.0, 0.0]).item()
    1000.0
    """

    _name: ClassVar[str] = "skyhook"
    c_sky: float = TUNED_PARAMETERS["skyhook"]["paper-random"]["c_sky"]
    semi_active: bool = False

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "c_sky", float(check_real("c_sky", self.c_sky, nonnegative=True)))
        if not isinstance(self.semi_active, bool):
            raise ParameterError(f"semi_active = {self.semi_active!r} is not allowed: must be True or False")

    @property
    def name(self) -> str:
        return "skyhook-semiactive" if self.semi_active else "skyhook"

    @classmethod
    def tuned(cls, scenario: str = "paper-random", *, semi_active: bool = False, **options) -> "Skyhook":
        """``c_sky`` tuned on the Eq. (15) objective for a scenario (ideal or clipped form)."""
        kind = "skyhook-semiactive" if semi_active else "skyhook"
        return cls(**{**_tuned(kind, scenario), "semi_active": semi_active, **options})

    def state_gain(self, model=None) -> np.ndarray:
        k = np.zeros(6)
        k[STATE_NAMES.index("body_velocity")] = self.c_sky
        return k


@dataclass(frozen=True, eq=False)
class LQRDesign:
    """The Riccati solution behind an :class:`LQR` controller.

    Cost ``J = int (z^T W z + r f^2) dt`` with the regulated outputs ``z = C_z X + D_z f``
    (passenger and body acceleration, suspension deflection, tyre dynamic load); with
    ``Q = C_z^T W C_z``, ``N = C_z^T W D_z``, ``R = D_z^T W D_z + r`` the gain is
    ``K = R^-1 (B^T P + N^T)`` where P solves
    ``A^T P + P A - (P B + N) R^-1 (B^T P + N^T) + Q = 0``.

    Attributes
    ----------
    K : ndarray, shape (6,)
        ``f = -K X_rel`` (N per state unit).
    P : ndarray, shape (6, 6)
    Q, N, R : ndarray
    A, B : ndarray
    closed_loop_eigenvalues : ndarray of complex
    """

    K: np.ndarray
    P: np.ndarray
    Q: np.ndarray
    N: np.ndarray
    R: np.ndarray
    A: np.ndarray
    B: np.ndarray
    closed_loop_eigenvalues: np.ndarray

    def riccati_residual(self) -> np.ndarray:
        """``A^T P + P A - (P B + N) R^-1 (B^T P + N^T) + Q`` (zero for the exact solution)."""
        b = self.B[:, None]
        pbn = self.P @ b + self.N
        return self.A.T @ self.P + self.P @ self.A - pbn @ np.linalg.solve(self.R, pbn.T) + self.Q

    def relative_residual(self) -> float:
        """``||residual|| / (||A^T P|| + ||P A|| + ||Q|| + ||(PB + N) R^-1 (PB + N)^T||)``."""
        b = self.B[:, None]
        pbn = self.P @ b + self.N
        scale = (np.linalg.norm(self.A.T @ self.P) + np.linalg.norm(self.P @ self.A)
                 + np.linalg.norm(self.Q) + np.linalg.norm(pbn @ np.linalg.solve(self.R, pbn.T)))
        return float(np.linalg.norm(self.riccati_residual()) / max(scale, np.finfo(float).tiny))


#: The paper's four objective terms (Eq. 15), the outputs an LQR weights.
LQR_OUTPUTS = RIDE_QUANTITIES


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

    def __post_init__(self) -> None:
        super().__post_init__()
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
        from .frequency import line_statistics

        model = _vehicle(model)
        if road is None:
            from .scenarios import get_scenario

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
        return cls(output_weights=tuple(w), force_weight=force_weight, **options)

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

    def road_gain(self, model=None) -> float:
        if not self.road_relative:
            return 0.0
        return float(self.design(model).K @ RELATIVE_DISPLACEMENTS)


@functools.lru_cache(maxsize=128)
def _lqr_design(parameters: VehicleParameters, output_weights: tuple, force_weight: float) -> LQRDesign:
    from scipy.linalg import solve_continuous_are

    ss = VehicleModel(parameters=parameters).state_space
    rows = [ss.output_index(q) for q in LQR_OUTPUTS]
    cz, dz = ss.C[rows], ss.D[rows]
    w = np.diag(output_weights)
    q = cz.T @ w @ cz
    n = cz.T @ w @ dz[:, None]
    r = np.array([[float(dz @ w @ dz) + force_weight]])
    if not r[0, 0] > 0:
        raise ParameterError(
            f"force_weight = {force_weight!r} with output_weights = {list(output_weights)!r} "
            "is not allowed: the force must be penalised (R > 0)")
    b = ss.B[:, None]
    try:
        p = solve_continuous_are(ss.A, b, q, r, s=n)
    except (ValueError, np.linalg.LinAlgError) as exc:
        raise ParameterError(
            f"the LQR design is not possible for these vehicle parameters ({parameters.to_dict()}): "
            f"the Riccati equation is too ill-conditioned ({exc})") from None
    p = 0.5 * (p + p.T)
    k = np.linalg.solve(r, b.T @ p + n.T)[0]
    lam = np.linalg.eigvals(ss.A - np.outer(ss.B, k))
    design = LQRDesign(K=k, P=p, Q=q, N=n, R=r, A=ss.A.copy(), B=ss.B.copy(), closed_loop_eigenvalues=lam)
    for value in (k, p, q, n, r, design.A, design.B, lam):
        value.setflags(write=False)      # shared by the cache
    return design


@dataclass(frozen=True, kw_only=True)
class StateFeedback(_Active):
    """A given linear state feedback ``f = k . X + k_r x_r`` (e.g. from another design tool).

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


# ---------------------------------------------------------------------------------------
# registry
# ---------------------------------------------------------------------------------------
#: Controller names and what they build (see :func:`controller_for`).
CONTROLLERS: dict[str, str] = {
    "passive": "passive suspension (no actuator force)",
    "delay": "the paper's delayed wheel-displacement feedback f = g x_u(t - tau)",
    "backstepping": "backstepping active suspension (the paper's baseline), gains tuned on Eq. (15)",
    "skyhook": "ideal skyhook damper f = c_sky xdot_s, c_sky tuned on Eq. (15)",
    "skyhook-semiactive": "Karnopp's clipped (semi-active) skyhook, c_sky tuned on Eq. (15)",
    "lqr": "full-state LQR on the four Eq. (15) terms and the force (road-relative coordinates)",
}


def controller_names() -> list[str]:
    return list(CONTROLLERS)


def _tuned(kind: str, scenario: str) -> dict[str, float]:
    table = TUNED_PARAMETERS[kind]
    if scenario not in table:
        raise ParameterError(
            f"scenario = {scenario!r} is not allowed for tuned {kind} gains: tuned for "
            f"{', '.join(table)} (use tdsuspension.tuning.tune for another road)")
    return dict(table[scenario])


def controller_for(name: str, *, scenario: str | None = None, model=None, road=None,
                   g: float | None = None, tau: float | None = None,
                   force_limit: float = math.inf, sensor: str = "wheel_displacement",
                   actuator: str = "body_wheel") -> Controller:
    """A controller by registry name with the defaults for a scenario.

    Parameters
    ----------
    name : str
        One of :data:`CONTROLLERS`.
    scenario : str, optional
        ``"paper-harmonic"`` or ``"paper-random"`` select the gains tuned for that road
        and, for ``delay``, the paper's optimum; other scenarios use the paper-random
        gains (LQR: weights from `road`, or from the paper-random road for a road
        without a spectrum, a bump or a measured profile).
    model : VehicleModel, optional
        Vehicle (LQR weights are computed for it).
    road : Road, optional
        Road for the LQR weights (default: the scenario's).
    g, tau : float, optional
        Delayed feedback (``delay`` only): both, or neither for the paper's optimum of the
        scenario.
    force_limit : float
        Saturation for every active controller, N.
    sensor, actuator : str
        The delayed feedback's measured signal and force location (``delay`` only; the
        other controllers act between body and wheel).

    Raises
    ------
    ParameterError
        For an unknown name, or ``g``/``tau`` missing for ``delay`` on a road without a
        paper optimum, or given for another controller.
    """
    check_choice("controller", name, CONTROLLERS)
    if name != "delay" and (g is not None or tau is not None):
        raise ParameterError(f"g = {g!r}, tau = {tau!r} are not allowed for controller {name!r}: "
                             "they belong to the delayed feedback")
    if name != "delay" and (sensor, actuator) != ("wheel_displacement", "body_wheel"):
        raise ParameterError(f"sensor = {sensor!r}, actuator = {actuator!r} are not allowed for "
                             f"controller {name!r}: they belong to the delayed feedback")
    tuned_for = scenario if scenario in ("paper-harmonic", "paper-random") else "paper-random"
    active = {} if force_limit == math.inf else {"force_limit": force_limit}
    if name == "passive":
        return Passive()
    if name == "delay":
        if (g is None) != (tau is None):
            given, missing = ("g", "tau") if tau is None else ("tau", "g")
            raise ParameterError(
                f"{given} without {missing} is not allowed for the delayed feedback: give both (or "
                "neither, for the paper's optimum on its harmonic and random roads)")
        if g is None or tau is None:
            if scenario not in ("paper-harmonic", "paper-random"):
                raise ParameterError(
                    f"g = {g!r}, tau = {tau!r} are not allowed for the delayed feedback on "
                    f"scenario {scenario!r}: give both (only the paper's harmonic and random "
                    "roads have default values)")
            optimum = DelayedFeedbackController.paper_optimum(scenario)
            g, tau = optimum.g, optimum.tau
        return DelayedFeedbackController(g=g, tau=tau, sensor=sensor, actuator=actuator, **active)
    if name == "backstepping":
        return Backstepping.tuned(tuned_for, **active)
    if name in ("skyhook", "skyhook-semiactive"):
        return Skyhook.tuned(tuned_for, semi_active=name == "skyhook-semiactive", **active)
    # lqr
    if road is None or not road.has_spectrum:
        # a bump or a measured profile has no spectrum to weigh by: the paper-random
        # weights, as the other controllers' gains on such roads
        from .scenarios import get_scenario

        road = get_scenario(tuned_for if road is not None or scenario is None else scenario).road
    return LQR.from_objective(model, road, **active)
