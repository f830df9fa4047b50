"""``qcar stability {roots,chart}``: characteristic roots and stability charts of Section 3."""

from __future__ import annotations

import argparse

from qcar.commands._common import finite_float, info, print_json, sign_type


class _Formatter(argparse.RawDescriptionHelpFormatter, argparse.ArgumentDefaultsHelpFormatter):
    """Defaults in --help, and the JSON schema epilog kept as written."""

_ALPHA_HELP = "linear damping α; the default is the paper's value C1/sqrt(k1 M)"
_SIGN_HELP = "sign of U = ±(b1 y(t−τ) + b2 ẏ(t−τ)); +1 as printed in Eq. (5)"

_CHART_EPILOG = """\
JSON schema (--json): {"charts": [one object per --tau]}, each with
  tau, alpha, feedback_sign, b1_range, b2_range;
  curves: [{"kind": "static" | "hopf", "points": [[b1, b2, s], ...], "crossing": [...]}]
    the D-subdivision curves inside the box (a point just outside is kept at each end so
    lines reach the edge); s is the crossing frequency (mu = ±i s; 0 on the static line
    b1 = feedback_sign of Eq. (10)); crossing[k] is the change in the number of roots
    with Re mu > 0 when the curve is crossed towards its left-hand normal (left of the
    direction of increasing s, or of increasing b2 on the static line): ±2 for a pair,
    ±1 for the real root, from implicit differentiation of Eq. (9);
  stable_region: {"b1": [...], "b2": [...], "mask": [[0|1, ...], ...], "area",
    "area_uncertainty", "cell_area", "touches_box"}
    a GRID x GRID mask of cell centres (rows follow b2, columns b1), 1 where Eq. (9)
    has no root with Re mu >= 0; area = stable cells x cell area, inside the box only;
    area_uncertainty = half the area of the cells on the mask's edge; touches_box is
    true when the stable set reaches the edge (then the set extends beyond the box);
  unstable_counts: the same grid, the number of roots with Re mu > 0 at each point,
    counted by the argument principle on the imaginary axis (independent of the curves);
  regions: connected regions of equal count, [{"unstable_roots", "cells", "area", "point"}];
  spectral_check: {"points", "agree", "disagreements": [[b1, b2, count, spectral], ...],
    "checked": [[b1, b2], ...]}
    the count recomputed from the pseudospectral roots at each region's point and on a
    SPECTRAL_GRID^2 sub-grid.
"""


