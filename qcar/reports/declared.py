"""The report of a declared model (``qcar report --model FILE``): report.md, figures and tables.

Everything it says comes from :class:`qcar.studies.declared.DeclaredStudy` (the verdicts included);
this module only lays them out.
"""

from __future__ import annotations

from pathlib import Path

from qcar.io import write_csv, write_text
from qcar.studies.declared import LYAPUNOV_START


def draw(res, out: Path) -> dict:
    """The figures of the report; ``{key: file name}``."""
    from qcar.figures import results, save_figure

    files = {}
    save_figure(results.roots(res.roots, res.model), out / "roots.png")
    files["roots"] = "roots.png"
    if res.response is not None:
        fig = results.frequency_response(res.response, res.model, method=res.method)
        ax = fig.axes[0]
        for c in res.checks:
            ax.plot([c["sigma"]], [c["simulated"]], "o", color="C3", ms=5,
                    label="simulated from rest" if c is res.checks[0] else None)
        ax.legend(fontsize=7)
        save_figure(fig, out / "primary_resonance.png")
        files["resonance"] = "primary_resonance.png"
    for kind, fr in res.hard.items():
        save_figure(results.frequency_response(fr, res.model, method=res.method), out / f"{kind}_resonance.png")
        files[kind] = f"{kind}_resonance.png"
    if res.chart is not None and res.hopf is not None:
        from qcar.figures.fig_stability import draw_criticality

        save_figure(draw_criticality(res.hopf, res.chart), out / "stability_chart.png")
        files["chart"] = "stability_chart.png"
    if res.basin is not None:
        from qcar import basins
        from qcar.figures.fig_basins import draw_basin

        save_figure(draw_basin(res.basin, basins.basin_measures(res.basin.safe, res.basin.window),
                               title=f"safe basin of {res.model.spec.name}"), out / "basin.png")
        files["basin"] = "basin.png"
    return files


