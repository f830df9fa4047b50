"""Pictures of a user's own results (the ``--png`` of the commands): drawing only, from solver results.

Each function returns a matplotlib figure; the command saves it with
:func:`qcar.figures.save_figure`.  Axes carry the paper's symbols; a title says
which model the picture is of.
"""

from __future__ import annotations

import numpy as np

from qcar.figures import new_figure


def model_line(model) -> str:
    """One line naming a model's coefficients, for titles (a declared model: its name and its own terms too)."""
    if getattr(model, "declared", False):
        terms = ", ".join(f"{row['coefficient']} = {getattr(model, row['coefficient']):.4g} ({row['monomial']})"
                          for row in model.spec.tables["TERMS"])
        return (f"{model.spec.name}: {terms}, b1 = {model.b1:.4g}, b2 = {model.b2:.4g}, τ = {model.tau:.4g}, "
                f"F0 = {model.F0:.4g}, Ω = {model.Omega:.4g}, sign {model.feedback_sign:+d}")
    return (f"λ = {model.lam:.4g}, α = {model.alpha:.4g}, β = {model.beta:.4g}, b1 = {model.b1:.4g}, "
            f"b2 = {model.b2:.4g}, τ = {model.tau:.4g}, F0 = {model.F0:.4g}, Ω = {model.Omega:.4g}, "
            f"sign {model.feedback_sign:+d}")


def car_line(vehicle) -> str:
    """`` for the car of FILE`` (the vehicle file's name), for a title; empty without a car or its file."""
    if vehicle is None or not vehicle.source:
        return ""
    from pathlib import Path

    return f" for the car of {Path(vehicle.source).name}"


def trajectory(t, y1, y2, model, escaped_at=None, vehicle=None):
    """Time series y(t) and the phase plane (y, ẏ) of one simulated trajectory.

    ``vehicle``: a :class:`qcar.vehicle.Vehicle` whose units (s, mm, mm/s, by its maps) the axes are drawn in,
    the model time t = ω T on the top axis.
    """
    fig, (a, b) = new_figure(1, 2, figsize=(12.0, 4.4))
    if vehicle is None:
        x, u, w = t, y1, y2
    else:
        x, u, w = vehicle.seconds(t), vehicle.mm(y1), vehicle.mm_per_s(y2)
    a.plot(x, u, lw=0.9, color="C0")
    a.grid(alpha=0.3)
    b.plot(u, w, lw=0.7, color="C0")
    b.plot(u[:1], w[:1], "o", color="C2", ms=5, label="start")
    b.plot(u[-1:], w[-1:], "s", color="C3", ms=5, label="end" if escaped_at is None else "escape")
    b.grid(alpha=0.3)
    b.legend(fontsize=8)
    if vehicle is None:
        a.set_xlabel("$t$ (dimensionless, $t = \\omega T$)")
        a.set_ylabel("$y_1 = y$")
        b.set_xlabel("$y_1$")
        b.set_ylabel("$y_2 = \\dot y$")
        note = "" if escaped_at is None else f", escaped at t = {escaped_at:.4g}"
    else:
        a.set_xlabel("time T (s); top axis: model time $t = \\omega T$")
        a.set_ylabel("y (mm)")
        b.set_xlabel("y (mm)")
        b.set_ylabel("dy/dT (mm/s)")
        a.secondary_xaxis("top", functions=(vehicle.model_time, vehicle.seconds)).tick_params(labelsize=7)
        fig.subplots_adjust(top=0.84)       # the suptitle above the top axis's labels
        note = "" if escaped_at is None else f", escaped at T = {vehicle.seconds(escaped_at):.4g} s"
    what = "The declared model" if getattr(model, "declared", False) else "Eq. (5)"
    fig.suptitle(f"{what} from one initial state{car_line(vehicle)}{note}\n{model_line(model)}", fontsize=9)
    return fig


