"""Report stage 6: ISO 2631-1 comfort of every controller on both roads.

For the simulations of the comparison stage (``ctx.shared["comparisons"]``): the
W_k-weighted RMS a_w of the passenger (seat) acceleration, the paper's Eq. (23)
weighting, the vibration dose value, the crest factor and the Annex C comfort
reactions, over the steady-state window; the body's a_w beside it.
"""

from __future__ import annotations

import math

from ...metrics import COMFORT_BANDS, CREST_FACTOR_LIMIT, iso2631, paper_weighting, wk_response
from .comparisons import LABELS
from .document import Section, Table
from .optimization import ROADS

__all__ = ["stage_comfort"]


def _g(x, digits: int = 4) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "–"
    return f"{x:.{digits}g}"


def _summary(results: dict) -> str:
    parts = []
    for name, label in ROADS:
        ctrls = results[name]["controllers"]
        described = [f"{LABELS[k]} '{' / '.join(v['passenger']['comfort'])}' (a_w = {v['passenger']['a_w']:.3g})"
                     for k, v in ctrls.items() if v is not None]
        parts.append(f"{label} road: " + ", ".join(described))
    return "Annex C reactions of the seat acceleration -- " + "; ".join(parts) + "."


def stage_comfort(ctx) -> Section:
    """Section 6: a_w (W_k), the paper's Eq. (23), VDV, crest factor and comfort band."""
    from ...plotting import plot_comfort

    comparisons = ctx.shared["comparisons"]
    section = Section("Ride comfort by ISO 2631-1 (Section 5.1, Eq. 22-23)")
    section.add(
        "The paper evaluates comfort by the ISO 2631-1 weighted RMS acceleration (Eq. 22, vertical only: "
        "a_w = a_zw) with the piecewise weighting of Eq. (23). We give both that and the standard's W_k "
        "filter (ISO 2631-1 Annex A: band limits 0.4-100 Hz, acceleration-velocity transition at 12.5 Hz, "
        "upward step 2.37-3.35 Hz), applied in the time domain from t = 0 to the seat (passenger) "
        "acceleration, then taken over the steady-state window; the vibration dose value VDV = "
        "(integral of a_w(t)^4 dt)^(1/4) over the same window (it grows with the window length); the crest "
        f"factor (peak over RMS of the weighted signal; the RMS method is adequate up to {CREST_FACTOR_LIMIT:g}); "
        "and the comfort reactions of Annex C (its bands overlap, so two can apply).")
    results: dict[str, object] = {}
    chart: dict[str, dict[str, float]] = {}
    for name, label in ROADS:
        comp = comparisons[name]
        rows, out = [], {}
        for key, run in comp.runs.items():
            if not run.stable:
                out[key] = None
                rows.append([LABELS[key], "unstable"] + ["–"] * 6)
                continue
            seat = iso2631(run.result, signal="passenger_acceleration", settle=comp.settle).to_dict()
            body = iso2631(run.result, signal="body_acceleration", settle=comp.settle).to_dict()
            out[key] = {"passenger": seat, "body": body}
            rows.append([LABELS[key], _g(seat["a_w"]), _g(seat["a_w_paper"]), _g(seat["vdv"]),
                         _g(seat["crest_factor"], 3), ", ".join(seat["comfort"]), _g(body["a_w"])])
        chart[f"{label} road"] = {LABELS[k]: (v["passenger"]["a_w"] if v else None) for k, v in out.items()}
        results[name] = {"window": [comp.settle, comp.duration], "controllers": out}
        section.add(Table(
            f"{label.capitalize()} road: ISO 2631-1 evaluation, window [{comp.settle:g}, {comp.duration:g}] s",
            ["controller", "a_w, W_k (m/s^2)", "a_w, Eq. 23 (m/s^2)", "VDV (m/s^1.75)", "crest factor",
             "comfort (Annex C)", "body a_w, W_k (m/s^2)"], rows))
    harmonic = ctx.scenario("paper-harmonic").road
    f_h = harmonic.omega / (2 * math.pi)
    wk = float(abs(wk_response(f_h)))
    eq23 = float(paper_weighting(f_h))
    results["weights_at_harmonic_frequency"] = {"frequency_hz": f_h, "W_k": wk, "eq23": eq23}
    ratios = {}
    for name, label in ROADS:
        passive = results[name]["controllers"].get("passive")
        if passive and passive["passenger"]["a_w"]:
            ratios[label] = passive["passenger"]["a_w_paper"] / passive["passenger"]["a_w"]
    results["eq23_over_wk_passive"] = ratios
    section.add(
        f"At the harmonic road's frequency ({f_h:.3f} Hz) |W_k| = {wk:.3f} while the paper's Eq. (23) "
        f"gives {eq23:.3f}. For the passive seat acceleration, a_w by Eq. (23) over a_w by W_k is "
        + " and ".join(f"{r:.3f} on the {k} road" for k, r in ratios.items())
        + ": Eq. (23) is a staircase approximation of the W_k curve, too high at 1.05 Hz and, over the "
        "random road's 1-8 Hz band, too high in some parts and too low in others. " + _summary(results))
    fig, _ = plot_comfort(chart, bands=COMFORT_BANDS,
                          title=r"$W_k$-weighted RMS seat acceleration $a_w$ per controller and road (log scale)")
    section.add(ctx.figure(fig, "iso2631_comfort",
                           "ISO 2631-1: W_k-weighted RMS seat acceleration of every controller on both roads "
                           "(steady-state windows), with the lower limits of the Annex C comfort reactions "
                           "(dashed)."))
    ctx.results["comfort"] = results
    return section
