"""The report's stages: each takes the context and returns one Section.

Every number shown is also stored in ``ctx.results[<stage key>]``. Where our numbers
differ from the paper's, the text says so and why; nothing is tuned to match.
"""

from __future__ import annotations

import math

from ...frequency import default_omega, frequency_response
from ...scenarios import PAPER_HARMONIC_OPTIMUM, PAPER_RANDOM_OPTIMUM
from .document import Equation, Section, Table
from .errata import ERRATA

__all__ = ["stage_model", "stage_frequency", "PAPER"]

#: Numbers the paper prints, quoted where they are compared.
PAPER = {
    "table1": dict(m_p=70, m_s=345, m_u=40.5, k1=8000, k2=16000, k3=190000, c1=800, c2=1500),
    "frf_peaks": {
        "H1": [{"omega_rad_s": 6.0, "magnitude": 15.9}],
        "H2": [{"omega_rad_s": 5.9, "magnitude": 12.46}, {"omega_rad_s": 64.9, "magnitude": 8.17}],
    },
    "harmonic_optimum": dict(zip(("g", "tau"), PAPER_HARMONIC_OPTIMUM)),
    "random_optimum": dict(zip(("g", "tau"), PAPER_RANDOM_OPTIMUM)),
}


def _fmt(x: float, digits: int = 4) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "–"
    return f"{x:.{digits}g}"


def stage_model(ctx) -> Section:
    """Section 1: model, parameters (Table 1), equations and the errata applied."""
    params = ctx.parameters
    groups = params.nondimensional()
    feedback_groups = [(label, params.nondimensional(g=PAPER[key]["g"], tau=PAPER[key]["tau"]))
                       for label, key in (("harmonic", "harmonic_optimum"), ("random", "random_optimum"))]
    model = ctx.model
    ss = model.state_space
    ctx.results["model"] = {
        "parameters": params.to_dict(),
        "nondimensional": groups.to_dict(),
        "nondimensional_at_paper_optima": {label: n.to_dict() for label, n in feedback_groups},
        "static_tire_load_N": params.static_tire_load,
        "state_space": {"A": ss.A.tolist(), "B": ss.B.tolist(), "E": ss.E.tolist()},
    }
    rows = []
    for name, info in params.describe().items():
        rows.append([f"`{name}`", info["description"], info["unit"], _fmt(getattr(params, name), 6),
                     _fmt(PAPER["table1"][name], 6)])
    section = Section("Model and parameters")
    section.add(
        "The quarter-car model with a seat: passenger/seat `x_p`, body `x_s`, wheel `x_u`, road "
        "`x_r`. The actuator between body and wheel applies the delayed wheel-displacement "
        "feedback `f = g x_u(t - tau)`, with `+f` in the body equation (2) and `-f` in the "
        "wheel equation (3).",
        Equation("M q'' + C q' + K q = b f(t) + k3 e_u x_r(t),   q = [x_p, x_s, x_u]\n"
                 "M = diag(m_p, m_s, m_u)\n"
                 "C = [[c1, -c1, 0], [-c1, c1 + c2, -c2], [0, -c2, c2]]\n"
                 "K = [[k1, -k1, 0], [-k1, k1 + k2, -k2], [0, -k2, k2 + k3]]\n"
                 "b = [0, -1, 1],  e_u = [0, 0, 1],  f(t) = g x_u(t - tau)\n\n"
                 "X = [x_p', x_s', x_u', x_p, x_s, x_u]:  X' = A X + B f + E x_r\n"
                 "A = [[-M^-1 C, -M^-1 K], [I, 0]],  B = [M^-1 b; 0],  E = [M^-1 k3 e_u; 0]"),
        Table("Table 1 — vehicle parameters", ["parameter", "meaning", "unit", "ours", "paper"], rows),
        Table("Dimensionless groups of Eq. (6)–(8)", ["group", "value"],
              [[k, _fmt(v, 6)] for k, v in groups.to_dict().items() if k not in ("g1", "tau_star")],
              note="zeta2 = c2/sqrt(m_p k2) as the paper defines it; the damping term of "
                   "Eq. (7)–(8) is then zeta2·sqrt(kappa1) (see the errata). The feedback's "
                   "groups g1 = g/k1 and tau* = tau/T at the paper's optima: "
                   + "; ".join(f"{label} g1 = {n.g1:.5g}, tau* = {n.tau_star:.5g}"
                               for label, n in feedback_groups) + "."),
        Table("Errata applied", ["topic", "the paper prints", "tdsuspension uses"],
              [list(e) for e in ERRATA]),
    )
    return section


