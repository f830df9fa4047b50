"""Heat maps of a sweep (drawing only; the sweep itself never imports this)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from qcar.sweep.spec import get_kind
from qcar.sweep.store import SweepResult


def _edges(v: np.ndarray) -> np.ndarray:
    if len(v) == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = (v[1:] + v[:-1]) / 2
    return np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])


def plot(result: SweepResult, path, output: str | None = None) -> Path:
    """Heat map of one output (default: the main one) over the sweep grid, saved atomically as PNG."""
    from qcar.figures import new_figure
    from qcar.figures import save_figure

    kind = get_kind(result.spec.kind)
    output = output or kind.outputs[0]
    z = np.ma.masked_invalid(result.arrays[output])
    level = kind.levels.get(output)
    fig, ax = new_figure(figsize=(6.4, 4.8))
    try:
        straddles = level is not None and z.count() and z.min() < level < z.max()
        if straddles:
            from matplotlib.colors import TwoSlopeNorm

            style = {"cmap": "RdBu_r", "norm": TwoSlopeNorm(vcenter=level, vmin=z.min(), vmax=z.max())}
        else:
            style = {"cmap": "viridis"}
        mesh = ax.pcolormesh(_edges(result.x), _edges(result.y), z, shading="flat", **style)
        if straddles and min(z.shape) > 1:
            ax.contour(result.x, result.y, z, levels=[level], colors="k", linewidths=1.2)
        fig.colorbar(mesh, ax=ax, label=kind.labels.get(output, output))
        def symbol(name):   # a declared model's own coefficient is not one of the kind's parameters
            return kind.param(name).symbol if name in {p.name for p in kind.params} else name

        sx, sy = (symbol(a.name) or a.name for a in (result.spec.x, result.spec.y))
        ax.set_xlabel(sx)
        ax.set_ylabel(sy)
        fixed = ", ".join(f"{symbol(k)} = {v:+d}" if isinstance(v, int) else
                          f"{symbol(k)} = {v:.4g}" for k, v in sorted(result.spec.fixed.items())
                          if symbol(k) and isinstance(v, (int, float)) and not isinstance(v, bool))
        ax.set_title(f"qcar sweep {kind.name}: {kind.labels.get(output, output)} over ({sx}, {sy})\n{fixed}",
                     fontsize=10)
        return save_figure(fig, path)
    finally:
        import matplotlib.pyplot as plt

        plt.close(fig)
