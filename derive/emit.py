"""The emitter: SymPy results -> ``generated/*.py`` (numpy-only, committed).

Determinism is the point (SymForce and ACTS commit generated code and diff
it): explicit ordered argument lists, ``sympy.cse`` with a prefixed symbol
generator in canonical order, fully qualified ``numpy.`` names, no
timestamps.  ``check`` regenerates into a temporary directory and diffs.

This is the only module in ``derive/`` that touches files.
"""

from __future__ import annotations

import difflib
import os
import re
import tempfile
from dataclasses import dataclass
from pathlib import Path

import sympy as sp
from sympy.printing.numpy import NumPyPrinter

REPO_ROOT = Path(__file__).resolve().parent.parent
GENERATED_DIR = REPO_ROOT / "generated"
DOCS_DIR = REPO_ROOT / "docs"
DERIVATIONS_DOC = "derivations.md"
REGENERATE = "qcar derive   (or, from the repository root: python -m derive)"


def pinned_sympy_version() -> str:
    """The exact SymPy version pinned in pyproject.toml (or the installed metadata)."""
    pyproject = REPO_ROOT / "pyproject.toml"
    if pyproject.exists():
        text = pyproject.read_text()
    else:  # installed without the source tree
        from importlib.metadata import requires
        text = "\n".join(requires("qcar") or [])
    match = re.search(r"sympy==([0-9][0-9A-Za-z.]*)", text)
    if not match:
        raise RuntimeError("pyproject.toml does not pin sympy exactly (sympy==X.Y.Z)")
    return match.group(1)


def require_pinned_sympy() -> None:
    """Refuse to emit with any SymPy but the pinned one (output would silently differ)."""
    want = pinned_sympy_version()
    if sp.__version__ != want:
        raise RuntimeError(
            f"the emitter needs SymPy {want} exactly (found {sp.__version__}); "
            f"install it with: pip install sympy=={want}"
        )


@dataclass(frozen=True)
class FunctionSpec:
    """One numeric function to emit.

    Parameters
    ----------
    name : str
        Python name of the function.
    args : tuple of (sympy.Symbol, str)
        The ordered argument list: each symbol and the argument name it gets.
        Every free symbol of ``outputs`` must be among them (PyDy refuses an
        incomplete argument sequence, and so does this emitter).
    outputs : tuple of sympy.Expr
        What it returns: a single value for one output, a tuple otherwise.
    summary : str
        One-line docstring summary.
    equation : str
        The paper equation it evaluates (cited in the docstring).
    returns : tuple of str
        A short name for each output, for the docstring.
    """

    name: str
    args: tuple
    outputs: tuple
    summary: str
    equation: str
    returns: tuple

    def __post_init__(self):
        names = [n for _, n in self.args]
        if len(set(names)) != len(names):
            raise ValueError(f"{self.name}: repeated argument names {names}")
        if len(self.returns) != len(self.outputs):
            raise ValueError(f"{self.name}: {len(self.outputs)} outputs but {len(self.returns)} return names")
        known = {s for s, _ in self.args}
        free = set().union(*(sp.sympify(o).free_symbols for o in self.outputs))
        missing = sorted(str(s) for s in free - known)
        if missing:
            raise ValueError(f"{self.name}: outputs use symbols missing from the argument list: {missing}")


def _printer() -> NumPyPrinter:
    return NumPyPrinter({"fully_qualified_modules": True, "allow_unknown_functions": False})


def render_function(spec: FunctionSpec) -> str:
    """Python source of one function (no imports)."""
    rename = {sym: sp.Symbol(name) for sym, name in spec.args}
    outs = [sp.sympify(o).xreplace(rename) for o in spec.outputs]
    temps, reduced = sp.cse(outs, symbols=sp.numbered_symbols("_c"), order="canonical")
    printer = _printer()
    arg_names = [n for _, n in spec.args]
    lines = [f"def {spec.name}({', '.join(arg_names)}):"]
    doc = [
        f'    """{spec.summary}',
        "",
        f"    Evaluates {spec.equation}.",
        "",
        "    Arguments, in order: " + ", ".join(arg_names) + ".",
        "    All may be numpy arrays that broadcast together.",
        "",
        "    Returns",
        "    -------",
        "    " + ", ".join(spec.returns),
        '    """',
    ]
    lines += doc
    for sym, expr in temps:
        lines.append(f"    {printer.doprint(sym)} = {printer.doprint(expr)}")
    # An output free of every argument is broadcast against the first one, so
    # results keep the arguments' shape (and stay scalar-friendly for numba).
    first = arg_names[0]
    rendered = []
    for expr in reduced:
        text = printer.doprint(expr)
        if not expr.free_symbols:
            text = f"{text} + 0.0 * {first}"
        rendered.append(text)
    if len(rendered) == 1:
        lines.append(f"    return {rendered[0]}")
    else:
        lines.append("    return (")
        lines += [f"        {r}," for r in rendered]
        lines.append("    )")
    return "\n".join(lines) + "\n"


