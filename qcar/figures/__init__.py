"""Paper figures, one module per section (``qcar/figures/fig_<section>.py``).

Each module defines ``FIGURES``, a dict ``{"figN": make}`` where

    make(out_dir: pathlib.Path, full: bool = False) -> list[pathlib.Path]

draws the paper's Figure N (``full``: paper-quality resolution, else a quick
default), writes PNG(s) into ``out_dir`` atomically and returns their paths.
Modules are discovered, so adding a figure needs no edit here.  Figure
modules only draw: their numbers come from ``qcar.studies`` (the paper's
cases) or from the solvers.
"""

from __future__ import annotations

import importlib
import pkgutil
import re
from pathlib import Path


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
    def order(name):
        digits = re.sub(r"\D", "", name)
        return (0, int(digits), name) if digits else (1, 0, name)   # the paper's figures first, in number order

    return dict(sorted(found.items(), key=lambda kv: order(kv[0])))


def new_figure(*args, **kwargs):
    """A matplotlib figure on the non-interactive Agg backend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt.subplots(*args, **kwargs)


def save_figure(fig, path, dpi: int = 130, close: bool = True) -> Path:
    """Save a matplotlib figure atomically as PNG, then close it (pyplot keeps every open figure alive)."""
    from qcar.io import atomic_path
    from qcar.studies import car_label

    label = car_label()
    if label:
        fig.text(0.5, -0.02, label, ha="center", va="top", fontsize=8, color="tab:red")
    try:
        with atomic_path(path, suffix=".png") as tmp:
            fig.savefig(tmp, dpi=dpi, format="png", bbox_inches="tight")
    finally:
        if close:
            import matplotlib.pyplot as plt

            plt.close(fig)
    return Path(path)
