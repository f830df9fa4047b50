"""The emitter: SymPy results -> ``generated/*.py`` (numpy-only, committed).

Determinism is the point (SymForce and ACTS commit generated code and diff
it): explicit ordered argument lists, ``sympy.cse`` with a prefixed symbol
generator in canonical order, fully qualified ``numpy.`` names, no
timestamps.  ``check`` regenerates into a temporary directory and diffs.

No line is longer than ``MAX_LINE``: long statements are broken at their
top-level operators inside parentheses, or their long parts moved into
temporaries, without changing a single floating-point operation or its order
(see :func:`render_function`).

This is the only module in ``derive/`` that touches files.
"""

from __future__ import annotations

import difflib
import io
import os
import re
import tempfile
import textwrap
import tokenize
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import sympy as sp
from sympy.printing.numpy import NumPyPrinter

REPO_ROOT = Path(__file__).resolve().parent.parent
GENERATED_DIR = REPO_ROOT / "generated"
DOCS_DIR = REPO_ROOT / "docs"
DERIVATIONS_DOC = "derivations.md"
REGENERATE = "qcar derive   (or, from the repository root: python -m derive)"


def in_source_checkout() -> bool:
    """Whether derive/ sits in a source checkout (pyproject.toml and docs/ beside it), not an installed package."""
    return (REPO_ROOT / "pyproject.toml").is_file() and DOCS_DIR.is_dir()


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


MAX_LINE = 120
"""No line of generated/ is longer than this, docstrings included."""

_BODY = "    "
_OPEN, _CLOSE = "([{", ")]}"


def render_function(spec: FunctionSpec, width: int | None = MAX_LINE) -> str:
    """Python source of one function (no imports).

    Parameters
    ----------
    spec : FunctionSpec
    width : int or None
        Longest line (default ``MAX_LINE``); None: every statement on one line, the
        printer's text as it is (the reference the wrapped form is tested against).

    Notes
    -----
    Wrapping never changes the arithmetic: a statement too long is broken inside
    parentheses before its top-level + and − (one term per line) or, for a single
    product, before its * and /; a term or factor still too long has its longest
    bracketed part moved into a temporary ``_w<n>`` assigned just before, so the
    operations and their order are exactly the printer's (inlining the temporaries
    gives back the same syntax tree). A series in Horner form thus becomes one
    temporary per coefficient.
    """
    rename = {sym: sp.Symbol(name) for sym, name in spec.args}
    outs = [sp.sympify(o).xreplace(rename) for o in spec.outputs]
    temps, reduced = sp.cse(outs, symbols=sp.numbered_symbols("_c"), order="canonical")
    printer = _printer()
    arg_names = [n for _, n in spec.args]
    statements = [(f"{printer.doprint(sym)} = ", printer.doprint(expr)) for sym, expr in temps]
    # An output free of every argument is broadcast against the first one, so
    # results keep the arguments' shape (and stay scalar-friendly for numba).
    first = arg_names[0]
    rendered = []
    for expr in reduced:
        text = printer.doprint(expr)
        if not expr.free_symbols:
            text = f"{text} + 0.0 * {first}"
        rendered.append(text)
    lines = _signature(spec.name, arg_names, width) + _docstring(spec, arg_names, width)
    lines += _Body(width).lines(statements, rendered)
    return "\n".join(lines) + "\n"


def _signature(name: str, arg_names: list[str], width: int | None) -> list[str]:
    line = f"def {name}({', '.join(arg_names)}):"
    if width is None or len(line) <= width:
        return [line]
    return [f"def {name}("] + _fill(", ".join(arg_names) + ",", _BODY, width) + ["):"]


def _fill(text: str, indent: str, width: int | None, first: str | None = None) -> list[str]:
    """``text`` filled to ``width`` at ``indent`` (``first``: the first line's prefix instead)."""
    first = indent if first is None else first
    if width is None:
        return [first + text]
    return textwrap.wrap(text, width=width, initial_indent=first, subsequent_indent=indent,
                         break_long_words=False, break_on_hyphens=False) or [first.rstrip()]


