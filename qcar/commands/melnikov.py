"""``qcar melnikov``: the Melnikov integrals and the chaos threshold of Section 4 (Eqs. (13)-(14))."""

from __future__ import annotations

from qcar.commands._common import add_model_options, finite_float, info, needs_subcommand, print_json


def register(sub):
    p = sub.add_parser("melnikov", help="Melnikov integrals D1, D2 and the critical forcing F0c (Section 4)",
                       description="Section 4 of Naik & Singru (2011): the Melnikov integrals D1(tau), D2(tau) "
                                   "of Eq. (13) and the forcing F0c above which horseshoe chaos is possible, "
                                   "re-derived and as printed in Eq. (14).")
    sub2 = p.add_subparsers(dest="melnikov_command", metavar="WHAT")
    pi = sub2.add_parser("integrals", help="D1(tau), D2(tau) to double precision",
                         description="D1 = int sech^2(t/sqrt2) tanh((t-tau)/sqrt2) dt, "
                                     "D2 = int sech^2(t/sqrt2) sech^2((t-tau)/sqrt2) dt (Table 1).")
    pi.add_argument("--tau", type=finite_float, nargs="+", required=True, help="delay(s) tau >= 0")
    pi.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    pi.set_defaults(func=run_integrals)
    pt = sub2.add_parser("threshold", help="critical forcing F0c, re-derived and from the printed Eq. (14)",
                         description="F0c (the F0 of Eq. (5)) above which the Melnikov function has simple "
                                     "zeros; F0c_printed is the boundary of Eq. (14) as printed, |alpha f|.")
    add_model_options(pt, gains=True, forcing=False, delay=True)
    pt.add_argument("--omega", type=finite_float, default=0.8, help="forcing frequency Omega (> 0)")
    pt.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    pt.set_defaults(func=run_threshold)
    p.set_defaults(func=needs_subcommand, _parser=p)


def run_integrals(args):
    from qcar.melnikov import melnikov_integrals

    d1, d2 = melnikov_integrals(args.tau)
    import numpy as np

    rows = [{"tau": float(t), "D1": float(a), "D2": float(b)}
            for t, a, b in zip(args.tau, np.atleast_1d(d1), np.atleast_1d(d2))]
    if args.json:
        print_json({"rows": rows})
    else:
        info(f"{'tau':>10} {'D1':>24} {'D2':>24}")
        for r in rows:
            info(f"{r['tau']:10.6g} {r['D1']:24.17g} {r['D2']:24.17g}")
    return 0


def run_threshold(args):
    from qcar.melnikov import critical_forcing, critical_forcing_printed

    kw = dict(lam=args.lam, alpha=args.alpha, beta=args.beta, feedback_sign=args.feedback_sign)
    out = {
        "tau": args.tau, "b1": args.b1, "b2": args.b2, "Omega": args.omega, "lam": args.lam,
        "alpha": args.alpha, "beta": args.beta, "feedback_sign": args.feedback_sign,
        "F0c": critical_forcing(args.tau, args.b1, args.b2, args.omega, **kw),
        "F0c_printed": critical_forcing_printed(args.tau, args.b1, args.b2, args.omega, **kw),
    }
    if args.json:
        print_json(out)
    else:
        info(f"F0c         = {out['F0c']:.17g}   (re-derived Melnikov threshold, F0 of Eq. (5))")
        info(f"F0c_printed = {out['F0c_printed']:.17g}   (boundary of Eq. (14) as printed)")
    return 0
