"""The printed-versus-re-derived judgement as a report: JSON rows and docs/errata.md.

The judging itself is ``derive.verify`` (SymPy and mpmath); this module
shapes its verdicts for users.
"""

from __future__ import annotations

import re
from collections import Counter
from pathlib import Path

from qcar.errors import InputError
from qcar.io import write_text

STATUSES = ("match", "differs", "not-yet-derived", "not-comparable")


def run_verify(section: str | None = None, *, progress: bool = False, workers: int | None = None) -> list[dict]:
    """Judge the printed registry (optionally one section) and return one dict per entry.

    The derived objects and the verdicts are cached between runs (``derive.cache``: keyed by every
    file of derive/ and the library versions, so a cached verdict is the one a fresh run gives);
    a cold run judges the entries in ``workers`` processes (default: the CPU count, at most 2 per
    the machine's cores).

    Parameters
    ----------
    section : str, optional
        "2", "3", "4", "5", "5.1", … ; "5" includes its subsections.
    progress : bool
        A bar on stderr, one step per entry.
    workers : int, optional
        Worker processes for judging.

    Returns
    -------
    list of dict
        Keys id, section, title, status, printed, rederived (LaTeX), note,
        reading, method, difference, counterexample.
    """
    import os

    from derive import cache
    from derive.printed import all_entries

    entries = all_entries()
    if section is not None:
        known = sorted({e.section for e in entries} | {e.section.split(".")[0] for e in entries})
        if section not in known:
            raise InputError(f"section must be one of {', '.join(known)}, got {section!r}")
    name = f"verdicts-{section or 'all'}"
    rows = cache.load(name)
    if rows is not None:
        return rows
    from derive.rederived import all_rederived
    from derive.verify import verify_all

    if section is None:  # every section: derived in parallel workers when not cached (derive.parallel)
        red = cache.load("rederived-all")
        if red is None:
            from derive.emit import derive_and_cache

            red = derive_and_cache()[2]
    else:
        red = cache.cached(f"rederived-{section.split('.')[0]}", lambda: all_rederived(section))
    chosen = [e for e in entries if section is None or e.section == section or e.section.startswith(section + ".")]
    bar = None
    if progress:
        from qcar.progress import progress_bar

        bar = progress_bar(total=len(chosen), desc="verify", unit="entry", leave=False)
    try:
        n = workers if workers is not None else min(2, os.cpu_count() or 1)
        verdicts = verify_all(section, entries, red, workers=n,
                              progress=(lambda eid: (bar.set_postfix_str(eid), bar.update(1))) if bar else None)
    finally:
        if bar is not None:
            bar.close()
    rows = [v.as_dict() for v in verdicts]
    cache.store(name, rows)
    return rows


def section_verdicts(section: str) -> list[dict]:
    """The verdicts of one section's printed entries (as :func:`run_verify`), for a section report."""
    return run_verify(section)


NOTE_LIMIT = 200
"""Longest note (characters) in a table cell; the whole note is in the entry's detail section."""

EXPRESSION_LIMIT = 1200
"""Longest LaTeX shown in a detail section; a longer expression is summarised by its size."""

_GARBLE = re.compile(r"'([^']*[þ¼ðÞ�ﬃ]+[^']*)'")


def _cell(text: str) -> str:
    return text.replace("|", r"\vert ").replace("\n", " ")


def short(text: str, limit: int = NOTE_LIMIT, link: str | None = None) -> str:
    """``text`` cut at a word boundary to at most ``limit`` characters (math kept whole or dropped), with a link."""
    text = " ".join(str(text).split())
    if len(text) <= limit:
        return text
    # never cut inside $...$: drop the math that does not fit
    out, used = [], 0
    for piece in re.split(r"(\$[^$]*\$)", text):
        if used + len(piece) > limit - 2:
            if piece.startswith("$"):
                break
            room = limit - 2 - used
            cut = piece[:room].rsplit(" ", 1)[0] if room > 0 else ""
            out.append(cut)
            break
        out.append(piece)
        used += len(piece)
    tail = " …" + (f" ([more](#{link}))" if link else "")
    return "".join(out).rstrip(" ;,:") + tail


