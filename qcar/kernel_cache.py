"""numba's on-disk kernel cache, keyed on every source a kernel compiles in.

numba stamps a cached kernel with the file that defines it (its content in recent releases, its
modification time and size in older ones) and nothing else, so a kernel in ``qcar/dde.py`` that
calls ``generated.model.rhs`` would reuse stale machine code after ``qcar derive`` rewrote the
right-hand side (a documented limit of numba's cache invalidation).  :func:`cache_keyed_on` registers,
for a kernel file, the functions it compiles in; a cache locator placed first in numba's list then
stamps that file's kernels with numba's own stamp *and* the sha256 of those functions' sources.
A changed source is a different stamp: numba compiles afresh and replaces the entry, and nothing
has to be pasted by hand after a regeneration.

If numba's caching internals are not what this module expects (``numba.core.caching.CacheImpl``, or
``_CacheImpl`` before numba 0.61, with its list of locator classes), or ``NUMBA_CACHE_LOCATOR_CLASSES``
replaces that list, :func:`cache_keyed_on` returns False and the kernels are compiled in every process,
with a warning: slower, never stale.
"""

from __future__ import annotations

import hashlib
import inspect
import os
import warnings

__all__ = ["cache_keyed_on", "depends", "sources_sha256"]

_DEPENDS: dict[str, tuple] = {}
_GLOBAL = "__kernel_cache_sources__"


def sources_sha256(*functions) -> str | None:
    """sha256 of the modules and sources of ``functions`` (None if a source is unavailable).

    The module's name is part of it: a cached kernel refers to the functions it calls by their module, which
    must be importable under that name when the kernel is loaded again.
    """
    try:
        text = "".join(f"{f.__module__}\n{inspect.getsource(f)}" for f in functions)
    except (OSError, TypeError):
        return None
    return hashlib.sha256(text.encode()).hexdigest()


def _impl():
    from numba.core import caching

    return getattr(caching, "CacheImpl", None) or caching._CacheImpl


def _locator_class():
    from numba.core import caching

    base = caching._CacheLocator

    class DependencyStampedLocator(base):
        """numba's usual locator for a registered kernel file, its stamp extended by the compiled-in sources."""

        def __init__(self, inner, extra):
            self._inner, self._extra = inner, extra

        def ensure_cache_path(self):
            self._inner.ensure_cache_path()

        def get_cache_path(self):
            return self._inner.get_cache_path()

        def get_source_stamp(self):
            return (self._inner.get_source_stamp(), self._extra)

        def get_disambiguator(self):
            # one index per set of compiled-in sources: instances of one kernel file built on different fields
            # (a user's declared model beside the paper's) keep their own entries side by side
            return f"{self._inner.get_disambiguator()}-{self._extra[:12]}"

        @classmethod
        def from_function(cls, py_func, py_file):
            if os.path.abspath(py_file) not in _DEPENDS:
                return None
            functions = getattr(py_func, "__globals__", {}).get(_GLOBAL)
            if functions is None:
                return None
            extra = sources_sha256(*functions)
            if extra is None:           # a source numba cannot read: no cache for this kernel
                return None
            for other in _impl()._locator_classes:
                if other is cls:
                    continue
                inner = other.from_function(py_func, py_file)
                if inner is not None:
                    return cls(inner, extra)
            return None

    return DependencyStampedLocator


_INSTALLED: list = []


def _install() -> bool:
    if _INSTALLED:
        return True
    try:
        from numba.core import config

        classes = _impl()._locator_classes
        locator = _locator_class()
        if not isinstance(classes, list) or getattr(config, "CACHE_LOCATOR_CLASSES", None):
            return False
    except (ImportError, AttributeError):
        return False
    classes.insert(0, locator)
    _INSTALLED.append(locator)
    return True


def cache_keyed_on(module_globals: dict, *functions) -> bool:
    """Key the on-disk cache of the kernels of a module on the sources of ``functions`` too.

    Call at the top of the kernel module, before its first ``numba.njit(cache=...)``, with ``globals()`` and
    the functions the kernels compile in; use the result as ``cache=``.  The functions are kept in the
    module's globals, so several instances of one kernel file (each built on another field) are keyed apart.

    Returns
    -------
    bool
        True: the kernels may use numba's on-disk cache, keyed on their file and on ``functions``' sources.
        False (numba's internals have changed, or a source cannot be read): they must not, and a warning
        says so.
    """
    path = module_globals["__file__"]
    if sources_sha256(*functions) is None or not _install():
        names = ", ".join(getattr(f, "__name__", "?") for f in functions)
        warnings.warn(f"{os.path.basename(path)}: the kernel cache cannot be keyed on the sources of {names} with "
                      "this numba, so the kernels are compiled in every process (numba's on-disk cache is off)",
                      RuntimeWarning, stacklevel=2)
        return False
    module_globals[_GLOBAL] = tuple(functions)
    _DEPENDS[os.path.abspath(path)] = tuple(functions)     # the last instance's, for inspection
    return True


def depends(module) -> tuple:
    """The functions whose sources key the kernel cache of ``module`` (a kernel module)."""
    return vars(module).get(_GLOBAL, ())
