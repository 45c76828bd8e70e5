import math

import numpy as np
import pytest

from tdsuspension import ParameterError
from tdsuspension._validation import check_real
from tdsuspension.road import RandomRoad

from cli_helpers import run_json

BIG = 2**53 + 1          # the first integer a float cannot hold


@pytest.mark.parametrize("value", [BIG, 2**64 + 7, 10**30 + 1, np.int64(2**62 + 1), np.uint64(2**64 - 1)])
def test_integers_stay_exact(value):
    out = check_real("seed", value, integer=True, nonnegative=True)
    assert type(out) is int and out == int(value)


def test_whole_floats_become_ints_and_fractions_are_refused():
    assert check_real("n", 12.0, integer=True) == 12 and type(check_real("n", 12.0, integer=True)) is int
    with pytest.raises(ParameterError, match=r"^n = 1.5 is not allowed: must be a whole number"):
        check_real("n", 1.5, integer=True)
    with pytest.raises(ParameterError, match="must be >= 0"):
        check_real("seed", -(2**70), integer=True, nonnegative=True)


def test_an_integer_too_large_for_a_float_is_an_error_where_a_float_is_needed():
    with pytest.raises(ParameterError, match="must be finite"):
        check_real("g", 10**400)
    assert math.isinf(float("inf")) and check_real("g", 3) == 3.0


def test_random_road_seed_above_2_53_is_not_rounded():
    a, b = RandomRoad.paper(seed=BIG), RandomRoad.paper(seed=BIG - 1)
    assert a.seed == BIG
    assert not np.array_equal(a.sinusoids().phase, b.sinusoids().phase)
    assert np.array_equal(a.sinusoids().phase,
                          np.random.default_rng(BIG).uniform(0.0, 2.0 * math.pi, 200))


def test_cli_seed_above_2_53_is_recorded_exactly():
    out = run_json("simulate", "--road", "random", "--seed", str(BIG), "--duration", "0.2", "--settle", "0")
    assert out["road"]["seed"] == BIG
