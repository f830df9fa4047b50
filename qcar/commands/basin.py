"""``qcar basin``: the safe basin of Eq. (5) on a grid and its fractal measures (Figs. 7-12)."""

import argparse

from qcar import conventions
from qcar.commands._common import (add_limit_options, add_model_options, finite_float, integer, model_from_args,
                                   print_json, say, vehicle_of)


def register(sub):
    p = sub.add_parser("basin", help="safe basin of attraction on a grid and its fractal dimensions",
                       description="Integrate Eq. (5) from every point of an N x N grid of initial states "
                                   "(constant history) for P forcing periods; a point is unsafe once |y1| "
                                   "exceeds the escape radius. Prints the safe fraction, the box-counting "
                                   "dimensions of the safe set and of its boundary, and the uncertainty "
                                   "exponent, each with fit range and 95% confidence interval, and the basin "
                                   "entropy S_b, S_bb (Daza et al. 2016) with its resolution dependence.")
    add_model_options(p, declared=True)
    p.add_argument("--grid", type=integer, default=conventions.DEFAULT_BASIN_GRID, help="N points per axis (>= 8)")
    p.add_argument("--window", type=finite_float, nargs=4, default=None,
                   metavar=("Y1MIN", "Y1MAX", "Y2MIN", "Y2MAX"),
                   help="rectangle of initial states, model units (default "
                        f"{list(conventions.DEFAULT_WINDOW)}; with --vehicle, the report's: ±the escape radius)")
    p.add_argument("--periods", type=finite_float, default=conventions.DEFAULT_PERIODS,
                   help="run length in forcing periods 2 pi/Omega (> 0)")
    p.add_argument("--escape", type=finite_float, default=None,
                   help=f"escape radius on |y1| (default {conventions.ESCAPE_FACTOR:g} x sqrt(-1/lam), "
                        "needed for lam >= 0, which has no saddles; with --vehicle, the report's: [limits] travel, "
                        "else the rule qcar report states)")
    p.add_argument("--step", type=finite_float, default=None,
                   help=f"largest RK4 step of every cell, or with --refine of the coarse pass (default "
                        f"{conventions.BASIN_COARSE_STEP:g} refined, {conventions.BASIN_FINE_STEP:g} with "
                        "--no-refine); the step used divides tau")
    p.add_argument("--refine", action=argparse.BooleanOptionalAction, default=None,
                   help="integrate every cell at the coarse step, then the cells whose fate is in doubt (a "
                        "4-neighbour's differs, or the escape came late) again at finer steps, growing the set "
                        "while fates change (default: refine unless --step is given)")
    p.add_argument("--fine-step", type=finite_float, default=None,
                   help=f"finest RK4 step of the refinement (default {conventions.BASIN_FINE_STEP:g}); the levels "
                        "above it are 4, 16, ... times larger, and the descent stops once the fates stop changing")
    p.add_argument("--settle", action=argparse.BooleanOptionalAction, default=True,
                   help="stop a cell once its state at successive forcing periods has stopped changing (settled "
                        f"on a period-1 orbit, to {conventions.BASIN_SETTLE_TOL:g}: safe); --no-settle runs every "
                        "safe cell to the end (the same fates on the paper's panels, slower on smooth basins)")
    p.add_argument("--history", choices=conventions.HISTORIES, default="initial",
                   help="state for t < 0: the initial state held (initial) or the car at rest (rest)")
    p.add_argument("--png", default=None, metavar="FILE", help="draw the basin to FILE")
    p.add_argument("--npy", default=None, metavar="FILE", help="save the boolean array safe[i, j] to FILE")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    add_limit_options(p)
    p.set_defaults(func=run, _outputs=("png", "npy"))


