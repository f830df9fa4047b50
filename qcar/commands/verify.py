"""``qcar verify [--section S] [--json] [--errata PATH]``: judge every printed equation against its re-derivation."""

from qcar.commands._common import note, print_json, say


def register(sub):
    p = sub.add_parser("verify", help="judge the paper's printed equations against their re-derivation",
                       description="For each entry of the printed registry (eq1-eq32 and the named "
                                   "results), compare the printed form with the re-derived one "
                                   "symbolically and numerically (30-digit mpmath at random points). "
                                   "Status: match, differs, not-yet-derived or not-comparable. "
                                   "Prints the verdicts; writes the errata table (Markdown) only where "
                                   "--errata says (docs/errata.md is `qcar verify --errata docs/errata.md`).")
    p.add_argument("--section", default=None,
                   help="only this section (2, 3, 4, 5, 5.1, 5.2, 5.3); default: all")
    p.add_argument("--errata", default=None, metavar="PATH",
                   help="also write the errata Markdown to PATH (checked writable before any work)")
    p.add_argument("--no-errata", action="store_true",
                   help="deprecated and without effect: nothing is written unless --errata is given")
    p.add_argument("--json", action="store_true",
                   help='print {"equations": [{"id", "section", "status", "printed", "rederived", '
                        '"note", ...}]} on stdout')
    p.set_defaults(func=run)


def run(args):
    from qcar.io import writable_file
    from qcar.reports.errata import run_verify, write_errata

    if args.errata is not None:
        writable_file(args.errata, "--errata")
    rows = run_verify(args.section, progress=True)
    if args.errata is not None:
        note(f"wrote {write_errata(rows, args.errata)}")
    if args.json:
        print_json({"equations": rows})
    else:
        for r in rows:
            say(f"{r['id']:<28} {r['section']:<4} {r['status']:<16} {r['note'][:90]}")
    return 0