def _docstring(spec: FunctionSpec, arg_names: list[str], width: int | None) -> list[str]:
    return [
        *_fill(spec.summary, _BODY, width, first=_BODY + '"""'),
        "",
        *_fill(f"Evaluates {spec.equation}.", _BODY, width),
        "",
        *_fill("Arguments, in order: " + ", ".join(arg_names) + ".", _BODY, width),
        _BODY + "All may be numpy arrays that broadcast together.",
        "",
        _BODY + "Returns",
        _BODY + "-------",
        *_fill(", ".join(spec.returns), _BODY, width),
        _BODY + '"""',
    ]


def _tokens(text: str) -> list:
    """The tokens of one printed expression (a single line), with their column offsets."""
    skip = (tokenize.NEWLINE, tokenize.NL, tokenize.ENDMARKER, tokenize.INDENT, tokenize.DEDENT)
    return [t for t in tokenize.generate_tokens(io.StringIO(text).readline) if t.type not in skip]


def _split(text: str, ops: tuple) -> list[tuple[str, int, int]]:
    """``[(op, start, end), …]``: the pieces of ``text`` between its top-level binary operators ``ops``.

    The first piece has op ""; + and − are binary only after an operand (a name, a
    number or a closing bracket), so a leading unary minus stays with its piece.
    """
    pieces, depth, start, op, prev = [], 0, 0, "", None
    for tok in _tokens(text):
        s = tok.string
        if tok.type == tokenize.OP and s in _OPEN:
            depth += 1
        elif tok.type == tokenize.OP and s in _CLOSE:
            depth -= 1
        elif depth == 0 and tok.type == tokenize.OP and s in ops and prev is not None and (
                prev.type in (tokenize.NAME, tokenize.NUMBER) or prev.string in _CLOSE):
            pieces.append((op, start, tok.start[1]))
            op, start = s, tok.end[1]
        prev = tok
    pieces.append((op, start, len(text)))
    return [(o, a + len(text[a:b]) - len(text[a:b].lstrip()), b - len(text[a:b]) + len(text[a:b].rstrip()))
            for o, a, b in pieces]


def _pieces(text: str, ops: tuple) -> list[tuple[str, str]]:
    """``[(op, piece text), …]`` of :func:`_split`."""
    return [(o, text[a:b]) for o, a, b in _split(text, ops)]


def _groups(text: str) -> list[tuple[int, int, bool]]:
    """Top-level bracketed parts of ``text``: (offset of the opening bracket, offset after the
    closing one, whether the brackets are a plain parenthesis rather than a call's or a list's)."""
    out, depth, start, plain, prev = [], 0, 0, False, None
    for tok in _tokens(text):
        s = tok.string
        if tok.type == tokenize.OP and s in _OPEN:
            if depth == 0:
                start = tok.start[1]
                plain = s == "(" and not (prev is not None and (prev.type == tokenize.NAME or prev.string in _CLOSE))
            depth += 1
        elif tok.type == tokenize.OP and s in _CLOSE:
            depth -= 1
            if depth == 0:
                out.append((start, tok.end[1], plain))
        prev = tok
    return out


