"""Hostile model files and coefficients (issue 25 for issue 21's --model, --coef and ``stability margin``).

142 test cases: 119 invocations refused before any work (``test_refused_before_any_derivation``), 20 checks
of what such a sentence names (``test_the_sentence_names_what_is_wrong``), and 3 more (this count; numbers
a double holds as written are still read; two processes deriving one new model file at once).  They take
about 10-15 s on one core (pytest -n 0), 3-4 s of it the two processes.

The conventions are ``test_hostile.py``'s: each invocation runs in-process (``qcar.cli.main``) from an empty
working directory holding the hostile files, with the integrator's kernel replaced by one that fails the
test if it runs, and ``qcar.models.derive_files`` (every derivation of a declared model, its eager modules and
its lazy parts) replaced by one that fails too, with an empty model cache (``QCAR_CACHE_DIR``) of its own:
so a refusal that comes only after SymPy's work fails the test.  Each must exit with code 2, print exactly
one line on stderr (no traceback) and nothing on stdout, and leave the working directory as it was.

Covered:

* model files (``HOSTILE_FILES``, each with ``stability roots``): nested 3000 deep (arrays, inline tables),
  2 MB, a 5000- and a 400-digit integer, 1e308, nan, inf, a subnormal 5e-324, -1e-400 (an underflow to
  -0.0), a coefficient named like a Python keyword or a reserved name, monomials outside the grammar,
  ``__import__('os')`` as a monomial and as a name, a key given twice and a monomial given twice, an
  empty ``[terms]``, a value for no coefficient, a missing value, non-UTF-8 bytes, a directory, a 300-byte
  path component, an empty path;
* ``--coef`` (``HOSTILE_COEFS``): no '=', an empty name, an unknown name, nan, inf, 1e309, 1e308, a
  subnormal, an underflow, a name given twice or also as an option, ``--coef`` without ``--model``, and
  ``--model`` with ``--vehicle``;
* every command that takes ``--model`` (``COMMANDS``): one hostile model file and one hostile ``--coef`` each,
  taken in turn from the lists above;
* ``stability margin``: ``--tau-max`` 0, -1, nan, inf, 1e308, 1e7, and gains whose crossings over a short
  ``--tau-max`` are too many to list; a hostile ``--vehicle``.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from qcar.cli import main

ROOT = Path(__file__).resolve().parents[3]
LONG_DIR = "d" * 300
HARDENING = str(ROOT / "examples" / "vehicles" / "hardening.toml")

HEAD = '[model]\nname = "m"\n[terms]\nalpha = "v"\nc = "v*|v|"\n[values]\nalpha = 0.02\n'
"""A well-formed model file's beginning (the quadratic damper's two damping terms); the case adds ``c``'s value."""


def _one(name: str, monomial: str = "y^3", value: str = "0.1") -> str:
    return f'[model]\nname = "m"\n[terms]\n{name} = "{monomial}"\n[values]\n{name} = {value}\n'


