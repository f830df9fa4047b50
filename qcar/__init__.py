"""qcar: re-derive, check and extend Naik & Singru (2011), a quarter-car model
with delayed displacement and velocity feedback.

The numeric formulas live in ``generated/`` (emitted from the SymPy
derivations in ``derive/``); this package owns parameters, conventions,
solvers, figures and the command line.
"""

__version__ = "0.2.0"