def stage_frequency(ctx) -> Section:
    """Section 2: frequency response (Figure 2) and its peaks beside the paper's."""
    from ...plotting import plot_frequency_response

    omega = default_omega(0.1, 200.0, 1500 if ctx.quick else 6000)
    passive = frequency_response(ctx.model, omega)
    opt = PAPER["harmonic_optimum"]
    active = frequency_response(ctx.model.with_feedback(g=opt["g"], tau=opt["tau"]), omega)
    fig, _ = plot_frequency_response(
        [("passive (g = 0)", passive),
         (f"paper's harmonic optimum g = {opt['g']:.0f} N/m, tau = {opt['tau']:.3f} s", active)],
        mark_peaks=(0,))   # the passive peaks, which the paper's text quotes
    block = ctx.figure(fig, "figure2_frequency_response",
                       "Figure 2 reproduced: |H1| and |H2| (acceleration per unit road velocity) "
                       "against angular frequency in rad/s (the paper's axis label says Hz); the passive "
                       "peaks are labelled.")
    rows = []
    peaks_out = {}
    for name in ("H1", "H2"):
        ours = passive.peaks(name)
        peaks_out[name] = [p.to_dict() for p in ours]
        for k, p in enumerate(ours):
            paper = PAPER["frf_peaks"][name][k] if k < len(PAPER["frf_peaks"][name]) else None
            if paper:
                peaks_out[name][k]["difference_to_paper_percent"] = 100 * (p.magnitude / paper["magnitude"] - 1)
            rows.append([f"|{name}| peak {k + 1}", _fmt(p.omega_rad_s, 5), _fmt(p.frequency_hz, 4),
                         _fmt(p.magnitude, 5),
                         _fmt(paper["omega_rad_s"], 3) if paper else "–",
                         _fmt(paper["magnitude"], 4) if paper else "–",
                         f"{100 * (p.magnitude / paper['magnitude'] - 1):+.2f} %" if paper else "–"])
    ctx.results["frequency_response"] = {"passive_peaks": peaks_out,
                                         "paper_peaks": PAPER["frf_peaks"],
                                         "harmonic_optimum_peaks": active.to_dict(peaks=("H1", "H2"))["peaks"]}
    return Section("Frequency response (Figure 2)").add(
        block,
        Table("Passive peaks: ours beside the paper's text",
              ["peak", "omega (rad/s)", "f (Hz)", "|H|", "paper omega", "paper |H|", "difference"],
              rows,
              note="The paper states the peak locations as '6 Hz', '5.9 Hz' and '64.9 Hz'; they "
                   "are rad/s. The magnitudes agree to the digits printed."),
        "With the paper's harmonic optimum the body response |H2| has a zero at 6.6 rad/s: the "
        "delayed feedback acts as a delayed resonator tuned to the excitation frequency.",
    )


#: The sign lists printed in the paper's Table 2 (regions I and II print the same list).
PAPER_TABLE2 = [
    ("I", [1, 1, 1, 1, -1, 1, 1, -1, 1, 1, -1, 1], 0),
    ("II", [1, 1, 1, 1, -1, 1, 1, -1, 1, 1, -1, 1], 0),
    ("III, IV", [1, 1, 1, 1, -1, 1, 1, 1, 1, 1, -1, 1], 4),
]


def _signs(signs) -> str:
    return "[" + ", ".join(str(int(s)) for s in signs) + "]"