HOSTILE_FILES = {
    "deep_array.toml": HEAD + "c = " + "[" * 3000 + "]" * 3000 + "\n",
    "deep_table.toml": HEAD + "c = " + "{a = " * 3000 + "1" + "}" * 3000 + "\n",
    "digits5000.toml": HEAD + "c = 4" + "0" * 4999 + "\n",
    "digits400.toml": HEAD + "c = 4" + "0" * 399 + "\n",
    "big1e308.toml": HEAD + "c = 1e308\n",
    "nan.toml": HEAD + "c = nan\n",
    "inf.toml": HEAD + "c = inf\n",
    "minus_inf.toml": HEAD + "c = -inf\n",
    "subnormal.toml": HEAD + "c = 5e-324\n",
    "underflow.toml": HEAD + "c = -1e-400\n",
    "keyword.toml": _one("lambda"),
    "reserved.toml": _one("tau"),
    "reserved_solver.toml": _one("sigma"),
    "degree4.toml": _one("c", "y^4"),
    "function.toml": _one("c", "sin(y)"),
    "constant.toml": _one("c", "1"),
    "eval_monomial.toml": _one("c", "__import__('os').system('touch pwned')"),
    "eval_name.toml": '[model]\nname = "m"\n[terms]\n"__import__(\'os\')" = "v"\n[values]\n',
    "key_twice.toml": '[model]\nname = "m"\n[terms]\nc = "v"\nc = "y"\n[values]\nc = 0.1\n',
    "monomial_twice.toml": '[model]\nname = "m"\n[terms]\nc = "v"\nd = "v"\n[values]\nc = 0.1\nd = 0.1\n',
    "empty_terms.toml": '[model]\nname = "m"\n[terms]\n[values]\n',
    "value_of_nothing.toml": HEAD + "c = 0.05\nbogus = 1.0\n",
    "value_missing.toml": HEAD,
    "value_is_text.toml": HEAD + 'c = "0.05"\n',
    "sign_three.toml": HEAD + "c = 0.05\nfeedback_sign = 3\n",
    "extra_section.toml": HEAD + "c = 0.05\n[python]\ncode = \"print(1)\"\n",
}
"""Model files as text (``latin1.toml``, ``big.toml`` and ``adir.toml`` are made by the fixture)."""

OK = HEAD + "c = 0.05\n"
"""A well-formed model file (``ok.toml``), for the hostile --coef cases: it must not be derived either."""

MODEL_PATHS = [*HOSTILE_FILES, "big.toml", "latin1.toml", "adir.toml", "missing.toml", "", f"{LONG_DIR}/m.toml"]

ROOTS = ["stability", "roots", "--b1", "0.3", "--b2", "0.2", "--tau", "0.4"]
COMMANDS = {
    "simulate": ["simulate", "--y1", "0.1", "--y2", "0", "--t-end", "1"],
    "stability roots": ROOTS,
    "stability chart": ["stability", "chart", "--tau", "0.4"],
    "stability hopf": ["stability", "hopf", "--tau", "1"],
    "stability margin": ["stability", "margin", "--b1", "0.3", "--b2", "0.2"],
    "melnikov threshold": ["melnikov", "threshold"],
    "resonance primary": ["resonance", "primary", "--sigma", "0", "--F0", "0.01"],
    "resonance superharmonic": ["resonance", "superharmonic", "--sigma", "0", "--F0", "0.1"],
    "resonance subharmonic": ["resonance", "subharmonic", "--sigma", "0", "--F0", "0.1"],
    "resonance critical-force": ["resonance", "critical-force", "primary"],
    "resonance sweep": ["resonance", "sweep", "primary", "--sigma", "0", "--F0", "0.01", "--tau-max", "1"],
    "continuation frequency-response": ["continuation", "frequency-response", "--omega-range", "0.8", "1.2",
                                        "--F0", "0.1"],
    "continuation force-response": ["continuation", "force-response", "--omega", "0.9", "--F0-range", "0", "0.2"],
    "continuation critical-force": ["continuation", "critical-force"],
    "basin": ["basin", "--grid", "16", "--periods", "1", "--escape", "1.5"],
    "lyapunov": ["lyapunov", "--y1", "0.1", "--y2", "0", "--t-end", "10"],
    "lyapunov-map": ["lyapunov-map", "--x", "F0", "0", "0.5", "3", "--y", "b1", "0", "1", "3", "--out", "m"],
    "sweep stability": ["sweep", "stability", "--x", "b1", "-0.5", "0.5", "3", "--y", "b2", "0", "0.2", "2",
                        "--tau", "0.4", "--scheduler", "serial", "--out", "s"],
    "sweep basin": ["sweep", "basin", "--x", "tau", "0", "1", "3", "--y", "F0", "0", "0.3", "3", "--escape", "1.5",
                    "--grid", "16", "--periods", "1", "--scheduler", "serial", "--out", "s"],
    "sweep lyapunov": ["sweep", "lyapunov", "--x", "F0", "0", "0.2", "2", "--y", "b1", "0", "0.1", "2",
                       "--t-end", "20", "--scheduler", "serial", "--out", "s"],
    "sweep melnikov": ["sweep", "melnikov", "--x", "tau", "0", "1", "3", "--y", "b1", "0", "1", "3",
                       "--scheduler", "serial", "--out", "s"],
    "figures": ["figures", "--out", "o"],
    "report": ["report", "--out", "o"],
    "derive": ["derive", "--out", "o"],
    "road": ["road", "--omega-n", "7.9", "--speed", "10", "20", "2"],
}
"""Every command that takes ``--model FILE``, with options that would otherwise run."""

