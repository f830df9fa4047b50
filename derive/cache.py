"""A cache of derived results between runs, in the user's cache directory.

Deriving every section takes tens of seconds and judging the registry a
minute; neither changes unless ``derive/`` does.  An entry is stored under a
key made of the sha256 of every file of ``derive/`` and the versions of
Python, SymPy and mpmath, so it is only ever read back by exactly the code and
libraries that wrote it: a cache can make a run faster, never change what it
says.  Entries are pickles written atomically (temporary file, then rename);
an unreadable or corrupt entry is ignored with a note on stderr and
recomputed.

Where: ``$QCAR_CACHE_DIR``, else ``$XDG_CACHE_HOME/qcar``, else
``~/.cache/qcar``.  ``QCAR_NO_CACHE=1`` turns it off.
"""

from __future__ import annotations

import hashlib
import os
import pickle
import sys
import tempfile
from functools import lru_cache
from pathlib import Path

DERIVE_DIR = Path(__file__).resolve().parent
FORMAT = "qcar-derive-cache/1"


def cache_dir() -> Path | None:
    """The cache directory, or None when caching is off."""
    if os.environ.get("QCAR_NO_CACHE", "") not in ("", "0"):
        return None
    if os.environ.get("QCAR_CACHE_DIR"):
        return Path(os.environ["QCAR_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "qcar"


@lru_cache(maxsize=1)
def source_key() -> str:
    """sha256 of every file of derive/ (by relative path) and the versions the results depend on."""
    import mpmath
    import sympy

    h = hashlib.sha256()
    h.update(f"{FORMAT}\npython {sys.version}\nsympy {sympy.__version__}\nmpmath {mpmath.__version__}\n".encode())
    for p in sorted(DERIVE_DIR.rglob("*.py")):
        h.update(str(p.relative_to(DERIVE_DIR)).encode() + b"\0")
        h.update(p.read_bytes() + b"\0")
    return h.hexdigest()


def _path(name: str) -> Path | None:
    d = cache_dir()
    return None if d is None else d / f"{name}-{source_key()[:32]}.pickle"


def load(name: str):
    """The cached object ``name`` for the current derive/ sources, or None (absent, off, or unreadable)."""
    path = _path(name)
    if path is None or not path.is_file():
        return None
    try:
        with open(path, "rb") as fh:
            tag, key, obj = pickle.load(fh)
        if tag != FORMAT or key != source_key():
            raise ValueError("written for other sources")
        return obj
    except Exception as exc:  # a cache is an optimisation: whatever is wrong with it, recompute
        print(f"qcar: ignoring the unreadable cache entry {path} ({type(exc).__name__}: {exc}); recomputing",
              file=sys.stderr)
        return None


def store(name: str, obj) -> None:
    """Cache ``obj`` under ``name`` for the current sources (atomically; a failure to write is only a note)."""
    path = _path(name)
    if path is None:
        return
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as fh:
                pickle.dump((FORMAT, source_key(), obj), fh, protocol=pickle.HIGHEST_PROTOCOL)
            os.replace(tmp, path)
        except BaseException:
            with __import__("contextlib").suppress(FileNotFoundError):
                os.unlink(tmp)
            raise
    except (OSError, pickle.PicklingError, TypeError) as exc:
        print(f"qcar: could not write the cache entry {path} ({exc}); continuing without it", file=sys.stderr)


def cached(name: str, compute):
    """``load(name)``, or ``compute()`` stored under ``name``."""
    obj = load(name)
    if obj is None:
        obj = compute()
        store(name, obj)
    return obj


def persistent(fn):
    """A derivation cached in this process (``lru_cache``) and between processes (this cache).

    ``fn`` takes hashable arguments whose ``repr`` names them (a resonance's name); its result is stored under
    ``derivation-<module>.<name>-<args>`` for the current derive/ sources, so a later process (a test worker, a
    command) loads what ``qcar derive`` derived instead of deriving it again.  ``fn.__wrapped__`` is the
    uncached derivation (for a test that derives afresh, e.g. after changing an input).
    """
    import functools

    label = f"derivation-{fn.__module__}.{fn.__qualname__}"

    @functools.lru_cache(maxsize=None)
    def cached_fn(*args):
        return cached(label + "".join(f"-{a!r}" for a in args), lambda: fn(*args))

    functools.update_wrapper(cached_fn, fn)
    cached_fn.__wrapped__ = fn
    return cached_fn
