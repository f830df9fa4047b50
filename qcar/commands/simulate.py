"""``qcar simulate``: one trajectory of Eq. (5) by qcar.dde (RK4, exact constant delay)."""

import numpy as np

from qcar.commands._common import add_model_options, finite_float, info, model_from_args, print_json
from qcar.io import write_text, writable_file


def register(sub):
    p = sub.add_parser("simulate", help="integrate Eq. (5) from one initial state",
                       description="Integrate Eq. (5), y'' + y + lam y^3 + alpha y' + beta y'^3 = "
                                   "U + F0 sin(Omega t), U = sign (b1 y(t-tau) + b2 y'(t-tau)), with constant "
                                   "history equal to the initial state, by fixed-step RK4 with the delay on "
                                   "the grid (qcar.dde). Prints the state at --t-end.")
    p.add_argument("--y1", type=finite_float, required=True, help="initial displacement y1(0)")
    p.add_argument("--y2", type=finite_float, required=True, help="initial velocity y2(0)")
    p.add_argument("--t-end", type=finite_float, required=True, help="final time (> 0)")
    add_model_options(p)
    p.add_argument("--step", type=finite_float, default=None,
                   help="largest RK4 step (default qcar.dde.DEFAULT_STEP = 0.01; the step used divides tau)")
    p.add_argument("--escape", type=finite_float, default=None,
                   help="stop when |y1| exceeds this radius (default: only a non-finite state stops)")
    p.add_argument("--csv", default=None, metavar="FILE",
                   help="write the trajectory t,y1,y2 (every step) to FILE")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.set_defaults(func=run)


def run(args):
    from qcar import dde

    params = model_from_args(args)
    csv = writable_file(args.csv, "--csv") if args.csv else None
    if not args.t_end > 0:
        raise ValueError(f"--t-end must be > 0, got {args.t_end:g}")
    times = None
    if csv is not None:
        h, _ = dde.grid_step(params.tau, args.step)
        times = np.arange(0.0, args.t_end, h)
        if times.size > 2_000_000:
            raise ValueError(f"--csv would hold {times.size} rows; use a larger --step or a shorter --t-end")
        times = np.append(times, args.t_end)
    sol = dde.solve(params, args.y1, args.y2, args.t_end, step=args.step, escape_radius=args.escape,
                    sample_times=times)
    out = {"t": sol.t, "y1": float(sol.y1[0]), "y2": float(sol.y2[0]), "escaped": bool(sol.escaped[0]),
           "escape_time": float(sol.escape_time[0]), "step": sol.step}
    if csv is not None:
        rows = np.column_stack([times, sol.samples[:, 0, 0], sol.samples[:, 0, 1]])
        rows = rows[np.isfinite(rows[:, 1])]
        lines = ["t,y1,y2"] + [f"{a:.10g},{b:.17g},{c:.17g}" for a, b, c in rows]
        write_text(csv, "\n".join(lines) + "\n")
    if args.json:
        print_json(out)
    else:
        info(f"t = {out['t']:g}: y1 = {out['y1']:.12g}, y2 = {out['y2']:.12g}"
             + (f" (escaped at t = {out['escape_time']:g})" if out["escaped"] else ""))
    return 0
