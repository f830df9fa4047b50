"""The Melnikov threshold against the safe basins: the paper's own validation of Section 4.

The paper derives a critical forcing F0c (Eq. (14)) above which the stable and
unstable manifolds of the saddles intersect transversally, and says "the
accuracy of the method is obtained from the fractal basin boundaries". This
module sweeps the forcing amplitude F0 at fixed gains and delay, measures the
safe basin at each F0 (``qcar.basins``) and puts the forcing at which

* the safe fraction starts to fall: the first F0 at which it is more than
  ``EROSION_DROP`` (5 %, relative) below the unforced basin's, and
* the basin boundary turns fractal: the first F0 at which the lower end of the
  95 % interval of 2 − α (MGOY uncertainty exponent α, the dimension of the
  boundary measured without box counting) exceeds 1 + ``FRACTAL_MARGIN``
  (a smooth boundary gives 1; the margin absorbs the finite-grid bias),

beside F0c, re-derived (``qcar.melnikov.critical_forcing``) and as printed
(``qcar.melnikov.critical_forcing_printed``), at the same parameters and under
the same sign of U.

The Melnikov criterion is first order in the perturbation (damping, feedback
and forcing all small), while the paper's forcing and gains are not small, and a
transversal intersection is necessary for fractal boundaries but erosion of a
basin over a finite run is not the same event; a gap between F0c and the
numerical onsets is expected and is reported, not tuned away.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from qcar import basins, melnikov
from qcar import validation as check
from qcar.parameters import ModelParameters

__all__ = ["EROSION_DROP", "FRACTAL_MARGIN", "MelnikovBasinSweep", "melnikov_vs_basins", "first_crossing",
           "report", "figure"]

EROSION_DROP = 0.05
"""Relative fall of the safe fraction below the unforced one that counts as erosion."""

FRACTAL_MARGIN = 0.1
"""2 − α must exceed 1 + FRACTAL_MARGIN (lower 95 % bound) for the boundary to count as fractal."""


@dataclass(frozen=True)
class MelnikovBasinSweep:
    """Safe-basin measures along F0 beside the Melnikov threshold.

    Attributes
    ----------
    b1, b2, tau, Omega : float
        Gains, delay and forcing frequency (fixed along the sweep).
    feedback_sign : int
        Sign of U used for both the basins and F0c.
    F0 : ndarray
        Forcing amplitudes swept (increasing).
    safe_fraction, dimension_safe_set, dimension_boundary, uncertainty_dimension : ndarray
        At each F0 (nan where the safe set is empty or has no boundary).
    dimension_boundary_ci, uncertainty_dimension_ci : ndarray, shape (n, 2)
        95 % intervals of the log-log fits.
    unforced_safe_fraction : float
        Safe fraction at F0 = 0 (the reference for erosion).
    F0c, F0c_printed : float
        Melnikov threshold, re-derived and from Eq. (14) as printed.
    erosion_onset, fractal_onset : float
        First F0 of the sweep meeting the erosion / fractal criterion (nan if none).
    grid, periods, window
        The basin choices.
    """

    b1: float
    b2: float
    tau: float
    Omega: float
    feedback_sign: int
    F0: np.ndarray
    safe_fraction: np.ndarray
    dimension_safe_set: np.ndarray
    dimension_boundary: np.ndarray
    dimension_boundary_ci: np.ndarray
    uncertainty_dimension: np.ndarray
    uncertainty_dimension_ci: np.ndarray
    unforced_safe_fraction: float
    F0c: float
    F0c_printed: float
    erosion_onset: float
    fractal_onset: float
    grid: int
    periods: float
    window: tuple


def first_crossing(x, flags) -> float:
    """The first x at which ``flags`` is true (x increasing); nan if it never is."""
    x = np.asarray(x, dtype=float)
    flags = np.asarray(flags, dtype=bool)
    if x.shape != flags.shape:
        raise ValueError(f"x and flags must have the same shape, got {x.shape} and {flags.shape}")
    hit = np.flatnonzero(flags)
    return float(x[hit[0]]) if hit.size else math.nan


def _forcings(F0_values):
    f = check.finite_array("F0_values", F0_values)
    if f.ndim != 1 or f.size < 2:
        raise ValueError("F0_values must be a 1-D array of at least 2 forcing amplitudes")
    if np.any(f < 0) or np.any(np.diff(f) <= 0):
        raise ValueError("F0_values must be nonnegative and strictly increasing")
    return f


def melnikov_vs_basins(b1, b2, tau, F0_values, Omega=0.8, feedback_sign=-1, grid=64,
                       periods=basins.DEFAULT_PERIODS, window=basins.DEFAULT_WINDOW, progress=False,
                       step=None) -> MelnikovBasinSweep:
    """Sweep F0 at fixed gains and delay: safe fraction and boundary dimension against the Melnikov F0c.

    Parameters
    ----------
    b1, b2 : float
        Delayed displacement and velocity gains.
    tau : float
        Delay (>= 0).
    F0_values : array_like
        Forcing amplitudes, nonnegative, strictly increasing, at least 2.
    Omega : float
        Forcing frequency (> 0), default 0.8 as in Figs. 7-12.
    feedback_sign : {+1, -1}
        Sign of U for the basins and for F0c; default -1, the sign the basin
        figures need (``qcar.figures.fig_basins.convention_check``).
    grid, periods, window
        As in :func:`qcar.basins.safe_basin` (constant history, default escape radius).
    progress : bool
        One line per F0 on stderr.
    step : float, optional
        Integration step (default ``qcar.dde.DEFAULT_STEP``).

    Returns
    -------
    MelnikovBasinSweep
    """
    f = _forcings(F0_values)
    sign = check.sign("feedback_sign", feedback_sign)
    params = [ModelParameters(b1=b1, b2=b2, tau=tau, F0=float(x), Omega=Omega, feedback_sign=sign) for x in f]
    F0c = float(melnikov.critical_forcing(tau, b1, b2, Omega, feedback_sign=sign))
    F0c_printed = float(melnikov.critical_forcing_printed(tau, b1, b2, Omega, feedback_sign=sign))

    def one(p):
        res = basins.safe_basin(p, grid=grid, window=window, periods=periods, step=step)
        return basins.basin_measures(res.safe, res.window)

    ref = one(params[0]) if f[0] == 0 else one(ModelParameters(b1=b1, b2=b2, tau=tau, F0=0.0, Omega=Omega,
                                                                feedback_sign=sign))
    rows = []
    for k, p in enumerate(params):
        m = ref if (k == 0 and f[0] == 0) else one(p)
        rows.append(m)
        if progress:
            print(f"F0 = {p.F0:g}: safe fraction {m['safe_fraction']:.3f}, 2 - alpha "
                  f"{m['uncertainty_exponent']['dimension']:.3f}", file=sys.stderr)
    safe = np.array([m["safe_fraction"] for m in rows])
    dset = np.array([m["dimension_safe_set"]["value"] for m in rows])
    dbd = np.array([m["dimension_boundary"]["value"] for m in rows])
    dbd_ci = np.array([m["dimension_boundary"]["ci"] for m in rows], dtype=float)
    due = np.array([m["uncertainty_exponent"]["dimension"] for m in rows])
    due_ci = np.array([m["uncertainty_exponent"]["dimension_ci"] for m in rows], dtype=float)
    ref_safe = ref["safe_fraction"]
    eroded = safe < (1.0 - EROSION_DROP) * ref_safe
    with np.errstate(invalid="ignore"):
        fractal = due_ci[:, 0] > 1.0 + FRACTAL_MARGIN
    return MelnikovBasinSweep(b1=float(b1), b2=float(b2), tau=float(tau), Omega=float(Omega), feedback_sign=sign,
                              F0=f, safe_fraction=safe, dimension_safe_set=dset, dimension_boundary=dbd,
                              dimension_boundary_ci=dbd_ci, uncertainty_dimension=due, uncertainty_dimension_ci=due_ci,
                              unforced_safe_fraction=float(ref_safe), F0c=F0c, F0c_printed=F0c_printed,
                              erosion_onset=first_crossing(f, eroded), fractal_onset=first_crossing(f, fractal),
                              grid=int(grid), periods=float(periods), window=tuple(window))


# ------------------------------------------------------------------ report

CASES = (("no feedback", 0.0, 0.0, 0.0), ("Fig. 10 gains", 0.3, 0.8, 0.4))
"""(label, b1, b2, tau) of the sweeps in the report (Omega = 0.8, the basin figures' sign of U)."""


def _sweeps(full):
    from qcar.figures.fig_basins import FIGURE_SIGN

    f0 = np.round(np.arange(0.0, 0.8 + 1e-9, 0.025 if full else 0.05), 6)
    grid = 100 if full else 64
    return [(label, melnikov_vs_basins(b1, b2, tau, f0, feedback_sign=FIGURE_SIGN, grid=grid, progress=True))
            for label, b1, b2, tau in CASES]


def figure(sweeps, path: Path) -> Path:
    """Safe fraction and boundary dimensions against F0, with F0c (re-derived, printed) and the onsets."""
    from qcar.figures import new_figure
    from qcar.io import save_figure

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


def _bracket(F0, onset):
    """The onset lies between the last F0 swept before it and itself."""
    if not math.isfinite(onset):
        return "none in the sweep"
    k = int(np.flatnonzero(F0 == onset)[0])
    return f"≤ {onset:.3f}" if k == 0 else f"({F0[k - 1]:.3f}, {onset:.3f}]"


def _judge(F0, onset, F0c):
    """Agrees if F0c lies in the bracket of the onset widened by one sweep step each side."""
    if not math.isfinite(onset):
        return "no onset in the sweep"
    k = int(np.flatnonzero(F0 == onset)[0])
    step = float(F0[1] - F0[0])
    lo = F0[k - 1] if k > 0 else -math.inf
    if lo - step <= F0c <= onset + step:
        return f"agrees to the sweep step (onset − F0c = {onset - F0c:+.3f})"
    return f"differs: onset ≈ {onset / F0c:.2f} F0c ({onset - F0c:+.3f})"


def report(out_dir, full: bool = False) -> str:
    """Markdown section body: F0 sweeps of the safe basin beside the Melnikov F0c, with a figure.

    Writes ``compare_melnikov_basins.png`` into ``out_dir``.
    """
    from qcar.io import writable_dir

    out = writable_dir(out_dir, "out_dir")
    sweeps = _sweeps(full)
    png = figure(sweeps, Path(out) / "compare_melnikov_basins.png")
    return report_markdown(sweeps, png.name)


def report_markdown(sweeps, png_name: str) -> str:
    """The Markdown of :func:`report` for sweeps already computed: [(label, MelnikovBasinSweep), ...]."""
    s0 = sweeps[0][1]
    dstep = float(s0.F0[1] - s0.F0[0])  # the report's sweeps share one F0 list
    lines = [
        f"Figure: `{png_name}`. Each case sweeps F0 = {s0.F0[0]:g}…{s0.F0[-1]:g} in steps of {dstep:g} "
        f"on a {s0.grid}² grid over the window {s0.window}, {s0.periods:g} forcing periods, constant history, "
        f"sign of U {s0.feedback_sign:+d} (the sign the basin figures need), Ω = {s0.Omega:g}. "
        f"Erosion onset: first F0 with safe fraction below {1 - EROSION_DROP:.0%} of the unforced one; "
        f"fractal onset: first F0 with the lower 95 % bound of 2 − α above {1 + FRACTAL_MARGIN:g}.",
        "",
        "| case | F0c re-derived | F0c Eq. (14) printed | erosion onset | fractal onset | erosion vs re-derived F0c "
        "| fractal vs re-derived F0c | fractal vs printed F0c |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for label, s in sweeps:
        lines.append(f"| {label} (b1 = {s.b1:g}, b2 = {s.b2:g}, τ = {s.tau:g}) | {s.F0c:.4f} | {s.F0c_printed:.4f} "
                     f"| {_bracket(s.F0, s.erosion_onset)} | {_bracket(s.F0, s.fractal_onset)} | "
                     f"{_judge(s.F0, s.erosion_onset, s.F0c)} | {_judge(s.F0, s.fractal_onset, s.F0c)} | "
                     f"{_judge(s.F0, s.fractal_onset, s.F0c_printed)} |")
    lines += ["", "Sweep values (safe fraction; 2 − α; box dimension of the boundary):", ""]
    head = "| F0 | " + " | ".join(label for label, _ in sweeps) + " |"
    lines += [head, "|---" * (len(sweeps) + 1) + "|"]
    for k, f0 in enumerate(s0.F0):
        cells = [f"{s.safe_fraction[k]:.3f}; {s.uncertainty_dimension[k]:.3f}; {s.dimension_boundary[k]:.3f}"
                 for _, s in sweeps]
        lines.append(f"| {f0:g} | " + " | ".join(cells) + " |")
    agree = [_judge(s.F0, s.fractal_onset, s.F0c).startswith("agrees") for _, s in sweeps]
    lines += [
        "",
        "Reading: the Melnikov threshold is first order in damping, feedback and forcing, and says when the "
        "manifolds of the saddles first intersect; the basins are integrated at the paper's finite values for a "
        "finite run. "
        + ("In every case swept the boundary turns fractal where the re-derived F0c predicts, to the sweep step"
           if all(agree) else
           f"The fractal onset matches the re-derived F0c in {sum(agree)} of the {len(agree)} cases swept "
           "(table above), so the basins confirm the threshold only that far")
        + ".",
    ]
    return "\n".join(lines) + "\n"
