"""Helpers shared by the subcommands: the model options, typed values, output to stdout and stderr.

Every command follows the same rules:

* the model of Eq. (5) comes from :func:`add_model_options` and :func:`model_from_args`
  (one place that declares ``--lam``, ``--alpha``, …, ``--feedback-sign`` and their defaults);
* the human-readable result goes to stdout (:func:`say`), progress and notes
  to stderr (:func:`note`); ``--json`` prints exactly one JSON object on stdout
  (:func:`print_json`) and nothing else there;
* bad input raises :class:`qcar.errors.InputError`, which the CLI turns into
  one sentence and exit code 2.

Nothing here imports a solver: option names, help and defaults come from the model declaration
(``generated/declaration.py``) and the generated Section 2 map, so building the parser stays cheap.
"""

from __future__ import annotations

import argparse
import json
import math
import sys


from generated import declaration as _declaration
from generated import model as _gen_model
from qcar.model import returned_names as _returned

_MODEL_NAME = {row["option"].replace("-", "_"): row["name"] for row in _declaration.COEFFICIENTS}
"""Each model option's argparse key (``omega`` for ``--omega``) and the model coefficient it sets (``Omega``)."""

MODEL_FIELDS = tuple(_MODEL_NAME)
"""Every model option, in the declared order (derive/declaration.py), which is the order of ``--help``."""

_FLAG = {key: "--" + row["option"] for key, row in zip(MODEL_FIELDS, _declaration.COEFFICIENTS)}
_HELP = {key: row["help"] for key, row in zip(MODEL_FIELDS, _declaration.COEFFICIENTS)}
def _options_of(names) -> tuple:
    """The model options of the coefficients ``names``, in the declared order."""
    names = set(names)
    return tuple(k for k in MODEL_FIELDS if _MODEL_NAME[k] in names)


TERM_FIELDS = _options_of(row["coefficient"] for row in _declaration.TERMS)
"""The options of Eq. (5)'s declared terms' coefficients (``--lam``, ``--alpha``, ``--beta``)."""

ROAD_FIELDS = _options_of(_returned(_gen_model.dimensionless_forcing))
"""What a vehicle file's [road] sets: the results of the generated forcing map (Ω, F0)."""

CONTROL_FIELDS = _options_of(_returned(_gen_model.dimensionless_control) + ("feedback_sign",))
"""What its [control] sets: the results of the generated control map (b1, b2, τ) and the feedback sign."""

_TERM_FIELDS, _ROAD_FIELDS, _CONTROL_FIELDS = TERM_FIELDS, ROAD_FIELDS, CONTROL_FIELDS
_SIGN_DOMAIN = {key for key, row in zip(MODEL_FIELDS, _declaration.COEFFICIENTS) if row["domain"] == "sign"}


def finite_float(text: str) -> float:
    """argparse type: a finite real number that a double holds as written (``qcar.validation.exact_number``: a
    nonzero subnormal such as 1e-320, or an underflow such as -1e-400 that would be read as 0, is refused)."""
    from qcar.errors import InputError
    from qcar.validation import exact_number

    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(x):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    if abs(x) < 1e-300:                 # only then can the text be below a double's normal range
        try:
            exact_number("the value", text)
        except InputError:
            raise argparse.ArgumentTypeError(f"{text} is nonzero but below 2.2e-308 in magnitude, where a double "
                                             "holds fewer digits than written (or none); write 0 for none") from None
    return x


MAX_INTEGER = 2**53
"""Largest count an option takes (9.0e15: a double counts exactly up to it); any count of qcar is far below."""


def integer(text: str) -> int:
    """argparse type: an integer (also written like 1e3 or 200.0, if it is whole), at most ``MAX_INTEGER`` in
    magnitude."""
    try:
        n = int(text)
    except ValueError:
        try:
            x = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if not math.isfinite(x) or x != int(x):
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}")
        n = int(x)
    if abs(n) > MAX_INTEGER:
        shown = text if len(text) <= 24 else f"{text[:12]}… ({len(text)} characters)"
        raise argparse.ArgumentTypeError(f"{shown} is beyond the largest count an option takes (2^53, about 9e15)")
    return n


def sign_type(text: str) -> int:
    """argparse type: +1 or -1."""
    x = finite_float(text)
    if x not in (1.0, -1.0):
        raise argparse.ArgumentTypeError(f"expected +1 or -1, got {text!r}")
    return int(x)


