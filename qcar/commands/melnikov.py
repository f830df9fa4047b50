"""``qcar melnikov``: the Melnikov integrals and the chaos threshold of Section 4 (Eqs. (13)-(14))."""

from __future__ import annotations

from qcar.commands._common import (add_model_options, add_output_options, car_of, finite_float, model_from_args,
                                   needs_subcommand, note, output_paths, print_json, say)


def register(sub):
    p = sub.add_parser("melnikov", help="Melnikov integrals D1, D2 and the critical forcing F0c (Section 4)",
                       description="Section 4 of Naik & Singru (2011): the Melnikov integrals D1(tau), D2(tau) "
                                   "of Eq. (13) and the forcing F0c above which horseshoe chaos is possible, "
                                   "re-derived and as printed in Eq. (14).")
    sub2 = p.add_subparsers(dest="melnikov_command", metavar="WHAT")
    pi = sub2.add_parser("integrals", help="D1(tau), D2(tau) to double precision",
                         description="D1 = int sech^2(t/sqrt2) tanh((t-tau)/sqrt2) dt, "
                                     "D2 = int sech^2(t/sqrt2) sech^2((t-tau)/sqrt2) dt (Table 1).")
    pi.add_argument("--tau", type=finite_float, nargs="+", required=True, help="delay(s) tau >= 0")
    add_output_options(pi, csv="the rows (tau, D1, D2)", png="D1 and D2 against tau",
                       json_schema='{"rows": [{"tau", "D1", "D2"}]}')
    pi.set_defaults(func=run_integrals)
    pt = sub2.add_parser("threshold", help="critical forcing F0c, re-derived and from the printed Eq. (14)",
                         description="F0c (the F0 of Eq. (5)) above which the Melnikov function has simple "
                                     "zeros; F0c_printed is the boundary of Eq. (14) as printed, |alpha f|. "
                                     "Needs lam < 0 (saddles and a heteroclinic cycle). With --model FILE, your own "
                                     "model: its conservative part (y'' + y and its terms in y alone) must have a "
                                     "saddle connection (a heteroclinic cycle or a homoclinic loop), along which "
                                     "the Melnikov integral of the rest (damping, feedback, forcing) is taken by "
                                     "quadrature; there is no printed boundary for it.")
    add_model_options(pt, ("lam", "alpha", "beta", "b1", "b2", "feedback_sign", "tau", "omega", "F0"), declared=True)
    add_output_options(pt, csv="the threshold (one row)", png="F0c against tau around the model's delay",
                       json_schema='{"F0c", "F0c_printed", "tau", "b1", "b2", "Omega", ...}')
    pt.set_defaults(func=run_threshold)
    p.set_defaults(func=needs_subcommand, _parser=p)


def run_integrals(args):
    import numpy as np

    from qcar.melnikov import melnikov_integrals

    csv, png = output_paths(args)
    d1, d2 = melnikov_integrals(args.tau)
    rows = [{"tau": float(t), "D1": float(a), "D2": float(b)}
            for t, a, b in zip(args.tau, np.atleast_1d(d1), np.atleast_1d(d2))]
    if csv is not None:
        from qcar.io import write_csv

        write_csv(csv, ("tau", "D1", "D2"), rows)
    if png is not None:
        from qcar.figures import results, save_figure

        save_figure(results.melnikov_integrals(args.tau, np.atleast_1d(d1), np.atleast_1d(d2)), png)
    if args.json:
        print_json({"rows": rows})
    else:
        say(f"{'tau':>10} {'D1':>24} {'D2':>24}")
        for r in rows:
            say(f"{r['tau']:10.6g} {r['D1']:24.17g} {r['D2']:24.17g}")
    return 0


