"""The paper's figures and claims as numbers, one module per section.

Solvers (``qcar.stability``, ``qcar.melnikov``, ``qcar.basins``, ...) work for
any model; a study fixes the paper's cases (its vehicle, gains, delays,
forcings, and the choices qcar makes where the paper states none), runs the
solvers and returns numbers and dataclasses.  ``qcar.reports`` turns them
into Markdown and ``qcar.figures`` draws them; a study does neither.
Expensive results are cached within a process, so a figure and the report
that discusses it share one computation.
"""