def _header(derive_module: str) -> str:
    return (
        f"# Generated by derive.emit from {derive_module} with SymPy {sp.__version__}.\n"
        f"# Regenerate with: {REGENERATE}\n"
        "# Do not edit by hand: `qcar derive --check` fails on any difference.\n"
    )


def render_module(name: str, derive_module: str, doc: str, specs: list[FunctionSpec]) -> str:
    """Source of one generated module."""
    parts = [_header(derive_module), f'"""{doc}"""\n', "import numpy\n"]
    names = ", ".join(repr(s.name) for s in specs)
    parts.append(f"__all__ = [{names}]\n")
    for spec in specs:
        parts.append("\n" + render_function(spec))
    return "\n".join(parts)


def render_all() -> dict[str, str]:
    """Every generated file: ``{filename: source}``, in a fixed order."""
    from derive.rederived import section_modules

    require_pinned_sympy()
    files: dict[str, str] = {}
    listed = []
    for mod in section_modules():
        specs = mod.generated_functions()
        if not specs:
            continue
        first_line = (mod.__doc__ or mod.__name__).strip().splitlines()[0]
        files[f"{mod.GENERATED_NAME}.py"] = render_module(
            mod.GENERATED_NAME, mod.__name__, f"Numeric evaluators for {first_line}", specs
        )
        listed.append(mod.GENERATED_NAME)
    init = (
        _header("derive.emit")
        + '"""Numeric modules emitted from derive/; imported only by qcar."""\n\n'
        + f"__all__ = {listed!r}\n"
    )
    files["__init__.py"] = init
    return dict(sorted(files.items()))


def render_docs() -> dict[str, str]:
    """The documents emitted beside generated/: ``{filename: text}`` for ``docs/``."""
    from derive.render import derivations_markdown

    require_pinned_sympy()
    return {DERIVATIONS_DOC: derivations_markdown()}


def _write_atomic(target: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as fh:
        fh.write(text)
    os.chmod(tmp, 0o666 & ~_umask())
    os.replace(tmp, target)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_all(directory: Path = GENERATED_DIR, docs_dir: Path | None = DOCS_DIR, rendered=None) -> list[Path]:
    """Write every generated file (and the rendered derivations) atomically; remove stale generated files.

    Parameters
    ----------
    directory : Path
        Where the numeric modules go (default ``generated/``).
    docs_dir : Path or None
        Where ``derivations.md`` goes (default ``docs/``); None: not written.
    rendered : (dict, dict), optional
        ``(render_all(), render_docs())`` already computed (rendering is the slow part).

    Returns
    -------
    list of Path
        The files written.
    """
    files, docs = rendered if rendered is not None else (render_all(), None)
    if docs_dir is None:
        docs = {}
    elif docs is None:
        docs = render_docs()
    directory.mkdir(parents=True, exist_ok=True)
    written = []
    for fname, text in files.items():
        target = directory / fname
        _write_atomic(target, text)
        written.append(target)
    for stale in directory.glob("*.py"):
        if stale.name not in files:
            stale.unlink()
    if docs:
        docs_dir.mkdir(parents=True, exist_ok=True)
        for fname, text in docs.items():
            _write_atomic(docs_dir / fname, text)
            written.append(docs_dir / fname)
    return written


def check(directory: Path = GENERATED_DIR, docs_dir: Path | None = DOCS_DIR, rendered=None) -> tuple[bool, str]:
    """Regenerate into a temporary directory and diff against ``directory`` (and ``docs_dir``).

    ``rendered``: as for :func:`write_all`.

    Returns
    -------
    (fresh, diff) : (bool, str)
        ``fresh`` is True when nothing differs; ``diff`` is a unified diff.
    """
    with tempfile.TemporaryDirectory() as tmp:
        gen, doc = Path(tmp) / "generated", Path(tmp) / "docs"
        write_all(gen, doc if docs_dir is not None else None, rendered=rendered)
        new = {f"generated/{p.name}": p.read_text() for p in sorted(gen.glob("*.py"))}
        new.update({f"docs/{p.name}": p.read_text() for p in sorted(doc.glob("*.md"))})
    old = {f"generated/{p.name}": p.read_text() for p in sorted(directory.glob("*.py"))} if directory.exists() else {}
    for key in (k for k in new if k.startswith("docs/")):  # only the documents the emitter writes
        path = docs_dir / key[len("docs/"):]
        if path.exists():
            old[key] = path.read_text()
    chunks = []
    for name in sorted(set(new) | set(old)):
        a, b = old.get(name, ""), new.get(name, "")
        if a != b:
            chunks.extend(difflib.unified_diff(
                a.splitlines(keepends=True), b.splitlines(keepends=True),
                fromfile=f"{name} (committed)", tofile=f"{name} (regenerated)",
            ))
    return (not chunks, "".join(chunks))
