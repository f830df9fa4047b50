"""Writing outputs all-or-nothing: check the target first, write to a temporary file, rename."""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

from qcar.errors import InputError


def writable_file(path, name: str = "output path") -> Path:
    """Check that ``path`` can be created before any work starts.

    Raises
    ------
    InputError
        If the parent directory does not exist or is not writable, or the
        path is a directory.
    """
    p = Path(path)
    parent = p.parent if str(p.parent) else Path(".")
    if p.is_dir():
        raise InputError(f"{name} {str(p)!r} is a directory, not a file")
    if not parent.is_dir():
        raise InputError(f"{name} {str(p)!r} cannot be written: directory {str(parent)!r} does not exist")
    if not os.access(parent, os.W_OK):
        raise InputError(f"{name} {str(p)!r} cannot be written: directory {str(parent)!r} is not writable")
    return p


def writable_dir(path, name: str = "output directory") -> Path:
    """Create ``path`` (and parents) if needed and check it is writable."""
    p = Path(path)
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{name} {str(p)!r} cannot be created: {exc.strerror}") from None
    if not os.access(p, os.W_OK):
        raise InputError(f"{name} {str(p)!r} is not writable")
    return p


@contextlib.contextmanager
def atomic_path(path, suffix=None):
    """Yield a temporary path beside ``path``; rename it onto ``path`` on success.

    On an exception the temporary file is removed and ``path`` is untouched.
    """
    p = Path(path)
    fd, tmp = tempfile.mkstemp(dir=p.parent if str(p.parent) else ".", prefix=f".{p.name}.",
                               suffix=suffix if suffix is not None else p.suffix)
    os.close(fd)
    try:
        yield Path(tmp)
        # mkstemp makes the file private (0600); give it the mode a plain open() would.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, p)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def write_text(path, text: str) -> Path:
    """Write text atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


def save_npy(path, array) -> Path:
    """Save a numpy array atomically."""
    import numpy as np

    with atomic_path(path, suffix=".npy") as tmp:
        with open(tmp, "wb") as fh:
            np.save(fh, array)
    return Path(path)


def write_csv(path, columns, rows) -> Path:
    """Write a table atomically as CSV: a header of ``columns``, then one line per row.

    ``rows`` holds sequences (in column order) or dicts (by column name).
    Floats are written in their shortest form that reads back exactly (``repr``),
    booleans as true/false, None and NaN as an empty cell.
    """
    import csv
    import math

    def cell(v):
        if v is None or (isinstance(v, float) and math.isnan(v)):
            return ""
        if isinstance(v, bool) or type(v).__name__ == "bool_":
            return "true" if v else "false"
        if isinstance(v, float) or type(v).__name__.startswith("float"):
            return repr(float(v))
        return str(v)

    with atomic_path(path, suffix=".csv") as tmp:
        with open(tmp, "w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(columns)
            for row in rows:
                vals = [row.get(c) for c in columns] if isinstance(row, dict) else list(row)
                w.writerow([cell(v) for v in vals])
    return Path(path)
