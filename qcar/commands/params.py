"""``qcar params``: a vehicle in SI units and its dimensionless model, side by side (Eqs. (2), (4), (8)).

The vehicle comes from ``--vehicle FILE`` (TOML, ``qcar.vehicle``) or from the
options below, all of a group or none: the body (--M --k1 --k2 --C1 --C2), the
road (--A with --Omega0 or --f0), the controller (--Kp --Kd --delay --sign).
With no body options the paper's car is shown (and said to be); options
override the file.
"""

from qcar.commands._common import finite_float, note, print_json, say, sign_type, warn_unit_slips
from qcar.conventions import PAPER_PHYSICAL
from qcar.vehicle import _DIMENSIONLESS, _MAPS, SCHEMA

GROUPS = {section: tuple(keys) for section, keys in SCHEMA.items() if section in _MAPS}
"""The option groups: the vehicle file's sections that map onto the model (its [limits] does not)."""
_HELP = {
    "M": "body mass, kg (> 0)", "k1": "linear stiffness, N/m (> 0)", "k2": "cubic stiffness, N/m^3 (either sign)",
    "C1": "linear damping, N s/m (nonzero)", "C2": "cubic damping, N s^3/m^3",
    "A": "road amplitude, m", "Omega0": "road frequency, rad/s", "f0": "road frequency, Hz",
    "Kp": "controller displacement gain, N/m", "Kd": "controller velocity gain, N s/m",
    "delay": "controller delay, s (>= 0)",
    "sign": "sign of the control force U = sign (Kp y(T-delay) + Kd y'(T-delay))",
}


def register(sub):
    p = sub.add_parser("params", help="a vehicle in SI units and its dimensionless model, side by side",
                       description=__doc__.split("\n\n")[0] + " " + " ".join(__doc__.split("\n\n")[1].split()))
    p.add_argument("--vehicle", metavar="FILE", default=None, help="a vehicle file (TOML, SI units)")
    for group, keys in GROUPS.items():
        g = p.add_argument_group(f"{group} (all or none)")
        for key in keys:
            g.add_argument(f"--{key}", type=sign_type if key == "sign" else finite_float, default=None,
                           help=_HELP[key])
    p.add_argument("--json", action="store_true",
                   help='print {"physical": {name: {"value", "unit"}}, "dimensionless": {'
                        + ", ".join(f'"{k}"' for k in _DIMENSIONLESS) + '}, "source"} on stdout (plus the '
                        "dimensionless values at the top level, as qcar 0.1 printed them)")
    p.set_defaults(func=run)


def vehicle_from_args(args):
    """The :class:`qcar.vehicle.Vehicle` of ``--vehicle`` and the options; the paper's car if neither names one."""
    from qcar.errors import InputError
    from qcar.vehicle import SCHEMA, load, parse

    given = {k: getattr(args, k) for keys in GROUPS.values() for k in keys if getattr(args, k) is not None}
    if args.vehicle is not None:    # --vehicle "" is refused by load, not taken for the paper's car
        base = load(args.vehicle)
        data = {"vehicle": {k: getattr(base, k) for k in GROUPS["vehicle"]}}
        if base.has_road:
            data["road"] = {"A": base.A, "Omega0": base.Omega0}
        if base.has_control:
            data["control"] = {k: getattr(base, k) for k in GROUPS["control"]}
        if base.travel is not None:
            data["limits"] = {"travel": base.travel}
        source = base.source
    else:
        data, source = {}, ""
    for group, keys in GROUPS.items():
        here = {k: given[k] for k in keys if k in given}
        if not here:
            continue
        table = dict(data.get(group, {}))
        if group == "road" and ("Omega0" in here or "f0" in here):
            table.pop("Omega0", None)
            table.pop("f0", None)
        table.update(here)
        data[group] = table
    if "vehicle" not in data:
        data["vehicle"] = dict(PAPER_PHYSICAL)
        source = "the paper's car (Section 2)"
    elif args.vehicle is None:
        missing = [k for k in GROUPS["vehicle"] if k not in data["vehicle"]]
        if missing:
            raise InputError("give all of the body's data or none (the paper's car); missing "
                             + ", ".join(f"--{k} ({SCHEMA['vehicle'][k]})" for k in missing))
        source = "the command line"
    v = parse(data, source=source)
    warn_unit_slips(v)
    return v


def run(args):
    v = vehicle_from_args(args)
    d = v.dimensionless()
    phys = v.physical()
    if args.json:
        from qcar.model import returned_names

        out = {k: d[k] for k in returned_names(_MAPS["vehicle"])}
        if v.has_road:
            out.update({k: d[k] for k in returned_names(_MAPS["road"])})
        out.update(physical=phys, dimensionless=d, source=v.source)
        print_json(out)
        return 0
    note(f"vehicle: {v.source}")
    say(f"{'physical':<32} {'dimensionless (Eq. (5))':<34}")
    rows = [
        (f"M  = {v.M:.6g} kg", f"omega = {d['omega']:.6g} rad/s (t = omega T)"),
        (f"k1 = {v.k1:.6g} N/m", f"lam   = {d['lam']:.6g}  (k2/k1; y in m)"),
        (f"k2 = {v.k2:.6g} N/m^3", f"alpha = {d['alpha']:.6g}"),
        (f"C1 = {v.C1:.6g} N s/m", f"beta  = {d['beta']:.6g}"),
        (f"C2 = {v.C2:.6g} N s^3/m^3", f"gamma = {d['gamma']:.6g}"),
    ]
    if v.has_road:
        rows += [(f"A  = {v.A:.6g} m", f"F0    = {d['F0']:.6g}  (A Omega^2, m)"),
                 (f"Omega0 = {v.Omega0:.6g} rad/s ({v.Omega0 / 6.283185307179586:.6g} Hz)",
                  f"Omega = {d['Omega']:.6g}")]
    if v.has_control:
        rows += [(f"Kp = {v.Kp:.6g} N/m", f"b1    = {d['b1']:.6g}"),
                 (f"Kd = {v.Kd:.6g} N s/m", f"b2    = {d['b2']:.6g}"),
                 (f"delay = {v.delay:.6g} s", f"tau   = {d['tau']:.6g}"),
                 (f"sign = {v.sign:+d}", f"feedback sign {v.sign:+d}")]
    for a, b in rows:
        say(f"{a:<32} {b}")
    return 0
