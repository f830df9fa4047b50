"""``qcar derive [--check]``: regenerate generated/ from derive/, or check it is fresh."""

from derive import cli as derive_cli


def register(sub):
    p = sub.add_parser("derive", help="regenerate generated/ from the SymPy derivations (or --check)",
                       description="Run the derivations in derive/ and write the numeric modules in "
                                   "generated/. With --check, regenerate into a temporary directory "
                                   "and exit 1 with a unified diff if anything differs.")
    derive_cli.add_arguments(p)
    p.set_defaults(func=derive_cli.run)