class _Body:
    """Lays out a function body within ``width`` columns, moving long parts into temporaries."""

    PLACEHOLDER = "\x00"

    def __init__(self, width: int | None):
        self.width = width

    def lines(self, statements, outputs) -> list[str]:
        # temporaries are numbered in the order they are defined; their names' width is
        # reserved at the widest the function needs, so a layout never depends on a later name
        digits = 1
        while True:
            self.digits, self.count, self.out = digits, 0, []
            for lhs, text in statements:
                lines = self._statement(lhs, text)
                self.out.extend(lines)
            if len(outputs) == 1:
                lines = self._statement("return ", outputs[0])
            else:
                items = [self._element(text) for text in outputs]
                lines = [_BODY + "return ("] + [f"{_BODY}    {item}," for item in items] + [_BODY + ")"]
            self.out.extend(lines)
            if self.count <= 10**digits:
                return self.out
            digits = len(str(self.count - 1))

    def _fits(self, line: str) -> bool:
        return self.width is None or len(line) <= self.width

    def _statement(self, lhs: str, text: str) -> list[str]:
        """Lines of ``{lhs}{text}`` in the body; the temporaries it needs go to ``self.out`` first."""
        if self._fits(_BODY + lhs + text):
            return [_BODY + lhs + text]
        inner = _BODY + "    "
        lines, flat = self._block(text, self.width - len(inner))
        if self._fits(_BODY + lhs + flat):     # short enough once its long parts are temporaries
            return [_BODY + lhs + flat]
        return [_BODY + lhs + "("] + [inner + line for line in lines] + [_BODY + ")"]

    def _element(self, text: str) -> str:
        """One output of a returned tuple: itself if it fits, else a temporary."""
        return text if self._fits(f"{_BODY}    {text},") else self._hoist(text)

    def _block(self, text: str, avail: int) -> tuple[list[str], str]:
        """``text`` as lines of at most ``avail`` columns inside parentheses, and as one line.

        A sum is broken before its top-level + and −, a single product before its * and /.
        """
        terms = _pieces(text, ("+", "-"))
        if len(terms) > 1:
            parts = [(op, self._piece(op, term, avail, whole_term=True)) for op, term in terms]
            return [f"{op} {x}" if op else x for op, x in parts], "".join(
                f" {op} {x}" if op else x for op, x in parts)
        factors = _pieces(text, ("*", "/"))
        parts = [(op, self._piece(op, factor, avail, whole_term=False)) for op, factor in factors]
        return [f"{op} {x}" if op else x for op, x in parts], "".join(op + x for op, x in parts)

    def _piece(self, op: str, piece: str, avail: int, whole_term: bool) -> str:
        """``piece`` short enough for a line ``op piece``: its longest bracketed parts moved into
        temporaries until it fits; a term that still does not fit becomes a temporary itself
        (whose statement is then split at * and /)."""
        room = avail - (len(op) + 1 if op else 0)
        while len(piece) > room:
            groups = _groups(piece)
            if groups:
                a, b, plain = max(groups, key=lambda g: (g[1] - g[0], -g[0]))
                piece = piece[:a] + self._hoist_group(piece[a:b], plain) + piece[b:]
            elif whole_term and len(_split(piece, ("*", "/"))) > 1:
                piece = self._hoist(piece)
            else:
                raise ValueError(f"cannot fit into {room} columns: {piece[:80]}…")
        return piece

    def _hoist_group(self, group: str, plain: bool) -> str:
        """A bracketed part with its content (or its longest comma-separated item) as a temporary."""
        inner = group[1:-1]
        items = _split(inner, (",",))
        if plain and len(items) == 1:
            return self._hoist(inner)
        _, a, b = max(items, key=lambda it: (it[2] - it[1], -it[1]))
        return group[0] + inner[:a] + self._hoist(inner[a:b]) + inner[b:] + group[-1]

    def _hoist(self, text: str) -> str:
        """Assign ``text`` to a new temporary (its own temporaries first) and return its name."""
        placeholder = self.PLACEHOLDER * (2 + self.digits)
        lines = self._statement(f"{placeholder} = ", text)
        name = f"_w{self.count}"
        self.count += 1
        self.out.extend(line.replace(placeholder, name) for line in lines)
        return name


def _header(derive_module: str) -> str:
    return (
        f"# Generated by derive.emit from {derive_module} with SymPy {sp.__version__}.\n"
        f"# Regenerate with: {REGENERATE}\n"
        "# Do not edit by hand: `qcar derive --check` fails on any difference.\n"
    )


def render_module(name: str, derive_module: str, doc: str, specs: list[FunctionSpec],
                  width: int | None = MAX_LINE, tables: dict | None = None) -> str:
    """Source of one generated module (``width``: as for :func:`render_function`; ``tables``: constants
    ``{NAME: literal}`` written after ``__all__``, as :func:`render_tables` writes them)."""
    parts = [_header(derive_module), "\n".join(_fill(doc + '"""', "", width, first='"""')) + "\n", "import numpy\n"]
    names = [repr(k) for k in (tables or {})] + [repr(s.name) for s in specs]
    line = f"__all__ = [{', '.join(names)}]"
    if width is not None and len(line) > width:
        line = "__all__ = [\n" + "".join(f"    {n},\n" for n in names) + "]"
    parts.append(line + "\n")
    for key, value in (tables or {}).items():
        parts.append(f"{key} = " + "\n".join(_literal(value, "", width)) + "\n")
    for spec in specs:
        parts.append("\n" + render_function(spec, width))
    return "\n".join(parts)