def coef_type(text: str) -> tuple:
    """argparse type of ``--coef NAME=VALUE``: a coefficient's name and a finite value a double holds as written
    (``qcar.validation.exact_number``: not 1e309, not a subnormal 5e-324 or an underflow -1e-400)."""
    from qcar.errors import InputError
    from qcar.validation import exact_number

    name, sep, value = text.partition("=")
    if not sep or not name.strip():
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, got {text!r}")
    finite_float(value)                 # argparse's own sentences for text that is no finite number
    try:
        return name.strip(), exact_number(name.strip(), value)
    except InputError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def add_model_options(parser: argparse.ArgumentParser, fields=MODEL_FIELDS, *, required=(), defaults=None,
                      title="model (Eq. (5); defaults: the paper's vehicle)", vehicle=True, declared=False):
    """The coefficients of Eq. (5) as options, and ``--vehicle FILE``; λ, α, β default to the paper's vehicle.

    A value comes from, in order: the option given on the command line; the
    vehicle file (``--vehicle``, SI units, mapped by ``qcar.vehicle``); the
    command's own default; the paper's vehicle.

    Parameters
    ----------
    parser : argparse.ArgumentParser
    fields : sequence of str
        Which of ``MODEL_FIELDS`` the command takes (a command lists only what it uses).
    required : sequence of str
        Fields the user must give (on the command line or in the vehicle file).
    defaults : dict, optional
        Command-specific defaults (e.g. ``{"omega": 0.8}``).
    vehicle : bool
        Offer ``--vehicle FILE``.
    declared : bool
        Offer ``--model FILE`` (a declared model: ``qcar.models``) and ``--coef NAME=VALUE``; the command's
        solvers must take a :class:`qcar.model.DeclaredModel`.

    Returns
    -------
    argparse._ArgumentGroup
    """
    from qcar.model import paper_dimensionless

    unknown = set(fields) - set(MODEL_FIELDS)
    if unknown:
        raise TypeError(f"no model option {sorted(unknown)[0]!r}")
    paper = paper_dimensionless()
    base = {}
    for key, row in zip(MODEL_FIELDS, _declaration.COEFFICIENTS):     # declared default, or the paper's car
        base[key] = paper[row["name"]] if row["default"] is None else row["default"]
        if row["domain"] == "sign":
            base[key] = int(base[key])
    base.update(defaults or {})
    g = parser.add_argument_group(title)
    if vehicle:
        g.add_argument("--vehicle", metavar="FILE", default=None,
                       help="a vehicle file (TOML, SI units: qcar.vehicle); options given here override it")
    if declared:
        g.add_argument("--model", metavar="FILE", default=None,
                       help="a model file (TOML: qcar.models) declaring your own terms instead of Eq. (5)'s; "
                            "its [values] are the defaults, options given here override them")
        g.add_argument("--coef", metavar="NAME=VALUE", type=coef_type, action="append", default=[],
                       help="set a coefficient of the --model file's model (repeatable)")
    for name in MODEL_FIELDS:
        if name not in fields:
            continue
        declared_default = _declaration.COEFFICIENTS[MODEL_FIELDS.index(name)]["default"]
        paper_note = ", the paper's" if declared_default is None and name not in (defaults or {}) else ""
        default = "required" if name in required else f"{base[name]:.6g}{paper_note}"
        g.add_argument(_FLAG[name], type=sign_type if name in _SIGN_DOMAIN else finite_float,
                       default=argparse.SUPPRESS, help=f"{_HELP[name]} (default: {default})")
    parser.set_defaults(_model_fields=tuple(fields), _model_defaults={k: base[k] for k in fields},
                        _model_required=tuple(required),
                        _inputs=(("vehicle",) if vehicle else ()) + (("model",) if declared else ()))
    return g




def vehicle_of(args):
    """The :class:`qcar.vehicle.Vehicle` of ``--vehicle``, read once per command; its unit slips noted on stderr.

    Every command that reads ``--vehicle`` reads it here, so a likely unit slip (``qcar.vehicle.unit_slips``)
    is one warning sentence however many parts of the command use the car.
    """
    v = getattr(args, "_vehicle", None)
    if v is None:
        from qcar.vehicle import load

        v = load(args.vehicle)
        warn_unit_slips(v)
        args._vehicle = v
    return v