def run_threshold(args):
    import numpy as np

    from qcar.melnikov import critical_forcing, critical_forcing_printed

    csv, png = output_paths(args)
    m = model_from_args(args)
    if m.declared:
        return _run_declared(args, m, csv, png)
    out = {
        "tau": m.tau, "b1": m.b1, "b2": m.b2, "Omega": m.Omega, "lam": m.lam, "alpha": m.alpha, "beta": m.beta,
        "feedback_sign": m.feedback_sign,
        "F0c": critical_forcing(m),
        "F0c_printed": critical_forcing_printed(m),
    }
    if m.F0:
        out["F0"] = m.F0
        out["horseshoes_possible"] = bool(abs(m.F0) > out["F0c"])
    car = car_of(args)
    if car is not None:        # the threshold as a road amplitude at the road's frequency (F0 = A Ω²), the car's units
        out.update(frequency_hz=car.hz(m.Omega), road_amplitude_m=car.road_amplitude(out["F0c"], m.Omega))
    if np.isfinite(out["F0c"]):      # first order in damping, feedback and forcing: say so where they are not small
        from qcar.studies.vehicle import first_order_validity, melnikov_coefficients, melnikov_warning

        valid = first_order_validity(melnikov_coefficients(m, out["F0c"]))
        if not valid["valid"]:
            note(f"warning: {melnikov_warning(valid['largest_coefficient'])}")
    if csv is not None:
        from qcar.io import write_csv

        write_csv(csv, tuple(out), [out])
    if png is not None:
        from qcar.figures import results, save_figure

        taus = np.linspace(0.0, max(1.0, 2.0 * m.tau), 201)
        save_figure(results.threshold_curve(taus, critical_forcing(m, tau=taus), critical_forcing_printed(m, tau=taus),
                                            m), png)
    if args.json:
        print_json(out)
    else:
        say(f"F0c         = {out['F0c']:.17g}   (re-derived Melnikov threshold, F0 of Eq. (5))")
        say(f"F0c_printed = {out['F0c_printed']:.17g}   (boundary of Eq. (14) as printed)")
        if m.F0:
            say(f"F0 = {m.F0:.6g} is {'above' if out['horseshoes_possible'] else 'below'} F0c: horseshoes "
                f"{'possible' if out['horseshoes_possible'] else 'excluded'} by the Melnikov criterion")
    return 0


def _run_declared(args, m, csv, png):
    """``qcar melnikov threshold --model FILE``: the paper's keys where they apply (F0c, the gains, τ, Ω, the
    model's coefficients, F0 and horseshoes_possible), and the structure and each orbit's integrals."""
    from qcar.errors import InputError
    from qcar.melnikov import declared_threshold

    if png is not None:
        raise InputError("--png draws F0c against tau from Eq. (14)'s closed form, which a --model has not; "
                         "sweep tau with qcar melnikov threshold --model ... --tau T instead")
    res = declared_threshold(m)
    out = {"model": m.spec.name, **m.as_dict(), "F0c": res.F0c, "structure": res.structure,
           "saddles": list(res.part.saddles),
           "orbits": [{"kind": o.connection.kind, "from": o.connection.source, "to": o.connection.target,
                       "I0": o.I0, "Ic": o.Ic, "Is": o.Is, "F0c": o.F0c} for o in res.orbits]}
    out.pop("F0")
    if m.F0:
        out["F0"] = m.F0
        out["horseshoes_possible"] = bool(abs(m.F0) > out["F0c"])
    car = car_of(args)
    if car is not None:        # the threshold as a road amplitude at the road's frequency (F0 = A Ω²), the car's units
        out.update(frequency_hz=car.hz(m.Omega), road_amplitude_m=car.road_amplitude(out["F0c"], m.Omega))
    if csv is not None:
        from qcar.io import write_csv

        row = {k: v for k, v in out.items() if k not in ("orbits", "saddles")}
        write_csv(csv, tuple(row), [row])
    if args.json:
        print_json(out)
    else:
        say(f"F0c = {out['F0c']:.17g}   (Melnikov threshold of {m.spec.name!r}: {res.structure}, "
            f"{len(res.orbits)} orbit{'s' if len(res.orbits) != 1 else ''} by quadrature)")
        if m.F0:
            say(f"F0 = {m.F0:.6g} is {'above' if out['horseshoes_possible'] else 'below'} F0c: horseshoes "
                f"{'possible' if out['horseshoes_possible'] else 'excluded'} by the Melnikov criterion")
    return 0
