"""``qcar continuation``: the exact periodic responses of Eq. (5) by continuation, with Floquet stability."""

from __future__ import annotations

import argparse
import math

from qcar.commands._common import (CONTROL_FIELDS, TERM_FIELDS, add_limit_options, add_model_options,
                                   add_output_options, car_of, finite_float, integer, model_from_args,
                                   needs_subcommand, note, output_paths, print_json, say)
from qcar.conventions import CUSP_RESONANCES, RESONANCES, theory_omega

_KINDS = RESONANCES
_FIELDS = TERM_FIELDS + CONTROL_FIELDS
_COMMON = ("Periodic orbits of Eq. (5) itself (no perturbation theory): Fourier collocation with exact delays, "
           "refined until the residual of Eq. (5) between the nodes is below 1e-8; stability from the Floquet "
           "multipliers of the monodromy operator on the history segment; pseudo-arclength continuation passing "
           "folds. Branches are seeded from rest, from multiple scales and from simulation, so isolas are found. "
           "'amplitude' is the amplitude of the resonant harmonic (Omega primary, 3 Omega superharmonic, Omega/3 "
           "subharmonic), comparable with the multiple-scales r; 'bifurcation' is null, fold, period-doubling, "
           "torus or symmetry-breaking (a real multiplier through +1 without a turning point). With --vehicle, "
           "every point also in the car's units (frequency_hz, amplitude_mm, max_abs_y_mm, road_amplitude_mm: the "
           "road amplitude A = F0/Omega^2 of the point's forcing), and ranges may be given in them.")
_SCHEMA = ('{"points": [{"%s", "amplitude", "max_abs_y1", "stable", "floquet_max_abs", "bifurcation", "branch", '
           '"multiple", "period_multiple", "harmonics", "residual"; with --vehicle also "frequency_hz", '
           '"amplitude_mm", "max_abs_y_mm", "road_amplitude_mm"}], "residual_max", "branches": [{"points", "closed", '
           '"end"}], "cascades": [{"doublings", "ratios"}]} (a period-P point\'s amplitude is the harmonic at the '
           'resonant frequency / P, e.g. Omega/2; harmonics: [that, the resonant one])')
_CAR_COLUMNS = ("frequency_hz", "amplitude_mm", "max_abs_y_mm", "road_amplitude_mm")
"""What ``--vehicle`` adds to every point (JSON and CSV): the point in the car's units, each key naming its unit."""


def _search_options(p):
    p.add_argument("--resonance", choices=_KINDS, default="primary",
                   help="which response: its period (2 pi/Omega, or 3 x 2 pi/Omega for the subharmonic) and the "
                        "harmonic 'amplitude' reports")
    p.add_argument("--density", type=integer, default=40,
                   help="points per unit of weighted arclength (the range is one unit, and so is the largest "
                        "state); a branch that crosses the range once has roughly 2-5 times this many")
    p.add_argument("--seeds", type=integer, default=25,
                   help="values of the range at which multiple-scales amplitudes are tried as starting orbits")
    p.add_argument("--simulate", type=integer, default=3,
                   help="values of the range at which long DDE runs are tried as starting orbits (0: none)")
    p.add_argument("--follow", choices=("period-doubling", "torus"), action="append", default=None,
                   help="period-doubling: at each period doubling, follow the period-2 orbits born there (branch "
                        "switching onto the -1 multiplier's eigenvector), from their first doubling the period-4 "
                        "ones, ... --doublings levels deep; the points gain period_multiple 2, 4, ..., and the "
                        "ratios of successive doubling intervals are reported (Feigenbaum's 4.669 in a cascade). "
                        "torus: at each torus (Neimark-Sacker) point, the rotation number of its critical "
                        "multipliers, and the response past it measured by simulation (its second frequency, "
                        "whether it is quasi-periodic, its stroboscopic section). Repeatable")
    p.add_argument("--doublings", type=integer, default=2,
                   help="with --follow period-doubling: how many levels of doubling to follow (1-5)")
    p.add_argument("--torus-png", metavar="FILE", default=None,
                   help="with --follow torus: the stroboscopic section of the response past each torus point (the "
                        "invariant circle of a quasi-periodic response)")
    p.add_argument("--cascade-png", metavar="FILE", default=None,
                   help="with --follow period-doubling: the stroboscopic bifurcation diagram (y at every forcing "
                        "period of each orbit against the parameter) beside long simulations")