@lru_cache(maxsize=None)
def _section_specs() -> tuple:
    """``((GENERATED_NAME, derive module, docstring summary, specs, tables), …)`` of the section modules that
    emit."""
    from derive.rederived import section_modules

    out = []
    for mod in section_modules():
        specs = mod.generated_functions()
        if specs:
            first_line = (mod.__doc__ or mod.__name__).strip().splitlines()[0]
            out.append((mod.GENERATED_NAME, mod.__name__, first_line, tuple(specs), module_tables(mod)))
    return tuple(out)


def module_tables(mod) -> dict | None:
    """The constant tables a section module emits beside its functions (its ``generated_tables()``), or None."""
    fn = getattr(mod, "generated_tables", None)
    return fn() if fn is not None else None


def render_all(width: int | None = MAX_LINE) -> dict[str, str]:
    """Every generated file: ``{filename: source}``, in a fixed order (``width``: see :func:`render_function`)."""
    require_pinned_sympy()
    modules = [(gen_name, render_module(gen_name, mod_name, f"Numeric evaluators for {first_line}", list(specs),
                                        width, tables))
               for gen_name, mod_name, first_line, specs, tables in _section_specs()]
    return assemble_files(modules)


def _literal(value, indent: str, width: int | None) -> list[str]:
    """Source lines of a table value: dicts and tuples one item a line, scalars by ``repr`` (exact, deterministic)."""
    if isinstance(value, dict):
        inner = indent + _BODY
        lines = ["{"]
        for key, item in value.items():
            body = _literal(item, inner, width)
            lines.append(f"{inner}{key!r}: {body[0].lstrip()}")
            lines.extend(body[1:])
            lines[-1] += ","
        return lines + [indent + "}"]
    if isinstance(value, tuple) and any(isinstance(v, (dict, tuple)) for v in value):
        inner = indent + _BODY
        lines = ["("]
        for item in value:
            body = _literal(item, inner, width)
            lines.append(inner + body[0].lstrip())
            lines.extend(body[1:])
            lines[-1] += ","
        return lines + [indent + ")"]
    if value is None or isinstance(value, (bool, int, float, str, tuple)):
        text = repr(value)
        if width is not None and len(indent) + len(text) + 30 > width and isinstance(value, str):
            words = re.findall(r"\S+\s*", value)     # a long string as adjacent literals, split between words
            chunks, cur = [], ""
            for w in words:
                if cur and len(indent) + len(repr(cur + w)) + 34 > width:
                    chunks.append(cur)
                    cur = ""
                cur += w
            chunks.append(cur)
            return ["("] + [indent + _BODY + repr(c) for c in chunks] + [indent + ")"]
        return [text]
    raise TypeError(f"a generated table holds dicts, tuples, str, int, float, bool or None, not {type(value).__name__}")


def render_tables(name: str, derive_module: str, doc: str, tables: dict, width: int | None = MAX_LINE) -> str:
    """Source of a generated module of constant tables (``{NAME: value}``), each a Python literal."""
    parts = [_header(derive_module), "\n".join(_fill(doc + '"""', "", width, first='"""')) + "\n"]
    parts.append(f"__all__ = [{', '.join(repr(k) for k in tables)}]\n")
    for key, value in tables.items():
        lines = _literal(value, "", width)
        text = f"{key} = " + "\n".join(lines) + "\n"
        if width is not None and any(len(line) > width for line in text.splitlines()):
            raise ValueError(f"generated/{name}.py: the table {key} has a line longer than {width}")
        parts.append(text)
    return "\n".join(parts)


def render_declaration(width: int | None = MAX_LINE) -> str:
    """The source of ``generated/declaration.py``: the paper's model declaration as tables."""
    from derive import declaration

    doc = (f"The model declaration as tables: {declaration.PAPER.name}, its coefficients, terms and resonances "
           "(read by qcar.model, the command-line options, the sweeps and the docs).")
    return render_tables(declaration.GENERATED_NAME, declaration.__name__, doc, declaration.PAPER.tables(), width)