def car_of(args):
    """The :class:`qcar.vehicle.Vehicle` of ``--vehicle`` if one is given, else None: whose units to print beside
    the model's (seconds, Hz, mm, 1/s, by the maps of ``qcar.vehicle``)."""
    return vehicle_of(args) if getattr(args, "vehicle", None) is not None else None


def end_time(args, car) -> None:
    """Set ``args.t_end`` (model time) from exactly one of ``--t-end`` and ``--t-end-s`` (the car's seconds, by its
    time map); refused before any work otherwise."""
    from qcar.errors import InputError

    if (args.t_end is None) == (args.t_end_s is None):
        raise InputError("give one of --t-end (model time) and --t-end-s (seconds, with --vehicle)")
    if args.t_end_s is not None:
        if car is None:
            raise InputError("--t-end-s is in the car's seconds: give --vehicle FILE, or --t-end in model time")
        if not args.t_end_s > 0:
            raise InputError(f"--t-end-s must be > 0 s, got {args.t_end_s:g}")
        args.t_end = car.model_time(args.t_end_s)
    if not args.t_end > 0:
        raise InputError(f"--t-end must be > 0, got {args.t_end:g}")


def warn_unit_slips(vehicle) -> None:
    """Each of ``qcar.vehicle.unit_slips(vehicle)`` as one warning line on stderr."""
    from qcar.vehicle import unit_slips

    for sentence in unit_slips(vehicle):
        note(f"warning: {sentence}")


def model_from_args(args, **changes):
    """A validated :class:`qcar.model.Model` from the options of :func:`add_model_options` (plus ``changes``).

    Raises
    ------
    InputError
        If a required coefficient is given neither as an option nor by the vehicle file.
    """
    from qcar.errors import InputError
    from qcar.model import Model

    if getattr(args, "model", None) is not None:
        return _declared_from_args(args, changes)
    if getattr(args, "coef", None):
        raise InputError("--coef sets a coefficient of a --model file's model; give --model FILE")
    fields = getattr(args, "_model_fields", ())
    values = dict(getattr(args, "_model_defaults", {}))
    given_by_file = set()
    # --vehicle "" is a mistake to refuse (load does), not the paper's car
    if getattr(args, "vehicle", None) is not None:
        v = vehicle_of(args)
        m = v.model()
        parts = [_TERM_FIELDS] + [_ROAD_FIELDS] * v.has_road + [_CONTROL_FIELDS] * v.has_control
        from_file = {k: getattr(m, _MODEL_NAME[k]) for part in parts for k in part}
        for k, val in from_file.items():
            if k in fields:
                values[k] = val
                given_by_file.add(k)
    for k in fields:
        if k in vars(args):
            values[k] = getattr(args, k)
    missing = [k for k in getattr(args, "_model_required", ()) if k not in vars(args) and k not in given_by_file]
    if missing:
        flags = ", ".join(_FLAG[k] for k in missing)
        raise InputError(f"{flags} must be given (or come from --vehicle)")
    kw = {_MODEL_NAME.get(k, k): val for k, val in values.items()}
    kw.update(changes)
    return Model(**kw)


def coefficients_given(args, given=None) -> dict:
    """``given`` (coefficient values already set, e.g. by options) with every ``--coef NAME=VALUE`` added; a name
    given twice is refused."""
    from qcar.errors import InputError

    out = dict(given or {})
    for name, value in args.coef:
        if name in out:
            raise InputError(f"--coef {name}= is given twice (or also as an option)")
        out[name] = value
    return out


def _declared_from_args(args, changes):
    """The :class:`qcar.model.DeclaredModel` of ``--model FILE``, its values overridden by the model options given
    and by ``--coef`` (in that order; a name given twice is refused)."""
    from qcar.errors import InputError
    from qcar.models import loaded, read_model_file

    if getattr(args, "vehicle", None) is not None:
        raise InputError("--model and --vehicle cannot be combined: a vehicle file maps a car onto Eq. (5); give "
                         "one of them")
    given = coefficients_given(args, {_MODEL_NAME[k]: getattr(args, k) for k in getattr(args, "_model_fields", ())
                                      if k in vars(args)})
    contents = read_model_file(args.model)
    missing = [k for k in getattr(args, "_model_required", ()) if _MODEL_NAME[k] not in given
               and _MODEL_NAME[k] not in contents[2]]
    if missing:
        raise InputError(f"{', '.join(_FLAG[k] for k in missing)} must be given (or come from the --model file's "
                         "[values])")
    return loaded(args.model, contents, **{**given, **changes})


