"""Fig. 2: the MR damper's hysteresis loop, Fh against the relative displacement, at Ω = 0.8.

The paper gives only "Ω = 0.8" for this figure. qcar drives the damper with
a harmonic relative motion y = Y sin(Ω0 T) at Ω0 = 0.8 ω (ω = √(k1/M)) and
the paper's k2, C1, C2, for a few amplitudes Y, and plots the generated
damper force Fh(y, ẏ) of Eq. (1). The amplitudes are qcar's choice.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from generated import model as gen
from qcar.figures import new_figure
from qcar.io import save_figure
from qcar.parameters import PAPER_PHYSICAL, dimensionless

OMEGA_RATIO = 0.8
AMPLITUDES_M = (0.02, 0.04, 0.06)


def hysteresis_loop(amplitude, omega_ratio=OMEGA_RATIO, n=721, physical=None):
    """Relative displacement and damper force over one period of y = Y sin(Ω0 T).

    Parameters
    ----------
    amplitude : float
        Y, m.
    omega_ratio : float, default 0.8
        Ω = Ω0/ω.
    n : int
        Samples over one period.
    physical : dict, optional
        M, k1, k2, C1, C2 (default: the paper's).

    Returns
    -------
    (y, Fh) : arrays, m and N.
    """
    phys = dict(PAPER_PHYSICAL if physical is None else physical)
    omega = dimensionless(**phys)["omega"]
    w0 = omega_ratio * omega
    T = np.linspace(0.0, 2 * np.pi / w0, n)
    y = amplitude * np.sin(w0 * T)
    ydot = amplitude * w0 * np.cos(w0 * T)
    return y, gen.damper_force(y, ydot, phys["k2"], phys["C1"], phys["C2"])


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
    path = save_figure(fig, Path(out_dir) / "fig2.png")
    import matplotlib.pyplot as plt

    plt.close(fig)
    return [path]


FIGURES = {"fig2": fig2}
