"""The errata applied to the paper: data rendered in the report and in docs/errata.md."""

from __future__ import annotations

__all__ = ["ERRATA", "as_markdown"]

#: (topic, what the paper prints, what tdsuspension uses and why)
ERRATA: list[tuple[str, str, str]] = [
    ("Eq. (1)-(3), control force",
     "f = g x_u(t - tau) with +f in Eq. (2) and -f in Eq. (3)",
     "Used as printed: a positive force pushes the body down and the wheel up "
     "(force direction b = [0, -1, +1] on [x_p, x_s, x_u])."),
    ("State space under Eq. (5)",
     "Two matrices named C, `s_1` and `delta` in B, E with k3/m_u in the wrong row",
     "Re-derived from Eq. (4): A = [[-M^-1 C, -M^-1 K], [I, 0]], B = [M^-1 b; 0], "
     "E = [M^-1 k3 e_u; 0]; tested against a hand transcription of Eq. (4)."),
    ("Dimensionless time (Section 3)",
     "dt* = sqrt(m_p/k1) dt",
     "t = T t* with T = sqrt(m_p/k1): this is the scaling that turns Eq. (1) into Eq. (6)."),
    ("Eq. (7)-(8), suspension damping",
     "gamma zeta2 (x_s' - x_u') with zeta2 = c2/sqrt(m_p k2)",
     "With zeta2 as defined (and as the axis of Figure 3) the term is "
     "gamma zeta2 sqrt(kappa1) (x_s' - x_u'); the printed form holds for c2/sqrt(m_p k1)."),
    ("Static equilibrium",
     "(not discussed)",
     "The actuator force is internal to the body-wheel pair: det Z(0) does not depend on g "
     "(Q(0) = 0), but the static force g x_u shifts the body: X_s/X_r -> 1 - g/k2 as w -> 0."),
    ("Figure 2 axis",
     "Frequency in Hz",
     "rad/s: with Table 1 the passive peaks come out exactly as the text states only on a "
     "rad/s axis (|H1| 15.92 at 6.04; |H2| 12.46 at 5.89 and 8.17 at 64.90)."),
    ("Coefficients a1..a6 (Eq. 10)",
     "Polynomial coefficients containing e^{-s tau}; a runaway a4; a1 without sqrt(kappa1)",
     "P(s) = det(M s^2 + C s + K)/det M (monic) and Q(s) = -g (d + s v)^T adj(M s^2 + C s + K) b "
     "/ det M are derived exactly (rational arithmetic). For the paper's loop "
     "Q(s) = -(g/(m_s m_u)) s^2 (m_s s^2 + c1 (1 + m_s/m_p) s + k1 (1 + m_s/m_p)): a double root "
     "at s = 0, so F(0) = P(0)^2 > 0 and omega = 0 is never a crossing."),
    ("Appendix b1..b6",
     "b6 = 8076964/123201 - 2401 g1^2/1108809000000",
     "b6 contains g1^2 although Q(0) = 0, and its g1-free part (2842/351)^2 is not "
     "P*(0)^2 = (93100/5589)^2 of Table 1. The Appendix example polynomial is that F at the "
     "harmonic optimum (its b6 at g1 = 18815.15/8000 equals the example's constant term to "
     "2e-12); our DISCR reproduces its printed sign list. The Table-1 F at that gain has the "
     "sign list [1,1,1,-1,1,1,-1,1,1,1,-1,1]: a different list, the same conclusion (no real "
     "root)."),
    ("'Strum' sequence",
     "Strum",
     "Sturm sequence; the discriminant sequence is Yang's complete discrimination system "
     "(revised sign list), as computed by the Appendix's Maple DISCR."),
    ("Table 2",
     "The same sign list for regions I and II; four regions",
     "Not matched literally: the exact (g1, zeta2) map has many sign-list regions. What "
     "decides Theorem 1 is the number of real roots of F and the zero-delay stability; the "
     "delay-independent region is |g| < min_w |P(iw)|/|Q(iw)/g| (102 306 N/m, g1 = 12.79, "
     "for Table 1)."),
    ("Theorem 1, second case",
     "'stable in tau > tau_c ... unstable for all tau > tau_c'",
     "With one positive simple root of F and a stable delay-free loop, the loop is stable "
     "for tau < tau_c and unstable beyond (Cooke and van den Driessche)."),
    ("Section 4, location of the optima",
     "Both optima lie in region I (delay-independent stable)",
     "Confirmed by the exact analysis for g = 18815.15 N/m and g = -33108.8 N/m."),
    ("Eq. (17), tyre load constraint",
     "|k2 (x_u - x_r)| <= F",
     "|k3 (x_u - x_r)| <= F: the tyre stiffness k3 is meant; F = (m_p + m_s + m_u) 9.81 N."),
    ("Eq. (16), suspension travel limit",
     "z_max not given",
     "z_max = 0.1 m unless told otherwise (`--z-max`)."),
    ("Eq. (24)-(25), sine amplitudes",
     "sqrt(G(f_i) df)",
     "sqrt(2 G(f_i) df): a sine of amplitude a has standard deviation a/sqrt(2), so this is "
     "the amplitude that carries the band's variance. With it the 'paper' road comes close to "
     "the passive RMS values of Table 4: exact steady state -0.7 % (passenger acceleration), "
     "-5.0 % (body acceleration, 0.2671 vs 0.2812 m/s^2), +3.1 % (suspension deflection), "
     "+2.2 % (tyre load); with the printed amplitude all four would be 29 % low."),
    ("Eq. (19) objective",
     "mu1 sigma1^2 + mu2 sigma2^2 + mu3 sigma3^2",
     "Eq. (15) is the fitness used (four RMS ratios, weights 0.3/0.3/0.2/0.2); only the "
     "constraints of Eq. (19) are taken from it."),
    ("Eq. (20), adaptive inertia weight",
     "w = w_min - (w_max - w_min)(f - f_min)/(f_avg - f_min)",
     "Plus sign (Liu et al. 2005): w = w_min + (w_max - w_min)(f - f_min)/(f_avg - f_min) "
     "for f <= f_avg, else w_max; w = w_min when f_avg = f_min."),
    ("Random-road optimum",
     "g1 = -33,108.8",
     "This is g in N/m (g/k1 would be about -4.14)."),
    ("Harmonic input (Table 3, Figure 6)",
     "Not stated",
     "x_r = 0.05 sin(6.6 t) m: it reproduces the paper's passive amplitudes (0.0875 m, "
     "1671 N, 3.8 and 5.0 m/s^2) and makes the reported optimum a delayed resonator, "
     "g e^{-i w tau} = k2 + i c2 w at w = 6.6 rad/s."),
    ("Figure 6 / Section 5.1 labels",
     "Passenger +-3.815 m/s^2, body +-5.046 m/s^2 (passive); passenger +-3.344, body +-2.522 "
     "(backstepping)",
     "Swapped: the passive passenger amplitude is 5.01 m/s^2 and the body's 3.78 m/s^2. The "
     "backstepping values are swapped too: with the labels exchanged the ratio of peak to Table 3 "
     "RMS is uniform within each controller (passive 1.53-1.58, backstepping 1.43-1.46 over the "
     "four quantities), as printed the accelerations give 1.20 and 2.04, 1.89 and 1.08."),
    ("Random road (Table 4)",
     "Road class, speed and band not given",
     "The 'paper' scenario: displacement PSD proportional to 1/f^2 on 1-8 Hz with "
     "Gq(n0) n0^2 v = 7.3e-6 m^2/s; standard ISO 8608 scenarios are offered beside it."),
]


def as_markdown() -> str:
    """The errata as the Markdown of docs/errata.md."""
    lines = ["# Errata applied to the paper", "",
             "Generated from `src/tdsuspension/paper/report/errata.py` (the report shows the same table).",
             "Where the paper and these notes disagree, tdsuspension follows these notes; each item "
             "is tested.", "",
             "| topic | the paper prints | tdsuspension uses |", "|---|---|---|"]
    for topic, paper, ours in ERRATA:
        lines.append(f"| {topic} | {paper} | {ours} |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":  # pragma: no cover - regenerates docs/errata.md
    print(as_markdown(), end="")
