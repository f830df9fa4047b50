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
    [ordering]         # optional: a coefficient's order in ε at second order (default: derive.declaration)
    alpha = 2

declares y'' + y + Σ coefficient·monomial = s·(b1 y(t−τ) + b2 ẏ(t−τ)) + F0 sin(Ω t).  Monomials are in the
grammar of ``derive.declaration.parse_monomial`` (y^i v^j with 1 <= i + j <= 3, y*|y|, v*|v|); nothing of
the file is evaluated.  ``[values]`` gives every term's coefficient (a term of the paper's own, ``lam = "y^3"``,
``alpha = "v"``, ``beta = "v^3"``, defaults to the paper's car) and may set b1, b2, tau, F0, Omega and
feedback_sign too.  ``[ordering]`` overrides the power of ε (1 or 2; 0, not small, is refused) that the
second-order primary resonance gives a small coefficient, a term's, b1, b2 or F0
(``derive.declaration.ordering_with``; the default: every one at ε, or with a quadratic term that term at ε and
everything else at ε²); first order keeps Section 5's, every one at ε.

On first use the declaration is derived (``derive.declaration.field_functions``: the field and its
Jacobians) and emitted like ``generated/`` into the cache, ``<qcar cache>/models/<key>/``, where the key is
the sha256 of the declaration, qcar's version and the derivations' sources: a later run, or another process
at the same time, loads the same files (they are written into a temporary directory renamed into place,
so a reader never sees half of them).  ``QCAR_NO_CACHE=1``: a temporary directory of this process.
"""

from __future__ import annotations

import atexit
import functools
import hashlib
import importlib.util
import json
import os
import shutil
import sys
import tempfile
from pathlib import Path

from qcar.errors import InputError
from qcar.model import MAX_COEFFICIENT, DeclaredModel, ModelSpec

__all__ = ["read_model_file", "spec_from_file", "load", "loaded", "check_values", "derive_files", "generated_module",
           "FORMAT"]

FORMAT = "qcar-declared-model/1"
MAX_MODEL_FILE_BYTES = 64 * 1024
"""A model file is a few lines; anything larger is refused unread."""

_LOADED: dict[str, ModelSpec] = {}
_DIRS: dict[str, Path] = {}
_PARTS: dict = {}


def read_model_file(path) -> tuple[str, dict, dict, dict]:
    """``(name, terms, values, ordering)`` of a model file, its structure checked (one sentence on the first fault).

    ``terms`` maps coefficient names to monomial texts; ``values`` maps coefficient names to finite numbers;
    ``ordering`` (its optional ``[ordering]``) maps coefficient names to their power of ε at second order, checked
    against the declaration by :func:`check_values`.
    Checked here: the file's size, nesting and number length (``qcar.io.read_toml``), its tables, and that each
    number is one a double holds as written (``qcar.validation.exact_number``: no overflow, no underflow, no
    subnormal) and at most ``MAX_COEFFICIENT`` in magnitude.  The declaration itself (the grammar of each
    monomial, each name) and which coefficients ``[values]`` may name are checked by :func:`loaded` before the
    model is derived (:func:`check_values`), and by :func:`derive_files` first.
    """
    import decimal

    from qcar.io import read_toml
    from qcar.validation import exact_number

    data = read_toml(path, "--model", max_bytes=MAX_MODEL_FILE_BYTES, parse_float=decimal.Decimal)
    where = f"--model {str(path)!r}"
    extra = sorted(set(data) - {"model", "terms", "values", "ordering"})
    if extra:
        raise InputError(f"{where} has a section [{extra[0]}]; a model file has [model], [terms], [values] and "
                         "optionally [ordering]")
    ordering = data.get("ordering", {})
    if not isinstance(ordering, dict):
        raise InputError(f"{where}: [ordering] is a table of coefficient = power of epsilon (0, 1 or 2)")
    for key, power in ordering.items():
        if isinstance(power, bool) or not isinstance(power, int) or power not in (0, 1, 2):
            shown = float(power) if isinstance(power, decimal.Decimal) else power
            raise InputError(f"{where}: [ordering] {key} = {shown!r}: the order in epsilon is 0, 1 or 2 (an integer)")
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
    out = {}
    for key, val in values.items():
        if isinstance(val, bool) or not isinstance(val, (int, decimal.Decimal)) or (
                isinstance(val, decimal.Decimal) and not val.is_finite()):
            shown = float(val) if isinstance(val, decimal.Decimal) else repr(val)
            raise InputError(f"{where}: [values] {key} = {shown} is not a finite number")
        x = exact_number(f"{where}: [values] {key}", val)
        if abs(x) > MAX_COEFFICIENT:
            raise InputError(f"{where}: [values] {key} = {x:g} is beyond the {MAX_COEFFICIENT:g} a coefficient of "
                             "a dimensionless model can be")
        out[key] = x
    return model["name"], dict(terms), out, dict(ordering)


EAGER = ("declaration.py", "model.py")
"""The generated modules derived when a model is first loaded; the others on first request (:data:`LAZY`)."""

LAZY = ("chart", "hopf", "melnikov", "resonance", "resonance2", "resonance2_hard")
"""The generated parts of a model derived on first request: its D-subdivision curves, its Hopf normal form, its
conservative part and perturbation (Section 4), its hard-forced resonances and cusp systems (Section 5), its
primary resonance and its hard-forced resonances to second order."""


def derive_files(name: str, terms: dict, parts=None, ordering=None) -> dict[str, str]:
    """The generated modules of a declared model: ``{"declaration.py": tables, "model.py": field, "chart.py":
    D-subdivision curves, "hopf.py": Hopf normal form, "melnikov.py": its conservative part and perturbation
    (``derive.declared_melnikov``), "resonance.py": its superharmonic and subharmonic resonances and the cusp
    systems, "resonance2.py": its primary resonance to second order, "resonance2_hard.py": its superharmonic and
    subharmonic resonances to second order}`` (``parts``: only these file names; default
    all; ``ordering``: the model file's ``[ordering]``, the powers of ε second order gives its coefficients).

    Raises
    ------
    InputError
        If the declaration is not well formed (a monomial outside the grammar, a name that is taken, ...).
    """
    from derive import declaration, emit

    try:
        decl = declaration.user_declaration(name, terms)
        declaration.ordering_with(decl, ordering)
    except declaration.DeclarationError as exc:
        raise InputError(f"--model: {exc}") from None
    doc = f"Tables of the declared model {decl.name!r}: its coefficients, terms and resonances."
    want = set(parts) if parts is not None else None
    out = {}
    if want is None or "declaration.py" in want:
        out["declaration.py"] = emit.render_tables("declaration", "derive.declaration (a user's model)", doc,
                                                   decl.tables())
    if want is None or "model.py" in want:
        out["model.py"] = emit.render_module("model", "derive.declaration (a user's model)",
                                             f"Numeric evaluators of the declared model {decl.name!r}",
                                             declaration.field_functions(decl) + declaration.stability_functions(decl)
                                             + declaration.averaging_functions(decl))
    # Section 3's chart (the D-subdivision curves) and the Hopf normal form at F0 = 0: derived on first request
    # (SymPy work of some seconds, the multiple-scales expansion most, that most analyses never need)
    if want is None or "chart.py" in want:
        from derive import dsubdivision

        out["chart.py"] = emit.render_module("chart", "derive.dsubdivision (a user's model)",
                                             f"D-subdivision curves of the declared model {decl.name!r}",
                                             dsubdivision.chart_functions(decl))
    if want is None or "hopf.py" in want:
        from derive import declared_hopf

        out["hopf.py"] = emit.render_module("hopf", "derive.declared_hopf (a user's model)",
                                            f"Hopf normal form of the declared model {decl.name!r}",
                                            declared_hopf.hopf_functions(decl))
    if want is None or "melnikov.py" in want:
        from derive import declared_melnikov

        out["melnikov.py"] = emit.render_module("melnikov", "derive.declared_melnikov (a user's model)",
                                                f"Conservative part and perturbation of the declared model "
                                                f"{decl.name!r} (its Melnikov analysis)",
                                                declared_melnikov.melnikov_functions(decl))
    if want is None or "resonance.py" in want:
        # the superharmonic and subharmonic resonances (hard forcing) and the primary's cusp system
        out["resonance.py"] = emit.render_module("resonance", "derive.declaration (a user's model)",
                                                 f"Hard-forced resonances and cusps of the declared model "
                                                 f"{decl.name!r}",
                                                 declaration.hard_resonance_functions(decl)
                                                 + declaration.primary_cusp_functions(decl))
    if (want is None or "resonance2.py" in want) and all(tm.monomial.smooth for tm in decl.terms):
        # the primary resonance to second order at the model's ordering (derive.multiple_scales2)
        from derive import multiple_scales2

        out["resonance2.py"] = emit.render_module("resonance2", "derive.multiple_scales2 (a user's model)",
                                                  f"The primary resonance to second order of the declared model "
                                                  f"{decl.name!r}", multiple_scales2.declared_functions(decl, ordering),
                                                  tables=multiple_scales2.generated_tables(decl, ordering))
    if (want is None or "resonance2_hard.py" in want) and all(tm.monomial.smooth for tm in decl.terms):
        # the hard-forced resonances to second order, F0 O(1) and the rest at the model's ordering: a part of its own,
        # whose derivation (16 s cold for the paper's terms, benchmarks/results/bench_declared_hard.md) the
        # primary's analyses do not wait for
        from derive import multiple_scales2

        out["resonance2_hard.py"] = emit.render_module(
            "resonance2_hard", "derive.multiple_scales2 (a user's model)",
            f"The superharmonic and subharmonic resonances to second order of the declared model {decl.name!r}",
            multiple_scales2.declared_hard_functions(decl, ordering),
            tables=multiple_scales2.declared_hard_tables(decl, ordering))
    return out


def _key(name: str, terms: dict, ordering=None) -> str:
    import sympy

    from derive import cache
    from qcar import __version__

    what = {"format": FORMAT, "qcar": __version__, "sympy": sympy.__version__, "derive": cache.source_key(),
            "name": name, "terms": terms}
    if ordering:        # a model file's [ordering] is part of what its second order is (absent: the keys of before)
        what["ordering"] = dict(sorted(ordering.items()))
    text = json.dumps(what, sort_keys=False)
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
    files = derive_files(name, terms, parts=EAGER)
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


def _spec(name: str, terms: dict, source: str, ordering=None) -> ModelSpec:
    """The :class:`qcar.model.ModelSpec` of a declaration: derived on first use (cached), loaded once a process."""
    key = _key(name, terms, ordering)
    if key not in _LOADED:
        where = _materialise(key, name, terms)
        _DIRS[key] = where
        decl = _import(where / "declaration.py", f"qcar_declared_{key[:16]}_declaration")
        field = _import(where / "model.py", f"qcar_declared_{key[:16]}_model")
        tables = {k: getattr(decl, k) for k in decl.__all__}
        _LOADED[key] = ModelSpec(name=tables["MODEL_NAME"], key=key, tables=tables, field=field, source=source,
                                 parts=functools.partial(_part, key, name, dict(terms), dict(ordering or {})))
    return _LOADED[key]




def _part(key: str, name: str, terms: dict, ordering: dict, part: str):
    """The generated module ``part`` (one of :data:`LAZY`) of a loaded model: derived into its cache directory on
    first request (written to a temporary file renamed into place, so a concurrent reader sees all of it or none)."""
    fname = f"{part}.py"
    if part not in LAZY:
        raise InputError(f"a declared model has no generated part {part!r}")
    if (key, part) not in _PARTS:
        where = _DIRS[key]
        path = where / fname
        if not path.is_file():
            text = derive_files(name, terms, parts=(fname,), ordering=ordering)[fname]
            fd, tmp = tempfile.mkstemp(dir=where, prefix=f".{part}-", suffix=".tmp")
            with os.fdopen(fd, "w", encoding="utf-8") as fh:
                fh.write(text)
            os.replace(tmp, path)
        _PARTS[key, part] = _import(path, f"qcar_declared_{key[:16]}_{part}")
    return _PARTS[key, part]


def generated_module(model, name: str):
    """The declared model's generated module ``name`` (one of :data:`LAZY`, e.g. ``"melnikov"``), derived on first
    request (``ModelSpec.part``)."""
    return model.spec.part(name)


def spec_from_file(path) -> ModelSpec:
    """The :class:`qcar.model.ModelSpec` of a model file: read, derived on first use (cached), loaded."""
    name, terms, _, ordering = read_model_file(path)
    return _spec(name, terms, str(path), ordering)


def load(path, **coefficients) -> DeclaredModel:
    """The declared model of a model file with its ``[values]``, any of them overridden by ``coefficients``."""
    return loaded(path, read_model_file(path), **coefficients)


def loaded(path, contents, **coefficients) -> DeclaredModel:
    """As :func:`load`, from the file's ``contents`` as :func:`read_model_file` gave them (read once).

    The values are validated against the declaration's coefficients before the model is derived (a coefficient
    it does not have, a value missing, outside its domain or too large: one sentence, no SymPy work)."""
    name, terms, values, ordering = contents
    merged = {**values, **coefficients}
    if not _cached(name, terms, ordering):   # a cached model was checked when derived; DeclaredModel checks values
        check_values(name, terms, merged, where=f"--model {str(path)!r}", ordering=ordering)
    return DeclaredModel(_spec(name, terms, str(path), ordering), **merged)


def _cached(name: str, terms: dict, ordering=None) -> bool:
    """Whether the declaration's generated files are loaded or in the cache (so that loading it derives nothing)."""
    from derive import cache

    key = _key(name, terms, ordering)
    if key in _LOADED:
        return True
    root = cache.cache_dir()
    final = None if root is None else root / "models" / key[:32]
    return final is not None and (final / "model.py").is_file() and (final / "declaration.py").is_file()