HOSTILE_COEFS = [
    ["--coef", "c"], ["--coef", "=1"], ["--coef", " =1"], ["--coef", "c="], ["--coef", "bogus=1"],
    ["--coef", "c=nan"], ["--coef", "c=inf"], ["--coef", "c=1e309"], ["--coef", "c=1e308"], ["--coef", "c=5e-324"],
    ["--coef", "c=-1e-400"], ["--coef", "c=0.1", "--coef", "c=0.2"], ["--coef", "feedback_sign=3"],
    ["--coef", "alpha=-1e-320"], ["--coef", "c=1e8000"], ["--coef", "lam=0.1"],
]
"""Hostile ``--coef`` values, given with ``--model ok.toml`` (``lam`` is no coefficient of that model)."""

MARGIN = COMMANDS["stability margin"]
SPECIFIC = {
    "--coef without --model": ROOTS + ["--coef", "c=0.1"],
    "--coef also given as an option": ROOTS + ["--model", "ok.toml", "--coef", "tau=0.5"],
    "--model with --vehicle": ROOTS + ["--model", "ok.toml", "--vehicle", HARDENING],
    "derive --model without --out": ["derive", "--model", "ok.toml"],
    "derive --model --check": ["derive", "--model", "ok.toml", "--check", "--out", "o"],
    "derive --model --out a file": ["derive", "--model", "ok.toml", "--out", "blocker/o"],
    "derive --model --out a 300-byte name": ["derive", "--model", "ok.toml", "--out", f"{LONG_DIR}/o"],
    "derive --model degree 4": ["derive", "--model", "degree4.toml", "--out", "o"],
    "derive --model a keyword": ["derive", "--model", "keyword.toml", "--out", "o"],
    "margin --tau-max 0": MARGIN + ["--tau-max", "0"],
    "margin --tau-max -1": MARGIN + ["--tau-max", "-1"],
    "margin --tau-max -1e-3": MARGIN + ["--tau-max", "-1e-3"],
    "margin --tau-max nan": MARGIN + ["--tau-max", "nan"],
    "margin --tau-max inf": MARGIN + ["--tau-max", "inf"],
    "margin --tau-max 1e308": MARGIN + ["--tau-max", "1e308"],
    "margin --tau-max 1e7": MARGIN + ["--tau-max", "1e7"],
    "margin huge gains": ["stability", "margin", "--b1", "1e8", "--b2", "0", "--tau-max", "100"],
    "margin --vehicle deep": MARGIN + ["--vehicle", "deep_array.toml"],
    "margin --vehicle ''": MARGIN + ["--vehicle", ""],
    "margin --vehicle and --model": MARGIN + ["--vehicle", HARDENING, "--model", "ok.toml"],
    "margin --b1 missing": ["stability", "margin", "--b2", "0.2"],
    "margin --csv 300-byte name": MARGIN + ["--csv", f"{LONG_DIR}/m.csv"],
}


