"""The one-channel engine: the prepared, batched :class:`Simulator` of a loop of one channel on
six states (three degrees of freedom) and one contact, built from the plant's matrices, with
the hand-unrolled kernel as its fast path."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .._validation import check_choice, check_real
from ..errors import ParameterError
from .._validation import check_delay, check_gain
from ..models.paper import paper_feedback, paper_parameters
from ..plant import Plant, as_plant
from ..road import Road
from .generic import LinearLoop, run_loop
from .guards import DIVERGENCE_FACTOR, check_grid, check_run_memory, divergence_bound
from .discretisation import _HERMITE_BASES, HOLDS, Discretisation, discretise
from .inputs import _NO_LAW, _REST, ForceLaw, History, _numeric_derivative, check_step
from .kernel_unrolled import LoopScalars, RunFlags
from .one_channel import _DOF, _N, OneChannelSpace, serves_one_channel
from .kernels import (_N_ROWS, _ROW_C, _ROW_CA, _ROW_CAA, _ROW_D0, _ROW_D1, _ROW_FOLD, _ROW_G0, _ROW_G1, _ROW_K,
                      _ROW_KA, _ROW_V, PARALLEL_PARTICLES, _kernel)
from .result import SimulationResult

__all__ = ["Simulator", "simulate_one_channel", "serves_one_channel", "OneChannelSpace", "DIVERGENCE_FACTOR",
           "KERNELS"]


#: The compiled loops a :class:`Simulator` can run (see ``docs/simulation.md``).
KERNELS = ("auto", "generic", "paper")


@dataclass(frozen=True, eq=False)
class _KernelData:
    """The packed matrices of one (model, force law, step, hold): see :func:`_particle_loop`."""

    rows: np.ndarray          # (_N_ROWS, 6)
    scalars: LoopScalars      # the divergence limit is set per run
    flags: tuple              # has_k, limited, dissipative, cubic (the first fields of RunFlags)
    out_c: np.ndarray
    out_d: np.ndarray
    out_f: np.ndarray
    a: np.ndarray             # the kernel's system matrix (state feedback folded in if linear)
    b: np.ndarray | None      # force column for the jump correction (None: no correction)
    gamma1: np.ndarray        # force columns of Gamma1, Gamma1_dot
    gamma1_dot: np.ndarray
    road_columns: tuple       # road columns of Gamma0, Gamma1, Gamma0_dot, Gamma1_dot

    @classmethod
    def build(cls, sim: "Simulator") -> "_KernelData":
        ss, a_kernel, folded = sim._system
        space = sim._space
        d = sim.discretisation
        law = sim.force_law
        k = np.zeros(_N) if folded else np.array(law.state_gain)
        ca = a_kernel.T @ ss.sensor
        rows = np.zeros((_N_ROWS, _N))
        rows[:_N] = d.Phi
        rows[_ROW_G0], rows[_ROW_G1] = d.Gamma0[:, 0], d.Gamma1[:, 0]
        rows[_ROW_D0], rows[_ROW_D1] = d.Gamma0_dot[:, 0], d.Gamma1_dot[:, 0]
        rows[_ROW_C] = ss.sensor
        rows[_ROW_CA] = ca                        # ydot = c (A X + B f + E r)
        rows[_ROW_K] = k
        rows[_ROW_KA] = a_kernel.T @ k
        rows[_ROW_V] = np.concatenate([space.velocity, np.zeros(_DOF)])
        rows[_ROW_FOLD] = law.state_gain if folded else 0.0
        rows[_ROW_CAA] = a_kernel.T @ ca          # yddot = c A (A X + B f + E r) + c B fdot + c E rdot
        limit = law.force_limit
        scalars = LoopScalars(*(float(v) for v in (ss.sensor @ ss.B, ss.sensor @ ss.E, k @ ss.B, k @ ss.E,
                                                   -limit, limit, math.inf, ca @ ss.B, ca @ ss.E, law.road_gain)))
        out_rows = [ss.output_index(name) for name in sim.outputs]
        column = [np.ascontiguousarray(m[:, j]) for j in (0, 1)
                  for m in (d.Gamma0, d.Gamma1, d.Gamma0_dot, d.Gamma1_dot)]
        return cls(
            rows=rows, scalars=scalars,
            flags=(bool(np.any(k != 0)), bool(limit != math.inf), bool(law.dissipative_only), sim.hold == "cubic"),
            out_c=np.ascontiguousarray(ss.C[out_rows].reshape(len(out_rows), _N)),
            out_d=np.ascontiguousarray(ss.D[out_rows]), out_f=np.ascontiguousarray(ss.F[out_rows]),
            a=np.ascontiguousarray(d.A),
            b=np.ascontiguousarray(ss.B),
            gamma1=column[1], gamma1_dot=column[3], road_columns=tuple(column[4:]))


_KERNEL_DATA: dict[tuple, _KernelData] = {}


def _prepare_from(data: _KernelData, tau: np.ndarray, gains: np.ndarray, dt: float, hold: str):
    p = tau.shape[0]
    lags = np.empty(p, dtype=np.int64)
    w = np.empty((p, 6))
    v = np.empty((p, 6))
    jumps = np.empty((p, 3, _N))
    correct = data.b is not None
    _kernel("prepare")(tau, gains, float(dt), _HERMITE_BASES[hold], data.a,
                       data.b if correct else data.gamma1, data.gamma1, data.gamma1_dot, correct,
                       lags, w, v, jumps)
    return lags, w, v, jumps


@dataclass(frozen=True, eq=False)
class Simulator:
    """A prepared simulation: vehicle, road, grid, hold and force law; :meth:`run` takes the swarm.

    Everything that does not depend on ``(g, tau)`` (the hold matrices, the road samples
    and their contribution to every step) is computed once, so that an optimiser can call
    :meth:`run` once per iteration with all its particles.

    Parameters
    ----------
    model : Plant or adapter carrying one (a ``VehicleModel``)
        Vehicle, sensor and actuator: one channel on six states and one contact
        (:func:`serves_one_channel`); its channel's gain and delay are the defaults of
        :meth:`run`.
    road : Road
        Road input.
    duration : float
        Simulated time, s (rounded up to a whole number of steps).
    dt : float
        Step, s (default 1e-3). It must resolve the road, ``omega_max * dt <= 1``
        (:data:`RESOLUTION`, :func:`check_step`; for a bump or a measured profile
        ``omega_max`` is the band of 99 % of its velocity's variance).
    history : History, optional
        State for ``t <= 0``. Default: rest -- except on a measured profile
        (:class:`~tdsuspension.road.ProfileRoad`), whose height is measured from an
        arbitrary datum: there the vehicle starts at rest in static equilibrium on the
        profile's height at t = 0, ``x_r(0)`` (its first sample unless it has samples
        before t = 0; :meth:`History.equilibrium`), not with a step from 0 to ``x_r(0)``.
        Pass :meth:`History.rest` for the step.
    force_law : ForceLaw, optional
        Instantaneous state feedback and limiter (default: the pure delayed feedback).
    save_every : int
        Keep every `save_every`-th node (default 1: all).
    divergence_limit : float, optional
        The safety net's bound on every state component, m or m/s; default
        :data:`DIVERGENCE_FACTOR` times the largest of ``|x_r|``, ``|xdot_r|`` and the
        history's states (see the module docstring).
    outputs : sequence of str, optional
        Outputs to compute from the states (default all of the plant's).
    hold : {"linear", "cubic"}
        Input hold on each step (see the module docstring): ``"linear"`` (default) is the
        paper's linear function equivalent excitation, global error ``O(dt^2)``;
        ``"cubic"`` holds the inputs as cubic Hermite polynomials of their values and
        rates, global error ``O(dt^4)``, and reaches the same accuracy with steps about
        ten times longer.
    keep_states : bool
        Store the state histories in :attr:`SimulationResult.states` (default True).
        False leaves ``states`` as ``None``: an optimiser that only needs the outputs
        saves the memory traffic of six values per sample and particle.
    check_stability : bool
        Check every particle's closed loop before simulating it (default True; see the
        module docstring): a loop the analysis finds unstable is not simulated. False
        skips the check (a caller that has screened the swarm with the same test).
    kernel : {"auto", "generic", "paper"}
        The compiled loop (:data:`KERNELS`): ``"generic"`` runs the kernel of
        the generic engine (particles in SIMD lanes) on every run: any delay, a limiter
        with a state feedback or road feed-forward, a dissipative-only device; ``"paper"``
        the paper's hand-unrolled 6-state kernel; ``"auto"`` (default) the faster of the two
        for each particle (``benchmarks/bench_generic.py``): the generic kernel where the
        force is explicit, the paper's where it depends on the new state (a delay shorter
        than ``dt``, a feedback inside the limiter, a dissipative-only device). Both give the
        same numbers to 1e-12.
    """

    model: object
    road: Road
    duration: float
    dt: float = 1e-3
    history: History | None = None
    force_law: ForceLaw = field(default_factory=ForceLaw)
    save_every: int = 1
    divergence_limit: float | None = None
    outputs: tuple[str, ...] | None = None
    hold: str = "linear"
    keep_states: bool = True
    check_stability: bool = True
    kernel: str = "auto"

    def __post_init__(self) -> None:
        plant = as_plant(self.model, argument="model")
        object.__setattr__(self, "_plant", plant)
        object.__setattr__(self, "_space", OneChannelSpace.from_plant(plant))
        if not isinstance(self.road, Road):
            raise ParameterError(f"road = {self.road!r} is not allowed: must be a Road")
        if not isinstance(self.force_law, ForceLaw):
            raise ParameterError("force_law is not allowed: must be a ForceLaw")
        object.__setattr__(self, "_start_offset", 0.0)
        if self.history is None:
            from ..road import ProfileRoad

            start = float(self.road.displacement(0.0)) if isinstance(self.road, ProfileRoad) else 0.0
            if start == 0.0:
                object.__setattr__(self, "history", _REST)
            elif self.force_law.is_linear:
                # every particle from its own equilibrium, by linearity: the run sees the
                # profile minus x_r(0) from rest, and each particle's static state on
                # x_r(0) is added afterwards (see _static_states)
                object.__setattr__(self, "_start_offset", start)
                object.__setattr__(self, "history", _REST)
            else:
                # a limiter is not linear: the equilibrium of the model's own (g, tau)
                object.__setattr__(self, "history", History.equilibrium(plant, start, force_law=self.force_law))
        if not isinstance(self.history, History):
            raise ParameterError("history is not allowed: must be a History")
        check_choice("hold", self.hold, HOLDS)
        check_choice("kernel", self.kernel, KERNELS)
        dt, duration, _ = check_grid((self.road,), self.dt, self.duration)
        object.__setattr__(self, "dt", dt)
        object.__setattr__(self, "duration", duration)
        object.__setattr__(self, "save_every", check_real("save_every", self.save_every, integer=True, low=1))
        if self.divergence_limit is not None:
            object.__setattr__(self, "divergence_limit",
                               float(check_real("divergence_limit", self.divergence_limit, positive=True)))
        outputs = (self._space.output_names if self.outputs is None else
                   (self.outputs,) if isinstance(self.outputs, str) else tuple(self.outputs))
        for name in outputs:
            check_choice("output", name, self._space.output_names)
        object.__setattr__(self, "outputs", outputs)
        object.__setattr__(self, "keep_states", bool(self.keep_states))
        object.__setattr__(self, "check_stability", bool(self.check_stability))

    # ----------------------------------------------------------------- shared, computed once
    @cached_property
    def n_steps(self) -> int:
        return int(math.ceil(self.duration / self.dt - 1e-9))

    @cached_property
    def node_time(self) -> np.ndarray:
        return np.arange(self.n_steps + 1) * self.dt

    @cached_property
    def _system(self):
        ss = self._space
        k = self.force_law.state_gain
        folded = self.force_law.is_linear
        a = ss.A + np.outer(ss.B, k) if folded else ss.A
        return ss, a, folded

    @cached_property
    def discretisation(self) -> Discretisation:
        ss, a, _ = self._system
        return discretise(a, ss.B, ss.E, self.dt, hold=self.hold)

    @cached_property
    def _road_nodes(self) -> tuple[np.ndarray, np.ndarray | None]:
        """Road displacement and (cubic hold only) rate at the nodes.

        Sums of sinusoids: both exact, sampled by rotation (no sine per node); roads with
        a ``velocity`` method (the bump): exact; others (measured profiles): central
        differences of the displacement.
        """
        n = self.n_steps + 1
        rate = None
        if self.road.has_spectrum:
            lines = self.road.sinusoids()
            r = np.empty(n)
            rate = np.empty(n)
            _kernel("sinusoids")(lines.omega, lines.amplitude, lines.phase, self.dt, 256, r, rate)
        else:
            r = np.asarray(self.road.displacement(self.node_time), dtype=float)
            if self.hold == "cubic":
                velocity = getattr(self.road, "velocity", None)
                rate = np.asarray(velocity(self.node_time) if callable(velocity)
                                  else _numeric_derivative(self.road.displacement, self.node_time),
                                  dtype=float)
        for name, a in (("displacement", r), ("velocity", rate)):
            if a is not None and (a.shape != (n,) or not np.all(np.isfinite(a))):
                raise ParameterError(f"road is not allowed: its {name} must be finite at every node")
        if self._start_offset:
            r = r - self._start_offset         # the run's input: the road relative to x_r(0)
        return r, rate

    @property
    def road_samples(self) -> np.ndarray:
        """Road displacement ``x_r`` at the nodes, m, shape (n_steps + 1,)."""
        return self._road_nodes[0] + self._start_offset

    def _static_states(self, g: np.ndarray):
        """Each particle's static equilibrium on the road height ``x_r(0)`` (linear laws).

        Returns ``(X, f, Y)``: states (p, 6), total actuator forces (p,) and outputs
        (p, n_outputs) at rest, from :meth:`History.equilibrium`'s static equations
        ``(K - b (g d + k_d)^T) q = (k3 e_u + b k_r) x_r`` solved for every gain at once.
        """
        space, law, z0 = self._space, self.force_law, self._start_offset
        d = space.displacement_row
        b = space.velocity
        k_d = law.state_gain[_DOF:]
        rows = g[:, None] * d[None, :] + k_d[None, :]                       # (p, 3)
        stiffness = space.stiffness[None] - b[None, :, None] * rows[:, None, :]
        rhs = np.broadcast_to((space.road_vector + b * law.road_gain) * z0, (g.size, _DOF))
        try:
            q = np.linalg.solve(stiffness, rhs[..., None])[..., 0]
        except np.linalg.LinAlgError:
            raise ParameterError("a particle's static equilibrium on the profile's first sample is "
                                 "not allowed: its static stiffness is singular") from None
        x = np.concatenate([np.zeros((g.size, _DOF)), q], axis=1)
        f = np.einsum("pi,pi->p", rows, q) + law.road_gain * z0
        ss = space
        idx = [ss.output_index(name) for name in self.outputs]
        y = x @ ss.C[idx].T + f[:, None] * ss.D[idx][None, :] + ss.F[idx][None, :] * z0
        return x, f, y

    @cached_property
    def _road_term(self) -> np.ndarray:
        data = self._kernel_data
        r, rate = self._road_nodes
        cubic = self.hold == "cubic"
        term = np.empty((self.n_steps, _N))
        _kernel("road_term")(r, rate if cubic else r, *data.road_columns, cubic, term)
        return term

    def _generic_particles(self, gains: np.ndarray, lags: np.ndarray) -> np.ndarray:
        """Which particles the generic kernel runs (:data:`KERNELS`): all of them with
        ``"generic"`` (it runs every law and delay), none with ``"paper"``; with ``"auto"``
        those whose force is explicit (the generic kernel is the faster one there), the
        paper's kernel the others: a delay shorter than ``dt``, a feedback inside the
        limiter, a dissipative-only device (a per-lane implicit solve, about four times
        slower than the paper kernel's scalar step; ``benchmarks/bench_generic.py``)."""
        if self.kernel != "auto":
            return np.full(gains.shape, self.kernel == "generic")
        law = self.force_law
        coupled = law.dissipative_only or (not law.is_linear and (bool(np.any(law.state_gain))
                                                                  or law.road_gain != 0.0))
        if coupled:
            return np.zeros(gains.shape, dtype=bool)
        return ~((lags == 0) & (gains != 0.0))

    @cached_property
    def _generic_loop(self) -> LinearLoop:
        """The paper's loop for the generic kernel, the outputs and, last, the total
        actuator force. A linear law's state feedback and road feed-forward are folded into
        the matrices; with a limiter or a dissipative-only device they stay in the channel's
        force, which they pass through with the delayed part."""
        ss, a, folded = self._system
        law = self.force_law
        idx = [ss.output_index(name) for name in self.outputs]
        d = ss.D[idx]
        out_d = np.concatenate([d, [1.0]])[:, None]
        if not folded:
            out_c = np.vstack([ss.C[idx].reshape(len(idx), _N), np.zeros((1, _N))])
            out_e = np.concatenate([ss.F[idx], [0.0]])[:, None]
            velocity = np.concatenate([self._space.velocity, np.zeros(_DOF)])
            return LinearLoop(A=a, B=ss.B[:, None], E=ss.E[:, None], sensors=ss.sensor[None, :], out_c=out_c,
                              out_d=out_d, out_e=out_e, dt=self.dt, hold=self.hold,
                              feedback=law.state_gain[None, :], road_feedback=[[law.road_gain]],
                              device_velocity=velocity[None, :])
        k, k_r = law.state_gain, law.road_gain
        out_c = np.vstack([ss.C[idx].reshape(len(idx), _N) + np.outer(d, k), k[None, :]])
        out_e = np.concatenate([ss.F[idx] + d * k_r, [k_r]])[:, None]
        return LinearLoop(A=a, B=ss.B[:, None], E=(ss.E + ss.B * k_r)[:, None], sensors=ss.sensor[None, :],
                          out_c=out_c, out_d=out_d, out_e=out_e, dt=self.dt, hold=self.hold)

    @cached_property
    def _generic_road(self):
        """The road's part of every step, of the measured signal's rates and of the outputs."""
        loop = self._generic_loop
        r, rate = self._road_nodes
        u = r[:, None]
        u_rate = None if rate is None else rate[:, None]
        return (loop.road_term(u, u_rate), loop.signal_road_parts(u, u_rate, None),
                np.ascontiguousarray(u @ loop.out_e.T), loop.feedback_road_parts(u, u_rate))

    @cached_property
    def _kernel_data(self) -> "_KernelData":
        """What the kernel needs besides the road and the particles (cached like the
        discretisation: a function of the model, the force law, the step and the hold)."""
        law = self.force_law
        key = (self._space.key, law.state_gain.tobytes(),
               law.force_limit, law.dissipative_only, law.road_gain, self.dt, self.hold, self.outputs)
        data = _KERNEL_DATA.get(key)
        if data is None:
            data = _KernelData.build(self)
            if len(_KERNEL_DATA) > 256:
                _KERNEL_DATA.clear()
            _KERNEL_DATA[key] = data
        return data

    # ----------------------------------------------------------------- the swarm
    @cached_property
    def _road_scale(self) -> float:
        """Largest ``|x_r|`` and ``|xdot_r|`` at the nodes (m, m/s): the input's size."""
        r, rate = self._road_nodes
        if rate is None:
            rate = np.diff(r) / self.dt if r.size > 1 else np.zeros(1)
        return float(max(np.max(np.abs(r)), np.max(np.abs(rate)) if rate.size else 0.0))

    def _check_memory(self, particles: int, tau_max: float) -> None:
        """Refuse a run whose arrays would exceed :data:`~tdsuspension.limits.MAX_SIMULATION_BYTES`."""
        check_run_memory(particles=particles, n_save=self.n_steps // self.save_every + 1,
                         values_per_sample=6 * self.keep_states + len(self.outputs) + 1,
                         n_nodes=self.n_steps + 1, values_per_node=10, signals=1, tau_max=tau_max,
                         duration=self.duration, dt=self.dt)

    def stability(self, g, tau):
        """The closed-loop stability of the particles, as the run checks it.

        Returns
        -------
        LoopStability or None
            For a linear force law (no limiter): for an adapter carrying the paper's model
            (recognised by structure, :func:`~tdsuspension.models.paper.paper_parameters`)
            the paper's swarm check :func:`tdsuspension.stability.loop_stability`, for a
            plant the plant screen :func:`tdsuspension.stability.screen_loops` (the generic
            engine's verdicts and methods); None where the analysis does not apply (a
            limiter) or ``check_stability`` is False.
        """
        if not self.check_stability or not self.force_law.is_linear:
            return None
        from ..stability.closed_loop import LoopStability, loop_stability

        plant = self._plant
        parameters = None if isinstance(self.model, Plant) else paper_parameters(plant)
        if parameters is not None:
            sensor, actuator = paper_feedback(plant)
            return loop_stability(parameters, g, tau, sensor=sensor, actuator=actuator,
                                  state_gain=self.force_law.state_gain)
        from ..stability.screen import screen_loops

        g = np.atleast_1d(np.asarray(g, dtype=float)).ravel()
        tau = np.atleast_1d(np.asarray(tau, dtype=float)).ravel()
        g, tau = (np.array(v) for v in np.broadcast_arrays(g, tau))
        k = np.zeros((len(plant.actuator_names), _N))
        k[plant.actuator_names.index(plant.channels[0].actuator)] = self.force_law.state_gain
        screen = screen_loops(plant, g[:, None], tau[:, None], state_gain=k if np.any(k) else None)
        p = g.size
        return LoopStability(g=g, tau=tau, checked=np.ones(p, dtype=bool), stable=np.array(screen.stable),
                             unstable_roots=np.full(p, -1, dtype=np.int64), method=tuple(screen.method))

    def run(self, g=None, tau=None, *, names: tuple[str, str] = ("g", "tau")) -> SimulationResult:
        """Simulate every particle ``(g[i], tau[i])`` whose closed loop is not found unstable.

        Parameters
        ----------
        g : float or array_like, shape (p,), optional
            Feedback gains (default: the model's), broadcast against `tau`.
        tau : float or array_like, shape (p,), optional
            Delays, s, >= 0 (default: the model's).
        names : (str, str)
            How the caller spelled the gains and delays (for the messages).

        Returns
        -------
        SimulationResult
            Arrays have a leading particle axis even for a single pair. Particles the
            stability analysis refuses are not simulated (``simulated`` False, samples
            zero; see the module docstring).

        Raises
        ------
        ParameterError
            For non-finite gains, negative delays or shapes that do not broadcast.
        """
        space = self._space
        g_name, tau_name = names
        g = np.atleast_1d(check_gain(g_name, np.atleast_1d(space.gain if g is None else g))).astype(float)
        tau = np.atleast_1d(check_delay(tau_name, np.atleast_1d(space.delay if tau is None else tau))).astype(float)
        if g.ndim != 1 or tau.ndim != 1:
            raise ParameterError(f"{g_name} and {tau_name} are not allowed as multi-dimensional arrays: must be 1-D")
        if g.size != tau.size:
            if g.size != 1 and tau.size != 1:
                raise ParameterError(
                    f"{g_name} has {g.size} and {tau_name} {tau.size} values, which is not allowed: "
                    "they must have the same length (or one of them length 1)"
                )
            g, tau = np.broadcast_arrays(g, tau)
        g = np.ascontiguousarray(g, dtype=float)
        tau = np.ascontiguousarray(tau, dtype=float)
        n_particles = g.size
        self._check_memory(n_particles, 0.0)     # before the stability analysis (the delays' part below)
        check = self.stability(g, tau)
        run = np.ones(n_particles, dtype=bool) if check is None else ~check.refused
        chosen = np.flatnonzero(run)
        everyone = chosen.size == n_particles
        g_run = g if everyone else np.ascontiguousarray(g[chosen])
        tau_run = tau if everyone else np.ascontiguousarray(tau[chosen])
        dt = self.dt
        ss = space
        data = self._kernel_data
        self._check_memory(n_particles, float(tau_run.max()) if chosen.size else 0.0)
        lags, weights, rates, jumps = _prepare_from(data, tau_run, g_run, dt, self.hold)
        offset = int(lags.max()) + 1 if chosen.size else 1

        # history nodes -offset .. 0 (the last: left limits at t = 0); only the measured
        # signal and its rates are kept
        y_hist = np.zeros((3, offset + 1))
        scale = self._road_scale
        if self.history.is_rest:
            x0 = np.zeros(_N)
        else:
            t_hist = -dt * np.arange(offset, -1, -1, dtype=float)
            x_hist, xd_hist = self.history.sample(t_hist)
            y_hist[0] = x_hist @ ss.sensor
            y_hist[1] = xd_hist @ ss.sensor
            if self.hold == "cubic":
                y_hist[2] = self.history.second_derivative(t_hist) @ ss.sensor
            x0 = self.history.initial_state()
            scale = max(scale, float(np.max(np.abs(x_hist))), float(np.max(np.abs(xd_hist))),
                        float(np.max(np.abs(x0))))
        limit = divergence_bound(self.divergence_limit, scale)
        scalars = data.scalars._replace(limit=float(limit))
        ring = np.zeros((3, 1 << int(offset + 1).bit_length()))   # length 2^k >= offset + 2

        n_save = self.n_steps // self.save_every + 1
        n_run = chosen.size
        states = np.zeros((n_run, n_save if self.keep_states else 0, _N))
        forces = np.zeros((n_run, n_save))
        diverged = np.full(n_run, -1, dtype=np.int64)
        n_out = data.out_c.shape[0]
        out = np.zeros((n_run, n_out, n_save))
        scratch = np.empty((_N, n_save if n_out else 0))
        flags = RunFlags(*data.flags, int(offset), int(self.save_every), bool(self.keep_states), n_out > 0)
        r, rate = self._road_nodes
        generic = self._generic_particles(g_run, lags) if n_run else np.zeros(0, dtype=bool)
        paper = ~generic
        if paper.any():
            pick = np.flatnonzero(paper)
            sub = (lambda a: a) if paper.all() else (lambda a: np.ascontiguousarray(a[pick]))  # noqa: E731
            st, fo, dv, ou = (sub(states), sub(forces), sub(diverged), sub(out))
            kernel = _kernel("parallel_batch" if pick.size >= PARALLEL_PARTICLES else "batch")
            kernel(data.rows, scalars, flags, self._road_term, r, r if rate is None else rate,
                   sub(g_run), sub(lags), sub(weights), sub(rates), sub(jumps), y_hist, ring, x0, st, scratch,
                   fo, dv, data.out_c, data.out_d, data.out_f, ou)
            states[pick], forces[pick], diverged[pick], out[pick] = st, fo, dv, ou
        if generic.any():
            pick = np.flatnonzero(generic)
            res = run_loop(self._generic_loop, gains=g_run[pick][None, :], delays=tau_run[pick][None, :],
                           road_term=self._generic_road[0], signal_road=self._generic_road[1],
                           out_road=self._generic_road[2], limit=limit,
                           force_limits=[self.force_law.force_limit],
                           dissipative=[self.force_law.dissipative_only], feedback_road=self._generic_road[3],
                           history=y_hist[None, :, -(int(lags[pick].max()) + 2):],
                           x_init=x0, save_every=self.save_every, keep_states=self.keep_states)
            out[pick] = res.outputs[:, :n_out]
            forces[pick] = res.outputs[:, n_out]
            diverged[pick] = res.diverged
            if self.keep_states:
                states[pick] = res.states
        if not everyone:     # the refused particles stay at zero, never simulated
            full = lambda a, fill=0: np.full((n_particles,) + a.shape[1:], fill, dtype=a.dtype)  # noqa: E731
            states_all, forces_all, out_all = full(states), full(forces), full(out)
            diverged_all = full(diverged, -1)
            states_all[chosen], forces_all[chosen], out_all[chosen] = states, forces, out
            diverged_all[chosen] = diverged
            states, forces, out, diverged = states_all, forces_all, out_all, diverged_all

        is_div = diverged >= 0
        node_of_sample = np.arange(n_save) * self.save_every
        valid = np.where(is_div, np.searchsorted(node_of_sample, np.where(is_div, diverged, 0)), n_save)
        valid = np.where(run, valid, 0)
        if self._start_offset:      # add each particle's static state on x_r(0) (linearity)
            x_eq, f_eq, y_eq = self._static_states(g)
            computed = np.arange(n_save)[None, :] < valid[:, None]           # (p, n_save)
            if self.keep_states:
                states += computed[..., None] * x_eq[:, None, :]
            forces += computed * f_eq[:, None]
            out += computed[:, None, :] * y_eq[:, :, None]
        time = node_of_sample * dt
        road = self.road_samples[node_of_sample]
        # outputs were formed in the loop, Y = C X + D f + F x_r (samples after a divergence
        # stay exactly zero)
        outputs = {name: out[:, k, :] for k, name in enumerate(self.outputs)}
        return SimulationResult(
            time=time, gains=g[:, None], delays=tau[:, None], channels=space.channel_names,
            states=states if self.keep_states else None, state_names=space.state_names,
            actuator_force=forces, road=road, outputs=outputs,
            diverged_at=np.where(is_div, diverged * dt, np.inf), valid_samples=valid.astype(np.int64),
            dt=dt, save_every=self.save_every, model=self.model, road_input=self.road,
            force_law=self.force_law, hold=self.hold, simulated=run,
            stability_checked=np.zeros(n_particles, dtype=bool) if check is None else check.checked,
            asymptotically_stable=np.zeros(n_particles, dtype=bool) if check is None else check.stable,
            unstable_roots=np.full(n_particles, -1, dtype=np.int64) if check is None else check.unstable_roots,
            divergence_limit=float(limit), contact_delays=np.zeros(1),
            stability_method=tuple(check.method) if check is not None and isinstance(self.model, Plant) else (),
        )


def simulate_one_channel(model, road: Road, *, duration: float, dt: float = 1e-3, g=None,
                         tau=None, history: History | None = None, force_law: ForceLaw | None = None,
                         save_every: int = 1, divergence_limit: float | None = None,
                         outputs: Sequence[str] | None = None, hold: str = "linear",
                         keep_states: bool = True, check_stability: bool = True,
                         kernel: str = "auto", names: tuple[str, str] = ("g", "tau")) -> SimulationResult:
    """The one-channel engine of :func:`~tdsuspension.simulation.simulate`: one or many ``(g, tau)`` pairs.

    Parameters
    ----------
    model : Plant or adapter carrying one (a ``VehicleModel``)
        Vehicle, sensor and actuator (:func:`serves_one_channel`); its channel's gain and
        delay are the defaults.
    road : Road
        Road input ``x_r(t)``.
    duration : float
        Simulated time, s.
    dt : float
        Step, s (default 1e-3).
    g, tau : float or array_like, shape (p,), optional
        Gains and delays of the swarm (broadcast against each other).
    history : History, optional
        State before t = 0 (default rest; on a measured profile the static equilibrium on
        its first sample, see :class:`Simulator`).
    force_law : ForceLaw, optional
        Instantaneous state feedback and limiter (default none).
    save_every : int
        Keep every `save_every`-th node.
    divergence_limit : float, optional
        The safety net's bound on each state component, m or m/s (default: relative to
        the input, see the module docstring).
    outputs : sequence of str, optional
        Outputs to compute (default all of the plant's).
    hold : {"linear", "cubic"}
        Input hold: the paper's linear one (default, error ``O(dt^2)``) or the cubic
        Hermite one (error ``O(dt^4)``); see the module docstring.
    keep_states : bool
        Store the state histories (default True; False leaves ``states`` as ``None``).
    check_stability : bool
        Check each particle's closed loop first and simulate only those the analysis does
        not find unstable (default True; see the module docstring).
    kernel : {"auto", "generic", "paper"}
        The compiled loop (see :class:`Simulator`).

    Returns
    -------
    SimulationResult
    """
    sim = Simulator(model=model, road=road, duration=duration, dt=dt,
                    history=history,
                    force_law=_NO_LAW if force_law is None else force_law,
                    save_every=save_every, divergence_limit=divergence_limit,
                    outputs=None if outputs is None else tuple(outputs),
                    hold=hold, keep_states=keep_states, check_stability=check_stability,
                    kernel=kernel)
    return sim.run(g, tau, names=names)
