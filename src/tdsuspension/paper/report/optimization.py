"""Report stage 4: the choice of (g, tau) by the paper's adaptive PSO (Section 4, Figure 5).

For the harmonic and the random road: the paper's search (adaptive PSO, 40 particles,
100 iterations, time-domain evaluator) and, as a cross-check, the same search on the
exact spectral evaluator; both optima and the paper's point evaluated on both
objectives; a survey of the spectral search over several seeds (the landscape is
multimodal); on the harmonic road the delayed-resonator family. Our optimum of each road
(the better of the two searches on the paper's time-domain objective) is put in
``ctx.shared["our_optima"]`` for the stability stage and ``ctx.shared["optima"]`` for
the comparison stage.
"""

from __future__ import annotations

import math

import numpy as np

from ..vehicle import VehicleModel
from ...optimize import delayed_resonator, make_evaluator, optimize
from ...optimize.evaluation import Evaluator, paper_objective
from ...optimize.measurement import SpectralMeasurement, TimeMeasurement
from ...optimize.space import DesignSpace
from ...plant import as_plant
from .document import Section, Table
from .stages import _fmt

__all__ = ["stage_optimization", "ROADS", "transient_end", "window_decomposition", "TRANSIENT_FREE_CONSTANTS"]

def _optimize(scenario, model: VehicleModel, **options):
    """:func:`~tdsuspension.optimize.optimize` of the ``(g, tau)`` of the paper's model on its
    objective (Eq. 15-19), the paper's reported optimum evaluated beside (``paper``)."""
    optimum = getattr(scenario, "paper_optimum", None)
    return optimize(model, road=scenario, objective=paper_objective(model),
                    reference=None if optimum is None else np.asarray(optimum, dtype=float),
                    reference_label="paper", **options)


def _evaluator(scenario, model: VehicleModel, **options):
    """The evaluator of the ``(g, tau)`` of the paper's model on a scenario, its objective."""
    return make_evaluator(model, scenario, objective=paper_objective(model), **options)


def _measured(model: VehicleModel, measurement):
    """The evaluator of the ``(g, tau)`` of the paper's model with its objective and `measurement`."""
    return Evaluator(space=DesignSpace.feedback(as_plant(model)), measurement=measurement,
                     objective=paper_objective(model))


#: The two roads of the paper, (scenario, short label).
ROADS = (("paper-harmonic", "harmonic"), ("paper-random", "random"))

#: Smallest delay of "our optimum" used in the comparisons, s. The objective on the random
#: road prefers tau -> 0 (no delay at all, a mere stiffness change); the comparisons are
#: about a delayed feedback, so that limit is reported in the text, not used as "ours".
MIN_DELAY = 0.01

#: Time-domain J values within this relative distance of the best count as ties: the
#: O(dt^2) step error of the 1 ms evaluator is of that size (measured in the report at
#: the paper's harmonic optimum). Ties are broken by the larger decay rate.
TIE_TOLERANCE = 1e-5

#: Length (s) and sample step (s) of the long window of the steady state in the table "why
#: the time-domain J and the spectral J differ": long against the lines' beats (29 s).
LONG_WINDOW, LONG_WINDOW_STEP = 1000.0, 0.02

#: The spectrum of the spectral cross-check: the lines of the very road the time-domain
#: evaluator simulates, so the two evaluators differ by the window and the transient alone.
CROSS_CHECK_SPECTRUM = "lines"


def _decay_rate(model: VehicleModel, g: float, tau: float) -> float:
    from ...stability import rightmost_roots

    return -float(rightmost_roots(model.with_feedback(g=g, tau=tau)).rightmost.real)


def _choose(candidates: list[tuple], model: VehicleModel) -> tuple[tuple, list[dict]]:
    """Our optimum: tau >= MIN_DELAY, lowest time-domain J, ties by the decay rate."""
    delayed = [c for c in candidates if c[2] >= MIN_DELAY]
    if not delayed:
        return None, []
    j_best = min(c[3] for c in delayed)
    tied = [c for c in delayed if c[3] <= j_best * (1 + TIE_TOLERANCE)]
    rated = [(c, _decay_rate(model, c[1], c[2])) for c in tied]
    best = max(rated, key=lambda cr: (cr[1], -cr[0][3]))[0]
    return best, [{"label": c[0], "g": c[1], "tau": c[2], "objective_time": c[3],
                   "decay_rate": rate} for c, rate in rated]


