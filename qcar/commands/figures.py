"""``qcar figures [--only figN …] [--out DIR] [--full]``: draw the paper's figures."""

import time
from pathlib import Path

from qcar.commands._common import add_limit_options, note, print_json, say


def register(sub):
    p = sub.add_parser("figures", help="draw the paper's figures as PNG files",
                       description="Draw the paper's figures from the generated evaluators and solvers. "
                                   "Each figure's module says which parameters it uses.")
    p.add_argument("--only", nargs="+", metavar="NAME", default=None,
                   help="figures to draw, e.g. fig2 fig3 (default: all available)")
    p.add_argument("--out", default="figures", help="output directory")
    p.add_argument("--full", action="store_true", help="paper-quality resolution (slower)")
    p.add_argument("--force", action="store_true",
                   help="write into an existing directory that holds files qcar did not write (else refused)")
    p.add_argument("--json", action="store_true", help="print {\"files\": [...]} on stdout")
    add_limit_options(p)
    p.set_defaults(func=run)


def run(args):
    from qcar.errors import InputError
    from qcar.figures import registry
    from qcar.io import writable_dir

    reg = registry()
    names = args.only or list(reg)
    unknown = [n for n in names if n not in reg]
    if unknown:
        raise InputError(f"unknown figure(s) {', '.join(unknown)}; available: {', '.join(reg)}")
    out = writable_dir(Path(args.out), "--out", owned=True, force=args.force)
    files = []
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