def register(sub):
    from qcar.parameters import paper_dimensionless

    alpha = paper_dimensionless()["alpha"]
    p = sub.add_parser(
        "stability", help="characteristic roots and stability charts of the delayed feedback (Section 3)",
        description="Linear stability of y = 0 for Eq. (5) with F0 = 0: the characteristic quasi-polynomial "
                    "mu^2 + alpha mu + 1 = feedback_sign (b1 + b2 mu) exp(-mu tau) of Eq. (9), its rightmost "
                    "roots (Chebyshev pseudospectral discretisation refined by Newton), and D-subdivision "
                    "stability charts in the (b1, b2) plane (Eqs. (10)-(12)).")
    ss = p.add_subparsers(dest="action", metavar="ACTION", required=True)

    r = ss.add_parser("roots", help="rightmost characteristic roots of Eq. (9)",
                      description="Rightmost roots of Eq. (9), sorted by decreasing real part, complex pairs as "
                                  "both conjugates, each with its residual |p(mu)|. At tau = 0 (or b1 = b2 = 0) "
                                  "the equation is a quadratic and its two roots are given.")
    r.add_argument("--b1", type=finite_float, required=True, help="delayed displacement gain b1")
    r.add_argument("--b2", type=finite_float, required=True, help="delayed velocity gain b2")
    r.add_argument("--tau", type=finite_float, required=True, help="delay tau (>= 0)")
    r.add_argument("--alpha", type=finite_float, default=alpha, help=_ALPHA_HELP)
    r.add_argument("--feedback-sign", type=sign_type, default=1, help=_SIGN_HELP)
    r.add_argument("--count", type=int, default=6,
                   help="number of roots (a complex pair is not split, so one more may be listed)")
    r.add_argument("--json", action="store_true",
                   help='print {"roots": [[re, im], ...], "residuals": [...]} on stdout')
    r.set_defaults(func=run_roots)

    c = ss.add_parser("chart", help="stability chart(s) in the (b1, b2) plane",
                      description="D-subdivision curves of Eqs. (10) and (12) in a (b1, b2) box for each delay, "
                                  "every region labelled with its number of roots in the right half-plane "
                                  "(argument principle, checked against the spectral roots).",
                      epilog=_CHART_EPILOG, formatter_class=_Formatter)
    c.add_argument("--tau", type=finite_float, nargs="+", required=True, metavar="T",
                   help="one or more delays (>= 0)")
    c.add_argument("--alpha", type=finite_float, default=alpha, help=_ALPHA_HELP)
    c.add_argument("--feedback-sign", type=sign_type, default=1, help=_SIGN_HELP)
    c.add_argument("--b1-range", type=finite_float, nargs=2, default=(-3.0, 2.0), metavar=("LO", "HI"),
                   help="b1 interval of the box")
    c.add_argument("--b2-range", type=finite_float, nargs=2, default=(-3.0, 2.0), metavar=("LO", "HI"),
                   help="b2 interval of the box")
    c.add_argument("--grid", type=int, default=201, help="grid points per axis for the region labels")
    c.add_argument("--spectral-grid", type=int, default=9,
                   help="points per axis of the sub-grid checked against the spectral roots (0: regions only)")
    c.add_argument("--png", default=None, metavar="FILE", help="also draw the chart(s) into this PNG file")
    c.add_argument("--json", action="store_true", help="print the charts as one JSON object (schema below)")
    c.set_defaults(func=run_chart)


def run_roots(args):
    from qcar.stability import rightmost_roots

    res = rightmost_roots(args.b1, args.b2, args.tau, alpha=args.alpha, feedback_sign=args.feedback_sign,
                          count=args.count)
    if args.json:
        print_json({"roots": [[z.real, z.imag] for z in res.roots], "residuals": res.residuals})
    else:
        for z, e in zip(res.roots, res.residuals):
            info(f"{z.real:+.12f} {z.imag:+.12f}i   |p| = {e:.1e}")
    return 0


def run_chart(args):
    from pathlib import Path

    from qcar import validation as check
    from qcar.io import writable_file
    from qcar.stability import stability_chart

    taus = [check.nonnegative("tau", t) for t in args.tau]
    b1_range = check.interval("b1-range", *args.b1_range)
    b2_range = check.interval("b2-range", *args.b2_range)
    check.integer_at_least("grid", args.grid, 3)
    check.integer_at_least("spectral-grid", args.spectral_grid, 0)
    png = writable_file(Path(args.png), "--png") if args.png else None
    charts = []
    for t in taus:
        ch = stability_chart(t, alpha=args.alpha, feedback_sign=args.feedback_sign, b1_range=b1_range,
                             b2_range=b2_range, grid=args.grid, spectral_grid=args.spectral_grid)
        sc = ch.spectral_check
        info(f"tau = {t:g}: stable area {ch.stable_area:.4f} ± {ch.stable_area_uncertainty:.4f}"
             f"{' (reaches the box edge)' if ch.stable_touches_box else ''}; "
             f"spectral check {sc['agree']}/{sc['points']} agree")
        charts.append(ch)
    if png is not None:
        from qcar.figures.fig_stability import draw_charts
        from qcar.io import save_figure

        fig = draw_charts(charts, title="Stability chart of Eq. (9)")
        save_figure(fig, png)
        info(f"wrote {png}")
    if args.json:
        print_json({"charts": [ch.to_json() for ch in charts]})
    return 0
