"""Figures of the car on random roads (``qcar road --png``, the report's "on real roads" section).

They only draw: the numbers are ``qcar.studies.road``'s (``speed_sweep``, ``road_section``).
"""

from __future__ import annotations

from qcar.comfort import COMFORT_BANDS
from qcar.figures import new_figure


def _errorbars(ax, speeds, key, ci_key, scale, label, color, marker="o"):
    import numpy as np

    v = np.array([s["speed_m_s"] for s in speeds])
    y = np.array([np.nan if s[key] is None else s[key] for s in speeds], dtype=float) * scale
    ci = np.array([[np.nan if c is None else c for c in s[ci_key]] for s in speeds], dtype=float) * scale
    err = np.abs(np.vstack([y - ci[:, 0], ci[:, 1] - y]))
    ax.errorbar(v, y, yerr=np.nan_to_num(err), fmt=marker + "-", color=color, capsize=3, label=label)


def _linear(ax, speeds, key, scale, color, label):
    v = [s["speed_m_s"] for s in speeds if s["linear"]]
    y = [s["linear"][key] * scale for s in speeds if s["linear"]]
    if v:
        ax.plot(v, y, "--", color=color, lw=1, label=label)


def _bands(ax):
    lo, hi = ax.get_ylim()
    for a, _, name in COMFORT_BANDS[1:]:
        if lo < a < hi:
            ax.axhline(a, color="0.7", lw=0.7)
            ax.text(ax.get_xlim()[0], a, f" {name} from {a:g}", fontsize=7, color="0.4", va="bottom")


def speed_figure(out: dict):
    """Comfort (a_w, ISO 2631-1) and RMS travel against speed, simulated (95 % intervals) beside the linear theory;
    ``out`` is ``qcar road --json``'s object."""
    fig, (a1, a2) = new_figure(1, 2, figsize=(11, 4.2))
    cases = [("controlled" if out["car"]["controlled"] else "passive", out["speeds"], "tab:blue")]
    if "passive" in out:
        cases.append(("passive", out["passive"]["speeds"], "tab:orange"))
    for name, speeds, color in cases:
        _errorbars(a1, speeds, "a_w_rms_m_s2", "a_w_rms_ci", 1.0, f"{name} (simulated)", color)
        _linear(a1, speeds, "a_w_rms_m_s2", 1.0, color, f"{name} (linear theory)")
        _errorbars(a2, speeds, "travel_rms_m", "travel_rms_ci", 1e3, f"{name} (simulated)", color)
        _linear(a2, speeds, "travel_rms_m", 1e3, color, f"{name} (linear theory)")
    rd = out["road"]
    a1.set(xlabel="speed (m/s)", ylabel="W_k-weighted RMS body acceleration a_w (m/s²)",
           title=f"ride comfort on an ISO 8608 class {rd['class'] or '?'} road")
    _bands(a1)
    a2.axhline(out["car"]["travel_limit_m"] * 1e3, color="tab:red", lw=1, label="travel limit")
    a2.set(xlabel="speed (m/s)", ylabel="RMS suspension travel (mm)", title="suspension travel")
    for ax in (a1, a2):
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    fig.suptitle(out["car"]["source"], fontsize=8)
    return fig


def section_figure(section: dict):
    """The report section's figure: a_w against speed for each ISO 8608 class (controlled solid, passive dotted),
    with the comfort bands; ``section`` is ``qcar.studies.road.road_section``'s dict."""
    fig, ax = new_figure(figsize=(7, 4.5))
    colors = ["tab:green", "tab:blue", "tab:orange", "tab:red", "tab:purple", "tab:brown", "tab:gray", "k"]
    for (name, entry), color in zip(section["classes"].items(), colors):
        for case, style in (("controlled", "o-"), ("passive", "s:")):
            if entry.get(case):
                _errorbars(ax, entry[case], "a_w_rms_m_s2", "a_w_rms_ci", 1.0, f"class {name}, {case}", color,
                           marker=style[0])
    ax.set(xlabel="speed (m/s)", ylabel="a_w (m/s², ISO 2631-1 W_k)", yscale="log",
           title="ride comfort on ISO 8608 roads")
    _bands(ax)
    ax.legend(fontsize=7, ncol=2)
    ax.grid(alpha=0.3, which="both")
    fig.suptitle(section["car"]["source"], fontsize=8)
    return fig
