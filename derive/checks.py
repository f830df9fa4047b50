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
