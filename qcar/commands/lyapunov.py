"""``qcar lyapunov``: the largest Lyapunov exponent of one trajectory of Eq. (5), or of a declared model
(``--model FILE``), by qcar.lyapunov."""

from qcar.commands._common import (add_limit_options, add_model_options, add_output_options, car_of, end_time,
                                   finite_float, integer, model_from_args, print_json, say)
from qcar.conventions import DEFAULT_STEP, ESCAPE_FACTOR

# qcar.lyapunov's defaults, written here because importing it (numba) to build the parser is what
# `qcar --help` must not do; tests/qcar/test_lyapunov.py checks that they agree
DEFAULT_BLOCKS = 10
DEFAULT_RENORMALIZE = 1.0


def register(sub):
    p = sub.add_parser(
        "lyapunov", help="largest Lyapunov exponent of a trajectory of Eq. (5)",
        description="Integrate Eq. (5) from (y1, y2) (constant history) together with its tangent equation, "
                    "whose delayed terms are exact on the integrator's grid, renormalising the tangent segment "
                    "on [t - tau, t] (Benettin); the exponent is the growth rate of its norm after the transient, "
                    "with a 95% interval from the spread of the block means. A stable equilibrium gives the "
                    "real part of its rightmost characteristic root, a stable periodic orbit log|mu|/T of its "
                    "leading Floquet multiplier, a chaotic motion a positive value. With --model FILE, your own "
                    "model (its terms, their Jacobian derived from the declaration). With --vehicle, the exponent "
                    "also in 1/s of the car's time.")
    p.add_argument("--y1", type=finite_float, required=True, help="initial displacement y1(0)")
    p.add_argument("--y2", type=finite_float, required=True, help="initial velocity y2(0)")
    p.add_argument("--t-end", type=finite_float, default=None, help="run length (> 0, model units t = omega T)")
    p.add_argument("--t-end-s", type=finite_float, default=None, metavar="SECONDS",
                   help="run length in seconds of the car's time (with --vehicle; instead of --t-end)")
    add_model_options(p, declared=True)
    g = p.add_argument_group("method")
    g.add_argument("--transient", type=finite_float, default=None,
                   help="time discarded before the exponent is measured (default: t-end/5)")
    g.add_argument("--blocks", type=integer, default=DEFAULT_BLOCKS,
                   help="blocks of the measured interval whose exponents give the confidence interval (>= 2)")
    g.add_argument("--renormalize", type=finite_float, default=DEFAULT_RENORMALIZE,
                   help="time between renormalisations of the tangent (exact powers of two: the exponent does "
                        "not depend on it)")
    g.add_argument("--step", type=finite_float, default=None,
                   help=f"largest RK4 step (default {DEFAULT_STEP:g}; the step used divides tau)")
    g.add_argument("--escape", type=finite_float, default=None,
                   help=f"escape radius on |y1| (default {ESCAPE_FACTOR:g} x sqrt(-1/lam) for lam < 0, none for "
                        "lam >= 0 and for a --model; a non-finite state always escapes); an escaped trajectory has no "
                        "exponent")
    add_output_options(p, json_schema='{"lyapunov_max", "ci": [lo, hi], "escaped", "escape_time", '
                                      '"block_exponents", "transient", "t_end", "step", "renormalize", "y1", "y2"; '
                                      'with --vehicle also '
                                      '"exponent_per_s", "ci_per_s", "block_exponents_per_s", "transient_s", '
                                      '"time_s", "escape_time_s"}')
    add_limit_options(p)
    p.set_defaults(func=run)


def run(args):
    from qcar.lyapunov import largest_lyapunov

    model = model_from_args(args)
    car = car_of(args)
    end_time(args, car)
    res = largest_lyapunov(model, args.y1, args.y2, args.t_end, transient=args.transient, blocks=args.blocks,
                           renormalize=args.renormalize, step=args.step, escape_radius=args.escape, progress=True)
    out = {"lyapunov_max": float(res.exponent[0]), "ci": [float(v) for v in res.ci[0]],
           "escaped": bool(res.escaped[0]), "escape_time": float(res.escape_time[0]),
           "block_exponents": [float(v) for v in res.block_exponents[0]], "transient": res.transient,
           "t_end": res.t_end, "step": res.step, "renormalize": res.renormalize,
           "y1": float(res.y1[0]), "y2": float(res.y2[0])}
    if car is not None:           # an exponent is a rate per unit of model time: x (t per second) gives 1/s
        out.update(exponent_per_s=car.per_s(out["lyapunov_max"]), ci_per_s=[car.per_s(v) for v in out["ci"]],
                   block_exponents_per_s=[car.per_s(v) for v in out["block_exponents"]],
                   transient_s=car.seconds(out["transient"]), time_s=car.seconds(out["t_end"]),
                   escape_time_s=car.seconds(out["escape_time"]))
    if args.json:
        print_json(out)
    elif out["escaped"]:
        say(f"escaped at t = {out['escape_time']:g}"
            + (f" (T = {out['escape_time_s']:.4g} s)" if car is not None else "")
            + " (|y1| beyond the escape radius): no exponent")
    else:
        unit = " per unit of model time t = omega T (model units)" if car is not None else ""
        say(f"largest Lyapunov exponent {out['lyapunov_max']:.6g}, 95% CI [{out['ci'][0]:.6g}, {out['ci'][1]:.6g}] "
            f"over t in [{out['transient']:g}, {out['t_end']:g}]{unit}")
        if car is not None:
            lo, hi = out["ci_per_s"]
            say(f"largest Lyapunov exponent {out['exponent_per_s']:.6g} 1/s, 95% CI [{lo:.6g}, {hi:.6g}] 1/s over "
                f"T in [{out['transient_s']:.4g}, {out['time_s']:.4g}] s (the car's units)")
    return 0