def _step_error(scenario, model: VehicleModel, g: float, tau: float) -> list[dict]:
    """Body-acceleration RMS over the scenario's window at (g, tau) for three steps: at an
    exact resonator it is pure step error and scales as dt^2."""
    from ...metrics import ride_metrics
    from ...simulation import simulate

    model = model.with_feedback(g=g, tau=tau)
    out = []
    for dt in (2e-3, 1e-3, 5e-4):
        result = simulate(model, scenario.road, duration=scenario.duration, dt=dt, keep_states=False)
        rms = ride_metrics(result, settle=scenario.settle).rms["body_acceleration"][0]
        out.append({"dt": dt, "body_acceleration_rms": float(rms)})
    return out


#: Time constants of the slowest root after which the decomposition's transient-free window
#: starts: twice the simulator's note (:data:`~tdsuspension.scenarios.TRANSIENT_TIME_CONSTANTS`),
#: so the transient left, e^-10 of its start, is below the 1 ms step error in J.
TRANSIENT_FREE_CONSTANTS = 10.0


def transient_end(model: VehicleModel, g: float, tau: float, *, constants: float | None = None) -> float:
    """When the start-up transient from rest has decayed, s: the later of the loop's (the
    delay plus `constants` time constants of its slowest root; default
    :data:`~tdsuspension.scenarios.TRANSIENT_TIME_CONSTANTS`, as the simulator's note) and
    the passive reference's (its time constants alone)."""
    from ...scenarios import TRANSIENT_TIME_CONSTANTS

    constants = TRANSIENT_TIME_CONSTANTS if constants is None else float(constants)
    loop = tau + constants / _decay_rate(model, g, tau)
    passive = constants / _decay_rate(model, 0.0, 0.0)
    return max(loop, passive)


def window_decomposition(scenario, model: VehicleModel, points: list[tuple[str, float, float]]) -> dict:
    """Why the time-domain J and the spectral J of a random road differ, point by point.

    J of each point on six definitions, each one step from the last: the time domain over
    the scenario's window (the paper's settings, from rest); the exact steady state to the
    road's lines on the same samples (the difference: the transient still alive after the
    settle time, and the step error); the time domain over a window of the same length
    starting past every point's start-up transient (:func:`transient_end` with
    :data:`TRANSIENT_FREE_CONSTANTS`); the exact steady
    state on those samples (the difference: the step error alone); the stationary steady
    state to the lines (the difference: the finite window, over which the lines' beats do
    not average out); the stationary response to the road's continuous spectrum (the
    difference: the lines, a midpoint rule of the PSD integral).
    """
    g = np.array([p[1] for p in points], dtype=float)
    tau = np.array([p[2] for p in points], dtype=float)
    length = scenario.duration - scenario.settle
    ends = [transient_end(model, gi, ti) for gi, ti in zip(g, tau)]
    free = [transient_end(model, gi, ti, constants=TRANSIENT_FREE_CONSTANTS) for gi, ti in zip(g, tau)]
    # whole tenths of a second past the latest transient: the window starts on a sample
    settle = math.ceil(max(free) * 10.0) / 10.0
    dt = scenario.dt
    road = scenario.road

    def spectral(**options):
        measurement = SpectralMeasurement(road=road, spectrum=options["spectrum"],
                                          window_samples=options.get("window"))
        return _measured(model, measurement).evaluate(g, tau).objective

    def timed(start):
        measurement = TimeMeasurement(road=road, duration=start + length, settle=start, dt=dt)
        return _measured(model, measurement).evaluate(g, tau).objective

    rows = [
        ("time domain, the paper's window (from rest, transient included)",
         f"[{scenario.settle:g}, {scenario.duration:g}] s", timed(scenario.settle)),
        ("exact steady state to the lines, same samples",
         f"[{scenario.settle:g}, {scenario.duration:g}] s",
         spectral(window=(scenario.settle, scenario.duration, dt), spectrum="lines")),
        ("time domain, past the start-up transient",
         f"[{settle:g}, {settle + length:g}] s", timed(settle)),
        ("exact steady state to the lines, same samples",
         f"[{settle:g}, {settle + length:g}] s", spectral(window=(settle, settle + length, dt), spectrum="lines")),
        ("exact steady state to the lines, a long window",
         f"[{settle:g}, {settle + LONG_WINDOW:g}] s, every {LONG_WINDOW_STEP * 1e3:g} ms",
         spectral(window=(settle, settle + LONG_WINDOW, LONG_WINDOW_STEP), spectrum="lines")),
        ("stationary, the road's lines (spectrum = lines)", "t -> infinity", spectral(spectrum="lines")),
        ("stationary, the road's continuous spectrum (spectrum = continuous)", "t -> infinity",
         spectral(spectrum="continuous")),
    ]
    return {"points": [{"label": p[0], "g": float(p[1]), "tau": float(p[2]), "transient_end": float(e),
                        "transient_free": float(f)} for p, e, f in zip(points, ends, free)],
            "transient_free_constants": TRANSIENT_FREE_CONSTANTS,
            "dt": dt, "window_length": length, "transient_free_settle": settle,
            "lines": int(road.sinusoids().omega.size),
            "rows": [{"definition": d, "window": w, "objective": [float(v) for v in values]}
                     for d, w, values in rows]}