def register(sub):
    p = sub.add_parser("continuation", help="exact periodic responses of Eq. (5) by continuation (beyond Section 5)",
                       description="Frequency and force responses and the critical force of Eq. (5) by "
                                   "numerical continuation of its periodic orbits. " + _COMMON,
                       formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    sub2 = p.add_subparsers(dest="continuation_command", metavar="WHAT")
    pf = sub2.add_parser("frequency-response", help="every branch of periodic orbits over a range of Omega",
                         description="Every branch of periodic orbits for Omega in --omega-range, in continuation "
                                     "order, with stability and bifurcations. " + _COMMON,
                         formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    pf.add_argument("--omega-range", type=finite_float, nargs=2, metavar=("LO", "HI"), default=None,
                    help="forcing frequencies Omega, 0 < LO < HI (model units; this or --f-range)")
    pf.add_argument("--f-range", type=finite_float, nargs=2, metavar=("LO", "HI"), default=None,
                    help="road frequencies in Hz, 0 < LO < HI (the car's units, with --vehicle; instead of "
                         "--omega-range)")
    pf.add_argument("--road", action="store_true",
                    help="follow the --vehicle file's road: F0 = A Omega^2 at every frequency, A its [road] A (a road "
                         "of fixed amplitude, as qcar report's periodic orbits), instead of F0 held fixed")
    pf.add_argument("--road-amplitude-mm", type=finite_float, default=None, metavar="MM",
                    help="as --road, with a road of this amplitude (mm; with --vehicle)")
    _search_options(pf)
    add_model_options(pf, _FIELDS + ("F0",), required=("F0",), declared=True)
    add_output_options(pf, csv="every point", png="every branch (stable solid, unstable dashed, bifurcations "
                                                  "marked) beside the multiple-scales branches",
                       json_schema=_SCHEMA % "omega")
    add_limit_options(pf)
    pf.set_defaults(func=run_response, parameter="Omega", _outputs=("csv", "png", "cascade_png", "torus_png"))
    pF = sub2.add_parser("force-response", help="every branch of periodic orbits over a range of F0",
                         description="Every branch of periodic orbits for F0 in --F0-range at the forcing "
                                     "frequency --omega, in continuation order, with stability and "
                                     "bifurcations. " + _COMMON,
                         formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    pF.add_argument("--F0-range", type=finite_float, nargs=2, metavar=("LO", "HI"), default=None,
                    dest="F0_range", help="forcing amplitudes F0, LO < HI (model units; this or --A-range)")
    pF.add_argument("--A-range", type=finite_float, nargs=2, metavar=("LO", "HI"), default=None, dest="A_range",
                    help="road amplitudes A in mm, LO < HI: F0 = A Omega^2 at the forcing frequency (the car's "
                         "units, with --vehicle; instead of --F0-range)")
    pF.add_argument("--frequency-hz", type=finite_float, default=None, metavar="HZ",
                    help="the road frequency in Hz (with --vehicle; instead of --omega)")
    _search_options(pF)
    add_model_options(pF, _FIELDS + ("omega",), required=("omega",), declared=True)
    add_output_options(pF, csv="every point", png="every branch (stable solid, unstable dashed, bifurcations "
                                                  "marked)", json_schema=_SCHEMA % "F0")
    add_limit_options(pF)
    pF.set_defaults(func=run_response, parameter="F0", _outputs=("csv", "png", "cascade_png", "torus_png"))
    pc = sub2.add_parser("critical-force", help="the exact critical force: where the folds of the frequency "
                                                "response meet",
                         description="The smallest F0 at which the frequency response becomes multivalued: the "
                                     "extremum of F0 along a fold curve continued in (Omega, F0), found from a "
                                     "frequency response with folds (searched from forces below and above the "
                                     "multiple-scales critical force). Refused (exit 2) when none is found. "
                                     "'type' is 'cusp' where two folds meet, 'isola' where a separate pair of "
                                     "folds is born. " + _COMMON,
                         formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    pc.add_argument("--resonance", choices=CUSP_RESONANCES, default=CUSP_RESONANCES[0],
                    help="resonance (those with a cusp; the subharmonic is born at a threshold instead)")
    pc.add_argument("--omega-range", type=finite_float, nargs=2, metavar=("LO", "HI"), default=None,
                    help="where to look for folds (default: around the multiple-scales folds, then "
                         "0.3-2.5 for the primary and 0.15-0.6 for the superharmonic)")
    pc.add_argument("--f-range", type=finite_float, nargs=2, metavar=("LO", "HI"), default=None,
                    help="where to look for folds, in Hz (with --vehicle; instead of --omega-range)")
    add_model_options(pc, _FIELDS, declared=True)
    add_output_options(pc, csv="the critical force (one row)",
                       json_schema='{"F_critical", "omega", "amplitude", "type", "F_critical_multiple_scales"; '
                                   'with --vehicle also "frequency_hz", "amplitude_mm", "road_amplitude_mm" (the '
                                   'road amplitude A = F_critical/Omega^2 at the fold\'s frequency)}')
    add_limit_options(pc)
    pc.set_defaults(func=run_critical)
    pb = sub2.add_parser("bifurcation-set", help="the fold, symmetry-breaking, period-doubling and torus curves in "
                                                 "two coefficients, with their codimension-two points",
                         description="The two-parameter bifurcation set of a resonance's periodic response: curves of "
                                     "folds, symmetry-breaking pitchforks, period doublings and torus (Neimark-Sacker) "
                                     "points, each continued as an extended system (the orbit, a critical "
                                     "eigenfunction of its linearisation and, for a torus, the multipliers' angle), "
                                     "every point an exact orbit whose critical multiplier the Floquet monodromy "
                                     "confirms; codimension-two points located where the curves meet or end: cusp, "
                                     "fold-flip, fold-torus, flip-torus, the 1:1, 1:2 (torus curve ends), 1:3 and 1:4 "
                                     "resonances. The curves start at the bifurcations of responses continued in the "
                                     "first coefficient at --levels values of the second. Default coefficients: "
                                     "(Omega, F0) from --omega-range and --F0-range; any two of the continuation "
                                     "coefficients with --range NAME LO HI twice. " + _COMMON,
                         formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    pb.add_argument("--resonance", choices=_KINDS, default="primary",
                    help="which response: its period and the harmonic 'amplitude' reports")
    pb.add_argument("--omega-range", type=finite_float, nargs=2, metavar=("LO", "HI"), default=None,
                    help="Omega, the first coefficient (0 < LO < HI)")
    pb.add_argument("--f-range", type=finite_float, nargs=2, metavar=("LO", "HI"), default=None,
                    help="the road frequency in Hz instead of --omega-range (with --vehicle)")
    pb.add_argument("--F0-range", type=finite_float, nargs=2, metavar=("LO", "HI"), default=None, dest="F0_range",
                    help="F0, the second coefficient (LO < HI)")
    pb.add_argument("--range", nargs=3, action="append", default=None, metavar=("NAME", "LO", "HI"),
                    dest="ranges", help="a coefficient and its range (any of Omega, F0, tau, b1, b2, lam, alpha, "
                                        "beta): twice, instead of --omega-range and --F0-range; the first is the one "
                                        "the starting responses are continued in")
    pb.add_argument("--levels", type=integer, default=3,
                    help="how many values of the second coefficient, spread inside its range, the starting "
                         "responses are computed at")
    pb.add_argument("--at", type=finite_float, nargs="+", default=None, metavar="V",
                    help="the values of the second coefficient the starting responses are computed at (instead of "
                         "--levels)")
    pb.add_argument("--points", type=integer, default=20,
                    help="points per unit of weighted arclength on each curve (the box's side is one unit)")
    pb.add_argument("--density", type=integer, default=30, help="as for frequency-response: the starting responses")
    pb.add_argument("--seeds", type=integer, default=15, help="as for frequency-response: the starting responses")
    pb.add_argument("--simulate", type=integer, default=0, help="as for frequency-response: the starting responses")
    add_model_options(pb, _FIELDS + ("F0", "omega"), declared=True)
    add_output_options(pb, csv="every point of every curve", png="the curves in the two coefficients, "
                                                                  "codimension-two points marked, beside the "
                                                                  "first-order folds (primary resonance in Omega, F0)",
                       json_schema=_BIFSET_SCHEMA)
    add_limit_options(pb)
    pb.set_defaults(func=run_bifurcation_set)
    p.set_defaults(func=needs_subcommand, _parser=p)


_BIFSET_SCHEMA = ('{"resonance", "parameters": [P1, P2], "box": [[lo1, hi1], [lo2, hi2]], "curves": [{"kind", "end", '
                  '"start": [p1, p2], "points": [{P1, P2, "amplitude", "theta", "floquet_max_abs", "nodes", '
                  '"label"}]}], "special_points": [{"label", "curve", P1, P2, "amplitude", "multipliers"}], '
                  '"first_order": {"folds": [{"F0", "omega", "r"}], "critical_force", "reason"} (primary in Omega, F0 '
                  'only), "starts", "skipped", "not_started": [{"kind", P1, P2, "why"}]; with --vehicle, points and '
                  'special points in (Omega, F0) also carry "frequency_hz" and "road_amplitude_mm"} (theta: the '
                  'critical pair\'s angle on a torus curve, null elsewhere; label: a codimension-two point\'s name, '
                  'null elsewhere)')


def _bifset_ranges(args, car):
    """((name1, (lo, hi)), (name2, (lo, hi))) from --omega-range/--f-range, --F0-range and --range."""
    from qcar import validation as check
    from qcar.errors import InputError

    named = []
    if args.omega_range is not None:
        named.append(("Omega", args.omega_range, "--omega-range"))
    if args.F0_range is not None:
        named.append(("F0", args.F0_range, "--F0-range"))
    for name, lo, hi in args.ranges or ():
        try:
            named.append((name, [float(lo), float(hi)], f"--range {name}"))
        except ValueError:
            raise InputError(f"--range {name} needs two numbers, got {lo!r} {hi!r}") from None
    if len(named) != 2:
        raise InputError(f"a bifurcation set needs exactly two coefficients with their ranges (--omega-range and "
                         f"--F0-range, or --range NAME LO HI twice), got {len(named)}")
    if named[0][0] == named[1][0]:
        raise InputError(f"the two coefficients must differ, got {named[0][0]} twice")
    out = []
    for name, (lo, hi), flag in named:
        lo, hi = check.interval(flag, lo, hi)
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise InputError(f"{flag} must be finite, got [{lo:g}, {hi:g}]")
        out.append((name, (lo, hi)))
    return tuple(out)


def run_bifurcation_set(args):
    import numpy as np

    from qcar import limits
    from qcar import validation as check
    from qcar.errors import InputError
    from qcar.orbits.bifset import bifurcation_set
    from qcar.orbits.fourier import continuation_parameters

    csv, png = output_paths(args)
    car = _car_ranges(args)
    (n1, box1), (n2, box2) = _bifset_ranges(args, car)
    points = check.integer_at_least("--points", args.points, 4)
    density = check.integer_at_least("--density", args.density, 4)
    seeds = check.integer_at_least("--seeds", args.seeds, 0)
    simulate = check.integer_at_least("--simulate", args.simulate, 0)
    if args.at is not None:
        levels = [check.within(f"--at value of {n2}", v, *box2) for v in args.at]
    else:
        levels = check.integer_at_least("--levels", args.levels, 1)
    if n1 == "Omega" and box1[0] <= 0:
        raise InputError(f"the Omega range must lie in Omega > 0, got [{box1[0]:g}, {box1[1]:g}]")
    # Omega and F0 are defaults of the model options: a named one starts at its range's low end
    model = model_from_args(args, **{nm: lo for nm, (lo, _) in ((n1, box1), (n2, box2)) if nm in ("Omega", "F0")})
    allowed = continuation_parameters(model)
    for nm in (n1, n2):
        if nm not in allowed:
            raise InputError(f"a bifurcation set's coefficients must be among {', '.join(allowed)}, got {nm!r}")
    for nm, (lo, hi) in ((n1, box1), (n2, box2)):
        model.replace(**{nm: lo}), model.replace(**{nm: hi})      # both ends are coefficients the model can have
    count = len(levels) if not isinstance(levels, int) else levels
    om_lo, om_hi = box1 if n1 == "Omega" else (box2 if n2 == "Omega" else (model.Omega, None))
    nbytes, minutes = limits.bifurcation_set_cost(count, points, density, seeds, simulate, om_lo, model.tau,
                                                  Omega_hi=om_hi)
    limits.check(f"a bifurcation set from {count} responses with {points} points per unit on each curve",
                 nbytes=nbytes, minutes=minutes)
    note(f"{args.resonance} bifurcation set in ({n1}, {n2}) over [{box1[0]:g}, {box1[1]:g}] x "
         f"[{box2[0]:g}, {box2[1]:g}]: starting responses in {n1} at {count} values of {n2}, then each curve")
    bar = _bar()
    try:
        bs = bifurcation_set(model, args.resonance, (box1, box2), names=(n1, n2), levels=levels, density=density,
                             points=points, seeds=seeds, simulate=simulate, progress=note,
                             curve_progress=lambda p: bar.update(1))
    finally:
        bar.close()
    car_units = car is not None and (n1, n2) == ("Omega", "F0")

    def in_car(p1, p2):
        return {"frequency_hz": car.hz(p1), "road_amplitude_mm": car.mm(car.road_amplitude(p2, p1))} if car_units \
            else {}

    curves = []
    for c in bs.curves:
        pts = [{n1: p.p1, n2: p.p2, "amplitude": p.amplitude, "theta": p.theta,
                "floquet_max_abs": float(np.max(np.abs(p.multipliers))), "nodes": p.orbit.nodes, "label": p.label,
                **in_car(p.p1, p.p2)} for p in c.points]
        curves.append({"kind": c.kind, "end": c.end, "start": list(c.start), "points": pts})
    special = [{"label": p.label, "curve": i, n1: p.p1, n2: p.p2, "amplitude": p.amplitude,
                "multipliers": [[float(z.real), float(z.imag)] for z in p.multipliers[:4]], **in_car(p.p1, p.p2)}
               for i, p in bs.special_points()]
    first = tf = None
    if args.resonance == "primary" and (n1, n2) == ("Omega", "F0"):
        from qcar.studies.bifurcations import theory_folds

        tf = theory_folds(model, np.linspace(box2[0], box2[1], 40), box1)
        first = {"folds": [{"F0": F, "omega": w, "r": r} for F, w, r in tf.rows], "critical_force": tf.critical_force,
                 "reason": tf.reason}
    out = {"resonance": args.resonance, "parameters": [n1, n2], "box": [list(box1), list(box2)], "curves": curves,
           "special_points": special, "first_order": first, "starts": bs.starts, "skipped": bs.skipped,
           "not_started": [{"kind": k, n1: p[0], n2: p[1], "why": why} for k, p, why in bs.failed]}
    if csv is not None:
        from qcar.io import write_csv

        cols = ("curve", "kind", n1, n2, "amplitude", "theta", "floquet_max_abs", "nodes", "label") + (
            ("frequency_hz", "road_amplitude_mm") if car_units else ())
        write_csv(csv, cols, [{"curve": i, "kind": c["kind"], **{k: q.get(k) for k in cols[2:]}}
                              for i, c in enumerate(curves) for q in c["points"]])
    if png is not None:
        from qcar.figures import save_figure
        from qcar.figures.fig_bifurcations import bifurcation_set_figure

        save_figure(bifurcation_set_figure(bs, tf, labels=(n1, n2), car=car if car_units else None), png)
    note(f"{len(curves)} curve(s) from {bs.starts} start(s) ({bs.skipped} already on a curve, {len(bs.failed)} not "
         f"started), {len(special)} codimension-two point(s)")
    if args.json:
        print_json(out)
        return 0
    say(f"{'curve':>5} {'kind':<18} {'points':>6}  {n1 + ' range':>22}  {n2 + ' range':>22}  end")
    for i, c in enumerate(curves):
        a = [q[n1] for q in c["points"]]
        b = [q[n2] for q in c["points"]]
        say(f"{i:5d} {c['kind']:<18} {len(a):6d}  [{min(a):9.5g}, {max(a):9.5g}]  [{min(b):9.5g}, {max(b):9.5g}]  "
            f"{c['end']}")
    for q in special:
        extra = (f"  ({q['frequency_hz']:.4g} Hz, road {q['road_amplitude_mm']:.4g} mm)" if car_units else "")
        say(f"{q['label']:<22} on curve {q['curve']}: {n1} = {q[n1]:.8g}, {n2} = {q[n2]:.8g}, amplitude "
            f"{q['amplitude']:.6g}{extra}")
    if first is not None:
        if first["folds"]:
            say(f"first order: folds at {len(first['folds'])} of the F0 values tried; critical force "
                + ("none" if first["critical_force"] is None else f"{first['critical_force']:.6g}"))
        else:
            say(f"first order: no fold in the box ({first['reason'] or 'single-valued'})")
    return 0


def _bar():
    from qcar.progress import progress_bar

    return progress_bar(desc="continuation", unit=" points", leave=False)


def run_response(args):
    import math

    from qcar import validation as check
    from qcar.orbits.responses import force_response, frequency_response

    from qcar import limits
    from qcar.orbits.fourier import PERIOD_MULTIPLE

    from qcar.errors import InputError

    csv, png = output_paths(args)
    car = _car_ranges(args)
    density = check.integer_at_least("--density", args.density, 4)
    seeds = check.integer_at_least("--seeds", args.seeds, 0)
    simulate = check.integer_at_least("--simulate", args.simulate, 0)
    doublings, cascade_png, tori, torus_png = _follow(args)
    if args.parameter == "Omega":
        lo, hi = check.interval("--omega-range", *args.omega_range)
        if lo <= 0:
            raise InputError(f"--omega-range must lie in Omega > 0, got [{lo:g}, {hi:g}]")
        road = _road(args, car)
        if road is not None:           # the start's forcing, where a car without [road] would leave F0 unset
            args.F0 = float(car.forcing(road, lo))
        model = model_from_args(args, Omega=lo)
        model.replace(Omega=hi, **({} if road is None else {"F0": car.forcing(road, hi)}))   # both ends are valid
        solve, key = frequency_response, "omega"
    else:
        road = None
        if args.A_range is not None:                 # the road amplitudes (mm) at the frequency: F0 = A Omega^2
            a_lo, a_hi = check.interval("--A-range", *args.A_range)
            omega = model_from_args(args).Omega
            args.F0_range = [float(car.forcing(a / 1000.0, omega)) for a in (a_lo, a_hi)]
        lo, hi = check.interval("--F0-range", *args.F0_range)
        model = model_from_args(args, F0=lo)
        model.replace(F0=hi)
        solve, key = force_response, "F0"
    om_lo = lo if key == "omega" else model.Omega
    multiple = PERIOD_MULTIPLE[args.resonance]
    # the Floquet multipliers of every point: the longest period (the lowest Ω) with the model's delay
    fl_bytes, fl_minutes = limits.floquet_cost(multiple * 2 * math.pi / om_lo, model.tau, om_lo / multiple)
    nbytes, minutes = limits.response_cost(density, seeds, simulate, om_lo, model.tau, multiple,
                                           Omega_hi=hi if key == "omega" else None)
    limits.check(f"a response at --density {density} --seeds {seeds} --simulate {simulate}"
                 + (f" (its orbits' Floquet multipliers at Omega = {om_lo:g}, tau = {model.tau:g})"
                    if fl_bytes > 1e9 or fl_minutes > 1 else ""),
                 nbytes=nbytes * 4**doublings, minutes=minutes * limits.doubling_factor(doublings))
    note(f"{args.resonance} {key}-response over [{lo:g}, {hi:g}]" + ("" if car is None else (
        f" ({car.hz(lo):.4g}-{car.hz(hi):.4g} Hz)" if key == "omega" else
        f" (road {car.mm(car.road_amplitude(lo, model.Omega)):.4g}-{car.mm(car.road_amplitude(hi, model.Omega)):.4g} "
        f"mm at {car.hz(model.Omega):.4g} Hz)")))
    bar = _bar()
    try:
        resp = solve(model, args.resonance, lo, hi, density=density, seeds=seeds, simulate=simulate,
                     progress=lambda bp: bar.update(1), doublings=doublings, tori=tori,
                     **({} if road is None else {"road_amplitude": road}))
    finally:
        bar.close()
    pts = resp.points()
    cols = (key, "amplitude", "max_abs_y1", "stable", "floquet_max_abs", "bifurcation", "branch", "multiple",
            "period_multiple", "residual")
    if road is not None:            # F0 follows the road along the range: each point's own
        for q in pts:
            q["F0"] = float(car.forcing(road, q["omega"]))
        cols += ("F0",)
    if car is not None:
        for q in pts:
            q.update(_car_point(car, q["omega"] if key == "omega" else model.Omega,
                                model.F0 if key == "omega" and road is None else q["F0"], q["amplitude"],
                                q["max_abs_y1"]))
        cols += _CAR_COLUMNS
    if csv is not None:
        from qcar.io import write_csv

        write_csv(csv, cols, [{c: q[c] for c in cols} for q in pts])
    if cascade_png is not None:
        from qcar.figures import save_figure
        from qcar.figures.fig_cascade import cascade_figure

        save_figure(cascade_figure(resp), cascade_png)
    if torus_png is not None:
        from qcar.figures import save_figure
        from qcar.figures.fig_cascade import torus_figure

        save_figure(torus_figure(resp), torus_png)
    if png is not None:
        from qcar.figures import save_figure
        from qcar.figures.fig_orbits import response_figure

        save_figure(response_figure(resp, vehicle=car, road_amplitude=road), png)
    branches = [{"points": len(b.points), "closed": b.closed, "end": b.end} for b in resp.branches]
    note(f"{len(resp.branches)} branch(es), {len(pts)} points, seeds {resp.seeds}, "
         f"largest residual of Eq. (5) {resp.residual_max:.2g}")
    cascades = [{"doublings": c, "ratios": r} for c, r in zip(resp.cascades, resp.doubling_ratios)]
    for c in cascades:
        note(f"period doublings at {key} = " + ", ".join(f"{x:.10g}" for x in c["doublings"])
             + ("; interval ratios " + ", ".join(f"{x:.4g}" for x in c["ratios"]) + " (Feigenbaum: 4.669)"
                if c["ratios"] else ""))
    tori_out = [{k: v for k, v in t.items() if k != "section"} for t in resp.tori]
    for t in tori_out:
        line = f"torus point at {key} = {t['at']:.10g}: rotation number {t['rotation_number']:.6g}"
        if t["simulated_at"] is not None:
            line += (f"; simulated at {t['simulated_at']:.6g}: " + ("escaped" if t["escaped"] else
                     f"second frequency {t['secondary_frequency']:.6g} (ratio {t['frequency_ratio']:.6g} to Omega), "
                     + ("quasi-periodic" if t["quasi_periodic"] else "not quasi-periodic")
                     + f", {t['section_distinct_points']} distinct section points"))
        note(line)
    if args.json:
        print_json({"points": pts, "residual_max": resp.residual_max, "branches": branches, "cascades": cascades,
                    "tori": tori_out})
        return 0
    if car is not None:
        _car_table(pts, key, model, road)
    else:
        say(f"{'branch':>6} {key:>12} {'amplitude':>14} {'max|y1|':>12} {'stable':>6} {'max|mu|':>10}  bifurcation")
        for q in pts:
            say(f"{q['branch']:6d} {q[key]:12.8g} {q['amplitude']:14.8g} {q['max_abs_y1']:12.6g} "
                f"{'yes' if q['stable'] else 'no':>6} {q['floquet_max_abs']:10.5g}  {q['bifurcation'] or ''}")
    say(f"largest residual of Eq. (5) between the nodes: {resp.residual_max:.3g}")
    return 0


def _follow(args):
    """(levels of doubling to follow, the --cascade-png path, whether to measure past torus points, the --torus-png
    path), checked before work."""
    from qcar import limits
    from qcar import validation as check
    from qcar.errors import InputError
    from qcar.io import writable_file

    follow = set(args.follow or ())
    for flag, value, what in (("--cascade-png", args.cascade_png, "period-doubling"),
                              ("--torus-png", args.torus_png, "torus")):
        if value is not None and what not in follow:
            raise InputError(f"{flag} draws what --follow {what} computes: it goes with --follow {what}")
    levels = 0
    if "period-doubling" in follow:
        levels = check.integer_at_least("--doublings", args.doublings, 1)
        if levels > limits.MAX_DOUBLINGS:
            raise InputError(f"--doublings must be at most {limits.MAX_DOUBLINGS} (period "
                             f"{2 ** limits.MAX_DOUBLINGS} orbits), got {levels}")
    cascade = None if args.cascade_png is None else writable_file(args.cascade_png, "--cascade-png")
    torus = None if args.torus_png is None else writable_file(args.torus_png, "--torus-png")
    return levels, cascade, "torus" in follow, torus


def _car_ranges(args):
    """The car of ``--vehicle`` (or None), with the ranges given in its units (``--f-range`` Hz,
    ``--frequency-hz``) turned into the model's, before any work; ``--A-range`` (mm) needs the model's Ω and is
    turned into F0 by the caller. Exactly one of each pair of ranges."""
    from qcar.errors import InputError

    car = car_of(args)
    pairs = (("omega_range", "f_range", "--omega-range", "--f-range"),
             ("F0_range", "A_range", "--F0-range", "--A-range"))
    for model_key, car_key, model_flag, car_flag in pairs:
        if not hasattr(args, model_key) or not hasattr(args, car_key):
            continue
        given = (getattr(args, model_key) is not None, getattr(args, car_key) is not None)
        required = getattr(args, "parameter", None) is not None      # frequency- and force-response need one
        if all(given) or (required and not any(given)):
            raise InputError(f"give one of {model_flag} (model units) and {car_flag} (the car's units, with "
                             "--vehicle)")
        if given[1] and car is None:
            raise InputError(f"{car_flag} is in the car's units: give --vehicle FILE, or {model_flag} in model units")
    if getattr(args, "f_range", None) is not None:
        from qcar import validation as check

        lo, hi = check.interval("--f-range", *args.f_range)
        if lo <= 0:
            raise InputError(f"--f-range must lie in f > 0 Hz, got [{lo:g}, {hi:g}]")
        args.omega_range = [car.model_frequency(lo), car.model_frequency(hi)]
    if getattr(args, "frequency_hz", None) is not None:
        if car is None:
            raise InputError("--frequency-hz is in the car's units: give --vehicle FILE, or --omega")
        if "omega" in vars(args):
            raise InputError("give one of --omega (model units) and --frequency-hz (the car's units)")
        if not args.frequency_hz > 0:
            raise InputError(f"--frequency-hz must be > 0, got {args.frequency_hz:g}")
        args.omega = car.model_frequency(args.frequency_hz)
    return car


def _car_point(car, omega, F0, amplitude, max_abs_y1) -> dict:
    """One point in the car's units: its frequency (Hz), amplitudes (mm; y is metres in the model too) and the road
    amplitude (mm) whose F0 = A Omega^2 the point's forcing is."""
    return {"frequency_hz": car.hz(omega), "amplitude_mm": car.mm(amplitude), "max_abs_y_mm": car.mm(max_abs_y1),
            "road_amplitude_mm": car.mm(car.road_amplitude(F0, omega))}


def _road(args, car):
    """The road amplitude (m) a frequency response follows (F0 = A Omega^2 along it), or None for a fixed F0:
    ``--road-amplitude-mm``, else with ``--road`` the vehicle file's [road] A."""
    from qcar.errors import InputError

    if args.road_amplitude_mm is None and not args.road:
        return None
    flag = "--road-amplitude-mm" if args.road_amplitude_mm is not None else "--road"
    if car is None:
        raise InputError(f"{flag} follows a car's road: give --vehicle FILE (or a fixed --F0)")
    if "F0" in vars(args):
        raise InputError(f"give one of --F0 (held fixed) and {flag} (F0 = A Omega^2 along the range)")
    if args.road_amplitude_mm is not None:
        if not args.road_amplitude_mm > 0:
            raise InputError(f"--road-amplitude-mm must be > 0, got {args.road_amplitude_mm:g}")
        return args.road_amplitude_mm / 1000.0
    if not car.has_road:
        raise InputError(f"--road follows the vehicle file's [road], which {car.source or 'it'} does not have; "
                         "give --road-amplitude-mm")
    return abs(car.A)


def _car_table(pts, key, model, road=None) -> None:
    """The points with the car's units beside the model's, the header saying which is which."""
    fixed = (f"F0 = {model.F0:.6g} held along the range (the road amplitude A = F0/Omega^2 falls as the frequency "
             "rises)" if key == "omega" else f"Omega = {model.Omega:.6g}")
    if road is not None:
        fixed = f"a road of A = {1000 * road:.6g} mm: F0 = A Omega^2 along the range"
    say(f"model units: {key}, amplitude and max|y1| (m); the car's units: Hz, mm; {fixed}")
    say(f"{'branch':>6} {key:>12} {'f (Hz)':>10} {'amplitude':>14} {'(mm)':>10} {'max|y1|':>12} {'(mm)':>10} "
        f"{'road A (mm)':>11} {'stable':>6} {'max|mu|':>10}  bifurcation")
    for q in pts:
        say(f"{q['branch']:6d} {q[key]:12.8g} {q['frequency_hz']:10.6g} {q['amplitude']:14.8g} "
            f"{q['amplitude_mm']:10.6g} {q['max_abs_y1']:12.6g} {q['max_abs_y_mm']:10.6g} "
            f"{q['road_amplitude_mm']:11.6g} {'yes' if q['stable'] else 'no':>6} {q['floquet_max_abs']:10.5g}  "
            f"{q['bifurcation'] or ''}")


def run_critical(args):
    from qcar import resonance as theory
    from qcar.errors import InputError
    from qcar.orbits.responses import critical_force

    from qcar import validation as check

    csv, _ = output_paths(args)
    car = _car_ranges(args)
    model = model_from_args(args)
    if args.omega_range is not None:
        lo, hi = check.interval("--omega-range", *args.omega_range)
        if lo <= 0:
            raise InputError(f"--omega-range must lie in Omega > 0, got [{lo:g}, {hi:g}]")
        model.replace(Omega=lo), model.replace(Omega=hi)   # both ends are coefficients Eq. (5) can have
    from qcar import limits

    limits.check(f"the exact {args.resonance} critical force", minutes=limits.critical_force_cost(30))
    note(f"{args.resonance}: searching frequency responses for folds, then continuing a fold in (Omega, F0)")
    c = critical_force(model, args.resonance, omega_range=args.omega_range)
    try:
        ms = theory.critical_force(args.resonance, model,
                                   omega=theory_omega(args.resonance)).F_critical
    except InputError:
        ms = None
    out = {"F_critical": c.F_critical, "omega": c.omega, "amplitude": c.amplitude, "type": c.type,
           "F_critical_multiple_scales": ms}
    if car is not None:
        out.update(frequency_hz=car.hz(c.omega), amplitude_mm=car.mm(c.amplitude),
                   road_amplitude_mm=car.mm(car.road_amplitude(c.F_critical, c.omega)))
    if csv is not None:
        from qcar.io import write_csv

        write_csv(csv, tuple(out), [out])
    if args.json:
        print_json(out)
    else:
        say(f"F_critical = {c.F_critical:.12g}   ({c.type} at Omega = {c.omega:.10g}, amplitude {c.amplitude:.8g})")
        say(f"multiple scales: {'none' if ms is None else f'{ms:.10g}'}")
        if car is not None:
            say(f"the car: a road of A = {out['road_amplitude_mm']:.4g} mm at {out['frequency_hz']:.4g} Hz "
                f"(F0 = A Omega^2), response amplitude {out['amplitude_mm']:.4g} mm (the car's units; the lines "
                "above are model units)")
    return 0