def _math_block(label: str, latex: str, where: str) -> list[str]:
    if not latex:
        return []
    if len(latex) <= EXPRESSION_LIMIT:
        return [f"{label}:", "", f"$${latex}$$", ""]
    return [f"{label}: an expression of {len(latex):,} characters of LaTeX, too long to show here ({where}).", ""]


def _quoted(reading: str) -> str:
    """A reading with its garbled extraction quotes marked as verbatim quotes (code spans)."""
    return _GARBLE.sub(lambda m: "`" + m.group(1).replace("`", "'") + "` (as extracted)", reading)


def _note_text(note: str) -> str:
    """A note with its inline math summarised by size when it is too long to read."""
    def repl(m):
        body = m.group(0)
        return body if len(body) <= EXPRESSION_LIMIT else f"(an expression of {len(body):,} characters)"
    return re.sub(r"\$[^$]*\$", repl, note)


def verdict_table(rows: list[dict], anchors: bool = True) -> list[str]:
    """The summary table: id, section, what, status and a note of at most ``NOTE_LIMIT`` characters."""
    lines = ["| id | section | what | status | note |", "|---|---|---|---|---|"]
    for r in rows:
        anchor = r["id"].lower()
        note = short(_note_text(r["note"]), link=anchor if anchors else None) if r["status"] != "match" else ""
        ident = f"[{r['id']}](#{anchor})" if anchors else r["id"]
        lines.append(f"| {ident} | {r['section']} | {_cell(r['title'])} | **{r['status']}** | {_cell(note)} |")
    return lines


def errata_markdown(rows: list[dict]) -> str:
    """docs/errata.md: a summary table, then each entry with both forms and the verdict."""
    counts = Counter(r["status"] for r in rows)
    lines = [
        "# Errata: the paper's printed equations against their re-derivation",
        "",
        "Generated by `qcar verify --errata docs/errata.md` from the printed registry (`derive/printed/`) and the",
        "derivations (`derive/`); do not edit by hand. Each printed form is judged against the",
        "re-derived one symbolically and, as a second witness, numerically at random points in",
        "30-digit arithmetic. Equations are judged up to rearrangement and a nonzero factor.",
        "The feedback sign is that of Eq. (5) as printed, U = +(b1 y(t−τ) + b2 ẏ(t−τ)), unless",
        "a note says the printed form needs the other one. Garbled glyphs quoted from the",
        "extracted text are shown `like this (as extracted)`.",
        "",
        "Summary: " + ", ".join(f"{counts.get(s, 0)} {s}" for s in STATUSES) + ".",
        "",
    ]
    lines += verdict_table(rows)
    lines.append("")
    for r in rows:
        sec = r["section"].split(".")[0]
        where = f"the printed form is in `derive/printed/section{sec}.py`, the re-derived one in `derive/`"
        lines += [f"## {r['id']}", "", f"Section {r['section']}: {r['title']}. Status: **{r['status']}**"
                  + (f" ({r['method']})" if r["method"] else "") + ".", ""]
        lines += _math_block("Printed", r["printed"], where)
        lines += _math_block("Re-derived", r["rederived"], where)
        if r["reading"]:
            lines += [f"Reading: {_quoted(r['reading'])}", ""]
        if r["note"]:
            lines += [f"Note: {_note_text(r['note'])}", ""]
        if r["difference"] and r["status"] == "differs":
            lines += _math_block("Printed − re-derived (simplified residual)", r["difference"], where)
        if r["counterexample"]:
            cx = r["counterexample"]
            if "point" in cx:
                pt = ", ".join(f"{k} = {v:.6g}" if isinstance(v, float) else f"{k} = {v}"
                               for k, v in cx["point"].items())
                vals = ", ".join(f"{k} = {cx[k]}" for k in ("printed", "rederived", "ratio", "ratio_expected")
                                 if k in cx)
                lines += [f"Counterexample: at {pt}: {vals}.", ""]
            elif "reason" in cx:
                lines += [f"Why: {cx['reason']}.", ""]
    return "\n".join(lines) + "\n"


def write_errata(rows: list[dict], path) -> Path:
    """Write the errata Markdown atomically."""
    return write_text(path, errata_markdown(rows))
