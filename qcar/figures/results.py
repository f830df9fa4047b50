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


def trajectory(t, y1, y2, model, escaped_at=None):
    """Time series y(t) and the phase plane (y, ẏ) of one simulated trajectory."""
    fig, (a, b) = new_figure(1, 2, figsize=(12.0, 4.4))
    a.plot(t, y1, lw=0.9, color="C0")
    a.set_xlabel("$t$ (dimensionless, $t = \\omega T$)")
    a.set_ylabel("$y_1 = y$")
    a.grid(alpha=0.3)
    b.plot(y1, y2, lw=0.7, color="C0")
    b.plot(y1[:1], y2[:1], "o", color="C2", ms=5, label="start")
    b.plot(y1[-1:], y2[-1:], "s", color="C3", ms=5, label="end" if escaped_at is None else "escape")
    b.set_xlabel("$y_1$")
    b.set_ylabel("$y_2 = \\dot y$")
    b.grid(alpha=0.3)
    b.legend(fontsize=8)
    note = "" if escaped_at is None else f", escaped at t = {escaped_at:.4g}"
    what = "The declared model" if getattr(model, "declared", False) else "Eq. (5)"
    fig.suptitle(f"{what} from one initial state{note}\n{model_line(model)}", fontsize=9)
    return fig


def frequency_response(fr, model, xlabel="σ"):
    """Every branch r(σ) of a multiple-scales frequency response, stable solid, unstable dashed."""
    from qcar.figures.fig_resonance import draw_branches

    fig, ax = new_figure(figsize=(6.6, 4.6))
    draw_branches(ax, fr.sigma, fr.r, fr.stable, "black", f"{fr.kind} resonance")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("r")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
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


def roots(res, model):
    """The rightmost characteristic roots in the complex plane, with the imaginary axis."""
    fig, ax = new_figure(figsize=(5.6, 4.8))
    z = np.asarray(res.roots)
    ax.axvline(0, color="0.5", lw=0.8)
    ax.plot(z.real, z.imag, "x", color="C3" if np.any(z.real > 0) else "C0", ms=8)
    ax.set_xlabel("Re μ")
    ax.set_ylabel("Im μ")
    ax.grid(alpha=0.3)
    verdict = "unstable" if np.any(z.real > 0) else "stable"
    if getattr(model, "declared", False):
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
    ax.set_title(f"primary resonance for the road input A = {1e3 * abs(vehicle.A or 0):.3g} mm\n"
                 f"(first-order theory {valid} its range: largest scaled coefficient "
                 f"{resp['largest_coefficient'][0]} = {resp['largest_coefficient'][1]:.3g})", fontsize=9)
    return fig


def road_time_series(sim, vehicle):
    """The car driven by its road from rest: displacement (mm) against time (s)."""
    fig, ax = new_figure(figsize=(7.2, 3.8))
    ax.plot(sim["t"] * sim["time_unit_s"], 1e3 * sim["y"], lw=0.8)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("relative displacement y (mm)")
    ax.grid(alpha=0.3)
    ax.set_title(f"driven by the road from rest ({sim['road_frequency_hz']:.3g} Hz); steady amplitude "
                 f"{1e3 * sim['steady_amplitude_m']:.3g} mm" + (" — escaped" if sim["escaped"] else ""), fontsize=9)
    return fig


def delay_margin_figure(res, model, scale=None):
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
    ax.set_title(f"Delay margin: stable windows shaded (red: a pair destabilises, blue: it returns)\n"
                 f"{model_line(model)}", fontsize=9)
    ax.legend(fontsize=8)
    return fig
