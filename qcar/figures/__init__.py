"""Paper figures, one module per section (``qcar/figures/fig_<section>.py``).

Each module defines ``FIGURES``, a dict ``{"figN": make}`` where

    make(out_dir: pathlib.Path, full: bool = False) -> list[pathlib.Path]

draws the paper's Figure N (``full``: paper-quality resolution, else a quick
default), writes PNG(s) into ``out_dir`` atomically and returns their paths.
Modules are discovered, so adding a figure needs no edit here.
"""

from __future__ import annotations

import importlib
import pkgutil
import re


def registry() -> dict:
    """``{"fig2": make, ...}`` over every figure module, sorted by figure number."""
    import qcar.figures as pkg

    found = {}
    for info in pkgutil.iter_modules(pkg.__path__):
        if not info.name.startswith("fig_"):
            continue
        mod = importlib.import_module(f"qcar.figures.{info.name}")
        for key, make in mod.FIGURES.items():
            if key in found:
                raise ValueError(f"figure {key} is defined twice")
            found[key] = make
    return dict(sorted(found.items(), key=lambda kv: int(re.sub(r"\D", "", kv[0]) or 0)))


def new_figure(*args, **kwargs):
    """A matplotlib figure on the non-interactive Agg backend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt.subplots(*args, **kwargs)