def _decomposition_table(found: dict) -> Table:
    points = found["points"]
    rows = [[r["definition"], r["window"], *(_j(v) for v in r["objective"])] for r in found["rows"]]
    j = np.array([r["objective"] for r in found["rows"]])
    parts = {"the transient still alive after the paper's settle time (and the step error)": j[0] - j[1],
             "the step error alone (transient-free window)": j[2] - j[3],
             f"the finite window ({found['window_length']:g} s of lines whose beats last longer, against "
             f"{LONG_WINDOW:g} s)": j[3] - j[4],
             f"what is left of the window at {LONG_WINDOW:g} s": j[4] - j[5],
             f"the {found['lines']} lines against the continuous spectrum": j[5] - j[6]}
    note = ("Each row is one step from the one above; what each step changes, J(row) - J(next row) per point ("
            + "; ".join(p["label"] for p in points) + "): "
            + "; ".join(f"{name}: " + ", ".join(f"{v:+.2e}" for v in values) for name, values in parts.items())
            + ". The paper's window starts inside the start-up transient (the delay plus five time constants of "
            "the loop's slowest root, and the passive reference's five, end at "
            + ", ".join(f"{p['transient_end']:.2g} s for {p['label']}" for p in points)
            + "). The transient-free window starts at "
            f"{found['transient_free_settle']:g} s, after {found['transient_free_constants']:g} time constants "
            "(" + ", ".join(f"{p['transient_free']:.3g} s for {p['label']}" for p in points)
            + f"); there the simulation and the exact steady state on the same samples differ by the O(dt^2) "
            f"step error of dt = {found['dt'] * 1e3:g} ms alone. Time domain and spectral J thus answer "
            "different questions: a finite window of one realisation from rest, and the long-time limit "
            "(of the realisation's lines, or of the road's spectrum). A J of one point on one definition "
            "is not comparable with another point's on the other (e.g. the time-domain J of our optimum "
            "against the spectral J of the paper's point).")
    return Table("Random road: why the time-domain J and the spectral J differ",
                 ["definition", "window", *(f"J, {p['label']}" for p in points)], rows, note=note)


def _point(evaluation, i: int) -> dict[str, object]:
    d = evaluation.to_dict(i)
    return {"objective": d["objective"], "feasible": d["feasible"], "violated": d["violated"],
            "ratios": d["ratios"], "rms": d["rms"],
            "max_suspension_deflection": d["max_suspension_deflection"],
            "max_tire_dynamic_load": d["max_tire_dynamic_load"]}


def _j(value) -> str:
    return "–" if value is None or not math.isfinite(value) else f"{value:.6f}"


