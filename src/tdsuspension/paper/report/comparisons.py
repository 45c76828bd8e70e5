"""Report stage 5: the harmonic and random comparisons (Tables 3 and 4, Figure 6).

Controllers: the paper's three (passive, backstepping, the delayed feedback at the
paper's optimum), the delayed feedback at our optimum (stage 4), and the classics
(ideal and semi-active skyhook, LQR). Every one is checked for stability before it is
simulated from rest on the scenario's road (linear input hold, the scenario's step).
RMS and peaks are given over two labelled windows, the steady state (start-up transient
excluded) and the whole run (transient included), next to the paper's values and the
difference. The comparisons are put in ``ctx.shared["comparisons"]`` for the comfort stage.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ...comparison import UNITS, compare
from ...controllers import LQR, DelayedFeedbackController, Passive, Skyhook
from ...metrics import RIDE_QUANTITIES
from ...errors import ParameterError
from ..vehicle import VehicleModel
from ..parameters import VehicleParameters
from ..backstepping import Backstepping
from ..tables import PAPER_TABLES
from .document import Section, Table
from .optimization import ROADS

__all__ = ["stage_comparison", "with_paper_table", "PAPER_PEAKS", "LABELS"]

#: Display names of the controllers of the comparison (keys of results.json).
LABELS = {
    "passive": "passive",
    "backstepping": "backstepping",
    "delay-paper": "delay, paper's optimum",
    "delay-ours": "delay, our optimum",
    "skyhook": "skyhook (ideal)",
    "skyhook-semiactive": "skyhook (semi-active)",
    "lqr": "LQR",
}

#: The paper's three controllers, and their key in its tables.
PAPER_CONTROLLERS = {"passive": "passive", "backstepping": "backstepping", "delay-paper": "delay"}

#: Peaks (largest ``|value|``) of the "fluctuation ranges" of Sections 5.1 and 5.3. Section 5.1
#: swaps the passenger and body labels of the passive and backstepping values (with the
#: labels exchanged, peak / Table 3 RMS is uniform within each controller: 1.53-1.58 passive,
#: 1.43-1.46 backstepping; as printed 1.20 and 2.04, 1.89 and 1.08 for the accelerations);
#: they are stored under the corrected labels (see docs/errata.md). None: not printed
#: ("completely eliminated" for the harmonic body with delay, nothing for its passenger).
PAPER_PEAKS: dict[str, dict[str, dict[str, float | None]]] = {
    "paper-harmonic": {
        "passive": {"passenger_acceleration": 5.046, "body_acceleration": 3.815,
                    "suspension_deflection": 0.08752, "tire_dynamic_load": 1671.0},
        "backstepping": {"passenger_acceleration": 2.522, "body_acceleration": 3.344,
                         "suspension_deflection": 0.0628, "tire_dynamic_load": 1157.0},
        "delay": {"passenger_acceleration": None, "body_acceleration": None,
                  "suspension_deflection": 0.05043, "tire_dynamic_load": 89.77},
    },
    "paper-random": {
        "passive": {"passenger_acceleration": 0.4647, "body_acceleration": 0.6239,
                    "suspension_deflection": 0.00788, "tire_dynamic_load": 238.6},
        "backstepping": {"passenger_acceleration": 0.4478, "body_acceleration": 0.3309,
                         "suspension_deflection": 0.11418, "tire_dynamic_load": 155.1},
        "delay": {"passenger_acceleration": 0.2876, "body_acceleration": 0.3144,
                  "suspension_deflection": 0.007869, "tire_dynamic_load": 140.1},
    },
}

_QUANTITY = {"passenger_acceleration": "passenger acceleration", "body_acceleration": "body acceleration",
             "suspension_deflection": "suspension deflection", "tire_dynamic_load": "tyre dynamic load",
             "actuator_force": "actuator force"}


def _g(x, digits: int = 4) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "–"
    return f"{x:.{digits}g}"


def _pct(x) -> str:
    return "–" if x is None else f"{x:+.1f} %"


def _diff(ours, paper):
    """100 (ours / paper - 1), percent (None when not comparable)."""
    if ours is None or paper is None or paper == 0 or not math.isfinite(ours):
        return None
    return 100.0 * (ours / paper - 1.0)


def _tuned_baselines(name: str, model: VehicleModel) -> tuple[dict, dict]:
    """Backstepping and skyhook tuned for the report's vehicle on the road `name`, and for
    each the vehicle its gains are tuned for (Table 1's when no gains suit this one)."""
    from ...tuning import tuned_gains

    makers = {"backstepping": lambda m: Backstepping.tuned(name, model=m),
              "skyhook": lambda m: Skyhook(**tuned_gains(Skyhook(), name, m)),
              "skyhook-semiactive": lambda m: Skyhook(**tuned_gains(Skyhook(semi_active=True), name, m),
                                                      semi_active=True)}
    table1 = model.parameters == VehicleParameters()
    controllers, tuned_for = {}, {}
    for key, make in makers.items():
        try:
            controllers[key] = make(model)
            tuned_for[key] = "Table 1" if table1 else "this vehicle"
        except ParameterError as exc:
            controllers[key] = make(None)
            tuned_for[key] = f"Table 1 ({exc})"
    return controllers, tuned_for


def _controllers(name: str, model: VehicleModel, road, paper_optimum, our_optimum) -> tuple[dict, dict]:
    baselines, tuned_for = _tuned_baselines(name, model)
    return {
        "passive": Passive(),
        "backstepping": baselines["backstepping"],
        "delay-paper": DelayedFeedbackController(g=paper_optimum[0], tau=paper_optimum[1]),
        "delay-ours": DelayedFeedbackController(g=our_optimum["g"], tau=our_optimum["tau"]),
        "skyhook": baselines["skyhook"],
        "skyhook-semiactive": baselines["skyhook-semiactive"],
        "lqr": LQR.from_objective(model, road),
    }, tuned_for


def _running_rms(comparison, names, t_points) -> dict:
    """RMS over [0, T] from rest for each T of `t_points` (the window-length diagnostic)."""
    out = {}
    for key in names:
        run = comparison.runs[key]
        if not run.stable:
            continue
        t = run.result.time
        idx = np.searchsorted(t, t_points - 1e-12)
        values = {}
        for q in RIDE_QUANTITIES:
            y = run.result.outputs[q][0]
            cum = np.cumsum(y * y)
            values[q] = np.sqrt(cum[idx] / (idx + 1)).tolist()
        out[LABELS[key]] = values
    return out


def _crossing(t, ratio) -> float | None:
    """First T where `ratio` reaches 1, from below or above (linear interpolation), or None."""
    r = np.asarray(ratio) - 1.0
    hits = np.nonzero(((r[:-1] < 0) & (r[1:] >= 0)) | ((r[:-1] > 0) & (r[1:] <= 0)))[0]
    if hits.size == 0:
        return None
    i = hits[0]
    return float(t[i] + (t[i + 1] - t[i]) * (-r[i]) / (r[i + 1] - r[i]))


def with_paper_table(comparison):
    """`comparison` with the paper's printed Table 3 or 4 beside it (``paper_table`` of its
    ``to_dict()``) when it compares a vehicle of the paper's structure on one of the paper's
    roads (:data:`tdsuspension.paper.tables.PAPER_TABLES`); otherwise `comparison` itself."""
    from ...models.paper import paper_parameters
    from ...plant import as_plant

    if comparison.scenario in PAPER_TABLES and paper_parameters(as_plant(comparison.model)) is not None:
        return dataclasses.replace(comparison, paper_table=PAPER_TABLES[comparison.scenario])
    return comparison


def stage_comparison(ctx) -> Section:
    """Section 5: Tables 3 and 4 ours beside the paper's, Figure 6, skyhook and LQR."""
    from ...plotting import plot_controller_histories, plot_improvement_bars, plot_window_rms

    model = ctx.model
    section = Section("Harmonic and random comparisons (Section 5, Tables 3 and 4, Figure 6)")
    section.add(_intro())
    results: dict[str, object] = {}
    comparisons = {}
    optima = ctx.shared.get("optima", {})
    for number, (name, label) in zip((3, 4), ROADS):
        sc = ctx.scenario(name)
        ours = optima.get(name, {"g": sc.paper_optimum[0], "tau": sc.paper_optimum[1]})
        ctrls, tuned_for = _controllers(name, model, sc.road, sc.paper_optimum, ours)
        comp = with_paper_table(compare(model, controllers=ctrls, road=sc.road, duration=sc.duration,
                                        settle=sc.settle, dt=sc.dt, scenario=name))
        comparisons[name] = comp
        paper = PAPER_TABLES[name]
        out = comp.to_dict()
        out["labels"] = {k: LABELS[k] for k in comp.runs}
        out["baseline_gains_tuned_for"] = tuned_for
        out["simulation"] = {"hold": "linear", "dt": sc.dt, "duration": sc.duration, "settle": sc.settle,
                             "history": "rest"}
        out["paper_peaks"] = PAPER_PEAKS[name]
        out["versus_paper"] = _versus_paper(comp, paper)
        out["peaks_versus_paper"] = _peaks_versus_paper(comp, PAPER_PEAKS[name])
        ss, wt = f"[{comp.settle:g}, {comp.duration:g}] s", f"[0, {comp.duration:g}] s"

        section.add(f"**{label.capitalize()} road** — {sc.description}; simulated {comp.duration:g} s "
                    f"from rest with dt = {comp.dt * 1e3:g} ms. Steady-state window {ss} (start-up "
                    f"transient excluded), with-transient window {wt}.")
        curves = [(LABELS[k], comp.runs[k].result) for k in ("passive", "backstepping", "delay-paper", "delay-ours")
                  if comp.runs[k].stable]
        t_range = (0.0, min(comp.duration, 10.0 if name == "paper-harmonic" else 6.0))
        fig, _ = plot_controller_histories(
            curves, t_range=t_range,
            title=f"{label} road: passive, backstepping and the delayed feedback")
        fig_name = "figure6_harmonic_time_histories" if name == "paper-harmonic" else "figure6_random_time_histories"
        caption = ("Figure 6 reproduced" if name == "paper-harmonic" else "The random-road counterpart of Figure 6") + \
            (f": (a) passenger and (b) body vertical acceleration, (c) suspension dynamic deflection "
             f"x_s - x_u, (d) tyre dynamic load k3 (x_u - x_r), from rest, t in [{t_range[0]:g}, {t_range[1]:g}] s.")
        section.add(ctx.figure(fig, fig_name, caption))
        section.add(_paper_table(number, label, comp, paper, out["versus_paper"], ss, wt))
        if name == "paper-random":
            out["road_realisation"] = _realisation(comp, sc.road)
            section.add(_realisation_text(out["road_realisation"]))
        section.add(_improvement_table(number, label, comp, paper, ss, wt))
        section.add(_peak_table(label, out["peaks_versus_paper"], ss, wt))
        section.add(_all_controllers_table(label, comp, ss))
        imp = comp.improvement("passive") or {}
        fig, _ = plot_improvement_bars(
            {LABELS[k]: v for k, v in imp.items() if v is not None},
            title=f"{label} road: RMS improvement against passive, steady-state window {ss}")
        section.add(ctx.figure(fig, f"improvements_{label}",
                               f"{label.capitalize()} road: RMS improvement of every controller against "
                               f"the passive suspension, steady-state window {ss} (positive: better)."))
        if name == "paper-harmonic":
            t_points = np.round(np.arange(0.5, comp.duration + 1e-9, 0.25), 6)
            running = _running_rms(comp, PAPER_CONTROLLERS, t_points)
            reference = {LABELS[k]: paper[v] for k, v in PAPER_CONTROLLERS.items()}
            crossings = {lab: {q: _crossing(t_points, np.asarray(vals[q]) / reference[lab][q])
                               for q in RIDE_QUANTITIES} for lab, vals in running.items()}
            out["window_diagnostic"] = {"T": t_points.tolist(), "rms_over_0_T": running,
                                        "T_matching_paper": crossings}
            fig, _ = plot_window_rms({"T": t_points, "controllers": running}, reference,
                                     title="harmonic road: RMS over [0, T] from rest / paper's Table 3")
            section.add(ctx.figure(fig, "table3_window_diagnostic",
                                   "Which window could Table 3 be? The RMS over [0, T] of a run from rest, "
                                   "divided by the paper's Table 3 value, against T (1: agreement)."))
            section.add(_window_text(crossings, out["versus_paper"], out["peaks_versus_paper"]))
        results[name] = out
    section.add(_backstepping_text(results, model.parameters))
    ctx.results["comparison"] = results
    ctx.shared["comparisons"] = comparisons
    return section


def _intro() -> str:
    return (
        "Every controller's closed loop is checked before it is simulated (eigenvalues; the exact "
        "delay analysis for the delayed feedback). Simulation: the paper's linear (first-order) input "
        "hold, exact matrix exponential, from rest (rest history for t < 0). The paper does not "
        "state its windows; its Table 3 includes the start-up transient. We give both windows, "
        "labelled, and the exact stationary RMS from the frequency domain for the linear "
        "controllers (what the steady-state window converges to; for the random road it does not "
        "depend on the random phases). Differences are 100 (ours/paper - 1) %. The baselines "
        "(backstepping, skyhook, LQR) use the full state without delay and an ideal actuator; the "
        "delayed feedback uses only x_u through the delay."
    )


def _versus_paper(comp, paper) -> dict:
    out = {}
    for key, pkey in PAPER_CONTROLLERS.items():
        run = comp.runs[key]
        steady, transient = run.rms("steady_state"), run.rms("with_transient")
        exact = run.exact_steady_state_rms or {}
        out[key] = {q: {"steady_state": steady[q], "with_transient": transient[q],
                        "exact_stationary": exact.get(q), "paper": paper[pkey][q],
                        "difference_steady_state_percent": _diff(steady[q], paper[pkey][q]),
                        "difference_with_transient_percent": _diff(transient[q], paper[pkey][q])}
                    for q in RIDE_QUANTITIES}
    return out


def _peaks_versus_paper(comp, paper_peaks) -> dict:
    out = {}
    for key, pkey in PAPER_CONTROLLERS.items():
        run = comp.runs[key]
        steady, transient = run.peak("steady_state"), run.peak("with_transient")
        out[key] = {q: {"steady_state": steady[q], "with_transient": transient[q],
                        "paper": paper_peaks[pkey][q],
                        "difference_steady_state_percent": _diff(steady[q], paper_peaks[pkey][q])}
                    for q in RIDE_QUANTITIES}
    return out


def _realisation(comp, road) -> dict:
    """RMS of this realisation of the random road over the steady-state window vs nominal."""
    result = comp.runs["passive"].result
    window = result.time >= comp.settle
    lines = road.sinusoids()
    df = float(np.min(np.diff(np.sort(lines.frequency_hz)))) if len(lines) > 1 else float("nan")
    return {"window_rms_m": float(np.sqrt(np.mean(result.road[window] ** 2))),
            "nominal_rms_m": float(np.sqrt(lines.variance)), "lines": len(lines),
            "line_spacing_hz": df, "window_s": float(comp.duration - comp.settle)}


def _realisation_text(r: dict) -> str:
    return (f"Why the time-domain columns of Table 4 lie below the exact stationary ones: this realisation "
            f"of the random road (seeded phases) has an RMS of {r['window_rms_m']:.6f} m over the "
            f"{r['window_s']:g} s window against the nominal {r['nominal_rms_m']:.6f} m "
            f"({100 * (r['window_rms_m'] / r['nominal_rms_m'] - 1):+.1f} %): with {r['lines']} lines "
            f"{r['line_spacing_hz']:.3g} Hz apart the road repeats only after "
            f"{1 / r['line_spacing_hz']:.1f} s, longer than the window, so a finite window does not "
            "average the lines' cross terms out. The exact stationary column is the long-run value.")


def _paper_table(number, label, comp, paper, versus, ss, wt) -> Table:
    rows = []
    for key in PAPER_CONTROLLERS:
        for q in RIDE_QUANTITIES:
            v = versus[key][q]
            rows.append([LABELS[key], f"{_QUANTITY[q]} ({UNITS[q]})", _g(v["steady_state"]),
                         _g(v["with_transient"]), _g(v["exact_stationary"]), _g(v["paper"]),
                         _pct(v["difference_steady_state_percent"]),
                         _pct(v["difference_with_transient_percent"])])
    return Table(f"Table {number} ({label} road): RMS values, ours beside the paper's",
                 ["controller", "quantity", f"ours, steady state {ss}", f"ours, with transient {wt}",
                  "ours, exact stationary", "paper", "difference, steady state",
                  "difference, with transient"], rows,
                 note="Backstepping is our design (the paper gives none), tuned on Eq. (15); see the text "
                      "below for why its values are far from the paper's.")


def _improvement_table(number, label, comp, paper, ss, wt) -> Table:
    rows = []
    imp = {w: {ref: comp.improvement(ref, window=w) for ref in ("passive", "backstepping")}
           for w in ("steady_state", "with_transient")}
    for q in RIDE_QUANTITIES:
        row = [_QUANTITY[q]]
        for ref, pkey in (("passive", "delay_vs_passive_percent"), ("backstepping", "delay_vs_backstepping_percent")):
            for w in ("steady_state", "with_transient"):
                entry = imp[w][ref]["delay-paper"] if imp[w][ref] else None
                row.append(_pct(None if entry is None else entry[q]))
            row.append(_pct(paper[pkey][q]))
        rows.append(row)
    return Table(f"Table {number} ({label} road): improvement of the delayed feedback at the paper's optimum",
                 ["quantity", f"vs passive, ours {ss}", f"vs passive, ours {wt}", "vs passive, paper",
                  f"vs backstepping, ours {ss}", f"vs backstepping, ours {wt}", "vs backstepping, paper"],
                 rows, note="Improvement = 100 (sigma_ref - sigma)/sigma_ref, the paper's 'optimized "
                            "percentage' (positive: better). Percentages against a reference whose RMS is "
                            "near zero (our backstepping) are huge and carry no information.")


def _peak_table(label, peaks, ss, wt) -> Table:
    rows = []
    for key in PAPER_CONTROLLERS:
        for q in RIDE_QUANTITIES:
            v = peaks[key][q]
            rows.append([LABELS[key], f"{_QUANTITY[q]} ({UNITS[q]})", _g(v["steady_state"]),
                         _g(v["with_transient"]), _g(v["paper"]) if v["paper"] is not None else "not printed",
                         _pct(v["difference_steady_state_percent"])])
    note = ("Paper: the largest |value| of the 'fluctuation ranges' of its text. ")
    if label == "harmonic":
        note += ("Its passenger and body labels are swapped for passive and backstepping (errata); the "
                 "values stand under the corrected labels. For the delayed feedback it prints the body as "
                 "'completely eliminated' and no passenger range.")
    else:
        peak = PAPER_PEAKS["paper-random"]["backstepping"]["suspension_deflection"]
        rms = PAPER_TABLES["paper-random"]["backstepping"]["suspension_deflection"]
        note += ("Random-road peaks depend on the realisation of the random phases (and the paper's "
                 f"backstepping deflection -{peak:g} m, {peak / rms:.0f} times its RMS of {rms:g} m, is "
                 "probably a misprint).")
    return Table(f"{label.capitalize()} road: peaks, ours beside the paper's text",
                 ["controller", "quantity", f"ours, steady state {ss}", f"ours, with transient {wt}",
                  "paper", "difference, steady state"], rows, note=note)


def _all_controllers_table(label, comp, ss) -> Table:
    names = list(comp.runs)
    rows = []
    for q in RIDE_QUANTITIES + ("actuator_force",):
        row = [f"{_QUANTITY[q]} RMS ({UNITS[q]})"]
        for n in names:
            run = comp.runs[n]
            row.append(_g(float(run.metrics["steady_state"].rms[q][0])) if run.stable else "unstable")
        rows.append(row)
    row = ["actuator force peak (N)"]
    for n in names:
        run = comp.runs[n]
        row.append(_g(float(run.metrics["steady_state"].peak["actuator_force"][0])) if run.stable else "unstable")
    rows.append(row)
    imp = comp.improvement("passive") or {}
    for q in RIDE_QUANTITIES:
        row = [f"{_QUANTITY[q]}: improvement vs passive"]
        for n in names:
            entry = imp.get(n)
            row.append("–" if n == "passive" else _pct(None if entry is None else entry[q]))
        rows.append(row)
    return Table(f"{label.capitalize()} road: every controller (ours), steady-state window {ss}",
                 ["quantity"] + [LABELS[n] for n in names], rows,
                 note="Controller parameters: " + "; ".join(
                     f"{LABELS[n]}: {comp.runs[n].controller.describe() or '—'}" for n in names
                     if n not in ("passive", "lqr")) + "; LQR: weights mu_i / sigma_i,passive^2 of Eq. (15) "
                     "on this road and 1/F^2 on the force.")


def _window_text(crossings, versus, peaks) -> str:
    passive = crossings.get(LABELS["passive"], {})
    found = [v for v in passive.values() if v is not None]
    excess = [v["difference_steady_state_percent"] for v in versus["passive"].values()
              if v["difference_steady_state_percent"] is not None]
    def worst(key, quantities):
        d = [abs(peaks[key][q]["difference_steady_state_percent"]) for q in quantities
             if peaks[key][q]["difference_steady_state_percent"] is not None]
        return max(d) if d else float("nan")

    passive_peaks = worst("passive", RIDE_QUANTITIES)
    delay_peaks = worst("delay-paper", ("suspension_deflection", "tire_dynamic_load"))
    text = ("The steady-state RMS of the passive suspension (its amplitude / sqrt(2)) lies "
            f"{min(excess):.1f}-{max(excess):.1f} % above the paper's Table 3, while its steady-state peaks "
            f"match the paper's text within {passive_peaks:.1f} % (peak table). A window from rest matches "
            "the paper's four passive values ")
    if len(found) == len(passive) and found:
        text += (f"when it is T = {min(found):.2f}-{max(found):.2f} s long (figure above): the paper's "
                 "Table 3 is consistent with a short run from rest, transient included. ")
    else:
        text += "for no single window length in the run. "
    for label, values in crossings.items():
        if label == LABELS["passive"]:
            continue
        parts = [f"{_QUANTITY[q]} {'at T = %.2f s' % t if t is not None else 'for no T'}"
                 for q, t in values.items()]
        text += f"For {label} the RMS over [0, T] first equals the paper's value: {', '.join(parts)}. "
    text += ("So no window reproduces the other two columns: the backstepping is a different design "
             "(below), and the delayed loop's start-up transient from a rest history (the delay line "
             "fills during the first tau seconds) is evidently not what the paper simulated -- its "
             "steady state, by contrast, is the paper's (body at rest; deflection and tyre-load "
             f"amplitudes of Section 5.1 within {delay_peaks:.1f} %, peak table).")
    return text


def _backstepping_text(results, p) -> str:
    """The backstepping design in words; `p`: the vehicle's parameters."""
    bs_h = results["paper-harmonic"]["controllers"]["backstepping"]["controller"]["parameters"]
    stiff = bs_h["k_p"] + bs_h["k_b"] * bs_h["k_a"]
    damp = p.m_s * bs_h["k_a"] + bs_h["k_b"] + bs_h["wheel_damping"]
    h = results["paper-harmonic"]["versus_paper"]["backstepping"]
    r = results["paper-random"]["versus_paper"]["backstepping"]
    roots = np.asarray(Backstepping.tuned("paper-random").stability(p).rightmost_roots, dtype=complex)
    roots = roots[roots.imag > 0]
    hop = roots[np.argmin(-roots.real / np.abs(roots))]
    force = results["paper-random"]["controllers"]["backstepping"]["actuator_force"]["rms"]
    paper_gain = {}
    for name in ("paper-harmonic", "paper-random"):
        t = PAPER_TABLES[name]
        gains = [100 * (1 - t["backstepping"][q] / t["passive"][q])
                 for q in ("passenger_acceleration", "body_acceleration")]
        paper_gain[name] = f"{min(gains):.0f}-{max(gains):.0f} %"
    wins = []
    for name, label in ROADS:
        imp = results[name]["improvement_vs_backstepping_percent"] or {}
        imp_t = results[name]["with_transient"]["improvement_vs_backstepping_percent"] or {}
        for window, table in (("steady state", imp), ("with transient", imp_t)):
            entry = table.get("delay-paper") or {}
            won = [_QUANTITY[q] for q in RIDE_QUANTITIES if entry.get(q) is not None and entry[q] > 0]
            if won:
                wins.append(f"{', '.join(won)} ({label} road, {window})")
    better = "; ".join(wins) if wins else "no quantity on either road"
    better += " and worse in every other entry (tables above)" if wins else ""
    return (
        "**Backstepping.** The paper never gives its backstepping ('inverse control') design, its "
        "virtual control or its gains. Ours (docstring of `tdsuspension.controllers.Backstepping`) "
        "regulates the body: z1 = x_s, virtual control alpha = -k_a z1, z2 = xdot_s - alpha, and the "
        "force cancels the passive seat and suspension forces on the body so that m_s z2' = -k_p z1 - "
        "k_b z2 + c_w (xdot_u - xdot_s) (Lyapunov function V = k_p z1^2/2 + m_s z2^2/2); c_w leaves part "
        "of the suspension damping in place so that the wheel-hop mode is damped at all. The gains were "
        "tuned per road on the paper's own Eq. (15) objective with the Eq. (19) constraints and a decay "
        f"rate of at least 0.5 1/s (harmonic road: k_a = {bs_h['k_a']:.3g} 1/s, k_b = {bs_h['k_b']:.0f} "
        f"N s/m, c_w = {bs_h['wheel_damping']:.3g} N s/m). The closed-loop body then obeys m_s x_s'' + "
        "(m_s k_a + k_b + c_w) x_s' + (k_p + k_b k_a) x_s = c_w x_u': an inertially referenced "
        f"spring and damper of {stiff / 1e3:.0f} kN/m and {damp / 1e3:.1f} kN s/m (a body mode at "
        f"{math.sqrt(stiff / p.m_s):.1f} rad/s with damping ratio {damp / (2 * math.sqrt(stiff * p.m_s)):.2f}), "
        f"reached from the wheel only through c_w = {bs_h['wheel_damping']:.0f} N s/m instead of the "
        f"passive k2 = {p.k2:.0f} N/m and c2 = {p.c2:.0f} N s/m. With full, undelayed state feedback and an "
        "ideal actuator it therefore holds the body almost still on both roads: passenger acceleration RMS "
        f"{h['passenger_acceleration']['steady_state']:.3g} m/s^2 (paper: {h['passenger_acceleration']['paper']}) "
        f"on the harmonic and {r['passenger_acceleration']['steady_state']:.3g} m/s^2 (paper: "
        f"{r['passenger_acceleration']['paper']}) on the random road. The paper's backstepping improves "
        f"on passive by only {paper_gain['paper-harmonic']} (harmonic) and {paper_gain['paper-random']} "
        "(random) in the passenger and body accelerations, so its design must have had much less "
        "authority or another target; without it we cannot reproduce its column, and we do not weaken "
        "ours to match. Consequently the paper's 'improvement against backstepping' cannot be "
        "reproduced either: against our baseline the delayed feedback at the paper's optimum is better "
        f"in {better}. The law uses the absolute body displacement and velocity, not the road (no "
        f"preview), and its cost is small on these roads (actuator force RMS {force:.3g} N "
        "on the random road). Its weak point is the wheel hop: the tuning leaves it with just the required "
        f"decay rate, {hop.real:.3g}{hop.imag:+.4g}i 1/s ({hop.imag / (2 * math.pi):.3g} Hz, damping ratio "
        f"{-hop.real / abs(hop):.2g}), above both roads' bands; a road that reaches it (ISO 8608 up to "
        "30 Hz) drives the tyre load towards the static load (docs/controllers.md)."
    )