def check_values(name: str, terms: dict, values: dict, where: str = "--model", ordering=None) -> dict:
    """``qcar.model.declared_values`` of the declaration ``name``, ``terms`` with ``values``, from the
    declaration's own table of coefficients (``derive.declaration.user_declaration``: the grammar of each
    monomial, each name): what deriving the model and :class:`qcar.model.DeclaredModel` would refuse, refused
    before any SymPy work."""
    from derive import declaration
    from qcar.model import declared_values

    try:
        decl = declaration.user_declaration(name, terms)
        declaration.ordering_with(decl, ordering)
    except declaration.DeclarationError as exc:
        raise InputError(f"{where}: {exc}") from None
    return declared_values(decl.name, decl.tables()["COEFFICIENTS"], MAX_COEFFICIENT, values)


def declared_model(declaration: dict, values: dict, **fixed) -> DeclaredModel:
    """The declared model of a declaration ``{"name", "terms"}`` (as a sweep's manifest records it), with the
    entries of ``values`` that are its coefficients (and ``fixed``): how a sweep's worker rebuilds its model."""
    spec = _spec(declaration["name"], dict(declaration["terms"]), "a sweep's manifest")
    return DeclaredModel(spec, **{k: values[k] for k in spec.coefficients if k in values}, **fixed)
