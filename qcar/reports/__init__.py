"""Markdown reports: one module per paper section, the errata, and the reproduction report that assembles them.

Each section module defines ``section(out_dir, full) -> str``, a Markdown
body (no top heading) that reads the numbers of ``qcar.studies`` and links the
figures ``qcar.figures`` drew into ``out_dir``.  A report lays out and words what its study states; the
verdicts, their thresholds and every number derived from results are the study's (named, documented properties,
functions and constants; tests/qcar/test_report_layer.py enforces it).  :mod:`qcar.reports.assemble`
runs everything (``qcar reproduce``).  Reports may import ``derive`` (the
verifier's verdicts); solvers never import a report.
"""
