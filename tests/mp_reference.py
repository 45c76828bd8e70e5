"""A 40-digit reference for the closed-loop transfer function of a plant (mpmath).

From the plant's exact rational matrices, with every float input (frequency, gain,
delay, wheelbase delay) read exactly: ``Z(s) Q = (K_road + s C_road) u`` solved in
40-digit arithmetic, and every output from the state-space rows
``Y = C_y X + D_y f + F_y u + s G_y u``, ``X = [s Q; Q]``. Independent of
``tdsuspension.frequency``: no splitting, no Sherman-Morrison, the outputs from the
output matrices (accelerations too), only far more digits.
"""

from __future__ import annotations

import mpmath
import numpy as np

DIGITS = 40


def _mp(rows):
    return mpmath.matrix([[mpmath.mpf(x.numerator) / x.denominator if hasattr(x, "numerator") else mpmath.mpf(x)
                           for x in row] for row in rows])


def reference_transfer_function(plant, omega, *, gains, delays, speed: float = 20.0) -> dict[str, np.ndarray]:
    """Outputs per unit road displacement at each ``omega`` (rad/s), complex128 of 40-digit values."""
    with mpmath.workdps(DIGITS):
        m = plant.exact_matrices()
        M, C, K, B = _mp(m.M), _mp(m.C), _mp(m.K), _mp(m.B)
        K_road, C_road = _mp(m.K_road), _mp(m.C_road)
        C_y, D_y, F_y, G_y = _mp(m.C_y), _mp(m.D_y), _mp(m.F_y), _mp(m.G_y)
        sensors = [_mp([row]) for row in m.sensors]
        n = plant.n_dof
        actuators = [plant.actuator_names.index(ch.actuator) for ch in plant.channels]
        contact_delays = [mpmath.mpf(float(d)) for d in plant.contact_delays(speed)]
        out = {name: [] for name in plant.output_names}
        for w in np.atleast_1d(omega):
            s = mpmath.mpc(0, mpmath.mpf(float(w)))
            z = M * s**2 + C * s + K
            gammas = [mpmath.mpf(float(g)) * mpmath.exp(-s * mpmath.mpf(float(t))) for g, t in zip(gains, delays)]
            for j, a in enumerate(actuators):
                row = sensors[j]
                sigma = mpmath.matrix(1, n)
                for k in range(n):
                    sigma[0, k] = row[0, n + k] + s * row[0, k]
                for r in range(n):
                    for k in range(n):
                        z[r, k] -= gammas[j] * B[r, a] * sigma[0, k]
            u = mpmath.matrix([mpmath.exp(-s * d) for d in contact_delays])
            q = mpmath.lu_solve(z, K_road * u + C_road * u * s)
            x = mpmath.matrix([s * q[k] for k in range(n)] + [q[k] for k in range(n)])
            f = mpmath.matrix(len(plant.actuators), 1)
            for j, a in enumerate(actuators):
                f[a] += gammas[j] * sum(sensors[j][0, k] * x[k] for k in range(2 * n))
            y = C_y * x + D_y * f + F_y * u + G_y * u * s
            for i, name in enumerate(plant.output_names):
                out[name].append(complex(y[i]))
        return {name: np.array(v) for name, v in out.items()}
