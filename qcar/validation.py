"""Input checks shared by the API and the CLI: one clear sentence per failure.

Every check raises ``qcar.errors.InputError`` (a ``ValueError``) naming the parameter and the allowed range;
the CLI turns that into exit code 2.
"""

from __future__ import annotations

import decimal
import math
import sys

import numpy as np

from qcar.errors import InputError


def finite(name: str, value) -> float:
    """``value`` as a float, refusing NaN and infinities."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a real number, got {value!r}") from None
    if not math.isfinite(x):
        raise InputError(f"{name} must be a finite number, got {value!r}")
    return x


SMALLEST_NORMAL = sys.float_info.min
"""The smallest magnitude a double holds to its full 53 bits (2.2250738585072014e-308): below it (a subnormal) a
number keeps fewer digits than it was written with, and under about 4.9e-324 none (it becomes 0)."""


def exact_number(name: str, value) -> float:
    """``value`` (a number, or its text as written: ``str`` or ``decimal.Decimal``) as a float that holds it.

    Refused: not a number, NaN, infinities, a magnitude beyond a double's (``1e309``, a 400-digit integer), and
    a nonzero magnitude below :data:`SMALLEST_NORMAL` (``5e-324``, ``-1e-400``: the float would hold fewer
    digits than written, or 0 instead).  Zero itself, written any way (``0``, ``-0.0``, ``0e-400``), is 0.
    """
    if isinstance(value, bool):
        raise InputError(f"{name} must be a real number, got {value!r}")
    if isinstance(value, (str, decimal.Decimal)):
        try:
            exact = decimal.Decimal(value.strip().replace("_", "") if isinstance(value, str) else value)
        except (decimal.InvalidOperation, ValueError):
            raise InputError(f"{name} must be a real number, got {value!r}") from None
        if not exact.is_finite():
            raise InputError(f"{name} must be a finite number, got {value!s}")
        zero = exact.is_zero()
    elif isinstance(value, int):
        exact, zero = value, value == 0
    else:
        x = finite(name, value)
        if x and abs(x) < SMALLEST_NORMAL:
            _too_small(name, value)
        return x
    try:
        x = float(exact)
    except OverflowError:                 # an int past a double's range
        x = math.inf
    if not math.isfinite(x):
        raise InputError(f"{name} = {_shown(value)} is beyond the largest number a double holds (about 1.8e308)")
    if not zero and abs(x) < SMALLEST_NORMAL:
        _too_small(name, value)
    return x


def held(name: str, x: float) -> float:
    """A float ``x`` refused if it is a nonzero subnormal (below :data:`SMALLEST_NORMAL` in magnitude), the rule of
    :func:`exact_number` for a number already a float: a model's coefficient, an option's value."""
    if x and abs(x) < SMALLEST_NORMAL:
        _too_small(name, x)
    return x


def _shown(value) -> str:
    text = str(value).lower() if isinstance(value, decimal.Decimal) else str(value)
    return text if len(text) <= 24 else f"{text[:12]}… ({len(text)} characters)"


def _too_small(name: str, value):
    raise InputError(f"{name} = {_shown(value)} is nonzero but below 2.2e-308 in magnitude, where a double holds "
                     "fewer digits than written (or none); write 0 for none")


def positive(name: str, value) -> float:
    """A finite float > 0."""
    x = finite(name, value)
    if x <= 0:
        raise InputError(f"{name} must be > 0, got {x:g}")
    return x


def nonnegative(name: str, value) -> float:
    """A finite float >= 0."""
    x = finite(name, value)
    if x < 0:
        raise InputError(f"{name} must be >= 0, got {x:g}")
    return x


def negative(name: str, value, why: str = "") -> float:
    """A finite float < 0; ``why`` completes the sentence."""
    x = finite(name, value)
    if x >= 0:
        raise InputError(f"{name} must be < 0{why}, got {x:g}")
    return x


def sign(name: str, value) -> int:
    """The feedback sign: +1 or -1."""
    x = finite(name, value)
    if x not in (1.0, -1.0):
        raise InputError(f"{name} must be +1 or -1, got {x:g}")
    return int(x)


def interval(name: str, lo, hi) -> tuple[float, float]:
    """A nonempty interval lo < hi of finite floats."""
    a, b = finite(f"{name} lower bound", lo), finite(f"{name} upper bound", hi)
    if not a < b:
        raise InputError(f"{name} must satisfy LO < HI, got [{a:g}, {b:g}]")
    return a, b


#: A value within this fraction of a range's size (the largest of |lo|, |hi| and hi − lo) beyond one of its
#: ends lies on that end: the band is the rounding that the arithmetic producing an end value leaves (a
#: unit conversion, a grid's last node lo + (n − 1)·step, a branch's located end point), a few thousand
#: ulps, far below any step a solver or a grid takes.
END_ROUNDING = 1e-12


def within(name: str, value, lo: float, hi: float) -> float:
    """``value`` as a float in [lo, hi], where a value within rounding of an end (``END_ROUNDING``) is that end.

    A point produced by arithmetic on a range's end (the last orbit of a branch continued to it, a
    frequency converted from Hz and back) is inside the range, and is returned as the end itself, so
    that whatever it starts begins exactly on the range.
    """
    x = finite(name, value)
    band = END_ROUNDING * max(abs(lo), abs(hi), hi - lo)
    if lo - band <= x < lo:
        return float(lo)
    if hi < x <= hi + band:
        return float(hi)
    if not lo <= x <= hi:
        raise InputError(f"{name} = {x:g} is outside [{lo:g}, {hi:g}]")
    return x


def integer_at_least(name: str, value, minimum: int) -> int:
    """An integer >= minimum."""
    try:
        n = int(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be an integer, got {value!r}") from None
    if n != value and not (isinstance(value, float) and value == n):
        raise InputError(f"{name} must be an integer, got {value!r}")
    if n < minimum:
        raise InputError(f"{name} must be >= {minimum}, got {n}")
    return n


def finite_array(name: str, values) -> np.ndarray:
    """A nonempty float array without NaN or infinities."""
    arr = np.asarray(values, dtype=float)
    if arr.size == 0:
        raise InputError(f"{name} must not be empty")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name} must contain only finite numbers")
    return arr
