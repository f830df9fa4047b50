"""The one exception type for bad input.

``InputError`` is what every check in qcar raises when a caller asks for
something outside the allowed range (a negative delay, NaN, an empty grid, an
unwritable path, a request too big for the machine).  It is a ``ValueError``,
so ``except ValueError`` in user code keeps working; the command line turns
it, and only it, into one sentence on stderr and exit code 2.  Any other
exception is a bug and shows as one (a traceback, exit code 1).
"""

from __future__ import annotations


class InputError(ValueError):
    """Bad input: one sentence naming the parameter and the allowed range."""
