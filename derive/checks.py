"""The derivations' checks: an identity that must hold, raised as an error that ``python -O`` keeps.

A bare ``assert`` is removed under ``-O``, and a derivation whose step fails would then emit a wrong
result without a word; :func:`require` raises :class:`DerivationError` whatever the interpreter's flags.
"""

from __future__ import annotations

__all__ = ["DerivationError", "require"]


class DerivationError(AssertionError):
    """A step of a derivation does not hold (an identity that should be zero is not)."""


def require(condition, message: str = "a derivation step does not hold") -> None:
    """Raise :class:`DerivationError` with ``message`` unless ``condition`` is true."""
    if not condition:
        raise DerivationError(message)


def vanishes_at_random_rationals(expr, sign, points: int, seed: int) -> bool:
    """Whether the rational function ``expr`` vanishes identically, by exact evaluation at fixed pseudo-random
    rational points of its free symbols, ``points`` for each value ±1 of the symbol ``sign`` (the feedback sign).

    A nonzero rational function vanishes at such a point with probability zero (Schwartz–Zippel); the points are
    drawn from ``random.Random(seed)``, so the check is deterministic. A point at a pole is drawn again.
    """
    import random

    import sympy as sp

    free = sorted(expr.free_symbols - {sign}, key=sp.default_sort_key)
    rng = random.Random(seed)
    for s in (1, -1):
        done = 0
        while done < points:
            at = {v: sp.Rational(rng.randint(1, 97), rng.randint(1, 31)) for v in free}
            at[sign] = s
            val = expr.xreplace(at)
            if val.has(sp.zoo, sp.nan, sp.oo):
                continue        # a pole of the rational function: draw another point
            if sp.expand(val) != 0:
                return False
            done += 1
    return True
