"""``qcar figures [--only figN …] [--out DIR] [--full] [--vehicle FILE | --lam --alpha --beta | --model FILE]``: the
paper's figures, for the paper's car or yours, or the figures of a declared model."""

import time
from pathlib import Path

from qcar.commands._common import (TERM_FIELDS, add_limit_options, add_model_options, coef_type, coefficients_given, finite_float,
                                   note, print_json, say)

CAR_FIGURES = ("chart", "roots", "response", "basin", "time", "threshold", "delay_margin")
"""What ``--vehicle`` draws (``qcar.reports.vehicle.draw``, the report's figures): the stability chart at the car's
delay, the rightmost roots, the primary resonance for its road input (Hz, mm), the safe basin at its road input,
window and travel, the road response, the Melnikov threshold against road frequency, the delay margin (ms). With
``--only`` the paper's figures may be asked for too: they keep the paper's gains, delays, forcings and windows and
take only the car's λ, α, β, and each one that cannot apply to the car is skipped with its reason."""

DECLARED_FIGURES = ("roots", "resonance", "basin")
"""What ``--model`` draws (``qcar.reports.declared.draw``): the rightmost roots, the primary resonance by averaging
beside simulations, the safe basin (with ``--escape``)."""


def register(sub):
    p = sub.add_parser("figures", help="draw the paper's figures as PNG files (for the paper's car or yours)",
                       description="Draw the paper's figures from the generated evaluators and solvers. Each figure "
                                   "keeps the gains, delays and forcings the paper states for it; --lam, --alpha, "
                                   "--beta replace the car's coefficients, and each figure then says so under it. "
                                   "--vehicle FILE draws the figures about your car instead (" + ", ".join(CAR_FIGURES)
                                   + ": at its road input, window and travel, in Hz, mm and ms, as qcar report draws "
                                     "them); name paper figures with --only to draw those with the car's λ, α, β.")
    p.add_argument("--only", nargs="+", metavar="NAME", default=None,
                   help="figures to draw, e.g. fig2 fig3 (default: all available; with --vehicle, the car's: "
                        + ", ".join(CAR_FIGURES) + ")")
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
    if args.vehicle is not None:
        car_names = [n for n in (args.only or CAR_FIGURES) if n in CAR_FIGURES]
        unknown = [n for n in (args.only or ()) if n not in reg and n not in CAR_FIGURES]
        if unknown:
            raise InputError(f"unknown figure(s) {', '.join(unknown)}; available with --vehicle: "
                             f"{', '.join(CAR_FIGURES)}, and the paper's {', '.join(reg)}")
        names = [n for n in (args.only or ()) if n in reg]
    else:
        car_names = []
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
    from qcar.io import checked_dir

    # --out refused before the request's cost is announced (a long request says how long it will take)
    checked_dir(Path(args.out), "--out", owned=True, force=args.force)
    _costed(args, v if args.vehicle is not None else None, car_names, names)
    res = _car_study(args, v, car_names) if car_names else None
    files = []
    skipped = []
    # each figure validates its own request as it starts: a first figure refused leaves no directory
    with output_dir(Path(args.out), "--out", owned=True, force=args.force) as out:
        if res is not None:         # the car's own figures: its gains, delay, road and travel, no paper settings
            files += _car_figures(res, out, car_names)
        with using(model, physical):
            files += _paper_figures(args, reg, names, out, skipped)
        if not files and args.vehicle is not None:      # inside: the directory made for nothing is removed
            raise InputError(f"none of the figures asked for applies to {args.vehicle}: "
                             f"{', '.join(skipped + car_names)}")
    return _files_written(args, files)


def _paper_figures(args, reg, names, out, skipped) -> list[str]:
    """The paper's figures ``names`` (with the car's λ, α, β where one is given); with --vehicle each that cannot
    apply to the car is noted with its reason and added to ``skipped``, the others drawn."""
    from qcar.errors import InputError

    files = []
    for name in names:
        start = time.perf_counter()
        try:
            made = reg[name](out, full=args.full)
        except InputError as exc:
            if args.vehicle is None:
                raise
            skipped.append(name)        # a paper figure that cannot apply to this car: only it is left out
            note(f"{name}: not drawn for {args.vehicle} ({exc})")
            continue
        files += [str(p) for p in made]
        note(f"{name}: {', '.join(str(p) for p in made)} ({time.perf_counter() - start:.1f} s)")
    return files


def _costed(args, v, car_names, names) -> None:
    """Refuse the whole request above --max-minutes/--max-memory before any figure is drawn: the paper's figures by
    ``qcar reproduce``'s table of their costs (``qcar.limits.reproduce_cost``), the car's by the parts of the study
    they are drawn from (``qcar.studies.vehicle.costs``)."""
    from qcar import limits

    parts = [limits.reproduce_cost(names, full=args.full)] if names else []
    if car_names:
        from qcar.studies.vehicle import costs

        grid = 96 if args.full else CAR_GRID_QUICK
        parts += [(b, m) for _, b, m in costs(v, grid, 20.0, roads=False).values()]
    if parts:
        nbytes, minutes = limits.total(parts)
        limits.check(f"the figures asked for ({len(names) + len(car_names)})", nbytes=nbytes, minutes=minutes)


CAR_GRID_QUICK = 48
"""Initial states per side of the car's safe basin in ``qcar figures --vehicle`` (96 with --full, as the report)."""


def _car_study(args, v, names):
    """The vehicle study the car's figures are drawn from (``qcar report``'s, at a resolution set by --full)."""
    from qcar.studies.vehicle import study

    return study(v, grid=96 if args.full else CAR_GRID_QUICK, progress=True, roads=False)   # no road figure here


def _car_figures(res, out, names) -> list[str]:
    """The car's figures (``qcar.reports.vehicle.draw``) that ``names`` asks for; each one that does not apply
    to the car noted with its reason."""
    from qcar.reports import vehicle as report

    drawn = report.draw(res, out, only=names)
    for k in names:
        if k in drawn:
            note(f"{k}: {out / drawn[k]}")
        else:
            note(f"{k}: not drawn ({report.not_drawn(res, k)})")
    return [str(out / drawn[k]) for k in names if k in drawn]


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
