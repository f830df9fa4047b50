"""Fig. 2: the MR damper's hysteresis loop, Fh against the relative displacement, at Ω = 0.8
(data: ``qcar.studies.model``)."""

from __future__ import annotations

from pathlib import Path

from qcar.figures import new_figure
from qcar.figures import save_figure
from qcar.studies.model import AMPLITUDES_M, hysteresis_loop


def fig2(out_dir: Path, full: bool = False) -> list[Path]:
    """Draw Fig. 2 into ``out_dir/fig2.png``."""
    fig, ax = new_figure(figsize=(6.4, 4.6))
    for amp in AMPLITUDES_M:
        y, fh = hysteresis_loop(amp, n=1441 if full else 361)
        ax.plot(y * 1e3, fh, label=f"Y = {amp * 1e3:.0f} mm")
    ax.set_xlabel(r"relative displacement $y = x - x_0$ (mm)")
    ax.set_ylabel(r"damper force $F_h$ (N)")
    ax.set_title(r"Fig. 2: hysteresis loop of the MR damper, $\Omega = 0.8$" "\n"
                 r"$y = Y\sin(\Omega_0 T)$, $\Omega_0 = 0.8\,\omega$; paper's $k_2, C_1, C_2$", fontsize=10)
    ax.axhline(0, color="0.7", lw=0.6)
    ax.axvline(0, color="0.7", lw=0.6)
    ax.legend()
    return [save_figure(fig, Path(out_dir) / "fig2.png")]


FIGURES = {"fig2": fig2}
