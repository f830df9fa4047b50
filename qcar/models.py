"""A user's own model: a model file (TOML) naming its terms, derived on first use, cached, and loaded.

The file::

    [model]
    name = "quadratic damper"
    [terms]            # coefficient = monomial in y and v = y'
    lam = "y^3"
    alpha = "v"
    beta = "v^3"
    c = "v*|v|"
    [values]           # defaults; any coefficient may be overridden (--coef NAME=VALUE)
    lam = 0.08
    alpha = 0.02
    beta = 0.0
    c = 0.05

declares y'' + y + Σ coefficient·monomial = s·(b1 y(t−τ) + b2 ẏ(t−τ)) + F0 sin(Ω t).  Monomials are in the
grammar of ``derive.declaration.parse_monomial`` (y^i v^j with 1 <= i + j <= 3, y*|y|, v*|v|); nothing of
the file is evaluated.  ``[values]`` gives every term's coefficient (a term of the paper's own, ``lam = "y^3"``,
``alpha = "v"``, ``beta = "v^3"``, defaults to the paper's car) and may set b1, b2, tau, F0, Omega and
feedback_sign too.

On first use the declaration is derived (``derive.declaration.field_functions``: the field and its
Jacobians) and emitted like ``generated/`` into the cache, ``<qcar cache>/models/<key>/``, where the key is
the sha256 of the declaration, qcar's version and the derivations' sources: a later run, or another process
at the same time, loads the same files (they are written into a temporary directory renamed into place,
so a reader never sees half of them).  ``QCAR_NO_CACHE=1``: a temporary directory of this process.
"""

from __future__ import annotations

import atexit
import hashlib
import importlib.util
import json
import math
import os
import shutil
import sys
import tempfile
from pathlib import Path

from qcar.errors import InputError
from qcar.model import DeclaredModel, ModelSpec

__all__ = ["read_model_file", "spec_from_file", "load", "loaded", "derive_files", "FORMAT"]

FORMAT = "qcar-declared-model/1"
MAX_MODEL_FILE_BYTES = 64 * 1024
"""A model file is a few lines; anything larger is refused unread."""

_LOADED: dict[str, ModelSpec] = {}


def read_model_file(path) -> tuple[str, dict, dict]:
    """``(name, terms, values)`` of a model file, its structure checked (one sentence on the first fault).

    ``terms`` maps coefficient names to monomial texts (checked by the grammar when derived); ``values`` maps
    coefficient names to finite numbers.
    """
    from qcar.io import read_toml

    data = read_toml(path, "--model", max_bytes=MAX_MODEL_FILE_BYTES)
    where = f"--model {str(path)!r}"
    extra = sorted(set(data) - {"model", "terms", "values"})
    if extra:
        raise InputError(f"{where} has a section [{extra[0]}]; a model file has [model], [terms] and [values]")
    for sec in ("model", "terms", "values"):
        if not isinstance(data.get(sec), dict):
            raise InputError(f"{where} has no [{sec}] table")
    model = data["model"]
    if set(model) != {"name"} or not isinstance(model["name"], str):
        raise InputError(f"{where}: [model] holds exactly one key, name = \"...\" (text)")
    terms, values = data["terms"], data["values"]
    for key, text in terms.items():
        if not isinstance(text, str):
            raise InputError(f"{where}: the term {key} = {text!r} is not text; write the monomial in quotes, "
                             "e.g. \"v*|v|\"")
    for key, val in values.items():
        if isinstance(val, bool) or not isinstance(val, (int, float)) or not math.isfinite(val):
            raise InputError(f"{where}: [values] {key} = {val!r} is not a finite number")
    return model["name"], dict(terms), {k: float(v) for k, v in values.items()}


