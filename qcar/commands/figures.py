"""``qcar figures [--only figN …] [--out DIR] [--full] [--vehicle FILE | --lam --alpha --beta | --model FILE]``: the
paper's figures, for the paper's car or yours, or the figures of a declared model."""

import time
from pathlib import Path

from qcar.commands._common import (TERM_FIELDS, add_limit_options, add_model_options, coef_type, coefficients_given, finite_float,
                                   note, print_json, say)

DECLARED_FIGURES = ("roots", "resonance", "basin")
"""What ``--model`` draws (``qcar.reports.declared.draw``): the rightmost roots, the primary resonance by averaging
beside simulations, the safe basin (with ``--escape``)."""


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
    add_model_options(p, TERM_FIELDS, title="the car (default: the paper's vehicle)")
    d = p.add_argument_group("a declared model (instead of the paper's figures)")
    d.add_argument("--model", metavar="FILE", default=None,
                   help="a model file (TOML: qcar.models): draw its figures (" + ", ".join(DECLARED_FIGURES) +
                        "; the paper's figures are of Eq. (5) at the settings the paper states for each)")
    d.add_argument("--coef", metavar="NAME=VALUE", type=coef_type, action="append", default=[],
                   help="set a coefficient of the --model file's model, its feedback or forcing (repeatable)")
    d.add_argument("--escape", type=finite_float, default=None,
                   help="with --model: escape radius on |y1| of the safe basin (without it no basin is drawn)")
    p.add_argument("--json", action="store_true", help="print {\"files\": [...]} on stdout")
    add_limit_options(p)
    p.set_defaults(func=run)


def run(args):
    from qcar.commands._common import model_from_args
    from qcar.errors import InputError
    from qcar.figures import registry
    from qcar.io import output_dir
    from qcar.studies import using

    if args.model is not None:
        return _run_declared(args)
    if args.coef or args.escape is not None:
        raise InputError("--coef and --escape go with --model FILE")
    reg = registry()
    names = args.only or list(reg)
    unknown = [n for n in names if n not in reg]
    if unknown:
        raise InputError(f"unknown figure(s) {', '.join(unknown)}; available: {', '.join(reg)}")
    own = args.vehicle is not None or any(k in vars(args) for k in TERM_FIELDS)
    model = model_from_args(args) if own else None
    physical = None
    if args.vehicle is not None:
        from qcar.commands._common import vehicle_of

        v = vehicle_of(args)
        from qcar.vehicle import SCHEMA

        physical = {k: getattr(v, k) for k in SCHEMA["vehicle"]}
    files = []
    # each figure validates its own request as it starts: a first figure refused leaves no directory
    with output_dir(Path(args.out), "--out", owned=True, force=args.force) as out, using(model, physical):
        for name in names:
            start = time.perf_counter()
            made = reg[name](out, full=args.full)
            files += [str(p) for p in made]
            note(f"{name}: {', '.join(str(p) for p in made)} ({time.perf_counter() - start:.1f} s)")
    return _files_written(args, files)


def _files_written(args, files) -> int:
    """The files drawn, on stdout: ``{"files": [...]}`` with ``--json``, else one per line."""
    if args.json:
        print_json({"files": files})
    else:
        for f in files:
            say(f)
    return 0


def _run_declared(args):
    from qcar import validation as check
    from qcar.errors import InputError
    from qcar.io import output_dir
    from qcar.models import load
    from qcar.reports import declared as report
    from qcar.studies.declared import study

    if args.vehicle is not None or any(k in vars(args) for k in TERM_FIELDS):
        raise InputError("--model declares its own terms: set its coefficients with --coef, not --vehicle or "
                         "--lam/--alpha/--beta")
    names = args.only or list(DECLARED_FIGURES)
    unknown = [n for n in names if n not in DECLARED_FIGURES]
    if unknown:
        raise InputError(f"unknown figure(s) {', '.join(unknown)} for a declared model; available: "
                         f"{', '.join(DECLARED_FIGURES)}")
    escape = None if args.escape is None else check.positive("--escape", args.escape)
    if "basin" in names and args.only and escape is None:
        raise InputError("the basin of a declared model needs --escape (its escape radius on |y1|)")
    model = load(args.model, **coefficients_given(args))
    res = study(model, escape=escape if "basin" in names else None, grid=96 if args.full else 48, progress=True)
    with output_dir(Path(args.out), "--out", owned=True, force=args.force) as out:
        drawn = report.draw(res, out)
        keep = {drawn[k] for k in names if k in drawn}
        for name in set(drawn.values()) - keep:
            (out / name).unlink()
    files = [str(Path(args.out) / drawn[k]) for k in names if k in drawn]
    for k in names:
        if k not in drawn:
            why = {"basin": res.basin_reason, "resonance": res.response_reason}.get(k, "")
            note(f"{k}: not drawn" + (f" ({why})" if why else ""))
    return _files_written(args, files)
