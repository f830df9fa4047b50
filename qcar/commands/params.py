"""``qcar params``: the physical -> dimensionless parameter map of Eqs. (2), (4), (8)."""

from qcar.commands._common import finite_float, print_json, say
from qcar.conventions import PAPER_PHYSICAL


def register(sub):
    p = sub.add_parser("params", help="dimensionless coefficients from physical vehicle data",
                       description="Evaluate the generated map of Eqs. (2), (4), (8): omega = sqrt(k1/M), "
                                   "lam = k2/k1, alpha = C1/sqrt(k1 M), beta = (C2/M) sqrt(k1/M), "
                                   "gamma = beta/alpha, and with a road input (A, Omega0) "
                                   "Omega = Omega0/omega, F0 = A Omega^2.")
    p.add_argument("--M", type=finite_float, default=PAPER_PHYSICAL["M"], help="body mass, kg (> 0)")
    p.add_argument("--k1", type=finite_float, default=PAPER_PHYSICAL["k1"], help="stiffness, N/m (> 0)")
    p.add_argument("--k2", type=finite_float, default=PAPER_PHYSICAL["k2"], help="cubic stiffness, N/m^3")
    p.add_argument("--C1", type=finite_float, default=PAPER_PHYSICAL["C1"], help="linear damping, N s/m")
    p.add_argument("--C2", type=finite_float, default=PAPER_PHYSICAL["C2"], help="cubic damping, N s^3/m^3")
    p.add_argument("--A", type=finite_float, default=None, help="road amplitude, m (with --Omega0)")
    p.add_argument("--Omega0", type=finite_float, default=None, help="road frequency, rad/s (with --A)")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.set_defaults(func=run)


def run(args):
    from qcar.model import dimensionless

    out = dimensionless(args.M, args.k1, args.k2, args.C1, args.C2, A=args.A, Omega0=args.Omega0)
    if args.json:
        print_json(out)
    else:
        for key, val in out.items():
            say(f"{key:>6} = {val:.10g}")
    return 0
