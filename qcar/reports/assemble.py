"""``qcar reproduce``: regenerate, judge and report the whole paper.

Steps, each timed and announced on stderr:

1. the derivations: ``generated/`` must be fresh (``--regenerate`` rewrites it);
2. ``verify``: the printed registry judged, written as ``errata.md``;
3. every figure in the figure registry (quick resolution unless ``full``);
4. each section's report (``section(out_dir, full)`` of the modules in
   ``qcar.reports``), which reads the numbers of ``qcar.studies``;
5. ``report.md``: everything side by side with the paper, with verdicts.
"""

from __future__ import annotations

import importlib
import sys
import time
from collections import Counter
from pathlib import Path

from qcar.errors import InputError
from qcar.io import writable_dir, write_text

# (title, name for --only); qcar.reports.<name> defines section(out_dir, full) -> Markdown and FIGURES.
SECTION_REPORTS = (
    ("Section 2: the model and its nondimensionalisation", "model"),
    ("Section 3: linear stability (D-subdivision)", "stability"),
    ("Section 4: Melnikov analysis", "melnikov"),
    ("Section 4: basins of attraction of the DDE", "basins"),
    ("Section 4: the Melnikov threshold against the basins", "compare"),
    ("Section 4: is the Melnikov region chaotic?", "chaos"),
    ("Section 5: multiple scales", "resonance"),
    ("Section 4 from the other side: the orbit from the origin continued in F0", "orbits"),
    ("Beyond Section 5: the exact bifurcation set and the cycles born at Hopf", "bifurcations"),
)


KEY_ERRATA = (
    ("eq14", "the chaos threshold, Eq. (14)"),
    ("melnikov_B", "the Melnikov forcing term B"),
    ("melnikov_C", "the Melnikov feedback term C"),
    ("P_primary", "the multiple-scales stability coefficient P"),
    ("Q_primary", "the multiple-scales stability coefficient Q"),
    ("Fcritical_primary", "the critical force of the primary resonance"),
)
"""The printed results whose errors change what a reader concludes: (registry id, what it is)."""


def _num(x) -> str:
    if isinstance(x, (list, tuple)) and len(x) == 2:
        return f"{x[0]:.6g} {x[1]:+.6g}i"
    try:
        return f"{float(x):.6g}"
    except (TypeError, ValueError):
        return str(x)


def summary(rows) -> list[str]:
    """The report's opening: counts, then the errata that change results, one sentence each with a link."""
    from qcar.conventions import FIGURE_FEEDBACK_SIGN, FIGURE_FEEDBACK_SIGN_REASON, PRINTED_FEEDBACK_SIGN
    from qcar.reports.errata import short

    out = ["## Summary", ""]
    if rows:
        counts = Counter(r["status"] for r in rows)
        out += [f"Of {len(rows)} printed equations and results, {counts.get('match', 0)} match their re-derivation, "
                f"{counts.get('differs', 0)} differ and {counts.get('not-comparable', 0)} cannot be judged "
                "(details: [errata.md](errata.md)). The ones that change results:", ""]
    out.append(f"- **The feedback sign.** Eq. (5) prints U = {PRINTED_FEEDBACK_SIGN:+d}·(b1 y(t−τ) + b2 ẏ(t−τ)), "
               f"but the figures of Sections 4-5 need {FIGURE_FEEDBACK_SIGN:+d}: {FIGURE_FEEDBACK_SIGN_REASON} "
               "([the convention check](#section-4-basins-of-attraction-of-the-dde)).")
    by_id = {r["id"]: r for r in rows}
    for key, what in KEY_ERRATA:
        r = by_id.get(key)
        if r is None:
            continue
        if r["status"] == "match":
            out.append(f"- **{what[0].upper() + what[1:]}** matches its re-derivation "
                       f"([{key}](errata.md#{key.lower()})).")
        else:
            cause = (r["note"] or "").split(";")[0].strip()
            cx = r.get("counterexample") or {}
            if (not cause or "does not vanish" in cause) and "printed" in cx and "rederived" in cx:
                cause = (f"at a test point the printed form gives {_num(cx['printed'])} where the re-derivation "
                         f"gives {_num(cx['rederived'])}")
            out.append(f"- **{what[0].upper() + what[1:]}** {r['status']}: {short(cause or r['title'], 180)} "
                       f"([{key}](errata.md#{key.lower()})).")
    out.append("")
    return out


def _step(label):
    class _Timer:
        def __enter__(self):
            self.t = time.perf_counter()
            return self

        def __exit__(self, *exc):
            status = "failed" if exc[0] else "done"
            print(f"[reproduce] {label}: {status} in {time.perf_counter() - self.t:.1f} s", file=sys.stderr)
            return False

    return _Timer()


