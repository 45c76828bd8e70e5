"""An independent delay-differential integrator for the tests: the method of steps.

On each interval between consecutive marks (multiples of the shortest delay, the
propagated start discontinuities and the road's breakpoints) every delayed state is known
from the previous intervals' dense output, so the DDE is an ODE; scipy's DOP853
integrates it with tight tolerances.
"""

from __future__ import annotations

import bisect
import itertools

import numpy as np
from scipy.integrate import solve_ivp


def method_of_steps(A, A_delay, E, tau, road, t_end, *, history=None, x0=None,
                    breakpoints=(), rtol=1e-11, atol=1e-14, force=None):
    """Return a function t -> X(t) solving ``Xdot = A X + sum_j A_delay[j] X(t - tau[j]) + E r(t)``.

    `A_delay` and `tau` are one matrix and one delay, or sequences of them (several
    delayed channels); `E r(t)` is ``E @ road(t)`` (a matrix and a vector of contact
    inputs) or ``E * road(t)`` (a column and a scalar road). `force(t, X, delayed)`, if
    given, is added to the right-hand side, ``delayed[j] = X(t - tau[j])`` (a nonlinear law
    such as a saturated force; every delay then counts for the marks).
    """
    A = np.asarray(A, float)
    n = A.shape[0]
    if np.ndim(tau) == 0:
        delayed, taus = [np.asarray(A_delay, float)], [float(tau)]
    else:
        delayed, taus = [np.asarray(a, float) for a in A_delay], [float(t) for t in tau]
    active = [(a, t) for a, t in zip(delayed, taus) if np.any(a)]
    marked = taus if force is not None else [t for _, t in active]
    history = history or (lambda t: np.zeros(n))
    x0 = history(0.0) if x0 is None else np.asarray(x0, float)
    E = np.asarray(E, float)
    forcing = (lambda t: E * road(t)) if E.ndim == 1 else (lambda t: E @ np.asarray(road(t), float))
    pieces = []  # (t1, step ends, steps' (t_old, h, y_old, reversed F))
    starts = []

    def state(t):
        if t <= 0.0:
            return history(t)
        i = bisect.bisect_right(starts, t + 1e-15) - 1
        if i < 0 and t < 1e-12:     # a stage rounded past the first mark: the right limit at 0
            return x0
        if i < 0:
            raise ValueError(t)
        t1, ends, steps = pieces[i]
        return _dop853_at(ends, steps, min(t, t1))

    marks = {0.0, t_end}
    if marked:
        shortest = min(marked)
        k = 1
        while k * shortest < t_end:
            marks.add(k * shortest)
            k += 1
        # the start discontinuity propagates to sums of the delays (smoother each time)
        for order in (1, 2, 3):
            for combo in itertools.combinations_with_replacement(marked, order):
                if sum(combo) < t_end:
                    marks.add(sum(combo))
    marks.update(b for b in breakpoints if 0 < b < t_end)
    marks = sorted(marks)
    x = x0

    def rhs(t, xx):
        out = A @ xx + forcing(t)
        for a, d in active:
            out = out + a @ state(t - d)
        if force is not None:
            out = out + force(t, xx, [state(t - d) for d in taus])
        return out

    for t0, t1 in zip(marks[:-1], marks[1:]):
        if t1 - t0 < 1e-12:
            continue
        sol = solve_ivp(rhs, (t0, t1), x, method="DOP853", rtol=rtol, atol=atol, dense_output=True)
        pieces.append((t1, list(sol.sol.ts), [(float(d.t_old), float(d.h), d.y_old, d.F[::-1])
                                               for d in sol.sol.interpolants]))
        starts.append(t0)
        x = sol.y[:, -1]
    return state


def _dop853_at(ends, steps, t):
    """scipy's DOP853 dense output at one time (the step found as OdeSolution does, its
    nested form ``(((F6 x + F5)(1 - x) + F4) x + ...) x + y_old`` expanded into one weighted
    sum of the rows: the same polynomial to rounding, one matrix product instead of
    thirteen array operations; the delayed states are most of the reference's work)."""
    segment = min(max(bisect.bisect_left(ends, t) - 1, 0), len(steps) - 1)
    t_old, h, y_old, coefficients = steps[segment]
    x = (t - t_old) / h
    weights = [0.0] * len(coefficients)
    w = 1.0
    for i in range(len(coefficients) - 1, -1, -1):
        w *= x if i % 2 == 0 else 1.0 - x
        weights[i] = w
    return y_old + np.dot(weights, coefficients)
