"""``qcar figures [--only figN …] [--out DIR] [--full] [--vehicle FILE | --lam --alpha --beta]``: the paper's figures."""

import time
from pathlib import Path

from qcar.commands._common import add_limit_options, add_model_options, note, print_json, say


def register(sub):
    p = sub.add_parser("figures", help="draw the paper's figures as PNG files (for the paper's car or yours)",
                       description="Draw the paper's figures from the generated evaluators and solvers. Each figure "
                                   "keeps the gains, delays and forcings the paper states for it; --vehicle (or "
                                   "--lam, --alpha, --beta) replaces the car's coefficients, and each figure then "
                                   "says so under it.")
    p.add_argument("--only", nargs="+", metavar="NAME", default=None,
                   help="figures to draw, e.g. fig2 fig3 (default: all available)")
    p.add_argument("--out", default="figures", help="output directory")
    p.add_argument("--full", action="store_true", help="paper-quality resolution (slower)")
    p.add_argument("--force", action="store_true",
                   help="write into an existing directory that holds files qcar did not write (else refused)")
    add_model_options(p, ("lam", "alpha", "beta"), title="the car (default: the paper's vehicle)")
    p.add_argument("--json", action="store_true", help="print {\"files\": [...]} on stdout")
    add_limit_options(p)
    p.set_defaults(func=run)


def run(args):
    from qcar.commands._common import model_from_args
    from qcar.errors import InputError
    from qcar.figures import registry
    from qcar.io import output_dir
    from qcar.studies import using

    reg = registry()
    names = args.only or list(reg)
    unknown = [n for n in names if n not in reg]
    if unknown:
        raise InputError(f"unknown figure(s) {', '.join(unknown)}; available: {', '.join(reg)}")
    own = args.vehicle is not None or any(k in vars(args) for k in ("lam", "alpha", "beta"))
    model = model_from_args(args) if own else None
    physical = None
    if args.vehicle is not None:
        from qcar.commands._common import vehicle_of

        v = vehicle_of(args)
        physical = {k: getattr(v, k) for k in ("M", "k1", "k2", "C1", "C2")}
    files = []
    # each figure validates its own request as it starts: a first figure refused leaves no directory
    with output_dir(Path(args.out), "--out", owned=True, force=args.force) as out, using(model, physical):
        for name in names:
            start = time.perf_counter()
            made = reg[name](out, full=args.full)
            files += [str(p) for p in made]
            note(f"{name}: {', '.join(str(p) for p in made)} ({time.perf_counter() - start:.1f} s)")
    if args.json:
        print_json({"files": files})
    else:
        for f in files:
            say(f)
    return 0