def _cases():
    out = [pytest.param(ROOTS + ["--model", p], id=f"roots --model {p[:24] or '(empty)'}") for p in MODEL_PATHS]
    out += [pytest.param(ROOTS + ["--model", "ok.toml"] + c, id=f"roots {' '.join(c)}") for c in HOSTILE_COEFS]
    for i, (name, argv) in enumerate(COMMANDS.items()):
        path = list(HOSTILE_FILES)[i % len(HOSTILE_FILES)]
        out.append(pytest.param(argv + ["--model", path], id=f"{name} --model {path}"))
        if name != "derive":                      # derive takes no --coef: it writes the modules, not a model
            coef = HOSTILE_COEFS[i % len(HOSTILE_COEFS)]
            out.append(pytest.param(argv + ["--model", "ok.toml"] + coef, id=f"{name} {' '.join(coef)}"))
    out += [pytest.param(argv, id=name) for name, argv in SPECIFIC.items()]
    return out


CASES = _cases()


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    """An empty working directory holding the hostile files; the kernel and every derivation fail if they run."""
    import qcar.dde
    import qcar.models

    def no_work(*args, **kwargs):
        raise AssertionError("the integrator ran: the request was not refused before any work")

    def no_derivation(*args, **kwargs):
        raise AssertionError("a declared model was derived: the request was not refused before SymPy's work")

    monkeypatch.setattr(qcar.dde, "_advance", no_work)
    import qcar._road_kernels

    monkeypatch.setattr(qcar._road_kernels, "road_run", no_work)
    monkeypatch.setattr(qcar.models, "derive_files", no_derivation)
    monkeypatch.setenv("QCAR_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.delenv("QCAR_NO_CACHE", raising=False)
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    for name, text in HOSTILE_FILES.items():
        (work / name).write_text(text)
    (work / "ok.toml").write_text(OK)
    (work / "big.toml").write_text(OK + "# " + "x" * (2 << 20) + "\n")
    (work / "latin1.toml").write_bytes(OK.encode() + b"# caf\xe9\n")
    (work / "adir.toml").mkdir()
    (work / "blocker").write_text("a file, not a directory")
    return work


def _snapshot(root: Path) -> dict:
    return {str(p.relative_to(root)): None if p.is_dir() else (p.stat().st_size, p.stat().st_mtime_ns)
            for p in sorted(root.rglob("*"))}


def _run(argv, capsys):
    try:
        code = main(argv)
    except SystemExit as exc:       # argparse's usage errors
        code = exc.code
    res = capsys.readouterr()
    return code, res.out, res.err


def _one_sentence(code, out, err):
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert code == 2, (code, err)
    assert out == "", out
    assert len(lines) == 1, err
    assert "Traceback" not in err and "error" in lines[0]
    return lines[0]


def test_the_docstring_counts_the_cases():
    named = len(test_the_sentence_names_what_is_wrong.pytestmark[0].args[1])
    total = len(CASES) + named + 3
    assert __doc__.split("\n\n")[1].split()[:5] == [str(total), "test", "cases:", str(len(CASES)), "invocations"]
    assert f"{named} checks" in __doc__
    assert set(COMMANDS) >= {"simulate", "stability margin", "figures", "report", "derive", "lyapunov-map"}


@pytest.mark.parametrize("argv", CASES)
def test_refused_before_any_derivation(argv, workdir, capsys):
    before = _snapshot(workdir)
    start = time.perf_counter()
    line = _one_sentence(*_run(argv, capsys))
    assert _snapshot(workdir) == before, "something was written"
    assert not (workdir.parent / "cache" / "models").exists() or not any((workdir.parent / "cache" / "models")
                                                                        .iterdir()), "the model cache was written"
    assert time.perf_counter() - start < 5
    assert len(line) < 400, line


@pytest.mark.parametrize("argv, says", [
    (ROOTS + ["--model", "deep_array.toml"], "too deeply"),
    (ROOTS + ["--model", "digits5000.toml"], "a run of 5,000 digits"),
    (ROOTS + ["--model", "digits400.toml"], "beyond the largest number a double holds"),
    (ROOTS + ["--model", "big1e308.toml"], "c = 1e+308 is beyond the 1e+08"),
    (ROOTS + ["--model", "nan.toml"], "[values] c = nan is not a finite number"),
    (ROOTS + ["--model", "subnormal.toml"], "below 2.2e-308"),
    (ROOTS + ["--model", "underflow.toml"], "below 2.2e-308"),
    (ROOTS + ["--model", "keyword.toml"], "not a Python keyword), got 'lambda'"),
    (ROOTS + ["--model", "reserved.toml"], "'tau' is taken"),
    (ROOTS + ["--model", "eval_monomial.toml"], "is not a product of y, v, |y|, |v|"),
    (ROOTS + ["--model", "monomial_twice.toml"], "the monomial v twice"),
    (ROOTS + ["--model", "empty_terms.toml"], "no terms beyond y'' + y"),
    (ROOTS + ["--model", "value_of_nothing.toml"], "has no coefficient 'bogus'"),
    (ROOTS + ["--model", "big.toml"], "larger than the 64 KiB"),
    (ROOTS + ["--model", "latin1.toml"], "is not UTF-8 text"),
    (ROOTS + ["--model", ""], "--model must name a file, got an empty string"),
    (ROOTS + ["--model", "ok.toml", "--coef", "bogus=1"], "has no coefficient 'bogus'"),
    (ROOTS + ["--model", "ok.toml", "--coef", "c=5e-324"], "below 2.2e-308"),
    (SPECIFIC["margin --tau-max 1e308"], "crossings of the imaginary axis, more than the 100,000"),
    (SPECIFIC["margin huge gains"], "crossings of the imaginary axis, more than the 100,000"),
])
def test_the_sentence_names_what_is_wrong(argv, says, workdir, capsys):
    assert says in _one_sentence(*_run(argv, capsys))


def test_a_number_a_double_holds_as_written_is_read():
    """The bounds refuse only what a double cannot hold: the smallest normal number, 1e8 and zero written any way
    are read, to the float they name."""
    import decimal

    from qcar.validation import SMALLEST_NORMAL, exact_number

    for text, want in (("2.2250738585072014e-308", SMALLEST_NORMAL), ("-0e-400", 0.0), ("1e8", 1e8), ("1_000", 1000.0),
                       ("0.1", 0.1)):
        assert exact_number("c", text) == want and exact_number("c", decimal.Decimal(text.replace("_", ""))) == want
    assert exact_number("c", 10**300) == 1e300


CONCURRENT = '[model]\nname = "linear spring"\n[terms]\nk = "y"\n[values]\nk = 0.21\n'
"""A model of one term, k·y: without feedback it is y'' + (1 + k) y = 0, whose roots are ±i√(1 + k) = ±1.1i."""


def test_two_processes_deriving_one_new_model_at_once_share_one_cache_entry(tmp_path):
    """Both runs succeed with the same roots (±i√(1 + k), without feedback), and the cache holds one entry, no
    temporary left (qcar.models writes it into a temporary directory renamed into place)."""
    (tmp_path / "one.toml").write_text(CONCURRENT)
    env = {**os.environ, "QCAR_CACHE_DIR": str(tmp_path / "cache")}
    env.pop("QCAR_NO_CACHE", None)
    argv = [sys.executable, "-m", "qcar", "stability", "roots", "--model", "one.toml", "--b1", "0", "--b2", "0",
            "--tau", "0.5", "--count", "2", "--json"]
    procs = [subprocess.Popen(argv, cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              text=True) for _ in range(2)]
    outs = [p.communicate(timeout=120) for p in procs]
    assert [p.returncode for p in procs] == [0, 0], [o[1] for o in outs]
    roots = [json.loads(o[0])["roots"] for o in outs]
    assert roots[0] == roots[1]
    assert sorted((complex(*r) for r in roots[0]), key=lambda z: z.imag) == pytest.approx([-1.1j, 1.1j], abs=1e-9)
    entries = sorted(p.name for p in (tmp_path / "cache" / "models").iterdir())
    assert len(entries) == 1 and not entries[0].startswith("."), entries
    assert {p.name for p in (tmp_path / "cache" / "models" / entries[0]).iterdir()} >= {"model.py", "declaration.py"}