def _jsonable(obj):
    import numpy as np

    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, (np.bool_,)):
        return bool(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        x = float(obj)
        return x if math.isfinite(x) else None
    return obj


def print_json(obj) -> None:
    """Exactly one JSON object on stdout (NaN/inf become null)."""
    sys.stdout.write(json.dumps(_jsonable(obj), indent=2, ensure_ascii=False) + "\n")
    sys.stdout.flush()


def say(message: str = "") -> None:
    """A line of the command's result on stdout."""
    print(message, file=sys.stdout)


def note(message: str) -> None:
    """Progress or a note on stderr (never part of the result)."""
    print(message, file=sys.stderr)


def needs_subcommand(args) -> int:
    """``func`` of a command whose sub-command is missing: its help on stderr, exit 2.

    Register with ``parser.set_defaults(func=needs_subcommand, _parser=parser)``.
    """
    args._parser.print_help(sys.stderr)
    return 2


def add_output_options(parser, *, csv=None, png=None, json_schema=None):
    """``--csv FILE``, ``--png FILE`` and ``--json`` with one line each saying what they hold."""
    g = parser.add_argument_group("output")
    if csv:
        g.add_argument("--csv", metavar="FILE", default=None, help=f"write {csv} as CSV to FILE")
    if png:
        g.add_argument("--png", metavar="FILE", default=None, help=f"draw {png} into FILE (PNG)")
    g.add_argument("--json", action="store_true",
                   help="print one JSON object on stdout" + (f": {json_schema}" if json_schema else ""))
    declare_outputs(parser, *(dest for dest, given in (("csv", csv), ("png", png)) if given))
    return g


def declare_outputs(parser, *dests) -> None:
    """Name the options of ``parser`` that are paths the command writes (checked by :func:`distinct_outputs`)."""
    parser.set_defaults(_outputs=tuple(dests))


def distinct_outputs(args) -> None:
    """Refuse, before any work, two output options of one command that name the same path, or one that
    names the command's input file (``--vehicle``).

    The later write would silently replace the earlier (a PNG over the array asked for beside it, or over
    the vehicle file read). Paths are compared as absolute, normalised names with symbolic links followed
    where they exist.

    Raises
    ------
    InputError
        Naming both options and the path.
    """
    import os

    from qcar.errors import InputError

    def paths(dests):
        for dest in dests:
            value = getattr(args, dest, None)
            if value is None or not str(value).strip():
                continue                  # absent, or refused with its own sentence by the command
            try:
                key = os.path.realpath(value)
            except (OSError, ValueError):  # a NUL or an unreadable component: compared by name
                key = os.path.abspath(str(value))
            yield key, f"--{dest.replace('_', '-')}", value

    inputs = {key: flag for key, flag, _ in paths(getattr(args, "_inputs", ()))}
    seen = {}
    for key, flag, value in paths(getattr(args, "_outputs", ())):
        if key in inputs:
            raise InputError(f"{flag} {str(value)!r} is the file {inputs[key]} names, which it would replace; "
                             "write the output elsewhere")
        if key in seen:
            raise InputError(f"{seen[key]} and {flag} both name {str(value)!r}; one would replace the other, "
                             "so give each output its own path")
        seen[key] = flag


def output_paths(args):
    """Check ``--csv`` and ``--png`` before any work: (csv path or None, png path or None)."""
    from qcar.io import writable_file

    csv = writable_file(args.csv, "--csv") if getattr(args, "csv", None) is not None else None
    png = writable_file(args.png, "--png") if getattr(args, "png", None) is not None else None
    return csv, png


def add_limit_options(parser):
    """``--max-memory GB`` and ``--max-minutes M``: the limits a request's cost estimate is checked against."""
    from qcar import limits

    g = parser.add_argument_group("limits (every request is costed before any work; qcar.limits)")
    g.add_argument("--max-memory", type=finite_float, default=None, metavar="GB",
                   help=f"refuse a request estimated to need more memory (default {limits.MAX_MEMORY_GB:g} GB, "
                        "or $QCAR_MAX_MEMORY_GB)")
    g.add_argument("--max-minutes", type=finite_float, default=None, metavar="M",
                   help=f"refuse a request estimated to run longer (default {limits.MAX_MINUTES:g} minutes, "
                        "or $QCAR_MAX_MINUTES)")
    return g
