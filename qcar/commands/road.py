"""``qcar road``: the car on random ISO 8608 roads against speed: ride comfort (ISO 2631-1), travel, exceedance."""

from qcar.commands._common import (add_limit_options, add_output_options, coef_type, coefficients_given,
                                   finite_float, integer, note, output_paths, print_json, say)

DEFAULTS = {"class": "C", "speed": (10.0, 40.0, 7), "realisations": 20, "duration": 30.0, "seed": 0, "delays": 6}

CSV_COLUMNS = ("case", "speed_m_s", "a_w_rms_m_s2", "a_w_ci_lo", "a_w_ci_hi", "comfort_band", "accel_rms_m_s2",
               "travel_rms_m", "travel_ci_lo", "travel_ci_hi", "exceedance_fraction", "upcrossing_rate_per_s",
               "escaped_fraction", "linear_a_w_rms_m_s2", "linear_accel_rms_m_s2", "linear_travel_rms_m")


def register(sub):
    p = sub.add_parser(
        "road", help="the car on random ISO 8608 roads: ride comfort (ISO 2631-1), travel and exceedance vs speed",
        description="Drive the car over an ensemble of random road profiles of one ISO 8608 class (harmonic "
                    "superposition with random phases, seeded) at each speed, every realisation one trajectory of "
                    "one batch of the integrator (qcar.road), and print against speed: the ISO 2631-1 W_k-weighted "
                    "RMS body acceleration with its comfort band, the RMS suspension travel, the fraction of time "
                    "and the rate at which |y| exceeds the travel limit, the escaped fraction, each with a 95% "
                    "Student-t interval over the realisations, beside the linear theory's frequency-domain values. "
                    "Without --vehicle: the paper's car (Section 2's SI values, the controller of Figs. 8-9 with "
                    "the figures' feedback sign -1). Every output is in SI units (m, s, m/s, m/s^2; delays in ms). "
                    "See docs/road.md.")
    p.add_argument("--vehicle", metavar="FILE", default=None,
                   help="a vehicle file (TOML, SI units: qcar.vehicle; default: the paper's car)")
    p.add_argument("--model", metavar="FILE", default=None,
                   help="a model file (TOML: qcar.models, docs/models.md) instead of a car: its terms, with y in m "
                        "and the model's time t = omega T (give --omega-n)")
    p.add_argument("--coef", metavar="NAME=VALUE", type=coef_type, action="append", default=[],
                   help="with --model: set a coefficient of the model, its feedback (b1, b2, tau, feedback_sign) "
                        "(repeatable)")
    p.add_argument("--omega-n", type=finite_float, default=None, metavar="RAD_S",
                   help="with --model: the natural frequency omega (rad/s) that makes the model's time seconds")
    g = p.add_argument_group("road and ensemble")
    g.add_argument("--class", dest="road_class", default=DEFAULTS["class"], metavar="A-H",
                   help="the ISO 8608 road class (its geometric mean G_d(n0), n0 = 0.1 cycle/m)")
    g.add_argument("--gd-n0", type=finite_float, default=None, metavar="M3",
                   help="G_d(n0) in m^3 instead of a class (e.g. 256e-6 = class C)")
    g.add_argument("--waviness", type=finite_float, default=2.0, help="the waviness w of G_d(n) = G_d(n0)(n/n0)^-w")
    g.add_argument("--speed", type=finite_float, nargs=3, default=DEFAULTS["speed"], metavar=("LO", "HI", "N"),
                   help="N speeds from LO to HI, m/s")
    g.add_argument("--realisations", type=integer, default=DEFAULTS["realisations"],
                   help="road realisations per speed (at least 2: the interval needs them)")
    g.add_argument("--duration", type=finite_float, default=DEFAULTS["duration"],
                   help="seconds of road analysed per realisation (after a warm-up of ten decay times)")
    g.add_argument("--seed", type=integer, default=DEFAULTS["seed"],
                   help="seed of the random phases (the same seed gives the same bytes)")
    g.add_argument("--travel", type=finite_float, default=None, metavar="M",
                   help="the travel limit |y| in m (default: the vehicle file's [limits] travel, else 0.1 m)")
    c = p.add_argument_group("controller")
    c.add_argument("--no-control", action="store_true", help="drop the car's controller (the passive car)")
    c.add_argument("--compare-control", action="store_true",
                   help="the passive car beside the controlled one at every speed, and comfort against the "
                        "controller's delay at the middle speed (to 1.25 x the delay margin)")
    c.add_argument("--delays", type=integer, default=DEFAULTS["delays"],
                   help="with --compare-control: how many delays the delay scan takes")
    add_output_options(p, csv="one row per case and speed", png="comfort and travel against speed",
                       json_schema='{"road": {"class", "Gd_n0_m3", "waviness"}, "realisations", "duration_s", '
                                   '"speeds": [{"speed_m_s", "a_w_rms_m_s2", "a_w_rms_ci", "comfort_band", '
                                   '"accel_rms_m_s2", "travel_rms_m", "travel_rms_ci", "exceedance_fraction", '
                                   '"escaped_fraction", "linear": {"accel_rms_m_s2", "travel_rms_m"}}], ...}')
    add_limit_options(p)
    p.set_defaults(func=run, _inputs=("vehicle", "model"))


