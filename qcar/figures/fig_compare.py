"""The Melnikov threshold against the safe basins (``compare_melnikov_basins.png``), drawn from
``qcar.studies.compare``."""

from __future__ import annotations

from pathlib import Path

from qcar.compare import EROSION_DROP, FRACTAL_MARGIN
from qcar.figures import new_figure
from qcar.figures import save_figure


def figure(sweeps, path: Path) -> Path:
    """Safe fraction and boundary dimensions against F0, with F0c (re-derived, printed) and the onsets."""
    fig, axs = new_figure(2, len(sweeps), figsize=(5.5 * len(sweeps), 7.0), squeeze=False, sharex="col")
    for col, (label, s) in enumerate(sweeps):
        top, bot = axs[0, col], axs[1, col]
        top.plot(s.F0, s.safe_fraction, "o-", color="k", ms=3, label="safe fraction")
        top.axhline((1 - EROSION_DROP) * s.unforced_safe_fraction, color="0.6", lw=0.8, ls=":",
                    label=f"{1 - EROSION_DROP:.0%} of the unforced basin")
        top.set_ylabel("safe fraction of the window")
        top.set_title(f"{label}: $b_1$ = {s.b1:g}, $b_2$ = {s.b2:g}, τ = {s.tau:g}, Ω = {s.Omega:g}, "
                      f"sign {s.feedback_sign:+d}", fontsize=9)
        bot.plot(s.F0, s.uncertainty_dimension, "o-", ms=3, color="C0", label=r"$2-\alpha$ (uncertainty exponent)")
        bot.fill_between(s.F0, s.uncertainty_dimension_ci[:, 0], s.uncertainty_dimension_ci[:, 1], color="C0",
                         alpha=0.2, lw=0)
        bot.plot(s.F0, s.dimension_boundary, "s-", ms=3, color="C1", label="box dimension of the boundary")
        bot.axhline(1 + FRACTAL_MARGIN, color="0.6", lw=0.8, ls=":", label=f"fractal criterion {1 + FRACTAL_MARGIN:g}")
        bot.set_ylabel("boundary dimension")
        bot.set_xlabel(r"forcing amplitude $F_0$")
        for ax in (top, bot):
            ax.axvline(s.F0c, color="C3", lw=1.2, label=f"$F_{{0c}}$ re-derived = {s.F0c:.3f}")
            ax.axvline(s.F0c_printed, color="C3", lw=1.2, ls="--", label=f"$F_{{0c}}$ Eq. (14) printed = "
                                                                         f"{s.F0c_printed:.3f}")
            ax.grid(alpha=0.3)
        top.legend(fontsize=7, loc="lower left")
        bot.legend(fontsize=7, loc="upper left")
    fig.suptitle(f"Melnikov threshold against the safe basins ({sweeps[0][1].grid}², "
                 f"{sweeps[0][1].periods:g} periods)", fontsize=10)
    save_figure(fig, path)
    return path


def make(out_dir: Path, full: bool = False) -> list[Path]:
    """Draw ``compare_melnikov_basins.png`` from the report's sweeps (shared through the study's cache)."""
    from qcar.studies.compare import sweeps

    return [figure(sweeps(full), Path(out_dir) / "compare_melnikov_basins.png")]


FIGURES = {"compare": make}
