"""What the paper prints, transcribed: the values its tables, figures and text state.

These are the paper's numbers (``derive/printed/`` holds its equations), kept
apart from everything qcar computes so that a report can put the two side by
side.  Axis ranges are read off the figures; where a figure's value is
illegible it is not here (the choice qcar makes instead lives with the study
that makes it, in ``qcar.studies``).

Reference: R. D. Naik, P. M. Singru, Commun Nonlinear Sci Numer Simulat 16
(2011) 3397-3410.
"""

from __future__ import annotations

TABLE1 = (
    (0.0, 0.0, 1.885), (0.2, -0.266, 1.870), (0.4, -0.527, 1.826),
    (0.6, -0.781, 1.755), (0.8, -1.023, 1.661), (1.0, -1.25, 1.549),
)
"""Table 1: (τ, D1, D2) as printed."""

FIG5 = {"tau": 0.4, "F0": 0.255, "Omega": 0.8}
"""The parameters printed with Fig. 5."""

FIG6_AXIS = (0.3, 0.75)
"""The F0c axis range of Fig. 6 (the only quantitative content of that figure)."""

BASIN_PANELS = {
    "7": (0.0, 0.0, 0.0, 0.2624, 1.869),
    "8a": (0.3, 0.8, 0.1, 0.2624, 1.986),
    "8b": (0.3, 0.8, 0.1, 0.4, 1.985),
    "9a": (0.3, 0.8, 0.1, 0.5, 1.983),
    "9b": (0.3, 0.8, 0.1, 0.66, 1.978),
    "10a": (0.3, 0.8, 0.4, 0.2624, 1.983),
    "10b": (0.3, 0.8, 0.4, 0.4, 1.981),
    "11a": (0.3, 0.8, 0.4, 0.5, 1.980),
    "11b": (0.3, 0.8, 0.4, 0.66, 1.976),
    "12a": (0.3, 0.0, 0.4, 0.364, 1.976),
    "12b": (0.0, 0.3, 0.4, 0.364, 1.953),
}
"""Figs. 7-12: panel -> (b1, b2, τ, F0, printed "fractal dimension"), all at Ω = 0.8."""

FIG12_CLAIM = {"F0": 0.364, "gain": 0.3}
"""Fig. 12's comparison: state feedback (gain, 0) against velocity feedback (0, gain) at this F0."""

RESONANCE_FIGURES = {
    "primary_taus": (0.01, 0.4),
    "fig15_sigmas": (0.425, 0.03),
    "fig18_tau": 1.52,
    "sigma_ranges": {"fig13": (-5.0, 3.0), "fig16": (-4.0, 4.0), "fig18": (0.605, 0.725)},
    "tau_ranges": {"fig14": (0.0, 0.8), "fig15": (0.1, 2.8), "fig17": (0.0, 1.2)},
}
"""Figs. 13-18: the delays, detunings and axis ranges the paper states."""

RESONANCE_PRINTED = {
    "fig13_rmax": 0.35,            # r axis of Fig. 13 ends at 0.35
    "fig14_Fc": (0.2, 1.0),        # F_c axis of Fig. 14
    "fig16_r": (0.02, 0.12),       # r axis of Fig. 16
    "fig17_Fc": (4.0, 11.0),       # F_c axis of Fig. 17
    "fig18_window": (0.605, 0.725),
    "fig18_fold": 0.620,
    "optimal_tau": (0.0, 0.4),
}
"""What Section 5's figures and text show (read off their axes and text)."""