def frequency_response(fr, model, xlabel="σ", method=None):
    """Every branch r(σ) of a multiple-scales frequency response, stable solid, unstable dashed; ``method``, the
    title's name of the theory (default: first-order averaging for a declared model, else multiple scales)."""
    from qcar.figures.fig_resonance import draw_branches

    fig, ax = new_figure(figsize=(6.6, 4.6))
    draw_branches(ax, fr.sigma, fr.r, fr.stable, "black", f"{fr.kind} resonance")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("r")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    if method is None:
        method = "first-order averaging" if getattr(model, "declared", False) else "multiple scales"
    ax.set_title(f"{fr.kind} resonance by {method} (stable solid, unstable dashed)\n{model_line(model)}",
                 fontsize=8)
    return fig


def tau_response(tr, model):
    """Steady amplitudes against the delay at one detuning."""
    from qcar.figures.fig_resonance import draw_branches

    fig, ax = new_figure(figsize=(6.6, 4.6))
    draw_branches(ax, tr.tau, tr.r, tr.stable, "black", f"σ = {tr.sigma:g}")
    ax.set_xlabel("τ")
    ax.set_ylabel("r")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"{tr.kind} resonance against the delay (stable solid, unstable dashed)\n{model_line(model)}",
                 fontsize=8)
    return fig


def car_name(vehicle) -> str:
    """A car's name in figure titles: its vehicle file's name ("your car" without one)."""
    from pathlib import Path

    return Path(vehicle.source).name if vehicle.source else "your car"


def roots(res, model, title=None, vehicle=None):
    """The rightmost characteristic roots in the complex plane, with the imaginary axis (``title``: a first line,
    e.g. naming the car).

    ``vehicle``: a :class:`qcar.vehicle.Vehicle`; the car's units (Re μ in 1/s on top, Im μ in Hz on the right, by
    its maps) are then drawn beside the model's.
    """
    fig, ax = new_figure(figsize=(5.6, 4.8))
    z = np.asarray(res.roots)
    ax.axvline(0, color="0.5", lw=0.8)
    ax.plot(z.real, z.imag, "x", color="C3" if np.any(z.real > 0) else "C0", ms=8)
    ax.set_xlabel("Re μ")
    ax.set_ylabel("Im μ")
    ax.grid(alpha=0.3)
    if vehicle is not None:
        ax.set_xlabel("Re μ (model units)")
        ax.set_ylabel("Im μ (model units)")
        top = ax.secondary_xaxis("top", functions=(vehicle.per_s, lambda r: r / vehicle.per_s(1.0)))
        top.set_xlabel("growth rate (1/s, the car's units)", fontsize=8)
        right = ax.secondary_yaxis("right", functions=(vehicle.hz, vehicle.model_frequency))
        right.set_ylabel("frequency (Hz, the car's units)", fontsize=8)
        fig.subplots_adjust(top=0.8)
    verdict = "unstable" if np.any(z.real > 0) else "stable"
    if title:
        ax.set_title(f"{title}: the origin is {verdict}\nb1 = {model.b1:.4g}, b2 = {model.b2:.4g}, "
                     f"τ = {model.tau:.4g}, α = {model.alpha:.4g}, sign {model.feedback_sign:+d}", fontsize=8)
    elif getattr(model, "declared", False):
        ax.set_title(f"rightmost characteristic roots: the origin is {verdict}\n{model_line(model)}", fontsize=8)
    else:
        ax.set_title(f"rightmost roots of Eq. (9): the origin is {verdict}\n"
                     f"b1 = {model.b1:.4g}, b2 = {model.b2:.4g}, τ = {model.tau:.4g}, α = {model.alpha:.4g}, "
                     f"sign {model.feedback_sign:+d}", fontsize=8)
    return fig


def melnikov_integrals(taus, d1, d2):
    """D1(τ), D2(τ) of Eq. (13)."""
    fig, ax = new_figure(figsize=(6.4, 4.4))
    order = np.argsort(taus)
    ax.plot(np.asarray(taus)[order], np.asarray(d1)[order], "o-", label="$D_1(\\tau)$")
    ax.plot(np.asarray(taus)[order], np.asarray(d2)[order], "s-", label="$D_2(\\tau)$")
    ax.set_xlabel("τ")
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title("Melnikov integrals of Eq. (13)", fontsize=9)
    return fig