GENERATED_USED = {
    "model": ("declaration", "model", "melnikov"),
    "stability": ("declaration", "stability", "model", "melnikov"),
    "melnikov": ("declaration", "melnikov", "model"),
    "basins": ("declaration", "model", "melnikov", "stability"),
    "compare": ("declaration", "model", "melnikov"),
    "chaos": ("declaration", "model", "melnikov", "stability", "hopf"),
    "resonance": ("declaration", "resonance", "model", "melnikov"),
    "orbits": ("declaration", "model", "melnikov", "resonance"),
    "bifurcations": ("declaration", "model", "melnikov", "resonance", "hopf", "stability"),
}
"""The generated modules each section (and so each of its figures) evaluates; a figure of no section, or a
section missing here, needs all."""


def _derivations_part(emit, regenerate: bool, modules=None) -> list[str]:
    scope = "generated/ drift check" + ("" if modules is None else f" of {', '.join(sorted(modules))}")
    if modules is not None and not modules:
        return ["## Derivations", "", "Nothing in this run evaluates generated/, so it was not checked.", ""]
    with _step(f"derivations ({scope})"):
        if modules is None:
            fresh, _ = emit.check(docs_dir=emit.DOCS_DIR if emit.in_source_checkout() else None)
        else:
            fresh, _ = emit.check_modules(modules)
        if not fresh:
            if regenerate and not emit.in_source_checkout():
                raise InputError("--regenerate rewrites generated/ of a source checkout; this qcar is installed "
                                 "(regenerate in a checkout, or use qcar derive --out DIR)")
            if not regenerate:
                raise RuntimeError("generated/ is stale or was edited by hand; run `qcar derive` "
                                   "(or qcar reproduce --regenerate)")
            emit.write_all()
    what = ("every numeric module is" if modules is None else
            f"the modules this run uses ({', '.join(f'generated/{m}.py' for m in sorted(modules))}) are")
    return ["## Derivations", "", f"`generated/` is fresh: {what} the emitter's output of the current derivations "
            "(rendered in `docs/derivations.md`)." if fresh else "`generated/` was regenerated.", ""]


def _section_reporters():
    """(title, key, module) for each section report."""
    return [(title, key, importlib.import_module(f"qcar.reports.{key}")) for title, key in SECTION_REPORTS]


