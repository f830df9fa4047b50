"""``qcar resonance``: frequency responses, critical force and amplitude against the delay (Section 5)."""

from __future__ import annotations

import argparse

from qcar.commands._common import (add_limit_options, add_model_options, add_output_options, car_of, finite_float,
                                   integer,
                                   model_from_args, needs_subcommand, note, output_paths, print_json, say)
from qcar.conventions import RESONANCE_TABLE
from qcar.conventions import RESONANCES as _KINDS

_FIELDS = ("lam", "alpha", "beta", "b1", "b2", "feedback_sign", "tau", "F0")
MAX_CURVE_POINTS = 1_000_000
"""Most detunings or delays one curve is evaluated at."""
_DETUNING = {name: row["detuning"] for name, row in RESONANCE_TABLE.items()}
_CUSP_KINDS = tuple(name for name, row in RESONANCE_TABLE.items() if not row["trivial_branch"])
"""The resonances with a critical force: those whose r = 0 is not a steady state."""
_COMMON = ("Parameters are the unscaled coefficients of Eq. (5) (book-keeping epsilon = 1); lam, alpha, beta "
           "default to the paper's vehicle. Branches are the exact roots of the frequency-response polynomial "
           "in r^2; a steady state is stable iff P > 0 and Q > 0 (slow-flow Jacobian).")


def _omega_option(p):
    p.add_argument("--omega-in-lambda", choices=("tied", "resonant"), default="tied",
                   help="superharmonic/subharmonic: Omega inside Lambda = F0/(2(1-Omega^2)) and the Omega "
                        "factors follows sigma ('tied') or is frozen at the exact resonance 1/3 or 3 "
                        "('resonant', first-order consistent); the primary resonance does not use it")


def _order_option(p):
    p.add_argument("--order", type=integer, choices=(1, 2), default=1,
                   help="order of the multiple-scales expansion: 1, Section 5's (every small coefficient O(epsilon)); "
                        "2, second order (the delay exact, each coefficient at its declared power of epsilon, F0 "
                        "at epsilon^0 for the hard-forced resonances; smooth terms only); --json says which, with "
                        "the ordering")


def _order_keys(args, model) -> dict:
    """``{"order", "ordering"}`` for --json: the expansion's order and each coefficient's power of epsilon."""
    from qcar.resonance2 import ordering_for

    return {"order": args.order, "ordering": ordering_for(getattr(args, "kind", "primary"), args.order, model)}


