"""``qcar sweep KIND --x NAME LO HI N --y NAME LO HI N --out DIR``: two-parameter sweeps, tiled, on Dask.

One sub-command per registered sweep kind (``qcar.sweep.KINDS``: melnikov,
stability, basin); each kind's fixed parameters become its options.  Dask is
imported only when a parallel scheduler runs, so this module (and ``qcar
--help``) never needs it.
"""

from __future__ import annotations

import argparse
import sys

from qcar.commands._common import (add_limit_options, coef_type, coefficients_given, declare_outputs, finite_float,
                                   integer, print_json, say, sign_type)

_EPILOG = ("Finished tiles are kept in DIR; running the same command again computes only the "
           "missing ones. DIR refuses a sweep with different parameters. values[i][j] is at y[i], x[j].")


def _optional_float(text: str):
    return None if text.lower() == "none" else finite_float(text)


def _add_param(group, p) -> None:
    flags = [f"--{p.name.replace('_', '-')}"]
    if p.name.lower() != p.name:
        flags.append(f"--{p.name.lower()}")  # --omega as in the single commands
    default = "" if callable(p.default) else f" (default: {p.default})"
    kw = {"dest": f"fixed_{p.name}", "default": argparse.SUPPRESS, "help": p.help + default,
          "metavar": p.name.upper()}
    if p.type == "float":
        kw["type"] = finite_float
    elif p.type == "int":
        kw["type"] = integer
    elif p.type == "sign":
        kw["type"] = sign_type
    elif p.type == "window":
        kw.update(type=finite_float, nargs=4, metavar=("Y1MIN", "Y1MAX", "Y2MIN", "Y2MAX"))
    elif p.type == "optional_float":
        kw["type"] = _optional_float
    group.add_argument(*flags, **kw)


def register(sub):
    from qcar.sweep import KINDS

    p = sub.add_parser(
        "sweep", help="sweep a result over a grid of two parameters (tiled, resumable, on Dask)",
        description="Evaluate F0c (melnikov), the rightmost characteristic root (stability) or the "
                    "safe-basin measures (basin) over a grid of two parameters, cut into tiles that "
                    "run serially, on Dask's local scheduler or on a dask.distributed cluster.",
        epilog=_EPILOG)
    kinds = p.add_subparsers(dest="kind", metavar="KIND", parser_class=type(p))
    for kind in KINDS.values():
        k = kinds.add_parser(kind.name, help=kind.summary, description=kind.summary, epilog=_EPILOG)
        add_sweep_options(k, kind)
        add_limit_options(k)
        k.set_defaults(func=run)
    p.set_defaults(func=run, kind=None, _parser=p)


def add_sweep_options(parser, kind, heat_map_of: str = "the values") -> None:
    """The grid, fixed-parameter and run options of a sweep of ``kind`` (qcar sweep KIND, qcar lyapunov-map)."""
    from qcar.sweep import SCHEDULERS

    g = parser.add_argument_group("grid")
    g.add_argument("--x", nargs=4, required=True, default=argparse.SUPPRESS, metavar=("NAME", "LO", "HI", "N"),
                   help=f"column parameter, N points from LO to HI; NAME one of {', '.join(kind.axes)}")
    g.add_argument("--y", nargs=4, required=True, default=argparse.SUPPRESS, metavar=("NAME", "LO", "HI", "N"),
                   help="row parameter, as --x")
    g.add_argument("--tile", type=integer, default=kind.default_tile,
                   help="tile side in grid points (tiles are TILE x TILE blocks)")
    fixed = parser.add_argument_group("fixed parameters (a swept one may not be given)")
    for param in kind.params:
        _add_param(fixed, param)
    if kind.declared:
        fixed.add_argument("--model", metavar="FILE", default=None,
                           help="a model file (TOML: qcar.models) declaring your own terms instead of Eq. (5)'s; "
                                "its terms' coefficients replace " + ", ".join(kind.terms) + " as parameters "
                                "(and may be swept), its [values] are the defaults")
        fixed.add_argument("--coef", metavar="NAME=VALUE", type=coef_type, action="append", default=[],
                           help="set a coefficient of the --model file's model (repeatable)")
    if any(q.name == "omega_n" for q in kind.params):        # a kind in the car's units (road): a vehicle file
        fixed.add_argument("--vehicle", metavar="FILE", default=None,
                           help="a vehicle file (TOML, SI units: qcar.vehicle): its coefficients, natural frequency, "
                                "controller and [limits] travel are the defaults; options given here override them")
        parser.set_defaults(_inputs=("vehicle",))
    r = parser.add_argument_group("run")
    r.add_argument("--out", required=True, default=argparse.SUPPRESS, metavar="DIR",
                   help="output directory: manifest.json, tiles/, result.json (created if needed)")
    r.add_argument("--scheduler", default=None, metavar="|".join(SCHEDULERS) + "|ADDRESS",
                   help="serial (no Dask), threads or local (Dask's threaded or multiprocessing "
                        "scheduler), or a dask.distributed scheduler address such as tcp://host:8786; "
                        "default: local when Dask is installed, else serial (said once on stderr)")
    r.add_argument("--workers", type=integer, default=argparse.SUPPRESS,
                   help="worker count for threads/local (default: the CPU count)")
    r.add_argument("--png", metavar="FILE", default=argparse.SUPPRESS,
                   help=f"also draw a heat map of {heat_map_of} (default: none)")
    r.add_argument("--csv", metavar="FILE", default=argparse.SUPPRESS,
                   help="also write the values as CSV, one row per grid point (x, y, every output)")
    r.add_argument("--force", action="store_true",
                   help="write into an existing DIR that holds other files but no sweep manifest")
    r.add_argument("--quiet", action="store_true", help="no progress on stderr")
    r.add_argument("--json", action="store_true",
                   help='print {"x": [...], "y": [...], "values": [[...]], ...} on stdout')
    declare_outputs(parser, "out", "png", "csv")