def run(args):
    from qcar import basins
    from qcar.io import save_npy, writable_file
    from qcar.figures import save_figure

    model = model_from_args(args)
    png = writable_file(args.png, "--png") if args.png else None
    npy = writable_file(args.npy, "--npy") if args.npy else None
    window, escape, rule = _window_and_escape(args, model)
    res = basins.safe_basin(model, grid=args.grid, window=window, periods=args.periods,
                            escape=escape, progress=True, step=args.step, history=args.history,
                            refine=args.refine, fine_step=args.fine_step, settle=args.settle)
    meas = basins.basin_measures(res.safe, res.window)
    out = basins.summary(meas)
    # the entropy of the safe/escaped basin: two outcomes, so S_bb <= log 2 and its log 2 test cannot fire;
    # its boxes fit twice a side into every grid --grid allows (>= 8), so a small grid has smaller boxes
    out["basin_entropy"] = basins.entropy_summary(res.safe, box_pixels=min(basins.ENTROPY_BOX, res.grid // 2),
                                                  window=res.window)
    out.update(grid=res.grid, window=list(res.window), periods=res.periods, escape=res.escape, step=res.step,
               history=res.history, feedback_sign=model.feedback_sign, seconds=res.seconds,
               refined=res.refined is not None, coarse_step=res.coarse_step, settle=args.settle,
               refined_cells=None if res.refined is None else int(res.refined.sum()), escape_rule=rule)
    if args.vehicle is not None:
        out.update(_car_units(vehicle_of(args), res.window, res.escape))
    if npy is not None:
        save_npy(npy, res.safe)
    if png is not None:
        from qcar.figures.fig_basins import draw_basin

        save_figure(draw_basin(res, meas, title=f"safe basin, b1 = {model.b1:g}, b2 = {model.b2:g}, "
                                                f"τ = {model.tau:g}, F0 = {model.F0:g}"), png)
    if args.json:
        print_json(out)
    else:
        say(text(out))
        say(window_text(out))
    return 0


def _window_and_escape(args, model):
    """(window, escape radius or None for the solver's default, the rule that set the radius).

    With ``--vehicle`` the window and escape radius the options leave open are the report's
    (``qcar.studies.vehicle.basin_window``: the travel of ``[limits] travel``, else its stated rule), so that
    ``qcar basin --vehicle`` and ``qcar report`` judge the same car by the same travel.
    """
    window = tuple(args.window) if args.window is not None else None
    escape = args.escape
    rule = "given by --escape" if escape is not None else ""
    if args.vehicle is not None and (window is None or escape is None):
        from qcar.studies.vehicle import basin_window

        car_window, radius, car_rule = basin_window(vehicle_of(args), model)
        if escape is None:
            escape, rule = radius, car_rule
        if window is None:
            window = car_window
    if window is None:
        window = tuple(conventions.DEFAULT_WINDOW)
    if not rule:
        rule = f"{conventions.ESCAPE_FACTOR:g} × the saddle distance √(−1/λ)"
    return window, escape, rule


def _car_units(v, window, escape) -> dict:
    """The window (mm, mm/s) and escape radius (mm) in the car's units: y is in metres, t = ω T."""
    y1, y2 = [1000 * w for w in window[:2]], [1000 * v.omega * w for w in window[2:]]
    return {"window_y1_mm": y1, "window_y2_mm_per_s": y2, "escape_mm": 1000 * escape}


def window_text(out) -> str:
    """Which window and escape radius the basin used, in model units (and the car's, with --vehicle)."""
    w = out["window"]
    lines = [f"{'window':<20} y1 in [{w[0]:g}, {w[1]:g}] m, y2 in [{w[2]:g}, {w[3]:g}] m per unit of model time "
             "(model units)"]
    if "window_y1_mm" in out:
        a, b = out["window_y1_mm"]
        c, d = out["window_y2_mm_per_s"]
        lines.append(f"{'':<20} y in [{a:.4g}, {b:.4g}] mm, y' in [{c:.4g}, {d:.4g}] mm/s (the car's units)")
    mm = f" ({out['escape_mm']:.4g} mm)" if "escape_mm" in out else ""
    lines.append(f"{'escape':<20} |y1| > {out['escape']:g} m{mm}: {out['escape_rule']}")
    return "\n".join(lines)


def text(out):
    """The measures of ``qcar.basins.summary`` as aligned lines."""
    lines = [f"safe fraction        {out['safe_fraction']:.4f}"]
    for key, label in (("dimension_safe_set", "dim (safe set)"), ("dimension_boundary", "dim (boundary)"),
                       ("uncertainty_exponent", "uncertainty exp.")):
        m = out[key]
        fr = m["fit_range"]["pixels"] if m["fit_range"] else [float("nan")] * 2
        lines.append(f"{label:<20} {m['value']:.4f}  95% CI [{m['ci'][0]:.4f}, {m['ci'][1]:.4f}]"
                     f"  fit {fr[0]:g}-{fr[1]:g} px")
    ue = out["uncertainty_exponent"]
    lines.append(f"{'2 - alpha':<20} {ue['dimension']:.4f}")
    if out.get("refined"):
        lines.append(f"{'steps':<20} {out['coarse_step']:.3g} everywhere, {out['step']:.3g} on the "
                     f"{out['refined_cells']} cells in doubt")
    be = out.get("basin_entropy")
    if be:
        lines.append(f"{'basin entropy':<20} S_b {be['S_b']:.4f}, S_bb {be['S_bb']:.4f} in {be['box_pixels']} px "
                     f"boxes ({be['outcomes']} outcomes); S_b ~ eps^{be['resolution']['exponent']:.3f}")
    return "\n".join(lines)
