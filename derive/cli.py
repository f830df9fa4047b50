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


def run(args: argparse.Namespace) -> int:
    """Write or check generated/; returns the exit code."""
    from derive import emit

    try:
        emit.require_pinned_sympy()
    except RuntimeError as exc:
        print(f"derive: {exc}", file=sys.stderr)
        return 2
    if args.check:
        fresh, diff = emit.check()
        if fresh:
            print("generated/ is fresh", file=sys.stderr)
            return 0
        sys.stdout.write(diff)
        print(f"generated/ is stale or was edited by hand; regenerate with: {emit.REGENERATE}",
              file=sys.stderr)
        return 1
    for path in emit.write_all():
        print(f"wrote {path.relative_to(emit.REPO_ROOT)}", file=sys.stderr)
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m derive", description=__doc__,
                                     formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    add_arguments(parser)
    return run(parser.parse_args(argv))
