"""``qcar reproduce``: regenerate, judge and report the whole paper.

Steps, each timed and announced on stderr:

1. the derivations: ``generated/`` must be fresh (``--regenerate`` rewrites it);
2. ``verify``: the printed registry judged, written as ``errata.md``;
3. every figure in the figure registry (quick resolution unless ``full``);
4. each analysis section's own report (``report(out_dir, full)`` in
   ``qcar.stability``, ``qcar.melnikov``, ``qcar.basins``, ``qcar.resonance``);
5. ``report.md``: everything side by side with the paper, with verdicts.
"""

from __future__ import annotations

import importlib
import sys
import time
from collections import Counter
from pathlib import Path

from qcar.io import writable_dir, write_text

SECTION_REPORTS = (
    ("Section 3: linear stability (D-subdivision)", "qcar.stability"),
    ("Section 4: Melnikov analysis", "qcar.melnikov"),
    ("Section 4: basins of attraction of the DDE", "qcar.basins"),
    ("Section 5: multiple scales", "qcar.resonance"),
)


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


def _section_reporters():
    """(title, report function) for each analysis module that exists and reports."""
    out = []
    for title, name in SECTION_REPORTS:
        try:
            mod = importlib.import_module(name)
        except ImportError:
            out.append((title, None))
            continue
        out.append((title, getattr(mod, "report", None)))
    return out


def reproduce(out_dir, full: bool = False, only=None, regenerate: bool = False) -> Path:
    """Run the whole reproduction into ``out_dir`` and return the report's path.

    Parameters
    ----------
    out_dir : path
        Created if needed; refused (ValueError) if it cannot be written.
    full : bool
        Paper-quality resolutions (slow); default quick.
    only : list of str, optional
        Restrict to these artefacts: figure names (fig2 …), "verify", or
        section module names ("stability", "melnikov", "basins", "resonance").
    regenerate : bool
        Rewrite generated/ when stale instead of stopping.

    Returns
    -------
    pathlib.Path
        ``out_dir/report.md``.
    """
    from derive import emit
    from qcar.figures import registry
    from qcar.verify import errata_markdown, run_verify

    out = writable_dir(out_dir, "--out")
    figures = registry()
    sections = _section_reporters()
    known = set(figures) | {"verify"} | {n.split(".")[1] for _, n in SECTION_REPORTS}
    if only:
        unknown = sorted(set(only) - known)
        if unknown:
            raise ValueError(f"unknown artefact(s) {', '.join(unknown)}; known: {', '.join(sorted(known))}")
    want = (lambda name: True) if not only else (lambda name: name in only)

    parts = ["# Reproduction report: Naik & Singru (2011)", "",
             f"Written by `qcar reproduce{' --full' if full else ''}`. Resolution: "
             f"{'paper quality (--full)' if full else 'quick defaults (reduced grids)'}.", ""]

    with _step("derivations (generated/ drift check)"):
        fresh, diff = emit.check()
        if not fresh:
            if not regenerate:
                raise RuntimeError("generated/ is stale or was edited by hand; run `qcar derive` "
                                   "(or qcar reproduce --regenerate)")
            emit.write_all()
        parts += ["## Derivations", "", "`generated/` is fresh: every numeric module is the emitter's "
                  "output of the current derivations." if fresh else "`generated/` was regenerated.", ""]

    if want("verify"):
        with _step("verify (printed registry)"):
            rows = run_verify()
            write_text(out / "errata.md", errata_markdown(rows))
            counts = Counter(r["status"] for r in rows)
            parts += ["## Printed equations against their re-derivation", "",
                      "Totals: " + ", ".join(f"{counts.get(s, 0)} {s}" for s in
                                             ("match", "differs", "not-yet-derived", "not-comparable"))
                      + ". Details with counterexamples: [errata.md](errata.md).", "",
                      "| id | section | status | note |", "|---|---|---|---|"]
            for r in rows:
                note = (r["note"] if r["status"] != "match" else "").replace("|", "\\|")
                parts.append(f"| {r['id']} | {r['section']} | {r['status']} | {note} |")
            parts.append("")

    made = {}
    for name, make in figures.items():
        if not want(name):
            continue
        with _step(f"figure {name}"):
            made[name] = [p.name for p in make(out, full=full)]
    if made:
        parts += ["## Figures", ""]
        for name, files in made.items():
            parts += [f"### {name}", ""] + [f"![{f}]({f})" for f in files] + [""]

    for title, reporter in sections:
        key = next(n for t, n in SECTION_REPORTS if t == title).split(".")[1]
        if only and key not in only:
            continue
        if reporter is None:
            parts += [f"## {title}", "", "Not built yet: this section's analysis is not in qcar.", ""]
            continue
        with _step(f"report: {title}"):
            parts += [f"## {title}", "", reporter(out, full=full), ""]

    return write_text(out / "report.md", "\n".join(parts) + "\n")
