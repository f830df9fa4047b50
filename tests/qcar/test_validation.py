"""qcar.validation: one sentence naming the parameter and the range, as an InputError."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from qcar import validation as v
from qcar.errors import InputError


@pytest.mark.parametrize("fn, args, word", [
    (v.finite, ("x", float("nan")), "finite"),
    (v.finite, ("x", "abc"), "real number"),
    (v.positive, ("x", 0.0), "> 0"),
    (v.nonnegative, ("x", -1e-300), ">= 0"),
    (v.negative, ("lam", 0.0, " here"), "< 0 here"),
    (v.sign, ("s", 0.5), "+1 or -1"),
    (v.interval, ("r", 1.0, 1.0), "LO < HI"),
    (v.within, ("x", 1.0 + 1e-9, 0.0, 1.0), "outside [0, 1]"),
    (v.within, ("x", float("nan"), 0.0, 1.0), "finite"),
    (v.integer_at_least, ("n", 2.5, 1), "integer"),
    (v.integer_at_least, ("n", 0, 1), ">= 1"),
    (v.finite_array, ("a", []), "empty"),
    (v.finite_array, ("a", [1.0, math.inf]), "finite"),
])
def test_each_check_names_the_parameter(fn, args, word):
    with pytest.raises(InputError) as exc:
        fn(*args)
    assert args[0] in str(exc.value) and word in str(exc.value)
    assert "\n" not in str(exc.value)


def test_checks_return_the_clean_value():
    assert v.finite("x", "2.5") == 2.5
    assert v.integer_at_least("n", 3.0, 1) == 3 and isinstance(v.integer_at_least("n", 3.0, 1), int)
    assert v.sign("s", -1.0) == -1
    np.testing.assert_array_equal(v.finite_array("a", [1, 2]), [1.0, 2.0])


def test_input_error_is_a_value_error():
    assert issubclass(InputError, ValueError)


@given(st.floats(-1e6, 1e6), st.floats(1e-6, 1e6), st.integers(1, 1000))
def test_an_end_produced_by_arithmetic_is_that_end(lo, width, n):
    """The last node of a grid lo + k·(hi − lo)/n, summed or multiplied, is accepted, and is hi exactly where
    it came out beyond hi; the first reached back from hi likewise; a value a millionth of the range beyond an
    end is refused."""
    hi = lo + width
    step = (hi - lo) / n
    for end, target in ((lo + n * step, hi), (sum([step] * n, lo), hi), (hi - n * step, lo)):
        got = v.within("x", end, lo, hi)
        assert lo <= got <= hi and abs(got - target) <= 1e-12 * max(abs(lo), abs(hi), width)
        if not lo <= end <= hi:
            assert got == target
    mid = lo + 0.5 * width
    assert v.within("x", mid, lo, hi) == mid
    with pytest.raises(InputError, match="outside"):
        v.within("x", hi + 1e-6 * max(abs(lo), abs(hi), width), lo, hi)