#: The conditions of Eq. (19) as the tables print them (keys of optimize.CONSTRAINTS).
CONSTRAINT_TEXT = {
    "tau_positive": "tau > 0",
    "stable": "stable loop",
    "passenger_acceleration_below_passive": "s1 < s1,passive",
    "body_acceleration_below_passive": "s2 < s2,passive",
    "suspension_travel": "max|x_s - x_u| <= z_max",
    "tire_load": "max|k3 (x_u - x_r)| <= F",
}


def _feasible_text(p: dict) -> str:
    if p["feasible"]:
        return "yes"
    return "no, violates " + ", ".join(CONSTRAINT_TEXT.get(v, v) for v in p["violated"])


def _evaluate_points(scenario, model: VehicleModel, points: list[tuple[str, float, float]]) -> list[dict]:
    """Every point on both objectives (one batch each)."""
    g = np.array([p[1] for p in points])
    tau = np.array([p[2] for p in points])
    on_time = _evaluator(scenario, model, evaluator="time").evaluate(g, tau)
    on_spectral = _evaluator(scenario, model, evaluator="spectral", spectrum=CROSS_CHECK_SPECTRUM).evaluate(g, tau)
    return [{"label": label, "g": float(gi), "tau": float(ti), "time": _point(on_time, i),
             "spectral": _point(on_spectral, i)}
            for i, (label, gi, ti) in enumerate(points)], on_time.passive_rms, on_spectral.passive_rms


def _survey(scenario, ctx) -> list[dict]:
    """The spectral search from several seeds, each optimum also on the time objective."""
    s = ctx.settings
    runs = [_optimize(scenario, ctx.model, evaluator="spectral", particles=s.particles,
                      iterations=s.iterations, seed=ctx.seed + k, polish=False, spectrum=CROSS_CHECK_SPECTRUM)
            for k in range(s.spectral_seeds)]
    on_time = _evaluator(scenario, ctx.model, evaluator="time").evaluate(
        [r.g for r in runs], [r.tau for r in runs])
    return [{"seed": ctx.seed + k, "g": r.g, "tau": r.tau, "objective_spectral": r.objective,
             "objective_time": float(on_time.objective[k]), "feasible_time": bool(on_time.feasible[k])}
            for k, r in enumerate(runs)]


def _resonators(scenario, model: VehicleModel, bounds) -> dict:
    road = scenario.road
    fam = delayed_resonator(model, road.omega, tau_min=float(bounds[1][0]), tau_max=float(bounds[1][1]))
    points = [(f"resonator {j + 1} (g {'+' if g > 0 else '-'}R, branch {int(k)})", float(g), float(t))
              for j, (g, t, k) in enumerate(zip(fam.g, fam.tau, fam.branch))]
    evaluated, _, _ = _evaluate_points(scenario, model, points) if points else ([], None, None)
    from ...stability import analyze_stability

    for e in evaluated:
        a = analyze_stability(model.with_feedback(g=e["g"], tau=e["tau"]))
        e["classification"] = a.classification
        e["stable"] = bool(a.is_stable(e["tau"]))
        e["decay_rate"] = -float(a.spectrum.abscissa)
    return {**fam.to_dict(), "evaluations": evaluated}


