"""Input checks shared by the API and the CLI: one clear sentence per failure.

Every check raises ``qcar.errors.InputError`` (a ``ValueError``) naming the parameter and the allowed range;
the CLI turns that into exit code 2.
"""

from __future__ import annotations

import math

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
