"""The ``qcar`` command line.

Subcommands live in ``qcar/commands/<name>.py``; each defines
``register(subparsers)`` which adds its parser and sets ``func``.  They are
discovered, so a new command needs no edit here.

Conventions (every subcommand): ``--help`` lists each option with its default;
``--json`` prints exactly one JSON object on stdout; progress and messages go
to stderr; bad input exits 2 with one sentence and no traceback.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys

import qcar.commands


class UsageError(ValueError):
    """Bad input detected by a command (exit code 2)."""


class Parser(argparse.ArgumentParser):
    """argparse with one-sentence errors and defaults shown in --help."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", argparse.ArgumentDefaultsHelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message):
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        sys.exit(2)


def build_parser() -> Parser:
    parser = Parser(prog="qcar", description=__doc__.split("\n\n")[0])
    parser.add_argument("--version", action="version", version=f"qcar {qcar.__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    for info in sorted(pkgutil.iter_modules(qcar.commands.__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        importlib.import_module(f"qcar.commands.{info.name}").register(sub)
    return parser


def main(argv=None) -> int:
    """Entry point of the ``qcar`` console script."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help(sys.stderr)
        return 2
    try:
        code = args.func(args)
    except ValueError as exc:  # the API's contract for bad input
        print(f"qcar {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("qcar: interrupted", file=sys.stderr)
        return 130
    return int(code or 0)


import qcar  # noqa: E402  (version string for --version)