def stage_optimization(ctx) -> Section:
    """Section 4: convergence (Figure 5), optima beside the paper's, J at the paper's points."""
    from ...plotting import plot_search_convergence

    s = ctx.settings
    model = ctx.model
    section = Section("Choosing the gain and the delay (Section 4, Figure 5)")
    results: dict[str, object] = {"roads": {}}
    our_optima, optima = [], {}
    first = None
    for name, label in ROADS:
        sc = ctx.scenario(name)
        time_run = _optimize(sc, model, evaluator="time", particles=s.particles,
                             iterations=s.iterations, seed=ctx.seed)
        spectral_run = _optimize(sc, model, evaluator="spectral", particles=s.particles,
                                 iterations=s.iterations, seed=ctx.seed, spectrum=CROSS_CHECK_SPECTRUM)
        first = first or time_run
        paper_g, paper_tau = sc.paper_optimum
        points, passive_time, passive_spectral = _evaluate_points(sc, model, [
            ("paper's optimum", paper_g, paper_tau),
            ("time-domain PSO alone (paper's algorithm)", *time_run.search.x),
            ("time-domain PSO + local polish", time_run.g, time_run.tau),
            ("spectral PSO + local polish (cross-check)", spectral_run.g, spectral_run.tau),
            ("paper's optimum, opposite force sign", -paper_g, paper_tau),
        ])
        flipped = points.pop()
        survey = _survey(sc, ctx)
        candidates = [(p["label"], p["g"], p["tau"], p["time"]["objective"], p["spectral"]["objective"])
                      for p in points[1:] if p["time"]["feasible"]]
        candidates += [(f"spectral PSO, seed {r['seed']}", r["g"], r["tau"], r["objective_time"],
                        r["objective_spectral"]) for r in survey if r["feasible_time"]]
        best, ties = _choose(candidates, model)
        if best is None:   # nothing feasible with a delay (only conceivable in a reduced run)
            best = (points[2]["label"], time_run.g, time_run.tau, points[2]["time"]["objective"],
                    points[2]["spectral"]["objective"])
        lowest = min(candidates, key=lambda c: c[3]) if candidates else best
        ours = {"g": best[1], "tau": best[2], "source": best[0], "objective_time": best[3],
                "objective_spectral": best[4], "feasible": bool(ties), "ties": ties,
                "min_delay": MIN_DELAY, "tie_tolerance": TIE_TOLERANCE,
                "lowest_any_delay": {"source": lowest[0], "g": lowest[1], "tau": lowest[2],
                                     "objective_time": lowest[3]}}
        our_optima.append((f"{label} (ours)", {"g": ours["g"], "tau": ours["tau"]}))
        optima[name] = ours
        road = {"scenario": sc.to_dict(), "time": time_run.to_dict(), "spectral": spectral_run.to_dict(),
                "points": points, "our_optimum": ours,
                "paper_optimum": {"g": paper_g, "tau": paper_tau, **{k: points[0][k] for k in ("time", "spectral")}},
                "paper_optimum_opposite_sign": flipped,
                "passive_rms": {"time": passive_time, "spectral": passive_spectral},
                "survey": survey}
        if name == "paper-harmonic":
            road["resonators"] = _resonators(sc, model, time_run.bounds)
            road["step_error_at_paper_optimum"] = _step_error(sc, model, paper_g, paper_tau)
        results["roads"][name] = road

        labels = ("time domain (paper's method)", "spectral (cross-check)")
        fig, _ = plot_search_convergence(
            list(zip(labels, (time_run, spectral_run))),
            paper=(paper_g, paper_tau, {labels[0]: points[0]["time"]["objective"],
                                        labels[1]: points[0]["spectral"]["objective"]}),
            title=f"{label} road: adaptive PSO, {s.particles} particles, {s.iterations} iterations, "
                  f"seed {ctx.seed}")
        letter = "a" if name == "paper-harmonic" else "b"
        section.add(ctx.figure(
            fig, f"figure5{letter}_convergence_{label}",
            f"Figure 5({letter}) reproduced, {label} road: (a) fitness J of Eq. (15) of the best particle "
            "(thick) and the mean of the feasible particles (thin), (b) gain and (c) delay of the best "
            "particle against the iteration, for the paper's time-domain evaluator and the exact spectral "
            "one (same seed). Dotted: the paper's optimum (g, tau) and its J on each objective, feasible "
            "or not."))
        section.add(Table(
            f"{label.capitalize()} road: optima and the paper's point on the same objectives",
            ["point", "g (N/m)", "tau (s)", "J, time domain", f"J, spectral ({CROSS_CHECK_SPECTRUM})",
             "feasible (time domain)"],
            [[p["label"], f"{p['g']:.2f}", f"{p['tau']:.6f}", _j(p["time"]["objective"]),
              _j(p["spectral"]["objective"]), _feasible_text(p["time"])] for p in points],
            note=f"Our optimum for the comparisons: {ours['source']} (among the feasible points of these "
                 f"searches and the seed survey below with tau >= {MIN_DELAY * 1e3:g} ms, the lowest "
                 f"time-domain J; values within {TIE_TOLERANCE:g} (relative) count as ties, broken by the "
                 "larger decay rate). 'Local polish': "
                 "bounded Nelder-Mead from the best point of each distinct basin the swarm visited "
                 "(tdsuspension.optimize.polish), a step beyond the paper's algorithm that only "
                 "refines its result. Time domain: RMS and peaks over "
                 f"[{sc.settle:g}, {sc.duration:g}] s of a run from rest; spectral: exact stationary "
                 f"steady state of the road's lines (spectrum = {CROSS_CHECK_SPECTRUM!r}, the very road the "
                 "time domain simulates)."))
        section.add(_road_text(name, road, time_run, spectral_run, model.parameters.k2))
        if name == "paper-harmonic":
            section.add(_resonator_table(road["resonators"], paper_g, paper_tau))
        else:
            road["why_time_and_spectral_differ"] = window_decomposition(
                sc, model, [("our optimum", ours["g"], ours["tau"]), ("the paper's point", paper_g, paper_tau)])
            section.add(_decomposition_table(road["why_time_and_spectral_differ"]))
        section.add(_survey_table(label, road["survey"], s.iterations))

    results["settings"] = {
        "method": first.method, "particles": s.particles, "iterations": s.iterations,
        "seed": ctx.seed, "options": first.search.options,
        "bounds": {"g": first.bounds[0].tolist(), "tau": first.bounds[1].tolist()},
        "time_evaluator": {"hold": "linear", "keep_states": False,
                           "window": {n: [ctx.scenario(n).settle, ctx.scenario(n).duration] for n, _ in ROADS},
                           "dt": {n: ctx.scenario(n).dt for n, _ in ROADS}},
        "spectral_cross_check_spectrum": CROSS_CHECK_SPECTRUM,
        "z_max": first.evaluation.z_max, "static_load": first.evaluation.static_load,
        "weights": first.evaluation.weights,
    }
    section.blocks[0:0] = [_intro(results["settings"])]
    ctx.results["optimization"] = results
    ctx.shared["our_optima"] = our_optima
    ctx.shared["optima"] = optima
    return section


