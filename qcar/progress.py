"""Progress bars on stderr, made in one place: a tqdm bar on a terminal, nothing when stderr is a file or pipe.

A tqdm bar redraws itself with carriage returns; in a log file (``qcar basin ... 2> run.log``) that is
thousands of overwritten lines, so where stderr is not a terminal the bar is disabled (the command's notes and
results are written as before).
"""

from __future__ import annotations

import sys


def stderr_is_terminal() -> bool:
    """Whether stderr is an interactive terminal (False for a file, a pipe, or no stderr at all)."""
    isatty = getattr(sys.stderr, "isatty", None)
    try:
        return bool(isatty and isatty())
    except (ValueError, OSError):   # a closed or detached stream
        return False


def progress_bar(**kwargs):
    """A tqdm bar on stderr, disabled unless stderr is a terminal; ``kwargs`` go to ``tqdm`` (total, desc, unit, ...).

    A disabled bar takes the same calls (update, close, set_description, ...) and draws nothing.
    """
    from tqdm import tqdm

    return tqdm(file=sys.stderr, disable=not stderr_is_terminal(), **kwargs)