def _declared_model(args):
    """The declared model of ``--model FILE`` with its ``--coef`` values (None without ``--model``)."""
    from qcar.errors import InputError

    if getattr(args, "model", None) is None:
        if getattr(args, "coef", None):
            raise InputError("--coef sets a coefficient of a --model file's model; give --model FILE")
        return None
    from qcar.models import load

    coefs = coefficients_given(args)
    swept = {str(a[0]) for a in (args.x, args.y)}
    both = sorted(swept & set(coefs))
    if both:
        raise InputError(f"{both[0]} is swept, so it cannot also be given a fixed value with --coef")
    return load(args.model, **coefs)


def _vehicle_values(args, kind) -> dict:
    """The fixed parameters a vehicle file gives a kind in the car's units (road): its dimensionless coefficients
    (``qcar.vehicle``), natural frequency ``omega_n`` (rad/s) and travel limit, the swept ones left out."""
    from qcar.commands._common import vehicle_of
    from qcar.errors import InputError

    if getattr(args, "model", None) is not None:
        raise InputError("--model and --vehicle cannot be combined: a vehicle file maps a car onto Eq. (5); give "
                         "one of them")
    v = vehicle_of(args)
    d = v.dimensionless()
    values = {"omega_n": v.omega, "feedback_sign": v.sign if v.has_control else 1}
    values.update({k: d[k] for k in ("lam", "alpha", "beta", "b1", "b2", "tau")})
    if v.travel is not None:
        values["travel"] = v.travel
    names = {q.name for q in kind.params}
    swept = {str(a[0]) for a in (args.x, args.y)}
    return {k: val for k, val in values.items() if k in names and k not in swept}


def run(args) -> int:
    if not args.kind:
        args._parser.print_help(sys.stderr)
        return 2
    from qcar import sweep
    from qcar.io import check_path, writable_file

    kind = sweep.get_kind(args.kind)
    fixed = {q.name: getattr(args, f"fixed_{q.name}") for q in kind.params if hasattr(args, f"fixed_{q.name}")}
    if getattr(args, "vehicle", None) is not None:
        fixed = {**_vehicle_values(args, kind), **fixed}
    model = _declared_model(args)
    spec = sweep.make_spec(kind.name, args.x, args.y, fixed, tile=args.tile, model=model)
    png = getattr(args, "png", None)
    csv = getattr(args, "csv", None)
    from pathlib import Path

    from qcar.errors import InputError

    out_dir = check_path(args.out, "--out").resolve()   # a name no file system takes: refused before a stat fails
    for flag, path in (("--png", png), ("--csv", csv)):
        if path is None:
            continue
        writable_file(path, flag)   # refused before any work
        if out_dir == Path(path).resolve().parent or out_dir in Path(path).resolve().parents:
            raise InputError(f"{flag} {path!r} lies inside --out {args.out!r}, which belongs to the sweep; "
                             "write it elsewhere")
    scheduler, why = args.scheduler, ""
    if scheduler is None:
        scheduler = sweep.default_scheduler()
        if scheduler == "serial":       # said by run_sweep once --out is accepted, so a refusal is one sentence
            why = ("Dask is not installed: running on the serial scheduler (pip install 'dask[distributed]' "
                   "for the parallel ones)")
    result = sweep.run_sweep(spec, args.out, scheduler=scheduler, workers=getattr(args, "workers", None),
                             progress=not args.quiet, force=args.force, scheduler_note=why)
    if csv is not None:
        from qcar.io import write_csv

        outputs = sweep.get_kind(spec.kind).outputs
        rows = [[float(xv), float(yv)] + [float(result.arrays[o][i, j]) for o in outputs]
                for i, yv in enumerate(result.y) for j, xv in enumerate(result.x)]
        write_csv(csv, (spec.x.name, spec.y.name) + tuple(outputs), rows)
    if png is not None:
        from qcar.sweep.plot import plot

        plot(result, png)
    if args.json:
        print_json(result.to_json())
    else:
        v = result.values
        finite = v[~(v != v)]
        span = f"{finite.min():.6g} .. {finite.max():.6g}" if finite.size else "no finite values"
        say(f"{kind.outputs[0]} over {spec.y.name} x {spec.x.name}: {span} "
            f"({result.computed} tiles computed, {result.skipped} reused); "
            f"{args.out}/result.json" + (f", {png}" if png else ""))
    return 0