def _intro(settings: dict) -> str:
    opts = settings["options"]
    inertia = opts.get("inertia", {})
    return (
        "The fitness is Eq. (15), J = 0.3 s1/s1p + 0.3 s2/s2p + 0.2 s3/s3p + 0.2 s4/s4p (RMS of "
        "passenger and body acceleration, suspension deflection and tyre load over the passive "
        "values on the same road and window); a particle is feasible when tau > 0, the loop is "
        "stable (exact test, before any simulation), s1 < s1p, s2 < s2p, max|x_s - x_u| <= "
        f"{settings['z_max']:g} m and max|k3 (x_u - x_r)| <= F = {settings['static_load']:.1f} N "
        f"(Eq. 19). The optimiser is the paper's: adaptive-inertia PSO (Eq. 20 with its sign "
        f"corrected, w in [{inertia.get('w_min', 0.6)}, {inertia.get('w_max', 0.9)}]), "
        f"l1 = l2 = {opts.get('c1', 1.49445)}, {settings['particles']} particles, "
        f"{settings['iterations']} iterations, seed {settings['seed']}, box g in "
        f"[{settings['bounds']['g'][0]:g}, {settings['bounds']['g'][1]:g}] N/m, tau in "
        f"[{settings['bounds']['tau'][0]:g}, {settings['bounds']['tau'][1]:g}] s. The "
        "time-domain evaluator (the paper's method) simulates the whole swarm in one batch with the "
        "linear (first-order) input hold, the paper's 'linear function equivalent excitation', at "
        f"dt = {', '.join(sorted({f'{v * 1e3:g} ms' for v in settings['time_evaluator']['dt'].values()}))}, "
        "keeping only the four outputs; the spectral evaluator gives the exact stationary steady state of the same "
        "sum-of-sinusoids road from the closed-loop transfer function and serves as a cross-check."
    )


def _nearest_resonator(road: dict, g: float, tau: float):
    evaluations = road.get("resonators", {}).get("evaluations", [])
    if not evaluations:
        return None
    return min(evaluations, key=lambda e: abs(e["tau"] - tau) / 0.01 + abs(e["g"] - g) / 100.0)


