"""Command line of the emitter, shared by ``python -m derive`` and ``qcar derive``."""

from __future__ import annotations

import argparse
import sys


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``derive`` (also used by ``qcar derive``)."""
    parser.add_argument(
        "--check", action="store_true",
        help="regenerate into a temporary directory and exit 1 with a unified diff if "
             "generated/ differs (default: write generated/)",
    )
    parser.add_argument(
        "--out", metavar="DIR", default=None,
        help="write the generated modules (and derivations.md) into DIR instead of the source tree "
             "(needed when qcar is installed rather than checked out: the installed package is never rewritten)",
    )


def run(args: argparse.Namespace) -> int:
    """Write or check generated/; returns the exit code."""
    from derive import emit

    try:
        emit.require_pinned_sympy()
    except RuntimeError as exc:
        print(f"derive: error: {exc}", file=sys.stderr)
        return 2
    docs = emit.DOCS_DIR if emit.in_source_checkout() else None
    if args.check:
        fresh, diff = emit.check(docs_dir=docs)
        if fresh:
            scope = "" if docs is not None else " (an installed package: docs/derivations.md is not part of it)"
            print(f"generated/ is fresh{scope}")
            return 0
        sys.stdout.write(diff)
        print(f"generated/ is stale or was edited by hand; regenerate with: {emit.REGENERATE}",
              file=sys.stderr)
        return 1
    if args.out is not None:
        from pathlib import Path

        out = Path(args.out)
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            print(f"derive: error: --out {str(out)!r} cannot be created: {exc.strerror}", file=sys.stderr)
            return 2
        written = emit.write_all(out / "generated", out / "docs")
    elif docs is None:
        print("derive: error: this qcar is installed, not a source checkout, and the installed package is never "
              "rewritten; give --out DIR to write the generated modules there", file=sys.stderr)
        return 2
    else:
        written = emit.write_all()
    for path in written:
        print(f"wrote {path}")
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m derive", description=__doc__,
                                     formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    add_arguments(parser)
    return run(parser.parse_args(argv))