def markdown(res, files: dict) -> str:
    m = res.model
    lines = [f"# Report: {m.spec.name}", "",
             "Written by `qcar report --model`, for a declared model (docs/models.md).", "", "## Summary", ""]
    lines.append(f"- y = 0 is linearly **{'stable' if res.stable else 'unstable'}** at these gains and delay "
                 f"(margin −max Re μ = {res.margin:.4g}).")
    if res.response is not None:
        from qcar.studies.declared import AGREEMENT

        good = ", ".join(f"{c['sigma']:g}" for c in res.checks if c["agrees"]) or "none"
        bad = ", ".join(f"{c['sigma']:g}" for c in res.checks if not c["agrees"])
        lines.append(f"- primary resonance by {res.method}: within {AGREEMENT:.0%} of the simulation from "
                     f"rest at σ = {good}" + (f"; it **differs** at σ = {bad}" if bad else "") + ".")
    else:
        lines.append(f"- primary resonance: {res.response_reason}.")
    if res.basin is not None:
        lines.append(f"- safe basin: {100 * res.safe_fraction:.1f} % of the window stays within "
                     f"|y1| <= {res.basin.escape:g}.")
    else:
        lines.append(f"- safe basin: {res.basin_reason}.")
    if res.chart is not None:
        shares = ", ".join(f"{100 * x:.0f} % {k}" for k, x in res.hopf_shares.items()) or "no Hopf curve in the box"
        lines.append(f"- stability chart at τ = {res.chart.tau:g}: stable area {res.chart.stable_area:.4g} in "
                     f"(b1, b2); the cycles born on its Hopf curves (F0 = 0): {shares} of the curves' points.")
    if res.melnikov is not None:
        lines.append(f"- Melnikov threshold ({res.melnikov.structure}): F0c = {res.melnikov.F0c:.6g} at "
                     f"Ω = {m.Omega:g} (F0 = {m.F0:g}).")
    else:
        lines.append(f"- Melnikov threshold: not applicable: {res.melnikov_reason}.")
    if res.lyapunov is not None:
        lo, hi = res.lyapunov.ci[0]
        lines.append(f"- largest Lyapunov exponent from (y1, y2) = {tuple(float(v) for v in LYAPUNOV_START)}: "
                     f"{float(res.lyapunov.exponent[0]):.4g} (95 % interval [{lo:.4g}, {hi:.4g}]): **{res.motion}**.")
    for w in res.warnings():
        lines.append(f"- **warning:** {w}")
    lines += ["", "## The model", "", "| coefficient | monomial | value |", "|---|---|---|"]
    for row in m.spec.tables["TERMS"]:
        lines.append(f"| `{row['coefficient']}` | `{row['monomial'].replace('|', chr(92) + '|')}` | "
                     f"{getattr(m, row['coefficient']):g} |")
    lines += ["", f"Feedback and forcing: b1 = {m.b1:g}, b2 = {m.b2:g}, τ = {m.tau:g}, sign {m.feedback_sign:+d}, "
              f"F0 = {m.F0:g}.", "", "## Linear stability", "",
              "The rightmost roots of the model's characteristic equation det(μI − A0 − A1 e^(−μτ)) "
              "(its field linearised at y = 0):", "", "| Re μ | Im μ |", "|---|---|"]
    lines += [f"| {z.real:.8g} | {z.imag:.8g} |" for z in res.roots.roots]
    lines += ["", f"![roots]({files['roots']})", ""]
    if res.response is not None:
        how = ("First-order averaging at Ω = 1 + σ" if res.order == 1 else
               "Second-order multiple scales at Ω = 1 + σ (`qcar report --order 2`; ordering "
               + ", ".join(f"{k} ε^{p}" for k, p in res.ordering.items()) + ")")
        lines += ["## Primary resonance", "", how + "; the red dots are the amplitude of "
                  "the simulated motion (qcar.dde) from rest after the transient.", "",
                  "| σ | simulated r | averaged r (nearest stable) | agrees |", "|---|---|---|---|"]
        lines += [f"| {c['sigma']:g} | {c['simulated']:.6g} | {c['averaged']:.6g} | {'yes' if c['agrees'] else 'no'} |"
                  for c in res.checks]
        lines += ["", f"![primary resonance]({files['resonance']})", "",
                  "Every point of the curve: `primary_resonance.csv`.", ""]
    for kind, what in (("superharmonic", "3Ω = 1 + σ"), ("subharmonic", "Ω = 3 + σ")):
        if kind in res.hard:
            how = (f"First-order averaging over the two-frequency motion (hard forcing, {what})" if res.order == 1
                   else f"Second-order multiple scales (hard forcing, {what}; `qcar report --order 2`, ordering "
                   + ", ".join(f"{k} ε^{p}" for k, p in res.hard_orderings[kind].items()) + ")")
            lines += [f"## {kind.capitalize()} resonance", "", f"{how}; every point: `{kind}_resonance.csv`.", "",
                      f"![{kind} resonance]({files[kind]})", ""]
        else:
            lines += [f"## {kind.capitalize()} resonance", "", f"Not derived: {res.hard_reasons[kind]}.", ""]
    if "chart" in files:
        lines += ["## Stability chart and Hopf criticality", "",
                  f"The D-subdivision chart of the linearisation at τ = {res.chart.tau:g}, its Hopf curves coloured by "
                  "the criticality of the cycle born there without forcing (the normal form "
                  f"{res.hopf.to_json().get('normal_form')}).", "", f"![stability chart]({files['chart']})", ""]
    if res.basin is not None:
        lines += ["## Safe basin", "", f"![basin]({files['basin']})", ""]
    if res.not_applicable:
        lines += ["## Not applicable to a declared model yet", ""]
        lines += [f"- {name}: {why}." for name, why in res.not_applicable.items()]
    return "\n".join(lines) + "\n"


def write(res, out: Path) -> Path:
    """Figures, primary_resonance.csv (if any) and report.md into ``out``; returns report.md's path."""
    out = Path(out)
    files = draw(res, out)
    if res.response is not None:
        write_csv(out / "primary_resonance.csv", ("sigma", "r", "stable"), res.response.points())
    for kind, fr in res.hard.items():
        write_csv(out / f"{kind}_resonance.csv", ("sigma", "r", "stable"), fr.points())
    return write_text(out / "report.md", markdown(res, files))
