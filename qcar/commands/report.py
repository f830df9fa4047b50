"""``qcar report --vehicle FILE --out DIR``: every analysis that applies to your own car, in one report."""

from qcar.commands._common import (add_limit_options, coef_type, coefficients_given, finite_float, integer,
                                   print_json, say)


def register(sub):
    p = sub.add_parser("report", help="every analysis that applies to your own vehicle, in one report",
                       description="Read a vehicle file (TOML, SI units; see docs/vehicle.md) and write DIR/report.md "
                                   "with a summary at the top, figures and physical units: linear stability at its "
                                   "delay and gains, the Melnikov threshold as a road amplitude (or why it does not "
                                   "apply), the safe basin at its road input, and the primary resonance by multiple "
                                   "scales beside the periodic orbits of Eq. (5) (continuation, Floquet stability) "
                                   "and the simulated response.")
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--vehicle", metavar="FILE", help="the vehicle file (TOML, SI units)")
    src.add_argument("--model", metavar="FILE",
                     help="a model file (TOML: qcar.models, docs/models.md): the analyses that take a declared "
                          "model (linear stability, primary resonance by averaging beside simulations, the safe "
                          "basin with --escape), and why the others do not apply")
    p.add_argument("--coef", metavar="NAME=VALUE", type=coef_type, action="append", default=[],
                   help="with --model: set a coefficient of the model, its feedback or forcing (b1, b2, tau, F0, "
                        "feedback_sign) (repeatable)")
    p.add_argument("--escape", type=finite_float, default=None,
                   help="with --model: escape radius on |y1| of the safe basin (without it no basin is drawn)")
    p.add_argument("--out", metavar="DIR", required=True, help="output directory (report.md, report.json, PNGs)")
    p.add_argument("--grid", type=integer, default=96, help="initial states per side of the safe basin")
    p.add_argument("--periods", type=finite_float, default=20.0, help="road periods per basin trajectory")
    p.add_argument("--f-range", nargs=2, type=finite_float, metavar=("LO", "HI"), default=None,
                   help="with --vehicle: the road frequencies (Hz) of the primary resonance and of the Melnikov "
                        "threshold curve, taken as given (default: 0.4-1.6 times the natural frequency, widened "
                        "where the response peaks at an end)")
    p.add_argument("--order", type=integer, choices=(1, 2), default=1,
                   help="order of the primary resonance's multiple scales in the report (a declared model's: also "
                        "its superharmonic and subharmonic): 1, Section 5's first order (a declared model: "
                        "first-order averaging); 2, second order (qcar resonance --order 2; a declared model with "
                        "smooth terms only); the report and its JSON say which (default 1)")
    p.add_argument("--force", action="store_true",
                   help="write into an existing DIR that holds files qcar did not write (else refused)")
    p.add_argument("--json", action="store_true",
                   help='print {"stability": {"stable", "rightmost": [re, im]}, "melnikov": {"applicable", '
                        '"reason", "F0c", "road_amplitude_m"}, "basin": {"safe_fraction"}, "resonance": '
                        '{"peak_amplitude_m", "peak_frequency_hz", "mms_valid", "exact_peak_amplitude_m", ...}} on stdout')
    add_limit_options(p)
    p.set_defaults(func=run)


def run(args):
    if args.model is not None:
        return _run_declared(args)
    from qcar.errors import InputError

    if args.coef or args.escape is not None:
        raise InputError("--coef and --escape go with --model FILE (a vehicle file's report takes its own)")
    from qcar.studies.vehicle import check_f_range
    from qcar import validation as check
    from qcar.commands._common import vehicle_of
    from qcar.io import checked_dir
    from qcar.reports import vehicle as report
    from qcar.studies.vehicle import check_delay, study

    v = vehicle_of(args)
    check_delay(v)          # before the output directory is made
    f_range = check_f_range(v, args.f_range)
    grid = check.integer_at_least("--grid", args.grid, 8)
    periods = check.positive("--periods", args.periods)
    # --out is checked here but made only once the study is done: a request refused on the way (by a limit,
    # by a solver) leaves nothing behind, not even an empty directory
    checked_dir(args.out, "--out", owned=True, force=args.force)
    from qcar.studies.vehicle import costs

    _costed(costs(v, grid, periods, f_range), f"the report of this car (--grid {grid}, --periods {periods:g}")
    return _written(args, study(v, grid=grid, periods=periods, progress=True, f_range=f_range, order=args.order),
                    report)


def _costed(parts: dict, whole: str) -> None:
    """Refuse a report whose ``parts`` (``{part: (phrase, bytes, minutes)}``, the study's ``costs``) exceed
    --max-minutes or --max-memory, before any part runs: a part over a limit by itself is named in the sentence;
    then the parts together (the largest memory, the summed time), ``whole`` naming the request."""
    from qcar import limits

    for what, nbytes, minutes in parts.values():
        limits.check(f"the report's {what.partition(' ')[2]}", nbytes=nbytes, minutes=minutes, quiet=True)
    nbytes, minutes = limits.total((b, m) for _, b, m in parts.values())
    longest = max(parts, key=lambda k: parts[k][2])
    limits.check(f"{whole}; its longest part the {longest})", nbytes=nbytes, minutes=minutes)


def _written(args, res, report) -> int:
    """The study's report written into --out (made only now): report.md and its files, report.json; the JSON or
    the path on stdout."""
    import json

    from qcar.commands._common import _jsonable
    from qcar.io import writable_dir, write_text

    out = writable_dir(args.out, "--out", owned=True, force=args.force)
    path = report.write(res, out)
    data = _jsonable(res.to_json())
    write_text(out / "report.json", json.dumps(data, indent=1, ensure_ascii=False) + "\n")
    if args.json:
        print_json(data)
    else:
        say(f"wrote {path}")
    return 0


def _run_declared(args):
    from qcar import validation as check
    from qcar.errors import InputError

    if args.f_range is not None:
        raise InputError("--f-range (Hz) goes with --vehicle FILE; a declared model's report takes no frequencies")
    from qcar.io import checked_dir
    from qcar.models import load
    from qcar.reports import declared as report
    from qcar.studies.declared import study

    grid = check.integer_at_least("--grid", args.grid, 8)
    periods = check.positive("--periods", args.periods)
    escape = None if args.escape is None else check.positive("--escape", args.escape)
    model = load(args.model, **coefficients_given(args))
    checked_dir(args.out, "--out", owned=True, force=args.force)
    from qcar.studies.declared import costs

    _costed(costs(model, escape=escape, grid=grid, periods=periods),
            f"the report of this model (--grid {grid}, --periods {periods:g}"
            + ("" if escape is None else f", --escape {escape:g}"))
    return _written(args, study(model, escape=escape, grid=grid, periods=periods, progress=True, order=args.order),
                    report)
