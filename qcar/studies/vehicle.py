"""Your own vehicle studied: every analysis that applies to one car, as numbers in physical units.

``study(vehicle)`` runs, for a :class:`qcar.vehicle.Vehicle`:

* linear stability at its delay and gains: the rightmost roots of Eq. (9), the
  stability margin (−max Re μ, and in 1/s), the chart at its τ;
* the Melnikov threshold as a road amplitude in metres (F0c = A_c Ω², so
  A_c = F0c/Ω²) where λ < 0, and the reason it does not apply where λ ≥ 0;
* the safe basin at its road input: the set of initial states (in metres)
  whose motion stays within the escape radius — 2 × the saddle distance for a
  softening spring, the suspension travel (``[limits] travel``, or
  ``DEFAULT_TRAVEL_FACTOR`` × the road amplitude) for a hardening one;
* the primary resonance by multiple scales for the road input (F0 = A Ω² at
  each frequency), in mm against Hz, with a warning where the ε-scaled
  coefficients are not small (first-order theory is out of its range there);
* beside it the same resonance without perturbation theory: every branch of
  periodic orbits of Eq. (5) over the same frequencies, continued with
  F0 = A Ω² along it and judged by its Floquet multipliers (``qcar.orbits``).

Every number comes from the solvers; this module only chooses the cases and
converts units (t = ωT, so frequencies multiply by ω; y is in metres).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from qcar import basins, melnikov, resonance, stability
from qcar.errors import InputError
from qcar.vehicle import Vehicle

SMALL = 0.2
"""Largest |coefficient| of Eq. (5) (λ r², α, β r², b1, b2, F0 with r the response) for which first-order
multiple scales is called "in its range" here; a plain threshold, stated in the report. The Melnikov threshold,
first order in its perturbation too, is judged by the same rule (:func:`first_order_validity`)."""


def first_order_validity(coefficients: dict) -> dict:
    """Whether a first-order theory is in its range: every scaled coefficient it takes as small at most ``SMALL``.

    ``coefficients`` maps a name (e.g. "alpha", "beta r^2") to its scaled magnitude; the result is
    ``{"valid", "largest_coefficient": [name, value], "coefficients"}``, the form the report and
    ``qcar resonance primary --vehicle`` state it in.
    """
    largest = max(coefficients, key=coefficients.get)
    return {"valid": bool(coefficients[largest] <= SMALL), "largest_coefficient": [largest, coefficients[largest]],
            "coefficients": dict(coefficients)}


def melnikov_warning(largest) -> str:
    """What a Melnikov threshold outside its first-order range is said with (``largest``: [name, value] of
    :func:`first_order_validity`), by the report and ``qcar melnikov threshold`` alike."""
    return (f"the Melnikov threshold is first order in damping, feedback and forcing, and here they are not small "
            f"(scaled coefficient {largest[0]} = {largest[1]:.3g} > {SMALL:g}); take it as indicative only")


def melnikov_coefficients(model, F0c: float) -> dict:
    """The perturbation's scaled coefficients along the heteroclinic orbit y = y_s tanh(t/√2) (y_s = √(−1/λ),
    |y'| at most y_s/√2): α, β y'², b1, b2 and the threshold forcing F0c, all first order in the Melnikov
    analysis."""
    v2 = model.saddle_distance**2 / 2.0
    return {"alpha": abs(model.alpha), "beta y'^2": abs(model.beta) * v2, "b1": abs(model.b1),
            "b2": abs(model.b2), "F0c": abs(F0c)}


def resonance_coefficients(model, r_max: float, F0: float) -> dict:
    """The scaled coefficients first-order multiple scales takes as small at the response amplitude ``r_max``."""
    return {"lambda r^2": abs(model.lam) * r_max**2, "alpha": abs(model.alpha), "beta r^2": abs(model.beta) * r_max**2,
            "b1": abs(model.b1), "b2": abs(model.b2), "F0": abs(F0)}

DEFAULT_TRAVEL_FACTOR = 10.0
"""Escape radius of a hardening car without ``[limits] travel``: this many road amplitudes."""

DEFAULT_TRAVEL_M = 0.1
"""… or, without a road input either, this many metres."""

MAX_DELAY_PERIODS = 4.0
"""Longest controller delay :func:`study` analyses, in natural periods 2π/ω of the car (τ ≤ 8π; a real
controller's delay is a small fraction of one). The roots of Eq. (9) to find grow with the delay: measured on the
hardening example car's gains, its chart box at 41² cells with 5² spectral checks takes 15 s at τ = 25, two minutes
at τ = 50 (5 of 296 checks disagreeing), and from τ = 100 on the roots at the box's unstable corners do not
converge with ``qcar.stability``'s 384 Chebyshev nodes. A longer delay is refused before any work."""


@dataclass
class VehicleStudy:
    """Results for one car (see the module docstring); ``to_json`` gives the ``qcar report --json`` schema."""

    vehicle: Vehicle
    model: object
    roots: object
    chart: object
    melnikov: dict
    basin: object = None
    basin_measures: dict = field(default_factory=dict)
    escape_m: float = math.nan
    escape_rule: str = ""
    response: dict = field(default_factory=dict)
    exact: dict = field(default_factory=dict)
    simulation: dict = field(default_factory=dict)
    delay: object = None           # qcar.stability.DelayMargin at the car's gains (None without a controller)
    equilibrium: dict = field(default_factory=dict)
    threshold_curve: list = field(default_factory=list)
    road: dict = field(default_factory=dict)   # qcar.studies.road.road_section: the car on ISO 8608 roads

    @property
    def delay_margin_ms(self) -> float | None:
        """The controller's delay margin in ms: the longest delay for which the car is stable at its gains
        (None where no delay destabilises it, or without a controller; 0 if unstable without delay)."""
        if self.delay is None or self.delay.margin is None:
            return None
        return 1000.0 * self.delay.margin / self.vehicle.omega

    @property
    def stable_delay_windows_ms(self) -> list:
        """Every stable delay interval [lo, hi] in ms up to the last crossing followed (stability switches)."""
        if self.delay is None:
            return []
        return [[1000.0 * lo / self.vehicle.omega, 1000.0 * hi / self.vehicle.omega] for lo, hi in self.delay.windows]

    @property
    def stable(self) -> bool:
        return bool(self.roots.spectral_abscissa < 0)

    @property
    def margin(self) -> float:
        """Stability margin −max Re μ (dimensionless time)."""
        return -self.roots.spectral_abscissa

    @property
    def growth_rate_per_s(self) -> float:
        """max Re μ in 1/s (t = ωT): perturbations grow (decay, if negative) like e^(rate · T)."""
        return self.roots.spectral_abscissa * self.vehicle.omega

    @property
    def roots_si(self) -> list[tuple]:
        """The rightmost roots with their units: [(Re μ, Im μ, residual, Re μ·ω in 1/s, |Im μ|·ω/2π in Hz)]."""
        w = self.vehicle.omega
        return [(z.real, z.imag, e, z.real * w, abs(z.imag) * w / (2 * math.pi))
                for z, e in zip(self.roots.roots, self.roots.residuals)]

    @property
    def road_amplitude_m(self) -> float:
        """The road's amplitude |A|, m."""
        return abs(self.vehicle.A)

    def to_json(self) -> dict:
        mu = self.roots.roots[0]
        out = {
            "vehicle": self.vehicle.source,
            "stability": {"stable": self.stable, "rightmost": [float(mu.real), float(mu.imag)],
                          "margin": float(-self.roots.spectral_abscissa),
                          "margin_per_s": float(-self.roots.spectral_abscissa * self.vehicle.omega),
                          "delay_margin_ms": self.delay_margin_ms,
                          "stable_delay_windows_ms": self.stable_delay_windows_ms},
            "melnikov": dict(self.melnikov),
            "basin": {"safe_fraction": (float(self.basin_measures["safe_fraction"]) if self.basin_measures
                                        else None),
                      "escape_m": self.escape_m, "escape_rule": self.escape_rule},
            "resonance": {k: v for k, v in self.response.items() if k in (
                "peak_amplitude_m", "peak_frequency_hz", "mms_valid", "largest_coefficient", "peak_at_range_end",
                "frequency_range_hz", "order", "ordering")},
        }
        if self.exact:
            out["resonance"].update({f"exact_{k}": self.exact[k] for k in (
                "peak_amplitude_m", "peak_frequency_hz", "residual_max", "bifurcations", "peak_at_range_end")})
        if self.simulation:
            out["simulation"] = {k: self.simulation[k] for k in (
                "steady_amplitude_m", "escaped", "road_frequency_hz", "steady_offset_m", "steady_half_range_m",
                "steady_min_m", "steady_max_m")}
        out["melnikov"]["threshold_curve"] = list(self.threshold_curve)
        if self.equilibrium:
            out["equilibrium"] = {k: self.equilibrium[k] for k in ("offset_mm", "stable", "origin_stable",
                                                                    "equilibria_mm", "statement")}
        out["travel"] = self.travel
        out["warnings"] = self.warnings
        if self.road:
            out["road"] = self.road
        return out

    @property
    def response_offset_m(self) -> float | None:
        """The mean y of the exact orbits' stable peak where the car responds about an offset equilibrium (y = 0
        unstable); None where it responds about y = 0."""
        if not self.equilibrium or self.equilibrium["origin_stable"] or not self.exact:
            return None
        off = self.exact.get("peak_offset_m", math.nan)
        return float(off) if math.isfinite(off) else None

    @property
    def travel(self) -> dict:
        """The suspension travel used against the limit: ``limit_m`` ([limits] travel, None without it), the
        escape radius the basin is judged by, the largest |y| of the stable periodic orbits over the resonance's
        frequencies (``max_response_m``, the worst steady response to the road input at any of them) and of the
        simulated response at the road's own frequency."""
        peaks = [m for b in self.exact.get("branches", []) for m, st in zip(b["max_abs_m"], b["stable"]) if st]
        worst = float(max(peaks)) if peaks else None
        at_road = None
        if self.simulation and not self.simulation["escaped"]:
            at_road = float(self.simulation["steady_amplitude_m"])
        limit = self.vehicle.travel
        used = [x for x in (worst, at_road) if x is not None]
        return {"limit_m": limit, "escape_m": self.escape_m, "max_response_m": worst,
                "max_response_at_road_frequency_m": at_road,
                "exceeded": (None if limit is None or not used else bool(max(used) > limit)),
                "fraction_used": (None if limit is None or not used else float(max(used) / limit))}

    @property
    def warnings(self) -> list[str]:
        """Every warning of the report, one sentence each (the unit slips of the file first)."""
        from qcar.vehicle import unit_slips

        out = list(unit_slips(self.vehicle))
        eq = self.equilibrium
        if eq and not eq["origin_stable"] and eq["statement"]:
            out.append(eq["statement"])
        mel = self.melnikov
        if mel.get("applicable") and not mel.get("first_order_valid", True):
            out.append(melnikov_warning(mel["largest_coefficient"]))
        resp = self.response
        if eq and not eq["origin_stable"]:
            pass        # multiple scales expands about y = 0: said with the rest position above
        elif resp and not resp["mms_valid"]:
            name, value = resp["largest_coefficient"]
            out.append(f"the primary resonance by multiple scales is first order and here a scaled coefficient is not "
                       f"small ({name} = {value:.3g} > {SMALL:g}); its amplitudes are indicative only")
        ends = [(self.exact or {}).get("peak_at_range_end"),
                resp.get("peak_at_range_end") if resp and (not eq or eq["origin_stable"]) else None]
        if any(ends):
            lo, hi = resp["frequency_range_hz"]
            which = "the periodic orbits'" if ends[0] else "multiple scales'"
            out.append(f"{which} stable peak lies at the end of the frequency range analysed ({lo:.3g}-{hi:.3g} Hz): "
                       "the response may rise beyond it")
        tr = self.travel
        if tr["limit_m"] is not None:
            lim = f"the suspension travel ({1e3 * tr['limit_m']:.3g} mm, [limits] travel)"
            if tr["max_response_at_road_frequency_m"] is not None and tr["max_response_at_road_frequency_m"] > tr["limit_m"]:
                out.append(f"driven by its road, the body's steady |y| reaches "
                           f"{1e3 * tr['max_response_at_road_frequency_m']:.3g} mm, beyond {lim}")
            elif tr["max_response_m"] is not None and tr["max_response_m"] > tr["limit_m"]:
                out.append(f"at some road frequencies of the range analysed the steady |y| of a stable periodic orbit "
                           f"reaches {1e3 * tr['max_response_m']:.3g} mm, beyond {lim}")
        if self.simulation and self.simulation["escaped"]:
            out.append(f"driven by its road from rest, the car leaves the escape radius ({1e3 * self.escape_m:.3g} mm)")
        return out


def _melnikov_part(v: Vehicle, model) -> dict:
    ok, why = melnikov.applicable(model)
    if not ok:
        return {"applicable": False, "reason": why, "F0c": None, "road_amplitude_m": None}
    f0c = float(melnikov.critical_forcing(model))
    a_c = f0c / model.Omega**2
    valid = first_order_validity(melnikov_coefficients(model, f0c))
    out = {"applicable": True, "reason": "", "F0c": f0c, "road_amplitude_m": a_c,
           "first_order_valid": valid["valid"], "largest_coefficient": valid["largest_coefficient"]}
    if v.has_road:
        out["horseshoes_possible"] = bool(abs(v.A) > a_c)
    return out


def equilibrium_part(v: Vehicle, model) -> dict:
    """Where the car rests without its road: y = 0, or an offset where y = 0 is statically unstable.

    Every equilibrium of the unforced model with its stability (``qcar.stability.equilibria``). The car rests at
    y = 0 if that is stable; else at the stable offset equilibria (±y* for a symmetric car), stated in mm with
    their stability; ``offset_mm`` is the one the body is found nearest when driven by its road (``road_response``),
    else the positive one; 0 with ``stable`` false where no equilibrium is stable.
    """
    eqs = stability.all_equilibria(model.unforced())
    origin = next(e for e in eqs if e.y == 0.0)
    offsets = [e for e in eqs if e.y != 0.0]
    out = {"origin_stable": origin.stable, "equilibria_mm": [1e3 * e.y for e in eqs],
           "equilibria_stable": [e.stable for e in eqs], "statement": ""}
    if origin.stable:
        return {**out, "offset_mm": 0.0, "stable": True}
    real_root = origin.roots.roots[0].imag == 0
    why = ("statically: its displacement feedback outweighs the spring, so a real root of Eq. (9) is positive"
           if real_root else "dynamically: a complex pair of roots of Eq. (9) has a positive real part")
    stable = [e for e in offsets if e.stable]
    if not stable:
        where = ("; no other equilibrium exists" if not offsets else
                 "; its other equilibria (" + ", ".join(f"{1e3 * e.y:+.3g} mm" for e in offsets) + ") are unstable too")
        return {**out, "offset_mm": 0.0, "stable": False,
                "statement": f"the car's rest position y = 0 is unstable {why}{where}"}
    pick = max(stable, key=lambda e: e.y)
    listed = " and ".join(f"{1e3 * e.y:+.3g} mm" for e in stable)
    return {**out, "offset_mm": 1e3 * pick.y, "stable": True,
            "statement": (f"the car's rest position y = 0 is unstable {why}; the body settles instead at a static "
                          f"offset of {listed} (stable), about which it responds to the road")}


REAL_ROAD_CLASSES = ("A", "B", "C", "D")
"""The ISO 8608 classes whose amplitudes the Melnikov threshold curve is set beside (very good to poor roads)."""

REAL_ROAD_SPEED = 20.0
"""The driving speed (m/s, 72 km/h) at which a road's amplitude at a frequency is stated beside the threshold."""


def threshold_curve(v: Vehicle, model, lo_hz: float, hi_hz: float, n: int = 61) -> list[dict]:
    """The Melnikov threshold as a road amplitude against road frequency, A_c(f) = F0c(Ω)/Ω² with Ω = 2πf/ω, over
    [lo_hz, hi_hz]; empty where it does not apply (λ ≥ 0). Points where F0c overflows are left out.

    Beside each point, the amplitudes of real roads at that frequency (``road_class_amplitudes_m``): for each of
    ``REAL_ROAD_CLASSES`` the one-third-octave amplitude at ``REAL_ROAD_SPEED`` (``qcar.road.band_amplitude``)."""
    from qcar import road
    ok, _ = melnikov.applicable(model)
    if not ok:
        return []
    hz = np.linspace(lo_hz, hi_hz, n)
    Om = 2 * math.pi * hz / v.omega
    out = []
    for f, w in zip(hz, Om):
        try:
            f0c = float(melnikov.critical_forcing(model, Omega=float(w)))
        except InputError:
            continue
        out.append({"frequency_hz": float(f), "road_amplitude_m": f0c / float(w) ** 2,
                    "road_class_amplitudes_m": {c: float(road.band_amplitude(road.iso8608(c), f, REAL_ROAD_SPEED))
                                                for c in REAL_ROAD_CLASSES}})
    return out


def escape_radius(v: Vehicle, model) -> tuple[float, str]:
    """The escape radius on |y| (m) and the rule that set it."""
    if v.travel is not None:
        return v.travel, "the suspension travel of the vehicle file ([limits] travel)"
    if model.has_saddles:
        return basins.ESCAPE_FACTOR * model.saddle_distance, (
            f"{basins.ESCAPE_FACTOR:g} × the saddle distance √(−1/λ) (the softening spring's hilltops)")
    if v.has_road and v.A != 0:         # a road of amplitude 0 sets no scale: the fallback below
        return DEFAULT_TRAVEL_FACTOR * abs(v.A), (
            f"{DEFAULT_TRAVEL_FACTOR:g} × the road amplitude (a hardening spring has no saddles; give "
            "[limits] travel for your suspension)")
    return DEFAULT_TRAVEL_M, (f"{DEFAULT_TRAVEL_M:g} m (a hardening spring has no saddles; give [limits] travel "
                              "for your suspension)")


def basin_window(v: Vehicle, model) -> tuple[tuple, float, str]:
    """The car's safe basin: its window of initial states, the escape radius on |y| (m) and the rule that set it.

    The window is the square ±radius in (y, y′) (m, and m per unit of model time: m/s divided by ω), so
    every start lies within the travel it is judged against; ``qcar report`` and ``qcar basin --vehicle``
    both take it from here.
    """
    radius, rule = escape_radius(v, model)
    radius = float(radius)
    return (-radius, radius, -radius, radius), radius, rule


CHART_GRID, SPECTRAL_GRID = 121, 5
"""The stability chart of a car's report: cells per side, and the spectral spot checks per side."""

EXACT_RESPONSE = {"density": 40, "seeds": 13, "simulate": 2}
"""The exact primary resonance of a car's report (``qcar.orbits.frequency_response``'s resolution)."""

ROAD_PERIODS = 60
"""Road periods of the car's simulated ride from rest (:func:`road_response`)."""


def chart_box(model) -> tuple:
    """The (b1, b2) box of a car's stability chart: the paper's, widened to hold the car's gains with a margin."""
    return ((min(-3.0, model.b1 - 1.0), max(2.0, model.b1 + 1.0)),
            (min(-3.0, model.b2 - 1.0), max(2.0, model.b2 + 1.0)))


SIGMA_RANGE = (-0.6, 0.6)
"""The detunings σ (Ω = 1 + σ) of the primary resonance first analysed: 0.4-1.6 times the natural frequency."""

RANGE_WIDENINGS = 4
"""How many times the range is widened, by half its width on the side where the stable peak lies at its end (a
hardening car's peak bends to higher frequencies), before the report says the peak is at the range's end."""

LOWEST_SIGMA = -0.95
"""The range never reaches Ω = 0 (a static road)."""


def _primary_curve(v: Vehicle, model, sig, order: int = 1):
    Om = resonance.forcing_frequency("primary", sig)
    amp_road = abs(v.A) if v.has_road else 0.0
    r = np.full((sig.size, 3), np.nan)
    st = np.zeros((sig.size, 3), dtype=bool)
    for i, (s, w) in enumerate(zip(sig, Om)):
        fr = resonance.frequency_response("primary", [s], model.replace(F0=amp_road * w**2), order=order)
        r[i], st[i] = fr.r[0], fr.stable[0]
    stable_r = np.where(st & np.isfinite(r), r, -np.inf)
    at = int(np.unravel_index(np.argmax(stable_r), stable_r.shape)[0]) if np.any(stable_r > -np.inf) else None
    return Om, r, st, stable_r, at


def primary_response(v: Vehicle, model, n: int = 241, f_range=None, widen: bool = True, order: int = 1) -> dict:
    """The primary resonance for the road input: amplitude (m) against frequency (Hz), and its validity.

    The range starts at ``SIGMA_RANGE`` and is widened (``RANGE_WIDENINGS``) where the stable peak lies at its
    end; ``peak_at_range_end`` says whether it still does (the response may rise beyond the range). A range given
    in Hz (``f_range``, ``qcar report --f-range``) is taken as it is, never widened; nor is the range widened
    with ``widen`` false (the report's choice where y = 0 is unstable and multiple scales, an expansion about it,
    does not describe the car). ``order``: of the multiple-scales expansion (1 or 2, ``qcar report --order``), kept
    with its ordering {coefficient: power of ε} under ``order`` and ``ordering``."""
    from qcar import resonance2

    ordering = resonance2.ordering_for("primary", order, model)
    if f_range is None:
        lo, hi = SIGMA_RANGE
        widenings = RANGE_WIDENINGS if widen else 0
    else:
        lo, hi = (2 * math.pi * f / v.omega - 1.0 for f in f_range)
        widenings = 0
    for _ in range(widenings + 1):
        sig = np.linspace(lo, hi, n)
        Om, r, st, stable_r, at = _primary_curve(v, model, sig, order)
        width = hi - lo
        if f_range is not None or not widen:
            break
        if at == n - 1:
            hi += width / 2
        elif at == 0 and lo > LOWEST_SIGMA:
            lo = max(LOWEST_SIGMA, lo - width / 2)
        else:
            break
    amp_road = abs(v.A) if v.has_road else 0.0
    at_end = at in (0, n - 1)
    if at is not None:
        j = int(np.argmax(stable_r[at]))
        peak, peak_hz = float(r[at, j]), float(Om[at] * v.omega / (2 * math.pi))
    else:
        peak, peak_hz = math.nan, math.nan
    rmax = float(np.nanmax(r)) if np.any(np.isfinite(r)) else 0.0
    valid = first_order_validity(resonance_coefficients(model, rmax, amp_road))
    return {"sigma": sig, "Omega": Om, "frequency_hz": Om * v.omega / (2 * math.pi), "r": r, "stable": st,
            "peak_amplitude_m": peak, "peak_frequency_hz": peak_hz, "peak_at_range_end": bool(at_end),
            "frequency_range_hz": [float(Om[0] * v.omega / (2 * math.pi)), float(Om[-1] * v.omega / (2 * math.pi))],
            "mms_valid": valid["valid"], "largest_coefficient": valid["largest_coefficient"],
            "coefficients": valid["coefficients"], "order": order, "ordering": ordering}


def exact_response(v: Vehicle, model, lo: float, hi: float, density: int = EXACT_RESPONSE["density"]) -> dict:
    """The primary resonance for the road input from Eq. (5) itself: branches of periodic orbits (m against Hz).

    Every branch of 2π/Ω-periodic orbits for Ω in [lo, hi], F0 = A Ω² along it
    (``qcar.orbits.frequency_response`` with ``road_amplitude``), each point's
    stability from its Floquet multipliers; amplitudes are the Ω harmonic of y, as
    multiple scales reports them.  Empty without a road input.
    """
    from qcar import orbits

    if not v.has_road:
        return {}
    resp = orbits.frequency_response(model, "primary", lo, hi, road_amplitude=abs(v.A), density=density,
                                     simulate=EXACT_RESPONSE["simulate"], seeds=EXACT_RESPONSE["seeds"])
    hz = v.omega / (2 * math.pi)
    branches = []
    for br in resp.branches:
        branches.append({"frequency_hz": np.array([bp.parameter * hz for bp in br.points]),
                         "amplitude_m": np.array([bp.orbit.amplitude("primary") for bp in br.points]),
                         "offset_m": np.array([bp.orbit.coefficients()[0, 0].real for bp in br.points]),  # the mean of y
                         "max_abs_m": np.array([bp.orbit.max_abs_y1() for bp in br.points]),
                         "stable": np.array([bool(bp.stable) for bp in br.points])})
    stable = [(a, f, o) for b in branches for a, f, o, s in zip(b["amplitude_m"], b["frequency_hz"], b["offset_m"],
                                                               b["stable"]) if s]
    peak, peak_hz, offset = max(stable) if stable else (math.nan, math.nan, math.nan)
    ends = (lo * hz, hi * hz)
    at_end = bool(stable) and min(abs(peak_hz - e) for e in ends) <= 1e-9 * max(ends)
    return {"branches": branches, "response": resp, "peak_amplitude_m": float(peak),
            "peak_frequency_hz": float(peak_hz), "peak_at_range_end": at_end, "peak_offset_m": float(offset),
            "residual_max": float(resp.residual_max),
            "bifurcations": [{"kind": bp.bifurcation, "frequency_hz": float(bp.parameter * hz),
                              "amplitude_m": float(bp.orbit.amplitude("primary"))} for bp in resp.bifurcations]}


def road_response(v: Vehicle, model, radius: float, periods: int = ROAD_PERIODS) -> dict:
    """The car driven by its road from rest (Eq. (5) itself): the time series and the steady amplitude (m)."""
    from qcar import dde

    T = 2 * math.pi / model.Omega
    t_end = periods * T
    times = np.linspace(0.0, t_end, 40 * periods + 1)
    sol = dde.solve(model, 0.0, 0.0, t_end, sample_times=times, escape_radius=radius)
    y = sol.samples[:, 0, 0]
    tail = times >= t_end - 10 * T
    esc = bool(sol.escaped[0])
    amp = float(np.nanmax(np.abs(y[tail]))) if not esc else math.nan
    lo, hi = (float(np.min(y[tail])), float(np.max(y[tail]))) if not esc else (math.nan, math.nan)
    return {"t": times, "y": y, "ydot": sol.samples[:, 0, 1], "steady_amplitude_m": amp,
            "steady_min_m": lo, "steady_max_m": hi, "steady_offset_m": (lo + hi) / 2, "steady_half_range_m": (hi - lo) / 2,
            # the swing's centre is an offset worth stating where it is over a tenth of the half-swing
            "about_offset": bool(not esc and abs(lo + hi) / 2 > 0.1 * (hi - lo) / 2),
            "escaped": bool(sol.escaped[0]), "road_frequency_hz": model.Omega * v.omega / (2 * math.pi),
            "time_unit_s": 1.0 / v.omega}


def _controller(v: Vehicle) -> str:
    """The car's controller in its own units, for error messages."""
    delay = f"{v.delay * 1000:.4g} ms" if v.delay < 1 else f"{v.delay:.4g} s"
    return f"Kp = {v.Kp:g} N/m, Kd = {v.Kd:g} N·s/m, delay = {delay}, sign {v.sign:+d}"


def check_delay(v: Vehicle) -> None:
    """Refuse, in the car's units, a delay longer than ``MAX_DELAY_PERIODS`` natural periods (before any work)."""
    if not v.has_control:
        return
    period = 2 * math.pi / v.omega
    if v.delay > MAX_DELAY_PERIODS * period:
        where = f"{v.source}: " if v.source else ""
        raise InputError(f"{where}delay = {v.delay:g} s is {v.delay / period:.3g} natural periods of this car "
                         f"({period:.3g} s each); the report analyses delays up to {MAX_DELAY_PERIODS:g} periods "
                         f"({MAX_DELAY_PERIODS * period:.3g} s), beyond which Eq. (9) has too many roots to resolve "
                         f"(was it {v.delay:g} ms?)")


def _linear_stability(v: Vehicle, model, chart_grid: int):
    """The rightmost roots and the chart at the car's delay; a non-convergence is said in the car's units."""
    try:
        roots = stability.rightmost_roots(model, count=6)
        box, box2 = chart_box(model)
        chart = stability.stability_chart(model, box, box2, grid=chart_grid, spectral_grid=SPECTRAL_GRID)
    except stability.RootsNotConverged as exc:
        raise _roots_failure(v, model, exc) from None
    return roots, chart


def _roots_failure(v: Vehicle, model, exc) -> InputError:
    """A root computation that did not converge, said in the car's units."""
    where = f"{v.source}: " if v.source else ""
    own = exc.model is None or (exc.model.b1, exc.model.b2) == (model.b1, model.b2)
    at = "at the car's own gains" if own else "at a point of its stability chart (gains other than the car's)"
    return InputError(f"{where}the characteristic roots of this car ({_controller(v)}) did not converge {at} "
                      f"with up to {exc.nodes} Chebyshev nodes (the roots to find grow with the delay)")


def check_f_range(v: Vehicle, f_range) -> tuple[float, float] | None:
    """``--f-range LO HI`` (Hz): 0 < LO < HI, finite; None passes through (the automatic range)."""
    if f_range is None:
        return None
    lo, hi = (float(x) for x in f_range)
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
        raise InputError(f"--f-range must be two road frequencies 0 < LO < HI in Hz, got {lo:g} {hi:g}")
    return lo, hi


def study(v: Vehicle, *, grid: int = 96, periods: float = 20.0, chart_grid: int = CHART_GRID, progress: bool = False,
          f_range=None, roads: bool = True, order: int = 1):
    """Every analysis of the module docstring for one car (default resolution: well under a minute).

    ``f_range`` (Hz, LO < HI) sets the road frequencies of the primary resonance and the Melnikov threshold curve;
    by default 0.4-1.6 times the natural frequency, widened where the peak lies at an end. ``roads``: the car on
    random ISO 8608 roads of classes A-D against speed (``qcar.studies.road.road_section``, costed first).
    ``order``: of the primary resonance's multiple scales (1 or 2).

    Raises
    ------
    InputError
        For a delay beyond ``MAX_DELAY_PERIODS`` natural periods, or characteristic roots that do not converge
        (each said in the car's units).
    """
    from qcar import resonance2

    check_delay(v)
    f_range = check_f_range(v, f_range)
    order = resonance2.check_order(order)
    model = v.model()
    if roads:
        from qcar.studies.road import check_section

        try:
            check_section(v)         # costed with the others, before any stage works
        except stability.RootsNotConverged as exc:
            raise _roots_failure(v, model, exc) from None
    win, radius, rule = basin_window(v, model)
    # the basin first: the stage whose size the caller sets (grid, periods, the road's frequency) is costed
    # and refused before any other stage has worked
    basin = simulation = None
    if v.has_road:
        basin = basins.safe_basin(model, grid=grid, window=win, periods=periods, escape=radius, progress=progress)
        simulation = road_response(v, model, radius)
    roots, chart = _linear_stability(v, model, chart_grid)
    res = VehicleStudy(vehicle=v, model=model, roots=roots, chart=chart, melnikov=_melnikov_part(v, model))
    if v.has_control:
        res.delay = stability.delay_margin(model)
    res.escape_m, res.escape_rule = radius, rule
    if basin is not None:
        res.basin, res.basin_measures = basin, basins.basin_measures(basin.safe, basin.window)
        res.simulation = simulation
    res.equilibrium = equilibrium_part(v, model)
    res.response = primary_response(v, model, f_range=f_range, widen=res.equilibrium["origin_stable"], order=order)
    om = res.response["Omega"]
    res.exact = exact_response(v, model, float(np.min(om)), float(np.max(om)))
    res.threshold_curve = threshold_curve(v, model, *res.response["frequency_range_hz"])
    _settled_offset(res)
    if roads:
        from qcar.studies.road import road_section

        res.road = road_section(v)
    return res


def _settled_offset(res) -> None:
    """Where the car driven by its road oscillates about an offset equilibrium, the one it is found nearest."""
    eq, sim = res.equilibrium, res.simulation
    if eq["origin_stable"] or not eq["stable"] or not sim or sim["escaped"]:
        return
    stable = [y for y, st in zip(eq["equilibria_mm"], eq["equilibria_stable"]) if st and y != 0.0]
    eq["offset_mm"] = min(stable, key=lambda y: abs(y - 1e3 * sim["steady_offset_m"]))


def costs(v: Vehicle, grid: int, periods: float, f_range=None, roads: bool = True) -> dict:
    """``{part: (phrase, bytes, minutes)}``: the estimated cost of each part of :func:`study`, before any runs.

    Each part is costed by the rule of ``qcar.limits`` its solver checks itself: the safe basin with its
    refinement (``qcar.refine.refined_cost``), the ride from rest (``limits.dde_cost``), the rightmost roots
    (two spectral levels, ``limits.spectral_roots_seconds``), the stability chart
    (``qcar.stability.charts.chart_estimate``), the exact primary resonance over the frequencies the
    multiple-scales curve settles on (``limits.response_cost``; that curve, a fraction of a second, is the one
    part computed to know them) and the section on real roads (``qcar.studies.road.section_cost``).
    """
    from qcar import dde, limits, refine
    from qcar.stability.charts import chart_estimate

    model = v.model()
    parts = {}
    if v.has_road:
        win, radius, _ = basin_window(v, model)
        req = basins.basin_request(model, grid=grid, window=win, periods=periods, escape=radius)
        parts["safe basin"] = (f"the safe basin ({grid} x {grid} cells over {periods:g} periods)",
                               *refine.refined_cost(req.cells, refine.refinement_steps(model.tau)))
        h, m = dde.grid_step(model.tau)
        t_end = ROAD_PERIODS * 2.0 * math.pi / model.Omega
        parts["ride from rest"] = (f"the ride from rest ({ROAD_PERIODS} road periods)",
                                   *limits.dde_cost(1, t_end, h, m, 40 * ROAD_PERIODS + 1))
    parts["rightmost roots"] = (f"the rightmost roots at tau = {model.tau:g}", 0.0,
                                2.0 * limits.spectral_roots_seconds(model.tau) / 60.0)
    box, box2 = chart_box(model)
    parts["stability chart"] = chart_estimate(model, box, box2, CHART_GRID, SPECTRAL_GRID)
    if v.has_road:
        f_range = check_f_range(v, f_range)
        om = primary_response(v, model, f_range=f_range)["Omega"]
        om_lo, om_hi = float(min(om)), float(max(om))
        parts["exact resonance"] = (f"the exact resonance (its orbits' Floquet multipliers down to Omega = "
                                    f"{om_lo:.3g}, at tau = {model.tau:g})",
                                    *limits.response_cost(EXACT_RESPONSE["density"], EXACT_RESPONSE["seeds"],
                                                          EXACT_RESPONSE["simulate"], om_lo, model.tau,
                                                          Omega_hi=om_hi))
    if roads:
        from qcar.studies.road import section_cost

        parts["road section"] = ("the section on real roads (ISO 8608 classes A-D against speed)",
                                 *section_cost(v))
    return parts
