"""``qcar stability {roots,chart,hopf}``: characteristic roots, stability charts and Hopf criticality (Section 3)."""

from __future__ import annotations

import argparse
import math

from qcar.commands._common import (add_limit_options, add_model_options, add_output_options, car_of, finite_float,
                                   integer, model_from_args, note, output_paths, print_json, say)


class _Formatter(argparse.RawDescriptionHelpFormatter, argparse.ArgumentDefaultsHelpFormatter):
    """Defaults in --help, and the JSON schema epilog kept as written."""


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
  model (with --model only): {"name", "coefficients", "stiffness", "damping"}, the declared
    model and its linearisation y'' + damping y' + stiffness y = feedback_sign (b1 y(t - tau)
    + b2 y'(t - tau)) at y = 0, whose quasi-polynomial and curves the chart is of (alpha is
    then the damping).
"""


_HOPF_EPILOG = """\
JSON schema (--json): {"tau", "alpha", "lam", "beta", "feedback_sign", "b1_range", "b2_range",
  "points": [{"b1", "b2", "omega", "l1", "criticality", "curve", "frequency_coefficient",
              "crossing_speed", "unstable_roots", "located"}, ...]}
  one entry per sample of every Hopf curve inside the box, by curve and increasing omega;
  l1 = c of r' = mu r + c r^3 (y = r cos(omega t + phi)); criticality is "supercritical"
  (c < 0), "subcritical" (c > 0) or "degenerate" (c = 0 to rounding, or Re dmu = 0);
  frequency_coefficient = d of phi' = nu + d r^2; crossing_speed = Re dmu along the unit
  normal to the left of increasing omega; unstable_roots = [left, right], the roots with
  Re mu > 0 on each side (a 0 marks where the origin itself loses stability); located is
  true for the degenerate points found between two samples by root finding.
  With --model FILE: "lam", "alpha", "beta" give way to "model": {"name", "coefficients"} and
  "normal_form" says which equation l1 is of: "r' = mu r + c r^3" (the model's smooth cubic and
  quadratic terms, derive/declared_hopf.py) or "r' = mu r + kappa r|r|" (its non-smooth terms
  y|y|, v|v| with nonzero coefficients: l1 = kappa, the born cycle's amplitude -mu/kappa).
  With --vehicle, each point also has "frequency_hz", "l1_per_s_per_m2" (r in metres, time in
  seconds), "crossing_speed_per_s", "Kp_N_per_m", "Kd_N_s_per_m"; the object has "delay_ms" and
  "vehicle": {"b1", "b2", "Kp_N_per_m", "Kd_N_s_per_m", "tau", "delay_ms", "stable",
  "spectral_abscissa", "spectral_abscissa_per_s"}, the car's own controller, which --png marks
  (null for a car without [control]).
"""

def register(sub):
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
                                  "the equation is a quadratic and its two roots are given. With --vehicle, each "
                                  "root also as a growth rate (1/s) and a frequency (Hz) of the car.")
    add_model_options(r, ("alpha", "b1", "b2", "feedback_sign", "tau"), required=("b1", "b2", "tau"), declared=True,
                      title="model (the linearisation of Eq. (5) about y = 0; α defaults to the paper's)")
    r.add_argument("--count", type=integer, default=6,
                   help="number of roots (a complex pair is not split, so one more may be listed)")
    add_output_options(r, csv="the roots (re, im, residual; with --vehicle also growth_rate_per_s, frequency_hz)",
                       png="the roots in the complex plane",
                       json_schema='{"roots": [[re, im], ...], "residuals": [...], "stable", "spectral_abscissa"; '
                                   'with --vehicle also "growth_rates_per_s", "frequencies_hz", '
                                   '"spectral_abscissa_per_s", "delay_ms"}')
    add_limit_options(r)
    r.set_defaults(func=run_roots)

    c = ss.add_parser("chart", help="stability chart(s) in the (b1, b2) plane",
                      description="D-subdivision curves of Eqs. (10) and (12) in a (b1, b2) box for each delay, "
                                  "every region labelled with its number of roots in the right half-plane "
                                  "(argument principle, checked against the spectral roots). With --model FILE: "
                                  "the chart of the declared model's own linearisation at y = 0 (its linear terms; "
                                  "derive/dsubdivision.py).",
                      epilog=_CHART_EPILOG, formatter_class=_Formatter)
    c.add_argument("--tau", dest="taus", type=finite_float, nargs="+", default=None, metavar="T",
                   help="one or more delays (>= 0); default: the vehicle's (--vehicle), else required")
    add_model_options(c, ("alpha", "b1", "b2", "feedback_sign"), declared=True,
                      title="model (the linearisation of Eq. (5) about y = 0; α defaults to the paper's; "
                            "b1, b2 mark a point on the chart)")
    c.add_argument("--b1-range", type=finite_float, nargs=2, default=(-3.0, 2.0), metavar=("LO", "HI"),
                   help="b1 interval of the box")
    c.add_argument("--b2-range", type=finite_float, nargs=2, default=(-3.0, 2.0), metavar=("LO", "HI"),
                   help="b2 interval of the box")
    c.add_argument("--grid", type=integer, default=201, help="grid points per axis for the region labels")
    c.add_argument("--spectral-grid", type=integer, default=9,
                   help="points per axis of the sub-grid checked against the spectral roots (0: regions only)")
    add_output_options(c, csv="the boundary curves (tau, kind, piece, b1, b2, s, crossing)",
                       png="the chart(s)", json_schema="the charts (schema below)")
    add_limit_options(c)
    c.set_defaults(func=run_chart)

    h = ss.add_parser("hopf", help="criticality of the cycle born on every Hopf curve of a chart",
                      description="Along every Hopf curve of Eq. (12) in a (b1, b2) box at one delay, the cubic "
                                  "coefficient l1 = c of the amplitude equation r' = mu r + c r^3 of the cycle "
                                  "y = r cos(omega t + phi) born there (Hopf normal form of Eq. (5) without forcing, "
                                  "derive/hopf.py): c < 0 supercritical (a small stable cycle past the curve), "
                                  "c > 0 subcritical (no small cycle past it: a jump to large motion or escape), "
                                  "c = 0 degenerate (located between the samples where c changes sign). With "
                                  "--model FILE: the declared model's own normal form (derive/declared_hopf.py: "
                                  "quadratic terms through their second-order terms; non-smooth terms y|y|, v|v| "
                                  "give r' = mu r + kappa r|r| and l1 = kappa).",
                      epilog=_HOPF_EPILOG, formatter_class=_Formatter)
    add_model_options(h, ("lam", "alpha", "beta", "feedback_sign", "tau"), required=("tau",), declared=True,
                      title="model (Eq. (5) without forcing; lam, alpha, beta default to the paper's)")
    h.add_argument("--b1-range", type=finite_float, nargs=2, default=(-3.0, 2.0), metavar=("LO", "HI"),
                   help="b1 interval of the box")
    h.add_argument("--b2-range", type=finite_float, nargs=2, default=(-3.0, 2.0), metavar=("LO", "HI"),
                   help="b2 interval of the box")
    h.add_argument("--ds", type=finite_float, default=None,
                   help="frequency step along the curves (default: the chart's, min(0.002, 0.01/tau))")
    h.add_argument("--grid", type=integer, default=161,
                   help="grid points per axis of the stable region shaded in --png")
    add_output_options(h, csv="the labelled points (curve, b1, b2, omega, l1, criticality, crossing_speed, "
                              "unstable_left, unstable_right)",
                       png="the chart with the Hopf curves coloured by criticality",
                       json_schema="the labelled points (schema below)")
    add_limit_options(h)
    h.set_defaults(func=run_hopf)

    mg = ss.add_parser("margin", help="the delay margin: the delays at which y = 0 changes stability",
                       description="At fixed gains, the delays at which a pair of characteristic roots of Eq. (9) "
                                   "crosses the imaginary axis (at the frequencies where |mu^2 + alpha mu + 1| = "
                                   "|b1 + b2 mu| on mu = i omega), the stable delay windows, and the delay margin: "
                                   "the first delay at which a stable equilibrium loses stability (0 if unstable "
                                   "without delay, none if no delay destabilises it). With --vehicle, in ms.")
    add_model_options(mg, ("alpha", "b1", "b2", "feedback_sign"), required=("b1", "b2"), declared=True,
                      title="model (the linearisation of Eq. (5) about y = 0; α defaults to the paper's)")
    mg.add_argument("--tau-max", type=finite_float, default=None,
                    help="longest delay considered (model units; default: 12 crossings of every crossing frequency)")
    add_output_options(mg, csv="the crossings (tau, omega, direction; with --vehicle also delay_ms, frequency_hz)",
                       png="the rightmost root's real part against the delay, the switches marked",
                       json_schema='{"margin", "margin_ms" (--vehicle), "stable_at_zero", "unstable_at_zero", '
                                   '"windows": [[lo, hi]], "crossings": [{"tau", "omega", "direction"}], '
                                   '"tau_max", "static_root"}')
    add_limit_options(mg)
    mg.set_defaults(func=run_margin)

    cy = ss.add_parser("cycles", help="the cycles born at Hopf points (F0 = 0), continued in a gain, and their folds",
                       description="Autonomous periodic orbits of Eq. (5) with F0 = 0 (the period an unknown, "
                                   "phase y'(0) = 0), started off each Hopf point met when --vary runs over --range "
                                   "at the other gain fixed, from the normal form's amplitude sqrt(-mu/l1), and "
                                   "continued with their Floquet multipliers (the trivial one left out); folds of "
                                   "cycles are located. A supercritical point's cycles are stable and grow past the "
                                   "curve; a subcritical point's are unstable, lie on the stable side and end at a "
                                   "fold of cycles (where the rest can be lost to a finite disturbance) or grow to "
                                   "a homoclinic loop. --fold-curve N follows the fold of cycles across the chart.")
    add_model_options(cy, ("lam", "alpha", "beta", "b1", "b2", "tau", "feedback_sign"), required=("b1", "b2", "tau"),
                      title="model (F0 = 0; the gain or delay --vary names is varied over --range)")
    cy.add_argument("--vary", choices=("b1", "b2", "tau"), required=True,
                    help="the gain or the delay the cycles are continued in")
    cy.add_argument("--range", type=finite_float, nargs=2, required=True, metavar=("LO", "HI"),
                    help="its range (the Hopf points crossed in it start the branches)")
    cy.add_argument("--points", type=integer, default=40, help="points per unit of weighted arclength")
    cy.add_argument("--fold-curve", type=integer, default=0, metavar="N",
                    help="follow the fold of cycles: from N Hopf frequencies spread over the subcritical part of "
                         "the Hopf curve (in the box --range x the other gain +-1), continue in b1 to the first fold")
    add_output_options(cy, csv="every point (branch, b1, b2, tau, period, amplitude, stable, floquet_max_abs, "
                               "bifurcation)",
                       png="amplitude against the varied gain (stable solid, unstable dashed, folds marked) "
                           "beside the normal form",
                       json_schema='{"points": [{"b1", "b2", "tau", "period", "amplitude", "stable", "floquet_max_abs", '
                                   '"bifurcation", "branch"}], "hopf": [{"b1", "b2", "omega", "l1"}], "branches": '
                                   '[{"end"}], "fold_of_cycles": [{"b1", "b2", "tau", "period", "amplitude"}]}')
    add_limit_options(cy)
    cy.set_defaults(func=run_cycles)


def run_roots(args):
    from qcar.stability import rightmost_roots

    csv, png = output_paths(args)
    model = model_from_args(args)
    car = car_of(args)
    res = rightmost_roots(model, count=args.count)
    rows = [(z.real, z.imag, e) for z, e in zip(res.roots, res.residuals)]
    if car is not None:     # mu multiplies model time: Re mu x (t per s) is 1/s, Im mu the angular frequency
        rows = [row + (car.per_s(row[0]), car.hz(row[1])) for row in rows]
    if csv is not None:
        from qcar.io import write_csv

        write_csv(csv, ("re", "im", "residual") + (("growth_rate_per_s", "frequency_hz") if car else ()), rows)
    if png is not None:
        from qcar.figures import results, save_figure

        save_figure(results.roots(res, model, vehicle=car), png)
    if args.json:
        out = {"roots": [[z.real, z.imag] for z in res.roots], "residuals": res.residuals,
               "stable": bool(res.spectral_abscissa < 0), "spectral_abscissa": res.spectral_abscissa}
        if car is not None:
            out.update(growth_rates_per_s=[row[3] for row in rows], frequencies_hz=[row[4] for row in rows],
                       spectral_abscissa_per_s=car.per_s(res.spectral_abscissa), delay_ms=1000 * car.seconds(model.tau))
        print_json(out)
    else:
        if car is not None:
            say(f"roots mu in model units (per unit of t = omega T); the car's units: Re mu in 1/s, Im mu in Hz "
                f"(delay {1000 * car.seconds(model.tau):.4g} ms)")
        for row in rows:
            say(f"{row[0]:+.12f} {row[1]:+.12f}i   |p| = {row[2]:.1e}"
                + (f"   ({row[3]:+.6g} 1/s, {row[4]:.6g} Hz)" if car is not None else ""))
    return 0


def run_chart(args):
    from qcar import validation as check
    from qcar.errors import InputError
    from qcar.stability import stability_chart

    csv, png = output_paths(args)
    model = model_from_args(args)
    if args.taus is None:
        if not getattr(args, "vehicle", None):
            raise InputError("--tau must be given (or come from --vehicle)")
        from qcar.commands._common import vehicle_of

        taus = [vehicle_of(args).model().tau]
    else:
        taus = [check.nonnegative("tau", t) for t in args.taus]
    b1_range = check.interval("b1-range", *args.b1_range)
    b2_range = check.interval("b2-range", *args.b2_range)
    check.integer_at_least("grid", args.grid, 3)
    check.integer_at_least("spectral-grid", args.spectral_grid, 0)
    car = car_of(args)
    charts = []
    for t in taus:
        ch = stability_chart(model.replace(tau=t), b1_range=b1_range, b2_range=b2_range, grid=args.grid,
                             spectral_grid=args.spectral_grid)
        sc = ch.spectral_check
        ms = "" if car is None else f" (delay {1000 * car.seconds(t):.4g} ms)"
        (note if args.json else say)(f"tau = {t:g}{ms}: stable area {ch.stable_area:.4f} ± "
                                     f"{ch.stable_area_uncertainty:.4f}"
                                     f"{' (reaches the box edge)' if ch.stable_touches_box else ''}; "
                                     f"spectral check {sc['agree']}/{sc['points']} agree")
        charts.append(ch)
    if csv is not None:
        from qcar.io import write_csv

        rows = [(ch.tau, c.kind, k, b1, b2, sv, cr) for ch in charts for k, c in enumerate(ch.curves)
                for (b1, b2, sv), cr in zip(c.points, c.crossing)]
        write_csv(csv, ("tau", "kind", "piece", "b1", "b2", "s", "crossing"), rows)
    if png is not None:
        from qcar.figures import save_figure
        from qcar.figures.fig_stability import draw_charts

        mark = (model.b1, model.b2) if ("b1" in vars(args) or "b2" in vars(args) or args.vehicle) else None
        title = f"Stability chart of {model.spec.name}" if model.declared else "Stability chart of Eq. (9)"
        save_figure(draw_charts(charts, title=title, mark=mark, vehicle=car), png)
        note(f"wrote {png}")
    if args.json:
        out = [ch.to_json() for ch in charts]
        if car is not None:
            for js, ch in zip(out, charts):
                js["delay_ms"] = 1000 * car.seconds(ch.tau)
        print_json({"charts": out})
    return 0


def run_hopf(args):
    from qcar import limits
    from qcar import validation as check
    from qcar.hopf import hopf_points

    csv, png = output_paths(args)
    model = model_from_args(args)
    car = car_of(args)
    b1_range = check.interval("b1-range", *args.b1_range)
    b2_range = check.interval("b2-range", *args.b2_range)
    check.integer_at_least("grid", args.grid, 3)
    if png is not None:
        limits.grid_points(f"--grid {args.grid}", args.grid * args.grid)
    ds = None if args.ds is None else check.positive("ds", args.ds)
    res = hopf_points(model, b1_range, b2_range, ds=ds)
    for k, cv in enumerate(res.curves):
        (note if args.json else say)(_hopf_line(k, cv, car))
    if not res.curves:
        (note if args.json else say)(f"tau = {model.tau:g}: no Hopf curve in the box")
    own = _hopf_car(car, model) if car is not None else None
    if own is not None:
        (note if args.json else say)(_hopf_car_line(own))
    if csv is not None:
        from qcar.io import write_csv

        rows = [(k, b1, b2, om, c, lab, sp, lr[0], lr[1]) for k, cv in enumerate(res.curves)
                for (b1, b2, om), c, lab, sp, lr in zip(cv.points, cv.l1, cv.criticality, cv.crossing_speed,
                                                         cv.unstable_roots)]
        cols = ("curve", "b1", "b2", "omega", "l1", "criticality", "crossing_speed", "unstable_left", "unstable_right")
        if car is not None:
            rows = [row + (car.hz(row[3]), *car.controller(row[1], row[2])) for row in rows]
            cols += ("frequency_hz", "Kp_N_per_m", "Kd_N_s_per_m")
        write_csv(csv, cols, rows)
    if png is not None:
        from qcar.figures import save_figure
        from qcar.figures.fig_stability import draw_criticality
        from qcar.stability import stability_chart

        chart = stability_chart(model, b1_range=b1_range, b2_range=b2_range, grid=args.grid, spectral_grid=0)
        save_figure(draw_criticality(res, chart, vehicle=car, mark=own), png)
        note(f"wrote {png}")
    if args.json:
        out = res.to_json()
        if car is not None:
            for q in out["points"]:
                kp, kd = car.controller(q["b1"], q["b2"])
                # r' = mu r + c r^3 in model time with r in metres: x (t per s) gives 1/(s m^2)
                q.update(frequency_hz=car.hz(q["omega"]), l1_per_s_per_m2=car.per_s(q["l1"]),
                         crossing_speed_per_s=car.per_s(q["crossing_speed"]), Kp_N_per_m=kp, Kd_N_s_per_m=kd)
            out["delay_ms"] = 1000 * car.seconds(model.tau)
            out["vehicle"] = own
        print_json(out)
    return 0


def _hopf_car(car, model):
    """The car's own controller on the Hopf chart: its gains (model and N/m, N s/m), the delay, and whether the
    origin is stable there (the rightmost roots of Eq. (9) at its gains); None for a car without [control]."""
    from qcar.stability import rightmost_roots

    if not car.has_control:
        return None
    own = car.model()
    roots = rightmost_roots(model.replace(b1=own.b1, b2=own.b2))
    return {"b1": own.b1, "b2": own.b2, "Kp_N_per_m": car.Kp, "Kd_N_s_per_m": car.Kd, "tau": model.tau,
            "delay_ms": 1000 * car.seconds(model.tau), "stable": bool(roots.spectral_abscissa < 0),
            "spectral_abscissa": roots.spectral_abscissa,
            "spectral_abscissa_per_s": car.per_s(roots.spectral_abscissa)}


def _hopf_car_line(own) -> str:
    verdict = "stable" if own["stable"] else "unstable"
    return (f"the car: Kp = {own['Kp_N_per_m']:g} N/m, Kd = {own['Kd_N_s_per_m']:g} N s/m (b1 = {own['b1']:.6g}, "
            f"b2 = {own['b2']:.6g}) at delay {own['delay_ms']:.4g} ms (tau = {own['tau']:.6g}): the origin is "
            f"{verdict}, rightmost root Re mu = {own['spectral_abscissa_per_s']:+.4g} 1/s "
            f"({own['spectral_abscissa']:+.4g} in model units)")


def _hopf_line(k, cv, car=None) -> str:
    """One line per curve: its frequency range and the stretches of each criticality (with a car, in Hz too)."""
    om = cv.points[:, 2]
    parts, start = [], 0
    lab = [c for c in cv.criticality]
    for i in range(1, len(lab) + 1):
        if i == len(lab) or lab[i] != lab[start]:
            if lab[start] == "degenerate":
                hz = "" if car is None else f" ({car.hz(om[start]):.4g} Hz)"
                parts.append(f"degenerate at omega = {om[start]:.6g}{hz} (b1 = {cv.points[start, 0]:.6g}, "
                             f"b2 = {cv.points[start, 1]:.6g})")
            else:
                onset = " (bounds the stable region)" if cv.onset[start:i].any() else ""
                hz = "" if car is None else f" ({car.hz(om[start]):.4g}-{car.hz(om[i - 1]):.4g} Hz)"
                parts.append(f"{lab[start]} for omega in [{om[start]:.4g}, {om[i - 1]:.4g}]{hz}{onset}")
            start = i
    return f"Hopf curve {k}: " + "; ".join(parts)


def _margin_figure_costed(model, tau_max: float) -> None:
    """Refuse the delay margin's figure before any of its roots: over the time limit (``limits.margin_figure_minutes``),
    or reaching a delay whose roots do not converge (its longest delay, the hardest, is tried first)."""
    from qcar import limits
    from qcar.errors import InputError
    from qcar.stability import RootsNotConverged, rightmost_roots

    limits.check(f"the figure of --png (the rightmost roots at {limits.MARGIN_FIGURE_DELAYS} delays up to "
                 f"tau = {tau_max:g})", minutes=limits.margin_figure_minutes(tau_max))
    try:
        rightmost_roots(model.replace(tau=float(tau_max)), count=2)
    except RootsNotConverged as exc:
        raise InputError(f"the figure of --png reaches tau = {tau_max:g}, where the characteristic roots do not "
                         f"converge with up to {exc.nodes} Chebyshev nodes; give a shorter --tau-max "
                         "(or no --png)") from None


def run_margin(args):
    from qcar.stability import delay_margin

    csv, png = output_paths(args)
    model = model_from_args(args)
    res = delay_margin(model, tau_max=args.tau_max)
    if png is not None:
        _margin_figure_costed(model, res.tau_max)      # before the CSV is written
    out = res.to_json()
    scale = None                       # model time per second of the car
    if getattr(args, "vehicle", None) is not None:
        from qcar.commands._common import vehicle_of

        car = vehicle_of(args)
        scale = car.model_time(1.0)
        out["margin_ms"] = None if res.margin is None else 1000.0 * car.seconds(res.margin)
        for c in out["crossings"]:
            c.update(delay_ms=1000.0 * car.seconds(c["tau"]), frequency_hz=car.hz(c["omega"]))
    if csv is not None:
        from qcar.io import write_csv

        cols = ("tau", "omega", "direction") + (("delay_ms", "frequency_hz") if scale else ())
        write_csv(csv, cols, [[c[k] for k in cols] for c in out["crossings"]])
    if png is not None:
        from qcar.figures import save_figure
        from qcar.figures.results import delay_margin_figure

        save_figure(delay_margin_figure(res, model, scale), png)
    if args.json:
        print_json(out)
        return 0
    unit = (lambda t: f"{1000 * t / scale:.4g} ms") if scale else (lambda t: f"tau = {t:.6g}")
    if res.margin is None:
        say(f"stable for every delay up to {unit(res.tau_max)}: no crossing frequency destabilises it")
    elif res.margin == 0.0:
        say(f"unstable without delay ({res.unstable_at_zero} roots with Re mu > 0)")
    else:
        say(f"delay margin: {unit(res.margin)} (stable for shorter delays)")
    for lo, hi in res.windows:
        say(f"  stable for delays in [{unit(lo)}, {unit(hi)}]")
    return 0


def run_cycles(args):
    import numpy as np

    from qcar import hopf, limits
    from qcar import validation as check
    from qcar.errors import InputError
    from qcar.orbits import cycles

    csv, png = output_paths(args)
    model = model_from_args(args, F0=0.0)
    lo, hi = check.interval("--range", *args.range)
    points = check.integer_at_least("--points", args.points, 4)
    n_fold = check.integer_at_least("--fold-curve", args.fold_curve, 0)
    if n_fold > limits.MAX_CURVE_POINTS:
        raise InputError(f"--fold-curve must be at most {limits.MAX_CURVE_POINTS}, got {n_fold}")
    # each branch: up to 20 x points continuation points with Floquet multipliers of a period up to 6 x the start's
    limits.check(f"the cycles at --points {points}" + (f" and a fold curve of {n_fold} branches" if n_fold else ""),
                 minutes=(1 + n_fold) * limits.continuation_cost(points, 0, 0, 1.0))
    car = car_of(args)
    if args.vary == "tau" and lo <= 0:
        raise InputError(f"the --range of tau must lie in tau > 0, got [{lo:g}, {hi:g}]")
    starts = cycles.hopf_points_along(model, args.vary, lo, hi)
    if not starts:
        held = (f"b1, b2 = {model.b1:g}, {model.b2:g}" if args.vary == "tau" else
                f"{'b2' if args.vary == 'b1' else 'b1'} = {getattr(model, 'b2' if args.vary == 'b1' else 'b1'):g}")
        raise InputError(f"no Hopf point of Eq. (12) lies on {args.vary} in [{lo:g}, {hi:g}] at {held}: no cycle "
                         "is born there")
    pts, hopf_out, branches = [], [], []
    for k, (at, w) in enumerate(starts):
        l1 = float(hopf.cubic_coefficient(at, w)[0])
        hopf_out.append({"b1": at.b1, "b2": at.b2, "tau": at.tau, "omega": w, "l1": l1})
        try:
            st = cycles.hopf_start(at, w, args.vary, min(cycles.START_DISTANCE, 0.02 * (hi - lo)))
            br = cycles.continue_cycle(st, args.vary, lo, hi, points=points, escape=10.0)
        except (cycles.ConvergenceFailure, InputError) as exc:
            branches.append({"end": f"not started: {exc}"})
            continue
        branches.append({"end": br.end, "hopf": k})
        for p in br.points:
            m = p.orbit.model
            pts.append({"b1": m.b1, "b2": m.b2, "tau": m.tau, "period": p.period, "amplitude": p.amplitude,
                        "stable": p.stable, "floquet_max_abs": p.floquet_max_abs, "bifurcation": p.bifurcation,
                        "branch": len(branches) - 1, **_cycle_in_car_units(car, m, p)})
        branches[-1]["_branch"] = br
    folds, fold_points = [], []
    if n_fold:
        box1 = (lo, hi) if args.vary == "b1" else (model.b1 - 1.0, model.b1 + 1.0)
        box2 = (lo, hi) if args.vary == "b2" else (model.b2 - 1.0, model.b2 + 1.0)
        omegas = cycles.subcritical_frequencies(model, n_fold, box1, box2)
        fold_points = cycles.fold_of_cycles(model, omegas, b1_range=(box1[0] - 1.0, box1[1] + 1.0), points=points)
        folds = [{"b1": f.b1, "b2": f.b2, "tau": f.tau, "period": f.period, "amplitude": f.amplitude,
                  **_cycle_in_car_units(car, model.replace(b1=f.b1, b2=f.b2), f)} for f in fold_points]
    if csv is not None:
        from qcar.io import write_csv

        cols = ("branch", "b1", "b2", "tau", "period", "amplitude", "stable", "floquet_max_abs", "bifurcation")
        write_csv(csv, cols, [[q[c] for c in cols] for q in pts])
    if png is not None:
        from qcar.figures import save_figure
        from qcar.figures.fig_stability import cycles_figure

        save_figure(cycles_figure([b.get("_branch") for b in branches if b.get("_branch")], starts, args.vary,
                                  folds=fold_points, model=model), png)
    out = {"points": pts, "hopf": hopf_out, "branches": [{k: v for k, v in b.items() if k != "_branch"}
                                                          for b in branches], "fold_of_cycles": folds}
    for b, h in zip(out["branches"], hopf_out):
        note(f"Hopf point at b1 = {h['b1']:.6g}, b2 = {h['b2']:.6g}, omega = {h['omega']:.6g} "
             f"({'subcritical' if h['l1'] > 0 else 'supercritical'}, l1 = {h['l1']:.4g}): branch ended: {b['end']}")
    if args.json:
        print_json(out)
        return 0
    say(f"{'branch':>6} {args.vary:>12} {'period':>10} {'amplitude':>12} {'stable':>6} {'max|mu|':>9}  bifurcation")
    for q in pts:
        say(f"{q['branch']:6d} {q[args.vary]:12.8g} {q['period']:10.6g} {q['amplitude']:12.6g} "
            f"{'yes' if q['stable'] else 'no':>6} {q['floquet_max_abs']:9.5g}  {q['bifurcation'] or ''}")
    for f in folds:
        say(f"fold of cycles at b1 = {f['b1']:.8g}, b2 = {f['b2']:.8g} (period {f['period']:.5g}, amplitude "
            f"{f['amplitude']:.5g})")
    return 0


def _cycle_in_car_units(car, model, p) -> dict:
    """A cycle (or a fold of cycles) in the car's units: its controller's gains (N/m, N s/m), its period (s) and
    frequency (Hz), its amplitude (mm); empty without --vehicle."""
    if car is None:
        return {}
    kp, kd = car.controller(model.b1, model.b2)
    return {"Kp_N_per_m": kp, "Kd_N_s_per_m": kd, "delay_ms": 1000.0 * car.seconds(model.tau),
            "period_s": car.seconds(p.period), "frequency_hz": car.hz(2 * math.pi / p.period),
            "amplitude_mm": car.mm(p.amplitude)}
