"""``qcar continuation``: the exact periodic responses of Eq. (5) by continuation, with Floquet stability."""

from __future__ import annotations

import argparse

from qcar.commands._common import (CONTROL_FIELDS, TERM_FIELDS, add_limit_options, add_model_options, add_output_options, finite_float, integer, model_from_args,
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
           "torus or symmetry-breaking (a real multiplier through +1 without a turning point).")
_SCHEMA = ('{"points": [{"%s", "amplitude", "max_abs_y1", "stable", "floquet_max_abs", "bifurcation", "branch", '
           '"multiple", "residual"}], "residual_max", "branches": [{"points", "closed", "end"}]}')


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
    pf.add_argument("--omega-range", type=finite_float, nargs=2, metavar=("LO", "HI"), required=True,
                    help="forcing frequencies Omega, 0 < LO < HI")
    _search_options(pf)
    add_model_options(pf, _FIELDS + ("F0",), required=("F0",), declared=True)
    add_output_options(pf, csv="every point", png="every branch (stable solid, unstable dashed, bifurcations "
                                                  "marked) beside the multiple-scales branches",
                       json_schema=_SCHEMA % "omega")
    add_limit_options(pf)
    pf.set_defaults(func=run_response, parameter="Omega")
    pF = sub2.add_parser("force-response", help="every branch of periodic orbits over a range of F0",
                         description="Every branch of periodic orbits for F0 in --F0-range at the forcing "
                                     "frequency --omega, in continuation order, with stability and "
                                     "bifurcations. " + _COMMON,
                         formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    pF.add_argument("--F0-range", type=finite_float, nargs=2, metavar=("LO", "HI"), required=True,
                    dest="F0_range", help="forcing amplitudes F0, LO < HI")
    _search_options(pF)
    add_model_options(pF, _FIELDS + ("omega",), required=("omega",), declared=True)
    add_output_options(pF, csv="every point", png="every branch (stable solid, unstable dashed, bifurcations "
                                                  "marked)", json_schema=_SCHEMA % "F0")
    add_limit_options(pF)
    pF.set_defaults(func=run_response, parameter="F0")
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
    add_model_options(pc, _FIELDS, declared=True)
    add_output_options(pc, csv="the critical force (one row)",
                       json_schema='{"F_critical", "omega", "amplitude", "type", "F_critical_multiple_scales"}')
    add_limit_options(pc)
    pc.set_defaults(func=run_critical)
    p.set_defaults(func=needs_subcommand, _parser=p)


def _bar():
    from qcar.progress import progress_bar

    return progress_bar(desc="continuation", unit=" points", leave=False)


def run_response(args):
    import math

    from qcar import validation as check
    from qcar.orbits.responses import force_response, frequency_response

    from qcar import limits
    from qcar.orbits.fourier import PERIOD_MULTIPLE

    csv, png = output_paths(args)
    density = check.integer_at_least("--density", args.density, 4)
    seeds = check.integer_at_least("--seeds", args.seeds, 0)
    simulate = check.integer_at_least("--simulate", args.simulate, 0)
    if args.parameter == "Omega":
        lo, hi = check.interval("--omega-range", *args.omega_range)
        if lo <= 0:
            from qcar.errors import InputError

            raise InputError(f"--omega-range must lie in Omega > 0, got [{lo:g}, {hi:g}]")
        model = model_from_args(args, Omega=lo)
        model.replace(Omega=hi)                     # both ends are coefficients Eq. (5) can have
        solve, key = frequency_response, "omega"
    else:
        lo, hi = check.interval("--F0-range", *args.F0_range)
        model = model_from_args(args, F0=lo)
        model.replace(F0=hi)
        solve, key = force_response, "F0"
    om_lo = lo if key == "omega" else model.Omega
    multiple = PERIOD_MULTIPLE[args.resonance]
    # the Floquet multipliers of every point: the longest period (the lowest Ω) with the model's delay
    fl_bytes, fl_minutes = limits.floquet_cost(multiple * 2 * math.pi / om_lo, model.tau, om_lo / multiple)
    nbytes, minutes = limits.response_cost(density, seeds, simulate, om_lo, model.tau, multiple)
    limits.check(f"a response at --density {density} --seeds {seeds} --simulate {simulate}"
                 + (f" (its orbits' Floquet multipliers at Omega = {om_lo:g}, tau = {model.tau:g})"
                    if fl_bytes > 1e9 or fl_minutes > 1 else ""), nbytes=nbytes, minutes=minutes)
    note(f"{args.resonance} {key}-response over [{lo:g}, {hi:g}]")
    bar = _bar()
    try:
        resp = solve(model, args.resonance, lo, hi, density=density, seeds=seeds, simulate=simulate,
                     progress=lambda bp: bar.update(1))
    finally:
        bar.close()
    pts = resp.points()
    cols = (key, "amplitude", "max_abs_y1", "stable", "floquet_max_abs", "bifurcation", "branch", "multiple",
            "residual")
    if csv is not None:
        from qcar.io import write_csv

        write_csv(csv, cols, pts)
    if png is not None:
        from qcar.figures import save_figure
        from qcar.figures.fig_orbits import response_figure

        save_figure(response_figure(resp), png)
    branches = [{"points": len(b.points), "closed": b.closed, "end": b.end} for b in resp.branches]
    note(f"{len(resp.branches)} branch(es), {len(pts)} points, seeds {resp.seeds}, "
         f"largest residual of Eq. (5) {resp.residual_max:.2g}")
    if args.json:
        print_json({"points": pts, "residual_max": resp.residual_max, "branches": branches})
        return 0
    say(f"{'branch':>6} {key:>12} {'amplitude':>14} {'max|y1|':>12} {'stable':>6} {'max|mu|':>10}  bifurcation")
    for q in pts:
        say(f"{q['branch']:6d} {q[key]:12.8g} {q['amplitude']:14.8g} {q['max_abs_y1']:12.6g} "
            f"{'yes' if q['stable'] else 'no':>6} {q['floquet_max_abs']:10.5g}  {q['bifurcation'] or ''}")
    say(f"largest residual of Eq. (5) between the nodes: {resp.residual_max:.3g}")
    return 0


def run_critical(args):
    from qcar import resonance as theory
    from qcar.errors import InputError
    from qcar.orbits.responses import critical_force

    from qcar import validation as check

    csv, _ = output_paths(args)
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
    if csv is not None:
        from qcar.io import write_csv

        write_csv(csv, tuple(out), [out])
    if args.json:
        print_json(out)
    else:
        say(f"F_critical = {c.F_critical:.12g}   ({c.type} at Omega = {c.omega:.10g}, amplitude {c.amplitude:.8g})")
        say(f"multiple scales: {'none' if ms is None else f'{ms:.10g}'}")
    return 0