def register(sub):
    p = sub.add_parser("resonance", help="primary/superharmonic/subharmonic resonance by multiple scales (Section 5)",
                       description="Section 5 of Naik & Singru (2011): steady states of Eq. (5) near resonance "
                                   "from the re-derived multiple-scales slow flow. " + _COMMON,
                       formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    sub2 = p.add_subparsers(dest="resonance_command", metavar="WHAT")
    for kind in _KINDS:
        pk = sub2.add_parser(kind, help=f"{kind} resonance ({_DETUNING[kind]}): every branch r at each sigma",
                             description=f"Steady-state amplitudes r of the {kind} resonance ({_DETUNING[kind]}), "
                                         "one point per branch at each sigma"
                                         + (", the trivial r = 0 included" if RESONANCE_TABLE[kind]["trivial_branch"]
                                            else "")
                                         + ", each with its stability. " + _COMMON,
                             formatter_class=argparse.ArgumentDefaultsHelpFormatter)
        sg = pk.add_mutually_exclusive_group(required=True)
        sg.add_argument("--sigma", type=finite_float, nargs="+", help="detuning(s) sigma")
        sg.add_argument("--sigma-range", type=finite_float, nargs=3, metavar=("LO", "HI", "N"),
                        help="N detunings evenly spaced from LO to HI")
        add_model_options(pk, _FIELDS, required=("F0",), declared=True)
        _omega_option(pk)
        _order_option(pk)
        add_output_options(pk, csv="the points (sigma, r, stable)", png="every branch r(sigma)",
                           json_schema='{"points": [{"sigma", "r", "stable"}, ...], "order", "ordering": '
                                       '{coefficient: power of epsilon}}')
        add_limit_options(pk)
        pk.set_defaults(func=run_response, kind=kind)
    pc = sub2.add_parser("critical-force", help="critical force at which the response becomes multivalued",
                         description="The cusp of the frequency response: the smallest F0 at which three steady "
                                     "states exist at some sigma (Eqs. (25), (31)), re-derived, with the printed "
                                     "value beside it. Refused (exit 2) when the response is multivalued already "
                                     "at vanishing forcing (a_e > 0, beta > 0: e.g. the paper's alpha < 0 without "
                                     "feedback). " + _COMMON,
                         formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    pc.add_argument("kind", choices=_CUSP_KINDS, help="resonance")
    add_model_options(pc, _FIELDS[:-1], declared=True)
    _omega_option(pc)
    _order_option(pc)
    add_output_options(pc, csv="the cusp (one row)", json_schema='{"F_critical", "sigma", "r", "F_critical_printed", '
                                                                 '"order", "ordering"}')
    pc.set_defaults(func=run_critical)
    ps = sub2.add_parser("sweep", help="amplitude against the delay tau at fixed sigma (Fig. 15)",
                         description="Every steady state r at a fixed detuning for delays tau in "
                                     "[--tau-min, --tau-max] (--tau-count points). " + _COMMON,
                         formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    ps.add_argument("kind", choices=_KINDS, help="resonance")
    ps.add_argument("--sigma", type=finite_float, required=True, help="detuning sigma")
    ps.add_argument("--tau-min", type=finite_float, default=0.0, help="smallest delay (>= 0)")
    ps.add_argument("--tau-max", type=finite_float, required=True, help="largest delay")
    ps.add_argument("--tau-count", type=integer, default=101, help="number of delays (>= 2)")
    add_model_options(ps, ("lam", "alpha", "beta", "b1", "b2", "feedback_sign", "F0"), required=("F0",), declared=True)
    _omega_option(ps)
    _order_option(ps)
    add_output_options(ps, csv="the rows (tau, r, stable)", png="every branch r(tau)",
                       json_schema='{"rows": [{"tau", "r", "stable"}, ...], "order", "ordering"}')
    add_limit_options(ps)
    ps.set_defaults(func=run_sweep)
    p.set_defaults(func=needs_subcommand, _parser=p)


def sigmas(args):
    """The detunings of ``--sigma`` or ``--sigma-range LO HI N``."""
    import numpy as np

    from qcar import validation as check
    from qcar.errors import InputError

    if args.sigma is not None:
        return args.sigma
    lo, hi, n = args.sigma_range
    n = check.integer_at_least("--sigma-range N", n, 2)
    if n > MAX_CURVE_POINTS:
        raise InputError(f"--sigma-range N must be at most {MAX_CURVE_POINTS:,}, got {n:,}")
    lo, hi = check.interval("--sigma-range", lo, hi)
    return np.linspace(lo, hi, n)


def run_response(args):
    from qcar.resonance import frequency_response

    csv, png = output_paths(args)
    model = model_from_args(args)
    keys = _order_keys(args, model)
    fr = frequency_response(args.kind, sigmas(args), model, omega=args.omega_in_lambda, order=args.order)
    pts = fr.points()
    if args.order == 2:
        note("second-order multiple scales (ordering: " + ", ".join(f"{k} eps^{v}" for k, v in keys["ordering"].items())
             + ")")
    if not model.declared and pts and args.order == 1:        # first order: say so where the scaled coefficients are not small
        from qcar.studies.vehicle import SMALL, first_order_validity, resonance_coefficients

        valid = first_order_validity(resonance_coefficients(model, max(q["r"] for q in pts), model.F0))
        if not valid["valid"]:
            name, value = valid["largest_coefficient"]
            note(f"warning: first-order multiple scales is outside its range here (scaled coefficient {name} = "
                 f"{value:.3g} > {SMALL:g}); take these amplitudes as indicative only")
    cols = ("sigma", "r", "stable")
    car = car_of(args)
    if car is not None:                 # the car's units beside the model's: Hz, mm, the road amplitude F0/Ω²
        from qcar.resonance import forcing_frequency

        for q in pts:
            om = float(forcing_frequency(args.kind, q["sigma"]))
            q.update(frequency_hz=car.hz(om), amplitude_mm=car.mm(q["r"]),
                     road_amplitude_mm=car.mm(car.road_amplitude(model.F0, om)))
        cols += ("frequency_hz", "amplitude_mm", "road_amplitude_mm")
    if csv is not None:
        from qcar.io import write_csv

        write_csv(csv, cols, [{c: q[c] for c in cols} for q in pts])
    if png is not None:
        from qcar.figures import results, save_figure

        save_figure(results.frequency_response(fr, model), png)
    if args.json:
        print_json({"points": pts, **keys})
    elif car is not None:
        say("model units: sigma, r (m); the car's units: the forcing frequency (Hz), r (mm), the road amplitude "
            "A = F0/Omega^2 it stands for (mm)")
        say(f"{'sigma':>14} {'f (Hz)':>10} {'r':>24} {'r (mm)':>12} {'road A (mm)':>12} stable")
        for q in pts:
            say(f"{q['sigma']:14.8g} {q['frequency_hz']:10.5g} {q['r']:24.17g} {q['amplitude_mm']:12.6g} "
                f"{q['road_amplitude_mm']:12.6g} {'yes' if q['stable'] else 'no'}")
    else:
        say(f"{'sigma':>14} {'r':>24} stable")
        for q in pts:
            say(f"{q['sigma']:14.8g} {q['r']:24.17g} {'yes' if q['stable'] else 'no'}")
    return 0


def run_critical(args):
    from qcar.resonance import critical_force, printed_critical_force

    csv, _ = output_paths(args)
    par = model_from_args(args)
    keys = _order_keys(args, par)
    cf = critical_force(args.kind, par, omega=args.omega_in_lambda, order=args.order)
    out = {"F_critical": cf.F_critical, "sigma": cf.sigma, "r": cf.r}
    if not par.declared:                 # the printed Eqs. (25), (31) are the paper's model's
        out["F_critical_printed"] = printed_critical_force(args.kind, par, omega=args.omega_in_lambda)
    car = car_of(args)
    if car is not None:                  # the cusp as a road amplitude at its frequency, in the car's units
        from qcar.resonance import forcing_frequency

        om = float(forcing_frequency(args.kind, cf.sigma))
        out.update(frequency_hz=car.hz(om), amplitude_mm=car.mm(cf.r),
                   F_critical_road_amplitude_mm=car.mm(car.road_amplitude(cf.F_critical, om)))
    if csv is not None:
        from qcar.io import write_csv

        write_csv(csv, tuple(out), [out])
    if args.json:
        print_json({**out, **keys})
    else:
        say(f"F_critical         = {out['F_critical']:.17g}   (cusp at sigma = {cf.sigma:.10g}, r = {cf.r:.10g})")
        if "F_critical_printed" in out:
            say(f"F_critical_printed = {out['F_critical_printed']:.17g}   (as printed, Eq. (25)/(31))")
    return 0


def run_sweep(args):
    import numpy as np

    from qcar import validation as check
    from qcar.errors import InputError
    from qcar.resonance import amplitude_vs_tau

    csv, png = output_paths(args)
    n = check.integer_at_least("--tau-count", args.tau_count, 2)
    if n > MAX_CURVE_POINTS:
        raise InputError(f"--tau-count must be at most {MAX_CURVE_POINTS:,}, got {n:,}")
    lo, hi = check.interval("tau", args.tau_min, args.tau_max)
    if lo < 0:
        raise InputError(f"tau must be >= 0, got {lo:g}")
    taus = np.linspace(lo, hi, n)
    model = model_from_args(args)
    keys = _order_keys(args, model)
    note(f"{args.kind}: {n} delays in [{lo:g}, {hi:g}] at sigma = {args.sigma:g} (order {args.order})")
    tr = amplitude_vs_tau(args.kind, args.sigma, taus, model, omega=args.omega_in_lambda, order=args.order)
    rows = tr.rows()
    cols = ("tau", "r", "stable")
    car = car_of(args)
    if car is not None:                 # the car's units beside the model's: the delay in ms, r in mm
        for q in rows:
            q.update(delay_ms=1000.0 * car.seconds(q["tau"]), amplitude_mm=car.mm(q["r"]))
        cols += ("delay_ms", "amplitude_mm")
    if csv is not None:
        from qcar.io import write_csv

        write_csv(csv, cols, [{c: q[c] for c in cols} for q in rows])
    if png is not None:
        from qcar.figures import results, save_figure

        save_figure(results.tau_response(tr, model), png)
    if args.json:
        print_json({"rows": rows, **keys})
    elif car is not None:
        say("model units: tau, r (m); the car's units: the controller's delay (ms), r (mm)")
        say(f"{'tau':>12} {'delay (ms)':>11} {'r':>24} {'r (mm)':>12} stable")
        for q in rows:
            say(f"{q['tau']:12.6g} {q['delay_ms']:11.5g} {q['r']:24.17g} {q['amplitude_mm']:12.6g} "
                f"{'yes' if q['stable'] else 'no'}")
    else:
        say(f"{'tau':>12} {'r':>24} stable")
        for q in rows:
            say(f"{q['tau']:12.6g} {q['r']:24.17g} {'yes' if q['stable'] else 'no'}")
    return 0