def threshold_curve(taus, f0c, f0c_printed, model):
    """F0c against τ around the model's delay (re-derived and Eq. (14) as printed), the model's point marked."""
    fig, ax = new_figure(figsize=(6.6, 4.6))
    ax.plot(taus, f0c, "-", color="C0", label="$F_{0c}$ re-derived")
    ax.plot(taus, f0c_printed, "--", color="C3", label="$F_{0c}$, Eq. (14) as printed")
    ax.axvline(model.tau, color="0.5", lw=0.8, ls=":")
    if model.F0:
        ax.axhline(abs(model.F0), color="C2", lw=0.8, ls=":", label=f"the model's $F_0$ = {abs(model.F0):.4g}")
    ax.set_xlabel("τ")
    ax.set_ylabel("$F_{0c}$")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"Melnikov threshold against the delay (horseshoes above the curve)\n{model_line(model)}",
                 fontsize=8)
    return fig


def vehicle_response(resp, vehicle, simulated=None, exact=None):
    """The primary resonance of a car for its road input: amplitude (mm) against frequency (Hz).

    ``exact``: the branches of periodic orbits of Eq. (5) (``qcar.studies.vehicle.exact_response``),
    drawn beside multiple scales, stable solid and unstable dashed.
    """
    from qcar.figures.fig_resonance import draw_branches

    fig, ax = new_figure(figsize=(6.8, 4.6))
    draw_branches(ax, resp["frequency_hz"], 1e3 * resp["r"], resp["stable"], "black",
                  "multiple scales (first order)")
    label = "Eq. (5): periodic orbits (continuation, Floquet)"
    for br in (exact or {}).get("branches", []):
        x, y, st = br["frequency_hz"], 1e3 * br["amplitude_m"], br["stable"]
        seg = st[:-1] & st[1:]             # a segment is solid when both its ends are stable
        start = 0
        for i in range(1, len(seg) + 1):   # runs of one style, one line each
            if i == len(seg) or seg[i] != seg[start]:
                solid = bool(seg[start])
                ax.plot(x[start:i + 1], y[start:i + 1], "-" if solid else "--", color="C0",
                        lw=2.2 if solid else 1.2, alpha=0.8, label=label if solid else None)
                label = None if solid else label
                start = i
    if simulated is not None and np.isfinite(simulated["steady_amplitude_m"]):
        ax.plot([simulated["road_frequency_hz"]], [1e3 * simulated["steady_amplitude_m"]], "o", color="C3",
                label="Eq. (5) simulated at the road frequency")
    ax.set_xlabel("road frequency (Hz)")
    ax.set_ylabel("response amplitude (mm)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    valid = "within" if resp["mms_valid"] else "OUTSIDE"
    name = car_name(vehicle)
    ax.set_title(f"{name}: primary resonance for the road input A = {1e3 * abs(vehicle.A or 0):.3g} mm\n"
                 f"(first-order theory {valid} its range: largest scaled coefficient "
                 f"{resp['largest_coefficient'][0]} = {resp['largest_coefficient'][1]:.3g})", fontsize=9)
    return fig


def road_time_series(sim, vehicle, travel=None):
    """The car driven by its road from rest: displacement (mm) against time (s), with the steady offset and the
    suspension travel (``travel``: the study's travel record, its ``limit_m`` drawn where the file gives one)."""
    fig, ax = new_figure(figsize=(7.2, 3.8))
    ax.plot(sim["t"] * sim["time_unit_s"], 1e3 * sim["y"], lw=0.8, label="y")
    if sim.get("about_offset"):
        ax.axhline(1e3 * sim["steady_offset_m"], color="C2", lw=1.0, ls="--",
                   label=f"steady offset {1e3 * sim['steady_offset_m']:.3g} mm")
    if travel and travel.get("limit_m") is not None:
        for sgn in (1, -1):
            ax.axhline(sgn * 1e3 * travel["limit_m"], color="C3", lw=1.0, ls=":",
                       label="suspension travel ([limits] travel)" if sgn > 0 else None)
    if ax.get_legend_handles_labels()[0][1:]:
        ax.legend(fontsize=8)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("relative displacement y (mm)")
    ax.grid(alpha=0.3)
    name = car_name(vehicle)
    ax.set_title(f"{name}: driven by the road from rest ({sim['road_frequency_hz']:.3g} Hz); steady |y| at most "
                 f"{1e3 * sim['steady_amplitude_m']:.3g} mm" + (" — escaped" if sim["escaped"] else ""), fontsize=9)
    return fig


def threshold_against_frequency(curve, vehicle):
    """The Melnikov threshold as a road amplitude A_c (mm) against road frequency (Hz): above the curve horseshoes
    are possible (first-order theory); the car's own road input marked."""
    fig, ax = new_figure(figsize=(6.8, 4.2))
    ax.semilogy([p["frequency_hz"] for p in curve], [1e3 * p["road_amplitude_m"] for p in curve], color="black",
                lw=1.6, label="Melnikov threshold A_c(f)")
    from qcar.studies.vehicle import REAL_ROAD_SPEED

    classes = curve[0].get("road_class_amplitudes_m", {}) if curve else {}
    for k, name in enumerate(classes):
        ax.semilogy([p["frequency_hz"] for p in curve], [1e3 * p["road_class_amplitudes_m"][name] for p in curve],
                    ls="--", lw=1.0, color=f"C{k + 4}",
                    label=f"ISO 8608 class {name} at {REAL_ROAD_SPEED:g} m/s (one-third octave)")
    if vehicle.has_road:
        ax.plot([vehicle.Omega0 / (2 * np.pi)], [1e3 * abs(vehicle.A)], "o", color="C3",
                label=f"the car's road input ({1e3 * abs(vehicle.A):.3g} mm)")
    ax.set_xlabel("road frequency (Hz)")
    ax.set_ylabel("road amplitude (mm)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    name = car_name(vehicle)
    ax.set_title(f"{name}: horseshoes possible above the curve (first order in damping, "
                 "feedback and forcing)", fontsize=9)
    return fig


def delay_margin_figure(res, model, scale=None, title=None):
    """The rightmost characteristic root's real part against the delay, the stability switches of a
    :class:`qcar.stability.DelayMargin` marked (``scale``: the car's ω in rad/s, to draw the delay in ms)."""
    import numpy as np

    from qcar.limits import MARGIN_FIGURE_DELAYS
    from qcar.stability import rightmost_roots

    taus = np.linspace(0.0, res.tau_max, MARGIN_FIGURE_DELAYS)
    re = [rightmost_roots(model.replace(tau=float(t)), count=2).spectral_abscissa for t in taus]
    x = (lambda t: 1000.0 * np.asarray(t) / scale) if scale else (lambda t: np.asarray(t))
    fig, ax = new_figure(figsize=(7.0, 4.2))
    ax.plot(x(taus), re, color="black", lw=1.4, label="rightmost Re μ (spectral)")
    ax.axhline(0.0, color="0.5", lw=0.8)
    for lo, hi in res.windows:
        ax.axvspan(x(lo), x(hi), color="tab:green", alpha=0.15, lw=0)
    for c in res.crossings:
        ax.axvline(x(c.tau), color="tab:red" if c.direction > 0 else "tab:blue", lw=0.8, ls=":")
    if res.margin:
        ax.axvline(x(res.margin), color="tab:red", lw=1.6, label=f"delay margin {float(x(res.margin)):.4g}"
                   + (" ms" if scale else ""))
    ax.set_xlabel("controller delay (ms)" if scale else "τ")
    ax.set_ylabel("max Re μ")
    ax.set_title(f"{title or 'Delay margin'}: stable windows shaded (red: a pair destabilises, blue: it returns)\n"
                 f"{model_line(model)}", fontsize=9)
    ax.legend(fontsize=8)
    return fig
