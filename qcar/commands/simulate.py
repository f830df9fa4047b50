"""``qcar simulate``: one trajectory of Eq. (5) by qcar.dde (RK4, exact constant delay)."""

from qcar.commands._common import (add_limit_options, add_model_options, add_output_options, car_of, end_time,
                                   finite_float, model_from_args, output_paths, print_json, say)
from qcar.conventions import DEFAULT_STEP

MAX_ROWS = 2_000_000
"""Most samples ``--csv``/``--png`` write (one per step)."""


def register(sub):
    p = sub.add_parser("simulate", help="integrate Eq. (5) from one initial state",
                       description="Integrate Eq. (5), y'' + y + lam y^3 + alpha y' + beta y'^3 = "
                                   "U + F0 sin(Omega t), U = sign (b1 y(t-tau) + b2 y'(t-tau)), with constant "
                                   "history equal to the initial state, by fixed-step RK4 with the delay on "
                                   "the grid (qcar.dde). Prints the state at --t-end. With --model FILE, your own model "
                                   "(its terms instead of lam y^3 + alpha y' + beta y'^3). With --vehicle, also in the "
                                   "car's units (s, mm, mm/s).")
    p.add_argument("--y1", type=finite_float, required=True, help="initial displacement y1(0)")
    p.add_argument("--y2", type=finite_float, required=True, help="initial velocity y2(0)")
    p.add_argument("--t-end", type=finite_float, default=None, help="final time (> 0, model units t = omega T)")
    p.add_argument("--t-end-s", type=finite_float, default=None, metavar="SECONDS",
                   help="final time in seconds of the car's time (with --vehicle; instead of --t-end)")
    add_model_options(p, declared=True)
    p.add_argument("--step", type=finite_float, default=None,
                   help=f"largest RK4 step (default {DEFAULT_STEP:g}; the step used divides tau)")
    p.add_argument("--escape", type=finite_float, default=None,
                   help="stop when |y1| exceeds this radius (default: only a non-finite state stops)")
    add_output_options(p, csv="the trajectory t,y1,y2 (every step)", png="the time series and the phase plane",
                       json_schema='{"t", "y1", "y2", "escaped", "escape_time", "step"; with --vehicle also "time_s", '
                                   '"y_mm", "y_dot_mm_per_s", "escape_time_s", "step_s"}')
    add_limit_options(p)
    p.set_defaults(func=run)


def run(args):
    import numpy as np

    from qcar import dde
    from qcar.errors import InputError
    from qcar.io import write_csv

    params = model_from_args(args)
    car = car_of(args)
    csv, png = output_paths(args)
    end_time(args, car)
    times = None
    if csv is not None or png is not None:
        h, _ = dde.grid_step(params.tau, args.step)
        rows = args.t_end / h
        if not rows <= MAX_ROWS:
            raise InputError(f"--csv/--png would hold {rows:.3g} samples (one per step), more than {MAX_ROWS:,}; "
                             "use a larger --step or a shorter --t-end")
        times = np.append(np.arange(0.0, args.t_end, h), args.t_end)
    sol = dde.solve(params, args.y1, args.y2, args.t_end, step=args.step, escape_radius=args.escape,
                    sample_times=times)
    out = {"t": sol.t, "y1": float(sol.y1[0]), "y2": float(sol.y2[0]), "escaped": bool(sol.escaped[0]),
           "escape_time": float(sol.escape_time[0]), "step": sol.step}
    if car is not None:
        out.update(time_s=car.seconds(out["t"]), y_mm=car.mm(out["y1"]), y_dot_mm_per_s=car.mm_per_s(out["y2"]),
                   escape_time_s=car.seconds(out["escape_time"]), step_s=car.seconds(out["step"]))
    if times is not None:
        rows = np.column_stack([times, sol.samples[:, 0, 0], sol.samples[:, 0, 1]])
        rows = rows[np.isfinite(rows[:, 1])]
        if csv is not None:
            cols = ("t", "y1", "y2")
            if car is not None:          # the car's units beside the model's, each column naming its unit
                rows = np.column_stack([rows, car.seconds(rows[:, 0]), car.mm(rows[:, 1]), car.mm_per_s(rows[:, 2])])
                cols += ("time_s", "y_mm", "y_dot_mm_per_s")
            write_csv(csv, cols, rows.tolist())
        if png is not None:
            from qcar.figures import results, save_figure

            esc = out["escape_time"] if out["escaped"] else None
            save_figure(results.trajectory(rows[:, 0], rows[:, 1], rows[:, 2], params, esc, vehicle=car), png)
    if args.json:
        print_json(out)
    else:
        say(f"t = {out['t']:g}: y1 = {out['y1']:.12g}, y2 = {out['y2']:.12g}"
            + (f" (escaped at t = {out['escape_time']:g})" if out["escaped"] else "")
            + (" (model units)" if car is not None else ""))
        if car is not None:
            say(f"T = {out['time_s']:.6g} s: y = {out['y_mm']:.8g} mm, y' = {out['y_dot_mm_per_s']:.8g} mm/s"
                + (f" (escaped at T = {out['escape_time_s']:.6g} s)" if out["escaped"] else "")
                + " (the car's units)")
    return 0
