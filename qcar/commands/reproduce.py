"""``qcar reproduce [--out DIR] [--full] [--only NAME …]``: the whole paper, judged and reported."""

from qcar.commands._common import add_limit_options, note, print_json, say


def register(sub):
    p = sub.add_parser("reproduce", help="regenerate, judge and report the whole paper",
                       description="Check the derivations, run verify, draw every figure, run each "
                                   "section's analysis and write DIR/report.md with the paper's values "
                                   "beside qcar's and a verdict for each. Progress goes to stderr.")
    p.add_argument("--out", default="reproduce-out", help="output directory")
    p.add_argument("--full", action="store_true", help="paper-quality resolutions (slow)")
    p.add_argument("--only", nargs="+", metavar="NAME", default=None,
                   help="only these artefacts (figure names like fig3, 'verify', or a section: "
                        "stability, melnikov, basins, compare, resonance, each with its figures)")
    p.add_argument("--regenerate", action="store_true", help="rewrite generated/ if it is stale")
    p.add_argument("--publish", metavar="DOCS", default=None,
                   help="afterwards copy the report to DOCS/reproduction.md, its PNGs to DOCS/figures/ and "
                        "errata.md to DOCS/ (how docs/reproduction.md is made: --full --publish docs)")
    p.add_argument("--force", action="store_true",
                   help="write into an existing DIR that holds files qcar did not write (else refused)")
    p.add_argument("--json", action="store_true", help='print {"report": PATH} on stdout')
    add_limit_options(p)
    p.set_defaults(func=run)


def run(args):
    from qcar.io import checked_dir
    from qcar.reports.assemble import publish, reproduce

    if args.publish is not None:
        checked_dir(args.publish, "--publish")  # refuse before any work (and before the costing), creating nothing
    try:
        path = reproduce(args.out, full=args.full, only=args.only, regenerate=args.regenerate, force=args.force)
    except RuntimeError as exc:
        note(f"qcar reproduce: {exc}")
        return 1
    result = {"report": str(path)}
    if args.publish is not None:
        result["published"] = str(publish(path.parent, args.publish))
    if args.json:
        print_json(result)
    else:
        say(f"wrote {path}")
        if "published" in result:
            say(f"wrote {result['published']}")
    return 0
