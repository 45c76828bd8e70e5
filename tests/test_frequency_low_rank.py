"""The batched low-rank solve behind the closed loop (frequency._low_rank_solve) against a
40-digit solve of the full matrix ``base - U diag(gamma) V`` at every batch point (mpmath)."""

import mpmath
import numpy as np
import pytest

from tdsuspension.frequency import _low_rank_solve


def _reference(base, rhs, columns, rows, offset, gamma):
    """x and c = diag(gamma) (V x + t) of every batch point, each solved on its own in 40 digits."""
    batch = gamma.shape[:-1]
    x_out = np.empty((*batch, rhs.shape[-1]), dtype=complex)
    c_out = np.empty(gamma.shape, dtype=complex)

    def mp(a):
        return mpmath.matrix([[mpmath.mpc(complex(v)) for v in row] for row in np.atleast_2d(a)])

    with mpmath.workdps(40):
        for index in np.ndindex(*batch):
            k = index[-1]
            g = np.diag(gamma[index])
            t = np.zeros(gamma.shape[-1]) if offset is None else offset[k]
            matrix = mp(base[k]) - mp(columns @ g) * mp(rows[k])
            vector = mp(rhs[k][:, None]) + mp(columns @ g) * mp(t[:, None])
            x = mpmath.lu_solve(matrix, vector)
            c = mp(g) * (mp(rows[k]) * x + mp(t[:, None]))
            x_out[index] = [complex(v) for v in x]
            c_out[index] = [complex(v) for v in c]
    return x_out, c_out


def _problem(rng, n, j, w, *, smallest=1.0):
    """Random complex data; the base has one singular value `smallest` (a lightly damped mode)."""
    basis, _ = np.linalg.qr(rng.standard_normal((n, n)) + 1j * rng.standard_normal((n, n)))
    base = np.stack([basis @ np.diag([smallest * (k + 1), *range(2, n + 1)]) @ basis.conj().T for k in range(w)])
    rhs = rng.standard_normal((w, n)) + 1j * rng.standard_normal((w, n))
    columns = rng.standard_normal((n, j))
    rows = rng.standard_normal((w, j, n)) + 1j * rng.standard_normal((w, j, n))
    offset = rng.standard_normal((w, j)) + 1j * rng.standard_normal((w, j))
    gamma = 3.0 * (rng.standard_normal((3, w, j)) + 1j * rng.standard_normal((3, w, j)))
    return base, rhs, columns, rows, offset, gamma


def _normwise(got, expected):
    return float(np.max(np.abs(got - expected) / np.max(np.abs(expected), axis=-1, keepdims=True)))


@pytest.mark.parametrize("channels", [1, 2, 3])
@pytest.mark.parametrize("with_offset", [False, True])
def test_low_rank_solve_matches_the_full_solve(channels, with_offset):
    rng = np.random.default_rng(11 + channels)
    base, rhs, columns, rows, offset, gamma = _problem(rng, 5, channels, 4)
    offset = offset if with_offset else None
    x, c = _low_rank_solve(base, rhs, columns, rows, offset, gamma)
    x_ref, c_ref = _reference(base, rhs, columns, rows, offset, gamma)
    assert x.shape == x_ref.shape and c.shape == c_ref.shape
    assert _normwise(x, x_ref) < 1e-13
    assert _normwise(c, c_ref) < 1e-13


def test_low_rank_solve_without_channels_is_the_plain_solve():
    rng = np.random.default_rng(5)
    base, rhs, _, _, _, _ = _problem(rng, 4, 1, 3)
    x, c = _low_rank_solve(base, rhs, np.zeros((4, 0)), np.zeros((3, 0, 4)), None, np.zeros((2, 3, 0)))
    x_ref, _ = _reference(base, rhs, np.zeros((4, 1)), np.zeros((3, 1, 4)), None, np.zeros((2, 3, 1)))
    assert c.shape == (2, 3, 0)
    assert _normwise(x, x_ref) < 1e-14


@pytest.mark.parametrize("channels", [1, 2])
def test_low_rank_solve_where_the_update_cancels(channels):
    # a nearly singular base (a mode with almost no damping) that the feedback makes regular:
    # x_0 and Y c are ~1e9 times x, and the update alone keeps only ~8 digits (3e-8 here);
    # those points are solved directly
    rng = np.random.default_rng(3)
    base, rhs, columns, rows, offset, gamma = _problem(rng, 4, channels, 5, smallest=1e-9)
    x, c = _low_rank_solve(base, rhs, columns, rows, offset, gamma)
    x_ref, c_ref = _reference(base, rhs, columns, rows, offset, gamma)
    assert _normwise(x, x_ref) < 1e-12
    assert _normwise(c, c_ref) < 1e-12
