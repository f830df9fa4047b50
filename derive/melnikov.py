"""Placeholder: this section's derivation is built by its own issue."""

GENERATED_NAME = "melnikov"


def rederived():
    """No entries re-derived yet."""
    return {}


def generated_functions():
    """Nothing emitted yet."""
    return []