def _road_text(name: str, road: dict, time_run, spectral_run, k2: float) -> str:
    paper = road["paper_optimum"]
    ours = road["our_optimum"]
    if name == "paper-harmonic":
        j_paper, j_ours = paper["time"]["objective"], ours["objective_time"]
        rel = (j_ours - j_paper) / j_paper
        near = _nearest_resonator(road, ours["g"], ours["tau"])
        steps = road.get("step_error_at_paper_optimum", [])
        text = (
            f"Harmonic road: our optimum ({ours['source']}) is g = {ours['g']:.2f} N/m, tau = "
            f"{ours['tau']:.6f} s; the paper reports g = {paper['g']:.4f} N/m, tau = "
            f"{paper['tau']:.6f} s. On the same objective the paper's point has J = {j_paper:.7f} "
            f"(time domain) and ours J = {j_ours:.7f} ({100 * rel:+.4f} %). The paper's point is a "
            "delayed resonator (table below): in the steady state the body does not move at all, "
            "which is what the paper describes ('the vibration of the car body is completely "
            "eliminated'). ")
        if steps:
            text += (
                "A difference of this size is numerical, not a better design: at the paper's exact "
                "resonator the body-acceleration RMS left in the window is "
                + ", ".join(f"{e['body_acceleration_rms']:.2g} m/s^2 at dt = {e['dt'] * 1e3:g} ms" for e in steps)
                + ", i.e. the O(dt^2) step error of the time-domain evaluator; a point a few hundredths "
                "of a N/m away can cancel that error at one step and not at another. J values within "
                f"{TIE_TOLERANCE:g} (relative) are therefore treated as ties, and among tied points "
                "the one with the largest decay rate (the most robust) is taken. ")
        if near is not None:
            text += (f"Ours lies {abs(ours['g'] - near['g']):.3g} N/m and {abs(ours['tau'] - near['tau']):.3g} s "
                     f"from {near['label']}. ")
        return text + (
            "The resonators tie exactly in the steady state (spectral J); in the time domain they differ "
            "by the start-up transient still alive after the settle time (slower-decaying resonators, "
            "e.g. tau = 1.82 s, score up to 1e-3 worse) and by the step error, so which one a search "
            "returns depends on the seed.")
    from ..tables import PAPER_TABLES

    paper_imp = PAPER_TABLES["paper-random"]["delay_vs_passive_percent"]
    flipped = road["paper_optimum_opposite_sign"]["spectral"]["objective"]
    pt = paper["time"]
    worse = [k.replace("_", " ") for k, r in pt["ratios"].items() if r is not None and r > 1.0]
    text = (
        f"Random road: at the paper's point (g = {paper['g']:.1f} N/m, tau = {paper['tau']:.6f} s) "
        f"our model gives J = {_j(pt['objective'])} (time domain) and "
        f"{_j(paper['spectral']['objective'])} (spectral, {CROSS_CHECK_SPECTRUM})"
        f"{' -- above 1, i.e. worse than passive' if pt['objective'] is not None and pt['objective'] > 1 else ''}. ")
    if not pt["feasible"]:
        text += ("The point is infeasible: it violates "
                 f"{', '.join(CONSTRAINT_TEXT.get(v, v) for v in pt['violated'])}. ")
    if worse:
        text += f"RMS ratios to passive above 1: {', '.join(worse)}. "
    text += (
        f"The paper's Table 4 instead reports improvements of {paper_imp['passenger_acceleration']:.2f} % "
        f"(passenger) and {paper_imp['body_acceleration']:.2f} % (body) at this point. With the "
        f"opposite sign of the force the point gives J = {_j(flipped)} (spectral, {CROSS_CHECK_SPECTRUM})"
        f"{', also worse than passive' if flipped is not None and flipped > 1 else ''}. The paper states "
        "neither its road nor its simulation settings, so the cause cannot be pinned down; we tune "
        "nothing to make its numbers appear. "
        f"The paper's algorithm alone (time domain) ends at g = {time_run.search.x[0]:.1f} N/m, "
        f"tau = {time_run.search.x[1]:.4g} s (J = {_j(time_run.search.cost)}); after the local polish "
        f"at g = {time_run.g:.1f} N/m, tau = {time_run.tau:.4g} s (J = {_j(time_run.objective)}); the "
        f"spectral search + polish at g = {spectral_run.g:.1f} N/m, tau = {spectral_run.tau:.4g} s. ")
    if ours["objective_time"] is not None and time_run.search.cost > ours["objective_time"] + 1e-3:
        text += ("With this seed the swarm alone stalls in a local minimum (it contracts within a few "
                 "iterations, Figure 5b); the polish and the seed survey below find lower ones. ")
    low = ours["lowest_any_delay"]
    text += (f"Our optimum is the best point of all these searches with a real delay (tau >= "
             f"{MIN_DELAY * 1e3:g} ms) on the time-domain objective ({ours['source']}): g = {ours['g']:.1f} N/m, "
             f"tau = {ours['tau']:.4g} s, J = {_j(ours['objective_time'])}, "
             f"{100 * (1 - ours['objective_time']):.0f} % below the passive J = 1 -- far less than on the "
             "harmonic road: a delayed feedback can cancel the body motion at one frequency, not over a "
             "broadband road.")
    if low["tau"] < MIN_DELAY and low["objective_time"] < ours["objective_time"]:
        text += (f" Lower still is the limit tau -> 0 ({low['source']}: g = {low['g']:.1f} N/m, tau = "
                 f"{low['tau']:.3g} s, J = {_j(low['objective_time'])}), at the boundary of the feasible set "
                 "(Eq. 19 asks tau > 0): on this road the objective prefers no delay at all. Without "
                 "delay the law f = g x_u only changes the stiffness through which the body feels the "
                 f"wheel, from k2 to k2 - g = {k2 - low['g']:.0f} N/m (a softer "
                 "body-wheel coupling), so it is not used as 'ours' in the comparisons below.")
    return text