def reproduce(out_dir, full: bool = False, only=None, regenerate: bool = False,
              check_derivations: bool = True, force: bool = False) -> Path:
    """Run the whole reproduction into ``out_dir`` and return the report's path.

    Parameters
    ----------
    out_dir : path
        Created if needed; refused (ValueError) if it cannot be written.
    full : bool
        Paper-quality resolutions (slow); default quick.
    only : list of str, optional
        Restrict to these artefacts: figure names (fig2 …), "verify", or
        sections ("stability", "melnikov", "basins", "compare", "resonance"; a
        section brings its figures).
    regenerate : bool
        Rewrite generated/ when stale instead of stopping.
    check_derivations : bool
        Run the drift check of ``generated/`` first (the slowest step: every
        derivation is redone); False skips it and says so in the report.
    force : bool
        Write into an existing directory that holds files qcar did not write.

    Returns
    -------
    pathlib.Path
        ``out_dir/report.md``.
    """
    from derive import emit
    from qcar.figures import registry
    from qcar.reports.errata import errata_markdown, run_verify, verdict_table

    figures = registry()
    sections = _section_reporters()
    known = set(figures) | {"verify"} | {key for _, key in SECTION_REPORTS}
    if only:
        unknown = sorted(set(only) - known)
        if unknown:
            raise InputError(f"unknown artefact(s) {', '.join(unknown)}; known: {', '.join(sorted(known))}")
    wanted = set(only or ())
    for _, key, mod in sections:
        if key in wanted:
            wanted |= set(mod.FIGURES)
    want = (lambda name: True) if not only else (lambda name: name in wanted)
    # costed before anything is written (issue 25): every artefact's estimate summed (qcar.limits.reproduce_cost)
    # and refused above --max-minutes or --max-memory, so a refused run leaves no partial DIR
    from derive import cache as derive_cache
    from qcar import limits
    from qcar.io import checked_dir

    checked_dir(out_dir, "--out", owned=True, force=force)      # a refused --out first, without a note of the time

    made_here = [name for name in figures if want(name)] + [f"section {key}" for _, key, _ in sections
                                                             if not only or key in only]
    made_here += (["derivations"] if check_derivations and made_here else []) + (["verify"] if want("verify") else [])
    warm = [name for name, entry in (("derivations", "rendered-generated"), ("verify", "verdicts-all"))
            if derive_cache.cache_dir() is not None and derive_cache._path(entry).is_file()]
    nbytes, minutes = limits.reproduce_cost(made_here, full=full, warm=warm)
    limits.check(f"qcar reproduce{' --full' if full else ''} of {len(made_here)} artefacts", nbytes=nbytes,
                 minutes=minutes)
    out = writable_dir(out_dir, "--out", owned=True, force=force)

    parts = ["# Reproduction report: Naik & Singru (2011)", "",
             f"Written by `qcar reproduce{' --full' if full else ''}`. Resolution: "
             f"{'paper quality (--full)' if full else 'quick defaults (reduced grids)'}.", ""]

    modules = None
    if only:
        section_of = {f: key for _, key, mod in sections for f in mod.FIGURES}
        needed = {section_of.get(name) for name in wanted if name in figures} | (wanted & set(GENERATED_USED))
        modules = set() if not needed else (
            None if not needed <= set(GENERATED_USED) else {m for key in needed for m in GENERATED_USED[key]})
    parts += _derivations_part(emit, regenerate, modules) if check_derivations else [
        "## Derivations", "", "Not checked in this run (`check_derivations=False`).", ""]

    # verify runs in a worker process beside the figures (it is SymPy; they are numba), started
    # before any numba kernel has run so that forking is safe
    pending = None
    if want("verify"):
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        pool = ProcessPoolExecutor(max_workers=1, mp_context=multiprocessing.get_context("fork"))
        pending = (pool, pool.submit(run_verify, progress=False), time.perf_counter())
        print("[reproduce] verify (printed registry): started beside the figures", file=sys.stderr)

    made = {}
    for name, make in figures.items():
        if not want(name):
            continue
        with _step(f"figure {name}"):
            made[name] = [p.name for p in make(out, full=full)]

    for title, key, mod in sections:
        if only and key not in only:
            continue
        with _step(f"report: {title}"):
            parts += [f"## {title}", "", mod.section(out, full=full), ""]

    verified = []
    if pending is not None:
        pool, future, started = pending
        try:
            rows = verified = future.result()
        finally:
            pool.shutdown()
        print(f"[reproduce] verify (printed registry): done in {time.perf_counter() - started:.1f} s "
              "(beside the figures)", file=sys.stderr)
        write_text(out / "errata.md", errata_markdown(rows))
        counts = Counter(r["status"] for r in rows)
        table = ["## Printed equations against their re-derivation", "",
                 "Totals: " + ", ".join(f"{counts.get(s, 0)} {s}" for s in
                                        ("match", "differs", "not-yet-derived", "not-comparable"))
                 + ". Details with counterexamples and the whole notes: [errata.md](errata.md).", ""]
        table += verdict_table(rows, anchors=False) + [""]
        pos = next((i for i, line in enumerate(parts) if line.startswith("## Section")), len(parts))
        parts[pos:pos] = table
        pos = parts.index("## Derivations") if "## Derivations" in parts else len(parts)
        parts[pos:pos] = summary(verified)

    if made:
        # every figure once: those a section's text already shows are listed, the rest shown here
        body = "\n".join(parts)
        parts += ["## All figures", "", "| figure | files |", "|---|---|"]
        parts += [f"| {name} | " + ", ".join(f"[{f}]({f})" for f in files) + " |" for name, files in made.items()]
        parts.append("")
        for name, files in made.items():
            rest = [f for f in files if f"]({f})" not in body]
            if rest:
                parts += [f"### {name}", ""] + [f"![{f}]({f})" for f in rest] + [""]

    return write_text(out / "report.md", "\n".join(parts) + "\n")


def publish(report_dir, docs_dir) -> Path:
    """Copy a reproduction into the docs: ``docs_dir/reproduction.md`` and its PNGs under ``docs_dir/figures/``.

    Image and file links of the report are rewritten to point into ``figures/``
    (PNGs) or to the docs' own pages (``errata.md``).

    Returns
    -------
    pathlib.Path
        The written ``reproduction.md``.
    """
    import re

    from qcar.io import atomic_path

    src = Path(report_dir)
    report = src / "report.md"
    if not report.is_file():
        raise InputError(f"{report} does not exist; run qcar reproduce first")
    docs = writable_dir(docs_dir, "--publish")
    figs = writable_dir(docs / "figures", "--publish")
    pngs = sorted(p.name for p in src.glob("*.png"))
    for name in pngs:
        with atomic_path(figs / name) as tmp:
            Path(tmp).write_bytes((src / name).read_bytes())
    text = report.read_text()
    for name in pngs:
        text = re.sub(r"\]\(" + re.escape(name) + r"\)", f"](figures/{name})", text)
        text = re.sub(r"(?<!\[)`" + re.escape(name) + r"`", f"[`{name}`](figures/{name})", text)
    if (src / "errata.md").is_file():
        write_text(docs / "errata.md", (src / "errata.md").read_text())
    return write_text(docs / "reproduction.md", text)