def assemble_files(modules) -> dict[str, str]:
    """``{filename: source}`` of generated/ from ``[(generated name, source), …]`` in section order, with
    __init__ and the declaration's tables."""
    from derive import declaration

    files = {f"{gen_name}.py": source for gen_name, source in modules}
    files[f"{declaration.GENERATED_NAME}.py"] = render_declaration()
    modules = [(declaration.GENERATED_NAME, None), *modules]
    files["__init__.py"] = (
        _header("derive.emit")
        + '"""Numeric modules emitted from derive/; imported only by qcar."""\n\n'
        + f"__all__ = {[gen_name for gen_name, _ in modules]!r}\n"
    )
    return dict(sorted(files.items()))


def render_one(generated_name: str, width: int | None = MAX_LINE) -> str:
    """The source of the one generated module ``generated_name`` (derives only its section module)."""
    from derive.rederived import section_modules

    require_pinned_sympy()
    if generated_name == "declaration":
        return render_declaration(width)
    for mod in section_modules():
        if getattr(mod, "GENERATED_NAME", None) == generated_name:
            first_line = (mod.__doc__ or mod.__name__).strip().splitlines()[0]
            return render_module(generated_name, mod.__name__, f"Numeric evaluators for {first_line}",
                                 list(mod.generated_functions()), width, module_tables(mod))
    raise ValueError(f"no section module emits generated/{generated_name}.py")


def check_modules(names, directory: Path = GENERATED_DIR) -> tuple[bool, str]:
    """The drift check of some generated modules only (each rendered from its own section module, cached).

    For a run that uses a few of them (``qcar reproduce --only fig2`` needs only generated/model.py).
    """
    from derive import cache

    chunks = []
    for name in sorted(set(names)):
        new = cache.cached(f"rendered-{name}", lambda n=name: render_one(n))
        path = directory / f"{name}.py"
        old = path.read_text() if path.exists() else ""
        if old != new:
            chunks.extend(difflib.unified_diff(old.splitlines(keepends=True), new.splitlines(keepends=True),
                                               fromfile=f"generated/{name}.py (committed)",
                                               tofile=f"generated/{name}.py (regenerated)"))
    return (not chunks, "".join(chunks))


def render_docs() -> dict[str, str]:
    """The documents emitted beside generated/: ``{filename: text}`` for ``docs/``."""
    from derive.render import derivations_markdown

    from derive import declaration

    require_pinned_sympy()
    return {DERIVATIONS_DOC: derivations_markdown(), declaration.MODEL_DOC: declaration.markdown()}


def cached_rendering(docs: bool = True, workers: int | None = None):
    """``(render_all(), render_docs() or {})`` from the derive cache (``derive.cache``), computed if absent.

    The rendering depends only on derive/ and the pinned SymPy, which is what the cache is keyed by.
    When it is absent, the section modules are derived in parallel worker processes
    (``derive.parallel``, ``workers`` of them; the same text as the serial :func:`render_all` and
    :func:`render_docs`), and their re-derived entries are cached for the verifier on the way.
    """
    from derive import cache

    files = cache.load("rendered-generated")
    doc = cache.load("rendered-docs") if docs else {}
    if files is None or doc is None:
        files, doc, _ = derive_and_cache(workers)
        if not docs:
            doc = {}
    return files, doc


def derive_and_cache(workers: int | None = None):
    """Derive every section module in parallel (``derive.parallel``) and cache what it gives.

    Returns ``(files, docs, rederived)``: the generated modules ``{filename: source}``, the
    documents ``{filename: text}`` and every re-derived entry ``{id: Rederived}``, each also
    stored in the derive cache (``rendered-generated``, ``rendered-docs``, ``rederived-all``).
    """
    from derive import cache, declaration, parallel, render
    from derive.rederived import merge_rederived

    require_pinned_sympy()
    products = parallel.all_products(workers)
    files = assemble_files([(p.generated_name, p.source) for p in products.values() if p.source is not None])
    doc = {DERIVATIONS_DOC: render.assemble(p.markdown for p in products.values()),
           declaration.MODEL_DOC: declaration.markdown()}
    red = merge_rederived(p.rederived for p in products.values())
    cache.store("rendered-generated", files)
    cache.store("rendered-docs", doc)
    cache.store("rederived-all", red)
    return files, doc, red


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
    if rendered is None:
        rendered = cached_rendering(docs=docs_dir is not None)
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
