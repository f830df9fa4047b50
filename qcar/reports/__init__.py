"""Markdown reports: one module per paper section, the errata, and the reproduction report that assembles them.

Each section module defines ``section(out_dir, full) -> str``, a Markdown
body (no top heading) that reads the numbers of ``qcar.studies`` and links the
figures ``qcar.figures`` drew into ``out_dir``.  :mod:`qcar.reports.assemble`
runs everything (``qcar reproduce``).  Reports may import ``derive`` (the
verifier's verdicts); solvers never import a report.
"""