def _road(args):
    from qcar import road
    from qcar.errors import InputError

    if args.gd_n0 is not None:
        if args.road_class != DEFAULTS["class"]:
            raise InputError("give --class or --gd-n0, not both")
        from qcar import validation as check

        return road.Road(Gd_n0=check.positive("--gd-n0", args.gd_n0), waviness=args.waviness)
    return road.iso8608(args.road_class, waviness=args.waviness)


def run(args):
    import math

    from qcar import validation as check
    from qcar.errors import InputError
    from qcar.studies import road as study

    if args.no_control and args.compare_control:
        raise InputError("--no-control and --compare-control contradict each other; give one")
    rd = _road(args)
    lo, hi, n = args.speed
    if n != int(n):
        raise InputError(f"--speed N must be a whole number of speeds, got {n:g}")
    speeds = study.speeds_of(lo, hi, int(n))
    realisations = check.integer_at_least("--realisations", args.realisations, 2)
    duration = check.positive("--duration", args.duration)
    seed = check.integer_at_least("--seed", args.seed, 0)
    delays = check.integer_at_least("--delays", args.delays, 2)
    car = _car(args, study, check)
    if args.compare_control and not car.controlled:
        raise InputError(f"--compare-control needs a car with a controller; {car.source} has no [control]")
    csv, png = output_paths(args)
    cars = [car] + ([car.passive()] if args.compare_control else [])
    mid = float(speeds[len(speeds) // 2])
    # the whole request costed before any of it runs: every case at every speed, and the delay scan
    what = (f"{len(cars)} car{'s' if len(cars) > 1 else ''} x {speeds.size} speeds x {realisations} realisations "
            f"of {duration:g} s" + (f", and {delays} delays at {mid:g} m/s" if args.compare_control else ""))
    import numpy as np

    scan_cars = []
    if args.compare_control:
        from qcar.stability import delay_margin

        dm = delay_margin(car.model)
        top = 1.25 * dm.margin / car.omega if dm.margin else 3.0 * max(car.delay_s, 1e-3)
        scan_cars = [car.with_delay(top)] * delays       # the longest delay's step bounds every one's
    from qcar.studies.road import request_cost
    from qcar import limits

    b1, m1 = request_cost(cars, rd, speeds, realisations, duration)
    b2, m2 = request_cost(scan_cars, rd, np.array([mid]), realisations, duration) if scan_cars else (0.0, 0.0)
    limits.check(what, nbytes=max(b1, b2), minutes=m1 + m2)
    bar = _bar(realisations * (speeds.size * len(cars) + len(scan_cars)))
    try:
        upd = bar.update
        out = {"car": car.to_json(), "road": {k: v for k, v in rd.to_json().items() if k != "band_cycles_per_m"},
               "realisations": realisations, "duration_s": duration, "seed": seed,
               "speeds": study.speed_sweep(car, rd, speeds, realisations=realisations, duration=duration,
                                           seed=seed, progress=upd)}
        if args.compare_control:
            out["passive"] = {"speeds": study.speed_sweep(car.passive(), rd, speeds, realisations=realisations,
                                                          duration=duration, seed=seed, progress=upd)}
            out["delay"] = study.delay_scan(car, rd, mid, points=delays, realisations=realisations,
                                            duration=duration, seed=seed, progress=upd)
    finally:
        bar.close()
    if csv is not None:
        from qcar.io import write_csv

        write_csv(csv, CSV_COLUMNS, _rows(out))
    if png is not None:
        from qcar.figures import save_figure
        from qcar.figures.road import speed_figure

        save_figure(speed_figure(out), png)
    if args.json:
        print_json(out)
        return 0
    _text(out, math)
    return 0


def _car(args, study, check):
    """The car of --vehicle, of --model with --omega-n, or the paper's; without its controller for --no-control."""
    from dataclasses import replace

    from qcar.commands._common import vehicle_of
    from qcar.errors import InputError

    if args.model is None:
        if args.coef or args.omega_n is not None:
            raise InputError("--coef and --omega-n go with --model FILE (a vehicle file gives its own)")
        vehicle = vehicle_of(args) if args.vehicle is not None else None
        car = study.car_of(vehicle, control=not args.no_control)
    else:
        if args.vehicle is not None:
            raise InputError("--model and --vehicle cannot be combined: a vehicle file maps a car onto Eq. (5); give "
                             "one of them")
        if args.omega_n is None:
            raise InputError("--model needs --omega-n RAD_S, the natural frequency that makes its time seconds")
        from qcar.models import load

        omega = check.positive("--omega-n", args.omega_n)
        car = study.car_of_declared(load(args.model, **coefficients_given(args)), omega)
        if args.no_control:
            car = car.passive()
    if args.travel is not None:
        car = replace(car, travel=check.positive("--travel", args.travel), travel_rule="--travel")
    return car


def _bar(total):
    from qcar.progress import progress_bar

    return progress_bar(total=total, unit="realisation", desc="road", leave=False)


def _rows(out):
    cases = [("controlled" if out["car"]["controlled"] else "passive", out["speeds"])]
    if "passive" in out:
        cases.append(("passive", out["passive"]["speeds"]))
    rows = []
    for case, speeds in cases:
        for s in speeds:
            lin = s["linear"] or {}
            rows.append([case, s["speed_m_s"], s["a_w_rms_m_s2"], *s["a_w_rms_ci"], s["comfort_band"],
                         s["accel_rms_m_s2"], s["travel_rms_m"], *s["travel_rms_ci"], s["exceedance_fraction"],
                         s["upcrossing_rate_per_s"], s["escaped_fraction"], lin.get("a_w_rms_m_s2"),
                         lin.get("accel_rms_m_s2"), lin.get("travel_rms_m")])
    return rows


def _fmt(x, spec=".3g", scale=1.0):
    import math

    return "-" if x is None or not math.isfinite(x) else format(x * scale, spec)


def _table(speeds, travel):
    say(f"{'speed':>7} {'a_w (m/s^2)':>12} {'95% CI':>17} {'comfort (ISO 2631-1)':<24} {'travel RMS':>10} "
        f"{'> ' + _fmt(travel, '.3g', 1e3) + ' mm':>10} {'escaped':>8} {'linear a_w':>10} {'linear travel':>13}")
    for s in speeds:
        lin = s["linear"] or {}
        ci = f"[{_fmt(s['a_w_rms_ci'][0])}, {_fmt(s['a_w_rms_ci'][1])}]"
        say(f"{s['speed_m_s']:>5.3g} m/s {_fmt(s['a_w_rms_m_s2']):>10} {ci:>17} {s['comfort_band'] or '-':<24} "
            f"{_fmt(s['travel_rms_m'], '.3g', 1e3) + ' mm':>10} {_fmt(s['exceedance_fraction'], '.1%'):>10} "
            f"{_fmt(s['escaped_fraction'], '.0%'):>8} {_fmt(lin.get('a_w_rms_m_s2')):>10} "
            f"{_fmt(lin.get('travel_rms_m'), '.3g', 1e3) + ' mm' if lin else '-':>13}")


def _text(out, math):
    car, rd = out["car"], out["road"]
    name = f"class {rd['class']}" if rd["class"] else f"G_d(n0) = {rd['Gd_n0_m3']:.3g} m^3"
    note(f"car: {car['source']}")
    say(f"ISO 8608 {name} road (G_d(n0) = {rd['Gd_n0_m3']:.3g} m^3, w = {rd['waviness']:g}), "
        f"{out['realisations']} realisations x {out['duration_s']:g} s, seed {out['seed']}; travel limit "
        f"{car['travel_limit_m'] * 1e3:.3g} mm ({car['travel_rule']})")
    say("controlled" if car["controlled"] else "passive (no controller)")
    _table(out["speeds"], car["travel_limit_m"])
    if "passive" in out:
        say("passive (no controller)")
        _table(out["passive"]["speeds"], car["travel_limit_m"])
        d = out["delay"]
        say(f"against the controller's delay at {d['speed_m_s']:.3g} m/s (the car's: {d['delay_ms']:.3g} ms; "
            + ("no delay destabilises it" if d["margin_ms"] is None else
               f"the delay margin: {d['margin_ms']:.3g} ms") + "):")
        for row in d["points"]:
            say(f"  {row['delay_ms']:7.3g} ms  a_w = {_fmt(row['a_w_rms_m_s2'])} m/s^2  linear "
                f"{_fmt(row['linear_a_w_rms_m_s2'])}  escaped {_fmt(row['escaped_fraction'], '.0%')}"
                + ("" if row["stable"] else "  (beyond the delay margin: unstable)"))
        if d["a_w_per_ms"] is not None:
            say(f"each ms of delay changes a_w by {d['a_w_per_ms']:+.3g} m/s^2 at the car's delay (linear theory)")