def derive_files(name: str, terms: dict) -> dict[str, str]:
    """The generated modules of a declared model: ``{"declaration.py": tables, "model.py": field}``.

    Raises
    ------
    InputError
        If the declaration is not well formed (a monomial outside the grammar, a name that is taken, ...).
    """
    from derive import declaration, emit

    try:
        decl = declaration.user_declaration(name, terms)
    except declaration.DeclarationError as exc:
        raise InputError(f"--model: {exc}") from None
    doc = f"Tables of the declared model {decl.name!r}: its coefficients, terms and resonances."
    return {
        "declaration.py": emit.render_tables("declaration", "derive.declaration (a user's model)", doc,
                                             decl.tables()),
        "model.py": emit.render_module("model", "derive.declaration (a user's model)",
                                       f"Numeric evaluators of the declared model {decl.name!r}",
                                       declaration.field_functions(decl) + declaration.stability_functions(decl)
                                       + declaration.averaging_functions(decl)
                                       # the superharmonic and subharmonic resonances (hard forcing)
                                       + declaration.hard_resonance_functions(decl)
                                       + declaration.primary_cusp_functions(decl)),
    }


def _key(name: str, terms: dict) -> str:
    import sympy

    from derive import cache
    from qcar import __version__

    text = json.dumps({"format": FORMAT, "qcar": __version__, "sympy": sympy.__version__,
                       "derive": cache.source_key(), "name": name, "terms": terms}, sort_keys=False)
    return hashlib.sha256(text.encode()).hexdigest()


def _cache_root() -> Path:
    from derive import cache

    root = cache.cache_dir()
    if root is None:
        tmp = Path(tempfile.mkdtemp(prefix="qcar-models-"))
        atexit.register(shutil.rmtree, tmp, ignore_errors=True)
        return tmp
    return root / "models"


def _materialise(key: str, name: str, terms: dict) -> Path:
    """The directory of the model's generated files, written (atomically, as a whole) if absent."""
    root = _cache_root()
    final = root / key[:32]
    if (final / "model.py").is_file() and (final / "declaration.py").is_file():
        return final
    files = derive_files(name, terms)
    try:
        root.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(dir=root, prefix=".tmp-"))
    except OSError as exc:
        raise InputError(f"the model cache {str(root)!r} cannot be written ({(exc.strerror or str(exc)).lower()}); "
                         "set QCAR_CACHE_DIR to a writable directory or QCAR_NO_CACHE=1") from None
    for fname, text in files.items():
        (tmp / fname).write_text(text, encoding="utf-8")
    try:
        os.rename(tmp, final)
    except OSError:                 # another process put it there first: theirs is the same text
        shutil.rmtree(tmp, ignore_errors=True)
        if not (final / "model.py").is_file():
            raise
    return final


def _import(path: Path, modname: str):
    spec = importlib.util.spec_from_file_location(modname, path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[modname] = mod          # found by name again (numba's kernel cache imports it on loading)
    spec.loader.exec_module(mod)
    return mod


def _spec(name: str, terms: dict, source: str) -> ModelSpec:
    """The :class:`qcar.model.ModelSpec` of a declaration: derived on first use (cached), loaded once a process."""
    key = _key(name, terms)
    if key not in _LOADED:
        where = _materialise(key, name, terms)
        decl = _import(where / "declaration.py", f"qcar_declared_{key[:16]}_declaration")
        field = _import(where / "model.py", f"qcar_declared_{key[:16]}_model")
        tables = {k: getattr(decl, k) for k in decl.__all__}
        _LOADED[key] = ModelSpec(name=tables["MODEL_NAME"], key=key, tables=tables, field=field, source=source)
    return _LOADED[key]


def spec_from_file(path) -> ModelSpec:
    """The :class:`qcar.model.ModelSpec` of a model file: read, derived on first use (cached), loaded."""
    name, terms, _ = read_model_file(path)
    return _spec(name, terms, str(path))


def load(path, **coefficients) -> DeclaredModel:
    """The declared model of a model file with its ``[values]``, any of them overridden by ``coefficients``."""
    return loaded(path, read_model_file(path), **coefficients)


def loaded(path, contents, **coefficients) -> DeclaredModel:
    """As :func:`load`, from the file's ``contents`` as :func:`read_model_file` gave them (read once)."""
    name, terms, values = contents
    return DeclaredModel(_spec(name, terms, str(path)), **{**values, **coefficients})
