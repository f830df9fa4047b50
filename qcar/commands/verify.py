"""``qcar verify [--section S] [--json]``: judge every printed equation against its re-derivation."""

from qcar.commands._common import info, print_json
from qcar.io import writable_file
from qcar.verify import DEFAULT_ERRATA, run_verify, write_errata


def register(sub):
    p = sub.add_parser("verify", help="judge the paper's printed equations against their re-derivation",
                       description="For each entry of the printed registry (eq1-eq32 and the named "
                                   "results), compare the printed form with the re-derived one "
                                   "symbolically and numerically (30-digit mpmath at random points). "
                                   "Status: match, differs, not-yet-derived or not-comparable. "
                                   "Writes the errata table (Markdown).")
    p.add_argument("--section", default=None,
                   help="only this section (2, 3, 4, 5, 5.1, 5.2, 5.3); default: all")
    p.add_argument("--errata", default=str(DEFAULT_ERRATA),
                   help="where to write the errata Markdown (only for a run over all sections)")
    p.add_argument("--no-errata", action="store_true", help="do not write the errata file")
    p.add_argument("--json", action="store_true",
                   help='print {"equations": [{"id", "section", "status", "printed", "rederived", '
                        '"note", ...}]} on stdout')
    p.set_defaults(func=run)


def run(args):
    write = not args.no_errata and args.section is None
    if write:
        writable_file(args.errata, "--errata")
    rows = run_verify(args.section)
    if write:
        path = write_errata(rows, args.errata)
        info(f"wrote {path}")
    if args.json:
        print_json({"equations": rows})
    else:
        for r in rows:
            info(f"{r['id']:<28} {r['section']:<4} {r['status']:<16} {r['note'][:90]}")
    return 0
