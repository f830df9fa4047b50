"""The ``qcar`` command line.

Subcommands live in ``qcar/commands/<name>.py``; each defines
``register(subparsers)`` which adds its parser and sets ``func``.  They are
discovered, so a new command needs no edit here.

Conventions (every subcommand): ``--help`` lists each option with its default;
the human-readable result goes to stdout, progress and notes to stderr;
``--json`` prints exactly one JSON object on stdout; bad input
(:class:`qcar.errors.InputError`) exits 2 with one sentence and no traceback;
any other exception is a bug and shows as one (traceback, exit 1).
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import re
import sys

import qcar
import qcar.commands
from qcar.errors import InputError

# argparse takes "-2e-3" for an option because its own pattern knows no exponent;
# every number qcar accepts, signed and in any notation, is a value.
_NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")


class Parser(argparse.ArgumentParser):
    """argparse with one-sentence errors, defaults shown in --help and negative numbers as values."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", argparse.ArgumentDefaultsHelpFormatter)
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def error(self, message):
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        sys.exit(2)


def command_modules() -> list[str]:
    """The subcommand modules of ``qcar.commands``, by name (found without importing them)."""
    return sorted(m.name for m in pkgutil.iter_modules(qcar.commands.__path__) if not m.name.startswith("_"))


def build_parser(only: str | None = None) -> Parser:
    """The parser: every command (``only=None``), or just the module of one command.

    Registering a command imports its module, which imports no solver; building
    only the command asked for keeps ``qcar params`` from paying for the others.
    """
    parser = Parser(prog="qcar", description=__doc__.split("\n\n")[0])
    parser.add_argument("--version", action="version", version=f"qcar {qcar.__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    for name in command_modules():
        if only is None or name == only:
            importlib.import_module(f"qcar.commands.{name}").register(sub)
    return parser


def _command_module(argv) -> str | None:
    """The module of the subcommand ``argv`` names (``basin-dimension`` -> ``basin_dimension``), if any."""
    for a in argv:
        if a.startswith("-"):
            return None            # a top-level option first: the full parser handles it
        name = a.replace("-", "_")
        return name if name in command_modules() else None
    return None


def main(argv=None) -> int:
    """Entry point of the ``qcar`` console script."""
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv == ["--version"]:
        print(f"qcar {qcar.__version__}")
        return 0
    parser = build_parser(_command_module(argv))
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help(sys.stderr)
        return 2
    try:
        import numpy as np

        from qcar import limits
        from qcar.commands._common import distinct_outputs

        distinct_outputs(args)

        # this run's limits only (--max-memory, --max-minutes): main() called in process again (tests,
        # notebooks) has the defaults. Floating-point warnings are the solvers' business: each result a
        # command prints is checked (a non-finite one where a number is due is an InputError sentence),
        # never a raw numpy warning
        with limits.configured(getattr(args, "max_memory", None), getattr(args, "max_minutes", None)), \
                np.errstate(all="ignore"):
            code = args.func(args)
    except InputError as exc:  # bad input: one sentence; anything else is a bug and keeps its traceback
        print(f"qcar {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("qcar: interrupted", file=sys.stderr)
        return 130
    return int(code or 0)
