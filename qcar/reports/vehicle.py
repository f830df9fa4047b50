"""The report of one vehicle (``qcar report --vehicle FILE --out DIR``): a summary first, then each analysis.

Reads :func:`qcar.studies.vehicle.study`; writes ``report.md``, ``report.json``
and its figures into the output directory.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from qcar.io import write_csv, write_text
from qcar.studies import vehicle as study


def _mm(x) -> str:
    return "–" if x is None or not math.isfinite(x) else f"{1e3 * x:.3g} mm"


def _hz(x) -> str:
    return "–" if x is None or not math.isfinite(x) else f"{x:.3g} Hz"


def _settles(sim) -> str:
    """How the car driven by its road settles, in words: about its mean position and how far either side."""
    if sim["escaped"]:
        return "leaves the escape radius"
    lo, hi, mean, half = sim["steady_min_m"], sim["steady_max_m"], sim["steady_offset_m"], sim["steady_half_range_m"]
    if sim["about_offset"]:
        return (f"settles about an offset of {_mm(mean)}, oscillating ±{_mm(half)} ({_mm(lo)} to {_mm(hi)}; "
                f"|y| at most {_mm(sim['steady_amplitude_m'])})")
    return f"settles at an amplitude of {_mm(sim['steady_amplitude_m'])} (|y| at most)"


def not_drawn(res, name: str) -> str:
    """Why the car's figure ``name`` is not drawn (:func:`draw` leaves it out): the study's reason."""
    return {"basin": "no road input in the vehicle file: no forced basin",
            "time": "no road input in the vehicle file",
            "threshold": res.melnikov.get("reason") or "no Melnikov threshold",
            "delay_margin": "no controller in the vehicle file",
            "road": "the road section was not run"}.get(name, "")


def draw(res, out: Path, only=None) -> dict:
    """The report's figures into ``out`` (``only``: the names to draw, default all); returns {name: file name}.

    Names: chart, roots, response, basin, time, threshold, delay_margin; a figure that does not apply to the car
    (:func:`not_drawn`) is left out."""
    from qcar.figures import results, save_figure
    from qcar.figures.fig_basins import draw_basin
    from qcar.figures.fig_stability import draw_charts

    want = set(only) if only is not None else None

    def wanted(name):
        return want is None or name in want

    files = {}
    m, v = res.model, res.vehicle
    car = results.car_name(v)
    if wanted("chart"):
        fig = draw_charts([res.chart], title=f"{car}: stability chart at τ = {m.tau:.3g} (delay "
                                             f"{1000 * (v.delay or 0):.4g} ms); the star is the car", mark=(m.b1, m.b2))
        files["chart"] = save_figure(fig, out / "stability_chart.png").name
    if wanted("roots"):
        files["roots"] = save_figure(results.roots(res.roots, m, title=f"{car}: rightmost roots of Eq. (9)"),
                                     out / "roots.png").name
    if wanted("response"):
        files["response"] = save_figure(results.vehicle_response(res.response, v, res.simulation or None,
                                                                 res.exact or None),
                                        out / "primary_resonance.png").name
    if res.basin is not None and wanted("basin"):
        fig = draw_basin(res.basin, res.basin_measures, title=f"{car}: safe basin at the road input, escape |y| > "
                                                              f"{1e3 * res.escape_m:.3g} mm (initial y, ẏ/ω in m)")
        files["basin"] = save_figure(fig, out / "safe_basin.png").name
    if res.simulation and wanted("time"):
        files["time"] = save_figure(results.road_time_series(res.simulation, v, res.travel),
                                    out / "road_response.png").name
    if res.threshold_curve and wanted("threshold"):
        files["threshold"] = save_figure(results.threshold_against_frequency(res.threshold_curve, v),
                                         out / "melnikov_threshold.png").name
    if res.road and wanted("road"):
        from qcar.figures.road import section_figure

        files["road"] = save_figure(section_figure(res.road), out / "road.png").name
    if res.delay is not None and wanted("delay_margin"):
        files["delay_margin"] = save_figure(results.delay_margin_figure(res.delay, m, scale=v.omega,
                                                                        title=f"{car}: delay margin"),
                                            out / "delay_margin.png").name
    return files


def markdown(res, files: dict) -> str:
    """report.md for one car."""
    v, m = res.vehicle, res.model
    d = v.dimensionless()
    mu = res.roots.roots[0]
    stable = res.stable
    mel = res.melnikov
    resp = res.response
    eq = res.equilibrium
    summary = [
        f"- **Linear stability**: the equilibrium y = 0 is **{'stable' if stable else 'unstable'}** under the feedback "
        f"(rightmost root μ = {mu.real:.4g} {mu.imag:+.4g}i; margin {res.margin:.3g}, i.e. "
        f"perturbations {'decay' if stable else 'grow'} like e^({res.growth_rate_per_s:.3g} t/s)).",
    ]
    if eq and not eq["origin_stable"]:
        summary.append(f"- **Rest position**: {eq['statement'][0].upper()}{eq['statement'][1:]} "
                       "(qcar.stability.equilibria).")
    if res.delay is not None:
        windows = ", ".join(f"{lo:.4g}–{hi:.4g} ms" for lo, hi in res.stable_delay_windows_ms)
        if res.delay_margin_ms is None:
            line = "no delay destabilises the car at these gains"
        elif res.delay_margin_ms == 0:
            line = "the car is unstable at these gains even without delay"
        else:
            line = (f"the car stays stable at these gains for controller delays up to **{res.delay_margin_ms:.4g} ms** "
                    f"(its delay is {1000 * v.delay:.4g} ms)")
        summary.append(f"- **Delay margin**: {line}" + (f"; stable delay windows: {windows}" if windows else "")
                       + " (qcar.stability.delay_margin).")
    if mel["applicable"]:
        summary.append(f"- **Horseshoe chaos (Melnikov)**: possible above a road amplitude of "
                       f"**{_mm(mel['road_amplitude_m'])}** at this road frequency"
                       + (f"; the road's {_mm(res.road_amplitude_m)} is {'above' if mel.get('horseshoes_possible') else 'below'}"
                          " it" if v.has_road else "")
                       + ("" if mel["first_order_valid"] else
                          f" — **warning**: {study.melnikov_warning(mel['largest_coefficient'])}")
                       + ".")
    else:
        summary.append("- **Horseshoe chaos (Melnikov)**: not applicable — this car has a hardening spring (λ ≥ 0), "
                       "so there are no saddles and no heteroclinic cycle to break.")
    if res.basin is not None:
        summary.append(f"- **Safe basin** at the road input: {res.basin_measures['safe_fraction']:.1%} of the initial "
                       f"states within ±{_mm(res.escape_m)} stay within the escape radius: {res.escape_rule}.")
    lo_hz, hi_hz = resp["frequency_range_hz"]
    span = f"{_hz(lo_hz)}–{_hz(hi_hz)}"
    offset = bool(eq) and not eq["origin_stable"]
    mms = ("multiple scales, an expansion about y = 0 (unstable here), does not describe this car" if offset else
           f"multiple scales: peak {_mm(resp['peak_amplitude_m'])} at {_hz(resp['peak_frequency_hz'])}"
           + (f" (at the end of the range analysed, {span}: its curve still rises there)"
              if resp["peak_at_range_end"] else "")
           + ("" if resp["mms_valid"] else
              f" — **warning**: first-order theory is outside its range here (scaled coefficient "
              f"{resp['largest_coefficient'][0]} = {resp['largest_coefficient'][1]:.3g} > {study.SMALL:g}); "
              "take these amplitudes as indicative only"))
    about = "" if res.response_offset_m is None else f" about an offset of {_mm(res.response_offset_m)}"
    if res.exact:       # the curve to trust first: Eq. (5)'s own periodic orbits
        head = (f"- **Primary resonance**: the periodic orbits of Eq. (5) itself peak at "
                f"**{_mm(res.exact['peak_amplitude_m'])}**{about} at {_hz(res.exact['peak_frequency_hz'])} "
                f"(Ω harmonic; continuation over "
                f"{span}, stable by Floquet"
                + ("; **at the end of that range**: the response may rise beyond it" if res.exact["peak_at_range_end"]
                   else "") + f"); {mms}")
    else:
        head = f"- **Primary resonance**: {mms}"
    summary.append(head + (f"; the car driven by its road (Eq. (5) integrated) {_settles(res.simulation)}"
                           if res.simulation else "") + ".")
    tr = res.travel
    if tr["max_response_m"] is not None or tr["max_response_at_road_frequency_m"] is not None:
        used = ", ".join(x for x in (
            (f"{_mm(tr['max_response_at_road_frequency_m'])} at the road's frequency"
             if tr["max_response_at_road_frequency_m"] is not None else ""),
            (f"{_mm(tr['max_response_m'])} at most over {span} (stable periodic orbits)"
             if tr["max_response_m"] is not None else "")) if x)
        limit = (f"against the suspension travel of {_mm(tr['limit_m'])} ([limits] travel): "
                 + ("**exceeded**" if tr["exceeded"] else f"{tr['fraction_used']:.0%} of it used")
                 if tr["limit_m"] is not None else "no [limits] travel in the vehicle file to judge it against")
        summary.append(f"- **Travel**: the steady |y| reaches {used}; {limit}.")
    if res.road:
        summary.append(f"- **On real roads**: {res.road['summary'][0].upper()}{res.road['summary'][1:]} "
                       "(section below).")
    warnings = res.warnings
    if warnings:
        summary.append(f"- **Warnings** ({len(warnings)}): " + " ".join(f"({i}) {w}." for i, w in
                                                                       enumerate(warnings, 1)))
    lines = [f"# Vehicle report: {v.source}", "", "## Summary", ""] + summary + [""]

    lines += ["## The car and its model", "",
              "Time is dimensionless in the model (t = ωT, τ = ω·delay, Ω = Ω0/ω); the displacement y = x − x0 stays "
              "in metres, so amplitudes are metres in the model too.", "",
              "| physical | | dimensionless | |", "|---|---|---|---|"]
    phys = v.physical()
    dims = [("ω", f"{d['omega']:.6g} rad/s"), ("λ", f"{d['lam']:.6g}"), ("α", f"{d['alpha']:.6g}"),
            ("β", f"{d['beta']:.6g}"), ("b1", f"{d['b1']:.6g}"), ("b2", f"{d['b2']:.6g}"), ("τ", f"{d['tau']:.6g}"),
            ("Ω", "–" if d["Omega"] is None else f"{d['Omega']:.6g}"), ("F0", f"{d['F0']:.6g} m"),
            ("feedback sign", f"{m.feedback_sign:+d}")]
    prows = [(k, f"{x['value']:.6g} {x['unit']}") for k, x in phys.items()]
    for i in range(max(len(prows), len(dims))):
        a = prows[i] if i < len(prows) else ("", "")
        b = dims[i] if i < len(dims) else ("", "")
        lines.append(f"| {a[0]} | {a[1]} | {b[0]} | {b[1]} |")
    lines.append("")

    lines += ["## Linear stability (Section 3)", "",
              "Rightmost roots of the characteristic equation (9) at the car's gains and delay "
              "(in 1/s: multiply by ω):", "", "| Re μ | Im μ | residual | Re μ·ω (1/s) | Im μ·ω/2π (Hz) |",
              "|---|---|---|---|---|"]
    for re, im, e, re_si, hz in res.roots_si:
        lines.append(f"| {re:.6g} | {im:.6g} | {e:.1e} | {re_si:.4g} | {hz:.4g} |")
    ch = res.chart
    lines += ["", f"![stability chart]({files['chart']})", "",
              f"*The stability chart at the car's delay τ = {m.tau:.3g}: shaded, the gains (b1, b2) for which the "
              f"equilibrium is stable (argument-principle counts, {ch.spectral_check['agree']} of "
              f"{ch.spectral_check['points']} spot checks against the spectral roots agree); the star is this car.*",
              "", f"![roots]({files['roots']})", ""]
    if "delay_margin" in files:
        lines += [f"![delay margin]({files['delay_margin']})", "",
                  "*The rightmost root's real part against the controller's delay at the car's gains (ms): stable "
                  "delay windows shaded, the stability switches marked (qcar.stability.delay_margin).*", ""]

    lines += ["## Melnikov threshold (Section 4)", ""]
    if mel["applicable"]:
        lines += [f"F0c = {mel['F0c']:.6g} (the F0 of Eq. (5)); since F0 = A Ω², the road amplitude at which the "
                  f"Melnikov function first has simple zeros is A_c = F0c/Ω² = **{_mm(mel['road_amplitude_m'])}**. "
                  "Above it the stable and unstable manifolds of the saddles may intersect transversally "
                  "(horseshoes, fractal basin boundaries). First-order theory in the damping, feedback and forcing.",
                  ""]
        if res.threshold_curve and "threshold" in files:
            c = res.threshold_curve
            low = min(c, key=lambda p: p["road_amplitude_m"])
            lines += [f"Against the road frequency (A_c(f) = F0c(Ω)/Ω², Ω = 2πf/ω, {len(c)} frequencies over "
                      f"{_hz(c[0]['frequency_hz'])}–{_hz(c[-1]['frequency_hz'])}): lowest "
                      f"{_mm(low['road_amplitude_m'])} at {_hz(low['frequency_hz'])}; "
                      f"{_mm(c[0]['road_amplitude_m'])} at {_hz(c[0]['frequency_hz'])}, "
                      f"{_mm(c[-1]['road_amplitude_m'])} at {_hz(c[-1]['frequency_hz'])} "
                      "(report.json: melnikov.threshold_curve). Beside it, what real roads give at the same "
                      f"frequencies: the one-third-octave amplitude of ISO 8608 roads at {study.REAL_ROAD_SPEED:g} m/s "
                      f"(at {_hz(low['frequency_hz'])}: "
                      + ", ".join(f"class {k} {_mm(a)}" for k, a in low["road_class_amplitudes_m"].items())
                      + ").", "",
                      f"![Melnikov threshold against frequency]({files['threshold']})", ""]
    else:
        lines += [f"Not applicable: {mel['reason']}.", ""]

    lines += ["## Safe basin (Section 4)", ""]
    if res.basin is not None:
        bm = res.basin_measures
        lines += [f"Initial states (y, ẏ/ω) on a {res.basin.grid}² grid over ±{_mm(res.escape_m)}, constant history, "
                  f"{res.basin.periods:g} road periods; a state is unsafe once |y| > {_mm(res.escape_m)} "
                  f"({res.escape_rule}). Safe fraction {bm['safe_fraction']:.3f}; box dimension of the boundary "
                  f"{bm['dimension_boundary']['value']:.3f}, 2 − α {bm['uncertainty_exponent']['dimension']:.3f} "
                  "(≈ 1 for a smooth boundary).", "", f"![safe basin]({files['basin']})", ""]
    else:
        lines += ["No road input in the vehicle file, so no forced basin.", ""]

    second = resp["order"] != 1
    lines += ["## Primary resonance (Section 5)", "",
              ("Multiple scales (first order) for the road input, F0 = A Ω² at each frequency; amplitudes in mm. "
               if not second else
               "Multiple scales to second order (`qcar report --order 2`; the delay exact, ordering "
               + ", ".join(f"{k} ε^{p}" for k, p in resp["ordering"].items()) + ") for the road input, F0 = A Ω² "
               "at each frequency; amplitudes in mm. ")
              + ("The scaled coefficients are small enough for first-order theory."
                 if resp["mms_valid"] else
                 "**The scaled coefficients are not small** ("
                 + ", ".join(f"{k} = {x:.3g}" for k, x in resp["coefficients"].items())
                 + f"; first-order theory assumes them ≲ {study.SMALL:g}): the curve is indicative; the periodic "
                 "orbits and the simulated amplitude beside it are Eq. (5) itself."), ""]
    ex = res.exact
    if ex:
        bif = ex["bifurcations"]
        lines += ["Beside it, without perturbation theory: every branch of periodic orbits of Eq. (5) over the same "
                  "frequencies, continued with F0 = A Ω² along it (Fourier collocation, the residual of Eq. (5) "
                  f"between the nodes at most {ex['residual_max']:.1e}), stable where its Floquet multipliers lie "
                  f"inside the unit circle. Stable peak **{_mm(ex['peak_amplitude_m'])}** at "
                  f"{_hz(ex['peak_frequency_hz'])}, against multiple scales' {_mm(resp['peak_amplitude_m'])} at "
                  f"{_hz(resp['peak_frequency_hz'])}; "
                  + ("bifurcations: " + "; ".join(f"{b['kind']} at {_hz(b['frequency_hz'])} "
                                                  f"({_mm(b['amplitude_m'])})" for b in bif) + "."
                     if bif else "no bifurcation in this range (one stable response at every frequency)."), ""]
    lines += [f"![primary resonance]({files['response']})", "",
              "*Amplitude of the Ω harmonic of y against the road frequency: multiple scales in black, the periodic "
              "orbits of Eq. (5) in blue; solid stable, dashed unstable.*", ""]
    if res.simulation:
        lines += [f"![road response]({files['time']})", "",
                  f"*Eq. (5) driven by the road from rest at {_hz(res.simulation['road_frequency_hz'])}: steady "
                  f"amplitude {_mm(res.simulation['steady_amplitude_m'])}.*", ""]
    if res.road:
        lines += _road_part(res.road, files)
    return "\n".join(lines) + "\n"


def _road_part(sec: dict, files: dict) -> list[str]:
    """The section "On real roads": per ISO 8608 class, comfort and travel against speed (docs/road.md)."""
    out = ["## On real roads (ISO 8608, ISO 2631-1)", "",
           f"The car on random road profiles of ISO 8608 classes {', '.join(sec['classes'])} (harmonics with random "
           f"phases; {sec['realisations']} realisations of {sec['duration_s']:g} s at each speed, seed "
           f"{sec['seed']}), judged by the W_k-weighted RMS body acceleration a_w of ISO 2631-1 and its comfort band, "
           "the RMS suspension travel and the share of time beyond the travel limit; `linear` is the same from the "
           "linearised DDE in the frequency domain (delay exact). `qcar road --vehicle FILE` for more "
           "(docs/road.md).", "",
           "| class | speed (m/s) | car | a_w (m/s²) | comfort (ISO 2631-1) | a_w linear | travel RMS | "
           "beyond the travel | escaped |", "|---|---|---|---|---|---|---|---|---|"]
    for name, entry in sec["classes"].items():
        for key in ("controlled", "passive"):
            for row in entry.get(key, []):
                lin = row.get("linear") or {}
                out.append(f"| {name} | {row['speed_m_s']:.3g} | {key} | {row['a_w_rms_m_s2']:.3g} | "
                           f"{row['comfort_band']} | "
                           + (f"{lin['a_w_rms_m_s2']:.3g}" if lin.get("a_w_rms_m_s2") is not None else "–")
                           + f" | {_mm(row['travel_rms_m'])} | {row['exceedance_fraction']:.1%} | "
                           f"{row['escaped_fraction']:.0%} |")
    out.append("")
    if "road" in files:
        out += [f"![on real roads]({files['road']})", ""]
    return out


def write(res, out: Path) -> Path:
    """Draw the figures, write the resonance table (primary_resonance.csv) and report.md into ``out``.

    Returns the path of report.md.
    """
    files = draw(res, Path(out))
    write_csv(Path(out) / "primary_resonance.csv", RESPONSE_COLUMNS, response_rows(res))
    return write_text(Path(out) / "report.md", markdown(res, files))


RESPONSE_COLUMNS = ("method", "branch", "frequency_hz", "amplitude_m", "stable")


def response_rows(res) -> list[dict]:
    """The primary-resonance points in physical units (primary_resonance.csv): multiple scales, then the orbits."""
    resp = res.response
    out = []
    for i, f in enumerate(resp["frequency_hz"]):
        for j in range(resp["r"].shape[1]):
            if np.isfinite(resp["r"][i, j]):
                out.append({"method": "multiple scales", "branch": j, "frequency_hz": float(f),
                            "amplitude_m": float(resp["r"][i, j]), "stable": bool(resp["stable"][i, j])})
    for j, br in enumerate((res.exact or {}).get("branches", [])):
        for f, a, st in zip(br["frequency_hz"], br["amplitude_m"], br["stable"]):
            out.append({"method": "periodic orbits", "branch": j, "frequency_hz": float(f), "amplitude_m": float(a),
                        "stable": bool(st)})
    return out