def _resonator_table(res: dict, paper_g: float, paper_tau: float) -> Table:
    rows = []
    for e in res["evaluations"]:
        rows.append([e["label"], f"{e['g']:.4f}", f"{e['tau']:.6f}", _j(e["time"]["objective"]),
                     _j(e["spectral"]["objective"]), e["classification"], f"{e['decay_rate']:.3f}"])
    closest = min(res["evaluations"], key=lambda e: abs(e["tau"] - paper_tau)) if res["evaluations"] else None
    note = (f"Solutions of g e^(-i w tau) = k2 + i c2 w at w = {res['omega']:g} rad/s in the search box "
            f"(|g| = {res['gain']:.4f} N/m, delays {2 * math.pi / res['omega']:.4f} s apart). "
            "Decay rate: minus the real part of the rightmost characteristic root (spectral method).")
    if closest is not None:
        note += (f" The paper's optimum differs from the nearest one by {abs(paper_g - closest['g']):.2e} N/m "
                 f"in g and {abs(paper_tau - closest['tau']):.2e} s in tau.")
    return Table("Harmonic road: the delayed-resonator family (body motion cancelled in steady state)",
                 ["solution", "g (N/m)", "tau (s)", "J, time domain", "J, spectral",
                  "Theorem 1", "decay rate (1/s)"], rows, note=note)


def _survey_table(label: str, survey: list[dict], iterations: int) -> Table:
    rows = [[str(r["seed"]), f"{r['g']:.1f}", f"{r['tau']:.4g}", _j(r["objective_spectral"]),
             _j(r["objective_time"])] for r in survey]
    best = min(survey, key=lambda r: r["objective_time"]) if survey else None
    note = ("The same adaptive PSO on the spectral objective from consecutive seeds "
            f"({iterations} iterations each): where the search ends depends on the seed, the "
            "landscape has several local minima.")
    if best is not None:
        note += (f" Best of these on the time-domain objective: g = {best['g']:.1f} N/m, "
                 f"tau = {best['tau']:.4g} s, J = {_fmt(best['objective_time'], 6)}.")
    return Table(f"{label.capitalize()} road: the spectral search from several seeds",
                 ["seed", "g (N/m)", "tau (s)", f"J, spectral ({CROSS_CHECK_SPECTRUM})", "J, time domain"],
                 rows, note=note)
