"""An independent delay-differential integrator for the tests: the method of steps.

On each interval [k tau, (k+1) tau] the delayed state is known from the previous
intervals' dense output, so the DDE is an ODE; scipy's DOP853 integrates it with tight
tolerances. Road breakpoints (e.g. the ends of a bump) split the intervals so the
integrator never steps across a kink.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp


def method_of_steps(A, A_delay, E, tau, road, t_end, *, history=None, x0=None,
                    breakpoints=(), rtol=1e-11, atol=1e-14):
    """Return a function t -> X(t) (shape (6,)) solving Xdot = A X + A_delay X(t - tau) + E r(t)."""
    history = history or (lambda t: np.zeros(6))
    x0 = history(0.0) if x0 is None else np.asarray(x0, float)
    pieces = []  # (t0, t1, dense)

    def state(t):
        if t <= 0.0:
            return history(t)
        for t0, t1, sol in reversed(pieces):
            if t >= t0 - 1e-15:
                return sol(min(t, t1))
        raise ValueError(t)

    marks = {0.0, t_end}
    k = 1
    while k * tau < t_end:
        marks.add(k * tau)
        k += 1
    marks.update(b for b in breakpoints if 0 < b < t_end)
    marks = sorted(marks)
    x = x0
    for t0, t1 in zip(marks[:-1], marks[1:]):
        sol = solve_ivp(lambda t, xx: A @ xx + A_delay @ state(t - tau) + E * road(t),
                        (t0, t1), x, method="DOP853", rtol=rtol, atol=atol, dense_output=True)
        pieces.append((t0, t1, sol.sol))
        x = sol.y[:, -1]
    return state