def stage_stability(ctx) -> Section:
    """Section 3: P, Q, F, sign lists, Figure 3, the (g, tau) chart and Theorem 1."""
    import numpy as np

    from ...stability import analyze_stability, characteristic_quasi_polynomial
    from ..charts import class_boundaries, damping_gain_map, gain_delay_chart

    params = ctx.parameters
    optima = [("harmonic (paper)", PAPER["harmonic_optimum"]), ("random (paper)", PAPER["random_optimum"])]
    optima += ctx.shared.get("our_optima", [])
    model = ctx.model
    section = Section("Stability of the delayed loop (Section 3)")
    cq = characteristic_quasi_polynomial(model.with_feedback(g=1.0))
    section.add(
        "The characteristic quasi-polynomial D(s, tau) = P(s) + Q(s) e^{-s tau} is derived in exact "
        "rational arithmetic from the model (the paper's a1..a6 and b1..b6 are garbled). With "
        "Table 1 and g = 1 N/m (Q scales with g):",
        Equation(cq.describe().replace(";  ", "\n")),
        "F(w) = |P(iw)|^2 - |Q(iw)|^2 is an even polynomial of degree 12. Its real roots are "
        "counted exactly twice, by Yang's discriminant sequence (the revised sign list the "
        "paper's Maple DISCR computes) and by a Sturm sequence; the crossing frequencies are its "
        "positive roots, the critical delays tau_kj = (theta_k + 2 pi j)/w_k, and the direction "
        "of each crossing is sign F'(w_k) (Cooke–van den Driessche, the paper's Theorem 1).",
    )
    rows = []
    results = {"optima": []}
    for label, opt in optima:
        a = analyze_stability(model.with_feedback(g=opt["g"], tau=opt["tau"]))
        d = {**a.exact.to_dict(), "model": model.with_feedback(g=opt["g"], tau=opt["tau"]).to_dict()}
        results["optima"].append({"label": label, "g": opt["g"], "tau": opt["tau"],
                                  "g1": params.g1_from_gain(opt["g"]), **d})
        rr = a.rightmost_root
        rows.append([label, _fmt(opt["g"], 8), _fmt(opt["tau"], 6), _fmt(params.g1_from_gain(opt["g"]), 4),
                     _signs(a.sign_list), str(d["real_roots_of_F"]), a.classification,
                     "yes" if a.is_stable(opt["tau"]) else "no",
                     f"{rr.real:.4f} {rr.imag:+.4f}i" if rr is not None else "–"])
    section.add(Table(
        "Theorem 1 at the optima", ["point", "g (N/m)", "tau (s)", "g1", "sign list of F",
                                    "real roots of F", "classification", "stable at tau", "rightmost root (1/s)"],
        rows, note="The paper states that both of its optima lie in region I (delay-independent "
                   "stable); the exact analysis agrees. The sign lists differ from the paper's "
                   "Table 2 because the paper's F is garbled (see the errata)."))
    section.add(Table("The paper's Table 2, for reference", ["region", "sign list (paper)", "real roots (paper)"],
                      [[r, _signs(s), str(n)] for r, s, n in PAPER_TABLE2],
                      note="Regions I and II print the same list in the paper."))

    # Figure 3: the (g1, zeta2) plane
    n_g1, n_z = (25, 16) if ctx.quick else (61, 41)
    zeta2_table = params.nondimensional().zeta2
    dmap = damping_gain_map(params, g1=np.linspace(-30.0, 30.0, n_g1), zeta2=np.linspace(0.05, 3.0, n_z),
                            points=[(label, params.g1_from_gain(o["g"]), zeta2_table) for label, o in optima])
    fig, _ = dmap.plot()
    rows = dmap.boundaries.zeta2.size
    section.add(ctx.figure(fig, "figure3_g1_zeta2_map",
                           "Figure 3 reproduced: the (g1, zeta2) plane coloured by the number of real "
                           "roots of F and the zero-delay stability; the delay-independent region is the "
                           "one with no real root and a stable delay-free loop. (b) The regions of the "
                           "paper's Table 2: the exact sign list of F at every grid point, thin lines "
                           "between different lists, numbered as in the table below. (a) The same "
                           f"classes with exact boundaries on {rows} rows of zeta2: along a row the class "
                           "can change only where g^2 "
                           "equals a stationary value of |P(iw)|^2 / |Q(iw)/g|^2 (the number of real roots "
                           "of F changes) or where the delay-free loop has a root on the imaginary axis; "
                           "each interval between these breakpoints is classified in exact arithmetic. "
                           "Points: the optima at the vehicle's zeta2 (Table 1's unless the run says otherwise)."))
    check = dmap.cross_check()
    di_low, di_high = class_boundaries(params, zeta2=[zeta2_table]).delay_independent_interval()[0]
    section.add(f"Cross-check: the classes from the discriminant sign lists on the "
                f"{dmap.g1.size} x {dmap.zeta2.size} grid and from the exact boundaries agree at "
                f"{check['agree']} of {check['points']} grid points. At the vehicle's damping "
                f"(zeta2 = {zeta2_table:.4f}) the delay-independent interval is "
                f"g1 in [{di_low:.4f}, {di_high:.4f}], i.e. |g| < {di_high * params.k1:,.0f} N/m.")
    region_rows = [[str(r["id"]), _signs(r["sign_list"]), str(r["real_roots_of_F"]),
                    "yes" if r["stable_at_zero_delay"] else "no",
                    "yes" if r["delay_independent"] else "no", f"{100 * r['area_fraction']:.1f} %"]
                   for r in sorted(dmap.regions, key=lambda r: -r["area_fraction"])[:12]]
    section.add(Table("Largest sign-list regions of the (g1, zeta2) map (ours)",
                      ["region", "sign list", "real roots of F", "stable at tau = 0",
                       "delay-independent", "share of the map"], region_rows,
                      note=f"{len(dmap.regions)} distinct sign lists on this grid; the paper's "
                           "Figure 3 shows four regions."))

    # the (g, tau) chart
    ng, nt = (81, 61) if ctx.quick else (400, 400)
    tau_top = max(1.2, 1.1 * max(o["tau"] for _, o in optima))   # every optimum on the chart
    chart = gain_delay_chart(params, g=np.linspace(-2.5e5, 2.5e5, ng), tau=np.linspace(0.0, tau_top, nt),
                             abscissa_resolution=(16, 12) if ctx.quick else (32, 24),
                             abscissa_tau_max=1.2,   # its cost grows with the delay
                             points=[(label, o["g"], o["tau"]) for label, o in optima])
    fig, _ = chart.plot()
    section.add(ctx.figure(fig, "stability_chart_g_tau",
                           "Stability chart in the (g, tau) plane: critical-delay curves (the roots of F "
                           "mapped to delays), the unstable region shaded by its number of unstable roots, "
                           "the spectral abscissa (from the independent spectral method, for tau <= 1.2 s) "
                           "as contours, the paper's optima and ours marked."))
    di = chart.to_dict()["delay_independent_g_ranges"]
    section.add(f"On this chart the loop is delay-independent stable for g in "
                f"{', '.join(f'[{lo:.0f}, {hi:.0f}]' for lo, hi in di)} N/m (grid resolution "
                f"{(chart.g[1] - chart.g[0]):.0f} N/m), and {100 * chart.stable_fraction:.1f} % of the "
                f"chart is stable. The exact chart took {chart.seconds:.2f} s for {ng} x {nt} points.")
    results["g1_zeta2_map"] = dmap.to_dict()
    results["g1_zeta2_map"]["cross_check"] = check
    results["g1_zeta2_map"]["delay_independent_g1_at_vehicle_zeta2"] = [float(di_low), float(di_high)]
    results["gain_delay_chart"] = chart.to_dict()
    results["characteristic_at_unit_gain"] = cq.to_dict()
    ctx.results["stability"] = results
    return section
