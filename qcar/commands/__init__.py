"""One module per ``qcar`` subcommand, discovered by ``qcar.cli``.

Shared helpers for commands live in ``qcar.commands._common``.
"""
